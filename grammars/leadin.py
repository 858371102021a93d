"""A statement said before a command: "my phone is on the bed, bring it here".

HuRIC annotates such a lead-in as a BEING_LOCATED frame of its own, before the
command's frames ("there are some napkins on the kitchen table can you bring them
here").  The statement set alone would read the command into the statement's
LOCATION ("on the bed bring it here"); :func:`holds_a_command` tells when a
statement's last span may hide a command, and :func:`located_lead_in` tells whether
a lead-in is a statement and gives its BEING_LOCATED frames.  Both take the
:class:`grammars.parser.Parser` whose grammar sets they use.
"""

from __future__ import annotations

import re
import threading

from lark import Lark
from lark.exceptions import UnexpectedInput
from lark.lexer import PatternStr

from grammars.frames import Frame, FrameName
from grammars.words import Context

#: the statement spans a command may have been read into
_SPANS = ("LOCATION", "CATEGORY")
_WORD = re.compile(r"[^\s,.;:!?]+")
#: words a lead-in ends with before its command: "... on the bed and | bring it here"
_JOINS = re.compile(r"(?:[\s,.;:!?]|\b(?:and|then|so)\b)*$", re.IGNORECASE)

#: words a statement does not end with: "this is a | walk in closet" is no statement and command
_OPEN_END = frozenset(
    "a an the my your his her our their its this that these those some any of in on at to into onto "
    "near by with from and or very is are was were i we you he she they where who which when".split()
)

_openers: dict[int, frozenset[str]] = {}
_lock = threading.Lock()


def _start_words(lark: Lark) -> frozenset[str]:
    """The keywords a text may start with in ``lark``'s grammar (its start state's literals)."""
    accepted = lark.parse_interactive("").accepts()
    words = set()
    for name in accepted:
        pattern = lark.get_terminal(name).pattern
        if isinstance(pattern, PatternStr):
            words.add(pattern.value.lower())
    return frozenset(words)


def command_openers(parser) -> frozenset[str]:
    """Words a command may start with but a statement may not ("bring", "can", "turn"; not
    "the" or "in"): the motion set's first keywords less the statement set's."""
    key = id(parser)
    words = _openers.get(key)
    if words is None:
        with _lock:
            words = (_start_words(parser.grammar(Context.MOTION))
                     - _start_words(parser.grammar(Context.CATEGORIZATION)))
            _openers[key] = words
    return words


def holds_a_command(parser, frames: list[Frame]) -> bool:
    """True if a statement's LOCATION or CATEGORY has, after its first word, a word a
    command starts with ("on the bed bring it here"): the text may be a statement and a
    command, which :meth:`Parser.after_lead_in` with ``located_first`` then tries."""
    openers = command_openers(parser)
    for f in frames:
        if f.name not in (FrameName.BEING_LOCATED, FrameName.CATEGORIZATION):
            continue
        for name in _SPANS:
            words = [w.lower() for w in _WORD.findall(f.get(name) or "")]
            if any(w in openers for w in words[1:]):
                return True
    return False


def located_lead_in(parser, lead: str) -> list[Frame] | None:
    """The BEING_LOCATED frames of a lead-in clause ("my phone is on the bed"); [] for a
    statement that says no place ("it's dark in here", dropped as HuRIC drops it); None
    if the lead-in is no statement at all ("i need my watch", "this is a")."""
    lead = _JOINS.sub("", lead)
    if not lead:
        return None
    try:
        frames = parser.parse_in(lead, Context.CATEGORIZATION)
    except UnexpectedInput:
        return None
    if not frames:
        return None
    return [f for f in frames if f.name is FrameName.BEING_LOCATED]


def ends_a_statement(parser, lead: str, first_word: str, located: list[Frame] | None) -> bool:
    """True if ``lead`` is a whole statement and a command starts with ``first_word``
    ("my phone is on the bed | bring it here"; not "this is a | walk in closet" nor
    "my phone is on the bed | bed bring it here", "bed" being no verb)."""
    if located is None or first_word.lower() not in command_openers(parser):
        return False
    words = _WORD.findall(_JOINS.sub("", lead).lower())
    return bool(words) and words[-1] not in _OPEN_END
