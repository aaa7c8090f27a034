"""Facts written once: every channel name of a bus in ``mrtm.teambus.channels``, one list of
a visitor's profile fields (``mrtm.semantic.profile.PROFILE``) behind the catalogue, the
exchange codec and the YAML loaders."""
import ast
import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src" / "mrtm"
CHANNELS = SRC / "teambus" / "channels.py"
#: A channel name, a prefix or a pattern of them, as a string literal would hold it.
CHANNEL_LITERAL = re.compile(
    r"\b(MRTM|TANK|LOCAL)_(REQ|REP|ACK|ANNOUNCE|PROBE|COLLAB|GUIDE_[A-Z]+|PRIVACY|BOOKINGS|"
    r"ROSTER|DIAGNOSTICS)\b|^(MRTM|TANK|LOCAL)_$|^(BOOKINGS|DIAGNOSTICS)$|MRTM_\.\*")


def _docstrings(tree) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) \
                and node.body and isinstance(node.body[0], ast.Expr) \
                and isinstance(node.body[0].value, ast.Constant):
            ids.add(id(node.body[0].value))
    return ids


def channel_literals(path: Path) -> list[str]:
    """``line: literal`` of every string literal (docstrings aside) naming a channel."""
    tree = ast.parse(path.read_text(), str(path))
    skip = _docstrings(tree)
    hits = [node for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str)
            and id(node) not in skip and CHANNEL_LITERAL.search(node.value)]
    return [f"{n.lineno}: {n.value!r}" for n in sorted(hits, key=lambda n: n.lineno)]


def test_channel_names_are_written_only_in_the_channels_module():
    found = [f"{path.relative_to(SRC)}:{hit}" for path in sorted(SRC.rglob("*.py"))
             if path != CHANNELS for hit in channel_literals(path)]
    assert found == []


def test_the_check_finds_a_channel_literal(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text('"""On MRTM_ANNOUNCE, a docstring may say so."""\n'
                   'A = "MRTM_ANNOUNCE"\nB = f"{p}BOOKINGS"\nC = "TANK_"\nD = r"MRTM_.*"\n'
                   'E = "MRTM_ROOT"\n')
    hits = [h.split(": ", 1)[1] for h in channel_literals(bad)]
    assert hits == ["'MRTM_ANNOUNCE'", "'BOOKINGS'", "'TANK_'", "'MRTM_.*'"]


def test_one_list_of_profile_fields_drives_the_catalogue_the_codec_and_the_loaders(tmp_path):
    import dataclasses

    import pytest

    from mrtm.catalogue import method
    from mrtm.collab.status import Member
    from mrtm.core.errors import ConfigError
    from mrtm.tour.group import load_group
    from mrtm.visitor_profile import PROFILE, REGISTERED
    from mrtm.wire import collab_codec

    names = [f.name for f in PROFILE]
    sealed = [f.name for f in method("TourGuide", "registerVisitor").args if f.type == "sealed"]
    assert sealed == list(REGISTERED) == [n for n in names if n != "city"]
    assert list(collab_codec._PROFILE) == names
    assert set(names) <= {f.name for f in dataclasses.fields(Member)}
    # a member with every field crosses the exchange codec whole
    whole = Member("v-1", "Ana", "34", "Spain", "Madrid", ("research",), 0.5, True, "k1")
    member = collab_codec._member_from_lcm(collab_codec._member_to_lcm(whole, "cobot1", None),
                                           "cobot1", None)
    assert member == whole
    # the group loader takes every field and checks each as registration does
    group = tmp_path / "group.yaml"
    group.write_text("participants:\n  - {id: ana, name: Ana, age: 34, origin: Spain, "
                     "city: Madrid, interests: [research]}\n")
    (ana,), _ = load_group(group)
    assert ana.profile == {"name": "Ana", "age": "34", "origin": "Spain", "city": "Madrid"}
    group.write_text("participants:\n  - {id: ana, age: old}\n")
    with pytest.raises(ConfigError, match=r"participants\[0\]: age must be a number"):
        load_group(group)
    group.write_text("participants:\n  - {id: ana, town: Madrid}\n")
    with pytest.raises(ConfigError, match="unknown keys \\['town'\\]"):
        load_group(group)
