"""The test-set generator: seeded determinism, the paper's content distribution, Turtle."""
from __future__ import annotations

import subprocess
import sys

from mrtm.evaluation import TOPICS, SetConfig, generate_set
from mrtm.evaluation.generator import individuals
from mrtm.kb import KnowledgeBase
from mrtm.semantic.concepts import DETAILS, INTRODUCTION


def _fingerprint(test):
    return (sorted((c.id, c.topic, c.level, c.location, c.details) for c in test.contents.values()),
            [(r.id, sorted(r.topics), r.participants) for r in test.robots],
            sorted((p.id, sorted(p.interests), sorted(p.profile.items()))
                   for p in test.participants.values()))


def test_same_seed_same_set_and_different_seed_differs():
    a, b = generate_set(seed=7), generate_set(seed=7)
    assert _fingerprint(a) == _fingerprint(b)
    assert _fingerprint(a) != _fingerprint(generate_set(seed=8))


def test_same_seed_same_set_in_another_process():
    code = ("from mrtm.evaluation import generate_set; t = generate_set(seed=11); "
            "print(sorted((c.id, c.topic, c.level, c.location) for c in t.contents.values()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={"PYTHONHASHSEED": "123"}).stdout.strip()
    here = generate_set(seed=11)
    assert out == str(sorted((c.id, c.topic, c.level, c.location)
                             for c in here.contents.values()))


def test_content_distribution_is_the_papers():
    """Per office: P(first topic) = .5, P(second) = .5, P(details | introduction) = .5,
    the two topics differ; 9 x 999 offices make the tolerances 5 standard errors."""
    cfg = SetConfig(offices_per_floor=999)
    test = generate_set(cfg, seed=1)
    offices = cfg.floors * cfg.offices_per_floor
    intros = [c for c in test.contents.values() if c.level == INTRODUCTION]
    details = [c for c in test.contents.values() if c.level == DETAILS]
    by_office: dict[str, list] = {}
    for c in intros:
        by_office.setdefault(c.location, []).append(c)
    assert all(len(v) <= 2 for v in by_office.values())
    assert all(v[0].topic != v[1].topic for v in by_office.values() if len(v) == 2)
    se = (0.25 / offices) ** 0.5
    assert abs(len(intros) / offices - 1.0) < 5 * 2 ** 0.5 * se       # two Bernoulli(.5)
    two = sum(1 for v in by_office.values() if len(v) == 2) / offices
    assert abs(two - 0.25) < 5 * (0.25 * 0.75 / offices) ** 0.5
    share = len(details) / len(intros)
    assert abs(share - 0.5) < 5 * (0.25 / len(intros)) ** 0.5
    assert all(len(c.details) <= 1 for c in intros)
    assert {d for c in intros for d in c.details} == {c.id for c in details}
    for d in details:
        parent = next(c for c in by_office[d.location] if d.id in c.details)
        assert parent.topic == d.topic
    counts = {t: sum(1 for c in intros if c.topic == t) for t in TOPICS}
    for t in TOPICS:        # topics uniform
        assert abs(counts[t] / len(intros) - 0.25) < 5 * (0.25 * 0.75 / len(intros)) ** 0.5


def test_interests_are_drawn_from_the_topic_list():
    cfg = SetConfig(robots=4, participants_per_robot=6)
    test = generate_set(cfg, seed=2)
    assert all(len(r.topics) == cfg.robot_interests and r.topics <= set(TOPICS)
               for r in test.robots)
    assert all(len(p.interests) == cfg.participant_interests and p.interests <= set(TOPICS)
               for p in test.participants.values())
    groups = [p for r in test.robots for p in r.participants]
    assert sorted(groups) == sorted(test.participants) and len(groups) == 24


def test_turtle_loads_into_the_kb_as_the_same_concepts(small_set):
    kb = KnowledgeBase(robot="cobot1")
    kb.load_turtle(small_set.to_turtle())
    got = {c.id: c for c in kb.contents()}
    assert set(got) == set(small_set.contents)
    for cid, c in small_set.contents.items():
        k = got[cid]
        assert (k.topic, k.level, k.location, k.details) == (c.topic, c.level, c.location,
                                                            c.details)
    for r in small_set.robots:
        kr = kb.robot(r.id)
        assert kr.topics == r.topics and set(kr.participants) == set(r.participants)
    for p in small_set.participants.values():
        assert kb.participant(p.id).interests == p.interests
    assert individuals(small_set.to_graph()) > len(small_set.contents)
