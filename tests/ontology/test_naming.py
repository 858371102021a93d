import pytest
from hypothesis import given, strategies as st

from ontology.naming import label_of_name, name_of_label, normalise_phrase, singular_forms


@pytest.mark.parametrize("name,label", [("EmergencyDoor", "emergency door"), ("PhdRoom", "phd room"),
                                        ("TVStand", "tv stand"), ("Door", "door")])
def test_label_of_a_class_name_is_its_words_in_lower_case(name, label):
    assert label_of_name(name) == label


def test_phrase_loses_articles_and_case():
    assert normalise_phrase("The  Emergency Door") == "emergency door"


def test_plural_last_word_gives_singular_candidates():
    assert "emergency door" in singular_forms("emergency doors")
    assert "battery" in singular_forms("batteries")


@given(st.lists(st.sampled_from(["coffee", "machine", "phd", "room", "door"]), min_size=1, max_size=4))
def test_name_of_label_and_label_of_name_round_trip(words):
    label = " ".join(words)
    assert label_of_name(name_of_label(label)) == label
