"""SWRL rules as SPARQL updates for the test oracle, written without the engine's rule
compiler (``mrtm.kb.rules``):

* ``PAPER_RULES``: the two rules of the paper's section 5.2, written here by hand from
  the paper's text;
* ``updates(graph)``: every ``swrl:Imp`` of a graph, read from its SWRL RDF with SPARQL
  queries, for rules added to the ontology (the comparison and math built-ins included).

``mrtm.kb.oracle.closure`` runs them with the OWL RL templates to a fixpoint.
"""
from __future__ import annotations

from rdflib import BNode, Graph, URIRef
from rdflib.collection import Collection

GT = "http://example.org/mrtm/guided_tour#"

PAPER_RULES = [
    # MobileRobot(?robot), GuidedTour(?tour), User(?user), hasActivity(?robot, ?tour),
    # hasParticipant(?robot, ?user) -> hasTourParticipant(?tour, ?user)
    f"""PREFIX gt: <{GT}>
    INSERT {{ ?tour gt:hasTourParticipant ?user }} WHERE {{
        ?robot a gt:MobileRobot . ?tour a gt:GuidedTour . ?user a gt:User .
        ?robot gt:hasActivity ?tour . ?robot gt:hasParticipant ?user . }}""",
    # GuidedTour(?tour), User(?user), Content(?content), hasTourParticipant(?tour, ?user),
    # hasContent(?tour, ?content) -> hasKnowledge(?user, ?content)
    f"""PREFIX gt: <{GT}>
    INSERT {{ ?user gt:hasKnowledge ?content }} WHERE {{
        ?tour a gt:GuidedTour . ?user a gt:User . ?content a gt:Content .
        ?tour gt:hasTourParticipant ?user . ?tour gt:hasContent ?content . }}""",
]

_SWRL = "http://www.w3.org/2003/11/swrl#"
_SWRLB = "http://www.w3.org/2003/11/swrlb#"
_COMPARE = {"equal": "=", "notEqual": "!=", "lessThan": "<", "lessThanOrEqual": "<=",
            "greaterThan": ">", "greaterThanOrEqual": ">="}
_MATH = {"add": "+", "subtract": "-", "multiply": "*", "divide": "/"}

_ATOMS = f"""PREFIX swrl: <{_SWRL}>
PREFIX rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#>
SELECT ?imp ?side ?atom ?kind ?pred ?a1 ?a2 ?builtin ?b1 ?b2 WHERE {{
    ?imp a swrl:Imp ; ?side ?list .
    FILTER(?side IN (swrl:body, swrl:head))
    ?list rdf:rest*/rdf:first ?atom .
    ?atom a ?kind .
    OPTIONAL {{ ?atom swrl:classPredicate ?pred }}
    OPTIONAL {{ ?atom swrl:propertyPredicate ?pred }}
    OPTIONAL {{ ?atom swrl:argument1 ?a1 }}
    OPTIONAL {{ ?atom swrl:argument2 ?a2 }}
    OPTIONAL {{ ?atom swrl:builtin ?builtin ; swrl:arguments ?args .
               ?args rdf:first ?b1 ; rdf:rest/rdf:first ?b2 }}
}}"""


def _term(graph: Graph, node) -> str:
    if (node, URIRef("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
            URIRef(_SWRL + "Variable")) in graph:
        return "?v_" + "".join(ch if ch.isalnum() else "_" for ch in str(node).split("#")[-1])
    if isinstance(node, BNode):
        raise ValueError(f"a blank node as a rule argument: {node}")
    return node.n3()


def _bound_result(text: str, atoms: str) -> str:
    """A BIND of a variable the body's atoms bind already is a check of it."""
    if not text.startswith("BIND("):
        return text
    value, _, var = text[len("BIND("):-1].rpartition(" AS ")
    return f"FILTER({var} = {value})" if f"{var} " in atoms + " " else text


def updates(graph: Graph) -> list[str]:
    """``INSERT { head } WHERE { body }`` for every swrl:Imp of ``graph``."""
    rules: dict = {}
    for row in graph.query(_ATOMS):
        side = "head" if str(row.side).endswith("head") else "body"
        rule = rules.setdefault(row.imp, {"body": {}, "head": {}})
        kind = str(row.kind).split("#")[-1]
        if kind == "ClassAtom":
            text = f"{_term(graph, row.a1)} a {row.pred.n3()} ."
        elif kind in ("IndividualPropertyAtom", "DatavaluedPropertyAtom"):
            text = f"{_term(graph, row.a1)} {row.pred.n3()} {_term(graph, row.a2)} ."
        elif kind == "SameIndividualAtom":
            text = f"FILTER({_term(graph, row.a1)} = {_term(graph, row.a2)})"
        elif kind == "DifferentIndividualsAtom":
            text = f"FILTER({_term(graph, row.a1)} != {_term(graph, row.a2)})"
        elif kind == "BuiltinAtom" and str(row.builtin)[len(_SWRLB):] in _MATH:
            # the first argument is the result: bound here (BIND) unless an atom binds it,
            # checked then (the caller's rules do not chain one result into another)
            op = _MATH[str(row.builtin)[len(_SWRLB):]]
            args = [_term(graph, a) for a in Collection(graph, graph.value(
                row.atom, URIRef(_SWRL + "arguments")))]
            value = "(" + f" {op} ".join(args[1:]) + ")"
            text = (f"BIND({value} AS {args[0]})" if args[0].startswith("?")
                    else f"FILTER({args[0]} = {value})")
        elif kind == "BuiltinAtom":
            op = _COMPARE[str(row.builtin)[len(_SWRLB):]]
            text = f"FILTER({_term(graph, row.b1)} {op} {_term(graph, row.b2)})"
        else:
            continue        # another rdf:type of the atom node
        rule[side][row.atom] = text
    out = []
    for rule in rules.values():
        atoms = " ".join(t for t in rule["body"].values() if t[0] == "?")
        body = sorted((_bound_result(t, atoms) for t in rule["body"].values()),
                      key=lambda t: (t.startswith("BIND"), t.startswith("FILTER")))
        subjects = {h.split()[0] for h in rule["head"].values() if h.startswith("?")}
        guards = [f"FILTER(!isLiteral({s}))" for s in sorted(subjects)]
        out.append(f"INSERT {{ {' '.join(rule['head'].values())} }} "
                   f"WHERE {{ {' '.join(body + guards)} }}")
    return out
