"""The ontology compiled once: its OWL RL closure (owlrl) and its rules, cached on disk.

The cache key is a SHA-256 fingerprint of the ontology files' bytes, the owlrl version,
the cache format and the source of the rule compiler and of this module (the pickled rules
are their objects), so editing the ontology (a new axiom, a new SWRL rule) or the compiler
recompiles it. The cache folder is ``$MRTM_CACHE_DIR`` (default ``~/.cache/mrtm``).
"""
from __future__ import annotations

import hashlib
import logging
import os
import pickle
import tempfile
from dataclasses import dataclass
from pathlib import Path

import owlrl
from rdflib import Graph

from mrtm.kb.errors import KbError, KbSyntaxError
from mrtm.kb.rules import Rule, owl_rules, swrl_rules
from mrtm.kb.vocab import is_schema

log = logging.getLogger(__name__)

__all__ = ["Compiled", "compile_ontology", "fingerprint", "cache_dir", "parse_turtle",
           "full_owlrl_closure"]

_FORMAT = 3          # 3: rule variables are str (mrtm.kb.rules.Var)


@dataclass
class Compiled:
    """What a knowledge base needs from its ontology."""
    fingerprint: str
    asserted: list[tuple]        # the ontology's own triples
    closure: list[tuple]         # asserted + OWL RL consequences (owlrl)
    individuals: list[tuple]     # instance triples of the ontology, to fire the rules on
    swrl: list[Rule]
    owl: list[Rule]
    from_cache: bool = False

    @property
    def rules(self) -> list[Rule]:
        return self.owl + self.swrl


def cache_dir() -> Path:
    """``$MRTM_CACHE_DIR`` or ``~/.cache/mrtm``."""
    return Path(os.environ.get("MRTM_CACHE_DIR") or Path.home() / ".cache" / "mrtm")


def _compiler_source() -> bytes:
    from mrtm.kb import rules
    return Path(rules.__file__).read_bytes() + Path(__file__).read_bytes()


def fingerprint(paths) -> str:
    """SHA-256 over the files' bytes (in order), owlrl's version, the cache format and the
    rule compiler's source."""
    h = hashlib.sha256(f"mrtm-kb/{_FORMAT}/owlrl-{owlrl.__version__}".encode())
    h.update(hashlib.sha256(_compiler_source()).digest())
    for path in paths:
        try:
            data = Path(path).read_bytes()
        except OSError as exc:
            raise KbError(f"cannot read ontology {path}: {exc}") from exc
        h.update(len(data).to_bytes(8, "big"))
        h.update(data)
    return h.hexdigest()


def parse_turtle(source, graph: Graph | None = None, *, data: str | bytes | None = None,
                 name: str = "<string>") -> Graph:
    """Parse Turtle from a path (or ``data``) into a new graph; KbSyntaxError names the line."""
    g = Graph() if graph is None else graph
    try:
        if data is not None:
            g.parse(data=data, format="turtle")
        else:
            name = str(source)
            g.parse(str(source), format="turtle")
    except OSError as exc:
        raise KbError(f"cannot read {name}: {exc}") from exc
    except Exception as exc:  # rdflib raises BadSyntax and assorted errors; all are input errors
        line = getattr(exc, "lines", None)
        line = line + 1 if isinstance(line, int) else None
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        text = next((ln for ln in lines if ln.startswith("Bad syntax")),
                    lines[0] if lines else type(exc).__name__).removesuffix(" at ^ in:")
        where = f"{name}, line {line}" if line else name
        raise KbSyntaxError(f"malformed Turtle in {where}: {text}", line=line) from exc
    return g


def full_owlrl_closure(graph: Graph) -> Graph:
    """Expand ``graph`` in place with owlrl's OWL RL closure (the slow baseline); return it."""
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    return graph


def _individual(t) -> bool:
    s, p, o = t
    if p.endswith("#type"):
        return not is_schema(o)
    return not is_schema(p)


def _compile(paths, fp: str) -> Compiled:
    g = Graph()
    for path in paths:
        parse_turtle(path, g)
    asserted = list(g)
    swrl = swrl_rules(g)
    closed = full_owlrl_closure(g)
    closure = [t for t in closed if not (t[1].endswith("#sameAs") and t[0] == t[2])]
    owl = owl_rules(closed)
    individuals = [t for t in closure if _individual(t)]
    return Compiled(fp, asserted, closure, individuals, swrl, owl)


def compile_ontology(paths, use_cache: bool = True) -> Compiled:
    """The compiled ontology of ``paths``, from the cache when its fingerprint matches."""
    paths = [Path(p) for p in paths]
    fp = fingerprint(paths)
    file = cache_dir() / f"ontology-{fp[:32]}.pickle"
    if use_cache and file.exists():
        try:
            with open(file, "rb") as fh:
                compiled = pickle.load(fh)
            if isinstance(compiled, Compiled) and compiled.fingerprint == fp:
                compiled.from_cache = True
                return compiled
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, TypeError) as exc:
            log.warning("ignoring unreadable ontology cache %s: %s", file, exc)
    compiled = _compile(paths, fp)
    if use_cache:
        try:
            file.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=file.parent, suffix=".tmp")
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(compiled, fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, file)
        except OSError as exc:
            log.warning("cannot write ontology cache %s: %s", file, exc)
    return compiled
