from hypothesis import given, strategies as st
import pytest

from ontology.errors import OntologyError
from ontology.vocabulary import PropertyKey, check_value, parse_key, parse_value, value_to_text


def test_unknown_key_error_lists_the_known_keys():
    with pytest.raises(OntologyError, match="unknown property key 'weight'.*canBeOpened"):
        parse_key("weight")


@pytest.mark.parametrize("text", ["0.9,0.05,2.1", "0.9x0.05x2.1", "0.9 0.05 2.1", "size(0.9, 0.05, 2.1)"])
def test_size_accepts_the_usual_spellings(text):
    assert parse_value(PropertyKey.SIZE, text) == (0.9, 0.05, 2.1)


@pytest.mark.parametrize("text", ["1x2", "a,b,c", "0,1,1", "-1,1,1", "inf,1,1", ""])
def test_bad_size_text_is_refused_naming_it(text):
    with pytest.raises(OntologyError, match="size"):
        parse_value(PropertyKey.SIZE, text)


@pytest.mark.parametrize("value", ["yes please", "2", ""])
def test_boolean_key_refuses_non_boolean_text(value):
    with pytest.raises(OntologyError, match="canBeOpened takes true or false"):
        parse_value(PropertyKey.CAN_BE_OPENED, value)


def test_boolean_key_refuses_a_number_value():
    with pytest.raises(OntologyError):
        check_value(PropertyKey.MOVABLE, 1)


@pytest.mark.parametrize("value", ["Red", "dark red", "x), halt, (true", 3])
def test_color_takes_one_lower_camel_case_word(value):
    with pytest.raises(OntologyError, match="color"):
        check_value(PropertyKey.COLOR, value)


def test_typical_location_is_a_sorted_set_of_class_names():
    assert parse_value(PropertyKey.TYPICAL_LOCATION, "PrinterArea, Office,Office") == ("Office", "PrinterArea")


@given(st.tuples(*[st.floats(min_value=0.001, max_value=100, allow_nan=False)] * 3))
def test_size_text_round_trips(size):
    text = value_to_text(PropertyKey.SIZE, size)
    assert parse_value(PropertyKey.SIZE, text) == size


def test_a_typical_location_may_be_typed_as_words():
    assert parse_value(PropertyKey.TYPICAL_LOCATION, "kitchen, printer area") == ("Kitchen", "PrinterArea")
    assert parse_value(PropertyKey.TYPICAL_LOCATION, "PrinterArea") == ("PrinterArea",)
    with pytest.raises(OntologyError):
        parse_value(PropertyKey.TYPICAL_LOCATION, "kitchen; drop")
