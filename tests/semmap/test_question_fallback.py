"""The question fallback: wording no question rule covers, read from cues and the world's names."""

from __future__ import annotations

import shutil
import pytest

from grammars.frames import FrameName, ParseError
from grammars.parser import default_parser, parse
from kb.store import WorldKB
from semmap.dialogue import Dialogue
from semmap.question_fallback import guess, reads_as_question, understood


@pytest.fixture(scope="module")
def worlds(tmp_path_factory):
    """Both examples, open for the module (the questions asked here never write)."""
    from semmap.cli_mapping import init_example
    paths = {name: tmp_path_factory.mktemp(name) / "world" for name in ("office", "home")}
    for name, path in paths.items():
        init_example(path, name)
    kbs = {name: WorldKB.open(path) for name, path in paths.items()}
    yield kbs
    for kb in kbs.values():
        kb.close()


def _unparsed(text: str) -> str:
    """``text``, checked to be one no grammar set accepts, or only as an answer with nothing asked
    (else the test would not test the fallback)."""
    try:
        frames = parse(text)
    except ParseError:
        return text
    assert all(f.name is FrameName.CONFIRMATION for f in frames), frames
    return text


@pytest.mark.parametrize("text, yes", [
    ("kettle location please?", True), ("how many chairs", True), ("is the tv on", True),
    ("does the lab have a sink", True), ("which room has the sink", True), ("the sofa whereabouts", True),
    ("the kettle is in the kitchen", False), ("go to the kitchen", False), ("the heater is on", False), ("", False),
])
def test_a_text_reads_as_a_question_by_wh_word_auxiliary_or_question_mark(text, yes):
    assert reads_as_question(text) is yes


@pytest.mark.parametrize("world, text, frame, elements", [
    ("home", "chairs, how many in total?", FrameName.QUANTITY, {"INDIVIDUALS": "chairs"}),
    ("office", "desks in the phd room: how many?", FrameName.QUANTITY,
     {"INDIVIDUALS": "desks", "LOCATION": "phd room"}),
    ("office", "count of the desks overall?", FrameName.QUANTITY, {"INDIVIDUALS": "desks"}),
    ("office", "lab to bathroom, how far?", FrameName.DISTANCE, {"GOAL": "bathroom", "SOURCE": "from lab"}),
    ("office", "how far, lab?", FrameName.DISTANCE, {"GOAL": "lab"}),
    ("office", "meeting table colour?", FrameName.COLOR, {"ENTITY": "meeting table"}),
    ("office", "coffee machine made from what", FrameName.SUBSTANCE, {"ENTITY": "coffee machine"}),
    ("office", "whiteboard how big", FrameName.DIMENSION, {"OBJECT": "whiteboard"}),
    ("home", "rooms adjacent the kitchen?", FrameName.ADJACENCY, {"GROUND": "kitchen"}),
    ("office", "best route for reaching the bathroom?", FrameName.MOTION, {"GOAL": "bathroom"}),
    ("home", "microwave - got one somewhere?", FrameName.EXISTENCE, {"ENTITY": "microwave"}),
    ("office", "corridor window currently open, yes or no?", FrameName.STATE_OF_ENTITY,
     {"ENTITY": "corridor window", "STATE": "open"}),
    ("home", "the telly, switched off?", FrameName.STATE_OF_ENTITY, {"ENTITY": "telly", "STATE": "off"}),
    ("home", "armchairs, green ones?", FrameName.COLOR, {"ENTITY": "armchairs", "COLOR": "green"}),
    ("office", "sofa whereabouts?", FrameName.LOCATING, {"SOUGHT_ENTITY": "sofa"}),
    ("home", "remote??", FrameName.LOCATING, {"SOUGHT_ENTITY": "remote"}),
    ("home", "inside the kitchen, what?", FrameName.BEING_LOCATED, {"LOCATION": "kitchen"}),
])
def test_the_first_cue_names_the_frame_and_the_longest_name_its_entity(worlds, world, text, frame, elements):
    g = guess(worlds[world], _unparsed(text))
    assert g is not None and g.frame.name is frame and g.frame.question
    assert {k: g.frame.get(k) for k in elements} == elements


def test_the_reply_says_what_was_understood_then_the_kbs_answer(worlds):
    d = Dialogue(worlds["home"])
    turn = d.handle(_unparsed("kettle location please?"))
    assert turn.reply == "If you are asking where the kettle is: the kettle is in the kitchen."
    assert turn.action == "ANSWER"


def test_a_yes_no_answer_keeps_its_yes_or_no_first(worlds):
    d = Dialogue(worlds["office"])
    reply = d.handle(_unparsed("corridor window currently open, yes or no?")).reply
    assert reply == "No, if you are asking whether the corridor window is open: the corridor window is closed."


def test_understood_keeps_a_leading_i_and_names_in_capitals():
    assert understood("where the lab is", "I don't know.") == "If you are asking where the lab is: I don't know."
    assert understood("how big the tv is", "TV stand: 1 m.") == "If you are asking how big the tv is: TV stand: 1 m."


def test_an_ambiguous_name_is_asked_back_and_the_answer_completes_the_question(worlds):
    d = Dialogue(worlds["home"])
    turn = d.handle(_unparsed("window whereabouts?"))
    assert turn.question and turn.reply.startswith("If you are asking where the window is: ")
    follow = d.handle("the one in the kitchen")
    assert "kitchen" in follow.reply and not follow.question


@pytest.mark.parametrize("text", ["could you maybe head to the lab?", "can you get to the lab?", "do reach the lab",
                                  "do go to the lab"])
def test_a_request_to_the_robot_stays_a_command(worlds, text):
    reply = Dialogue(worlds["office"]).handle(text).reply
    assert "If you are asking" not in reply
    assert "lab" in reply


def test_a_request_is_tried_after_the_command_fallback(worlds):
    g = guess(worlds["office"], "could you tell me sofa whereabouts")
    assert g is not None and not g.first
    assert default_parser().propose("could you maybe head to the lab?")  # the proposal answers it first


@pytest.mark.parametrize("text", ["the sofa is in the corridor", "I like the sofa very much", "sofa corridor lab"])
def test_a_statement_never_gets_a_guess(worlds, text):
    assert guess(worlds["office"], text) is None


@pytest.mark.parametrize("text", ["blorp fizz?", "what about the weather, my friend?", "how many?", "where?"])
def test_no_cue_or_no_name_keeps_i_did_not_understand(worlds, text):
    assert guess(worlds["office"], _unparsed(text)) is None
    assert Dialogue(worlds["office"]).handle(text).reply.startswith("I did not understand")


def test_a_bare_name_with_other_words_is_no_question(worlds):
    assert guess(worlds["office"], _unparsed("sofa banana?")) is None


def test_a_guessed_question_leaves_the_world_folder_byte_identical(worlds, tmp_path):
    path = tmp_path / "world"
    shutil.copytree(worlds["office"].path, path, ignore=shutil.ignore_patterns(".lock", ".*lock*"))

    def files() -> dict[str, bytes]:
        return {p.name: p.read_bytes() for p in sorted(path.iterdir()) if p.is_file() and "lock" not in p.name}

    before = files()
    with WorldKB.open(path) as kb:
        d = Dialogue(kb)
        for text in ("sofa whereabouts?", "count of the desks overall?", "corridor window currently open, yes or no?",
                     "coffee machine made from what", "lab to bathroom, how far?"):
            assert d.handle(_unparsed(text)).reply.startswith(("If you are asking", "Yes, if", "No, if"))
    assert files() == before


@pytest.mark.parametrize("text", ["where is the sofa'), halt. %?", "sofa\x00whereabouts?", "where " * 40 + "sofa?",
                                  "¿dónde está el sofá?", "kettle" * 200 + "?"])
def test_hostile_or_odd_text_gets_one_line_and_no_traceback(worlds, text):
    turn = Dialogue(worlds["office"]).handle(text)
    assert turn.reply and "\n" not in turn.reply and "Traceback" not in turn.reply


def test_a_name_never_starts_with_a_preposition(worlds):
    g = guess(worlds["office"], "anything new with the sofa, whereabouts?")
    assert g is not None and g.frame.get("SOUGHT_ENTITY") == "sofa"
