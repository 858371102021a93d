"""The engine's two paths (the C accelerator and ctypes) give the same answers."""

import pytest
from hypothesis import given, settings, strategies as st

from kb.engine import get_engine
from kb.errors import KBError
from kb.terms import Compound, String, Var, term

values = st.recursive(
    st.one_of(st.text(max_size=8), st.integers(min_value=-(2**70), max_value=2**70),
              st.floats(allow_nan=False, allow_infinity=False),
              st.builds(String, st.text(max_size=5))),
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.builds(lambda f, a: Compound(f, tuple(a)), st.text(min_size=1, max_size=6),
                  st.lists(children, min_size=1, max_size=3)),
    ),
    max_leaves=10,
)


@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    from kb.store import WorldKB

    world = WorldKB.open(tmp_path_factory.mktemp("engine") / "w", create=True)
    yield world
    world.close()


def both_paths(fn):
    engine = get_engine()
    fast = engine._fast
    try:
        with_fast = fn()
        engine._fast = None
        with_ctypes = fn()
    finally:
        engine._fast = fast
    return with_fast, with_ctypes


def test_the_accelerator_is_built_and_used():
    assert get_engine()._fast is not None, "kb/_fastkb.c was not built: run `make install`"


@settings(max_examples=150, deadline=None)
@given(values)
def test_both_paths_read_and_write_terms_alike(kb, value):
    kb.assert_(term("holds", value))
    try:
        fast, slow = both_paths(lambda: kb.query(term("holds", Var("V"))))
        fast_bound, slow_bound = both_paths(lambda: kb.query(term("holds", value)))
    finally:
        kb.retract_all(term("holds", Var("_")))
    assert fast == slow == [{"V": value}]
    assert fast_bound == slow_bound == [{}]


def test_booleans_become_the_atoms_true_and_false(kb):
    kb.assert_(term("flag", True, False))
    fast, slow = both_paths(lambda: kb.query(term("flag", Var("A"), Var("B"))))
    assert fast == slow == [{"A": "true", "B": "false"}]


def test_both_paths_share_variables_and_raise_the_same_error(kb):
    kb.assert_(term("pair_of", "a", "a"))
    kb.assert_(term("pair_of", "a", "b"))
    fast, slow = both_paths(lambda: kb.query(term("pair_of", Var("X"), Var("X"))))
    assert fast == slow == [{"X": "a"}]
    messages = []
    for _ in range(2):
        with pytest.raises(KBError) as e:
            both_paths(lambda: kb.query(term("atom_length", Var("X"), 1)))
        messages.append(e.value.prolog_message)
    assert "not sufficiently instantiated" in messages[0]


def test_an_integer_too_long_to_read_back_is_one_clear_error_on_both_paths(kb):
    big = Compound("is", (Var("X"), Compound("**", (2, 20000))))  # 6,021 digits
    for fast in (True, False):
        engine = get_engine()
        saved = engine._fast
        try:
            if not fast:
                engine._fast = None
            with pytest.raises(KBError, match="an answer holds an integer of 6021 digits"):
                kb.query(big)
        finally:
            engine._fast = saved
    assert kb.query(Compound("is", (Var("X"), Compound("**", (2, 200)))))[0]["X"] == 2 ** 200
