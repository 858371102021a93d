"""The paper's loop on the simulated robot: whole scripts, asserted on transcript, KB and cell map."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kb.store import WorldKB
from kb.terms import Compound, Var, term
from semmap.behaviour import State
from semmap.robot import GREETING, RobotSession

TAG_PRINTER = ["go to the printer", "yes", "[walks to printer1]", "[points at printer1]", "this is the printer"]


def _talk(world: Path, lines: list[str]) -> tuple[list[str], "RobotSession"]:
    kb = WorldKB.open(world)
    session = RobotSession(kb)
    replies = [session.start()] + [session.handle(line).reply for line in lines]
    return replies, session


def _objects(kb) -> set[str]:
    return {a["O"] for a in kb.query(term("object", Var("O"), Var("_P"), Var("_Q")))}


def _world_facts(kb) -> set[str]:
    from kb.terms import to_text
    return {to_text(f) for f in kb.facts("world") if not (isinstance(f, Compound) and f.functor == "robot_pose")}


def test_robot_greets_and_carries_out_a_grounded_command(office):
    replies, s = _talk(office, ["go to the lab"])
    s.kb.close()
    assert replies[0] == GREETING
    assert replies[1].startswith("I am in the lab")
    assert s.sm.area_of(s.sim.x, s.sim.y) == "laboratory"


def test_unknown_goal_asks_for_help_and_changes_nothing(office):
    _, s = _talk(office, [])
    before = _world_facts(s.kb)
    reply = s.handle("go to the printer").reply
    assert reply.startswith("I don't know where the printer is. Can you show me?")
    assert _world_facts(s.kb) == before
    assert s.run.in_state(State.HELP)
    s.kb.close()


def test_tagging_adds_the_object_to_kb_and_cell_map_and_go_to_works(office):
    replies, s = _talk(office, TAG_PRINTER + ["yes", "go to the printer"])
    kb = s.kb
    assert replies[4].startswith("I see the laser dot")
    assert replies[5] == "Is this the printer?"
    assert "I added the printer (printer1)" in replies[6]
    assert replies[7].startswith("I am at the printer")
    assert kb.ask(term("instance_of", "printer1", "Printer"))
    assert kb.ask(term("located_in", "printer1", "laboratory"))
    cells = kb.query(term("cell", Var("I"), Var("B"), Var("A"), Var("O"), Var("D")))
    assert any("printer1" in c["O"] for c in cells)
    on_disk = json.loads((office / "cellmap.json").read_text())
    assert "printer1" in json.dumps(on_disk)
    assert "printer1" in (office / "tags.yaml").read_text()
    pose = kb.query_one(term("object", "printer1", Var("P"), Var("_")))["P"]
    assert math.hypot(pose.args[0] - 15.9, pose.args[1] - 4.2) < 0.2   # the scene's printer1
    kb.close()


def test_refused_confirmation_adds_nothing(office):
    replies, s = _talk(office, TAG_PRINTER[:4])   # go, yes, walk, point: the robot stands by it
    before = _world_facts(s.kb)
    files = {n: (office / n).read_bytes() for n in ("tags.yaml", "cellmap.json")}
    r1 = s.handle("this is the printer").reply
    r2 = s.handle("no").reply
    assert r1 == "Is this the printer?" and r2.startswith("All right: I do not add")
    assert _world_facts(s.kb) == before
    assert {n: (office / n).read_bytes() for n in files} == files
    assert s.handle("go to the printer").reply.startswith("I don't know where the printer is")
    s.kb.close()


def test_naming_without_the_dot_asks_to_point_first(office):
    replies, s = _talk(office, ["this is the printer", "yes"])
    assert replies[1].startswith("Point at it with the laser first")
    assert "printer1" not in _objects(s.kb)
    s.kb.close()


def test_grammar_sets_follow_the_plan_state(office):
    from grammars.parser import Context
    _, s = _talk(office, TAG_PRINTER[:4])
    assert s.context() is Context.CATEGORIZATION
    s.handle("this is the printer")
    assert s.context() is Context.CONFIRMATION
    s.handle("yes")
    assert s.context() is Context.MOTION
    s.kb.close()


def test_follow_stop_go_on_and_turn_left(office):
    replies, s = _talk(office, ["follow me", "stop", "go on", "go on", "turn left", "stop", "stop"])
    assert replies[1:] == ["I am following you.", "Stopped.", "I am following you.", "I am following you already.",
                           "Turning left.", "Stopped.", "I am standing still already."]
    s.kb.close()


def test_go_home_returns_to_the_home_pose(office):
    replies, s = _talk(office, ["go to the lab", "go home"])
    home = s.kb.query_one(term("home_pose", Var("P")))["P"]
    assert replies[2] == "I am home."
    assert math.hypot(s.sim.x - home.args[0], s.sim.y - home.args[1]) < 0.05
    s.kb.close()


def test_inspection_is_answered_from_the_kb_after_going_there(office):
    replies, s = _talk(office, ["check whether the window in the corridor is open"])
    assert replies[1].startswith("I am at the window") and replies[1].endswith("The window is closed.")
    assert math.hypot(s.sim.x - 0.95, s.sim.y - 6.0) < 0.3
    s.kb.close()


def test_robot_pose_is_world_knowledge_and_the_next_run_starts_there(office):
    _, s = _talk(office, ["go to the meeting room"])
    where = (s.sim.x, s.sim.y)
    s.kb.close()
    kb = WorldKB.open(office)
    stored = kb.query_one(term("robot_pose", Var("P")))["P"]
    assert (stored.args[0], stored.args[1]) == pytest.approx(where, abs=1e-3)
    again = RobotSession(kb)
    assert (again.sim.x, again.sim.y) == pytest.approx(where, abs=1e-3)
    kb.close()


def test_moved_object_gets_new_facts_and_keeps_its_history(office):
    _, s = _talk(office, TAG_PRINTER + ["yes"])
    old = s.kb.query_one(term("object", "printer1", Var("P"), Var("_")))["P"]
    reply = s.handle("the printer is now in the meeting room").reply
    kb = s.kb
    assert reply.startswith("Thanks: the printer is now in the meeting room")
    assert kb.ask(term("located_in", "printer1", "meetingRoom"))
    hist = kb.query(term("object_history", "printer1", Var("P"), Var("T")))
    assert [h["P"] for h in hist] == [old] and hist[0]["T"] > 1.7e9
    cells = kb.query(term("cell", Var("I"), Var("B"), Var("A"), Var("O"), Var("D")))
    assert {c["A"] for c in cells if "printer1" in c["O"]} == {"meetingRoom"}
    kb.close()


def test_tagging_a_known_object_elsewhere_moves_it(office):
    _, s = _talk(office, TAG_PRINTER + ["yes", "[moves printer1 to 24.0,3.5]", "go to the meeting room",
                                        "follow me", "[walks to printer1]", "[points at printer1]"])
    q = s.handle("this is the printer").reply
    assert q.startswith("Is this the printer? I knew it in the lab")
    assert "I moved the printer in the meeting room" in s.handle("yes").reply
    new = s.kb.query_one(term("object", "printer1", Var("P"), Var("_")))["P"]
    assert math.hypot(new.args[0] - 24.0, new.args[1] - 3.5) < 0.2
    assert len(s.kb.query(term("object_history", "printer1", Var("P"), Var("T")))) == 1
    assert len({a["O"] for a in s.kb.query(term("instance_of", Var("O"), "Printer"))}) == 1
    s.kb.close()


def test_an_indefinite_name_tags_a_new_instance(office):
    _, s = _talk(office, TAG_PRINTER + ["yes", "follow me", "[walks to fireExtinguisher1]",
                                        "[points at fireExtinguisher1]", "this is a fire extinguisher", "yes"])
    assert s.kb.ask(term("instance_of", "fireExtinguisher1", "FireExtinguisher"))
    assert s.kb.ask(term("property", "fireExtinguisher1", "color", "red"))   # inherited from the class
    s.kb.close()


def test_unknown_stage_direction_is_explained(office):
    replies, s = _talk(office, ["[dances]", "[points at unicorn]"])
    assert "stage direction" in replies[1] and "[walks to TARGET]" in replies[1]
    assert "no object 'unicorn'" in replies[2]
    s.kb.close()


def test_pointing_from_another_room_asks_to_be_led_there(office):
    replies, s = _talk(office, ["go to the phd room", "[points at printer1]"])
    assert "Lead me there" in replies[2]
    assert not s.run.in_state(State.TAGGING)
    s.kb.close()


def test_hostile_names_are_strange_names_not_code(office):
    replies, s = _talk(office, ["go to the x), halt, (true"])
    assert s.kb.ask(term("area", "corridor"))
    assert replies[1]
    s.kb.close()


def test_derived_files_behind_the_kb_are_rebuilt_from_it(office):
    _, s = _talk(office, TAG_PRINTER + ["yes"])
    s.kb.close()
    stale = (office / "tags.yaml").read_text().split("- name: printer1")[0]
    (office / "tags.yaml").write_text(stale)           # as if killed before the files were rewritten
    kb = WorldKB.open(office)
    again = RobotSession(kb)
    assert again.sm.tags.object("printer1") is not None
    assert "printer1" in (office / "tags.yaml").read_text()
    assert again.handle("go to the printer").reply.startswith("I am at the printer")
    kb.close()


def test_a_closed_question_is_answered_from_the_open_property(office):
    replies, s = _talk(office, ["check whether the window in the corridor is closed"])
    assert replies[1].endswith("The window is closed.")
    s.kb.close()


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(line=st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=60))
def test_any_line_gets_a_reply_and_adds_no_object(office, line):
    kb = WorldKB.open(office)
    try:
        s = RobotSession(kb)
        before = _objects(kb)
        turn = s.handle(line)
        assert isinstance(turn.reply, str) and turn.reply
        assert _objects(kb) == before
    finally:
        kb.close()


def test_a_changed_plan_changes_the_behaviour_without_code(office):
    from semmap.behaviour import DEFAULT_PLAN, parse_pnml
    text = DEFAULT_PLAN.read_text().replace("<text>FollowMe</text>", "<text>LookBack</text>")
    kb = WorldKB.open(office)
    s = RobotSession(kb, plan=parse_pnml(text, "no-follow.pnml"))
    s.start()
    assert s.handle("follow me").reply == "I cannot do that now (FollowMe in Wait)."
    assert s.sim.person is None
    kb.close()


def test_take_me_guide_me_drive_there_and_come_with_me_follows(office):
    replies, s = _talk(office, ["take me to the meeting room please", "guide me to the lab", "come with me to the phd room"])
    at_lab = s.sm.area_of(s.sim.x, s.sim.y)
    s.kb.close()
    assert replies[1].startswith("Come with me. I am in the meeting room")
    assert replies[2].startswith("Come with me. I am in the lab") and at_lab == "laboratory"
    assert replies[3] == "I am following you."  # the person leads: the robot follows, it does not drive ahead


def test_a_goal_with_no_place_asks_where_and_takes_the_answer(office):
    replies, s = _talk(office, ["go to", "the lab"])
    at = s.sm.area_of(s.sim.x, s.sim.y)
    s.kb.close()
    assert replies[1] == "Where should I go? Tell me the place's name."
    assert replies[2].startswith("I am in the lab") and at == "laboratory"


def test_a_short_move_drives_that_far_and_never_into_a_wall(office):
    _, s = _talk(office, [])
    x0, y0 = s.sim.x, s.sim.y
    reply = s.handle("move forward 100 m").reply  # far more than the room: it stops short of the wall
    moved = math.hypot(s.sim.x - x0, s.sim.y - y0)
    assert reply.startswith("I moved forward") and "in the way" in reply and 0 < moved < 100
    assert s.sim.navigable(s.sim.x, s.sim.y)
    reply = s.handle("turn around").reply
    x1, y1 = s.sim.x, s.sim.y
    assert s.handle("go forward half a metre").reply == "I moved forward 0.5 m."
    assert math.hypot(s.sim.x - x1, s.sim.y - y1) == pytest.approx(0.5, abs=0.06)
    pose = s.kb.query_one(term("robot_pose", Var("P")))["P"]
    s.kb.close()
    assert (float(pose.args[0]), float(pose.args[1])) == pytest.approx((s.sim.x, s.sim.y), abs=1e-3)


def test_come_here_drives_to_the_person_and_stops_beside_them(office):
    replies, s = _talk(office, ["follow me", "[walks to printer1]", "stop", "[walks to corridor]", "come here"])
    p = s.sim.person
    gap = math.hypot(p.x - s.sim.x, p.y - s.sim.y)
    s.kb.close()
    assert replies[5].startswith("I am here, next to you (") and gap == pytest.approx(0.8, abs=0.1)


def test_come_here_without_anyone_seen_says_so(office):
    replies, s = _talk(office, ["come here"])
    s.kb.close()
    assert replies[1].startswith("I cannot see where you are")


@pytest.mark.parametrize("said, m", [("two meters", 2.0), ("1.5 m", 1.5), ("half a metre", 0.5), ("a bit", 0.5),
                                     ("", 1.0), ("one and a half metres", 1.5), ("a couple of meters", 2.0),
                                     ("50 cm", 0.5), ("for 3 metres", 3.0)])
def test_the_distance_a_move_says(said, m):
    from semmap.nearby import metres
    assert metres(said) == pytest.approx(m)


def test_a_clarification_names_doors_by_their_rooms_and_takes_an_ordinal_or_a_place(office):
    replies, s = _talk(office, ["go to the door", "the one between the corridor and the bathroom",
                                "go to the desk", "the last one", "how big is the lab?", "which is the biggest room?"])
    door5 = s.kb.query_one(term("door_between", Var("D"), "corridor", "bathroom"))["D"]
    at = (s.sim.x, s.sim.y)
    s.kb.close()
    assert "the one between the corridor and the bathroom" in replies[1] and "door1" not in replies[1]
    assert replies[2].startswith("I am at the door") and door5 == "door5"
    assert replies[3].startswith("Which desk: ") and replies[4].startswith("I am at the desk")
    assert "the one in the professor office" in replies[3] and s.sm.area_of(*at) == "professorOffice"
    assert replies[5].startswith("The lab has about ") and replies[5].endswith(" m² of floor (its cells in the cell map).")
    assert replies[6].startswith("The biggest room is the ")


def test_go_back_returns_to_where_the_last_drive_started_and_move_back_reverses(office):
    _, s = _talk(office, [])
    start = (s.sim.x, s.sim.y)
    assert s.handle("go back").reply.startswith("I have not driven anywhere yet")
    replies = [s.handle(t).reply for t in ("go to the meeting room and then come back",)]
    back = (s.sim.x, s.sim.y)
    assert replies[0].startswith("I am in the meeting room") and "I am back where I was" in replies[0]
    assert math.dist(start, back) < 0.1
    reply = s.handle("move back").reply  # a move backwards, not a return: the heading is kept
    moved = math.dist(back, (s.sim.x, s.sim.y))
    s.kb.close()
    assert (reply.startswith("I moved back") and moved > 0.04) or (reply.startswith("I cannot move back") and moved == 0)


def test_show_me_a_place_leads_there_and_a_new_command_drops_a_pending_question(office):
    replies, s = _talk(office, ["show me the lab", "go to the door", "check whether the window in the corridor is open"])
    s.kb.close()
    assert replies[1].startswith("Come with me. I am in the lab")
    assert replies[2].startswith("Which door:")
    # the robot carries the new command out itself (it drives, then answers from the KB), not the dialogue's report
    assert replies[3].startswith("I am at the window") and replies[3].endswith("The window is closed.")


def test_leaving_a_room_drives_through_its_nearest_door_and_a_room_it_is_not_in_is_said(office):
    replies, s = _talk(office, ["go to the lab", "leave the lab", "exit the room", "goto the meeting room",
                                "get out of the lab"])
    s.kb.close()
    assert replies[2].startswith("I am in the corridor")  # the lab's one door opens on the corridor
    assert replies[3].startswith("I am in the ") and "corridor" not in replies[3]  # out of the corridor, into a room
    assert replies[4].startswith("I am in the meeting room")
    assert replies[5] == "I am not in the lab: I am in the meeting room."


def test_a_thing_the_map_does_not_hold_is_never_noted_as_located(office):
    _, s = _talk(office, [])
    before = _world_facts(s.kb)
    replies = [s.handle(t).reply for t in ("the fridge is in the lab", "the sofa is in the lab")]
    after = _world_facts(s.kb)
    s.kb.close()
    assert replies[0].startswith("I don't know any fridge in my map yet") and before == after
    assert replies[1].endswith("if it was moved, say 'the sofa is now in the lab'.")


def test_a_sequence_inspects_on_the_robot_and_says_what_it_cannot_do_once(office):
    replies, s = _talk(office, ["go to the lab and check whether the window in the corridor is open",
                                "go to the lab, grab the cup and bring it to me", "what are you doing?",
                                "follow me", "what are you doing?"])
    s.kb.close()
    assert replies[1].startswith("I am in the lab") and replies[1].endswith("The window is closed.")
    assert replies[2].count("I cannot") == 1 and "I cannot pick things up or bring things: " in replies[2]
    assert replies[3] == "I am standing in the lab, waiting for a command."
    assert replies[5] == "I am following you in the lab."


def test_i_want_to_go_somewhere_is_a_wish_to_be_taken_there(office):
    replies, s = _talk(office, ["i want to go to the meeting room", "i want you to go to the lab"])
    s.kb.close()
    assert replies[1].startswith("Come with me. I am in the meeting room")
    assert replies[2].startswith("I am in the lab")  # a command to the robot, not a wish of the speaker


def test_a_question_after_a_command_is_answered_about_where_the_robot_went(office):
    replies, s = _talk(office, ["go to the lab and tell me what is there", "go to the meeting room and clean the table"])
    s.kb.close()
    assert replies[1].startswith("I am in the lab") and "In the lab there are " in replies[1]
    assert replies[2].endswith("I don't know how to clean the table.")


def test_how_big_asked_in_the_embedded_order_is_answered(office):
    replies, s = _talk(office, ["go to the lab", "tell me how big it is", "can you tell me how big the lab is", "how big is it"])
    s.kb.close()
    assert replies[2] == replies[3] == replies[4]  # replies[0]: the greeting
    assert replies[2].startswith("The lab has about ") and replies[2].endswith(" m² of floor (its cells in the cell map).")
