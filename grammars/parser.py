"""Contextual grammar sets: text -> frames.

As in the paper, the grammars are grouped in sets loaded by the robot's
context: motion commands, categorization (tagging) statements,
confirmations.  The current context's set is tried first; with no context,
or when it refuses the text, every other set is tried, so a command is never
refused only for being said in the wrong state.

The lexicon is open: nouns, adjectives and names are any word, so a label
learnt at run time ("this is the robotics lab") parses at once with no
rebuild; the KB's ``label/2`` facts decide later, at grounding, what a phrase
refers to.

Examples:
    >>> [f.to_json() for f in parse("go to the phd room")]
    [{'frame': 'MOTION', 'lexical_unit': 'go', 'elements': {'GOAL': 'to the phd room'}}]
"""

from __future__ import annotations

import enum
import threading
from pathlib import Path

from lark import Lark
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from grammars.frames import (
    CategorizationFrames,
    ConfirmationFrames,
    Frame,
    FrameBuilder,
    MotionFrames,
    ParseError,
)

__all__ = ["Context", "Parser", "parse", "default_parser", "MAX_LENGTH"]

#: longest utterance accepted, in characters (a spoken command is far shorter)
MAX_LENGTH = 1000

_HERE = Path(__file__).resolve().parent


class Context(enum.Enum):
    """A grammar set, named by the robot state that loads it.

    With no context the sets are tried in this order: commands, then the
    (narrow) answers, then the (open) statements.
    """

    MOTION = "motion"  #: commands: motion, following, turning, finding, ... and manipulation
    CONFIRMATION = "confirmation"  #: answers: "yes", "no, it is in the lab"
    CATEGORIZATION = "categorization"  #: tagging: "this is the emergency door"

    @classmethod
    def of(cls, value: "Context | str | None") -> "Context | None":
        """The context named ``value`` (case-insensitive), or None for None."""
        if value is None or isinstance(value, Context):
            return value
        try:
            return cls(str(value).strip().lower())
        except ValueError:
            names = ", ".join(c.value for c in cls)
            raise ParseError(f"unknown context {value!r}: use one of {names}") from None


#: the files of each grammar set (concatenated in this order) and its Transformer
_SETS: dict[Context, tuple[tuple[str, ...], type[FrameBuilder]]] = {
    Context.MOTION: (("common.lark", "manipulation.lark", "motion.lark"), MotionFrames),
    Context.CATEGORIZATION: (("common.lark", "categorization.lark"), CategorizationFrames),
    Context.CONFIRMATION: (("common.lark", "confirmation.lark"), ConfirmationFrames),
}


def _grammar_text(files: tuple[str, ...]) -> str:
    return "\n".join((_HERE / name).read_text(encoding="utf-8") for name in files)


class Parser:
    """The grammar sets, each an LALR parser built once (lazily) and reused.

    Thread-safe: Lark's LALR parser holds no state between calls, and the
    build is guarded by a lock.
    """

    def __init__(self) -> None:
        self._lark: dict[Context, Lark] = {}
        self._lock = threading.Lock()

    def grammar(self, context: Context) -> Lark:
        """The Lark parser of one grammar set."""
        lark = self._lark.get(context)
        if lark is None:
            with self._lock:
                lark = self._lark.get(context)
                if lark is None:
                    files, _ = _SETS[context]
                    lark = Lark(_grammar_text(files), parser="lalr", lexer="contextual",
                                propagate_positions=True, maybe_placeholders=False)
                    self._lark[context] = lark
        return lark

    def parse_in(self, text: str, context: Context) -> list[Frame]:
        """Frames of ``text`` in one grammar set; raises lark's UnexpectedInput."""
        tree = self.grammar(context).parse(text)
        _, builder = _SETS[context]
        try:
            return builder(text).transform(tree)
        except VisitError as exc:  # a transformer failure: report the original
            raise exc.orig_exc from None

    def parse(self, text: str, context: Context | str | None = None) -> list[Frame]:
        """Frames of ``text``: the context's grammar set first, then the others.

        Raises:
            ParseError: no set accepts the text; the message marks the
                position (in the set tried first) where parsing failed.
        """
        if not isinstance(text, str):
            raise ParseError(f"text to parse must be a string, got {type(text).__name__}")
        ctx = Context.of(context)
        if not text.strip():
            raise ParseError("nothing to parse: say a command, e.g. 'go to the kitchen'", text, 0)
        if len(text) > MAX_LENGTH:
            raise ParseError(f"utterance too long ({len(text)} characters, at most {MAX_LENGTH})", text, MAX_LENGTH)
        order = [ctx] if ctx else []
        order += [c for c in Context if c is not ctx]
        errors: list[tuple[Context, UnexpectedInput]] = []
        for c in order:
            try:
                frames = self.parse_in(text, c)
            except UnexpectedInput as exc:
                errors.append((c, exc))
                continue
            if frames:
                return frames
        raise _parse_error(text, errors)


def _parse_error(text: str, errors: list[tuple[Context, UnexpectedInput]]) -> ParseError:
    # report the set that read furthest (ties: the one tried first)
    context, exc = max(errors, key=lambda ce: _position(ce[1], text))
    pos = _position(exc, text)
    one_line = text.replace("\n", " ").replace("\r", " ")
    caret = one_line[max(0, pos - 30): pos + 30]
    marker = " " * (min(pos, 30)) + "^"
    if isinstance(exc, UnexpectedEOF) or pos >= len(text):
        what = "the command ends too early"
    elif isinstance(exc, UnexpectedCharacters):
        what = f"unexpected character {text[pos]!r}"
    elif isinstance(exc, UnexpectedToken):
        what = f"unexpected word {exc.token.value!r}"
    else:  # pragma: no cover - lark has no other UnexpectedInput
        what = "unexpected input"
    message = (f"cannot understand {one_line!r}: {what} at character {pos + 1} "
               f"(read furthest by the {context.value} grammar): {caret} | {marker}")
    return ParseError(message, text, pos)


def _position(exc: UnexpectedInput, text: str) -> int:
    pos = getattr(exc, "pos_in_stream", None)
    if isinstance(exc, UnexpectedEOF) or pos is None or pos < 0:
        return len(text)
    return pos


_default: Parser | None = None


def default_parser() -> Parser:
    """The process-wide parser (built on first use)."""
    global _default
    if _default is None:
        _default = Parser()
    return _default


def parse(text: str, context: Context | str | None = None) -> list[Frame]:
    """Frames of ``text`` with the process-wide :class:`Parser` (see :meth:`Parser.parse`)."""
    return default_parser().parse(text, context)
