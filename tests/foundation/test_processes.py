"""The fixtures start real parts: a roscore, a node by rosrun, LCM processes."""
import os
import subprocess
import time

import lcm
import pytest

from mrtm_lcm import directory_people2office_rep_t, directory_people2office_req_t


def _rosservice(core, *args):
    return subprocess.run(["rosservice", *args], env=core.env, capture_output=True,
                          text=True, timeout=30)


def test_lcm_type_round_trips_between_two_processes(lcm_url, processes):
    processes.start([processes.python, "tests/helpers/lcm_echo.py", lcm_url], ready="ready")
    bus = lcm.LCM(lcm_url)
    replies = []
    bus.subscribe("ECHO_REP", lambda ch, data: replies.append(
        directory_people2office_rep_t.decode(data)))
    req = directory_people2office_req_t()
    req.header.id = "t-1"
    req.header.caller = "test"
    req.personName = "Manuela Veloso"
    end = time.monotonic() + 10
    while not replies and time.monotonic() < end:
        bus.publish("ECHO_REQ", req.encode())
        bus.handle_timeout(200)
    assert replies, "no reply over the isolated bus"
    assert replies[0].header.id == "t-1"
    assert replies[0].office == "osoleV aleunaM"


def test_directory_node_started_by_rosrun_answers(roscore, nodes):
    nodes.start(roscore, "directory", namespace="/cobot1",
                services=["behaviours/Directory/people2office"])
    run = _rosservice(roscore, "call", "/cobot1/behaviours/Directory/people2office",
                      "personName: 'manuela  veloso'")
    assert run.returncode == 0, run.stderr
    assert "success: True" in run.stdout
    assert 'office: "Office-7002"' in run.stdout


def test_a_failing_call_is_a_reply_not_a_dead_node(roscore, nodes):
    node = nodes.start(roscore, "directory", services=["behaviours/Directory/people2office"])
    run = _rosservice(roscore, "call", "/behaviours/Directory/people2office",
                      "personName: 'Nobody'")
    assert run.returncode == 0, run.stderr
    assert "success: False" in run.stdout
    assert "code: 12" in run.stdout                   # NotFound, not ProviderFailed
    assert "No one called 'Nobody' is in the directory." in run.stdout
    assert node.alive()


def test_roscore_teardown_leaves_no_process(tmp_path, isolated):
    from mrtm.launch import Roscore
    core = Roscore(tmp_path).start()
    pgid = core.process.pid
    assert core.services() == ["/rosout/get_loggers", "/rosout/set_logger_level"]
    core.stop()
    time.sleep(0.2)
    with pytest.raises(ProcessLookupError):
        os.killpg(pgid, 0)
