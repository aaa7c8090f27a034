"""Behaviours are bound to the catalogue one way (catalogue.bind), on ROS and on LCM, and
every catalogue method has its implementation in the product's behaviour objects."""
import pytest

from mrtm import catalogue
from mrtm.behaviours.cobot import CobotBehaviours
from mrtm.behaviours.directory import Directory
from mrtm.behaviours.speech import Speaker
from mrtm.catalogue import MappingError, bind, method


class Desk:
    def __init__(self):
        self.calls = []

    def goto(self, place, start, end):
        self.calls.append(("goto", place, start, end))
        return {"taskId": "t1"}

    def cancel_task(self, taskId):
        self.calls.append(("cancel", taskId))


def test_camel_case_methods_call_their_snake_case_python_methods():
    desk = Desk()
    bound = bind("Navigation", desk)
    assert set(bound) == {method("Navigation", "goto"), method("Navigation", "cancelTask")}
    assert bound[method("Navigation", "goto")]({"place": "Lab", "start": 1.0, "end": 2.0}) \
        == {"taskId": "t1"}
    assert bound[method("Navigation", "cancelTask")]({"taskId": "t1"}) == {}   # None -> {}
    assert desk.calls == [("goto", "Lab", 1.0, 2.0), ("cancel", "t1")]
    assert list(bind("Navigation", desk, ["cancelTask"])) == [method("Navigation", "cancelTask")]


def test_a_missing_method_is_named_when_bound_not_when_called():
    with pytest.raises(MappingError, match="Desk cannot serve Escort.escort: it has no "
                                           r"method escort\(\)"):
        bind("Escort", Desk())
    with pytest.raises(KeyError, match="unknown interface 'Teleport'"):
        bind("Teleport", Desk())
    with pytest.raises(KeyError, match="no method 'fly'"):
        bind("Navigation", Desk(), ["fly"])


def test_every_catalogue_method_is_implemented_by_a_product_behaviour():
    implementations = {"Directory": Directory, "Speech": Speaker, "Escort": CobotBehaviours,
                       "Navigation": CobotBehaviours, "TourGuide": CobotBehaviours}
    # a visitor's registration is checked by the behaviours (the tour is this robot's),
    # then taken by the tour guide node, which opens its sealed arguments
    elsewhere = {"TourGuide.registerVisitor"}
    assert {i.name for i in catalogue.CATALOGUE} == set(implementations)
    for iface in catalogue.CATALOGUE:
        for m in iface.methods:
            if m.qualname not in elsewhere:
                assert callable(getattr(implementations[iface.name], m.python_name, None)), \
                    m.qualname
    assert {m.qualname for m in catalogue.methods()} >= elsewhere
