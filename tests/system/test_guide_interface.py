"""The Robot Guide Interface in headless Chromium (Debian's chromium, driven by Selenium):
an operator logs in, sees a running guide live, adds a visitor to its tour and sees their
picture, the tours given and what each participant heard, and their changes reach it;
another site's page and a DNS-rebinding page get nothing and change nothing; the login
needs the secret."""
import json
import subprocess
import threading
import time
import urllib.error
import urllib.request
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import yaml

from mrtm.security.keys import generate_key
from mrtm.teambus import channels
from mrtm.wire.opener import open_team_bus
from mrtm.launch.browser import chromium, log_in

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "results" / "test-artifacts"
CONTENT = ROOT / "tests/tour/two_guides.ttl"
GROUP = [{"id": "anna", "name": "Anna", "age": 34, "origin": "Spain", "interests": ["research"]},
         {"id": "bob", "name": "Bob", "interests": ["architecture"]}]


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


def _act(action, what, timeout=10.0):
    """Run a browser action again when the live page re-rendered under it."""
    from selenium.common.exceptions import (ElementNotInteractableException,
                                            NoSuchElementException,
                                            StaleElementReferenceException)
    end = time.monotonic() + timeout
    while True:
        try:
            return action()
        except (StaleElementReferenceException, NoSuchElementException,
                ElementNotInteractableException):   # (chromedriver's word for a detached one)
            if time.monotonic() > end:
                raise AssertionError(f"timed out: {what}") from None
            time.sleep(0.1)


def _guide(d):
    """cobot1 with a running tour guide whose group is Anna and Bob."""
    group = d.tmp / "group.yaml"
    group.write_text(yaml.safe_dump({"participants": GROUP}))
    d.cobot("cobot1", time_scale=5.0, start_place="Elevator-7", guide=True, content=CONTENT,
            group=group, topics="[research, people]", services=[
                "tour_guide/report", "mrtm/TourGuide/startTour"],
            params={"tour_guide": {"exchange_on": "never"}})


def _book_tour(core, robot):
    """A tour of ``robot`` from now, booked on its own MRTM (as an app on the robot)."""
    now = int(time.time())
    run = subprocess.run(["rosservice", "call", f"/{robot}/mrtm/TourGuide/startTour",
                          f"{{startPlace: Elevator-7, start: {{secs: {now}, nsecs: 0}}, "
                          f"end: {{secs: {now + 3600}, nsecs: 0}}}}"], env=core.env,
                         capture_output=True, text=True, timeout=30)
    reply = yaml.safe_load(run.stdout)
    assert reply["success"], run.stdout + run.stderr
    return reply["taskId"]


def _interface(processes, team_bus, key_file, folder):
    """The interface as its console script runs; ``(process, url, operator secret file)``."""
    secret = folder / "operator.key"
    generate_key(secret)
    ui = processes.start([ROOT / ".venv/bin/mrtm-guide-interface", "--bus", team_bus,
                          "--key", key_file, "--operator-secret", secret, "--port", "0"],
                         ready="guide interface on", name="guide-interface")
    return ui, next(w for w in ui.output().split() if w.startswith("http://")), secret


def _api(url, path, secret=None, timeout=5):
    """``(status, JSON body)`` of a GET, with the bearer token when ``secret`` is given."""
    headers = {"Authorization": f"Bearer {secret.read_text().strip()}"} if secret else {}
    try:
        with urllib.request.urlopen(urllib.request.Request(url + path, headers=headers),
                                    timeout=timeout) as res:
            return res.status, json.load(res)
    except urllib.error.HTTPError as exc:
        return exc.code, json.load(exc)


def test_guide_interface_shows_the_guide_and_its_commands_reach_it(deployment, processes):
    from selenium.webdriver.common.by import By
    d = deployment
    _guide(d)
    _, url, secret = _interface(processes, d.team_bus, d.key_file, d.tmp)
    browser = chromium()
    try:
        log_in(browser, url, secret)
        _until(lambda: browser.find_element(By.ID, "robot-cobot1"), 20, "cobot1's card")
        try:
            _until(lambda: len(browser.find_elements(By.CSS_SELECTOR,
                                                     "#robot-cobot1 tr.member")) == 2,
                   20, "two members")
        except AssertionError:
            raise AssertionError(_api(url, "api/state", secret))
        row = _act(lambda: browser.find_element(
            By.CSS_SELECTOR, "#robot-cobot1 tr.member[data-id=anna]").text, "Anna's row")
        assert "Spain" in row and "34" in row and "research" in row
        assert browser.find_elements(By.CSS_SELECTOR, ".robot-marker[data-robot=cobot1]")
        # the tour goes on live: tours given and Anna's coverage grow
        _until(lambda: int(browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .told").text) > 0,
               30, "tours given to rise")
        _until(lambda: browser.find_element(
            By.CSS_SELECTOR, "#robot-cobot1 tr.member[data-id=anna] .coverage").text != "0%",
            30, "Anna's coverage to rise")
        # the tours given, live: each item with its time, place, topic, who heard it
        tours = _until(lambda: browser.execute_script(
            "return [...document.querySelectorAll('#tours tr.tour')].map(r => [...r.cells]"
            ".map(c => c.textContent))"), 20, "the tours given")
        when, robot, place, topic, item, heard_by = tours[-1]      # the first told
        assert robot == "cobot1" and topic == "research" and place.startswith("Office-7")
        assert item == "lab_intro" and "Anna" in heard_by and len(when) == 8

        # the operator adds a participant to the tour the guide holds ...
        task = _book_tour(d.roscore, "cobot1")
        _until(lambda: task in browser.find_element(By.CSS_SELECTOR,
                                                    "#robot-cobot1 .admit-form").text,
               15, "the form for the booked tour")

        def admit():
            form = browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .admit-form")
            for name, text in (("name", "Eve"), ("age", "29"), ("interests", "people")):
                field = form.find_element(By.NAME, name)
                field.clear()
                field.send_keys(text)
            form.find_element(By.NAME, "consent").click()
            form.find_element(By.TAG_NAME, "button").click()
        _act(admit, "the admit form")
        eve = _until(lambda: [m for m in _report(d.roscore, "cobot1")["members"]
                              if m not in ("anna", "bob")], 15, "Eve to join")[0]
        assert eve.startswith("v-")                     # a pseudonym, made by the interface
        # ... and sees her picture (the avatar drawn for her, as the guide holds it) and,
        # as the tour goes on, what she has heard
        row = f"#robot-cobot1 tr.member[data-id={eve}]"
        _until(lambda: browser.execute_script(
            f"const i = document.querySelector('{row} img.picture');"
            "return i && i.complete && i.naturalWidth > 0"), 20, "Eve's picture")
        assert "Eve" in _act(lambda: browser.find_element(By.CSS_SELECTOR, row).text, "Eve")
        _until(lambda: int(browser.find_element(By.CSS_SELECTOR, f"{row} .heard").text) > 0,
               40, "Eve to hear something")
        _until(lambda: any("Eve" in t[5] for t in browser.execute_script(
            "return [...document.querySelectorAll('#tours tr.tour')].map(r => [...r.cells]"
            ".map(c => c.textContent))")), 10, "Eve among who heard an item")
        assert not browser.find_elements(By.CSS_SELECTOR,
                                         "#robot-cobot1 tr.member[data-id=anna] img")
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        browser.save_screenshot(str(ARTIFACTS / "guide_interface.png"))
        # ... removes one ...
        _act(lambda: browser.find_element(
            By.CSS_SELECTOR, "#robot-cobot1 button.remove[data-id=bob]").click(), "Bob's row")
        _until(lambda: "bob" not in _report(d.roscore, "cobot1")["members"], 15, "Bob to leave")

        # ... and changes the robot's topics
        def set_topics():
            from selenium.webdriver.common.keys import Keys
            topics = browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .topics-form input")
            # typed over, as a person does: WebDriver's clear() leaves the field without the
            # focus, and the live page may then redraw the card before the keys arrive
            topics.send_keys(Keys.CONTROL, "a")
            topics.send_keys("people")
            browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .topics-form button").click()
        _act(set_topics, "the topics form")
        _until(lambda: browser.find_element(By.CSS_SELECTOR, "#robot-cobot1 .topics-form input")
               .get_attribute("value") == "people", 15, "the new topics to show")
        members = _until(lambda: [e.get_attribute("data-id") for e in browser.find_elements(
            By.CSS_SELECTOR, "#robot-cobot1 tr.member")] if len(browser.find_elements(
                By.CSS_SELECTOR, "#robot-cobot1 tr.member")) == 2 else None, 15, "the page")
        assert sorted(members) == ["anna", eve]
        browser.save_screenshot(str(ARTIFACTS / "guide_interface_after_commands.png"))
    finally:
        browser.quit()
    status, state = _api(url, "api/state", secret)
    assert status == 200
    assert [c["command"] for c in state["commands"]] == ["admit", "remove", "set_topics"]


#: Another site's page, open in the operator's logged-in browser: a cross-site POST that
#: needs no preflight (fetch with text/plain, and a form posting text/plain that reads as
#: JSON), and a read of the visitors' profiles.
ATTACK = """<!doctype html><html><body><h1>another site</h1>
<iframe name="sink"></iframe>
<form id="csrf" method="POST" action="UI/api/command" enctype="text/plain" target="sink">
<input type="hidden" name='{"robot": "cobot1", "command": "remove", "participant": {"id": "bob"}, "x": "' value='"}'>
</form>
<script>
window.results = {};
fetch("UI/api/command", {method: "POST", mode: "no-cors", credentials: "include",
      headers: {"Content-Type": "text/plain"},
      body: JSON.stringify({robot: "cobot1", command: "remove", participant: {id: "anna"}})})
  .then(r => results.post = "sent, " + r.type, e => results.post = "failed: " + e);
fetch("UI/api/state", {credentials: "include"}).then(r => r.text())
  .then(t => results.state = t, e => results.state = "failed: " + e);
document.getElementById("csrf").submit();
</script></body></html>
"""


def _other_site(folder: Path, ui_url: str) -> ThreadingHTTPServer:
    """A second web server, on another port of this host: another origin (same site)."""
    folder.mkdir()
    (folder / "index.html").write_text(ATTACK.replace("UI/", ui_url))
    server = ThreadingHTTPServer(("127.0.0.1", 0), partial(SimpleHTTPRequestHandler,
                                                           directory=str(folder)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def _statuses(browser, url, but_of: str = "") -> list[tuple[str, int]]:
    """Every answer the browser got from ``url``, as DevTools saw it (also those it kept
    from the page): ``(method path, status)``; with ``but_of``, not the requests the page
    at that address made itself (its polls), only navigations to it and others' requests."""
    requests, statuses = {}, {}
    for entry in browser.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        params = msg.get("params", {})
        if but_of and params.get("documentURL") == but_of and params.get("type") != "Document":
            continue
        if msg["method"] == "Network.requestWillBeSent":
            requests[params["requestId"]] = (params["request"]["method"],
                                             params["request"]["url"])
        elif msg["method"] == "Network.responseReceivedExtraInfo":
            statuses[params["requestId"]] = params["statusCode"]
    return [(f"{method} {where[len(url) - 1:]}", statuses[rid])
            for rid, (method, where) in requests.items()
            if where.startswith(url) and rid in statuses]


def test_another_sites_page_and_a_rebinding_page_are_refused(deployment, processes):
    from selenium.webdriver.common.by import By
    d = deployment
    _guide(d)
    ui, url, secret = _interface(processes, d.team_bus, d.key_file, d.tmp)
    port = int(url.rstrip("/").rsplit(":", 1)[1])
    commands = []                         # every guide command on the team bus
    bus = open_team_bus(d.team_bus, "test-listener", str(d.key_file)).transport
    bus.subscribe(channels.COMMAND_PREFIX.replace(".", r"\.") + ".*",
                  lambda channel, data: commands.append(channel))
    other = _other_site(d.tmp / "other-site", url)
    browser = chromium("--host-resolver-rules=MAP rebind.test 127.0.0.1",
                       "--disable-features=HttpsUpgrades", network_log=True)
    try:
        log_in(browser, url, secret)      # the operator is logged in: the cookie is there
        _until(lambda: browser.find_elements(By.CSS_SELECTOR, "#robot-cobot1 tr.member"),
               30, "the guide's group on the page")
        browser.get_log("performance")

        browser.get(f"http://127.0.0.1:{other.server_port}/")
        results = _until(lambda: (lambda r: r if len(r) == 2 else None)(
            browser.execute_script("return window.results")), 15, "the other site's requests")
        assert results["state"].startswith("failed"), results       # nothing to read ...
        time.sleep(1.0)
        # (the operator's own page may have polled once more as the browser left it)
        answers = _statuses(browser, url, but_of=url)
        # ... and the server refused all three: the browser's own record of the answers
        assert sorted(answers) == [("GET /api/state", 403), ("POST /api/command", 403),
                                   ("POST /api/command", 403)], answers
        log = ui.output()
        assert log.count("refused POST '/api/command'") == 2
        assert "refused GET '/api/state'" in log

        # a DNS-rebinding page: this server under the attacker's name
        browser.get(f"http://rebind.test:{port}/api/state")
        assert "not a name of this site" in browser.page_source
        assert "Spain" not in browser.page_source
        assert ("GET /api/state", 400) in _statuses(browser, f"http://rebind.test:{port}/")

        # nothing reached the bus or the guide: the group is unchanged
        time.sleep(1.0)
        assert commands == []
        assert sorted(_report(d.roscore, "cobot1")["members"]) == ["anna", "bob"]
        assert _api(url, "api/state", secret)[1]["commands"] == []

        # the same browser's operator page still works, and this listener hears it
        browser.get(url)
        _act(lambda: browser.find_element(
            By.CSS_SELECTOR, "#robot-cobot1 button.remove[data-id=bob]").click(), "Bob's row")
        _until(lambda: "bob" not in _report(d.roscore, "cobot1")["members"], 15, "Bob to leave")
        assert commands == ["MRTM_GUIDE_CMD.cobot1"]
    finally:
        browser.quit()
        other.shutdown()
        bus.close()


def test_the_login_needs_the_operator_secret(processes, lcm_url, tmp_path):
    from selenium.webdriver.common.by import By
    key, wrong = tmp_path / "team.key", tmp_path / "wrong"
    for path in (key, wrong):
        generate_key(path)
    _, url, secret = _interface(processes, lcm_url, key, tmp_path)
    status, body = _api(url, "api/state")
    assert status == 401 and "robots" not in body

    def try_secret(browser, text):
        browser.get(url + "login")
        browser.find_element(By.ID, "secret").send_keys(text)
        # the answer is a new document: the mark set on this one is gone from it (Selenium's
        # staleness_of raced the navigation: chromedriver's "Node ... does not belong to the
        # document" is not a StaleElementReferenceException)
        browser.execute_script("window.mrtmAsked = true")
        browser.find_element(By.ID, "login").click()
        _until(lambda: browser.execute_script(
            "return window.mrtmAsked === undefined && document.readyState === 'complete'"),
            30, "the answer to the login")
        return _act(lambda: browser.find_element(By.ID, "message").text, "the answer")

    browser = chromium()
    try:
        browser.get(url)                                   # no session: the login page
        assert browser.current_url == url + "login"
        first_wrong = time.monotonic()
        assert try_secret(browser, wrong.read_text().strip()) == \
            "That is not the operator secret."
        assert browser.get_cookies() == []
        browser.get(url + "api/state")
        assert "log in first" in browser.page_source and "robots" not in browser.page_source

        log_in(browser, url, secret)
        cookie, = browser.get_cookies()
        assert cookie["name"] == "mrtm_session" and cookie["httpOnly"] is True
        assert cookie["sameSite"] == "Strict" and cookie["secure"] is False   # plain HTTP
        assert browser.execute_script("return document.cookie") == ""        # HttpOnly
        _until(lambda: browser.find_element(By.ID, "status").text.endswith("live"), 10,
               "the page to poll /api/state")
        browser.find_element(By.ID, "logout").click()
        _until(lambda: browser.current_url == url + "login", 10, "the login page")
        browser.get(url + "api/state")
        assert "log in first" in browser.page_source

        # five wrong secrets in a row from one address, then a wrong one must wait; the
        # right one is never refused (behind a relay every operator has one address)
        for _ in range(4):
            assert try_secret(browser, "not it") == "That is not the operator secret."
        # the limiter gives a try back every 12 s (auth.LoginLimiter): a loaded machine may
        # take that long over the tries above, and each try given back is answered once more
        answers = []
        while not (answers and answers[-1].startswith("Too many failed logins")):
            assert len(answers) <= (time.monotonic() - first_wrong) / 12.0, answers
            answers.append(try_secret(browser, "not it"))
        assert set(answers[:-1]) <= {"That is not the operator secret."}
        assert _api(url, "api/state", wrong)[0] == 429
        assert _api(url, "api/state", secret)[0] == 200
    finally:
        browser.quit()
