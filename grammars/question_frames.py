"""The question set's Transformer: questions about the map -> frames marked ``question``.

One LALR rule serves many questions, and the frame is named from the wh-phrase
(grammars/question.lark): "what colour is the sofa" is COLOR, "what size is the
whiteboard" DIMENSION, "what is the cabinet made of" SUBSTANCE, "which room is the
sink in" LOCATING, "what is the tv stand" TYPE; "what is in the kitchen"
BEING_LOCATED, "which rooms are there" EXISTENCE, "which rooms are next to the
corridor" ADJACENCY.  Every frame is ``question=True``: the robot answers it from
the KB and never takes it for a statement.

Examples:
    >>> from grammars.parser import parse
    >>> [f.to_json() for f in parse("what colour is the sofa?")]
    [{'frame': 'COLOR', 'lexical_unit': 'what colour', 'elements': {'COLOR': 'what colour', 'ENTITY': 'the sofa'}, 'question': True}]
"""

from __future__ import annotations

import re
from typing import Any

from lark import Tree, v_args

from grammars.frames import Frame, FrameBuilder, FrameName, _Element, _flatten, fact_frame
from grammars.vocabulary import PERSON_WORDS, ROOM_WORDS, attribute_of

__all__ = ["JOINED", "PLACE_WORD", "QuestionFrames"]

#: "and" between the two places of "the distance between the lab and the bathroom"
_BETWEEN = re.compile(r"\s+and\s+", re.IGNORECASE)
#: the first spatial preposition of a noun phrase (common.lark's _loc_pp): where its place starts
PLACE_WORD = re.compile(r"\b(?:in front of|on top of|next to|close to|closer to|nearest to|in|on|at|near|inside|"
                         r"behind|under|beside|between|above|below|beneath|by|outside|opposite)\b", re.IGNORECASE)
#: "X connected to Y", "X next to Y" in a yes/no question: whether two rooms share a door
JOINED = re.compile(r"^(.+?)\s+(?:(?:directly\s+)?(?:connected|linked|joined|adjacent)\s+(?:to|with)|next\s+to)\s+(.+)$",
                     re.IGNORECASE)
#: prepositions after which a place is a neighbour: "which rooms are next to the corridor"
_NEIGHBOUR = ("next to", "adjacent to", "beside", "near", "close to", "off", "by")


class QuestionFrames(FrameBuilder):
    """Transformer of the question grammar set (common.lark + question.lark)."""

    # -- helpers
    def _elements(self, children: list) -> list[_Element]:
        return [p for p in _flatten(children) if isinstance(p, _Element)]

    def _text(self, e: _Element) -> str:
        return self.span(e.start, e.end)

    def _q(self, name: FrameName, pairs: list[tuple[str, str]], lu: str) -> list[Frame]:
        return [Frame(name, tuple((n, s) for n, s in pairs if s), " ".join(lu.lower().split()), self.text,
                      question=True)]

    def _lu(self, meta: Any, elements: list[_Element]) -> str:
        """The words before the first element ("how many", "is there", "where is")."""
        end = elements[0].start if elements else meta.end_pos
        return self.span(meta.start_pos, end) if end > meta.start_pos else ""

    def _by_name(self, elements: list[_Element], name: str) -> list[_Element]:
        return [e for e in elements if e.name == name]

    def _one(self, elements: list[_Element], name: str) -> str:
        found = self._by_name(elements, name)
        return self._text(found[0]) if found else ""

    # -- LOCATING
    @v_args(meta=True)
    def where_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        return self._q(FrameName.LOCATING, [("SOUGHT_ENTITY", self._one(els, "SOUGHT_ENTITY"))], "where")

    where_embedded = where_q
    in_wh = where_q

    @v_args(meta=True)
    def moved_q(self, meta: Any, children: list) -> list[Frame]:
        """"where was the printer before?", "has the printer moved?": LOCATING with lexical unit
        "where before", answered from the thing's object_history/3."""
        els = self._elements(children)
        return self._q(FrameName.LOCATING, [("SOUGHT_ENTITY", self._one(els, "SOUGHT_ENTITY"))], "where before")

    @v_args(meta=True)
    def wh_has(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        return self._q(FrameName.LOCATING, [("SOUGHT_ENTITY", self._one(els, "SOUGHT_ENTITY"))],
                       self._one(els, "WH"))

    # -- wh-questions named by their wh-phrase
    @v_args(meta=True)
    def wh_be(self, meta: Any, children: list) -> list[Frame]:
        """what colour / size / kind ... is X; which room is X in; what is X (made of)."""
        els = self._elements(children)
        wh = self._one(els, "WH")
        entity_el = self._by_name(els, "ENTITY")[0]
        entity = self._text(entity_el)
        tail = self.span(entity_el.end, meta.end_pos).lower().split()
        head = wh.lower().split()[1:]
        attr = attribute_of(head[0]) if head else None
        if any(w in ("made", "built") for w in tail) or attr == "SUBSTANCE":
            return self._q(FrameName.SUBSTANCE, [("SUBSTANCE", wh), ("ENTITY", entity)], wh)
        if attr == "COLOR":
            return self._q(FrameName.COLOR, [("COLOR", wh), ("ENTITY", entity)], wh)
        if attr == "DIMENSION":
            return self._q(FrameName.DIMENSION, [("DIMENSION", wh), ("OBJECT", entity)], wh)
        if "in" in tail or (head and head[0] in ROOM_WORDS):
            return self._q(FrameName.LOCATING, [("SOUGHT_ENTITY", entity)], wh)
        if not head:
            split = _attribute_of_phrase(entity)
            if split is not None:
                return self._attribute_frame(split, wh)
        return self._q(FrameName.TYPE, [("CATEGORY", wh), ("ITEM", entity)], wh)

    wh_embedded = wh_be

    @v_args(meta=True)
    def attr_direct(self, meta: Any, children: list) -> list[Frame]:
        """colour / size / material of X? (the attribute alone)."""
        return self.attr_embedded(meta, children)

    @v_args(meta=True)
    def attr_embedded(self, meta: Any, children: list) -> list[Frame]:
        """tell me the colour / size / material of X (an attribute asked as a noun)."""
        entity = self._text(self._by_name(self._elements(children), "ENTITY")[0])
        split = _attribute_of_phrase(entity)
        if split is None:
            return self._q(FrameName.TYPE, [("CATEGORY", ""), ("ITEM", entity)], "")
        return self._attribute_frame(split, "")

    def _attribute_frame(self, split: tuple[str, str, str], wh: str) -> list[Frame]:
        """The frame of "the colour of the sofa" (``split``: attribute, its words, the thing)."""
        name, attr_words, rest = split
        role = {"COLOR": "COLOR", "SUBSTANCE": "SUBSTANCE", "DIMENSION": "DIMENSION", "TYPE": "CATEGORY"}[name]
        thing = "OBJECT" if name == "DIMENSION" else "ITEM" if name == "TYPE" else "ENTITY"
        return self._q(FrameName(name), [(role, attr_words), (thing, rest)], wh or attr_words)

    @v_args(meta=True)
    def wh_located(self, meta: Any, children: list) -> list[Frame]:
        """what is in / near X; which rooms are there; which rooms are next to X."""
        els = self._elements(children)
        wh = self._one(els, "WH")
        loc = self._one(els, "LOCATION")
        low = loc.lower()
        head = wh.lower().split()[1:]
        if low == "there" or low.startswith("there "):
            rest = loc[len("there"):].strip()
            if head or not rest:
                return self._q(FrameName.EXISTENCE, [("ENTITY", wh), ("PLACE", rest)], wh)
            return self._q(FrameName.BEING_LOCATED, [("THEME", wh), ("LOCATION", rest)], wh)
        if head and head[-1] in ROOM_WORDS and low.startswith(_NEIGHBOUR):
            return self._q(FrameName.ADJACENCY, [("FIGURE", wh), ("GROUND", loc)], wh)
        return self._q(FrameName.BEING_LOCATED, [("THEME", wh), ("LOCATION", loc)], wh)

    @v_args(meta=True)
    def wh_do(self, meta: Any, children: list) -> list[Frame]:
        """which rooms do you know (EXISTENCE); what does the kitchen contain (BEING_LOCATED)."""
        els = self._elements(children)
        wh = self._one(els, "WH")
        places = [self._text(e) for e in self._by_name(els, "LOCATION")]
        holder, where = (places + ["", ""])[:2]
        if holder.lower() in PERSON_WORDS:
            return self._q(FrameName.EXISTENCE, [("ENTITY", wh), ("PLACE", where)], wh)
        return self._q(FrameName.BEING_LOCATED, [("THEME", wh), ("LOCATION", holder)], wh)

    @v_args(meta=True)
    def where_lead(self, meta: Any, children: list) -> list[Frame]:
        """where does the corridor lead: the rooms it connects to (ADJACENCY)."""
        els = self._elements(children)
        return self._q(FrameName.ADJACENCY, [("FIGURE", "where"), ("GROUND", self._one(els, "GROUND"))], "where")

    @v_args(meta=True)
    def wh_connected(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        return self._q(FrameName.ADJACENCY, [("FIGURE", self._one(els, "WH")), ("GROUND", self._one(els, "GROUND"))],
                       self._one(els, "WH"))

    # -- EXISTENCE, QUANTITY
    @v_args(meta=True)
    def existence_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        place = self._one(els, "PLACE") or self._one(els, "LOCATION")
        if place.lower() in PERSON_WORDS:
            place = self._one(els, "LOCATION")
        return self._q(FrameName.EXISTENCE, [("ENTITY", self._one(els, "ENTITY")), ("PLACE", place)],
                       self._lu(meta, els))

    list_q = existence_q

    @v_args(meta=True)
    def count_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        loc = next((self._text(e) for e in self._by_name(els, "LOCATION")
                    if self._text(e).lower() not in PERSON_WORDS), "")
        if loc.lower() == "there" or loc.lower().startswith("there "):
            loc = loc[len("there"):].strip()
        return self._q(FrameName.QUANTITY, [("INDIVIDUALS", self._one(els, "INDIVIDUALS")), ("LOCATION", loc)],
                       self._lu(meta, els))

    # -- yes / no
    @v_args(meta=True)
    def state_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        pairs = [("ENTITY", self._one(els, "ENTITY")), ("STATE", self._one(els, "STATE")),
                 ("SUBSTANCE", self._one(els, "SUBSTANCE"))]
        either = any(isinstance(c, Tree) and c.data == "q_either" for c in children)
        # "is the window open or closed?": lexical unit "or", the value asked (semmap/questions.py)
        base = Frame(FrameName.STATE_OF_ENTITY, tuple((n, s) for n, s in pairs if s),
                     "or" if either else self._lu(meta, els).lower(), self.text)
        return [fact_frame(base, question=True)]

    @v_args(meta=True)
    def located_q(self, meta: Any, children: list) -> list[Frame]:
        """"is the kettle in the kitchen?": BEING_LOCATED with the THEME and the LOCATION it is
        asked about (lexical unit "is"); "are you in the corridor?" asks about the robot.  The
        noun phrase's first place word starts the LOCATION; with none, no frame (another grammar
        set reads it: "is it possible for you to go to the bathroom")."""
        els = self._elements(children)
        phrase = self._one(els, "ENTITY")
        said = self.span(meta.start_pos, els[0].start if els else meta.end_pos).lower().split()
        if said[1:] and said[1] in ("i", "we"):
            phrase = f"{said[1]} {phrase}"  # "am i in the kitchen": the speaker, asked about the robot's place
        joined = JOINED.match(phrase)
        if joined:  # "is the corridor connected to the lab?": yes or no, from the doors between them
            return self._q(FrameName.ADJACENCY, [("FIGURE", joined.group(1)), ("GROUND", joined.group(2))], said[0])
        m = PLACE_WORD.search(phrase)
        if m is None or not phrase[:m.start()].strip():
            return []  # no place asked about ("is it possible for you to ..."): another grammar's
        return self._q(FrameName.BEING_LOCATED, [("THEME", phrase[:m.start()].strip()),
                                                 ("LOCATION", phrase[m.start():].strip())], said[0])

    @v_args(meta=True)
    def isa_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        return self._q(FrameName.CATEGORIZATION, [("ITEM", self._one(els, "ITEM")),
                                                  ("CATEGORY", self._one(els, "CATEGORY"))], self._lu(meta, els))

    # -- DIMENSION, DISTANCE, the way
    @v_args(meta=True)
    def dimension_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        dim = self._one(els, "DIMENSION")
        return self._q(FrameName.DIMENSION, [("DIMENSION", dim), ("OBJECT", self._one(els, "ENTITY"))], dim)

    @v_args(meta=True)
    def distance_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        goal, source = self._one(els, "GOAL"), self._one(els, "SOURCE")
        between = _BETWEEN.split(goal, maxsplit=1)
        if not source and len(between) == 2 and "between" in self.span(meta.start_pos, meta.end_pos).lower():
            # "the distance between the lab and the bathroom": from the first to the second
            source, goal = "from " + between[0], between[1]
        said = self.span(meta.start_pos, meta.end_pos).lower().split()
        timed = said[:2] in (["how", "long"], ["how", "much"]) and "take" in said  # the time it takes, not the metres
        return self._q(FrameName.DISTANCE, [("GOAL", goal), ("SOURCE", source)], "how long" if timed else "how far")

    @v_args(meta=True)
    def way_q(self, meta: Any, children: list) -> list[Frame]:
        els = self._elements(children)
        return self._q(FrameName.MOTION, [("GOAL", self._one(els, "GOAL")), ("SOURCE", self._one(els, "SOURCE"))],
                       self._lu(meta, els))

    way_embedded = way_q

    def start(self, children: list) -> list[Frame]:
        return [f for f in _flatten(children) if isinstance(f, Frame)]


#: attribute nouns people use beside those of grammars.vocabulary
_MORE_ATTRIBUTES = {"measurements": "DIMENSION", "measures": "DIMENSION", "dimension": "DIMENSION",
                    "shade": "COLOR", "sizes": "DIMENSION",
                    # quantities the map does not keep, asked all the same (semmap/questions.py says so)
                    "weight": "DIMENSION", "price": "DIMENSION", "cost": "DIMENSION", "age": "DIMENSION",
                    "value": "DIMENSION", "temperature": "DIMENSION"}


def _attribute(word: str) -> str | None:
    return attribute_of(word) or _MORE_ATTRIBUTES.get(word.lower())


def _attribute_of_phrase(phrase: str) -> tuple[str, str, str] | None:
    """"the colour of the sofa" -> ("COLOR", "the colour", "the sofa"); "the sofa's colour" ->
    ("COLOR", "colour", "the sofa"); else None."""
    words = phrase.split()
    if len(words) > 1 and words[-2].lower().endswith("'s") and _attribute(words[-1]):
        return _attribute(words[-1]), words[-1], " ".join(words[:-2] + [words[-2][:-2]])
    for i, w in enumerate(words[:3]):
        if w.lower() == "of" and i > 0:
            attr = _attribute(words[i - 1])
            if attr is None or i + 1 >= len(words):
                return None
            return attr, " ".join(words[:i]), " ".join(words[i + 1:])
    return None
