"""An indexed, incremental (delta-only) forward-chaining engine over triples.

Facts are indexed by subject -> predicate -> objects, (predicate, object) -> subjects and
predicate -> objects; each fact is held once, in those indexes, and each term as one
object. Each rule is compiled once per body atom into a *trigger*: when a new fact matches
that atom, the other atoms are joined in a precomputed order (most-bound first) against
the index, so an update touches only what the new facts reach (semi-naive evaluation); a
rule of one body atom fires without a join. Deletions use delete-and-rederive (DRed):
over-delete every consequence reachable from the removed facts, then put back what still
has a derivation.
"""
from __future__ import annotations

import logging
import operator
from collections import defaultdict
from collections.abc import Iterable
from collections.abc import Set as AbcSet

from rdflib import Literal, URIRef
from rdflib.namespace import RDF

from mrtm.kb.rules import MATH, Atom, Builtin, Rule, Var, literal_value, math_result

log = logging.getLogger(__name__)

__all__ = ["Engine"]

_NONE: frozenset = frozenset()
_LITERALS = {Literal}      # rdflib's terms are ABCs: isinstance is slow on a hot path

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


def _same_number(term, result) -> bool:
    """Whether ``term`` is a literal of the same numeric value as ``result``."""
    try:
        return literal_value(term) == literal_value(result) and \
            not isinstance(literal_value(term), (str, bool))
    except TypeError:
        return False


def _plan(atoms: list[Atom], filters: tuple[Builtin, ...], bound: set) -> tuple:
    """Order ``atoms`` most-bound first; place each built-in once the variables it needs
    are bound (a math built-in then binds its result)."""
    bound = set(bound)
    steps, left, pending = [], list(atoms), list(filters)
    while True:
        while ready := [f for f in pending if f.needs() <= bound]:
            for f in ready:            # a math built-in's result may ready another
                steps.append(f)
                pending.remove(f)
                bound |= f.binds()
        if not left:
            break
        best = min(left, key=lambda a: _cost(a, bound))
        left.remove(best)
        steps.append(best)
        bound |= best.vars()
    return tuple(steps)


def _direct(rule: Rule, atom: Atom, plan: tuple):
    """For a rule whose only body atom is ``atom`` (no join, no filter) and whose subject
    matches any term: (whether subject and object must be the same term, head templates
    (s, p, o) where an int is the position of the fact to take); None otherwise."""
    if plan or rule.filters or not isinstance(atom.s, Var):
        return None
    where = {atom.s: 0}
    if isinstance(atom.o, Var):
        where.setdefault(atom.o, 2)
    heads = []
    for h in rule.head:
        if not isinstance(h.p, URIRef):
            return None
        heads.append((where[h.s] if isinstance(h.s, Var) else h.s, h.p,
                      where[h.o] if isinstance(h.o, Var) else h.o))
    return (isinstance(atom.o, Var) and atom.o == atom.s), tuple(heads)


class _Facts(AbcSet):
    """The engine's facts as a read-only set of triples, served from its indexes."""

    __slots__ = ("_engine",)

    def __init__(self, engine: "Engine"):
        self._engine = engine

    def __contains__(self, t) -> bool:
        try:
            s, p, o = t
        except (TypeError, ValueError):
            return False
        return o in self._engine.objects(s, p)

    def __iter__(self):
        for s, by_p in tuple(self._engine._s.items()):
            for p, objs in tuple(by_p.items()):
                for o in tuple(objs):
                    yield (s, p, o)

    def __len__(self) -> int:
        return self._engine._count

    __hash__ = None

    @classmethod
    def _from_iterable(cls, it):
        return set(it)


class Engine:
    """Facts, rules and their consequences, kept up to date by ``insert`` and ``delete``.

    ``asserted`` holds the facts given from outside; every other fact is inferred.
    ``facts`` is every fact, a read-only set view of the indexes (no tuple is kept per
    fact): subject -> predicate -> objects, (predicate, object) -> subjects, and
    predicate -> objects. An index entry that empties is dropped, so removing facts
    gives their memory back.
    """

    def __init__(self, rules: Iterable[Rule]):
        self._canon: dict = {}
        self._canon_kept = 0
        self.rules: list[Rule] = [self._canon_rule(r) for r in rules]
        self.asserted: set[tuple] = set()
        self._s: dict = {}
        self._po: dict = {}
        self._pk: dict = {}
        self._count = 0
        self._held: AbcSet = _NONE          # facts queued in _propagate, not yet joined
        self._triggers: dict = defaultdict(list)
        self._heads: dict = defaultdict(list)
        for ri, rule in enumerate(self.rules):
            for ai, atom in enumerate(rule.body):
                rest = [a for j, a in enumerate(rule.body) if j != ai]
                plan = _plan(rest, rule.filters, atom.vars())
                key = (atom.p, None if isinstance(atom.o, Var) else atom.o)
                self._triggers[key].append((rule, atom, plan, _direct(rule, atom, plan)))
            for atom in rule.head:
                plan = _plan(list(rule.body), rule.filters, atom.vars())
                key = (atom.p, None if isinstance(atom.o, Var) else atom.o)
                self._heads[key].append((rule, atom, plan))
        log.debug("engine: %d rules, %d trigger keys", len(self.rules), len(self._triggers))

    @property
    def facts(self) -> _Facts:
        """Every fact (a view made on each access: the engine holds no cycle)."""
        return _Facts(self)

    # -- terms ----------------------------------------------------------------
    # Every term is kept as one object (the first seen), so that index lookups find
    # keys by identity instead of calling rdflib's Python-level __eq__, and equal terms
    # are stored once.
    def _term(self, x):
        return x if isinstance(x, Var) else self._canon.setdefault(x, x)

    def canonical(self, x):
        """The engine's own object for a term equal to ``x`` (``x`` if it has none)."""
        return self._canon.get(x, x)

    def _canon_fact(self, t) -> tuple:
        c = self._canon
        return (c.setdefault(t[0], t[0]), c.setdefault(t[1], t[1]), c.setdefault(t[2], t[2]))

    def _canon_rule(self, rule: Rule) -> Rule:
        def atom(a):
            return Atom(self._term(a.s), self._term(a.p), self._term(a.o))
        return Rule(rule.name, tuple(atom(a) for a in rule.body),
                    tuple(atom(a) for a in rule.head),
                    tuple(Builtin(f.op, tuple(self._term(x) for x in f.args))
                          for f in rule.filters))

    def recanon(self, slack: float = 2.0) -> None:
        """Keep only the terms still in a fact or a rule, once the table of terms has
        grown ``slack`` times its size at the last clean-up (after removing many facts)."""
        if len(self._canon) < slack * self._canon_kept:
            return
        live = {}
        for rule in self.rules:
            terms = [x for a in rule.body + rule.head for x in (a.s, a.p, a.o)]
            for x in terms + [x for f in rule.filters for x in f.args]:
                if not isinstance(x, Var):
                    live[x] = x
        for s, by_p in self._s.items():
            live[s] = s
            for p, objs in by_p.items():
                live[p] = p
                for o in objs:
                    live[o] = o
        self._canon = live
        self._canon_kept = len(live)

    # -- index ----------------------------------------------------------------
    def _has(self, t) -> bool:
        by_p = self._s.get(t[0])
        return by_p is not None and t[2] in by_p.get(t[1], _NONE)

    def _index(self, t) -> None:
        s, p, o = t
        by_p = self._s.get(s)
        if by_p is None:
            by_p = self._s[s] = {}
        objs = by_p.get(p)
        if objs is None:
            by_p[p] = {o}
        else:
            objs.add(o)
        subs = self._po.get((p, o))
        if subs is None:
            self._po[p, o] = {s}
            keys = self._pk.get(p)
            if keys is None:
                self._pk[p] = {o}
            else:
                keys.add(o)
        else:
            subs.add(s)
        self._count += 1

    def _unindex(self, t) -> None:
        s, p, o = t
        by_p = self._s.get(s)
        objs = by_p.get(p) if by_p is not None else None
        if objs is None or o not in objs:
            return
        objs.discard(o)
        if not objs:
            del by_p[p]
            if not by_p:
                del self._s[s]
        subs = self._po[p, o]
        subs.discard(s)
        if not subs:
            del self._po[p, o]
            keys = self._pk[p]
            keys.discard(o)
            if not keys:
                del self._pk[p]
        self._count -= 1

    def objects(self, s, p) -> AbcSet:
        """Objects of (s, p, ?) (the engine's own set: do not change it)."""
        by_p = self._s.get(s)
        return by_p.get(p, _NONE) if by_p is not None else _NONE

    def subjects(self, p, o) -> AbcSet:
        """Subjects of (?, p, o) (the engine's own set: do not change it)."""
        return self._po.get((p, o), _NONE)

    def predicates(self, s) -> tuple:
        """Predicates of (s, ?, ?)."""
        by_p = self._s.get(s)
        return tuple(by_p) if by_p is not None else ()

    def match(self, s=None, p=None, o=None):
        """Every fact matching a pattern (None matches anything)."""
        if s is not None:
            by_p = self._s.get(s)
            if not by_p:
                return
            for pp in ((p,) if p is not None else tuple(by_p)):
                objs = by_p.get(pp, _NONE)
                if o is not None:
                    if o in objs:
                        yield (s, pp, o)
                else:
                    for oo in tuple(objs):
                        yield (s, pp, oo)
        elif p is not None:
            for oo in ((o,) if o is not None else tuple(self._pk.get(p, ()))):
                for ss in tuple(self._po.get((p, oo), ())):
                    yield (ss, p, oo)
        elif o is not None:
            for pp, objs in tuple(self._pk.items()):
                if o in objs:
                    for ss in tuple(self._po.get((pp, o), ())):
                        yield (ss, pp, o)
        else:
            yield from self.facts

    # -- matching -------------------------------------------------------------
    @staticmethod
    def _unify(atom: Atom, fact, env: dict) -> dict | None:
        # terms are canonical (see _term): equal terms are the same object
        env = dict(env)
        for term, value in ((atom.s, fact[0]), (atom.p, fact[1]), (atom.o, fact[2])):
            if isinstance(term, Var):
                if env.setdefault(term, value) is not value:
                    return None
            elif term is not value:
                return None
        return env

    def _solve(self, steps: tuple, i: int, env: dict):
        if i == len(steps):
            yield env
            return
        step = steps[i]
        if isinstance(step, Builtin):
            args = [env.get(x, x) if isinstance(x, Var) else x for x in step.args]
            if step.op in MATH:
                result = math_result(step.op, args[1:])
                if result is None:
                    return
                target = step.args[0]
                if isinstance(target, Var) and target not in env:
                    yield from self._solve(steps, i + 1, {**env, target: self._term(result)})
                elif _same_number(args[0], result):
                    yield from self._solve(steps, i + 1, env)
                return
            try:
                ok = _OPS[step.op](literal_value(args[0]), literal_value(args[1]))
            except TypeError:
                ok = False
            if ok:
                yield from self._solve(steps, i + 1, env)
            return
        s = env.get(step.s) if isinstance(step.s, Var) else step.s
        o = env.get(step.o) if isinstance(step.o, Var) else step.o
        p = step.p
        held = self._held
        if s is not None and o is not None:
            if self._has((s, p, o)) and not (held and (s, p, o) in held):
                yield from self._solve(steps, i + 1, env)
        elif s is not None:
            for obj in tuple(self.objects(s, p)):
                if not (held and (s, p, obj) in held):
                    yield from self._solve(steps, i + 1, {**env, step.o: obj})
        elif o is not None:
            for subj in tuple(self._po.get((p, o), ())):
                if not (held and (subj, p, o) in held):
                    yield from self._solve(steps, i + 1, {**env, step.s: subj})
        else:
            for subj, _, obj in tuple(self.match(None, p, None)):
                if held and (subj, p, obj) in held:
                    continue
                e = {**env, step.s: subj}
                if step.o == step.s:
                    if subj is obj:
                        yield from self._solve(steps, i + 1, e)
                else:
                    e[step.o] = obj
                    yield from self._solve(steps, i + 1, e)

    @staticmethod
    def _instantiate(atom: Atom, env: dict):
        s = env[atom.s] if isinstance(atom.s, Var) else atom.s
        o = env[atom.o] if isinstance(atom.o, Var) else atom.o
        if s.__class__ in _LITERALS or not isinstance(atom.p, URIRef):
            return None
        return (s, atom.p, o)

    def _consequences(self, fact, gone=None):
        """Every head fact some rule derives using ``fact`` for one of its body atoms
        (but none naming a term of ``gone``: those go anyway, see ``delete``)."""
        for key in ((fact[1], fact[2]), (fact[1], None)):
            for rule, atom, plan, direct in self._triggers.get(key, ()):
                if direct is not None:            # one body atom, nothing to join
                    same, heads = direct
                    if same and fact[0] is not fact[2]:
                        continue
                    for s_at, p, o_at in heads:
                        s = fact[s_at] if s_at.__class__ is int else s_at
                        if s.__class__ not in _LITERALS:
                            yield (s, p, fact[o_at] if o_at.__class__ is int else o_at)
                    continue
                env = self._unify(atom, fact, {})
                if env is None:
                    continue
                if gone and all(any(env.get(x, x) in gone for x in (h.s, h.o))
                                for h in rule.head):
                    continue                      # every head names a gone term
                for sol in self._solve(plan, 0, env):
                    for h in rule.head:
                        t = self._instantiate(h, sol)
                        if t is not None:
                            yield t

    def _derivable(self, fact) -> bool:
        """True when some rule derives ``fact`` in one step from the current facts."""
        for key in ((fact[1], fact[2]), (fact[1], None)):
            for rule, atom, plan in self._heads.get(key, ()):
                env = self._unify(atom, fact, {})
                if env is not None and next(self._solve(plan, 0, env), None) is not None:
                    return True
        return False

    # -- updates --------------------------------------------------------------
    def _propagate(self, queue: list, added: list) -> None:
        # A fact still queued is left out of the joins: the derivations that need it are
        # found when its own turn comes, so each is found once, not once per new fact.
        held = self._held = set(queue)
        try:
            while queue:
                fact = queue.pop()
                held.discard(fact)
                for t in self._consequences(fact):
                    if not self._has(t):
                        self._index(t)
                        added.append(t)
                        queue.append(t)
                        held.add(t)
        finally:
            self._held = _NONE

    def load_base(self, facts: Iterable[tuple], fire: Iterable[tuple] = ()) -> list[tuple]:
        """Add already-closed facts (the ontology's OWL RL closure) without firing rules,
        then fire the rules on ``fire`` (the ontology's own individuals); return new facts."""
        for t in facts:
            t = self._canon_fact(t)
            if not self._has(t):
                self._index(t)
            self.asserted.add(t)
        added: list = []
        self._propagate([self._canon_fact(t) for t in fire], added)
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
                t = self._canon_fact(t)
                if t not in self.asserted:
                    self.asserted.add(t)
                    new_asserted.append(t)
                if not self._has(t):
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

    def delete(self, facts: Iterable[tuple], gone_terms=frozenset()) -> list[tuple]:
        """Retract asserted ``facts``; return every fact that left the closure.

        ``gone_terms`` are terms whose every asserted fact is among ``facts``: every fact
        naming one of them goes (rules only carry terms from their body to their head,
        so none can be derived again), found from the index rather than by the rules."""
        gone = [t for t in dict.fromkeys(map(self._canon_fact, facts)) if t in self.asserted]
        if not gone:
            return []
        self.asserted.difference_update(gone)
        over = set(gone)
        queue = list(gone)
        terms = {self._term(x) for x in gone_terms}
        for x in terms:
            for t in list(self.match(x)) + list(self.match(None, None, x)):
                if t not in over and t not in self.asserted:
                    over.add(t)
                    queue.append(t)
        while queue:
            fact = queue.pop()
            for t in self._consequences(fact, terms):
                if self._has(t) and t not in over and t not in self.asserted:
                    over.add(t)
                    queue.append(t)
        for t in over:
            self._unindex(t)
        back = [t for t in over if t in self.asserted or (
            not (terms and (t[0] in terms or t[2] in terms)) and self._derivable(t))]
        added: list = []
        for t in back:
            if not self._has(t):
                self._index(t)
                added.append(t)
        self._propagate(list(added), added)
        restored = set(added)
        return [t for t in over if t not in restored]

    def inferred(self) -> set[tuple]:
        """Facts in the closure that were not asserted."""
        return self.facts - self.asserted
