"""The interface's request checks, on headers alone (no server, no browser)."""
from email.message import Message

import pytest

from mrtm.interface.guard import (SECURITY_HEADERS, Refused, Site, check_body, check_fetch_site,
                                  check_host, check_origin, is_loopback, split_host)

SITE = Site(frozenset({"localhost", "127.0.0.1", "::1", "guides.example"}))
TLS_SITE = Site(SITE.names, "https", frozenset({"https://relay.example:8443"}))


def headers(*pairs):
    m = Message()
    for name, value in pairs:
        m[name] = value                  # appends: a repeated header stays repeated
    return m


def refused(status, fn, *args, **kw):
    with pytest.raises(Refused) as err:
        fn(*args, **kw)
    assert err.value.status == status, err.value
    return str(err.value)


@pytest.mark.parametrize("value, expected", [
    ("127.0.0.1:8080", ("127.0.0.1", 8080)), ("LOCALHOST", ("localhost", None)),
    ("[::1]:80", ("::1", 80)), ("guides.example.:443", ("guides.example", 443)),
])
def test_split_host(value, expected):
    assert split_host(value) == expected


@pytest.mark.parametrize("value", ["", "a b", "evil.example@127.0.0.1", "[::1", "::1",
                                   "host:", "host:99999", "host:8o", "host:80:80", "[zz]:80",
                                   "-lead.example", "a/b"])
def test_malformed_hosts_are_refused(value):
    refused(400, split_host, value)


@pytest.mark.parametrize("host", ["127.0.0.1:8080", "localhost:8080", "[::1]:8080",
                                  "guides.example", "Guides.Example:443"])
def test_the_sites_own_names_pass(host):
    assert check_host(headers(("Host", host)), SITE)[0] in SITE.names


@pytest.mark.parametrize("host", ["rebind.attacker.example:8080", "127.0.0.1.nip.io:8080",
                                  "guides.example.attacker.example", "127.0.0.2:8080"])
def test_a_rebinding_host_is_refused(host):
    assert "not a name of this site" in refused(400, check_host, headers(("Host", host)), SITE)


def test_host_missing_or_repeated_is_refused():
    assert "Host header is required" in refused(400, check_host, headers(), SITE)
    assert "more than one Host" in refused(
        400, check_host, headers(("Host", "localhost"), ("Host", "evil.example")), SITE)


@pytest.mark.parametrize("method, pairs", [
    ("GET", []),                                                     # not a browser
    ("POST", [("Sec-Fetch-Site", "same-origin"), ("Sec-Fetch-Mode", "cors")]),
    ("GET", [("Sec-Fetch-Site", "none"), ("Sec-Fetch-Mode", "navigate")]),   # typed URL
    ("GET", [("Sec-Fetch-Site", "cross-site"), ("Sec-Fetch-Mode", "navigate"),
             ("Sec-Fetch-Dest", "document")]),                       # a link to the page
])
def test_fetch_metadata_lets_in_the_sites_own_requests_and_links(method, pairs):
    check_fetch_site(method, headers(*pairs))


@pytest.mark.parametrize("method, pairs", [
    ("POST", [("Sec-Fetch-Site", "same-site"), ("Sec-Fetch-Mode", "no-cors")]),  # other port
    ("GET", [("Sec-Fetch-Site", "cross-site"), ("Sec-Fetch-Mode", "cors")]),
    ("POST", [("Sec-Fetch-Site", "cross-site"), ("Sec-Fetch-Mode", "navigate")]),  # a form
    ("GET", [("Sec-Fetch-Site", "cross-site"), ("Sec-Fetch-Mode", "navigate"),
             ("Sec-Fetch-Dest", "iframe")]),
    ("GET", [("Sec-Fetch-Site", "same-site"), ("Sec-Fetch-Mode", "no-cors"),
             ("Sec-Fetch-Dest", "script")]),                         # JSON as a script
])
def test_fetch_metadata_refuses_other_sites_pages(method, pairs):
    assert "another site's page" in refused(403, check_fetch_site, method, headers(*pairs))


HOST = ("127.0.0.1", 8080)


@pytest.mark.parametrize("site, origin, host", [
    (SITE, "http://127.0.0.1:8080", HOST),
    (SITE, "HTTP://127.0.0.1:8080", HOST),
    (SITE, "http://guides.example", ("guides.example", None)),
    (SITE, "http://guides.example:80", ("guides.example", None)),
    (TLS_SITE, "https://guides.example", ("guides.example", 443)),
    (TLS_SITE, "https://relay.example:8443", HOST),                  # trusted
])
def test_the_sites_own_origin_passes(site, origin, host):
    check_origin(headers(("Origin", origin)), site, host, state_changing=True, bearer=False)


@pytest.mark.parametrize("site, origin", [
    (SITE, "http://127.0.0.1:8081"),          # another port: another origin, the same site
    (SITE, "http://localhost:8080"),          # another name of this host
    (SITE, "https://127.0.0.1:8080"),         # another scheme
    (SITE, "null"),                           # a sandboxed frame, a file, a data: URL
    (SITE, "http://127.0.0.1:8080/path"),
    (SITE, "http://127.0.0.1:8080.evil.example"),
    (TLS_SITE, "http://127.0.0.1:8080"),
])
def test_another_origin_is_refused_reading_or_writing(site, origin):
    for state_changing in (True, False):
        text = refused(403, check_origin, headers(("Origin", origin)), site, HOST,
                       state_changing=state_changing, bearer=True)
        assert "is not this site" in text


def test_a_state_changing_request_without_origin_needs_the_bearer_token():
    assert "without an Origin" in refused(403, check_origin, headers(), SITE, HOST,
                                          state_changing=True, bearer=False)
    check_origin(headers(), SITE, HOST, state_changing=True, bearer=True)
    check_origin(headers(), SITE, HOST, state_changing=False, bearer=False)


JSON = ("application/json",)


def test_body_declared_capped_and_typed():
    ok = headers(("Content-Length", "12"), ("Content-Type", "application/json; charset=utf-8"))
    assert check_body(ok, 100, JSON) == 12
    assert "text/plain" in refused(415, check_body, headers(
        ("Content-Length", "12"), ("Content-Type", "text/plain")), 100, JSON)
    assert "missing" in refused(415, check_body, headers(("Content-Length", "2")), 100, JSON)
    assert "over 100 bytes" in refused(413, check_body, headers(
        ("Content-Length", "101"), ("Content-Type", "application/json")), 100, JSON)
    assert "Content-Length is required" in refused(411, check_body, headers(
        ("Content-Type", "application/json")), 100, JSON)
    assert "chunked" in refused(411, check_body, headers(
        ("Transfer-Encoding", "chunked"), ("Content-Type", "application/json")), 100, JSON)
    for bad in ("-1", "1e3", "١٢", "12, 12"):
        refused(400, check_body, headers(("Content-Length", bad),
                                         ("Content-Type", "application/json")), 100, JSON)
    refused(400, check_body, headers(("Content-Length", "1"), ("Content-Length", "1000"),
                                     ("Content-Type", "application/json")), 100, JSON)


def test_responses_forbid_framing_and_sniffing():
    h = dict(SECURITY_HEADERS)
    assert h["X-Frame-Options"] == "DENY" and h["X-Content-Type-Options"] == "nosniff"
    csp = dict(d.strip().split(" ", 1) for d in h["Content-Security-Policy"].split(";"))
    assert csp["frame-ancestors"] == "'none'" and csp["script-src"] == "'self'"
    assert "unsafe" not in h["Content-Security-Policy"]
    assert h["Referrer-Policy"] != "no-referrer"     # it would turn our own Origin to null


@pytest.mark.parametrize("host, loop", [("127.0.0.1", True), ("127.3.2.1", True),
                                        ("::1", True), ("localhost", True), ("0.0.0.0", False),
                                        ("", False), ("10.0.0.5", False), ("::", False),
                                        ("guides.example", False)])
def test_is_loopback(host, loop):
    assert is_loopback(host) is loop
