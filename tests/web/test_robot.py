"""The robot session behind the page: the paper's loop driven through the API (no browser)."""

from __future__ import annotations

import json
import math

import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from mapping.occupancy import load_map

from tests.web._http import post_json, request, world_bytes


def _crossings(world, path: list[list[float]]) -> list[tuple[float, float]]:
    """Points, every quarter pixel along the drawn path, that are not free floor on the map."""
    m = load_map(world / "map.yaml")
    step = m.resolution / 4
    bad = []
    for (ax, ay), (bx, by) in zip(path[:-1], path[1:]):
        n = max(1, int(math.dist((ax, ay), (bx, by)) / step) + 1)
        for k in range(n + 1):
            x, y = ax + (bx - ax) * k / n, ay + (by - ay) * k / n
            if not m.contains(x, y) or not m.free[m.world_to_pixel(x, y)]:
                bad.append((round(x, 3), round(y, 3)))
    return bad


def _world(live) -> dict:
    return json.loads(request(live.url, path="/api/world")[2])


def _say(live, text: str) -> dict:
    status, doc = post_json(live, "/api/command", {"text": text})
    assert status == 200, doc
    return doc


def test_wall_check_catches_a_segment_through_a_wall(office):
    # the meeting room and the lab are side by side: a straight line between their nodes crosses the wall
    assert _crossings(office, [[13.925, 3.125], [18.025, 3.425]])


@pytest.mark.parametrize("targets", [["meetingRoom", "phdRoom", "bathroom"],
                                     ["desk1", "window1", "professorOffice", "laboratory"]])
def test_routes_drawn_never_cross_a_wall(live, targets):
    for name in targets:
        status, doc = post_json(live, "/api/goto", {"target": name})
        assert status == 200 and doc["route"]["kind"] == "drive", doc
        assert len(doc["route"]["path"]) > 10
        assert _crossings(live.world, doc["route"]["path"]) == []


def test_route_drawn_is_the_path_driven_from_the_last_pose(live):
    first = post_json(live, "/api/goto", {"target": "laboratory"})[1]
    second = post_json(live, "/api/goto", {"target": "bathroom"})[1]
    path = second["route"]["path"]
    assert path[0] == pytest.approx(first["robot"]["pose"][:2], abs=1e-3)
    assert path[-1] == pytest.approx(second["robot"]["pose"][:2], abs=1e-3)
    length = sum(math.dist(a, b) for a, b in zip(path[:-1], path[1:]))
    assert length == pytest.approx(second["route"]["length"], rel=0.02)
    assert _world(live)["route"] == second["route"]


def test_unknown_object_asks_for_help_and_no_drops_it(live):
    doc = _say(live, "go to the printer")
    assert doc["action"] == "ASK" and doc["question"] and doc["robot"]["asking"]
    assert "Can you show me?" in doc["reply"] and doc["robot"]["state"] == ["CHelp"]
    doc = _say(live, "no")
    assert doc["reply"] == "All right." and doc["robot"]["state"] == ["Wait"] and not doc["robot"]["asking"]


def test_object_shown_through_the_page_controls_is_added(live):
    _say(live, "go to the printer")
    assert _say(live, "yes")["robot"]["following"]
    status, doc = post_json(live, "/api/walk", {"target": "printer1"})
    assert status == 200 and doc["reply"].startswith("I followed you")
    assert doc["route"]["kind"] == "follow" and _crossings(live.world, doc["route"]["path"]) == []
    assert doc["person"] is not None
    status, doc = post_json(live, "/api/point", {"target": "printer1"})
    assert status == 200 and doc["reply"].endswith("What is it?")
    assert _say(live, "this is the printer")["reply"] == "Is this the printer?"
    assert "I added the printer (printer1)" in _say(live, "yes")["reply"]
    with WorldKB.open(live.world, readonly=True) as kb:
        assert kb.query_one(term("instance_of", "printer1", "Printer")) is not None
    scene = {o["name"]: o["known"] for o in _world(live)["scene"]}
    assert scene["printer1"] is True and scene["trashBin1"] is False


def test_no_to_the_confirmation_adds_nothing(live):
    _say(live, "go to the printer")
    _say(live, "yes")
    post_json(live, "/api/walk", {"target": "printer1"})
    post_json(live, "/api/point", {"target": "printer1"})
    _say(live, "this is the printer")
    before = world_bytes(live.world)
    doc = _say(live, "no")
    assert doc["reply"] == "All right: I do not add the printer."
    after = world_bytes(live.world)
    assert after["tags.yaml"] == before["tags.yaml"]
    with WorldKB.open(live.world, readonly=True) as kb:
        assert kb.query_one(term("object", "printer1", Var("_P"), Var("_Q"))) is None


def test_stop_and_go_on_act_on_following(live):
    _say(live, "follow me")
    assert _say(live, "stop")["reply"] == "Stopped."
    doc = _say(live, "go on")
    assert doc["reply"] == "I am following you." and doc["robot"]["following"]


def test_go_home_drives_to_the_hub_and_journals_the_pose(live):
    post_json(live, "/api/goto", {"target": "phdRoom"})
    doc = _say(live, "go home")
    assert doc["reply"] == "I am home." and doc["robot"]["area"] == "corridor"
    with WorldKB.open(live.world, readonly=True) as kb:
        node = kb.query_one(term("topo_node", "corridor_node", Var("_K"), Var("P"), Var("_A")))["P"]
        pose = kb.query_one(term("robot_pose", Var("P")))["P"]
    assert pose.args[:2] == pytest.approx(node.args[:2], abs=1e-3)


def test_inspection_is_answered_from_the_kb(live):
    doc = _say(live, "check whether the window in the corridor is open")
    assert doc["action"] == "INSPECT" and doc["reply"].endswith("The window is closed."), doc
    assert doc["route"]["kind"] == "drive"


def test_stage_direction_typed_in_the_command_box_is_refused_and_changes_nothing(live):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/command", {"text": "[walks to printer1]"})
    assert status == 400 and "walk to" in doc["error"]
    assert world_bytes(live.world) == before


def test_prolog_goal_typed_in_the_command_box_is_refused(live):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/command", {"text": "?- assertz(area(x))"})
    assert status == 400 and "Prolog box" in doc["error"]
    assert world_bytes(live.world) == before


@pytest.mark.parametrize("path,body,code", [
    ("/api/walk", {"target": "nowhere"}, 404), ("/api/walk", {"target": [1.0]}, 400),
    ("/api/walk", {"target": [1e9, 2.0]}, 400), ("/api/walk", {"target": "x] [points at y"}, 400),
    ("/api/walk", {"target": [True, 2.0]}, 400), ("/api/point", {"target": "laboratory"}, 404),
    ("/api/point", {"target": ["printer1"]}, 400), ("/api/point", {"object": "printer1"}, 400)])
def test_malformed_user_action_gets_4xx_and_changes_nothing(live, path, body, code):
    before = world_bytes(live.world)
    status, doc = post_json(live, path, body)
    assert status == code and doc["error"]
    assert world_bytes(live.world) == before


def test_page_that_only_looks_writes_nothing(live):
    before = world_bytes(live.world)
    assert _world(live)["robot"]["assumed"]
    doc = _say(live, "x), halt, (true")
    assert doc["action"] == "NOT_UNDERSTOOD"
    assert world_bytes(live.world) == before


def test_other_writers_work_between_requests_and_the_robot_sees_them(live):
    post_json(live, "/api/goto", {"target": "laboratory"})
    with WorldKB.open(live.world) as kb:  # `semmap assert` beside the server
        kb.assert_(term("label", "bathroom", "the loo"))
    doc = _say(live, "go to the loo")
    assert doc["grounding"][0]["referents"][0]["symbol"] == "bathroom" and doc["robot"]["area"] == "bathroom"


def test_robot_moved_by_another_process_starts_from_there(live):
    post_json(live, "/api/goto", {"target": "laboratory"})
    with WorldKB.open(live.world) as kb, kb.transaction():  # e.g. `semmap run` in between
        kb.retract_all(term("robot_pose", Var("_")))
        kb.assert_(term("robot_pose", term("pose", 3.825, 3.375, 0.0)))
    doc = post_json(live, "/api/goto", {"target": "bathroom"})[1]
    assert doc["route"]["path"][0] == pytest.approx([3.825, 3.375], abs=1e-3)


def test_command_while_world_is_held_elsewhere_gets_409_and_the_robot_stays(live):
    _say(live, "go to the printer")
    kb = WorldKB.open(live.world)  # another command holds the write lock
    try:
        before = world_bytes(live.world)
        status, doc = post_json(live, "/api/command", {"text": "yes"})
        assert status == 409 and "another process" in doc["error"]
        assert world_bytes(live.world) == before
    finally:
        kb.close()
    assert _say(live, "yes")["reply"] == "I am following you."  # the question was still open


def test_next_robot_session_starts_where_the_served_robot_stopped(live):
    from semmap.robot import RobotSession

    doc = post_json(live, "/api/goto", {"target": "professorOffice"})[1]
    live.stop()
    with WorldKB.open(live.world) as kb:
        session = RobotSession(kb)
        assert (session.sim.x, session.sim.y) == pytest.approx(doc["robot"]["pose"][:2], abs=1e-3)
    live.stop = lambda: None  # already stopped
