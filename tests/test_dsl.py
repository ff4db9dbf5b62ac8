"""The rule DSL: precedence, hedges, consequents, grids, locations, round trip, golden errors."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from itertools import product
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyengine.config.source import parse_yaml
from fuzzyengine.dsl.parser import KEYWORDS, format_rule, format_statement, parse_rules
from fuzzyengine.dsl.statements import (
    HEDGES,
    And,
    Atom,
    Consequent,
    Grid,
    GridAxis,
    Not,
    Or,
    Premise,
    Rule,
    Statement,
    power_hedge,
)
from fuzzyengine.errors import ConfigError, Location

ROOT = Path(__file__).resolve().parent.parent


def rule(text: str) -> Rule:
    """The single rule ``text`` holds."""
    (statement,) = parse_rules(text)
    assert isinstance(statement, Rule)
    return statement


def premise(condition: str) -> Premise:
    return rule(f"if {condition} then v is ?").premise


A, B, C, D = (Atom(name, "t") for name in "abcd")


@pytest.mark.parametrize(("condition", "tree"), [
    ("a is t", A),
    ("(a is t)", A),
    ("a is t and b is t and c is t", And((A, B, C))),
    ("a is t or b is t or c is t", Or((A, B, C))),
    ("a is t or b is t and c is t", Or((A, And((B, C))))),
    ("a is t and b is t or c is t and d is t", Or((And((A, B)), And((C, D))))),
    ("(a is t or b is t) and c is t", And((Or((A, B)), C))),
    ("not a is t and b is t", And((Not(A), B))),
    ("not (a is t or b is t)", Not(Or((A, B)))),
    ("not not a is t", Not(Not(A))),
    # Only a chain flattens; written parentheses keep their node.
    ("a is t and (b is t and c is t)", And((A, And((B, C))))),
    ("((a is t))", A),
], ids=lambda value: value if isinstance(value, str) else "")
def test_not_binds_tighter_than_and_tighter_than_or(condition: str, tree: Premise) -> None:
    assert premise(condition) == tree


def test_hedges_are_kept_in_order_and_not_before_a_term_is_a_hedge() -> None:
    assert premise("x is very somewhat low") == Atom("x", "low", ("very", "somewhat"))
    assert premise("x is not low") == Atom("x", "low", ("not",))
    assert premise("x is very not low") == Atom("x", "low", ("very", "not"))
    assert rule("if x is low then v is extremely fast").consequents == (
        Consequent("v", term="fast", hedges=("extremely",)),)


def test_seldom_is_a_hedge_and_round_trips() -> None:
    assert premise("x is seldom very low") == Atom("x", "low", ("seldom", "very"))
    text = "if x is seldom low then v is seldom fast"
    assert format_rule(rule(text)) == text
    with pytest.raises(ConfigError, match="'seldom' is a reserved word"):
        parse_rules("if x is low then seldom is 1")


def test_a_power_hedge_composes_like_the_others_and_round_trips() -> None:
    """``^h`` is x^h, any h > 0; hedges apply right to left, so ``^3 very`` is (x^2)^3."""
    assert premise("x is ^3 very low") == Atom("x", "low", ("^3", "very"))
    assert premise("x is not ^2.5e-1 low") == Atom("x", "low", ("not", "^0.25"))
    assert premise("x is ^3.0 low") == premise("x is ^3 low") == Atom("x", "low", (power_hedge(3),))
    text = "if x is ^1.5 low then v is ^0.3333333333333333 fast"
    assert format_rule(rule(text)) == text
    assert rule(text).consequents[0].hedges == (power_hedge(1 / 3),)


def test_numeric_and_learned_consequents_separated_by_comma_or_and() -> None:
    r = rule("if x is low then a is -0.5, b is 1e-3 and c is ?, d is +2 and e is .5, f is 3.")
    assert r.consequents == (
        Consequent("a", centre=-0.5), Consequent("b", centre=0.001),
        Consequent("c", learned=True), Consequent("d", centre=2.0),
        Consequent("e", centre=0.5), Consequent("f", centre=3.0))
    assert all(isinstance(c.centre, float) for c in r.consequents if not c.learned)


@pytest.mark.parametrize(("suffix", "weight"), [("", 1.0), (" with 0.5", 0.5), (" with 0", 0.0),
                                                  (" with 1", 1.0), (" with 2.5e-1", 0.25)])
def test_weights(suffix: str, weight: float) -> None:
    assert rule(f"if x is low then v is 1{suffix}").weight == weight


def test_grids_with_all_terms_or_a_subset() -> None:
    statements = parse_rules("grid d1, d2, d3 then v is ?, dtheta is 0.5\n"
                             "grid psi, z in [NR, FR] then v is slow with 0.25")
    assert statements == [
        Grid((GridAxis("d1"), GridAxis("d2"), GridAxis("d3")),
             (Consequent("v", learned=True), Consequent("dtheta", centre=0.5))),
        Grid((GridAxis("psi"), GridAxis("z", ("NR", "FR"))), (Consequent("v", term="slow"),),
             weight=0.25),
    ]


def test_comments_and_newlines_are_insignificant_and_every_rule_gets_the_tag() -> None:
    text = """# heading comment
    if x   # a comment between tokens
       is low and
       y is high then v is 1   # trailing
    if x is high then v is 2 # another
    """
    assert parse_rules(text, tag="seed") == [
        Rule(And((Atom("x", "low"), Atom("y", "high"))), (Consequent("v", centre=1.0),),
             tag="seed"),
        Rule(Atom("x", "high"), (Consequent("v", centre=2.0),), tag="seed"),
    ]
    assert parse_rules("") == []
    assert parse_rules("  # only a comment\n\n") == []


def test_every_node_is_located_at_its_first_token_through_locate() -> None:
    text = ("if x is low and\n  not (y is very high)\nthen v is 1, w is ?\n\n"
            "  grid a, b in [p] then u is ?")
    located = parse_rules(text, locate=lambda line, col: Location("f.yaml", line + 10, col + 4))
    r, g = located
    assert isinstance(r, Rule) and isinstance(g, Grid)
    assert isinstance(r.premise, And)
    x, negation = r.premise.operands
    assert isinstance(negation, Not)
    found = [r.loc, r.premise.loc, x.loc, negation.loc, negation.operand.loc,
             *(c.loc for c in r.consequents), g.loc, *(a.loc for a in g.axes), g.consequents[0].loc]
    assert [(loc.file, loc.line, loc.column) for loc in found] == [
        ("f.yaml", 11, 5), ("f.yaml", 11, 8), ("f.yaml", 11, 8), ("f.yaml", 12, 7),
        ("f.yaml", 12, 12), ("f.yaml", 13, 10), ("f.yaml", 13, 18), ("f.yaml", 15, 7),
        ("f.yaml", 15, 12), ("f.yaml", 15, 15), ("f.yaml", 15, 29)]
    assert located == parse_rules(text)  # locations are not part of equality


def test_a_parenthesised_first_operand_locates_its_node_at_the_parenthesis() -> None:
    r = rule("if (a is t or b is t) and c is t then v is ?")
    assert r.premise.loc == Location("<rules>", 1, 4)


ROUND_TRIP = [
    "if service is poor or food is rancid then tip is cheap",
    "if service is very good and not (food is rancid) then tip is generous, speed is 3.5 with 0.5",
    "if d1 is VN and d2 is NR then v is 0.1, dtheta is -0.5",
    "if a is t and (b is t or c is t) and not (d is t and a is t) then v is 1e-05",
    "if a is t and (b is t and c is t) then v is ?",
    "if a is t or (b is t or c is t) then v is ?",
    "if a is t or b is t and c is t then v is 0.30000000000000004 with 0.0",
    "if not (not (a is extremely very not somewhat t)) then v is 1e+16, w is -0.0",
    "grid d1, d2, d3, d4, d5 then v is ?, dtheta is ?",
    "grid psi, z in [NR, FR] then v is fast, w is 2.0 with 0.75",
]


@pytest.mark.parametrize("text", ROUND_TRIP)
def test_format_writes_the_canonical_text_back(text: str) -> None:
    (statement,) = parse_rules(text)
    assert format_statement(statement) == text
    assert parse_rules(format_statement(statement)) == [statement]


def test_format_rule_writes_centres_exactly_and_drops_redundant_parentheses() -> None:
    r = rule("if ((x is low)) and y is high then v is 0.1 and w is 2 with 1.0")
    assert format_rule(r) == "if x is low and y is high then v is 0.1, w is 2.0"
    centre = 0.1 + 0.2
    exported = format_rule(Rule(Atom("x", "low"), (Consequent("v", centre=centre),)))
    assert rule(exported).consequents[0].centre == centre


@pytest.mark.parametrize(("statement", "complaint"), [
    (Rule(Atom("if", "low"), (Consequent("v", learned=True),)), "'if' cannot be written"),
    (Rule(Atom("x", "low-ish"), (Consequent("v", learned=True),)), "'low-ish' cannot be"),
    (Rule(And((A,)), (Consequent("v", learned=True),)), "needs 2 or more operands; found 1"),
    (Rule(A, (Consequent("v", centre=float("inf")),)), "only write finite numbers; found inf"),
    (Rule(A, (Consequent("v"),)), "must have exactly one of a term, a centre"),
    (Rule(A, (Consequent("v", learned=True),), weight=1.5), "must be between 0 and 1; found 1.5"),
    (Rule(A, (Consequent("v", centre=1.0, hedges=("very",)),)), "hedges only with a term"),
    (Rule(Atom("x", "low", ("slightly",)), (Consequent("v", learned=True),)),
     "'slightly' is not a hedge"),
    (Rule(Atom("x", "low", ("^0",)), (Consequent("v", learned=True),)), "'\\^0' is not a hedge"),
    (Rule(Atom("x", "low", ("^3.0",)), (Consequent("v", learned=True),)),
     "'\\^3.0' is not a hedge"),
])
def test_format_refuses_what_the_dsl_could_not_read_back(statement: Statement,
                                                         complaint: str) -> None:
    with pytest.raises(ValueError, match=complaint):
        format_statement(statement)


NAMES = st.sampled_from(["x", "y", "speed", "d1", "_z", "VN", "far_away"])
HEDGE = st.one_of(st.sampled_from(HEDGES), st.floats(min_value=0.0, exclude_min=True,
                                                    allow_infinity=False).map(power_hedge))
ATOMS = st.builds(Atom, NAMES, NAMES, st.lists(HEDGE, max_size=3).map(tuple))
PREMISES = st.recursive(ATOMS, lambda inner: st.one_of(
    st.builds(Not, inner),
    st.builds(And, st.lists(inner, min_size=2, max_size=4).map(tuple)),
    st.builds(Or, st.lists(inner, min_size=2, max_size=4).map(tuple))), max_leaves=12)
FINITE = st.floats(allow_nan=False, allow_infinity=False)
CONSEQUENTS = st.one_of(
    st.builds(Consequent, NAMES, term=NAMES,
              hedges=st.lists(HEDGE, max_size=2).map(tuple)),
    st.builds(Consequent, NAMES, centre=FINITE),
    st.builds(Consequent, NAMES, learned=st.just(True)))
WEIGHTS = st.floats(min_value=0.0, max_value=1.0)
RULES = st.builds(Rule, PREMISES, st.lists(CONSEQUENTS, min_size=1, max_size=3).map(tuple),
                  WEIGHTS)
GRIDS = st.builds(Grid, st.lists(st.builds(GridAxis, NAMES, st.lists(NAMES, max_size=3).map(tuple)),
                                 min_size=1, max_size=5).map(tuple),
                  st.lists(CONSEQUENTS, min_size=1, max_size=3).map(tuple), WEIGHTS)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.one_of(RULES, GRIDS), min_size=1, max_size=4))
def test_any_statements_survive_format_then_parse(statements: list[Statement]) -> None:
    text = "\n".join(format_statement(s) for s in statements)
    assert parse_rules(text) == statements


def messages(text: str) -> list[str]:
    """Every diagnostic of ``text`` as ``LINE:COL CODE message``."""
    with pytest.raises(ConfigError) as caught:
        parse_rules(text)
    return [f"{d.location.line}:{d.location.column} {d.code} {d.message}"
            for d in caught.value.diagnostics]


GOLDEN = [
    ("if x is low", "1:12 E401 expected 'then' after the premise, found end of text"),
    # keywords are lower case: a capitalised one is named, with the word to write
    ("If x is low then v is 1", "1:1 E401 expected a new rule ('if' or 'grid'), found 'If': "
                                "keywords are lower case (write 'if')"),
    ("if x IS low then v is 1", "1:6 E401 expected 'is' after 'x', found 'IS': keywords are "
                                "lower case (write 'is')"),
    ("if x is low v is 1", "1:13 E401 expected 'then' after the premise, found 'v'"),
    ("if x is then v is 1", "1:9 E401 expected a term name after 'is', found 'then'"),
    ("if x low then v is 1", "1:6 E401 expected 'is' after 'x', found 'low'"),
    ("if then v is 1", "1:4 E401 expected a variable name after 'if', found 'then'"),
    ("if x is is then v is 1",
     "1:9 E401 'is' is a reserved word and cannot be used as a term name"),
    ("if very is low then v is 1",
     "1:4 E401 'very' is a reserved word and cannot be used as a variable name"),
    ("if x is low then grid is 1",
     "1:18 E401 'grid' is a reserved word and cannot be used as an output variable name"),
    ("if x is if then v is 1",
     "1:9 E401 'if' is a reserved word and cannot be used as a term name"),
    ("if x is low and then is high then v is 1",
     "1:17 E401 'then' is a reserved word and cannot be used as a variable name"),
    ("if x is low then v is 50% ", "1:25 E401 unexpected character '%'"),
    ("if (x is low then v is 1",
     "1:14 E401 expected ')' to close the '(' at line 1, column 4, found 'then'"),
    ("if x is low) then v is 1",
     "1:12 E401 expected 'then' after the premise, found ')' with no matching '('"),
    ("if x is low then v is 1 with 1.5",
     "1:30 E402 a rule weight must be between 0 and 1; found 1.5"),
    ("if x is low then v is 1 with -0.1",
     "1:30 E402 a rule weight must be between 0 and 1; found -0.1"),
    ("if x is low then v is 1 with high", "1:30 E401 expected a number after 'with', found 'high'"),
    ("if x is low then",
     "1:17 E401 expected an output variable name after 'then', found end of text"),
    ("if x is low then with 0.5",
     "1:18 E401 expected an output variable name after 'then', found 'with'"),
    ("if x is low then v is 1,",
     "1:25 E401 expected an output variable name after ',', found end of text"),
    ("if x is low then v is", "1:22 E401 expected a term name, a number or '?' after 'is', "
                              "found end of text"),
    ("if x is low then v is high w is low",
     "1:28 E401 expected ',', 'and' or 'with' after 'high', found 'w'"),
    ("if x is low then v is 1.2.3", "1:23 E402 '1.2.3' is not a valid number"),
    ("if x is low then v is 1_000", "1:23 E402 '1_000' is not a valid number"),
    ("if x is low then v is 1e999", "1:23 E402 '1e999' is too large: numbers must be finite"),
    ("if x is ^0 low then v is 1", "1:10 E402 a power hedge's exponent must be > 0; found 0"),
    ("if x is ^-2 low then v is 1", "1:10 E402 a power hedge's exponent must be > 0; found -2"),
    ("if x is low then v is ^1e999 fast",
     "1:24 E402 '1e999' is too large: numbers must be finite"),
    ("if x is ^ low then v is 1", "1:11 E401 expected a number after '^', found 'low'"),
    ("grid then v is ?", "1:6 E401 expected a variable name after 'grid', found 'then'"),
    ("grid a b then v is ?", "1:8 E401 expected ',', 'in' or 'then' after 'a', found 'b'"),
    ("grid a in [] then v is ?", "1:12 E401 expected a term name after '[', found ']'"),
    ("grid a in NR then v is ?", "1:11 E401 expected '[' after 'in', found 'NR'"),
    ("x is low then v is 1", "1:1 E401 expected a new rule ('if' or 'grid'), found 'x'"),
    ("if x is low then v is 1 with 0.5 0.3",
     "1:34 E401 expected a new rule ('if' or 'grid') after '0.5', found '0.3'"),
]


@pytest.mark.parametrize(("text", "message"), GOLDEN, ids=[text for text, _ in GOLDEN])
def test_golden_error_messages(text: str, message: str) -> None:
    assert messages(text) == [message]


def test_every_bad_statement_of_a_block_is_reported_once() -> None:
    text = ("if x is low then v is 1\n"
            "if y is % then v is 2 $\n"         # two bad characters, one statement: both
            "if z is low if w is low then v is 3\n"
            "grid then u is ?\n"
            "if x is high then v is 2 with 7\n"
            "if x is high then v is 2\n")
    assert messages(text) == [
        "2:9 E401 unexpected character '%'",
        "2:23 E401 unexpected character '$'",
        "3:13 E401 expected 'then' after the premise, found 'if'",
        "4:6 E401 expected a variable name after 'grid', found 'then'",
        "5:31 E402 a rule weight must be between 0 and 1; found 7",
    ]


def test_the_caret_renders_under_the_column_in_the_enclosing_yaml_file() -> None:
    yaml_text = "rules: |\n  if x is low then v is 1\n  if y is then v is 2\n"
    doc = parse_yaml(yaml_text, "r.yaml")
    with pytest.raises(ConfigError) as caught:
        parse_rules(doc.data["rules"], locate=partial(doc.text_location, ("rules",)))
    (problem,) = caught.value.diagnostics
    assert problem.render() == (
        "r.yaml:3:11: error[E401]: expected a term name after 'is', found 'then'\n"
        "      if y is then v is 2\n"
        "              ^")
    assert problem.context == doc.source_line(problem.location)


def test_reserved_words_are_the_keywords_and_the_hedges() -> None:
    assert set(HEDGES) <= set(KEYWORDS)
    for word in KEYWORDS:
        with pytest.raises(ConfigError, match=f"'{word}' is a reserved word"):
            parse_rules(f"if x is low then {word} is 1")


def test_the_navigator_seed_rules_parse() -> None:
    statements = parse_rules((ROOT / "rulesets/navigator/expert_seeds.rules").read_text())
    assert len(statements) == 27
    assert all(isinstance(s, Rule) and isinstance(s.premise, And) and len(s.premise.operands) == 5
               for s in statements)


def test_parsing_the_navigator_rule_base_builds_no_grammar_and_grows_linearly(
        count_calls: Callable[..., Any]) -> None:
    """The 243-rule grid statement plus 27 explicit seed rules of 5 conditions each.

    Counted, not timed (a time depends on the machine and its load): the grammar is built
    once, not per parse, and each statement is parsed on its own, so eight times the seed
    rules cost eight times the calls (measured: about 2,250 calls per seed rule for 27 and for
    216), where re-reading the text or the statements before each one would cost 64 times.
    """
    seeds = [" and ".join(f"d{i} is {t}" for i, t in enumerate((a, b, c, b, a), 1))
             for a, b, c in product(("VN", "NR", "FR"), repeat=3)]
    grid = "grid d1, d2, d3, d4, d5 then v is ?, dtheta is ?"

    def text(copies: int) -> str:
        rules = [f"if {p} then v is 0.15, dtheta is 0.0" for p in seeds * copies]
        return "\n".join([grid, *rules])

    assert len(parse_rules(text(1))) == 28  # also builds the grammar, which is not counted
    _, alone = count_calls(lambda: parse_rules(grid))
    parsed, once = count_calls(lambda: parse_rules(text(1)))
    assert len(parsed) == 28
    assert not {f for f in once.files if Path(f).name == "load_grammar.py"}  # lark's builder
    parsed, eight = count_calls(lambda: parse_rules(text(8)))
    assert len(parsed) == 1 + 8 * 27
    assert eight.calls - alone.calls <= 8 * 1.05 * (once.calls - alone.calls)


PIECES = st.sampled_from([*KEYWORDS, "x", "low", "v", "1", "-0.5", "1.2.3", "?", ",", "(", ")",
                          "[", "]", "%", "\n", "# note\n", "é"])


@settings(max_examples=300, deadline=None)
@given(st.lists(PIECES, max_size=25))
def test_any_text_gives_statements_or_located_diagnostics_never_a_traceback(
        pieces: list[str]) -> None:
    text = " ".join(pieces)
    try:
        parse_rules(text)
    except ConfigError as caught:
        assert caught.diagnostics
        lines = text.split("\n")
        for problem in caught.diagnostics:
            assert problem.code in {"E401", "E402"}
            assert 1 <= problem.location.line <= len(lines)
            assert problem.context == lines[problem.location.line - 1]
            assert 1 <= problem.location.column <= len(problem.context) + 1
