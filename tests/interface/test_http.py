"""The interface as its console script runs it, asked over raw HTTP(S) with the headers a
browser, a script or an attacker sends: what it refuses, and what reaches the team bus
(a real, signed LCM bus in this test's network namespace)."""
import http.client
import json
import os
import ssl
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlencode

import pytest

from mrtm.security.keys import generate_key
from mrtm.interface.guard import SECURITY_HEADERS
from mrtm.teambus import channels
from mrtm.wire import collab_codec
from mrtm.wire.opener import open_team_bus

ROOT = Path(__file__).resolve().parents[2]
UI = ROOT / ".venv/bin/mrtm-guide-interface"
COMMAND = json.dumps({"robot": "cobot1", "command": "remove", "participant": {"id": "bob"}})
CHUNKED = object()
SAME_ORIGIN = {"Sec-Fetch-Site": "same-origin", "Sec-Fetch-Mode": "cors"}


@dataclass
class Served:
    proc: object
    port: int
    secret: str
    commands: list = field(default_factory=list)     # guide commands heard on the bus
    context: ssl.SSLContext | None = None

    @property
    def origin(self) -> str:
        return f"{'https' if self.context else 'http'}://127.0.0.1:{self.port}"

    def ask(self, method, path, headers=None, body=None):
        """``(status, headers, body)``; the Host header is 127.0.0.1:port unless given."""
        conn = (http.client.HTTPSConnection("127.0.0.1", self.port, timeout=10,
                                            context=self.context) if self.context
                else http.client.HTTPConnection("127.0.0.1", self.port, timeout=10))
        try:
            try:
                conn.request(method, path, body=body, headers=headers or {})
            except (BrokenPipeError, ConnectionResetError):
                pass    # refused before the body was read (411): the answer is there
            res = conn.getresponse()
            return res.status, res.headers, res.read()
        finally:
            conn.close()

    def bearer(self, **more):
        return {"Authorization": f"Bearer {self.secret}", **more}

    def login(self) -> str:
        """A session cookie, as the login page's form gets one."""
        status, headers, _ = self.ask("POST", "/login", {
            "Origin": self.origin, "Content-Type": "application/x-www-form-urlencoded",
            "Sec-Fetch-Site": "same-origin", "Sec-Fetch-Mode": "navigate"},
            urlencode({"secret": self.secret}))
        assert status == 303 and headers["Location"] == "/", status
        return headers["Set-Cookie"]


def _serve(processes, lcm_url, tmp_path, *args) -> Served:
    key, secret = tmp_path / "team.key", tmp_path / "operator.key"
    for path in (key, secret):
        if not path.exists():
            generate_key(path)
    proc = processes.start([UI, "--bus", lcm_url, "--key", key, "--operator-secret", secret,
                            "--port", "0", *args], ready="guide interface on",
                           name="guide-interface")
    url = next(w for w in proc.output().split() if "://" in w)
    return Served(proc, int(url.rstrip("/").rsplit(":", 1)[1]), secret.read_text().strip())


@pytest.fixture
def served(processes, lcm_url, tmp_path):
    s = _serve(processes, lcm_url, tmp_path)
    bus = open_team_bus(lcm_url, "test-listener", str(tmp_path / "team.key")).transport
    bus.subscribe(channels.COMMAND_PREFIX.replace(".", r"\.") + ".*",
                  lambda channel, data: s.commands.append(collab_codec.decode_command(data)))
    yield s
    bus.close()


def _until(cond, timeout=5.0):
    end = time.monotonic() + timeout
    while not cond() and time.monotonic() < end:
        time.sleep(0.05)
    return cond()


def test_every_answer_forbids_framing_and_sniffing(served):
    answers = [served.ask("GET", "/login"), served.ask("GET", "/api/state"),
               served.ask("GET", "/nowhere", served.bearer()),
               served.ask("GET", "/", {"Host": "evil.example"}),
               served.ask("HEAD", "/"),                                # http.server's own 501
               served.ask("GET", "/api/state", served.bearer())]
    assert [a[0] for a in answers] == [200, 401, 404, 400, 501, 200]
    for _, headers, _ in answers:
        for name, value in SECURITY_HEADERS:
            assert headers[name] == value
        assert headers["Server"] == "mrtm-guide-interface"


def test_nothing_but_the_login_page_without_the_secret(served):
    status, headers, _ = served.ask("GET", "/")
    assert status == 303 and headers["Location"] == "/login"
    for path in ("/api/state", "/api/floors", "/page.js"):
        status, headers, body = served.ask("GET", path)
        assert status == 401 and "Bearer" in headers["WWW-Authenticate"]
        assert list(json.loads(body)) == ["error"]
    status, _, body = served.ask("GET", "/api/state", {"Authorization": "Bearer " + "0" * 64})
    assert status == 401 and b"not the operator secret" in body
    status, _, body = served.ask("GET", "/api/state", {"Cookie": "mrtm_session=forged"})
    assert status == 401
    assert served.ask("GET", "/login")[0] == 200 and served.ask("GET", "/style.css")[0] == 200
    assert served.ask("POST", "/api/command", {"Content-Type": "application/json"},
                      COMMAND)[0] == 403                                 # and no Origin
    time.sleep(0.3)
    assert served.commands == []


def test_a_script_with_the_bearer_token_reaches_the_guide(served):
    status, _, body = served.ask("GET", "/api/state", served.bearer())
    assert status == 200 and json.loads(body) == {"robots": [], "tours": [], "commands": [],
                                                  "bookings": []}
    status, _, body = served.ask("POST", "/api/command",
                                 served.bearer(**{"Content-Type": "application/json"}), COMMAND)
    assert status == 200, body
    assert _until(lambda: served.commands)
    cmd, = served.commands
    assert (cmd.robot, cmd.command, cmd.participant.id) == ("cobot1", "remove", "bob")


def test_a_visitor_for_a_guide_that_is_not_there_is_a_clear_refusal(served):
    post = served.bearer(**{"Content-Type": "application/json"})
    admit = json.dumps({"robot": "cobot1", "command": "admit",
                        "participant": {"name": "Eve", "interests": "people", "consent": True}})
    status, _, body = served.ask("POST", "/api/command", post, admit)
    assert status == 409 and json.loads(body) == {"error": "NotFound: no guide cobot1 is on "
                                                            "the team"}
    # pictures are the operators' too, and one the interface does not hold is not found
    assert served.ask("GET", "/api/picture?key=0123abcd")[0] == 401
    status, headers, _ = served.ask("GET", "/api/picture?key=0123abcd", served.bearer())
    assert status == 404
    assert json.loads(served.ask("GET", "/api/state", served.bearer())[2])["commands"] == []


@pytest.mark.parametrize("headers, body, status, why", [
    ({"Content-Type": "text/plain"}, COMMAND, 415, b"application/json"),
    ({}, COMMAND, 415, b"not missing"),
    ({"Content-Type": "application/x-www-form-urlencoded"}, COMMAND, 415, b"Content-Type"),
    ({"Content-Type": "application/json"}, "[" * 100_000, 413, b"over 65536"),
    ({"Content-Type": "application/json"}, CHUNKED, 411, b"chunked"),
    ({"Content-Type": "application/json"}, "[" * 30_000 + "]" * 30_000, 400, b"error"),
    ({"Content-Type": "application/json"}, "{" * 30_000, 400, b"error"),
    ({"Content-Type": "application/json"}, "{\"robot\": ", 400, b"error"),
    ({"Content-Type": "application/json", "Host": "rebind.example"}, COMMAND, 400,
     b"not a name of this site"),
    ({"Content-Type": "application/json", "Origin": "http://127.0.0.1:1"}, COMMAND, 403,
     b"not this site"),
    ({"Content-Type": "application/json", "Sec-Fetch-Site": "same-site",
      "Sec-Fetch-Mode": "no-cors"}, COMMAND, 403, b"another site's page"),
])
def test_refused_commands_never_reach_the_bus(served, headers, body, status, why):
    if body is CHUNKED:                       # http.client sends an iterable chunked
        body = iter([COMMAND.encode()])
    got = served.ask("POST", "/api/command", served.bearer(**headers), body)
    assert got[0] == status and why in got[2], got
    assert served.ask("GET", "/api/state", served.bearer())[0] == 200   # still serving
    time.sleep(0.3)
    assert served.commands == []
    assert json.loads(served.ask("GET", "/api/state", served.bearer())[2])["commands"] == []


def test_a_browser_session_posts_only_from_this_site(served):
    cookie = served.login()
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie and "Secure" not in cookie
    session = {"Cookie": cookie.split(";")[0]}
    assert served.ask("GET", "/api/state", {**session, **SAME_ORIGIN})[0] == 200
    assert served.ask("GET", "/", session)[0] == 200
    post = {**session, **SAME_ORIGIN, "Content-Type": "application/json"}
    assert served.ask("POST", "/api/command", {**post, "Origin": served.origin}, COMMAND)[0] == 200
    assert _until(lambda: len(served.commands) == 1)
    # the cookie alone is not enough: without Origin, or from another port of this host
    assert served.ask("POST", "/api/command", post, COMMAND)[0] == 403
    other = f"http://127.0.0.1:{served.port + 1}"
    assert served.ask("POST", "/api/command", {**post, "Origin": other}, COMMAND)[0] == 403
    assert served.ask("GET", "/api/state", {**session, "Origin": other})[0] == 403
    # a login needs this site's Origin too; logging out ends the session
    assert served.ask("POST", "/login", {"Content-Type": "application/x-www-form-urlencoded"},
                      urlencode({"secret": served.secret}))[0] == 403
    status, headers, _ = served.ask("POST", "/logout", {
        **session, "Origin": served.origin, "Content-Type": "application/x-www-form-urlencoded"},
        "")
    assert status == 303 and "Max-Age=0" in headers["Set-Cookie"]
    assert served.ask("GET", "/api/state", session)[0] == 401
    time.sleep(0.3)
    assert len(served.commands) == 1


def test_tls(processes, lcm_url, tmp_path):
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt",
                    "ec_paramgen_curve:prime256v1", "-nodes", "-days", "1",
                    "-subj", "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost",
                    "-keyout", key, "-out", cert], check=True, capture_output=True)
    s = _serve(processes, lcm_url, tmp_path, "--tls-cert", cert, "--tls-key", key)
    assert f"guide interface on https://127.0.0.1:{s.port}/" in s.proc.output()
    s.context = ssl.create_default_context(cafile=str(cert))
    assert s.ask("GET", "/login")[0] == 200
    cookie = s.login()
    assert cookie.startswith("__Host-mrtm_session=") and "; Secure" in cookie
    assert s.ask("GET", "/api/state", {"Cookie": cookie.split(";")[0]})[0] == 200
    assert s.ask("GET", "/api/state", s.bearer())[0] == 200
    plain = Served(s.proc, s.port, s.secret)                     # HTTP to the HTTPS port
    with pytest.raises((http.client.HTTPException, ConnectionError)):
        plain.ask("GET", "/api/state", s.bearer())
    assert s.ask("GET", "/api/state", s.bearer())[0] == 200     # and it still serves


def _start(lcm_url, tmp_path, *args):
    return subprocess.run([UI, "--bus", lcm_url, "--operator-secret", tmp_path / "operator.key",
                           "--port", "0", *args], capture_output=True, text=True, timeout=20,
                          env=dict(os.environ, PYTHONUNBUFFERED="1"))


def test_beyond_loopback_it_needs_tls_or_a_trusted_network(processes, lcm_url, tmp_path):
    generate_key(tmp_path / "operator.key")
    run = _start(lcm_url, tmp_path, "--host", "0.0.0.0", "--server-name", "guides.test")
    assert run.returncode == 2 and "--trusted-network" in run.stderr and "--tls-cert" in run.stderr
    run = _start(lcm_url, tmp_path, "--host", "0.0.0.0", "--trusted-network")
    assert run.returncode == 2 and "--server-name" in run.stderr
    # in this test's own network namespace, all addresses are loopback's
    s = _serve(processes, lcm_url, tmp_path, "--host", "0.0.0.0", "--trusted-network",
               "--server-name", "guides.test")
    assert f"http://guides.test:{s.port}/" in s.proc.output()
    for host, status in (("guides.test", 200), (f"guides.test:{s.port}", 200),
                         ("127.0.0.1", 200), ("evil.test", 400)):
        assert s.ask("GET", "/api/state", s.bearer(Host=host))[0] == status, host


def test_an_unsafe_or_missing_secret_stops_it_before_it_serves(lcm_url, tmp_path):
    run = _start(lcm_url, tmp_path)
    assert run.returncode == 2 and "operator secret file" in run.stderr
    assert "mrtm-keygen" in run.stderr
    generate_key(tmp_path / "operator.key")
    os.chmod(tmp_path / "operator.key", 0o640 | 0o004)
    run = _start(lcm_url, tmp_path)
    assert run.returncode == 2 and "chmod 600" in run.stderr
    run = subprocess.run([sys.executable, "-m", "mrtm.interface.server", "--bus", lcm_url],
                         capture_output=True, text=True, timeout=20)
    assert run.returncode == 2 and "--operator-secret" in run.stderr


def test_a_hostile_picture_from_the_bus_is_refused_and_pictures_are_only_images(
        served, lcm_url, tmp_path):
    from mrtm.collab.status import GuideStatus, Member, Picture
    from mrtm.visitor_profile import avatar
    from mrtm.wire.listeners import GuideLink

    bus = open_team_bus(lcm_url, "cobot1", str(tmp_path / "team.key"))
    other = open_team_bus(lcm_url, "cobot2", str(tmp_path / "team.key"))
    link = GuideLink(bus.transport, "cobot1", bus.sealer)
    group = tuple(Member(f"v-{k}", interests=("research",), picture=k)
                  for k in ("k-evil", "k-good", "k-stolen"))
    evil = ("data:text/html\r\nX-Injected: 1\r\n\r\n<script>fetch('/api/command')</script>"
            ";base64,PHN2Zz4=")
    try:
        def publish(robot, key, data, via=bus):
            via.transport.publish(channels.RECORD, collab_codec.encode_record(
                Picture(robot, key, data), via.sealer))

        def picture(key):
            return served.ask("GET", f"/api/picture?key={key}", served.bearer())

        link.publish(GuideStatus("cobot1", group=group))
        assert _until(lambda: json.loads(served.ask("GET", "/api/state", served.bearer())[2])
                      ["robots"])
        for _ in range(3):      # the page asks once a second; answer whatever it asked
            publish("cobot1", "k-evil", evil)
            publish("cobot1", "k-good", avatar("v-k-good", "Ana"))
            publish("cobot2", "k-stolen", avatar("v-k-stolen", "Bo"), other)  # not its guide
            time.sleep(0.4)
        assert _until(lambda: picture("k-good")[0] == 200)
        status, headers, body = picture("k-good")
        assert headers["Content-Type"] == "image/svg+xml" and body.startswith(b"<svg")
        assert headers["Content-Security-Policy"] == "sandbox"
        for key in ("k-evil", "k-stolen"):
            status, headers, body = picture(key)
            assert status == 404 and "X-Injected" not in headers, key
            assert headers["Content-Type"] == "application/json"
    finally:
        bus.transport.close()
        other.transport.close()


def test_no_header_value_with_a_line_break_is_ever_written():
    from mrtm.interface.auth import OperatorSecret
    from mrtm.interface.options import ServeOptions
    from mrtm.interface.web import make_handler

    class Ui:
        view = None
    handler = make_handler(Ui(), ServeOptions("unused"), OperatorSecret(b"\0" * 32))
    h = handler.__new__(handler)
    h.request_version, h._headers_buffer = "HTTP/1.1", []
    for value in ("text/html\r\nX-Injected: 1", "a\nb", "a\0b"):
        with pytest.raises(ValueError, match="CR, LF or NUL"):
            h.send_header("Content-Type", value)
    h.send_header("Content-Type", "image/png")
    assert h._headers_buffer == [b"Content-Type: image/png\r\n"]


def test_the_state_is_valid_json_whatever_numbers_it_holds():
    from mrtm.interface.web import _finite
    state = {"robots": [{"x": float("nan"), "y": float("inf"), "floor": 7,
                         "coverage": [0.5, float("-inf")]}]}
    text = json.dumps(_finite(state), allow_nan=False)
    assert json.loads(text) == {"robots": [{"x": None, "y": None, "floor": 7,
                                            "coverage": [0.5, None]}]}


def test_connections_are_bounded_in_number_and_in_time():
    import socket
    import threading
    from http.server import BaseHTTPRequestHandler

    from mrtm.interface.options import ServeOptions
    from mrtm.interface.web import InterfaceServer

    class Hello(BaseHTTPRequestHandler):
        def do_GET(self):
            self.send_response(200)
            self.send_header("Content-Length", "2")
            self.end_headers()
            self.wfile.write(b"ok")

        def log_message(self, *args):
            pass

    server = InterfaceServer(ServeOptions("unused", port=0), Hello, deadline_s=1.0,
                             max_connections=2)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    port = server.server_address[1]

    def connect():
        s = socket.create_connection(("127.0.0.1", port), timeout=5)
        s.sendall(b"GET / HTTP/1.0\r\n")            # a request line, then a trickle
        return s
    try:
        held = [connect(), connect()]
        time.sleep(0.3)
        third = connect()
        assert third.recv(100) == b""                # closed at once: two are served
        t0 = time.monotonic()
        for s in held:                               # each trickling a byte at a time
            s.sendall(b"X")
        for s in held:
            try:
                while s.recv(100):
                    pass
            except OSError:
                pass
        assert time.monotonic() - t0 < 3.0           # cut at their deadline

        def fresh() -> bytes:
            s = socket.create_connection(("127.0.0.1", port), timeout=5)
            s.sendall(b"GET / HTTP/1.0\r\n\r\n")
            answer = b""                             # headers and body may come apart
            while chunk := s.recv(1000):
                answer += chunk
            s.close()
            return answer
        # The client sees the cut before the handler's thread has ended and given its
        # slot back, so a loaded machine may refuse the first fresh connection.
        t1 = time.monotonic()
        while not (answer := fresh()).endswith(b"ok") and time.monotonic() - t1 < 2.0:
            time.sleep(0.05)
        assert answer.endswith(b"ok")                # and the slots are free again
    finally:
        server.shutdown()
        server.server_close()
