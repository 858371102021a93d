import networkx as nx

from mapping.topology import dynamic_node_id, write_graphml

from ._maps import example, two_rooms_map


def test_one_dynamic_node_per_area_at_a_free_interior_point():
    _, tags, sm = example("office")
    g = sm.topology
    dyn = [n for n, a in g.nodes(data=True) if a["kind"] == "dynamic"]
    assert sorted(dyn) == sorted(dynamic_node_id(a.name) for a in tags.areas)
    for n in dyn:
        a = g.nodes[n]
        r, c = sm.map.world_to_pixel(a["x"], a["y"])
        assert sm.rooms.area_at(r, c) == a["area"] and sm.navigable[r, c]


def test_a_static_node_on_each_side_of_each_door():
    _, tags, sm = example("office")
    g = sm.topology
    for door in (o for o in tags.objects if o.is_door):
        sides = [n for n, a in g.nodes(data=True) if a["kind"] == "static" and a["door"] == door.name]
        assert len(sides) == 2
        areas = {g.nodes[n]["area"] for n in sides}
        assert "corridor" in areas and len(areas) == 2
        u, v = sides
        assert g.edges[u, v]["behaviour"] == f"cross_door({door.name})"
        for n in sides:
            assert g.edges[n, dynamic_node_id(g.nodes[n]["area"])]["behaviour"] == "navigate"


def test_every_area_is_reachable_in_the_office_graph():
    _, _, sm = example("office")
    assert nx.is_connected(sm.topology)


def test_areas_touching_without_a_tagged_door_are_joined_by_navigate():
    doc = {"areas": [{"name": "west", "x": 2.0, "y": 2.5}, {"name": "east", "x": 8.0, "y": 2.5}],
           "objects": []}
    g = two_rooms_map(doc).topology
    assert g.edges["west_node", "east_node"]["behaviour"] == "navigate"


def test_graphml_round_trips(tmp_path):
    sm = two_rooms_map()
    write_graphml(sm.topology, tmp_path / "t.graphml")
    back = nx.read_graphml(tmp_path / "t.graphml")
    assert set(back.nodes) == set(sm.topology.nodes)
    assert back.edges["door1_west", "door1_east"]["behaviour"] == "cross_door(door1)"
