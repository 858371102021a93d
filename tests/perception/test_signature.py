import pytest

from kb.terms import Compound, to_text
from perception.camera import PerceptionError
from perception.signature import InstanceSignature, category_phrase, lower_camel, unique_name


def _sig(**kw):
    base = dict(name="emergencyDoor1", cls="EmergencyDoor", label="emergency door", x=1.0, y=2.0,
                theta=-1.5, size=(1.2, 0.08, 2.1))
    base.update(kw)
    return InstanceSignature(**base)


def test_name_is_lower_camel_class_and_first_free_integer():
    taken = {"emergencyDoor1", "emergencyDoor2"}
    assert unique_name("EmergencyDoor", taken.__contains__) == "emergencyDoor3"


def test_class_name_with_spaces_is_refused():
    with pytest.raises(PerceptionError, match="emergency door"):
        lower_camel("emergency door")


def test_category_loses_its_article():
    assert category_phrase("the  emergency door") == "emergency door"
    assert category_phrase("a printer") == "printer"


def test_facts_are_object_instance_of_and_label():
    texts = [to_text(f) for f in _sig().facts()]
    assert texts[0] == "object(emergencyDoor1,pose(1.0,2.0,-1.5),['-'(size,size(1.2,0.08,2.1))])"
    assert "instance_of(emergencyDoor1,'EmergencyDoor')" in texts
    assert "label(emergencyDoor1,'emergency door')" in texts


def test_known_area_adds_in_area():
    assert Compound("in_area", ("emergencyDoor1", "corridor")) in _sig(area="corridor").facts()


def test_non_positive_size_is_refused():
    with pytest.raises(PerceptionError, match="size"):
        _sig(size=(1.0, 0.0, 2.0))
