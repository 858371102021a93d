from kb.terms import Var, term
from mapping.facts import store_world_map, world_facts

from ._maps import example, two_rooms_map


def _kinds(facts):
    return {f.functor for f in facts}


def test_world_facts_cover_the_schema():
    _, _, sm = example("office")
    assert _kinds(world_facts(sm)) == {"area", "area_tag", "label", "object", "instance_of", "in_area",
                                       "approach", "cell", "door_between", "topo_node", "topo_edge"}


def test_objects_carry_size_and_properties_as_pairs(world):
    _, _, sm = example("office")
    store_world_map(world, sm)
    ans = world.query_one(term("object", "window1", Var("P"), Var("Props")))
    props = {p.args[0]: p.args[1] for p in ans["Props"]}
    assert props["open"] == "false"
    assert props["size"] == term("size", 1.2, 0.15, 1.0)


def test_labels_use_the_class_phrase_and_the_given_label(world):
    _, _, sm = example("office")
    store_world_map(world, sm)
    labels = {a["L"] for a in world.query(term("label", "window1", Var("L")))}
    assert labels == {"window", "corridor window"}
    assert world.query_one(term("label", "phdRoom", Var("L")))["L"] == "phd room"
    assert world.query_one(term("label", "coffeeMachine1", Var("L")))["L"] == "coffee machine"


def test_position_of_an_area_is_its_dynamic_node_in_metres(world):
    _, _, sm = example("office")
    store_world_map(world, sm)
    pose = world.query_text("position(phdRoom, P)")[0]["P"]
    n = sm.topology.nodes["phdRoom_node"]
    assert pose == term("pose", n["x"], n["y"], n["theta"])
    assert 0.5 < n["x"] < 8.5 and 0.5 < n["y"] < 5.0     # inside the phd room


def test_rebuilding_is_idempotent_and_keeps_other_labels(world):
    sm = two_rooms_map()
    world.assert_(term("label", "robby", "the robot"))
    store_world_map(world, sm)
    first = sorted(map(str, world.facts("world")))
    store_world_map(world, sm)
    assert sorted(map(str, world.facts("world"))) == first
    assert world.ask(term("label", "robby", "the robot"))


def test_cells_store_empty_area_as_empty_atom(world):
    doc = {"areas": [{"name": "west", "x": 2.0, "y": 2.5}], "objects": []}
    store_world_map(world, two_rooms_map(doc, door_open=False))
    assert world.query(term("cell", Var("I"), Var("B"), "", Var("O"), Var("D")), limit=1)
