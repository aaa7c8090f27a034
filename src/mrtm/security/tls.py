"""Certificates for the team bus on Zenoh over TLS with mutual authentication
(``zenoh:?tls=DIR``): a team CA and, per robot, a certificate it signs for the robot's
host names and addresses (ECDSA P-256, ``cryptography``), written with mode 0600."""
from __future__ import annotations

import datetime
import ipaddress
from pathlib import Path

from mrtm.core.ids import ID
from mrtm.core.errors import ConfigError
from mrtm.security.keys import write_secret

__all__ = ["make_tls", "VALID_DAYS"]

#: How long a certificate is valid: renew the team's within it.
VALID_DAYS = 825


def _name(text: str):
    from cryptography import x509
    from cryptography.x509.oid import NameOID
    return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, text)])


def _pem_key(key) -> bytes:
    from cryptography.hazmat.primitives import serialization
    return key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                             serialization.NoEncryption())


def _sans(hosts):
    from cryptography import x509
    out = []
    for h in hosts:
        try:
            out.append(x509.IPAddress(ipaddress.ip_address(h)))
        except ValueError:
            out.append(x509.DNSName(h))
    return out


def make_tls(folder, members: dict[str, tuple[str, ...]], team: str = "team",
             overwrite: bool = False) -> Path:
    """``folder/ca.pem`` and ``ca.key`` (keep the key off the robots), and for each member
    ``folder/NAME/`` with ``ca.pem``, ``robot.pem`` and ``robot.key``: the ``tls=`` folder
    of that robot's team-bus URL. ``members``: name -> the host names and addresses its
    peers reach it by."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID

    folder = Path(folder)
    for name, hosts in members.items():
        if not ID.fullmatch(name) or not hosts:
            raise ConfigError(f"tls member {name!r}: a robot name and at least one host")
    now = datetime.datetime.now(datetime.timezone.utc)
    until = now + datetime.timedelta(days=VALID_DAYS)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca = (x509.CertificateBuilder().subject_name(_name(f"{team} team CA"))
          .issuer_name(_name(f"{team} team CA")).public_key(ca_key.public_key())
          .serial_number(x509.random_serial_number()).not_valid_before(now)
          .not_valid_after(until)
          .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
          .add_extension(x509.KeyUsage(False, False, False, False, False, True, True, False,
                                       False), critical=True)
          .sign(ca_key, hashes.SHA256()))
    ca_pem = ca.public_bytes(serialization.Encoding.PEM)
    folder.mkdir(parents=True, exist_ok=True)
    write_secret(folder / "ca.key", _pem_key(ca_key), overwrite)
    write_secret(folder / "ca.pem", ca_pem, overwrite)
    for name, hosts in members.items():
        key = ec.generate_private_key(ec.SECP256R1())
        cert = (x509.CertificateBuilder().subject_name(_name(name))
                .issuer_name(ca.subject).public_key(key.public_key())
                .serial_number(x509.random_serial_number()).not_valid_before(now)
                .not_valid_after(until)
                .add_extension(x509.SubjectAlternativeName(_sans(hosts)), critical=False)
                .add_extension(x509.BasicConstraints(ca=False, path_length=None),
                               critical=True)
                .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH,
                                                      ExtendedKeyUsageOID.CLIENT_AUTH]),
                               critical=False)
                .sign(ca_key, hashes.SHA256()))
        mine = folder / name
        mine.mkdir(exist_ok=True)
        write_secret(mine / "ca.pem", ca_pem, overwrite)
        write_secret(mine / "robot.pem", cert.public_bytes(serialization.Encoding.PEM),
                     overwrite)
        write_secret(mine / "robot.key", _pem_key(key), overwrite)
    return folder
