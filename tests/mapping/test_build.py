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
