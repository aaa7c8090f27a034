"""Fixtures, rostest-style: a real roscore per test, an LCM bus URL per test, and
helpers that start nodes (rosrun) and LCM processes as real processes."""
from __future__ import annotations

import fcntl
import os
import shutil
import signal
import sys
from pathlib import Path

import pytest
from hypothesis import settings

from mrtm.launch import ManagedProcess, Roscore, start_node, unique_lcm_url
from mrtm.launch.netns import leave_for_private_netns
from mrtm.launch.processes import stop_all

ROOT = Path(__file__).resolve().parents[1]

# Property tests are not timed: a loaded two-core machine (or a mutation run) is slower
# than hypothesis's 200 ms deadline expects; what they assert does not depend on speed.
# They run the same examples in every run (a failure seen once is seen again).
settings.register_profile("mrtm", deadline=None, derandomize=True, database=None)
settings.load_profile("mrtm")


def _needs_isolation():
    return os.environ.get("MRTM_ISOLATED") != "1"


@pytest.fixture
def isolated():
    """Bus tests must run inside launch_scripts/isolated (as `make test` does); fail clearly otherwise."""
    if _needs_isolation():
        pytest.fail("LCM bus tests must run in a private network namespace: use `make test` "
                    "or launch_scripts/isolated .venv/bin/python -m pytest ...")


@pytest.fixture(scope="session")
def private_kb_cache(tmp_path_factory):
    """One private folder that ontologies compile into for the session (MRTM_CACHE_DIR);
    folders that want it make it autouse (tests/kb, tests/evaluation)."""
    folder = tmp_path_factory.mktemp("mrtm-cache")
    mp = pytest.MonkeyPatch()
    mp.setenv("MRTM_CACHE_DIR", str(folder))
    yield folder
    mp.undo()


@pytest.fixture(scope="session")
def shared_once(tmp_path_factory):
    """``shared_once(name, make)``: a folder that ``make(folder)`` fills once in the whole
    run, however many parallel workers ask for it (the first makes it, the others wait
    for it under a file lock, then take it); an expensive module fixture (a whole
    mrtm-eval) is then run once, not once per worker its tests land on."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent                  # the run's folder, above each worker's own

    def once(name: str, make) -> Path:
        folder = root / f"shared-{name}"
        with open(root / f"shared-{name}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if not (folder / ".made").exists():
                shutil.rmtree(folder, ignore_errors=True)   # an attempt that failed
                folder.mkdir()
                make(folder)
                (folder / ".made").touch()
        return folder
    return once


@pytest.fixture
def roscore(tmp_path, isolated):
    """A real roscore on a free port, with its own ROS_HOME; torn down with its children."""
    core = Roscore(tmp_path / "roscore").start()
    yield core
    core.stop()


@pytest.fixture
def lcm_url(isolated):
    """A udpm:// URL that no other bus of this run uses."""
    return unique_lcm_url()


@pytest.fixture
def nodes(tmp_path):
    """``nodes.start(roscore, name, *args, namespace=, services=[...])`` runs
    ``rosrun mrtm name``; every node started is stopped at teardown."""
    started: list[ManagedProcess] = []

    class Nodes:
        def start(self, core, name, *args, **kw):
            kw.setdefault("log_dir", tmp_path / "nodes")
            proc = start_node(core, name, *args, **kw)
            started.append(proc)
            return proc

    yield Nodes()
    stop_all(reversed(started), grace=10)


@pytest.fixture
def processes(tmp_path):
    """``processes.start(argv, ready=TEXT, env=...)`` runs a real process (an LCM
    program, a console script) and waits for TEXT in its output; stopped at teardown."""
    started: list[ManagedProcess] = []

    class Processes:
        python = sys.executable

        def start(self, argv, ready=None, env=None, timeout=15.0, name=None, stdin=None):
            name = name or Path(str(argv[0])).name
            proc = ManagedProcess(argv, tmp_path / "procs" / f"{name}-{len(started)}.log",
                                  env=dict(os.environ, PYTHONUNBUFFERED="1", **(env or {})),
                                  cwd=ROOT, stdin=stdin).start()
            started.append(proc)
            if ready:
                proc.wait_for_output(ready, timeout)
            return proc

    yield Processes()
    stop_all(reversed(started), grace=10)


def pytest_configure(config):
    # A suite started in the background of a script (bash without job control) inherits
    # SIGINT ignored, and so would every process it starts: none would stop on the Ctrl-C
    # its teardown sends (each waits out its grace and is killed). A handler here is reset
    # to the default in each child.
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    # Each worker of a parallel run (make test: pytest-xdist) in a network namespace of
    # its own: its roscores, buses, Zenoh ports and test networks meet no other worker's.
    if hasattr(config, "workerinput") and not _needs_isolation():
        leave_for_private_netns()


def pytest_collection_modifyitems(config, items):
    """System tests first: they take seconds to a minute each, so a parallel run (which
    hands out one test at a time) starts the longest ones early and ends on short ones."""
    system = ROOT / "tests" / "system"
    items.sort(key=lambda item: not Path(item.path).is_relative_to(system))
