import subprocess
import sys

import yaml

from mapping.tags import load_tags, parse_tags

from ._maps import EXAMPLES, ROOT, example


def test_generator_writes_exactly_the_committed_files(tmp_path):
    subprocess.run([sys.executable, str(EXAMPLES / "make_examples.py"), "--out", str(tmp_path)],
                   check=True, capture_output=True, cwd=ROOT)
    for name in ("office", "home"):
        for f in ("map.yaml", "map.pgm", "tags.yaml", "scene.yaml", "README.md"):
            assert (tmp_path / name / f).read_bytes() == (EXAMPLES / name / f).read_bytes(), f"{name}/{f}"


def test_office_has_six_areas_and_twenty_objects():
    t = load_tags(EXAMPLES / "office" / "tags.yaml")
    assert {a.name for a in t.areas} == {"phdRoom", "laboratory", "meetingRoom", "professorOffice",
                                         "bathroom", "corridor"}
    assert t.area("laboratory").phrase == "lab"
    assert len(t.objects) == 20
    assert t.object("window1").props["open"] is False
    _, _, sm = example("office")
    assert sm.object_areas["window1"] == "corridor"
    assert {sm.door_sides[o.name].areas[1] for o in t.objects if o.type == "Door"} == \
        {"phdRoom", "laboratory", "meetingRoom", "professorOffice", "bathroom"}


def test_home_has_two_rooms_and_41_objects_with_a_fireplace_to_tag():
    t = load_tags(EXAMPLES / "home" / "tags.yaml")
    scene = parse_tags(yaml.safe_load((EXAMPLES / "home" / "scene.yaml").read_text()))
    assert len(t.areas) == 2 and len(t.objects) == 40
    fireplace = [o for o in scene.objects if o.type == "Fireplace"]
    assert fireplace and not any(o.type == "Fireplace" for o in t.objects)
    assert len(t.objects) + len(fireplace) == 41


def test_scenes_hold_unknown_objects_in_the_tag_format():
    office = yaml.safe_load((EXAMPLES / "office" / "scene.yaml").read_text())
    scene = parse_tags(office)
    types = {o.type for o in scene.objects}
    assert {"Printer", "EmergencyDoor"} <= types
    known = load_tags(EXAMPLES / "office" / "tags.yaml").names()
    assert not known & {o.name for o in scene.objects}
    home = parse_tags(yaml.safe_load((EXAMPLES / "home" / "scene.yaml").read_text()))
    assert home.objects and not {o.name for o in home.objects} & load_tags(EXAMPLES / "home" / "tags.yaml").names()
