"""Python values <-> Prolog terms: any text is exactly one atom."""

import pytest
from hypothesis import given, settings, strategies as st

from kb.errors import KBError
from kb.terms import Compound, String, Var, from_json, pair, pairs_to_dict, quote_atom, term, to_json, to_text

@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    from kb.store import WorldKB

    world = WorldKB.open(tmp_path_factory.mktemp("terms") / "w", create=True)
    yield world
    world.close()


HOSTILE = ["x), halt, (true", "'; shell('rm -rf /'), '", "a'b", "back\\slash", "new\nline",
           "tab\there", "", " ", "[]", "{}", "!", ";", ",", "|", "-", ":-", "'", "\\", "\"",
           "ünïcödé ☃", "X", "_", "0abc", "end_of_file", "a.b", "%comment", "/*", "\x00nul", "\x7f"]


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_text_reads_back_as_the_same_atom(kb, text):
    assert kb.parse_term(quote_atom(text)) == text


@settings(max_examples=300, deadline=None)
@given(st.text())
def test_any_text_round_trips_as_one_atom(kb, text):
    assert kb.parse_term(quote_atom(text)) == text


@settings(max_examples=200, deadline=None)
@given(st.text())
def test_any_text_stored_as_data_comes_back_unchanged(kb, text):
    kb.assert_(term("label", "thing", text))
    answers = kb.query(term("label", "thing", Var("L")))
    kb.retract_all(term("label", "thing", Var("_")))
    assert answers == [{"L": text}]


values = st.recursive(
    st.one_of(st.text(max_size=8), st.integers(), st.floats(allow_nan=False, allow_infinity=False)),
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.builds(lambda f, a: Compound(f, tuple(a)), st.text(min_size=1, max_size=6),
                  st.lists(children, min_size=1, max_size=3)),
    ),
    max_leaves=12,
)


@settings(max_examples=200, deadline=None)
@given(values)
def test_terms_round_trip_through_prolog_text(kb, value):
    assert kb.parse_term(to_text(value)) == value


@settings(max_examples=100, deadline=None)
@given(values)
def test_terms_round_trip_through_the_engine(kb, value):
    kb.assert_(term("holds", value))
    got = kb.query(term("holds", Var("V")))
    kb.retract_all(term("holds", Var("_")))
    assert got == [{"V": value}]


def test_json_form_of_compounds_and_pairs():
    assert to_json(term("pose", 1.0, 2.0, 0.0)) == {"pose": [1.0, 2.0, 0.0]}
    assert to_json(pair("color", "red")) == {"-": ["color", "red"]}
    assert from_json({"pose": [1.0, 2.0, 0.0]}) == term("pose", 1.0, 2.0, 0.0)


def test_dict_becomes_pair_list():
    assert to_text({"color": "red"}) == "['-'(color,red)]"
    assert pairs_to_dict([pair("a", 1), pair("b", 2)]) == {"a": 1, "b": 2}


def test_string_is_not_an_atom(kb):
    kb.assert_(term("note", String("it's \"quoted\"")))
    assert kb.query(term("note", Var("N"))) == [{"N": String("it's \"quoted\"")}]


def test_bad_variable_name_is_refused():
    with pytest.raises(KBError):
        Var("lower")


def test_unconvertible_value_is_refused():
    with pytest.raises(KBError, match="cannot turn"):
        to_text(object())
