"""make mutate's --resume: a stopped run goes on only with the source it copied."""
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("mutate", ROOT / "tests/mutation/mutate.py")
mutate = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mutate)


def test_resume_refuses_a_module_changed_since_the_stopped_run_copied_it(tmp_path,
                                                                        monkeypatch):
    monkeypatch.setattr(mutate, "WORK", tmp_path)
    copied = tmp_path / "core.ring" / "src" / "mrtm" / "core" / "ring.py"
    copied.parent.mkdir(parents=True)
    copied.write_text("# the ring as the stopped run copied it\n")
    with pytest.raises(mutate.MutationError, match="changed since the run being resumed"):
        mutate.run_module("core/ring.py", 1, resume=True)
    assert copied.read_text() == "# the ring as the stopped run copied it\n"   # kept
