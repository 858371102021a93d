import doctest

import pytest

import ontology.bridge
import ontology.naming
import ontology.taxonomy
import ontology.vocabulary


@pytest.mark.parametrize("module", [ontology.naming, ontology.vocabulary, ontology.taxonomy, ontology.bridge])
def test_documented_examples_hold(module):
    result = doctest.testmod(module)
    assert result.failed == 0 and result.attempted > 0
