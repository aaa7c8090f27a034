"""The Robot Guide Interface over HTTP (the standard library's http.server; TLS from ssl).

Every request passes ``guard``'s checks (Host, fetch metadata, Origin, body) and, but for
the login page and its stylesheet, must come from an operator (``auth``): a session cookie
from ``POST /login`` or ``Authorization: Bearer <operator secret>``.

GET  /login, POST /login (form field ``secret``), POST /logout
GET  /              the page (live: it polls /api/state); without a session, to /login
GET  /api/state     robots, positions, groups with profiles, tours given, coverage
GET  /api/floors    the building's floor plans
GET  /api/picture?key=KEY   a visitor's picture (sandboxed: an image, never a page)
POST /api/command   application/json, see ``mrtm.interface.commands``; adding a visitor
                    answers 409 when the guide could not take them (holds no tour ...)
POST /api/content   application/json, a content change (``parse_content``): published to
                    every guide as the interface's operator; 400 for an item that is not
                    content, 403 when the interface is no operator, 409 when no guide
                    answered
"""
from __future__ import annotations

import html
import json
import logging
import math
import socket
import string
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import parse_qs

from mrtm.core.errors import BadArguments, MrtmError, name_of
from mrtm.interface import guard
from mrtm.interface.auth import (LoginLimiter, OperatorSecret, Sessions, bearer_token,
                                 cleared_cookie, cookie_name, cookie_value, session_cookie)
from mrtm.interface.commands import CommandError, parse_command, parse_content
from mrtm.interface.guard import Refused
from mrtm.interface.options import ServeOptions
from mrtm.visitor_profile import picture_image

__all__ = ["InterfaceServer", "make_handler", "MAX_COMMAND_BYTES", "MAX_LOGIN_BYTES"]

log = logging.getLogger(__name__)
HERE = Path(__file__).parent
MAX_COMMAND_BYTES = 65536
MAX_LOGIN_BYTES = 4096
#: Seconds a connection may stay silent (a TLS handshake, a request line, a body).
TIMEOUT_S = 10.0
#: Seconds a connection may last, however it trickles its bytes.
CONNECTION_DEADLINE_S = 30.0
#: Connections served at once; one more is closed at once (each holds a thread).
MAX_CONNECTIONS = 32
_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
          ".css": "text/css; charset=utf-8"}
_LOGIN = string.Template((HERE / "login.html").read_text())


class InterfaceServer(ThreadingHTTPServer):
    """A threading HTTP server on ``options``' address; with a TLS context, each
    connection's handshake runs in its own thread, so a slow client holds up no other."""
    daemon_threads = True

    def __init__(self, options: ServeOptions, handler, tls=None,
                 deadline_s: float = CONNECTION_DEADLINE_S,
                 max_connections: int = MAX_CONNECTIONS):
        self.address_family = socket.AF_INET6 if ":" in options.host else socket.AF_INET
        self.tls = tls
        self.deadline_s = deadline_s
        self._slots = threading.BoundedSemaphore(max_connections)
        self._open: dict[socket.socket, float] = {}        # connection -> its deadline
        self._open_lock = threading.Lock()
        super().__init__((options.host, options.port), handler)
        threading.Thread(target=self._watch, daemon=True, name="http-deadlines").start()

    def process_request(self, request, client_address):
        if not self._slots.acquire(blocking=False):
            log.debug("connection from %s closed: %d served at once", client_address[0],
                      MAX_CONNECTIONS)
            self.shutdown_request(request)
            return
        with self._open_lock:
            self._open[request] = time.monotonic() + self.deadline_s
        try:
            super().process_request(request, client_address)
        except Exception:
            self._done(request)
            raise

    def process_request_thread(self, request, client_address):
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._done(request)

    def _done(self, request) -> None:
        with self._open_lock:
            if self._open.pop(request, None) is None:
                return
        self._slots.release()

    def _watch(self) -> None:
        """Cut the connections past their deadline (a client trickling bytes)."""
        while True:
            time.sleep(min(1.0, self.deadline_s / 4))
            now = time.monotonic()
            with self._open_lock:
                late = [s for s, deadline in self._open.items() if deadline <= now]
            for s in late:
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass

    def finish_request(self, request, client_address):
        request.settimeout(TIMEOUT_S)
        if self.tls is None:
            return super().finish_request(request, client_address)
        conn = self.tls.wrap_socket(request, server_side=True)
        try:
            super().finish_request(conn, client_address)
        finally:
            conn.close()

    def handle_error(self, request, client_address):
        log.debug("connection from %s ended: %s", client_address[0], sys.exc_info()[1])


def _finite(obj):
    """``obj`` with every number that JSON cannot hold (NaN, the infinities) as null: the
    page's JSON.parse would fail on the whole state."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def make_handler(ui, options: ServeOptions, secret: OperatorSecret,
                 sessions: Sessions | None = None, limiter: LoginLimiter | None = None):
    """The request handler class serving ``ui`` (``ui.view``, ``ui.send(cmd)``)."""
    site = options.site()
    secure = options.scheme == "https"
    cookie = cookie_name(secure)
    sessions = sessions if sessions is not None else Sessions()
    limiter = limiter if limiter is not None else LoginLimiter()

    class Handler(BaseHTTPRequestHandler):
        timeout = TIMEOUT_S
        _body_read = False

        def version_string(self):
            return "mrtm-guide-interface"

        def log_message(self, fmt, *args):
            log.debug("http %s: " + fmt, self.client_address[0], *args)

        def send_header(self, keyword, value):
            """Every header of the server: none with CR, LF or NUL in it (a value from
            outside would write headers of its own)."""
            text = f"{keyword}{value}"
            if any(ch in text for ch in "\r\n\0"):
                raise ValueError(f"header {str(keyword)[:40]!r}: CR, LF or NUL in it")
            super().send_header(keyword, value)

        def end_headers(self):
            for name, value in guard.SECURITY_HEADERS:
                self.send_header(name, value)
            super().end_headers()

        def do_GET(self):
            self._serve("GET")

        def do_POST(self):
            self._serve("POST")

        # -- the checks every request passes ---------------------------------------------
        def _serve(self, method: str) -> None:
            try:
                self._route(method)
            except Refused as r:
                log.log(logging.INFO if r.status in (401, 404, 405) else logging.WARNING,
                        "refused %s %.200r from %s: %s", method, self.path,
                        self.client_address[0], r)
                self._drain()
                self._send(r.status, json.dumps({"error": str(r)}).encode(),
                           "application/json", r.headers)

        def _route(self, method: str) -> None:
            if not self.path.startswith("/"):
                raise Refused(400, "the request target must be a path")
            path = self.path.partition("?")[0]
            host = guard.check_host(self.headers, site)
            guard.check_fetch_site(method, self.headers)
            token = bearer_token(self.headers)
            guard.check_origin(self.headers, site, host, state_changing=method != "GET",
                               bearer=token is not None)
            route = ROUTES.get(path)
            if route is None:
                raise Refused(404, f"no such page {path}")
            public, methods = route
            if method not in methods:
                raise Refused(405, f"{path} takes {', '.join(methods)}",
                              (("Allow", ", ".join(methods)),))
            if not public and not self._operator(token):
                if path == "/":
                    return self._redirect("/login")
                raise Refused(401, "log in first: the page /login, or send "
                                   "Authorization: Bearer <the operator secret>",
                              (("WWW-Authenticate", 'Bearer realm="mrtm-guide-interface"'),))
            methods[method](self)

        def _operator(self, token: str | None) -> bool:
            if token is None:
                return sessions.valid(cookie_value(self.headers, cookie))
            if secret.matches(token):        # the right secret is never refused
                return True
            address = self.client_address[0]
            wait = limiter.wait(address)
            if wait > 0:
                raise Refused(429, f"too many failed logins: try again in {math.ceil(wait)} s",
                              (("Retry-After", str(math.ceil(wait))),))
            limiter.failed(address)
            raise Refused(401, "the bearer token is not the operator secret",
                          (("WWW-Authenticate", 'Bearer error="invalid_token"'),))

        def _body(self, max_bytes: int, content_types: tuple[str, ...]) -> bytes:
            n = guard.check_body(self.headers, max_bytes, content_types)
            self._body_read = True
            return self.rfile.read(n)

        def _drain(self) -> None:
            """Read a small unread body, so that closing does not reset the connection
            before the client has read the answer."""
            length = self.headers.get("Content-Length", "") if self.headers else ""
            if not self._body_read and length.isascii() and length.isdigit() \
                    and int(length) <= MAX_COMMAND_BYTES:
                self._body_read = True
                try:
                    self.rfile.read(int(length))
                except OSError:
                    pass

        # -- answers ---------------------------------------------------------------------
        def _send(self, code: int, data: bytes, ctype: str, headers=()) -> None:
            self.send_response(code)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(data)))
            for name, value in headers:
                self.send_header(name, value)
            self.end_headers()
            self.wfile.write(data)

        def _json(self, obj) -> None:
            self._send(200, json.dumps(_finite(obj), allow_nan=False).encode(),
                       "application/json")

        def _file(self, name: str) -> None:
            self._send(200, (HERE / name).read_bytes(), _TYPES[Path(name).suffix])

        def _redirect(self, where: str, set_cookie: str | None = None) -> None:
            self.send_response(303)
            self.send_header("Location", where)
            self.send_header("Content-Length", "0")
            if set_cookie:
                self.send_header("Set-Cookie", set_cookie)
            self.end_headers()

        def _login_page(self, code: int, message: str, headers=()) -> None:
            page = _LOGIN.substitute(message=html.escape(message))
            self._send(code, page.encode(), _TYPES[".html"], headers)

        # -- routes ----------------------------------------------------------------------
        def get_login(self):
            if sessions.valid(cookie_value(self.headers, cookie)):
                return self._redirect("/")
            self._login_page(200, "")

        def post_login(self):
            body = self._body(MAX_LOGIN_BYTES, ("application/x-www-form-urlencoded",))
            address = self.client_address[0]
            try:
                form = parse_qs(body.decode("utf-8", "replace"), max_num_fields=4)
            except ValueError:
                raise Refused(400, "a login form has one field, secret") from None
            if not secret.matches((form.get("secret") or [""])[0]):
                wait = limiter.wait(address)       # the right secret is never refused
                if wait > 0:
                    return self._login_page(429, f"Too many failed logins: try again in "
                                                 f"{math.ceil(wait)} s.",
                                            (("Retry-After", str(math.ceil(wait))),))
                limiter.failed(address)
                log.warning("failed login from %s", address)
                return self._login_page(401, "That is not the operator secret.")
            log.info("operator logged in from %s", address)
            self._redirect("/", session_cookie(cookie, sessions.open(), secure, sessions.ttl_s))

        def post_logout(self):
            self._body(MAX_LOGIN_BYTES, ("application/x-www-form-urlencoded",))
            sessions.close(cookie_value(self.headers, cookie))
            self._redirect("/login", cleared_cookie(cookie, secure))

        def post_command(self):
            body = self._body(MAX_COMMAND_BYTES, ("application/json",))
            try:
                cmd = parse_command(json.loads(body or b"{}"))
            except (CommandError, ValueError, RecursionError) as exc:
                raise Refused(400, str(exc)) from None
            try:
                answer = ui.send(cmd)
            except MrtmError as exc:      # the guide could not take the visitor
                raise Refused(400 if isinstance(exc, BadArguments) else 409,
                              f"{name_of(exc.code)}: {exc}") from None
            self._json({"sent": cmd.id, **answer})

        def post_content(self):
            from mrtm.kb.changes import ChangeError
            body = self._body(MAX_COMMAND_BYTES, ("application/json",))
            try:
                turtle, retire = parse_content(json.loads(body or b"{}"))
            except (CommandError, ValueError, RecursionError) as exc:
                raise Refused(400, str(exc)) from None
            if ui.publisher is None:
                raise Refused(403, ui.no_publisher)
            try:
                done = ui.publisher.publish(turtle, retire)
            except ChangeError as exc:
                raise Refused(409 if "no guide answered" in str(exc) else 400, str(exc)) \
                    from None
            log.info("operator published content change %s", done.change.summary())
            self._json({"published": done.change.summary(), "text": done.text(),
                        "taken_by": list(done.taken_by), "missing": list(done.missing)})

        def get_picture(self):
            key = (parse_qs(self.path.partition("?")[2]).get("key") or [""])[0]
            picture = ui.view.tours.picture(key) if key else None
            if picture is None:
                raise Refused(404, "no such picture here (yet)")
            try:
                mime, image = picture_image(picture)
            except BadArguments:
                raise Refused(404, "no such picture here") from None
            self._send(200, image, mime, (("Content-Security-Policy", "sandbox"),))

    G, P = "GET", "POST"
    #: path -> (public, {method: route})
    ROUTES = {
        "/login": (True, {G: Handler.get_login, P: Handler.post_login}),
        "/logout": (True, {P: Handler.post_logout}),
        "/style.css": (True, {G: lambda h: h._file("style.css")}),
        "/": (False, {G: lambda h: h._file("page.html")}),
        "/page.js": (False, {G: lambda h: h._file("page.js")}),
        "/api/state": (False, {G: lambda h: h._json(ui.view.snapshot())}),
        "/api/floors": (False, {G: lambda h: h._json(ui.view.floors())}),
        "/api/picture": (False, {G: Handler.get_picture}),
        "/api/command": (False, {P: Handler.post_command}),
        "/api/content": (False, {P: Handler.post_content}),
    }
    return Handler
