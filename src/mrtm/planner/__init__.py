"""Tour Planner: topic selection (Fig. 7, Eq. 1), content delivery and the overlap rule.

Pure Python over the semantic concepts (``mrtm.semantic``): no ROS, no LCM. The guide
node and ``mrtm-plan`` call the same functions.
"""
from mrtm.planner.delivery import Stop, overlaps, plan_delivery, replan_next, told_items
from mrtm.planner.errors import PlannerError, ScenarioError
from mrtm.planner.floorplan import FLOOR_COST, Distances, Floorplan
from mrtm.planner.scenario import Scenario, load_scenario, parse_scenario
from mrtm.planner.selection import (DETAIL_THRESHOLD, Coverage, Selection, TopicScore,
                                    content_gain, score_topics, select_topic)

__all__ = ["Coverage", "DETAIL_THRESHOLD", "Distances", "FLOOR_COST", "Floorplan",
           "PlannerError", "Scenario", "ScenarioError", "Selection", "Stop", "TopicScore",
           "content_gain", "load_scenario", "overlaps", "parse_scenario", "plan_delivery",
           "replan_next", "score_topics", "select_topic", "told_items"]
