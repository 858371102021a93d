import numpy as np
import pytest

from mapping.planning import NoRouteError, astar, metric_path, navigable, plan_route

from ._maps import example, two_rooms, two_rooms_map


def _on_free(sm, path):
    return all(sm.map.free[sm.map.world_to_pixel(x, y)] for x, y in path)


def test_route_crosses_the_door_between_the_rooms():
    sm = two_rooms_map()
    r = plan_route(sm, "west", "east")
    assert [w.name for w in r.waypoints] == ["west", "door1_west", "door1_east", "east_node"]
    assert r.behaviours == ["navigate", "cross_door(door1)", "navigate"]


def test_metric_path_never_goes_through_walls():
    sm = two_rooms_map()
    r = plan_route(sm, "west", "east")
    assert _on_free(sm, r.path)
    # every point keeps the robot's radius from the walls
    assert all(sm.navigable[sm.map.world_to_pixel(x, y)] for x, y in r.path)
    # it has to pass the doorway (y 2.05 .. 2.95) where it crosses x = 5
    crossing = [y for (x, y) in r.path if 4.9 <= x <= 5.1]
    assert crossing and all(2.05 < y < 2.95 for y in crossing)


def test_no_metric_path_through_a_closed_wall():
    m = two_rooms(door_open=False)
    with pytest.raises(NoRouteError, match="no free way"):
        metric_path(m, navigable(m, 0.2), (2.0, 2.5), (8.0, 2.5))


def test_astar_finds_the_way_round_an_obstacle():
    nav = np.ones((20, 20), bool)
    nav[5:20, 10] = False
    path = astar(nav, (19, 0), (19, 19))
    assert path[0] == (19, 0) and path[-1] == (19, 19)
    assert all(nav[p] for p in path) and min(r for r, _ in path) < 5


def test_route_to_an_object_ends_at_its_approach_pose():
    _, _, sm = example("office")
    r = plan_route(sm, "phdRoom", "coffeeMachine1")
    assert r.waypoints[-1].pose == sm.approaches["coffeeMachine1"]
    assert "cross_door(door1)" in r.behaviours
    assert _on_free(sm, r.path)


def test_unknown_target_is_an_error():
    with pytest.raises(NoRouteError, match="unknown target 'kitchen'"):
        plan_route(two_rooms_map(), "west", "kitchen")


def _geodesic(sm, a, b):
    import math
    pa, pb = (sm.topology.nodes[sm.dynamic_node(n)] for n in (a, b))
    path = metric_path(sm.map, sm.navigable, (pa["x"], pa["y"]), (pb["x"], pb["y"]))
    return sum(math.dist(p, q) for p, q in zip(path[:-1], path[1:]))


def test_route_follows_the_floor_not_the_corridor_centre_node():
    # "go to the lab" from the phd room: 25.1 m by way of the corridor's centre node
    # before; the floor between them is about 13 m.
    _, _, sm = example("office")
    r = plan_route(sm, "phdRoom", "laboratory")
    assert r.length <= 1.2 * _geodesic(sm, "phdRoom", "laboratory")
    assert "corridor_node" not in [w.name for w in r.waypoints]
    assert r.behaviours == ["navigate", "cross_door(door1)", "navigate", "cross_door(door2)",
                            "navigate"]


def test_every_route_of_the_office_is_within_1_2x_the_geodesic():
    _, _, sm = example("office")
    names = [a.name for a in sm.tags.areas]
    for a in names:
        for b in names:
            if a != b:
                assert plan_route(sm, a, b).length <= 1.2 * _geodesic(sm, a, b) + 1e-6, (a, b)


def test_the_graph_plan_alone_is_still_the_topological_shortest_path():
    _, _, sm = example("office")
    r = plan_route(sm, "phdRoom", "laboratory", metric=False)
    assert r.path == () and "corridor_node" in [w.name for w in r.waypoints]
