"""The paper's test case 2 (§6.1, Fig. 1) with no harness help: a visitor at Tank's desk
(scripted input) asks for a tour with their interests; Tank books a guide through its
MRTM and hands the visitor to it (TourGuide.registerVisitor). The booked guide's group then
holds that visitor with those interests, and its first topic is one the visitor wants.
Every part a real process: the CoBot (roslaunch), Tank's MRTM and speech, the desk."""

import pytest

from mrtm.core.errors import NoProvider, UnknownTask
from mrtm.launch.team import TeamWatcher
from mrtm.teambus.transports import open_transport
from tests_support import TWO_GUIDES_CONTENT as CONTENT
from tests_support import tank_client
from tests_support import until as _until

NIA = {"name": "Nia", "wants": "tour", "interests": ["people"], "consent": True, "age": 31,
       "origin": "Kenya"}


def test_a_visitor_at_tanks_desk_is_in_the_booked_guides_group(deployment):
    d = deployment
    # a guide that knows research and people, with nobody in its group
    d.cobot("cobot1", guide=True, content=CONTENT, topics="[research, people]",
            start_place="Elevator-7", time_scale=20.0,
            services=["tour_guide/TourGuide/registerVisitor", "mrtm/TourGuide/startTour"])
    d.tank()
    topics = []                                   # every topic cobot1 announces, in order
    guides = TeamWatcher(d.team_bus, str(d.key_file), status=True,
                         on_status=lambda s: s.topic and topics.append(s.topic))
    wire = []                                     # the hand-over as it travels
    bus = open_transport(d.team_bus)
    bus.subscribe(r"MRTM_REQ\.cobot1\.TourGuide\.registerVisitor",
                  lambda channel, data: wire.append(data))
    try:
        d.watcher.wait_for({"cobot1", "tank"})
        outcome, = d.receptionist([NIA], timeout=60)
        assert outcome["result"] == "tour_booked" and outcome["robot"] == "cobot1", outcome
        # the tour's meeting place (the guide is on its way there from floor 7)
        assert "TANK: Your guide cobot1 will meet you at Elevator-1. Enjoy the tour!" in \
            d.transcript
        pid = outcome["visitor"]

        def nia():
            s = guides.statuses().get("cobot1")
            return s and next((m for m in s.group if m.id == pid), None)
        member = _until(nia, 15, "Nia in cobot1's group")
        assert member.interests == ("people",)
        assert (member.name, member.age, member.origin) == ("Nia", "31", "Kenya")
        assert member.picture                    # the avatar Tank drew for her
        # the tour it holds, as behaviours/state says: a topic of its own, which may reach
        # the guide after the registration did
        _until(lambda: guides.statuses()["cobot1"].tour == outcome["task"], 10,
               "cobot1's status naming the tour it holds")
        state = d.state("cobot1")                # the one booking: the tour
        assert state["task_ids"] == [outcome["task"]] and state["task_kinds"] == ["tour"]
        # cobot1's first topic is one she wants, though it knows research too
        assert _until(lambda: topics, 15, "cobot1's first topic")[0] == "people"
        # her name and origin crossed the team bus sealed
        assert wire and not any(b"Nia" in m or b"Kenya" in m for m in wire)
        assert pid.encode() in wire[0]

        # a tour that is not, or no longer, there: a clear error, from the right robot
        transport, tank = tank_client(d)
        try:
            args = {"visitor": "v-00000001", "name": "", "age": "", "origin": "",
                    "interests": "people", "picture": "", "language": "", "consent": False}
            with pytest.raises(UnknownTask, match="cobot1 has no task 'cobot1:nope-1'"):
                tank.call("TourGuide", "registerVisitor", {"taskId": "cobot1:nope-1", **args})
            with pytest.raises(NoProvider, match="cobot9"):
                tank.call("TourGuide", "registerVisitor", {"taskId": "cobot9:x-1", **args})
            tank.call("Navigation", "cancelTask", {"taskId": outcome["task"]})
            with pytest.raises(UnknownTask, match="is over .it was cancelled"):
                tank.call("TourGuide", "registerVisitor", {"taskId": outcome["task"], **args})
        finally:
            transport.close()
    finally:
        guides.close()
        bus.close()
