"""The fallback: a frame proposed for a phrasing the grammars do not accept.

When no grammar set accepts an utterance, :func:`propose` guesses its frames
from the words alone, and marks each one ``proposed``: the robot says what it
understood ("Do you want me to go to the kitchen?") and acts only on "yes".

How it guesses (no model, no corpus: the verb lexicon below and the
preposition-led spans):

1. The utterance is cut into clauses at punctuation, "then", "after that",
   and "and" before a known verb.
2. A clause that a grammar set accepts on its own gives the grammar's frames
   (so "um, go to the kitchen and, like, grab the cup" keeps the grammar's
   reading of both halves).
3. Otherwise the clause's first known verb names the frame (:data:`VERBS`;
   "turn" / "switch" followed by on/off is CHANGE_OPERATIONAL_STATE, "take" with a
   goal is BRINGING, "look for" is LOCATING, "look at" PERCEPTION_ACTIVE), the words
   after it are cut into phrases, each starting at a preposition or a
   direction or manner word, and each phrase becomes the element its
   preposition stands for in that frame ("to" -> GOAL, "through" -> PATH,
   "from" -> SOURCE, "for" -> SOUGHT_ENTITY, ...), the phrase before the first
   preposition being the frame's object (THEME, SOUGHT_ENTITY, GROUND, COTHEME, ...).
4. A clause with no verb but "X is/are <preposition> Y" is a BEING_LOCATED.

A clause whose frame lacks the element it needs (a MOTION with nowhere to go,
a LOCATING with nothing sought) proposes nothing; so does text with anything
but words, spaces and ordinary punctuation.  Spans are the user's own text.

Examples:
    >>> from grammars.parser import default_parser
    >>> [f.to_json() for f in propose("could you possibly wander over into the kitchen", default_parser())]
    [{'frame': 'MOTION', 'lexical_unit': 'wander', 'elements': {'GOAL': 'over into the kitchen'}, 'proposed': True}]
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Protocol, Sequence

from lark.exceptions import UnexpectedInput

from grammars.frames import Frame, FrameName, head_word
from grammars.words import Context, split_clitics



class GrammarSets(Protocol):
    """What the fallback needs of a parser (:class:`grammars.parser.Parser` is one)."""

    def parse_in(self, text: str, context: Context) -> list[Frame]: ...

    def after_lead_in(self, text: str, contexts: Sequence[Context]) -> list[Frame]: ...

__all__ = ["VERBS", "propose", "describe"]

F = FrameName

#: base verb -> the frame it evokes (inflections are derived: goes, going, went ...)
VERBS: dict[str, FrameName] = {
    **dict.fromkeys("go move drive walk come head navigate proceed run travel return hurry rush wander "
                    "step pop swing dash scoot zoom advance approach cross".split(), F.MOTION),
    **dict.fromkeys("follow accompany chase escort tail shadow".split(), F.COTHEME),
    **dict.fromkeys("find locate seek detect search spot hunt track look".split(), F.LOCATING),
    **dict.fromkeys("check inspect control examine verify see scan investigate monitor".split(), F.INSPECTING),
    **dict.fromkeys("enter reach arrive".split(), F.ARRIVING),
    **dict.fromkeys("turn rotate spin veer face".split(), F.CHANGE_DIRECTION),
    **dict.fromkeys("stop halt freeze pause wait stay".split(), F.STOP),
    **dict.fromkeys("continue resume".split(), F.RESUME),
    **dict.fromkeys("bring carry fetch deliver transport get".split(), F.BRINGING),
    **dict.fromkeys("take grab pick catch collect remove".split(), F.TAKING),
    **dict.fromkeys("put place set lay hang".split(), F.PLACING),
    **dict.fromkeys("open close shut lock unlock".split(), F.CLOSURE),
    **dict.fromkeys("switch power activate deactivate".split(), F.CHANGE_OPERATIONAL_STATE),
    **dict.fromkeys("give pass hand".split(), F.GIVING),
    **dict.fromkeys("drop release".split(), F.RELEASING),
    **dict.fromkeys("watch observe".split(), F.PERCEPTION_ACTIVE),
}
_IRREGULAR = {"went": "go", "gone": "go", "came": "come", "ran": "run", "found": "find", "brought": "bring",
              "took": "take", "taken": "take", "got": "get", "gotten": "get", "gave": "give", "given": "give",
              "put": "put", "set": "set", "shut": "shut", "saw": "see", "seen": "see", "sought": "seek",
              "caught": "catch", "held": "hold", "left": "leave", "laid": "lay", "hung": "hang"}


def _inflections() -> dict[str, str]:
    out = dict(_IRREGULAR)
    for base in VERBS:
        stem = base[:-1] if base.endswith("e") and not base.endswith("ee") else base
        forms = {base, base + "s", base + "es", stem + "ing", stem + "ed", base + "ing"}
        if re.fullmatch(r".*[^aeiou][aeiou][bdgmnprt]", base) and len(base) <= 4:
            forms |= {base + base[-1] + "ing", base + base[-1] + "ed"}  # stop -> stopping
        for form in forms:
            out.setdefault(form, base)
    out.pop("left", None)  # "left" is a side far more often than a verb
    return out


_FORMS = _inflections()

_GOAL_PREPS = ("to", "into", "towards", "toward", "onto", "in", "inside", "at", "near", "by", "beside",
               "behind", "under", "above", "below", "beneath", "between", "opposite", "outside", "on", "over",
               "up", "next to", "close to", "in front of", "on top of", "nearest to", "up to", "over to",
               "all the way to", "as far as")
_PATH_PREPS = ("through", "along", "across", "via", "past", "down", "around", "round", "by crossing")
_SOURCE_PREPS = ("from", "out of", "away from", "off")
_FOR = ("for",)
_WHETHER = ("whether", "if", "that")
_ALL_PREPS = sorted({*_GOAL_PREPS, *_PATH_PREPS, *_SOURCE_PREPS, *_FOR, "with", "of"},
                    key=lambda p: -len(p.split()))
#: prepositions that only modify a noun phrase ("the cup of tea"): never a phrase of their own
_NOUN_PREPS = frozenset({"of"})
_DIRECTIONS = frozenset("left right forward forwards backward backwards back ahead straight around".split())
_MANNERS = frozenset("quickly slowly carefully fast closely gently quietly".split())
_STATES = frozenset({"on", "off"})
_PERSON = frozenset("me us".split())
_DETS = frozenset("the a an this that these those my your our his her their some any every each another "
                  "two three four five".split())
#: words dropped from the end of a phrase: "to the kitchen please now"
_TRAILING = frozenset("please now thanks ok okay again too also then immediately asap soon "
                      "quick quickly first and or like so um uh er".split())
#: words said to the robot about itself, not elements: "turn yourself to the left"
_SELF = frozenset("yourself itself robot".split())
#: a clause's subject that makes a verb after "to" the speaker's own plan: "i want to go to bed"
_SPEAKERS = frozenset("i we i'm we're the my our it this that he she they there".split())
_NEGATIONS = frozenset("not n't never don't dont".split())
_COPULAS = frozenset("is are 's was were".split())
_SEPARATORS = re.compile(r"[,;.!?]+")
_TEXT_OK = re.compile(r"^[\w\s',.;:!?\-\u2019]*$")
_TOKEN = re.compile(r"n't|[^\W_]+(?:-[^\W_]+)*|'[a-z]+", re.IGNORECASE)
_RELATIVE = frozenset("that which who".split())
_BEFORE_OBJECT = frozenset({"to", "you", *(p for p in _ALL_PREPS if " " not in p)})
#: a word before a verb form that makes it a noun or a statement: "my hands", "i'm going"
_NOT_A_COMMAND_BEFORE = frozenset("the a an this that these those my your our his her their its some any "
                                  "'m am is are was were 's been be".split())


@dataclass(frozen=True)
class _Tok:
    word: str  # lower case
    start: int  # in the original text
    end: int


def _tokens(text: str) -> list[list[_Tok]]:
    """The clauses of ``text`` (split at punctuation), each a list of tokens."""
    split, offsets = split_clitics(text)
    clauses: list[list[_Tok]] = [[]]
    pos = 0
    for m in _TOKEN.finditer(split):
        if _SEPARATORS.search(split[pos:m.start()]) and clauses[-1]:
            clauses.append([])
        pos = m.end()
        s, e = (offsets[m.start()], offsets[m.end()]) if offsets else (m.start(), m.end())
        clauses[-1].append(_Tok(m.group().lower(), s, e))
    return [c for c in clauses if c]


def _verb_at(toks: list[_Tok], i: int) -> str | None:
    return _FORMS.get(toks[i].word) if 0 <= i < len(toks) else None


def _split_clauses(toks: list[_Tok]) -> list[list[_Tok]]:
    """Cut at "then", "after that", "and" (or "or") before a verb, and before "can you"."""
    out: list[list[_Tok]] = [[]]
    i = 0
    while i < len(toks):
        w = toks[i].word
        nxt = toks[i + 1].word if i + 1 < len(toks) else ""
        if w in ("can", "could", "would", "will") and nxt == "you" and len(out[-1]) >= 3:
            out.append([])  # "there are some napkins on the table can you bring them here"
        elif (len(out[-1]) >= 3 and _verb_at(toks, i) == w and nxt in _DETS
              and _verb_at(out[-1], 0) is not None and _verb_at(out[-1], len(out[-1]) - 1) is None
              and out[-1][-1].word not in _NOT_A_COMMAND_BEFORE | _BEFORE_OBJECT):
            out.append([])  # "go to the kitchen find a glass": a new verb, with its object
        if w == "then" or (w == "after" and nxt == "that"):
            skip = 2 if w == "after" else 1
            if out[-1]:
                out.append([])
            i += skip
            continue
        if w in ("and", "or") and (_verb_at(toks, i + 1) or (nxt == "then")) and out[-1]:
            out.append([])
            i += 1
            continue
        out[-1].append(toks[i])
        i += 1
    return [c for c in out if c]


def _text(text: str, toks: list[_Tok]) -> str:
    return re.sub(r"\s+", " ", text[toks[0].start:toks[-1].end]) if toks else ""


def _trim(toks: list[_Tok]) -> list[_Tok]:
    toks = list(toks)
    while toks:
        pair = tuple(t.word for t in toks[-2:])
        if pair in (("for", "me"), ("for", "us"), ("right", "now"), ("right", "away")):
            toks = toks[:-2]
        elif toks[-1].word in _TRAILING:
            toks = toks[:-1]
        else:
            break
    return toks


def _prep_at(toks: list[_Tok], i: int) -> str | None:
    for p in _ALL_PREPS:
        words = p.split()
        if [t.word for t in toks[i:i + len(words)]] == words:
            return p
    return None


@dataclass
class _Phrase:
    kind: str  # "object", a preposition, "direction", "manner", "state"
    toks: list[_Tok]


def _phrases(toks: list[_Tok], states: bool = False) -> list[_Phrase]:
    """The words after the verb, cut at prepositions, direction, manner and on/off words.

    With ``states`` (a verb of switching), "on" and "off" are states, never prepositions.
    """
    out: list[_Phrase] = []
    i = 0
    in_np = False  # a determiner has been said: "the right lamp", "the back door" stay one phrase
    while i < len(toks):
        w = toks[i].word
        rel = _relative_at(toks, i)
        if rel and out:  # "the cup that is on the table": the clause is part of the phrase
            out[-1].toks.extend(toks[i:rel])
            i = rel
            continue
        prep = _prep_at(toks, i)
        if prep in _NOUN_PREPS and out:
            out[-1].toks.append(toks[i])
            i += 1
            continue
        if prep == "with" and out and out[-1].kind not in ("direction", "manner"):
            out[-1].toks.append(toks[i])  # "the guy with the red hoodie"
            i += 1
            continue
        if w in _MANNERS:
            out.append(_Phrase("manner", [toks[i]]))
            in_np = False
        elif w in ("here", "there") and (not out or not in_np or out[-1].kind != "object"):
            out.append(_Phrase("here", [toks[i]]))
            in_np = False
        elif w in _STATES and (not out or not in_np or i + 1 == len(toks)):
            if not states and prep is not None and i + 1 < len(toks) and toks[i + 1].word not in _TRAILING:
                out.append(_Phrase(prep, [toks[i]]))
            else:
                out.append(_Phrase("state", [toks[i]]))
            in_np = False
        elif w in _DIRECTIONS and not in_np and (prep is None or i + 1 == len(toks)
                                                 or toks[i + 1].word in _TRAILING):
            out.append(_Phrase("direction", [toks[i]]))
        elif prep is not None:
            n = len(prep.split())
            out.append(_Phrase(prep, toks[i:i + n]))
            in_np = False
            i += n
            continue
        elif not out or out[-1].kind in ("manner", "state", "direction"):
            out.append(_Phrase("object", [toks[i]]))
            in_np = w in _DETS
        else:
            out[-1].toks.append(toks[i])
            in_np = in_np or w in _DETS
        i += 1
    for p in out:
        p.toks = _trim(p.toks)
    return [p for p in out if p.toks]


def _relative_at(toks: list[_Tok], i: int) -> int:
    """The end of "that is" / "which are" at ``i`` if a preposition follows, else 0."""
    if toks[i].word in _RELATIVE and i + 2 < len(toks) and toks[i + 1].word in _COPULAS \
            and _prep_at(toks, i + 2) in _GOAL_PREPS:
        return i + 2
    return 0


def _relatives(text: str, toks: list[_Tok]) -> list[Frame]:
    """The BEING_LOCATED frame of each relative clause: "that is on the table"."""
    out = []
    for i in range(len(toks)):
        end = _relative_at(toks, i)
        if not end:
            continue
        loc = []
        for t in toks[end:]:
            if t.word in _RELATIVE or _FORMS.get(t.word) in VERBS and t.word not in _GOAL_PREPS:
                break
            loc.append(t)
        loc = _trim(loc)
        if len(loc) >= 2:
            out.append(Frame(F.BEING_LOCATED, (("THEME", toks[i].word), ("LOCATION", _text(text, loc))),
                             toks[i + 1].word, text, True))
    return out


def _is_direction(p: _Phrase) -> bool:
    words = [t.word for t in p.toks]
    return p.kind == "direction" or (p.kind in ("to", "object") and bool(words)
                                     and words[-1] in ("left", "right") and len(words) <= 4
                                     and "of" not in words)


def _elements(frame: FrameName, phrases: list[_Phrase], text: str) -> list[tuple[str, str]] | None:
    """Each phrase's element in ``frame``, or None if the frame lacks what it needs."""
    spans: list[tuple[str, int, int]] = []  # (element, start, end) in ``text``

    def add(name: str, toks: list[_Tok]) -> None:
        if not toks:
            return
        if spans and spans[-1][0] == name:  # "to the table near the window": one GOAL
            spans[-1] = (name, spans[-1][1], toks[-1].end)
        else:
            spans.append((name, toks[0].start, toks[-1].end))

    obj_roles = {F.COTHEME: "COTHEME", F.LOCATING: "SOUGHT_ENTITY", F.INSPECTING: "GROUND",
                 F.ARRIVING: "GOAL", F.BRINGING: "THEME", F.TAKING: "THEME", F.PLACING: "THEME",
                 F.CHANGE_OPERATIONAL_STATE: "DEVICE", F.GIVING: "THEME", F.RELEASING: "THEME",
                 F.PERCEPTION_ACTIVE: "PHENOMENON", F.MOTION: "GOAL", F.CHANGE_DIRECTION: "DIRECTION"}
    for k, p in enumerate(phrases):
        kind = p.kind
        words = [t.word for t in p.toks]
        if kind == "manner":
            add("MANNER", p.toks)
        elif kind == "state":
            if frame is F.CHANGE_OPERATIONAL_STATE:
                add("OPERATIONAL_STATE", p.toks)
        elif frame in (F.MOTION, F.CHANGE_DIRECTION) and _is_direction(p):
            add("DIRECTION", p.toks)
        elif kind == "object":
            if frame in (F.BRINGING, F.GIVING) and words[0] in _PERSON:
                add("BENEFICIARY" if frame is F.BRINGING else "RECIPIENT", p.toks[:1])
                if len(p.toks) > 1:
                    add("THEME", p.toks[1:])
            elif frame is F.CLOSURE:
                add("CONTAINER_PORTAL" if head_word(" ".join(words)) in _PORTALS else "CONTAINING_OBJECT", p.toks)
            elif frame in obj_roles:
                add(obj_roles[frame], p.toks)
        elif kind in _FOR:
            if frame is F.LOCATING:
                add("SOUGHT_ENTITY", p.toks)
            elif frame is F.INSPECTING:
                add("UNWANTED_ENTITY", p.toks)
        elif kind in _SOURCE_PREPS:
            add("SOURCE", p.toks)
        elif kind in _PATH_PREPS and frame in (F.MOTION, F.COTHEME):
            add("PATH", p.toks)
        elif kind == "with" and frame is F.COTHEME:
            add("COTHEME", p.toks)
        elif kind in _GOAL_PREPS or kind in _PATH_PREPS or kind == "here":
            if frame in (F.LOCATING, F.INSPECTING):
                add("GROUND", p.toks)  # after a GROUND, its modifier: "the window in the corridor"
            elif frame in (F.BRINGING, F.GIVING) and words[0] == "to" and len(words) == 2 and words[1] in _PERSON | {"him", "her", "them"}:
                add("BENEFICIARY" if frame is F.BRINGING else "RECIPIENT", p.toks if frame is F.BRINGING else p.toks[1:])
            elif frame in (F.TAKING, F.CLOSURE, F.CHANGE_OPERATIONAL_STATE, F.RELEASING) and spans:
                add(spans[-1][0], p.toks)  # a modifier of the object: "the bottle on the table"
            elif frame is F.PERCEPTION_ACTIVE and words[0] == "at":
                add("PHENOMENON", p.toks)
            else:
                add("GOAL", p.toks)
    els = [(n, re.sub(r"\s+", " ", text[a:b])) for n, a, b in spans]
    names = {n for n, _ in els}
    needs = {F.MOTION: {"GOAL", "PATH", "SOURCE", "DIRECTION"}, F.COTHEME: {"COTHEME"},
             F.LOCATING: {"SOUGHT_ENTITY"}, F.INSPECTING: {"GROUND"}, F.ARRIVING: {"GOAL"},
             F.CHANGE_DIRECTION: {"DIRECTION"}, F.BRINGING: {"THEME"}, F.TAKING: {"THEME"},
             F.PLACING: {"THEME"}, F.CLOSURE: {"CONTAINER_PORTAL", "CONTAINING_OBJECT"},
             F.CHANGE_OPERATIONAL_STATE: {"DEVICE"}, F.GIVING: {"THEME"}, F.RELEASING: {"THEME"},
             F.PERCEPTION_ACTIVE: {"PHENOMENON"}}
    if frame in needs and not names & needs[frame]:
        return None
    return els


_PORTALS = frozenset("door doors window windows curtain curtains blind blinds shutter shutters gate gates "
                     "lid hatch shade shades drape drapes it".split())


def _choose_frame(verb: str, toks: list[_Tok], i: int) -> FrameName:
    """The frame of verb ``verb`` at ``toks[i]``, with the words after it."""
    after = [t.word for t in toks[i + 1:]]
    frame = VERBS[verb]
    if verb in ("turn", "switch", "power") and any(w in _STATES for w in after[:4]) \
            and not any(w in _DIRECTIONS for w in after[:2]):
        return F.CHANGE_OPERATIONAL_STATE
    if verb == "switch":
        return F.CHANGE_OPERATIONAL_STATE
    if verb == "look":
        if after[:1] == ["at"]:
            return F.PERCEPTION_ACTIVE
        return F.LOCATING
    if verb in ("put", "place", "set") and after and after[-1] in _STATES and len(after) >= 2:
        return F.CHANGE_OPERATIONAL_STATE  # "put the tv on"
    if verb == "take" and any(w in ("to", "into", "towards") for w in after):
        return F.BRINGING
    if verb == "get":
        if after[:1] and after[0] in ("to",):
            return F.ARRIVING
        if after[:1] and after[0] in ("out", "back", "away", "into", "in"):
            return F.MOTION
        if not (after[:1] and after[0] in _PERSON) and not any(w in ("to", "into") for w in after):
            return F.TAKING
    if verb in ("go", "come", "return", "head") and "home" in after[:2]:
        return F.HOME
    if verb == "go" and after[:1] == ["on"] and len(after) == 1:
        return F.RESUME
    if frame is F.MOTION and after[:1] and after[0] in _DETS and verb in ("move", "roll") \
            and any(w in ("to", "into", "towards") for w in after[1:]):
        return F.BRINGING  # "move the bin to the studio"
    return frame


#: words a thing's noun phrase starts with ("move the chair", "move it")
_THING_START = frozenset("the a an this that these those my your his her our their it them".split())


def _propose_clause(text: str, toks: list[_Tok]) -> list[Frame]:
    # the first known verb that is not negated
    for i, t in enumerate(toks):
        verb = _FORMS.get(t.word)
        if verb is None:
            continue
        if i > 0 and toks[i - 1].word in _NEGATIONS or (i > 1 and toks[i - 2].word in _NEGATIONS):
            return []
        if i > 0 and toks[i - 1].word in _NOT_A_COMMAND_BEFORE:
            continue  # "my hands are full", "i'm going to the kitchen"
        if VERBS[verb] is F.MOTION and i + 1 < len(toks) and (
                _FORMS.get(toks[i + 1].word) or (toks[i + 1].word == "and" and _verb_at(toks, i + 2))):
            continue  # "go find the cat", "go and check the oven": the second verb says what to do
        if verb == "look" and i + 1 < len(toks) and toks[i + 1].word not in ("for", "at", "around"):
            continue  # "look, ..." is a call for attention
        if i > 1 and toks[i - 1].word == "to" and toks[0].word in _SPEAKERS \
                and not any(x.word == "you" for x in toks[:i - 1]):
            continue  # "i want to go to bed", "the trash needs to go out": no command to the robot
        frame = _choose_frame(verb, toks, i)
        rest = [x for x in toks[i + 1:] if x.word not in _SELF]
        lexical = t.word
        if rest and verb in ("pick", "look") and rest[0].word in ("up", "for", "at"):
            if verb == "pick":
                lexical = f"{t.word} up"
                rest = rest[1:]
            elif rest[0].word == "at":
                pass
        if frame in (F.STOP, F.RESUME, F.HOME):
            return [Frame(frame, (), lexical, text, True)]
        words = [x.word for x in rest]
        if frame is F.MOTION and ("with" in words[:2]) and any(w in ("me", "us", "him", "her", "them")
                                                               for w in words[:3]):
            frame = F.COTHEME  # "walk with me to the kitchen"
            k = words.index("with")
            rest = rest[k:]
        if frame is F.MOTION and verb == "move" and rest and rest[0].word in _THING_START:
            frame = F.BRINGING  # "move the chair": a thing moved (HuRIC's Bringing), not a place to go to
        if frame is F.ARRIVING and rest and rest[0].word in ("to", "at", "in") and verb in ("get", "arrive"):
            pass
        els = _elements(frame, _phrases(rest, frame is F.CHANGE_OPERATIONAL_STATE), text)
        if els is None:
            continue
        if frame is F.INSPECTING:
            els = _inspect_state(text, rest) or els
        return [Frame(frame, tuple(els), lexical, text, True), *_relatives(text, rest)]
    return _statement(text, toks)


def _inspect_state(text: str, rest: list[_Tok]) -> list[tuple[str, str]] | None:
    """"whether the door is closed": GROUND + DESIRED_STATE."""
    if not rest or rest[0].word not in _WHETHER:
        return None
    cop = next((k for k, t in enumerate(rest) if t.word in _COPULAS and k > 1), None)
    if cop is None:
        return None
    state = _trim(rest[cop:])
    if len(state) < 2:
        return None
    return [("GROUND", _text(text, rest[1:cop])), ("DESIRED_STATE", _text(text, state))]


def _statement(text: str, toks: list[_Tok]) -> list[Frame]:
    """"the keys are on the kitchen table", "there are napkins on the table": BEING_LOCATED."""
    cop = next((k for k, t in enumerate(toks) if t.word in _COPULAS), None)
    if cop is None or cop == 0 or cop + 1 >= len(toks):
        return []
    if cop == 1 and toks[0].word == "there":
        prep = next((k for k in range(cop + 2, len(toks)) if _prep_at(toks, k) in _GOAL_PREPS), None)
        loc = _trim(toks[prep:]) if prep else []
        if prep is None or len(loc) < 2:
            return []
        return [Frame(F.BEING_LOCATED, (("THEME", _text(text, toks[cop + 1:prep])), ("LOCATION", _text(text, loc))),
                      f"there {toks[cop].word}", text, True)]
    prep = _prep_at(toks, cop + 1)
    if prep is None or prep not in _GOAL_PREPS or toks[0].word in ("i", "you", "we", "he", "she", "they"):
        return []
    loc = _trim(toks[cop + 1:])
    if len(loc) < 2:
        return []
    return [Frame(F.BEING_LOCATED, (("THEME", _text(text, toks[:cop])), ("LOCATION", _text(text, loc))),
                  toks[cop].word, text, True)]


def propose(text: str, parser: "GrammarSets | None" = None, *, clauses_by_grammar: bool = True) -> list[Frame]:
    """Frames guessed for ``text``, each marked ``proposed``; [] if there is no good guess.

    Args:
        text: the utterance (typically one no grammar set accepts).
        parser: the grammar sets to try on each clause (needed unless ``clauses_by_grammar``
            is False; :func:`grammars.parser.propose` passes the process-wide parser).
        clauses_by_grammar: try the grammars on each clause before the
            heuristic (False: the heuristic alone, to measure it).
    """
    if not isinstance(text, str) or not text.strip() or not _TEXT_OK.match(text):
        return []
    if parser is None and clauses_by_grammar:
        raise TypeError("propose: pass the parser whose grammars are tried on each clause "
                        "(grammars.parser.propose(text) uses the process-wide one)")
    frames: list[Frame] = []
    for clause in _tokens(text):
        for part in _split_clauses(clause):
            sub = _text(text, part)
            found: list[Frame] = []
            for ctx in (Context.MOTION, Context.CATEGORIZATION) if clauses_by_grammar else ():
                try:
                    found = parser.parse_in(sub, ctx)
                except UnexpectedInput:
                    continue
                if ctx is Context.CATEGORIZATION and any(
                        f.name is F.CATEGORIZATION and (f.get("ITEM") or "").split()[0].lower()
                        in ("i", "we", "you", "he", "she", "they", "where", "what", "which", "who", "how", "why",
                            "when") for f in found):
                    found = []
                if found:
                    break
            if not found and clauses_by_grammar:
                found = parser.after_lead_in(sub, (Context.MOTION,))
            if not found:
                found = _propose_clause(text, part)
            if not found and frames and frames[-1].name is F.MOTION and _prep_at(part, 0) in _GOAL_PREPS:
                # "go to the kitchen and then to the bedroom": the verb is understood
                found = [Frame(F.MOTION, (("GOAL", _text(text, _trim(part))),), frames[-1].lexical_unit, text)]
            frames.extend(Frame(f.name, f.elements, f.lexical_unit, text, True) for f in found)
    # a clause that was only a lead-in ("i'm tired") proposes nothing; the commands remain
    return frames


def describe(frame: Frame) -> str:
    """What the robot would do, as a verb phrase said back to the user.

    Examples:
        >>> describe(Frame(FrameName.MOTION, (("GOAL", "to the kitchen"),), "go"))
        'go to the kitchen'
        >>> describe(Frame(FrameName.LOCATING, (("SOUGHT_ENTITY", "my keys"),), "find"))
        'find your keys'
    """
    lu = frame.lexical_unit or {F.MOTION: "go", F.HOME: "go home", F.STOP: "stop", F.RESUME: "go on",
                                F.LOCATING: "find", F.COTHEME: "follow", F.INSPECTING: "check"}.get(frame.name, "")
    if frame.name is F.HOME and "home" not in lu:
        lu = f"{lu} home".strip()
    lu = _BASE.get(lu, _FORMS.get(lu, lu) if lu not in ("pick up",) else lu)
    words = [lu] + [span for name, span in frame.elements if name != "THEME" or frame.name is not F.MOTION]
    if frame.name is F.INSPECTING and frame.get("DESIRED_STATE"):
        words = [lu, "whether", frame.get("GROUND") or "it", frame.get("DESIRED_STATE") or ""]
    said = " ".join(w for w in words if w)
    return " ".join(_YOU.get(w.lower(), w) for w in said.split())


_BASE = {"going": "go", "following": "follow", "keep following": "follow"}
_YOU = {"me": "you", "my": "your", "mine": "yours", "us": "you", "our": "your", "i": "you", "myself": "yourself",
        "you": "me", "your": "my"}
