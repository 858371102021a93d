import pytest

from kb.terms import to_text
from mapping.build import add_area, add_object, build_world_map
from mapping.cellmap import sorted_cells
from mapping.facts import world_facts
from mapping.occupancy import MapError
from mapping.tags import AreaTag, ObjectTag

from ._maps import example


def _facts(sm):
    return sorted(to_text(f) for f in world_facts(sm))


def _same(a, b):
    assert sorted_cells(a.cells) == sorted_cells(b.cells)
    assert _facts(a) == _facts(b)


PRINTER = ObjectTag("printer1", "Printer", 15.9, 4.2, 3.1416, (0.6, 0.5, 0.5), (("color", "white"),))


def test_adding_an_object_equals_a_full_rebuild():
    m, tags, sm = example("office")
    up = add_object(sm, PRINTER)
    _same(up.map, build_world_map(m, tags.with_object(PRINTER)))


def test_adding_an_object_touches_only_its_cells():
    _, _, sm = example("office")
    up = add_object(sm, PRINTER)
    assert set(up.changed_cells) == set(up.map.cells.object_cells["printer1"])
    touched = {f.args[0] for f in up.assert_ if f.functor == "cell"}
    assert touched == set(up.changed_cells)
    assert {f.functor for f in up.assert_} >= {"object", "instance_of", "label", "in_area", "approach"}
    assert all(f.functor == "cell" for f in up.retract)


def test_applying_the_update_facts_gives_the_rebuilt_facts():
    m, tags, sm = example("office")
    up = add_object(sm, PRINTER)
    before = set(_facts(sm))
    after = (before - {to_text(f) for f in up.retract}) | {to_text(f) for f in up.assert_}
    assert sorted(after) == _facts(build_world_map(m, tags.with_object(PRINTER)))


def test_moving_an_object_equals_a_full_rebuild():
    m, tags, sm = example("office")
    moved = ObjectTag("desk4", "Desk", 11.5, 3.0, 0.0, (1.6, 0.8, 0.75))
    up = add_object(sm, moved)
    _same(up.map, build_world_map(m, tags.with_object(moved)))
    assert any(f.functor == "object" and f.args[0] == "desk4" for f in up.retract)


def test_adding_a_door_equals_a_full_rebuild():
    m, tags, sm = example("office")
    door = ObjectTag("emergencyDoor1", "EmergencyDoor", 24.5, 10.5, 3.1416, (1.2, 0.15, 2.1))
    up = add_object(sm, door)
    _same(up.map, build_world_map(m, tags.with_object(door)))


def test_adding_an_area_equals_a_full_rebuild():
    m, tags, sm = example("office")
    hall = AreaTag("hall", 20.0, 10.0, label="hall")
    up = add_area(sm, hall)
    _same(up.map, build_world_map(m, tags.with_area(hall)))
    assert up.changed_cells
    assert any(f.functor == "area" and f.args[0] == "hall" for f in up.assert_)


def test_adding_an_area_with_a_taken_name_is_refused():
    _, _, sm = example("office")
    with pytest.raises(MapError, match="already used"):
        add_area(sm, AreaTag("corridor", 20.0, 10.0))


def test_progress_reports_reach_completion():
    m, tags, _ = example("home")
    seen = []
    build_world_map(m, tags, progress=lambda stage, f: seen.append(f))
    assert seen[-1] == 1.0 and seen == sorted(seen)


# ------------------------------------------------------------------ the build report
def _two_rooms_with(areas, objects=()):
    from mapping.tags import parse_tags
    from ._maps import two_rooms
    return build_world_map(two_rooms(), parse_tags({"areas": areas, "objects": list(objects)}))


def test_report_gives_each_area_its_size_in_square_metres():
    sm = _two_rooms_with([{"name": "west", "x": 2.0, "y": 2.5}, {"name": "east", "x": 8.0, "y": 2.5}],
                         [{"name": "door1", "type": "Door", "x": 5.0, "y": 2.5, "theta": 0.0,
                           "size": [0.9, 0.2, 2.0]}])
    sizes = {a.name: a.m2 for a in sm.report.areas}
    # Each room: 4.75 m x 4.7 m of free space (walls 0.15 m, the doorway's free pixels
    # split by the door line).
    assert sizes["west"] == pytest.approx(4.75 * 4.7, abs=0.3)
    assert sizes["east"] == pytest.approx(4.75 * 4.7, abs=0.3)
    assert not [w for w in sm.report.warnings if w.kind in ("tiny", "shared", "door")]


def test_a_door_facing_along_its_wall_is_named_not_silently_dropped():
    sm = _two_rooms_with([{"name": "west", "x": 2.0, "y": 2.5}, {"name": "east", "x": 8.0, "y": 2.5}],
                         [{"name": "door1", "type": "Door", "x": 5.0, "y": 2.5, "theta": 1.5708,
                           "size": [0.9, 0.2, 2.0]}])
    doors = [w for w in sm.report.warnings if w.kind == "door"]
    assert len(doors) == 1 and doors[0].names == ("door1",)
    assert "runs along its wall" in doors[0].message and "turn it by 90 degrees" in doors[0].message


def test_two_tags_in_one_room_are_warned_about_and_both_keep_space():
    sm = _two_rooms_with([{"name": "a", "x": 1.0, "y": 1.0}, {"name": "b", "x": 4.0, "y": 4.0},
                          {"name": "east", "x": 8.0, "y": 2.5}])
    shared = [w for w in sm.report.warnings if w.kind == "shared"]
    assert [set(w.names) for w in shared] == [{"a", "b"}]
    sizes = {a.name: a.m2 for a in sm.report.areas}
    assert sizes["a"] > 5.0 and sizes["b"] > 5.0 and sizes["east"] > 20.0


def test_a_tag_against_a_wall_keeps_its_whole_room_and_is_warned_about():
    # 0.1 m from the west wall's face, where a seeded watershed left it a few pixels.
    sm = _two_rooms_with([{"name": "west", "x": 0.22, "y": 0.3}, {"name": "east", "x": 8.0, "y": 2.5}])
    sizes = {a.name: a.m2 for a in sm.report.areas}
    assert sizes["west"] == pytest.approx(sizes["east"], rel=0.05)
    assert any(w.kind == "wall" and w.names == ("west",) for w in sm.report.warnings)


def test_an_area_cut_off_from_every_other_is_built_and_warned_about():
    from mapping.tags import parse_tags
    from ._maps import two_rooms
    sm = build_world_map(two_rooms(door_open=False), parse_tags(
        {"areas": [{"name": "west", "x": 2.0, "y": 2.5}, {"name": "east", "x": 8.0, "y": 2.5}]}))
    cut = {w.names[0] for w in sm.report.warnings if w.kind == "isolated"}
    assert cut == {"west", "east"}


def test_a_map_with_no_free_space_is_built_with_a_warning_naming_it():
    import numpy as np
    from mapping.occupancy import from_image
    from mapping.tags import parse_tags
    sm = build_world_map(from_image(np.zeros((50, 60), np.uint8), resolution=0.05),
                         parse_tags({"areas": [], "objects": []}))
    assert [w.kind for w in sm.report.warnings] == ["no_free_space"]
    assert sm.report.non_empty == 0
