"""An indexed, incremental (delta-only) forward-chaining engine over triples.

Facts are indexed by (subject, predicate), (predicate, object) and predicate. Each rule
is compiled once per body atom into a *trigger*: when a new fact matches that atom, the
other atoms are joined in a precomputed order (most-bound first) against the index, so an
update touches only what the new facts reach (semi-naive evaluation). Deletions use
delete-and-rederive (DRed): over-delete every consequence reachable from the removed
facts, then put back what still has a derivation.
"""
from __future__ import annotations

import logging
import operator
from collections import defaultdict
from collections.abc import Iterable

from rdflib import Literal, URIRef
from rdflib.namespace import RDF

from mrtm.kb.rules import Atom, Builtin, Rule, Var, literal_value

log = logging.getLogger(__name__)

__all__ = ["Engine"]

_OPS = {"equal": operator.eq, "notEqual": operator.ne, "lessThan": operator.lt,
        "lessThanOrEqual": operator.le, "greaterThan": operator.gt,
        "greaterThanOrEqual": operator.ge}


def _cost(atom: Atom, bound: set) -> int:
    s = not isinstance(atom.s, Var) or atom.s in bound
    o = not isinstance(atom.o, Var) or atom.o in bound
    if s and o:
        return 0
    if s:
        return 1
    if o:
        return 3 if atom.p == RDF.type else 2
    return 4


def _plan(atoms: list[Atom], filters: tuple[Builtin, ...], bound: set) -> tuple:
    """Order ``atoms`` most-bound first; place each filter once its variables are bound."""
    bound = set(bound)
    steps, left, pending = [], list(atoms), list(filters)
    while True:
        for f in [f for f in pending if f.vars() <= bound]:
            steps.append(f)
            pending.remove(f)
        if not left:
            break
        best = min(left, key=lambda a: _cost(a, bound))
        left.remove(best)
        steps.append(best)
        bound |= best.vars()
    return tuple(steps)


class Engine:
    """Facts, rules and their consequences, kept up to date by ``insert`` and ``delete``.

    ``asserted`` holds the facts given from outside; every other fact is inferred.
    """

    def __init__(self, rules: Iterable[Rule]):
        self.rules: list[Rule] = list(rules)
        self.facts: set[tuple] = set()
        self.asserted: set[tuple] = set()
        self._sp: dict = defaultdict(set)
        self._po: dict = defaultdict(set)
        self._p: dict = defaultdict(set)
        self._triggers: dict = defaultdict(list)
        self._heads: dict = defaultdict(list)
        for ri, rule in enumerate(self.rules):
            for ai, atom in enumerate(rule.body):
                rest = [a for j, a in enumerate(rule.body) if j != ai]
                plan = _plan(rest, rule.filters, atom.vars())
                key = (atom.p, None if isinstance(atom.o, Var) else atom.o)
                self._triggers[key].append((rule, atom, plan))
            for atom in rule.head:
                plan = _plan(list(rule.body), rule.filters, atom.vars())
                self._heads[atom.p].append((rule, atom, plan))
        log.debug("engine: %d rules, %d trigger keys", len(self.rules), len(self._triggers))

    # -- index ----------------------------------------------------------------
    def _index(self, t) -> None:
        s, p, o = t
        self.facts.add(t)
        self._sp[s, p].add(o)
        self._po[p, o].add(s)
        self._p[p].add((s, o))

    def _unindex(self, t) -> None:
        s, p, o = t
        self.facts.discard(t)
        self._sp[s, p].discard(o)
        self._po[p, o].discard(s)
        self._p[p].discard((s, o))

    def objects(self, s, p) -> set:
        """Objects of (s, p, ?)."""
        return self._sp.get((s, p), set())

    def subjects(self, p, o) -> set:
        """Subjects of (?, p, o)."""
        return self._po.get((p, o), set())

    # -- matching -------------------------------------------------------------
    @staticmethod
    def _unify(atom: Atom, fact, env: dict) -> dict | None:
        env = dict(env)
        for term, value in ((atom.s, fact[0]), (atom.p, fact[1]), (atom.o, fact[2])):
            if isinstance(term, Var):
                if env.setdefault(term, value) != value:
                    return None
            elif term != value:
                return None
        return env

    def _solve(self, steps: tuple, i: int, env: dict):
        if i == len(steps):
            yield env
            return
        step = steps[i]
        if isinstance(step, Builtin):
            a, b = (env.get(x, x) if isinstance(x, Var) else x for x in step.args)
            try:
                ok = _OPS[step.op](literal_value(a), literal_value(b))
            except TypeError:
                ok = False
            if ok:
                yield from self._solve(steps, i + 1, env)
            return
        s = env.get(step.s) if isinstance(step.s, Var) else step.s
        o = env.get(step.o) if isinstance(step.o, Var) else step.o
        p = step.p
        if s is not None and o is not None:
            if (s, p, o) in self.facts:
                yield from self._solve(steps, i + 1, env)
        elif s is not None:
            for obj in tuple(self._sp.get((s, p), ())):
                yield from self._solve(steps, i + 1, {**env, step.o: obj})
        elif o is not None:
            for subj in tuple(self._po.get((p, o), ())):
                yield from self._solve(steps, i + 1, {**env, step.s: subj})
        else:
            for subj, obj in tuple(self._p.get(p, ())):
                e = {**env, step.s: subj}
                if step.o == step.s:
                    if subj == obj:
                        yield from self._solve(steps, i + 1, e)
                else:
                    e[step.o] = obj
                    yield from self._solve(steps, i + 1, e)

    @staticmethod
    def _instantiate(atom: Atom, env: dict):
        s = env[atom.s] if isinstance(atom.s, Var) else atom.s
        o = env[atom.o] if isinstance(atom.o, Var) else atom.o
        if isinstance(s, Literal) or not isinstance(atom.p, URIRef):
            return None
        return (s, atom.p, o)

    def _consequences(self, fact):
        """Every head fact some rule derives using ``fact`` for one of its body atoms."""
        for key in ((fact[1], fact[2]), (fact[1], None)):
            for rule, atom, plan in self._triggers.get(key, ()):
                env = self._unify(atom, fact, {})
                if env is None:
                    continue
                for sol in self._solve(plan, 0, env):
                    for h in rule.head:
                        t = self._instantiate(h, sol)
                        if t is not None:
                            yield t

    def _derivable(self, fact) -> bool:
        """True when some rule derives ``fact`` in one step from the current facts."""
        for rule, atom, plan in self._heads.get(fact[1], ()):
            env = self._unify(atom, fact, {})
            if env is not None and next(self._solve(plan, 0, env), None) is not None:
                return True
        return False

    # -- updates --------------------------------------------------------------
    def _propagate(self, queue: list, added: list) -> None:
        while queue:
            fact = queue.pop()
            for t in self._consequences(fact):
                if t not in self.facts:
                    self._index(t)
                    added.append(t)
                    queue.append(t)

    def load_base(self, facts: Iterable[tuple], fire: Iterable[tuple] = ()) -> list[tuple]:
        """Add already-closed facts (the ontology's OWL RL closure) without firing rules,
        then fire the rules on ``fire`` (the ontology's own individuals); return new facts."""
        for t in facts:
            if t not in self.facts:
                self._index(t)
            self.asserted.add(t)
        added: list = []
        self._propagate(list(fire), added)
        return added

    def insert(self, facts: Iterable[tuple]) -> list[tuple]:
        """Assert ``facts``; return every fact new to the closure (asserted or inferred).

        On an exception the engine is rolled back to its state before the call.
        """
        added: list = []
        new_asserted = []
        try:
            queue = []
            for t in facts:
                if t not in self.asserted:
                    self.asserted.add(t)
                    new_asserted.append(t)
                if t not in self.facts:
                    self._index(t)
                    added.append(t)
                    queue.append(t)
            self._propagate(queue, added)
        except BaseException:
            for t in added:
                self._unindex(t)
            self.asserted.difference_update(new_asserted)
            raise
        return added

    def delete(self, facts: Iterable[tuple]) -> list[tuple]:
        """Retract asserted ``facts``; return every fact that left the closure."""
        gone = [t for t in dict.fromkeys(facts) if t in self.asserted]
        if not gone:
            return []
        self.asserted.difference_update(gone)
        over = set(gone)
        queue = list(gone)
        while queue:
            fact = queue.pop()
            for t in self._consequences(fact):
                if t in self.facts and t not in over and t not in self.asserted:
                    over.add(t)
                    queue.append(t)
        for t in over:
            self._unindex(t)
        back = [t for t in over if t in self.asserted or self._derivable(t)]
        added: list = []
        for t in back:
            if t not in self.facts:
                self._index(t)
                added.append(t)
        self._propagate(list(added), added)
        restored = set(added)
        return [t for t in over if t not in restored]

    def inferred(self) -> set[tuple]:
        """Facts in the closure that were not asserted."""
        return self.facts - self.asserted
