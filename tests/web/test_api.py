"""The web view's JSON API: validation, CSRF, hosts, moves and the query box (no browser)."""

from __future__ import annotations

import json
import threading

import pytest

from kb.store import WorldKB
from kb.terms import Compound, Var, term
from semmap.web import make_server

from tests.web._http import post_json, request, world_bytes


def _robot_pose(world):
    with WorldKB.open(world, readonly=True) as kb:
        a = kb.query_one(term("robot_pose", Var("P")))
    return a["P"] if a else None


def test_world_api_lists_areas_objects_cells_and_graph(live):
    status, _, body = request(live.url, path="/api/world")
    w = json.loads(body)
    assert status == 200
    assert {a["name"] for a in w["areas"]} == {"phdRoom", "laboratory", "meetingRoom",
                                              "professorOffice", "bathroom", "corridor"}
    assert len(w["objects"]) == 20 and len(w["doors"]) == 5
    assert len(w["cells"]) > 100
    assert any(n["kind"] == "dynamic" for n in w["topology"]["nodes"]) and w["topology"]["edges"]


def test_map_images_are_png_of_the_map_size(live):
    import cv2
    import numpy as np

    for name in ("map.png", "rooms.png"):
        status, headers, body = request(live.url, path=f"/api/{name}")
        assert status == 200 and headers["Content-Type"] == "image/png"
        img = cv2.imdecode(np.frombuffer(body, np.uint8), cv2.IMREAD_UNCHANGED)
        assert img.shape[:2] == (260, 500)


def test_goto_moves_robot_and_journals_its_pose(live):
    status, doc = post_json(live, "/api/goto", {"target": "meetingRoom"})
    assert status == 200
    assert doc["robot"]["area"] == "meetingRoom"
    assert doc["reply"].startswith("I am in the meeting room")
    assert doc["route"]["waypoints"][-1]["name"] == "meetingRoom_node"
    assert any(w["behaviour"].startswith("cross_door") for w in doc["route"]["waypoints"])
    pose = _robot_pose(live.world)
    assert pose == Compound("pose", tuple(doc["robot"]["pose"]))


def test_goto_object_stops_at_its_approach_pose(live):
    world = json.loads(request(live.url, path="/api/world")[2])
    obj = next(o for o in world["objects"] if o["approach"] and o["class"] != "Door")
    status, doc = post_json(live, "/api/goto", {"target": obj["name"]})
    assert status == 200
    assert doc["robot"]["pose"][:2] == pytest.approx(obj["approach"][:2], abs=1e-3)


def test_post_without_token_is_refused_and_changes_nothing(live):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/goto", {"target": "laboratory"}, token=None)
    assert status == 403 and "X-CSRF-Token" in doc["error"]
    assert world_bytes(live.world) == before


def test_post_with_wrong_token_is_refused(live):
    before = world_bytes(live.world)
    status, _ = post_json(live, "/api/goto", {"target": "laboratory"}, token="x" * 43)
    assert status == 403
    assert world_bytes(live.world) == before


@pytest.mark.parametrize("body", ['{"target": ', '[]', '{"target": 3}', '{"target": ""}',
                                  '{"target": "lab", "x": 1}', '{"goal": "lab"}',
                                  '{"target": "a\\u0000b"}', '"laboratory"'])
def test_malformed_goto_gets_400_and_changes_nothing(live, body):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/goto", body)
    assert status == 400 and doc["error"]
    assert world_bytes(live.world) == before


def test_unknown_target_gets_404_naming_it(live):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/goto", {"target": "x), halt, (true"})
    assert status == 404 and "x), halt, (true" in doc["error"]
    assert world_bytes(live.world) == before


def test_non_json_content_type_is_refused(live):
    status, doc = post_json(live, "/api/goto", "target=laboratory",
                            headers={"Content-Type": "application/x-www-form-urlencoded"})
    assert status == 415


def test_oversized_body_is_refused(live):
    status, _ = post_json(live, "/api/command", {"text": "go " * 5000})
    assert status == 413


def test_foreign_host_header_is_refused(live):
    status, _, body = request(live.url, path="/api/world", headers={"Host": "attacker.example:80"})
    assert status == 421 and b"Host" in body


def test_cross_origin_post_is_refused(live):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/goto", {"target": "laboratory"},
                            headers={"Origin": "http://attacker.example"})
    assert status == 403 and "cross-origin" in doc["error"]
    assert world_bytes(live.world) == before


def test_static_files_outside_the_page_are_not_served(live):
    for path in ("/static/../web.py", "/static/%2e%2e/web.py", "/static/index.html", "/etc/passwd"):
        assert request(live.url, path=path)[0] == 404


def test_page_carries_token_and_security_headers(live):
    status, headers, body = request(live.url)
    assert status == 200 and live.token.encode() in body
    assert "default-src 'none'" in headers["Content-Security-Policy"]
    assert headers["X-Frame-Options"] == "DENY"


def test_command_returns_frames_grounding_and_reply(live):
    status, doc = post_json(live, "/api/command", {"text": "go to the lab"})
    assert status == 200
    assert doc["frames"][0]["frame"] == "MOTION"
    assert doc["frames"][0]["elements"]["GOAL"] == "to the lab"
    assert doc["grounding"][0]["referents"][0]["symbol"] == "laboratory"
    assert doc["robot"]["area"] == "laboratory" and doc["route"]["kind"] == "drive"


def test_command_not_understood_changes_nothing(live):
    before = world_bytes(live.world)
    status, doc = post_json(live, "/api/command", {"text": "x), halt, (true"})
    assert status == 200 and doc["action"] == "NOT_UNDERSTOOD"
    assert world_bytes(live.world) == before


def test_query_box_is_off_without_allow_prolog(live):
    status, doc = post_json(live, "/api/query", {"goal": "area(A)"})
    assert status == 403 and "--allow-prolog" in doc["error"]


def test_query_box_answers_read_only_goal_when_allowed(live_prolog):
    status, doc = post_json(live_prolog, "/api/query", {"goal": "position(phdRoom, P)."})
    assert status == 200
    assert doc["answers"] == [{"P": {"pose": [3.825, 3.375, 0.0]}}]


@pytest.mark.parametrize("goal", ["halt", "assertz(area(x))", "retract(area(_))", "shell('ls')",
                                  "G = halt, call(G)", "forall(member(G, [halt]), G)",
                                  "findall(X, (area(X), halt), L)", "exclude(shell, ['touch F'], X)",
                                  "exclude(retract, [area(phdRoom)], _)", "exclude(halt, [0], _)",
                                  "system:halt", "not(halt)", "findall(x, (X = halt, X), _)",
                                  "open('/etc/passwd', read, S)", "consult('/tmp/x.pl')",
                                  "process_create(path(ls), [], [])", "system:assertz(area(x))"])
def test_query_box_refuses_goals_that_change_or_leave_the_world(live_prolog, goal):
    before = world_bytes(live_prolog.world)
    status, doc = post_json(live_prolog, "/api/query", {"goal": goal})
    assert status == 403 and doc["error"].startswith("the Prolog box refused the goal")
    assert world_bytes(live_prolog.world) == before
    assert request(live_prolog.url, path="/api/version")[0] == 200  # still serving
    status, doc = post_json(live_prolog, "/api/query", {"goal": "area(phdRoom)"})
    assert status == 200 and doc["answers"] == [{}]  # the world is as it was


def test_query_box_stops_a_goal_that_runs_too_long(live_prolog):
    status, doc = post_json(live_prolog, "/api/query", {"goal": "between(1, inf, X), X < 0"})
    assert status == 400 and "time limit" in doc["error"]


def test_query_box_time_limit_covers_writing_a_huge_answer_out(live_prolog):
    status, doc = post_json(live_prolog, "/api/query", {"goal": "length(L, 5000000), msort(L, S)"})
    assert status == 400 and "stopped the goal" in doc["error"]
    assert post_json(live_prolog, "/api/query", {"goal": "area(A)"})[0] == 200


def test_query_box_shows_at_most_50_answers_and_says_there_are_more(live_prolog):
    status, doc = post_json(live_prolog, "/api/query", {"goal": "between(1, 1000000, X)"})
    assert status == 200 and len(doc["answers"]) == 50 and doc["more"]
    assert doc["answers"][-1] == {"X": 50} and doc["texts"][-1] == {"X": "50"}


def test_query_box_answers_infinite_numbers_as_text(live_prolog):
    status, doc = post_json(live_prolog, "/api/query", {"goal": "X is inf, Y is nan"})
    assert status == 200 and doc["answers"] == [{"X": "1.0Inf", "Y": "1.5NaN"}]  # as Prolog writes them


def test_version_grows_when_the_world_changes_elsewhere(live):
    v1 = json.loads(request(live.url, path="/api/version")[2])["version"]
    assert json.loads(request(live.url, path="/api/version")[2])["version"] == v1
    with WorldKB.open(live.world) as kb:  # another writer, as `semmap assert` would be
        kb.assert_(term("label", "laboratory", "the lab"))
    v2 = json.loads(request(live.url, path="/api/version")[2])["version"]
    assert v2 > v1
    world = json.loads(request(live.url, path="/api/world")[2])
    lab = next(a for a in world["areas"] if a["name"] == "laboratory")
    assert "the lab" in lab["labels"]


def test_move_while_world_is_held_elsewhere_gets_409_and_changes_nothing(live):
    kb = WorldKB.open(live.world)  # holds the write lock, like another running command
    try:
        before = world_bytes(live.world)
        status, doc = post_json(live, "/api/goto", {"target": "laboratory"})
        assert status == 409 and "another process" in doc["error"]
        assert world_bytes(live.world) == before
    finally:
        kb.close()


def test_server_binds_loopback_by_default(office):
    server = make_server(office, port=0)
    try:
        assert server.server_address[0] == "127.0.0.1"
        assert server.url.startswith("http://127.0.0.1:")
    finally:
        server.close()


def test_turn_around_turns_the_robot_in_place(live):
    post_json(live, "/api/goto", {"target": "laboratory"})
    before = json.loads(request(live.url, path="/api/world")[2])["robot"]["pose"]
    status, doc = post_json(live, "/api/command", {"text": "turn around"})
    assert status == 200 and doc["action"] == "TURN"
    x, y, th = doc["robot"]["pose"]
    assert (x, y) == (before[0], before[1])
    assert abs(abs(th - before[2]) - 3.1416) < 1e-3


def _add_places(world):
    with WorldKB.open(world) as kb, kb.transaction():
        for name, cat, (x, y) in (("corridor1", "corridor", (10.0, 6.0)), ("office1", "office", (3.0, 2.5))):
            kb.assert_(term("place", name, cat))
            kb.assert_(term("label", name, name.replace("1", " 1")))
            kb.assert_(term("place_vertex", name, 0, term("pose", x, y, 0.0)))
        kb.assert_(term("place_transition", "corridor1", "office1", 0.5))
        kb.assert_(term("place_transition", "office1", "corridor1", 0.5))


def test_place_graph_is_served_and_its_places_are_targets(live):
    _add_places(live.world)
    world = json.loads(request(live.url, path="/api/world")[2])
    assert {p["name"] for p in world["places"]["places"]} == {"corridor1", "office1"}
    assert len(world["places"]["transitions"]) == 2
    assert world["robot"]["place"] == "corridor1"  # the start: home, in the corridor
    status, doc = post_json(live, "/api/goto", {"target": "office1"})
    assert status == 200
    assert doc["robot"]["area"] == "phdRoom" and doc["robot"]["place"] == "office1"
    assert doc["robot"]["pose"][:2] == [3.0, 2.5]


def test_reloads_during_saves_show_every_acknowledged_fact_once(live):
    acknowledged: list[str] = []

    def writer():
        with WorldKB.open(live.world) as kb:
            for i in range(30):
                kb.assert_(term("label", "laboratory", f"lab {i}"))
                acknowledged.append(f"lab {i}")
                kb.save()

    thread = threading.Thread(target=writer)
    thread.start()
    try:
        while thread.is_alive():
            known = list(acknowledged)  # acknowledged before this request was sent
            world = json.loads(request(live.url, path="/api/world")[2])
            labels = next(a for a in world["areas"] if a["name"] == "laboratory")["labels"]
            assert len(labels) == len(set(labels)), labels  # nothing doubled
            assert set(known) <= set(labels)  # nothing acknowledged missing
    finally:
        thread.join()
