"""The plain-language handler: a line -> frames -> grounding -> the robot's reply.

``Dialogue(kb).handle(line) -> Turn``.  When the robot asks a question
(unknown, ambiguous or misspelt referent), the dialogue remembers it, and the
next line is read as the answer (the confirmation grammar first): "yes" takes
the offered candidate, "the one in the lab" or "no, it is in the lab" picks
by area, the name of a candidate picks it, "no" drops the command.

A phrasing no grammar accepts may still get a *proposal* from the fallback
(:mod:`grammars.fallback`): the robot says what it understood ("Do you want
me to go to the kitchen?") and acts only on "yes"; "no" drops it, anything
else is taken as a new command.  A proposal the robot could not carry out
anyway (bring, open, ...) is answered at once with the reason.

Carrying out an action goes through an :class:`Executor`; the default
:class:`ReportingExecutor` only reports ("Going to the phd room at (3.20,
4.10).").  A simulated or real robot supplies its own.

Questions about the map ("where is the printer?", "how many desks are there?") are
answered from the KB by :mod:`semmap.questions`, and a fact stated about a known thing
("the heater is on") is noted there, in one journaled transaction: that is the only
change this module makes to the KB.  A question never changes it, and a malformed or
hostile line gets a reply (never the parser's diagnostic, unless ``debug``) and leaves
the world as it was.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

from grammars.fallback import describe
from grammars.frames import ROBOT_FRAMES, Frame, FrameName, ParseError
from grammars.parser import Context, Parser, default_parser
from kb.errors import SemmapError
from kb.grounding import (Action, Grounding, Referent, ground, ground_phrase, leads_the_speaker, normalise_phrase,
                          says_nothing, singular)
from kb.terms import Compound
from semmap.mentions import Mentions
from semmap.question_fallback import Guess, guess, understood
from semmap.questions import about_the_map, answer, describe_request, most_in_a_room, what_i_see
from semmap.questions import describe as describe_thing

__all__ = ["Executor", "ReportingExecutor", "Turn", "Dialogue"]


class Executor(Protocol):
    """What carries out a grounded command; each method returns the reply text."""

    def go_to(self, target: str, pose: Compound | None) -> str: ...
    def follow(self) -> str: ...
    def turn(self, direction: str) -> str: ...
    def home(self) -> str: ...
    def stop(self) -> str: ...
    def resume(self) -> str: ...


def _xy(pose: Compound | None) -> str:
    if isinstance(pose, Compound) and pose.arity >= 2:
        return f" at ({float(pose.args[0]):.2f}, {float(pose.args[1]):.2f})"
    return ""


class ReportingExecutor:
    """An executor that moves nothing: it says what it would do."""

    def go_to(self, target: str, pose: Compound | None) -> str:
        return f"Going to {target}{_xy(pose)}."

    def follow(self) -> str:
        return "Following you."

    def turn(self, direction: str) -> str:
        return f"Turning {direction}." if direction else "Turning."

    def home(self) -> str:
        return "Going home."

    def stop(self) -> str:
        return "Stopping."

    def resume(self) -> str:
        return "Resuming."


@dataclass(frozen=True)
class Turn:
    """One exchange: what the user said and what the robot did and answered."""

    utterance: str
    frames: tuple[Frame, ...] = ()
    grounding: tuple[Grounding, ...] = ()
    action: str = ""
    reply: str = ""
    question: bool = False

    def to_json(self) -> dict[str, Any]:
        return {
            "utterance": self.utterance,
            "frames": [f.to_json() for f in self.frames],
            "grounding": [g.to_json() for g in self.grounding],
            "action": self.action,
            "reply": self.reply,
        }

    def to_json_text(self) -> str:
        return json.dumps(self.to_json(), ensure_ascii=False)


@dataclass
class _Pending:
    grounding: Grounding
    rest: list[Frame] = field(default_factory=list)


_UNSUPPORTED = {
    FrameName.BRINGING: "bring things", FrameName.TAKING: "pick things up",
    FrameName.PLACING: "put things down", FrameName.CLOSURE: "open or close things",
    FrameName.CHANGE_OPERATIONAL_STATE: "switch devices on or off", FrameName.GIVING: "hand things over",
    FrameName.RELEASING: "hold or release things", FrameName.ATTACHING: "plug things in",
    FrameName.PERCEPTION_ACTIVE: "look at things on request",
    FrameName.MANIPULATION: "handle things",
}


CAN_DO = ("I can go to a place ('go to the kitchen'), take you there ('take me to the kitchen'), follow you "
          "('follow me') and learn a new thing you point at, find or check things, and answer questions such as "
          "'where is the printer?', 'is the kettle in the kitchen?' or 'how many chairs are there?'.")
_SOCIAL = [
    (re.compile(r"(?:hello|hi|hey|hiya|howdy|good (?:morning|afternoon|evening)|greetings)(?: there)?"), "Hello! Tell me where to go or ask me about the map ('help': what I can do)."),
    (re.compile(r"(?:thanks?(?: you)?(?: (?:very|so) much)?|thank u|thx|cheers|great|perfect|well done|good job|"
                r"nice(?: one)?)"), "You're welcome."),
    (re.compile(r"(?:help|help me|(?:what|which things) (?:can|do) you do|what are you able to do|what can i (?:say|ask)|"
                r"how do (?:you|i) (?:use you|work)|what do you understand)"), "{can}"),
    (re.compile(r"(?:bye|goodbye|good bye|see you(?: later)?|good night)"), "Goodbye!"),
]


_WHEELED = ": I am a wheeled base with no arm. I can go somewhere, follow you, turn, find or check things."


def cannot(what: str) -> str:
    """"I cannot bring things: I am a wheeled base with no arm. ..." (joined by :func:`_joined_cannots`)."""
    return f"I cannot {what}{_WHEELED}"


def _joined_cannots(said: list[str]) -> list[str]:
    """Successive "I cannot ..." replies said once: "I cannot pick things up or bring things: ..."."""
    out: list[str] = []
    for s in said:
        if s.startswith("I cannot ") and s.endswith(_WHEELED) and out and out[-1].startswith("I cannot ") \
                and out[-1].endswith(_WHEELED):
            first = out[-1][len("I cannot "):-len(_WHEELED)]
            out[-1] = cannot(f"{first} or {s[len('I cannot '):-len(_WHEELED)]}".replace(" or ", ", ", first.count(" or ")))
        else:
            out.append(s)
    return out


_THIS_ROOM = re.compile(r"(?:(?:which|what)\s+(?:room|place|area)\s+is\s+this|what(?:'s|\s+is)\s+this\s+(?:room|place|area)|"
                        r"what(?:'s|\s+is)\s+the\s+name\s+of\s+this\s+(?:room|place|area)|where\s+are\s+we(?:\s+now)?|"
                        r"(?:which|what)\s+(?:room|place|area)\s+are\s+we\s+in(?:\s+now)?|what\s+room\s+am\s+i\s+in)")
_STATUS = re.compile(r"(?:what are you doing|what(?:'s| is) going on|are you busy|what are you up to|status)")


_WISH = re.compile(r"\s*(?:so\s+|well\s+|ok(?:ay)?\s+|um\s+)?(?:i|we)\s*(?:want|need|have|would\s+like|'d\s+like|must)\s+to\s+"
                   r"(?:go|get|walk|head)\s+(?P<goal>(?:back\s+)?(?:to|into|towards)\s+.+)", re.IGNORECASE)


def as_wish(text: str) -> str | None:
    """"i want to go to the kitchen", "we need to get to the lab": the speaker wants to be taken
    there, read as "take me to the kitchen" (None for any other text)."""
    m = _WISH.fullmatch(text or "")
    return f"take me {m.group('goal')}" if m else None


def _plain(text: str) -> str:
    """``text`` in lower case, its punctuation (but apostrophes) dropped, single spaces."""
    return " ".join(re.sub(r"[^\w' ]+", " ", text.lower()).split())


def social_reply(text: str) -> str | None:
    """The reply to a greeting, a thank-you, a goodbye or a request for help said on its own
    ("hello robot", "thanks!", "what can you do?"), or None for anything else."""
    words = " ".join(w for w in _plain(text).split() if w not in ("robot", "please", "oh", "ok", "okay", "so"))
    for pattern, reply in _SOCIAL:
        if pattern.fullmatch(words):
            return reply.format(can=CAN_DO)
    return None


def with_unknown(turn: Turn, frames: list[Frame]) -> Turn:
    """``turn`` whose reply also says which commands had a verb no frame has ("... and clean the mirror")."""
    unknown = getattr(frames, "unknown", ())
    if not unknown:
        return turn
    return replace(turn, reply=turn.reply + "".join(f" I don't know how to {_to_you(u)}." for u in unknown))


def _to_you(words: str) -> str:
    """The user's words said back to them: "tell me what is there" -> "tell you what is there"."""
    swap = {"me": "you", "my": "your", "mine": "yours", "myself": "yourself", "us": "you", "our": "your"}
    return re.sub(r"\b(me|my|mine|myself|us|our)\b", lambda m: swap[m.group(1).lower()], words, flags=re.IGNORECASE)


class Dialogue:
    """The robot's side of a conversation over one world KB."""

    def __init__(self, kb: Any, executor: Executor | None = None, parser: Parser | None = None):
        self.kb = kb
        self.executor: Executor = executor or ReportingExecutor()
        self.parser = parser or default_parser()
        self.pending: _Pending | None = None
        #: the fallback's frames the robot asked the user to confirm, or None
        self.proposal: list[Frame] | None = None
        #: plans a route for "how far" / "the way to" questions (``routes(source, target)``); the
        #: robot session sets it, a world without a metric map has none
        self.routes = None
        #: say the parser's diagnostic too when nothing parses (``--debug`` or ``SEMMAP_DEBUG=1``)
        self.debug = os.environ.get("SEMMAP_DEBUG") == "1"
        #: what "it", "that", "there" in a question said to :meth:`handle` refer to (the robot
        #: session keeps its own and calls :meth:`act` with the frames resolved)
        self.mentions = Mentions(kb)

    # -- the one entry point
    def handle(self, line: str) -> Turn:
        """Answer one line of the user (never raises for bad input)."""
        text = (line or "").strip()
        if not text:
            return Turn(line or "", action="NONE", reply="Say a command, for instance 'go to the kitchen'.")
        if self.proposal is not None:
            turn = self._confirm(text)
        elif self.pending is not None:
            turn = self._answer(text)
        else:
            turn = self._command(text)
        self.mentions.note(turn)
        return turn

    def act(self, text: str, frames: list[Frame]) -> Turn:
        """Ground and carry out ``frames`` (already parsed, or a confirmed proposal) said as ``text``."""
        return self._run(text, [_confirmed(f) for f in frames])

    def accept_proposal(self) -> list[Frame]:
        """The proposed frames the user has just confirmed (no longer marked proposed); clears the proposal."""
        frames = [_confirmed(f) for f in self.proposal or []]
        self.proposal = None
        return frames

    # -- a new command: the grammars, else the fallback's proposal
    def status_turn(self, text: str, mentions: Mentions | None = None) -> Turn | None:
        """The answer to "what are you doing?" (the executor's ``status()``) or to "tell me about
        the kitchen" (:func:`semmap.questions.describe`; "it" is the last thing ``mentions``, by
        default the dialogue's own, noted), or None for other text."""
        plain = _plain(text)
        if _THIS_ROOM.fullmatch(plain):  # "which room is this?", "where are we?": the robot's own room
            where = answer(self.kb, Frame(FrameName.LOCATING, (("SOUGHT_ENTITY", "you"),), "where", text, question=True))
            room = re.match(r"I am in (the .+?), at (\(.+\))\.$", where.reply)
            reply = f"This is {room.group(1)} (I am at {room.group(2)})." if room else where.reply
            return Turn(text, (), (where.as_grounding(),), "ANSWER", reply)
        seen = what_i_see(self.kb, text)
        if seen is not None:  # "what can you see?"
            return Turn(text, (), (seen.as_grounding(),), "ANSWER", seen.reply)
        most = most_in_a_room(self.kb, text)
        if most is not None:  # "which room has the most chairs?"
            return Turn(text, (), (most.as_grounding(),), "ANSWER", most.reply)
        what = describe_request(text)
        if what is not None:
            what = (mentions or self.mentions).resolve_phrase(what)  # "tell me more about it"
            ans = describe_thing(self.kb, what)  # a clarification it asks is answered by saying it again, narrower
            return Turn(text, (), (ans.as_grounding(),), "ANSWER", ans.reply)
        if not _STATUS.fullmatch(plain):
            return None
        status = getattr(self.executor, "status", None)
        return Turn(text, action="NONE", reply=status() if status else "I am waiting for a command.")

    def _command(self, text: str) -> Turn:
        status = self.status_turn(text)
        if status is not None:
            return status
        try:
            frames = self.parser.parse(as_wish(text) or text, Context.MOTION)
        except ParseError as exc:
            social = social_reply(text)
            if social is not None:
                return Turn(text, action="NONE", reply=social)

            guessed = guess(self.kb, text)  # a question no grammar takes (semmap.question_fallback)
            if guessed is not None and guessed.first:
                return self._guessed_question(text, guessed)
            propose = getattr(self.parser, "propose", None) or default_parser().propose
            frames = propose(text)
            if not frames:
                if guessed is not None:
                    return self._guessed_question(text, guessed)
                reply = self.not_understood(text)
                return Turn(text, action="NOT_UNDERSTOOD", reply=reply + (f" [debug: {exc}]" if self.debug else ""))
        if all(f.name is FrameName.CONFIRMATION for f in frames):
            guessed = guess(self.kb, text)  # an answer with nothing asked: perhaps a question ("in the kitchen, anything?")
            if guessed is not None:
                return self._guessed_question(text, guessed)
        if len(frames) == 1 and frames[0].proposed and frames[0].elements and \
                all(says_nothing(span) for _, span in frames[0].elements):
            return self._run(text, [_confirmed(frames[0])])  # "go to": asks where, nothing to confirm
        if any(f.proposed for f in frames):
            return self._propose(text, frames)
        return self._with_unknown(self._run(text, self.mentions.resolve(frames)), frames)

    def _with_unknown(self, turn: Turn, frames: list[Frame]) -> Turn:
        """:func:`with_unknown`, except that a clause no command grammar took but that is a
        question ("go to the lab and tell me what is there") is answered, after the commands
        (its "there" / "it" is what they were about)."""
        unknown = list(getattr(frames, "unknown", ()))
        answered: list[str] = []
        rest = []
        for u in unknown:
            self.mentions.note(turn)
            place = self.mentions.resolve_phrase("there", "LOCATION")
            said = re.sub(r"\bthere\s*[?.!]*$", f"in {place}", u) if place != "there" else u  # "... what is there"
            try:
                asked = self.parser.parse(said, Context.QUESTION)
            except ParseError:
                asked = []
            if asked and all(f.question for f in asked):
                for f in self.mentions.resolve(asked):
                    answered.append(answer(self.kb, f, routes=self.routes).reply)
            else:
                rest.append(u)
        if answered:
            turn = replace(turn, reply=" ".join([turn.reply, *answered]))
        if not rest:
            return turn
        return replace(turn, reply=turn.reply + "".join(f" I don't know how to {_to_you(u)}." for u in rest))

    def _guessed_question(self, text: str, guessed: Guess) -> Turn:
        """The answer to a question no grammar accepts, read from its cues, saying what was
        understood ("If you are asking where the kettle is: ...")."""
        turn = self._run(text, [guessed.frame])
        return replace(turn, reply=understood(guessed.said, turn.reply))

    def _rescued(self, text: str, frames: list[Frame]) -> Turn | None:
        """A lone question whose name the world does not know, read again from its cues: the
        answer when the cues find a known name the KB answers without asking back, else None."""
        guessed = guess(self.kb, text) if len(frames) == 1 and frames[0].question else None
        if guessed is None or guessed.frame.name is FrameName.LOCATING and guessed.frame.lexical_unit == "bare" \
                or answer(self.kb, guessed.frame, routes=self.routes).asks:
            return None
        return self._guessed_question(text, guessed)

    def not_understood(self, text: str) -> str:
        """"I did not understand", and the closest thing the robot can do: a place or thing the
        text names, or what it can do at all (never the parser's diagnostic)."""
        words = normalise_phrase(text)
        named = self._named_in(words)
        if named:
            return (f"I did not understand. I can take you to {named} or tell you about it: "
                    f"say 'go to {named}' or 'where is {named}?'.")
        return ("I did not understand. I can go to a place ('go to the kitchen'), follow you, find or check "
                "things, and answer questions such as 'where is the printer?' or 'how many chairs are there?'.")

    def _named_in(self, words: str) -> str:
        """The longest label of the world said in ``words`` (as "the ..."), or ""."""
        best = ""
        padded = f" {words} "
        try:
            labels = [getattr(a["P"], "value", a["P"]) for a in self.kb.query(Compound("label", (_var("_S"), _var())))]
        except SemmapError:
            return ""
        for label in labels:
            if isinstance(label, str) and len(label) > len(best) and f" {label.lower()} " in padded:
                best = label.lower()
        return f"the {best}" if best else ""

    def _propose(self, text: str, frames: list[Frame]) -> Turn:
        if not any(f.name in ROBOT_FRAMES for f in frames):
            return self._run(text, [_confirmed(f) for f in frames])  # nothing would be done anyway
        self.proposal = list(frames)
        said = " and then ".join(describe(f) for f in frames
                                 if not (f.name is FrameName.BEING_LOCATED and (f.get("THEME") or "") in _RELATIVE))
        return Turn(text, tuple(frames), (), "PROPOSE", f"I am not sure I understood. Do you want me to {said}?", True)

    def _confirm(self, text: str) -> Turn:
        try:
            frames = self.parser.parse(text, Context.CONFIRMATION)
        except ParseError:
            frames = []
        answer = frames[0] if len(frames) == 1 and frames[0].name is FrameName.CONFIRMATION else None
        bare = answer is not None and set(answer.element_names) == {"ANSWER"}
        if bare and answer.get("ANSWER") == "yes":
            return self._run(text, self.accept_proposal())
        self.proposal = None
        if bare:
            return Turn(text, tuple(frames), (), "CANCEL", "All right, I won't. Please say it in other words.")
        return self._command(text)  # not an answer: a new command

    # -- commands
    def _run(self, text: str, frames: list[Frame], done: tuple = (), replies: tuple = ()) -> Turn:
        groundings = list(done)
        said = list(replies)
        todo = list(frames)
        actions = []
        while todo:
            frame = todo.pop(0)
            if frame.name is FrameName.BEING_LOCATED and not frame.question and \
                    (frame.get("THEME") or "").lower() in {"that", "which", "who"}:
                continue  # a relative clause, already part of the previous element
            if about_the_map(frame):
                # a question answered from the KB, or a fact about a known thing noted
                ans = answer(self.kb, frame, routes=self.routes)
                rescued = self._rescued(text, frames) if ans.asks else None
                if rescued is not None:
                    return rescued  # a name the grammar cut wrong ("the armchairs, roughly"): the cues' reading
                g = ans.as_grounding()
                groundings.append(g)
                if ans.asks:
                    self.pending = _Pending(g, todo)
                    said.append(ans.reply)
                    return Turn(text, tuple(frames), tuple(groundings), g.action.value, " ".join(said), True)
                said.append(ans.reply)
                actions.append(g.action.value)
                continue
            carry_out = getattr(self.executor, "carry_out", None)  # what the executor drives itself
            done = carry_out(frame) if carry_out is not None else None
            if done is not None:
                said.append(done[1])
                actions.append(done[0])
                continue
            try:
                g = ground(self.kb, frame)
            except SemmapError as exc:
                said.append(f"Sorry: {exc}")
                actions.append("ERROR")
                continue
            groundings.append(g)
            if not g.grounded:
                self.pending = _Pending(g, todo)
                said.append(g.question or "")
                return Turn(text, tuple(frames), tuple(groundings), g.action.value, " ".join(said), True)
            said.append(self._execute(g))
            actions.append(g.action.value)
        action = actions[0] if len(set(actions)) == 1 else "+".join(actions) if actions else "NONE"
        return Turn(text, tuple(frames), tuple(groundings), action, " ".join(s for s in _joined_cannots(said) if s))

    def _execute(self, g: Grounding) -> str:
        a = g.action
        ex = self.executor
        if a is Action.GO_TO:
            r = g.referents[0]
            lead = "Come with me. " if leads_the_speaker(g.frame) else ""  # "take me to the lab"
            return lead + ex.go_to(self._the(r), r.pose)
        if a is Action.MOVE:
            if g.frame.get("MANNER") and not g.frame.get("DIRECTION"):
                return f"All right: I will go on {g.frame.get('MANNER')}."  # "do it slowly"
            return f"Moving {g.frame.get('DIRECTION') or 'on'}."
        if a is Action.FOLLOW:
            return ex.follow()
        if a is Action.TURN:
            return ex.turn(g.referents[0].phrase if g.referents else "")
        if a is Action.HOME:
            return ex.home()
        if a is Action.STOP:
            return ex.stop()
        if a is Action.RESUME:
            return ex.resume()
        if a is Action.INSPECT and hasattr(ex, "inspect") and g.referents[0].symbol:
            r = g.referents[0]  # the robot drives there and answers from what it finds (in a sequence too)
            return ex.inspect(r.symbol, r.pose, g.frame.get("DESIRED_STATE"))
        if a is Action.INSPECT:
            r = g.referents[0]
            state = g.frame.get("DESIRED_STATE")
            what = f" whether it {state}" if state else ""
            return ex.go_to(self._the(r), r.pose).rstrip(".") + f" to check{what}."
        if a is Action.LOCATE and len(g.referents) > 1:  # "find the stools"
            where = sorted({self._name(r.area) for r in g.referents if r.area})
            xy = [_xy(r.pose).replace(" at ", "", 1) for r in g.referents if r.pose is not None]
            at = ", ".join(xy[:-1]) + " and " + xy[-1] if len(xy) > 1 else "".join(xy)
            room = f" in {' and '.join(where)}" if where else ""
            return f"The {normalise_phrase(g.referents[0].phrase)} are{room}: at {at}."
        if a is Action.LOCATE:
            r = g.referents[0]
            where = f"in {self._name(r.area)}" if r.area else ""
            return f"{self._the(r)[:1].upper()}{self._the(r)[1:]} is {where}{_xy(r.pose)}.".replace("is  at", "is at")
        if a is Action.CATEGORIZE:
            r = g.referents[0]
            return (f"I understand: this is {normalise_phrase(r.phrase)} (class {r.cls}); "
                    "point at it with `semmap tag` to add it to the map.")
        if a is Action.BEING_LOCATED:
            theme = g.referent("THEME")
            loc = g.referent("LOCATION")
            if theme and theme.symbol and loc and loc.symbol:
                if self.kb.ask(Compound("located_in", (theme.symbol, loc.symbol))):
                    return f"Yes, I know: {self._the(theme)} is in {self._the(loc)}."
                if theme.area:
                    return (f"As far as I know, {self._the(theme)} is in {self._name(theme.area)}: if it was moved, "
                            f"say '{' '.join(theme.phrase.split())} is now {loc.phrase}'.")
            if theme is not None and not theme.symbol:
                # nothing is stored for a thing the map does not hold: say so, never "noted"
                what = normalise_phrase(theme.phrase)
                it, is_ = ("them", "they are") if singular(what) != what else ("it", "it is")
                return (f"I don't know any {what} in my map yet: lead me to {it} ('follow me') "
                        f"and point at {it} with the laser, then tell me what {is_}, and I will add {it}.")
            return f"Thanks, noted: {normalise_phrase(theme.phrase) if theme else 'it'} " \
                   f"{g.frame.lexical_unit or 'is'} {loc.phrase if loc else 'there'}."
        if a is Action.CONFIRM:
            return "There is nothing to confirm."
        return cannot(_UNSUPPORTED.get(g.frame.name, "do that"))

    def _name(self, symbol: str | None) -> str:
        if not symbol:
            return ""
        a = self.kb.query_one(Compound("label", (symbol, _var())))
        if a:
            value = getattr(a["P"], "value", a["P"])
            if isinstance(value, str):
                return f"the {value}"
        from kb.grounding import symbol_phrase
        return f"the {symbol_phrase(symbol)}"

    def _the(self, r: Referent) -> str:
        return self._name(r.symbol) if r.symbol else normalise_phrase(r.phrase)

    # -- answers to a question
    def is_new_command(self, text: str) -> bool:
        """Whether ``text``, said while a question is pending, is no answer to it but a new
        command ("check the fridge" after "Which window: ...?"): the caller drops the question
        and handles the command as any other (the robot session carries it out itself)."""
        if self.pending is None:
            return False
        try:
            frames = self.parser.parse(text, Context.CONFIRMATION)
        except ParseError:
            return False
        answer = frames[0] if frames and frames[0].name is FrameName.CONFIRMATION else None
        return answer is None and bool(frames) and self._choose(self.pending.grounding, text, None) is None

    def _answer(self, text: str) -> Turn:
        pending = self.pending
        assert pending is not None
        g = pending.grounding
        self.pending = None
        try:
            frames = self.parser.parse(text, Context.CONFIRMATION)
        except ParseError:
            frames = []
        answer = frames[0] if frames and frames[0].name is FrameName.CONFIRMATION else None
        chosen = self._choose(g, text, answer)
        if chosen is not None:
            element = g.element or "GOAL"
            fixed = Frame(g.frame.name, tuple((n, s) if n != element else (n, self._phrase_of(chosen))
                                              for n, s in g.frame.elements), g.frame.lexical_unit, g.frame.text,
                          question=g.frame.question)
            return self._run(text, [fixed, *pending.rest], (), ())
        if answer is not None and answer.get("ANSWER") == "no" and not answer.get("LOCATION") \
                and not answer.get("THEME"):
            return Turn(text, tuple(frames), (), "CANCEL", "All right, I won't.")
        if answer is None and frames:
            # not an answer but a new command: drop the question, do the command
            return self._run(text, frames)
        if answer is None:
            return self._command(text)
        self.pending = pending  # still unanswered: ask again
        return Turn(text, tuple(frames), (g,), "ASK", f"Sorry, I still don't know. {g.question}", True)

    def _phrase_of(self, symbol: str) -> str:
        """A phrase naming ``symbol`` alone: a label no other symbol has, else the symbol itself."""
        for a in self.kb.query(Compound("label", (symbol, _var()))):
            value = getattr(a["P"], "value", a["P"])
            if isinstance(value, str) and ground_phrase(self.kb, value).symbols == [symbol]:
                return value
        return symbol

    def _choose(self, g: Grounding, text: str, answer: Frame | None) -> str | None:
        cands = list(g.candidates)
        if answer is not None and answer.get("ANSWER") == "yes" and len(cands) == 1 \
                and not answer.get("LOCATION") and not answer.get("THEME"):
            return cands[0]
        nth = _ordinal(text)
        if nth is not None and cands and nth < len(cands):
            return cands[nth]  # "the second one", "the last one": in the order the question listed them
        where = answer.get("LOCATION") if answer is not None else None
        named = answer.get("THEME") if answer is not None else None
        if where is None and answer is None:
            m = _THE_ONE_IN.match(text.strip())
            where = m.group(1) if m else None  # "the one in the lab", "the one between the corridor and the lab"
        if where:
            between = re.match(r"\s*between\s+(.+?)\s+and\s+(.+)$", where, re.IGNORECASE)
            areas = [a for part in between.groups() for a in ground_phrase(self.kb, part).symbols] if between \
                else ground_phrase(self.kb, where).symbols
            inside = [c for c in cands if any(self.kb.ask(Compound("located_in", (c, a))) or
                                              self.kb.ask(Compound("door_between", (c, a, _var("_B")))) or
                                              self.kb.ask(Compound("door_between", (c, _var("_A"), a))) for a in areas)]
            if len(inside) > 1 and len(areas) > 1:
                # "between the corridor and the lab": the door of both
                both = [c for c in inside if all(self.kb.ask(Compound("door_between", (c, a, _var("_B")))) or
                                                 self.kb.ask(Compound("door_between", (c, _var("_A"), a)))
                                                 for a in areas)]
                inside = both or inside
            if len(inside) == 1:
                return inside[0]
            if not cands and len(areas) == 1:
                return areas[0]  # "it is in the lab": go to the lab
        phrase = named or (text if answer is None else None)
        if phrase:
            found = ground_phrase(self.kb, phrase).symbols
            if cands:
                found = [s for s in found if s in cands]
            if len(found) == 1:
                return found[0]
        return None


_RELATIVE = {"that", "which", "who"}
_ORDINALS = {"first": 0, "1st": 0, "second": 1, "2nd": 1, "third": 2, "3rd": 2, "fourth": 3, "4th": 3,
             "fifth": 4, "5th": 4, "sixth": 5, "6th": 5, "last": -1}
_THE_ONE_IN = re.compile(r"^(?:the\s+)?(?:one|door|window)?\s*((?:in|inside|at|near|between|by|of)\s+.+?)[.!?]*$",
                         re.IGNORECASE)


def _ordinal(text: str) -> int | None:
    """0 for "the first one", 1 for "the second", -1 for "the last one"; None for anything else."""
    words = re.sub(r"[^\w ]+", " ", text.lower()).split()
    words = [w for w in words if w not in ("the", "one", "please", "i", "mean", "no")]
    return _ORDINALS.get(words[0]) if len(words) == 1 else None


def _confirmed(frame: Frame) -> Frame:
    return Frame(frame.name, frame.elements, frame.lexical_unit, frame.text) if frame.proposed else frame


def _var(name: str = "P"):
    from kb.terms import Var
    return Var(name)
