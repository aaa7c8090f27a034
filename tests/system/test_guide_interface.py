"""The Robot Guide Interface in headless Chromium (Debian's chromium, driven by Selenium):
it shows a running guide live, and an operator's changes reach it."""
import json
import subprocess
import time
import urllib.request
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "results" / "test-artifacts"
CONTENT = ROOT / "tests/tour/two_guides.ttl"


def _browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1280,900",
                 "--disable-dev-shm-usage"):
        opts.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def _report(core, robot):
    run = subprocess.run(["rosservice", "call", f"/{robot}/tour_guide/report", "participant: ''"],
                         env=core.env, capture_output=True, text=True, timeout=30)
    return yaml.safe_load(run.stdout)


def _until(cond, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            got = cond()
        except Exception:  # an element not rendered yet
            got = None
        if got:
            return got
        time.sleep(0.2)
    raise AssertionError(f"timed out: {what}")


def test_guide_interface_shows_the_guide_and_its_commands_reach_it(deployment, processes):
    from selenium.webdriver.common.by import By
    d = deployment
    d.cobot("cobot1", time_scale=5.0, start_place="Elevator-7")
    group = d.tmp / "group.yaml"
    group.write_text(yaml.safe_dump({"participants": [
        {"id": "anna", "name": "Anna", "age": 34, "origin": "Spain", "interests": ["research"]},
        {"id": "bob", "name": "Bob", "interests": ["architecture"]}]}))
    d.nodes.start(d.roscore, "tour_guide", f"_config:={d.config('cobot1')}",
                  f"_content:={CONTENT}", f"_group:={group}", "_topics:=[research, people]",
                  "_exchange_on:=never", "_start_place:=Elevator-7", namespace="/cobot1",
                  services=["tour_guide/report"])
    ui = processes.start([ROOT / ".venv/bin/mrtm-guide-interface", "--bus", d.team_bus,
                          "--key", d.key_file, "--port", "0"], ready="guide interface on", name="guide-interface")
    url = next(w for w in ui.output().split() if w.startswith("http://"))
    browser = _browser()
    try:
        browser.get(url)
        _until(lambda: browser.find_element(By.ID, "robot-cobot1"), 20, "cobot1's card")
        try:
            _until(lambda: len(browser.find_elements(By.CSS_SELECTOR,
                                                     "#robot-cobot1 tr.member")) == 2,
                   20, "two members")
        except AssertionError:
            raise AssertionError(urllib.request.urlopen(url + "api/state").read()[:3000])
        row = browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 tr.member[data-id=anna]")
        assert "Spain" in row.text and "34" in row.text and "research" in row.text
        assert browser.find_elements(By.CSS_SELECTOR, ".robot-marker[data-robot=cobot1]")
        # the tour goes on live: tours given and Anna's coverage grow
        _until(lambda: int(browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .told").text) > 0,
               30, "tours given to rise")
        _until(lambda: browser.find_element(
            By.CSS_SELECTOR, "#robot-cobot1 tr.member[data-id=anna] .coverage").text != "0%",
            30, "Anna's coverage to rise")
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        browser.save_screenshot(str(ARTIFACTS / "guide_interface.png"))

        # the operator adds a participant ...
        form = browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .admit-form")
        form.find_element(By.NAME, "id").send_keys("eve")
        form.find_element(By.NAME, "name").send_keys("Eve")
        form.find_element(By.NAME, "interests").send_keys("people")
        form.find_element(By.TAG_NAME, "button").click()
        _until(lambda: "eve" in _report(d.roscore, "cobot1")["members"], 15, "Eve to join")
        # ... removes one ...
        browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 button.remove[data-id=bob]").click()
        _until(lambda: "bob" not in _report(d.roscore, "cobot1")["members"], 15, "Bob to leave")
        # ... and changes the robot's topics
        topics = browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .topics-form input")
        topics.clear()
        topics.send_keys("people")
        browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .topics-form button").click()
        _until(lambda: browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .topics-form input")
               .get_attribute("value") == "people", 15, "the new topics to show")
        members = _until(lambda: [e.get_attribute("data-id") for e in browser.find_elements(
            By.CSS_SELECTOR, "#robot-cobot1 tr.member")] if len(browser.find_elements(
                By.CSS_SELECTOR, "#robot-cobot1 tr.member")) == 2 else None, 15, "the page")
        assert sorted(members) == ["anna", "eve"]
        browser.save_screenshot(str(ARTIFACTS / "guide_interface_after_commands.png"))
    finally:
        browser.quit()
    state = json.load(urllib.request.urlopen(url + "api/state", timeout=5))
    assert [c["command"] for c in state["commands"]] == ["admit", "remove", "set_topics"]
