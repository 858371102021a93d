import pytest

from mapping.occupancy import MapError
from mapping.tags import check_tags_on_map, dump_tags, load_tags, parse_tags, words

from ._maps import TWO_ROOM_TAGS, two_rooms


def _doc(**change):
    doc = {"areas": [dict(a) for a in TWO_ROOM_TAGS["areas"]],
           "objects": [dict(o) for o in TWO_ROOM_TAGS["objects"]]}
    for k, v in change.items():
        kind, i, key = k.split("__")
        doc[kind][int(i)][key] = v
    return doc


def test_valid_tags_parse_into_areas_and_objects():
    t = parse_tags(TWO_ROOM_TAGS)
    assert [a.name for a in t.areas] == ["west", "east"]
    assert t.object("desk1").props == {"color": "brown"}
    assert t.object("desk1").size == (1.2, 0.6, 0.75)


def test_unknown_key_is_named():
    doc = _doc(areas__0__colour="red")
    with pytest.raises(MapError, match=r"areas\[0\].*unknown key 'colour'"):
        parse_tags(doc, "tags.yaml")


def test_two_areas_with_one_name_are_refused():
    doc = _doc(areas__1__name="west")
    with pytest.raises(MapError, match="'west' is used twice"):
        parse_tags(doc)


def test_unknown_type_is_refused_once_the_ontology_is_known():
    with pytest.raises(MapError, match="unknown class 'Desk'"):
        parse_tags(TWO_ROOM_TAGS, known_types={"Door"})
    assert parse_tags(TWO_ROOM_TAGS, known_types={"Door", "Desk"}).objects


def test_bad_size_names_the_field():
    with pytest.raises(MapError, match=r"objects\[1\] \(desk1\)\.size"):
        parse_tags(_doc(objects__1__size=[1.0, 0.5]))
    with pytest.raises(MapError, match="> 0"):
        parse_tags(_doc(objects__1__size=[1.0, 0.0, 1.0]))


def test_type_must_be_a_class_name():
    with pytest.raises(MapError, match="UpperCamelCase"):
        parse_tags(_doc(objects__1__type="desk"))


def test_area_tag_inside_a_wall_is_refused():
    t = parse_tags(_doc(areas__0__x=5.0))
    with pytest.raises(MapError, match=r"areas\[0\] \(west\).*inside a wall"):
        check_tags_on_map(t, two_rooms(door_open=False))


def test_tag_off_the_map_is_refused():
    t = parse_tags(_doc(objects__1__x=50.0))
    with pytest.raises(MapError, match=r"objects\[1\] \(desk1\).*off the map"):
        check_tags_on_map(t, two_rooms())


def test_bad_yaml_file_is_one_clear_error(tmp_path):
    p = tmp_path / "tags.yaml"
    p.write_text("areas: [{name: a, x: 1", encoding="utf-8")
    with pytest.raises(MapError, match="not valid YAML"):
        load_tags(p)


def test_dump_reads_back_equal(tmp_path):
    t = parse_tags(TWO_ROOM_TAGS)
    p = tmp_path / "t.yaml"
    p.write_text(dump_tags(t), encoding="utf-8")
    assert load_tags(p) == t


def test_words_split_class_and_symbol_names():
    assert words("CoffeeMachine") == "coffee machine"
    assert words("EmergencyDoor") == "emergency door"
    assert words("professorOffice") == "professor office"
