"""How the interface may be served: loopback, TLS or a trusted network; names; origins."""
import subprocess

import pytest

from mrtm.interface.options import InterfaceConfigError, ServeOptions


def test_loopback_by_default():
    o = ServeOptions("s")
    assert o.scheme == "http" and o.url(8080) == "http://127.0.0.1:8080/"
    assert o.site().names == {"localhost", "127.0.0.1", "::1"}
    assert o.tls_context() is None
    assert ServeOptions("s", host="::1").url(80) == "http://[::1]:80/"


@pytest.mark.parametrize("host", ["0.0.0.0", "10.0.0.5", "", "::", "guides.example"])
def test_beyond_loopback_needs_tls_or_a_trusted_network(host):
    with pytest.raises(InterfaceConfigError, match="beyond loopback.*--tls-cert.*"
                                                   "--trusted-network"):
        ServeOptions("s", host=host, names=("guides.example",))
    ServeOptions("s", host=host, names=("guides.example",), trusted_network=True)
    ServeOptions("s", host=host, names=("guides.example",), tls_cert="cert.pem")


def test_all_addresses_need_the_names_browsers_use():
    with pytest.raises(InterfaceConfigError, match="--server-name"):
        ServeOptions("s", host="0.0.0.0", trusted_network=True)
    o = ServeOptions("s", host="0.0.0.0", names=("Guides.Example.", "10.0.0.5", "fd00::5"),
                     tls_cert="cert.pem")
    assert o.names == ("guides.example", "10.0.0.5", "fd00::5")
    assert o.site().names == {"localhost", "127.0.0.1", "::1", "guides.example", "10.0.0.5",
                              "fd00::5"}
    assert o.site().scheme == "https" and o.url(8443) == "https://guides.example:8443/"
    assert "10.0.0.5" in ServeOptions("s", host="10.0.0.5", trusted_network=True).site().names


@pytest.mark.parametrize("kw, message", [
    ({"names": ("guides.example:8080",)}, "a name without a port"),
    ({"names": ("evil example",)}, "not a host name"),
    ({"trusted_origins": ("guides.example",)}, "scheme://host"),
    ({"trusted_origins": ("ftp://guides.example",)}, "scheme://host"),
    ({"trusted_origins": ("https://guides.example/path",)}, "scheme://host"),
    ({"tls_key": "key.pem"}, "--tls-key needs --tls-cert"),
    ({"port": 70000}, "not a TCP port"),
])
def test_bad_options_are_named(kw, message):
    with pytest.raises(InterfaceConfigError, match=message):
        ServeOptions("s", **kw)


def test_trusted_origins_are_normalised():
    o = ServeOptions("s", trusted_origins=("HTTPS://Relay.Example:8443/",))
    assert o.site().trusted_origins == {"https://relay.example:8443"}


def test_a_certificate_that_does_not_load_is_named(tmp_path):
    missing = tmp_path / "missing.pem"
    with pytest.raises(InterfaceConfigError, match=f"--tls-cert {missing}"):
        ServeOptions("s", tls_cert=str(missing)).tls_context()
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt",
                    "ec_paramgen_curve:prime256v1", "-nodes", "-days", "1", "-subj", "/CN=x",
                    "-keyout", key, "-out", cert], check=True, capture_output=True)
    assert ServeOptions("s", tls_cert=str(cert), tls_key=str(key)).tls_context() is not None
    with pytest.raises(InterfaceConfigError, match="cannot load"):
        ServeOptions("s", tls_cert=str(cert)).tls_context()      # the key is elsewhere
