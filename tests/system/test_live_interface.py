"""``make demo DEMO_ARGS=--stay`` as a person runs it from their own shell: the robots run
in a private network namespace of their own (launch_scripts/isolated, nested in the test's),
the day ends and they stay up; the page is relayed to the loopback of the network the demo
was started from, here the test's, where the real browser logs in and sees the robots;
Ctrl-C ends it all and writes the day's results."""
import json
import os
import re
import signal
import socket
import sys
import time
from pathlib import Path

import yaml

from mrtm.launch import ManagedProcess
from mrtm.launch.browser import chromium, log_in
from mrtm.launch.netns import kill_netns, netns_inode

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "results" / "test-artifacts"
DAY = {"time_scale": 120, "content_seed": 3,
       "guides": {"cobot1": {"topics": ["research", "people"], "start": "Elevator-1"},
                  "cobot2": {"topics": ["architecture", "history"], "start": "Elevator-1"}},
       "day": [{"at": 0, "visitor": {"id": "bob", "name": "Bob", "wants": "visit",
                                     "person": "reid", "escort": False}},
               {"at": 1, "tour": [{"id": "anna", "name": "Anna", "interests": ["research"]},
                                  {"id": "carl", "name": "Carl",
                                   "interests": ["architecture"]}]}]}


def _refused(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=2).close()
    except ConnectionRefusedError:
        return True
    return False


def test_the_demo_stays_up_and_its_page_opens_in_the_users_browser(tmp_path, isolated):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
    day, out = tmp_path / "day.yaml", tmp_path / "demo"
    day.write_text(yaml.safe_dump(DAY))
    env = {k: v for k, v in os.environ.items() if k != "MRTM_ISOLATED"}   # as from a shell
    demo = ManagedProcess([ROOT / "launch_scripts/isolated", sys.executable, "-m",
                           "mrtm.demo.run", "--visitors", day, "--out", out, "--port", "0",
                           "--host-port", "0", "--stay", "--max-seconds", "40"],
                          tmp_path / "demo.log", env=env, cwd=ROOT).start()
    robots_netns = None
    try:
        demo.wait_for_output("until Ctrl-C", timeout=200)
        robots_netns = netns_inode(demo.pid)
        assert robots_netns != netns_inode(os.getpid()), "the robots run in the test's network"
        url = re.search(r"stay up at (http://\S+) until", demo.output()).group(1)
        inside = re.search(r"guide interface on http://127\.0\.0\.1:(\d+)/",
                           (out / "logs" / "guide-interface.log").read_text()).group(1)
        if int(inside) != int(url.rsplit(":", 1)[1].strip("/")):
            assert _refused(int(inside)), "the interface itself is reachable out here"
        assert f"watch it at {url}" in demo.output()       # printed when the robots came up
        browser = chromium(size=(1280, 1000))
        try:
            log_in(browser, url, out / "operator.key")
            # read in one script: the live page re-renders under a slower reader
            WebDriverWait(browser, 20).until(
                lambda b: {"cobot1", "cobot2"} <= set(b.execute_script(
                    "return [...document.querySelectorAll('.robot-marker')]"
                    ".map(m => m.dataset.robot)"))
                and b.find_elements(By.ID, "robot-cobot1")
                and b.find_elements(By.ID, "robot-cobot2"),
                message="the robots on the page")
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            browser.save_screenshot(str(ARTIFACTS / "live_interface.png"))
        finally:
            browser.quit()
        assert demo.alive(), "the demo ended by itself with --stay"
        time.sleep(1.0)
        assert demo.stop(sig=signal.SIGINT, grace=60) == 0, demo.output()[-3000:]
    finally:
        demo.stop()
        if robots_netns is not None:
            kill_netns(robots_netns)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["visitors"] == 3 and summary["participants_lost"] == 0
    assert summary["reception"][0]["office"] == "Office-3001"
    assert "the day is over" in demo.output()
