"""Every catalogue method has a ROS service type and LCM types that match it."""
import subprocess
from pathlib import Path

import pytest

import mrtm_lcm
from mrtm.catalogue import DEADLINE_FIELD, FIELD_TYPES, catalogue_fingerprint, method, methods
from mrtm.codegen import expected_files, stale_files
from mrtm.ros.services import MappingError, check_srv, srv_class

ROOT = Path(__file__).resolve().parents[2]
ALL = methods()


def test_catalogue_is_the_papers_module_and_the_hand_over():
    # the paper's Slice module, and Tank handing its visitors to their guide (Fig. 1)
    assert [m.qualname for m in ALL] == [
        "Directory.people2office", "Speech.say", "Escort.escort", "Escort.cancelTask",
        "Navigation.goto", "Navigation.cancelTask", "TourGuide.startTour", "TourGuide.quote",
        "TourGuide.registerVisitor"]
    register = method("TourGuide", "registerVisitor")
    assert [(f.name, f.type) for f in register.args] == [
        ("taskId", "string"), ("visitor", "string"), ("name", "sealed"), ("age", "sealed"),
        ("origin", "sealed"), ("interests", "sealed"), ("picture", "sealed"),
        ("language", "sealed"), ("consent", "bool")]
    assert [f.type for f in method("Escort", "escort").args] == ["string", "time", "time"]
    assert len(catalogue_fingerprint()) == 16


def test_generated_files_match_the_catalogue():
    assert stale_files(ROOT) == []
    assert len(expected_files()) == 2 * len(ALL)


def test_codegen_check_names_a_drifted_file(tmp_path):
    for rel, text in expected_files().items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    (tmp_path / "srv/EscortEscort.srv").write_text("string room\n---\nstring taskId\n")
    run = subprocess.run([str(ROOT / ".venv/bin/mrtm-codegen"), "--check", "--root",
                          str(tmp_path)], capture_output=True, text=True)
    assert run.returncode == 1
    assert "srv/EscortEscort.srv does not match the catalogue" in run.stderr


@pytest.mark.parametrize("m", ALL, ids=lambda m: m.qualname)
def test_ros_service_type_lines_up(m):
    check_srv(m)
    req = srv_class(m)._request_class()
    # every request carries its call's absolute deadline after the catalogue's arguments
    assert list(req.__slots__) == [f.name for f in m.args] + [DEADLINE_FIELD]


def test_check_srv_names_the_field_that_does_not_line_up():
    bad = method("Escort", "escort")
    renamed = type(bad)(bad.interface, bad.name, bad.args[:1], bad.returns, bad.doc)
    with pytest.raises(MappingError, match="field 'start' is not in the catalogue"):
        check_srv(renamed)


@pytest.mark.parametrize("m", ALL, ids=lambda m: m.qualname)
def test_lcm_types_line_up(m):
    req = getattr(mrtm_lcm, m.lcm_request)
    rep = getattr(mrtm_lcm, m.lcm_reply)
    assert req.__slots__ == ["header"] + [f.name for f in m.args]
    assert req.__typenames__ == ["mrtm_lcm.call_header_t"] + [FIELD_TYPES[f.type][1]
                                                               for f in m.args]
    assert rep.__slots__ == ["header"] + [f.name for f in m.returns]
    assert rep.__typenames__[0] == "mrtm_lcm.reply_header_t"


def test_lcm_spy_jar_loads_every_type():
    run = subprocess.run([str(ROOT / "launch_scripts/lcm-spy"), "--list-types"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    listed = set(run.stdout.split())
    wanted = {f"mrtm_lcm.{p.stem}" for p in (ROOT / "build/lcm/java/src/mrtm_lcm").glob("*.java")}
    for m in ALL:
        assert f"mrtm_lcm.{m.lcm_request}" in listed
        assert f"mrtm_lcm.{m.lcm_reply}" in listed
    assert wanted <= listed
