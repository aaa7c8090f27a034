"""Team key files: permissions, length, hex or raw, and mrtm-keygen."""
import os
import stat

import pytest

from mrtm.security.keys import KeyFileError, generate_key, load_key
from mrtm.tools.keygen import main


def write(path, data, mode=0o600):
    path.write_bytes(data)
    os.chmod(path, mode)
    return path


def test_generate_then_load(tmp_path):
    path = tmp_path / "team.key"
    key = generate_key(path)
    assert len(key) == 32 and load_key(path) == key
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert path.read_text() == key.hex() + "\n"
    with pytest.raises(FileExistsError):
        generate_key(path)
    assert load_key(path) == key                 # untouched
    again = generate_key(path, overwrite=True)
    assert again != key and load_key(path) == again
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert [p.name for p in tmp_path.iterdir()] == ["team.key"]


def test_generate_ignores_a_permissive_umask(tmp_path):
    old = os.umask(0)
    try:
        generate_key(tmp_path / "k")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "k").stat().st_mode) == 0o600


@pytest.mark.parametrize("mode", [0o644, 0o604, 0o602, 0o660, 0o666, 0o601, 0o640, 0o620])
def test_unsafe_permissions_are_refused_naming_the_fix(tmp_path, mode):
    path = write(tmp_path / "team.key", b"ab" * 32, mode)
    with pytest.raises(KeyFileError) as err:
        load_key(path)
    assert str(path) in str(err.value) and f"chmod 600 {path}" in str(err.value)


@pytest.mark.parametrize("mode", [0o600, 0o400])
def test_owner_only_is_accepted(tmp_path, mode):
    assert load_key(write(tmp_path / "k", b"ab" * 32, mode)) == b"\xab" * 32


@pytest.mark.parametrize("data, key", [
    (b"00" * 32 + b"\n", bytes(32)),
    (b"AB" * 16 + b"\n" + b"cd" * 16 + b"  \n", b"\xab" * 16 + b"\xcd" * 16),
    (bytes(range(200, 240)), bytes(range(200, 240))),          # raw, 40 bytes
    (b"this is a raw passphrase key of more than 32 bytes", None),
])
def test_hex_or_raw(tmp_path, data, key):
    assert load_key(write(tmp_path / "k", data)) == (key or data)


@pytest.mark.parametrize("data", [b"ab" * 31, b"short raw key", b"", b"\n"])
def test_short_keys_are_refused(tmp_path, data):
    with pytest.raises(KeyFileError, match="need at least 32"):
        load_key(write(tmp_path / "k", data))


def test_missing_directory_fifo_and_huge_files(tmp_path):
    with pytest.raises(KeyFileError, match="cannot open.*mrtm-keygen"):
        load_key(tmp_path / "none")
    d = tmp_path / "dir"
    d.mkdir(mode=0o700)
    with pytest.raises(KeyFileError, match="not a regular file"):
        load_key(d)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo, 0o600)
    with pytest.raises(KeyFileError, match="not a regular file"):   # and does not block
        load_key(fifo)
    with pytest.raises(KeyFileError, match="not a key file"):
        load_key(write(tmp_path / "big", b"a" * 5000))


def test_keygen_command(tmp_path, capsys):
    path = tmp_path / "team.key"
    assert main([str(path)]) == 0
    assert "mode 0600" in capsys.readouterr().out
    key = load_key(path)
    assert main([str(path)]) == 1
    assert "--force" in capsys.readouterr().err
    assert main([str(path), "--force"]) == 0 and load_key(path) != key
    assert main([str(tmp_path / "no" / "such" / "dir")]) == 1
