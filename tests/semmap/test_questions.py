"""Talking about the map: questions answered from the KB, facts stated, the robot's words."""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from kb.store import WorldKB
from kb.terms import Var, term
from semmap.dialogue import Dialogue

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bench_questions", ROOT / "bench" / "questions.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)

DEV = bench.load_set("dev")


@pytest.fixture(scope="module")
def examples(tmp_path_factory):
    """Both examples, built once (copy before writing)."""
    from semmap.cli_mapping import init_example
    out = {}
    for name in ("office", "home"):
        path = tmp_path_factory.mktemp(name) / "world"
        init_example(path, name)
        out[name] = path
    return out


@pytest.fixture(scope="module")
def sessions(examples, tmp_path_factory):
    """One robot session per example, on a copy, for the questions (which must change nothing)."""
    from semmap.robot import RobotSession
    out, kbs = {}, []
    for name, path in examples.items():
        copy = tmp_path_factory.mktemp(f"q-{name}") / "world"
        shutil.copytree(path, copy)
        kb = WorldKB.open(copy)
        kbs.append(kb)
        s = RobotSession(kb)
        s.start()
        out[name] = s
    yield out
    for kb in kbs:
        kb.close()


def _world_files(path: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir()) if p.is_file() and p.name != ".lock"}


@pytest.mark.parametrize("item", [it for it in DEV if "fact" not in it and not it["kind"].startswith("statement")],
                         ids=lambda it: f"{it['world']}-{it['text']}")
def test_dev_question_is_answered_right_from_the_kb(item, sessions):
    s = sessions[item["world"]]
    route = bench._route_length(s, item["route"]) if "route" in item else None
    turn = s.handle(item["text"])
    s.dialogue.pending = None
    assert bench.judge(item, turn.reply, turn.question, s.kb, route), turn.reply
    assert "\n" not in turn.reply


@pytest.mark.parametrize("item", [it for it in DEV if "fact" in it or it["kind"].startswith("statement")],
                         ids=lambda it: f"{it['world']}-{it['text']}")
def test_dev_statement_updates_the_world_or_asks(item, examples, tmp_path):
    from semmap.robot import RobotSession
    path = tmp_path / "world"
    shutil.copytree(examples[item["world"]], path)
    with WorldKB.open(path) as kb:
        s = RobotSession(kb)
        s.start()
        before = _world_files(path)
        turn = s.handle(item["text"])
        assert bench.judge(item, turn.reply, turn.question, kb), turn.reply
        if item.get("ask"):
            assert _world_files(path) == before  # asking back changes nothing
    if "fact" in item:
        with WorldKB.open(path, readonly=True) as kb:  # journaled: it is there after reopening
            assert kb.ask(kb.parse_term(item["fact"]))


def test_questions_leave_the_world_folder_byte_identical(examples, tmp_path):
    path = tmp_path / "world"
    shutil.copytree(examples["office"], path)
    before = _world_files(path)
    with WorldKB.open(path) as kb:
        d = Dialogue(kb)
        for it in DEV:
            if it["world"] == "office" and "fact" not in it and not it["kind"].startswith("statement"):
                d.handle(it["text"])
                d.pending = None
    assert _world_files(path) == before


def test_a_stated_fact_keeps_the_old_value_in_the_history(examples, tmp_path):
    path = tmp_path / "world"
    shutil.copytree(examples["home"], path)
    with WorldKB.open(path) as kb:
        turn = Dialogue(kb).handle("the vase is red now")
        assert turn.action == "STATE" and "red" in turn.reply and "blue" in turn.reply
        hist = kb.query(term("object_history", "vase1", Var("Old"), Var("T")))
        assert [h["Old"].args for h in hist] == [("color", "blue")]
        assert kb.query_one(term("property_source", "vase1", "color", Var("V"), Var("S"))) == {"V": "red", "S": "own"}
    assert "vase1" in (path / "journal.pl").read_text(encoding="utf-8")


def test_a_question_is_never_acknowledged_as_a_statement(sessions):
    s = sessions["office"]
    for text in ("is the window open?", "what colour is the sofa?", "is the coffee machine on"):
        reply = s.handle(text).reply
        assert "noted" not in reply.lower() and "thanks" not in reply.lower()


def test_an_ambiguous_name_asks_which_and_the_answer_is_used(sessions):
    s = sessions["home"]
    turn = s.handle("is the window open?")
    assert turn.question and turn.reply.startswith("Which window")
    turn = s.handle("the one in the kitchen")
    assert turn.reply == "No, the window in the kitchen is closed.", turn.reply


def test_a_domain_default_is_said_as_such(sessions):
    reply = sessions["home"].handle("what colour is the fridge?").reply
    assert "white" in reply and "domain's default" in reply and "not seen" in reply


def test_the_domain_hint_is_typical_not_a_world_fact(sessions):
    reply = sessions["office"].handle("is there a printer?").reply
    assert reply.startswith("No") and "usually" in reply and "typical" in reply


def test_counting_goes_through_isa(sessions):
    s = sessions["office"]
    assert "10" in s.handle("how many pieces of furniture are there?").reply or \
        "ten" in s.handle("how many pieces of furniture are there?").reply


def test_a_compound_subject_is_answered_for_each_of_its_parts(sessions):
    s = sessions["home"]
    assert s.handle("where are the fridge and the sofa?").reply == \
        "The fridge and the sofa are in the kitchen and the living room."
    reply = s.handle("what colour are the vase and the cushion?").reply
    assert "blue" in reply and "yellow" in reply


def test_an_attribute_named_as_a_noun_is_asked_not_offered(sessions):
    # "the colour" asks for the value: never a yes/no answer
    s = sessions["office"]
    for text in ("what is the colour of the sofa?", "what's the sofa's colour?", "tell me the colour of the sofa"):
        assert s.handle(text).reply == "The sofa is red.", text


def test_a_plural_statement_changes_each_thing_and_keeps_each_history(examples, tmp_path):
    path = tmp_path / "world"
    shutil.copytree(examples["home"], path)
    with WorldKB.open(path) as kb:
        turn = Dialogue(kb).handle("the armchairs are blue now")
        assert not turn.question and turn.reply == "Thanks, noted: both armchairs are blue now."
        for s in ("armchair1", "armchair2"):
            assert kb.ask(term("property", s, "color", "blue"))
            assert kb.query_one(term("object_history", s, Var("Old"), Var("T")))["Old"].args == ("color", "green")


def test_everyday_words_and_possessives_ground_to_the_labels(sessions):
    assert sessions["home"].handle("is the telly on?").reply == "No, the television is off."
    assert sessions["home"].handle("where is the couch?").reply == "The sofa is in the living room."
    reply = sessions["office"].handle("what is inside the professor's office?").reply
    assert "desk" in reply and "bookshelf" in reply


def test_what_the_map_does_not_keep_is_said_not_guessed(sessions):
    s = sessions["home"]
    assert s.handle("how heavy is the fridge?").reply.startswith("I don't know how heavy the fridge is")
    assert s.handle("how much does the fridge weigh?").reply.startswith("I don't know how much the fridge weighs")
    reply = s.handle("who is in the kitchen?").reply
    assert reply.startswith("I don't know who") and "people" in reply


def test_politeness_and_time_words_are_not_part_of_a_name(sessions):
    s = sessions["office"]
    for text in ("where is the sofa pls", "where's the sofa at?", "so where's the sofa then?",
                 "where is the sofa right now, please?", "is there a sofa anywhere?"):
        turn = s.handle(text)
        assert not turn.question and "corridor" in turn.reply, (text, turn.reply)


def test_a_statement_in_a_read_only_world_changes_nothing(examples):
    before = _world_files(examples["office"])
    with WorldKB.open(examples["office"], readonly=True) as kb:
        reply = Dialogue(kb).handle("the sofa is blue").reply
    assert "read-only" in reply
    assert _world_files(examples["office"]) == before


def test_nothing_parsed_gets_no_diagnostic_and_the_closest_thing(sessions):
    s = sessions["office"]
    reply = s.handle("blorp the phd room zzz").reply
    assert reply.startswith("I did not understand") and "phd room" in reply
    assert "character" not in reply and "^" not in reply and "grammar" not in reply


def test_debug_mode_adds_the_diagnostic(examples, monkeypatch):
    monkeypatch.setenv("SEMMAP_DEBUG", "1")
    with WorldKB.open(examples["office"], readonly=True) as kb:
        reply = Dialogue(kb).handle("blorp zzz").reply
    assert reply.startswith("I did not understand") and "[debug: cannot understand" in reply


def test_an_injected_name_is_only_a_strange_name(sessions):
    turn = sessions["office"].handle("where is the x), halt, (true")
    assert turn.reply and "\n" not in turn.reply
    sessions["office"].dialogue.pending = None


def test_parse_json_shows_the_goal(capsys):
    from semmap.cli import main
    assert main(["parse", "how many desks are there in the phd room?", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    frame = out["frames"][0]
    assert frame["frame"] == "QUANTITY" and frame["question"] is True
    assert frame["goal"] == "aggregate_all(count,','(object(X,_P,_Q),','(isa(X,'Desk'),located_in(X,phdRoom))),N)"


def test_run_json_turn_shows_the_goal_run(examples, tmp_path, capsys):
    from semmap.cli import main
    path = tmp_path / "world"
    shutil.copytree(examples["office"], path)
    script = tmp_path / "s.txt"
    script.write_text("where is the sofa?\n", encoding="utf-8")
    assert main(["run", "-w", str(path), str(script), "--json"]) == 0
    turns = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert turns[-1]["grounding"][0]["goal"] == "located_in(sofa1,Area)"
    assert turns[-1]["reply"] == "The sofa is in the corridor."


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(min_size=1, max_size=60))
def test_any_text_is_one_line_or_one_question(sessions, text):
    s = sessions["home"]
    turn = s.dialogue.handle(text)
    s.dialogue.pending = None
    s.dialogue.proposal = None
    assert turn.reply and "\n" not in turn.reply.strip()
    assert "Traceback" not in turn.reply and "at character" not in turn.reply


def test_a_question_while_the_robot_waits_for_yes_keeps_its_question(office):
    from semmap.behaviour import State
    from semmap.robot import RobotSession
    with WorldKB.open(office) as kb:
        s = RobotSession(kb)
        s.start()
        replies = [s.handle(line).reply for line in
                   ["go to the printer", "yes", "[walks to printer1]", "[points at printer1]", "this is the printer"]]
        assert replies[-1] == "Is this the printer?"
        assert s.handle("where is the sofa?").reply == "The sofa is in the corridor."
        assert s.run.in_state(State.CONFIRM)
        assert s.handle("yes").action == "CONFIRM"  # the yes still answers "Is this the printer?"


@pytest.mark.parametrize("text, reply", [
    ("is the kettle in the kitchen?", "Yes, the kettle is in the kitchen."),
    ("is the sofa in the kitchen?", "No, the sofa is not in the kitchen: it is in the living room."),
    # the last word is a place's, not a state ("room"): read as where the sofa is
    ("is the sofa in the living room?", "Yes, the sofa is in the living room."),
    ("are the stools in the kitchen?", "Yes, both stools are in the kitchen."),
    ("are the stools in the living room?", "No, none of the stools is in the living room."),
    ("is the tv in the living room on", "No, the television is off."),  # a state word stays a state
])
def test_a_yes_no_where_question_is_answered_from_located_in(sessions, text, reply):
    assert sessions["home"].handle(text).reply == reply


def test_are_you_in_a_room_answers_from_the_robot_pose(sessions):
    s = sessions["home"]
    here = s.handle("where are you?").reply  # "I am in the living room, at (...)."
    room = here.split(" in ", 1)[1].split(",")[0]
    other = "the kitchen" if room != "the kitchen" else "the living room"
    assert s.handle(f"are you in {room}?").reply == f"Yes, I am in {room}."
    assert s.handle(f"are you in {other}?").reply == f"No, {here[:1].lower()}{here[1:]}"


@pytest.mark.parametrize("text, start", [
    ("is the corridor connected to the lab?", "Yes, the corridor connects to the lab through "),
    ("are the lab and the corridor connected?", "Yes, the lab connects to the corridor through "),
    ("is the lab next to the bathroom?", "No, no door or opening joins the lab and the bathroom; the bathroom connects to"),
    ("is the lab adjacent to the meeting room", "No, no door or opening joins the lab and the meeting room"),
])
def test_whether_two_rooms_connect_is_answered_from_their_doors(sessions, text, start):
    assert sessions["office"].handle(text).reply.startswith(start)


@pytest.mark.parametrize("text", ["how long does it take to get to the lab?",
                                  "how much time would it take you to drive to the lab",
                                  "how long will it take to reach the lab"])
def test_how_long_it_takes_is_the_route_length_at_the_robot_speed(sessions, text):
    s = sessions["office"]
    far = s.handle("how far is the lab?").reply  # "The lab is N m from me along the route I would take."
    metres = float(far.split(" is ")[1].split(" m ")[0])
    reply = s.handle(text).reply
    seconds = round(metres / 0.5)
    assert reply.startswith("About ") and f"{metres:.1f} m from me" in reply and "at my 0.5 m/s" in reply
    assert (f"{seconds} second" in reply) if seconds < 60 else ("minute" in reply)


def test_find_the_plural_lists_every_one_and_people_are_not_in_the_map(sessions):
    s = sessions["home"]
    assert s.handle("search for the stools").reply.startswith("The stools are in the kitchen: at (")
    assert s.handle("is anyone in the kitchen?").reply == "I cannot tell: I keep things and places in the map, not people."
    assert s.handle("where did i leave my unicorns").reply.endswith("where are they?")


def test_a_quantity_the_map_does_not_keep_is_said_so_also_of_a_place(sessions):
    reply = sessions["home"].handle("what's the temperature in the kitchen?").reply
    assert reply == "I don't know the temperature in the kitchen: the map keeps sizes, colours, materials and states, not that."


def test_rooms_joined_by_an_opening_with_no_door_tag_are_neighbours(tmp_path):
    """A world built without door tags (a SLAM map as people tag it): adjacency from the
    topological graph, as the route planner sees it."""
    from kb.store import WorldKB
    from semmap.dialogue import Dialogue as D
    kb = WorldKB.open(tmp_path / "w", create=True)
    for f in [("area", "hall"), ("label", "hall", "hall"), ("area", "lab"), ("label", "lab", "lab"),
              ("area", "yard"), ("label", "yard", "yard"),
              ("topo_node", "hall_node", "dynamic", term("pose", 1.0, 1.0, 0.0), "hall"),
              ("topo_node", "lab_node", "dynamic", term("pose", 5.0, 1.0, 0.0), "lab"),
              ("topo_node", "yard_node", "dynamic", term("pose", 9.0, 1.0, 0.0), "yard"),
              ("topo_edge", "hall_node", "lab_node", "navigate"), ("topo_edge", "lab_node", "hall_node", "navigate"),
              ("topo_edge", "lab_node", "yard_node", "navigate"), ("topo_edge", "yard_node", "lab_node", "navigate")]:
        kb.assert_(term(*f))
    d = D(kb)
    assert d.handle("is the hall connected to the lab?").reply == \
        "Yes, the hall connects to the lab through an opening (no door tagged between them)."
    assert d.handle("is the hall connected to the yard?").reply.startswith("No, no door or opening joins the hall and the yard")
    assert d.handle("which rooms connect to the lab?").reply == "The lab connects to the hall and the yard."
    kb.close()


def test_tell_me_about_a_room_or_a_thing_says_what_the_map_holds(sessions):
    s = sessions["home"]
    kitchen = s.handle("describe the kitchen").reply
    assert kitchen.startswith("The kitchen is a place of the map of about ") and "connects to the living room" in kitchen
    assert "a fridge" in kitchen and "two stools" in kitchen
    sofa = s.handle("what do you know about the sofa?").reply
    assert sofa.startswith("The sofa (a sofa, a kind of seat) is in the living room; it is grey and 2.2 m wide")
    assert s.handle("tell me about the chair").reply.startswith("Which chair: ")


def test_which_room_has_the_most_counts_per_room(sessions):
    s = sessions["home"]
    assert s.handle("which room has the most chairs?").reply == "The living room has the most: four chairs."
    assert s.handle("which room has the most fridges").reply == "The kitchen has the most: one fridge."
    assert s.handle("which room has the most unicorns").reply.startswith("I don't know what unicorns are")


def test_tell_me_more_about_it_describes_the_last_thing_talked_about(examples, tmp_path):
    from semmap.robot import RobotSession
    world = tmp_path / "w"
    shutil.copytree(examples["home"], world)
    kb = WorldKB.open(world)
    s = RobotSession(kb)
    s.start()
    s.handle("where is the sofa?")
    reply = s.handle("tell me more about it").reply
    kb.close()
    assert reply.startswith("The sofa (a sofa, a kind of seat) is in the living room")


def test_the_doors_of_a_room_are_those_on_its_walls(sessions):
    s = sessions["office"]
    assert s.handle("how many doors does the lab have").reply == "There is one door in the lab."
    assert s.handle("is there a door between the lab and the corridor?").reply.startswith(
        "Yes, the lab connects to the corridor through the door between the corridor and the lab")


@pytest.mark.parametrize("text", ["which room is this?", "what room are we in?", "what's the name of this room",
                                  "where are we?"])
def test_this_room_is_the_robots_room(sessions, text):
    s = sessions["office"]
    where = s.handle("where are you?").reply  # "I am in the corridor, at (x, y)."
    room = where.split(" in ", 1)[1].split(",")[0]
    assert s.handle(text).reply.startswith(f"This is {room} (I am at (")


def test_what_can_you_see_is_what_is_near_the_robot_in_its_room(sessions):
    s = sessions["home"]
    here = s.handle("where are you?").reply.split(" in ", 1)[1].split(",")[0]
    reply = s.handle("what can you see?").reply
    assert reply.startswith(f"Around me in {here}, within 4.5 m: ") or reply.startswith(f"I see nothing I know in {here}")
    assert s.handle("look around").reply == reply


def test_a_condition_said_last_is_no_part_of_the_goal(sessions):
    from grammars.parser import parse as _parse
    (f,) = _parse("could you maybe go to the meeting room if you have time")
    assert (f.name.value, f.get("GOAL")) == ("MOTION", "to the meeting room")
