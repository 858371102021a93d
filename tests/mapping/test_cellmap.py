import json

from mapping.cellmap import cell_map_json

from ._maps import example, two_rooms_map


def test_cells_take_the_area_of_most_of_their_pixels():
    sm = two_rooms_map()
    c = sm.cells.cell_at(sm.map, 2.0, 2.5)
    assert c.area == "west"
    assert sm.cells.cell_at(sm.map, 8.0, 2.5).area == "east"


def test_a_cell_no_area_covers_is_empty():
    doc = {"areas": [{"name": "west", "x": 2.0, "y": 2.5}], "objects": []}
    sm = two_rooms_map(doc, door_open=False)
    assert sm.cells.cell_at(sm.map, 8.0, 2.5).area == ""


def test_cells_list_the_objects_they_hold_with_properties():
    sm = two_rooms_map()
    c = sm.cells.cell_at(sm.map, 2.0, 4.0)
    assert "desk1" in c.objects
    props = dict(dict(c.properties)["desk1"])
    assert props["color"] == "brown" and props["size"] == (1.2, 0.6, 0.75)
    # a 1.2 m desk spans more than one cell
    assert len(sm.cells.object_cells["desk1"]) >= 2


def test_door_booleans_mark_the_step_through_the_door_both_ways():
    sm = two_rooms_map()
    west = sm.cells.cell_at(sm.map, 4.75, 2.5)
    east = sm.cells.cell_at(sm.map, 5.3, 2.5)
    if west.id == east.id:       # the door inside one cell: no step to mark
        assert not any(west.doors)
        return
    assert west.doors[1] and east.doors[3]      # east of west, west of east
    doored = [c for c in sm.cells.cells.values() if any(c.doors)]
    assert {c.id for c in doored} == {west.id, east.id}


def test_office_doors_lead_from_rooms_into_the_corridor():
    _, _, sm = example("office")
    doored = [c for c in sm.cells.cells.values() if any(c.doors)]
    assert {c.area for c in doored} == {"corridor", "phdRoom", "laboratory", "meetingRoom",
                                        "professorOffice", "bathroom"}


def test_cellmap_json_holds_every_cell():
    sm = two_rooms_map()
    doc = json.loads(cell_map_json(sm.cells, sm.map))
    assert len(doc["cells"]) == len(sm.cells.cells)
    cell = doc["cells"][0]
    assert set(cell) >= {"id", "box", "area", "objects", "doors", "properties"}
    assert set(cell["doors"]) == {"N", "E", "S", "W"}
