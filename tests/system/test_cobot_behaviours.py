"""A CoBot's behaviours as real ROS nodes over the simulated base, and the keyboard
receptionist."""
import subprocess
import time
import wave
from pathlib import Path

import pytest
import yaml

from tests_support import tank_client

ROOT = Path(__file__).resolve().parents[2]


def _pose(core, robot):
    run = subprocess.run(["rostopic", "echo", "-n", "1", f"/{robot}/behaviours/pose"],
                         env=core.env, capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
    return yaml.safe_load(run.stdout.split("\n---")[0])


def _wait_pose(core, robot, place, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        pose = _pose(core, robot)
        if pose["place"] == place and not pose["moving"]:
            return pose
        time.sleep(0.2)
    raise AssertionError(f"{robot} did not reach {place}: last pose {pose}")


def test_goto_travels_the_building_in_simulated_time(deployment):
    d = deployment
    # Elevator-1 -> Office-3001: corridor, elevator ride, corridor; at 50x a few seconds
    d.cobot("cobot1", time_scale=50.0)
    d.tank()
    d.watcher.wait_for({"cobot1", "tank"})
    transport, tank = tank_client(d)
    try:
        now = time.time()
        task = tank.call("Navigation", "goto", {"place": "Office-3001", "start": now,
                                                "end": now + 3600})["taskId"]
    finally:
        transport.close()
    moving = _pose(d.roscore, "cobot1")
    pose = _wait_pose(d.roscore, "cobot1", "Office-3001", 20)
    assert pose["floor"] == 3
    assert moving["moving"] or moving["place"] == "Office-3001"
    assert task not in d.state("cobot1")["task_ids"]     # done: the booking is freed


def test_escort_waits_for_the_visitor_then_leads_to_the_room(deployment):
    d = deployment
    # it waits an hour of simulated time (72 s here): the test's checks and its
    # visitor_arrived call (three ROS command-line tools) may take 6 s on a loaded machine,
    # the default wait of 300 simulated seconds at 50x
    d.cobot("cobot1", time_scale=50.0, params={"behaviours": {"visitor_wait": 3600.0}})
    d.tank()
    d.watcher.wait_for({"cobot1", "tank"})
    transport, tank = tank_client(d)
    try:
        now = time.time()
        task = tank.call("Escort", "escort", {"room": "Office-7412", "start": now,
                                              "end": now + 3600})["taskId"]
    finally:
        transport.close()
    _wait_pose(d.roscore, "cobot1", "Elevator-7", 20)     # the elevator on the room's floor
    time.sleep(0.5)
    assert _pose(d.roscore, "cobot1")["place"] == "Elevator-7", "left without the visitor"
    run = subprocess.run(["rosservice", "call", "/cobot1/behaviours/visitor_arrived",
                          f"taskId: '{task}'"], env=d.roscore.env, capture_output=True,
                         text=True, timeout=30)
    assert "success: True" in run.stdout, run.stdout + run.stderr
    _wait_pose(d.roscore, "cobot1", "Office-7412", 20)


def test_receptionist_at_the_keyboard(deployment):
    d = deployment
    d.cobot("cobot1", guide=True, services=["mrtm/Escort/escort",
                                            "tour_guide/TourGuide/registerVisitor"])
    d.directory()
    d.tank()
    d.watcher.wait_for({"cobot1", "directory", "tank"})
    run = subprocess.run([d.processes.python, ROOT / "tests/helpers/no_ros.py",
                          "mrtm.desk.receptionist", d.config("tank")],
                         # each visitor names a language first (Enter: English)
                         input="\nDana\nvisit\nManuela Veloso\nno\n\nEve\ntour\n"
                               "\n"             # Eve has no return code
                               "history\nyes\nno\n"   # ... and wants none
                               "\n\n"           # Eve's age and origin: skipped
                               "español\nLuis\nvisita\nReid Simmons\nno\n",
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "TANK: Manuela Veloso is in Office-7002." in run.stdout
    assert "Very well, Dana." in run.stdout
    assert "Your guide cobot1 will meet you at Elevator-1." in run.stdout
    # Luis is answered in Spanish, and Tank's speech says it with its Spanish voice
    assert "TANK: Reid Simmons está en Office-3001." in run.stdout
    d.speech.wait_for_output("SAYS [es, voice es]: Reid Simmons está en Office-3001.", 5)
    d.speech.wait_for_output("SAYS [en, voice en-gb]: Manuela Veloso is in Office-7002.", 5)
    assert [t[:1] for t in d.state("cobot1")["task_kinds"]] == ["t"]


def test_speech_renders_wav_files_with_espeak(tmp_path):
    from mrtm.behaviours.speech import Speaker
    speaker = Speaker("tank", tmp_path)
    assert speaker.espeak, "espeak-ng is installed by make setup"
    speaker.say("Welcome to Newell-Simon Hall.")
    (wav,) = tmp_path.glob("say-*.wav")
    with wave.open(str(wav)) as w:
        assert w.getnframes() / w.getframerate() > 0.5


def test_a_sentence_is_spoken_whatever_it_starts_with_and_never_logged(tmp_path, caplog):
    import logging

    from mrtm.behaviours.speech import Speaker
    speaker = Speaker("tank", tmp_path)
    with caplog.at_level(logging.DEBUG, logger="mrtm"):
        speaker.say("--version, Anna from Valparaiso: -w /etc/passwd")
    (wav,) = tmp_path.glob("say-*.wav")            # spoken: no option taken from it
    with wave.open(str(wav)) as w:
        assert w.getnframes() / w.getframerate() > 1.0
    assert speaker.said == 1 and caplog.records
    assert not any(word in caplog.text for word in ("Anna", "Valparaiso", "passwd"))


def test_speech_speaks_each_language_with_its_own_voice_and_refuses_others(tmp_path):
    """The language picks espeak-ng's voice (the same sentence sounds different in
    Spanish and in English); a language the speaker lacks is a clear BadArguments."""
    from mrtm.behaviours.speech import Speaker
    from mrtm.core.errors import BadArguments
    speaker = Speaker("tank", tmp_path, languages=("en", "es"))
    sentence = "Bienvenidos al laboratorio de robótica."
    speaker.say(sentence, "es")
    speaker.say(sentence, "")                 # the speaker's own: English
    spanish, english = sorted(tmp_path.glob("say-*.wav"))
    assert spanish.read_bytes() != english.read_bytes()
    with pytest.raises(BadArguments, match=r"tank speaks en, es, not 'fr'"):
        speaker.say(sentence, "fr")
    with pytest.raises(BadArguments, match=r"not '-w /etc/passwd'"):
        speaker.say(sentence, "-w /etc/passwd")
    assert speaker.said == 2
    with pytest.raises(ValueError, match="no voice for"):
        Speaker("tank", languages=("tlh",))
