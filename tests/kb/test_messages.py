"""Prolog's error messages as swipl words them (kb/messages.py), and through WorldKB."""

from __future__ import annotations

import pytest

from kb.errors import KBError
from kb.messages import swipl_wording


@pytest.mark.parametrize("ours, swipls", [
    ("kbapi:kb_solve/4: Unknown procedure: world_1:nosuch/1", "Unknown procedure: nosuch/1"),
    ("kbapi:kb_solve/5: Unknown procedure: world_12:nosuch/2", "Unknown procedure: nosuch/2"),
    ("kbapi:kb_solve/4: Unknown procedure: lists:nosuch/1", "Unknown procedure: lists:nosuch/1"),
    ("'<meta-call>'/1: Unknown procedure: foo:bar/0", "Unknown procedure: foo:bar/0"),
    ("atom_length/2: Type error: `integer' expected, found `a' (an atom)",
     "atom_length/2: Type error: `integer' expected, found `a' (an atom)"),
    ("is/2: Arithmetic: `foo/0' is not a function", "is/2: Arithmetic: `foo/0' is not a function"),
    ("Unknown procedure: my_world_1:p/0", "Unknown procedure: my_world_1:p/0"),
])
def test_our_module_names_are_removed_and_nothing_else(ours, swipls):
    assert swipl_wording(ours) == swipls


def test_a_query_error_through_the_store_reads_as_swipl(world):
    with pytest.raises(KBError) as err:
        world.query_text("nosuch(X)")
    assert "Unknown procedure: nosuch/1" in str(err.value) and "world_" not in str(err.value)
