"""Contextual grammar sets: text -> frames.

As in the paper, the grammars are grouped in sets loaded by the robot's
context: motion commands, categorization (tagging) statements,
confirmations.  The current context's set is tried first; with no context,
or when it refuses the text, every other set is tried, so a command is never
refused only for being said in the wrong state.

Real speech often puts a statement before the command ("i 'm tired, switch
off the light"; "i need my watch, find it").  When no set accepts the whole
utterance, it is read as a *lead-in clause* followed by a command: the
longest tail that is a whole command or statement, provided what comes before
it reads as a clause said first (it begins with a subject such as "i", "we",
"my", "the", "it", after at most one word of address) and the tail does not
continue an infinitive or a negation ("i want to go to sleep, ..." does not
command "go to sleep"; "do n't go ..." never commands "go").

The lexicon is open: nouns, adjectives and names are any word, so a label
learnt at run time ("this is the robotics lab") parses at once with no
rebuild; the KB's ``label/2`` facts decide later, at grounding, what a phrase
refers to.

Examples:
    >>> [f.to_json() for f in parse("go to the phd room")]
    [{'frame': 'MOTION', 'lexical_unit': 'go', 'elements': {'GOAL': 'to the phd room'}}]
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import os
import pickle
import re
import tempfile
import threading
import types
from pathlib import Path

import lark as lark_module
from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError
from lark.parsers import lalr_analysis

from grammars.frames import (
    CategorizationFrames,
    ConfirmationFrames,
    Frame,
    FrameBuilder,
    FrameName,
    MotionFrames,
    ParseError,
)
from grammars.fallback import propose as _propose
from grammars.leadin import ends_a_statement, holds_a_command, located_lead_in
from grammars.repair import without_repeats
from grammars.question_frames import QuestionFrames
from grammars.words import Context, split_clitics

__all__ = ["Context", "Parser", "parse", "propose", "default_parser", "split_clitics", "MAX_LENGTH",
           "LEAD_IN_SUBJECTS", "build_grammar", "grammar_cache_dir"]

#: longest utterance accepted, in characters (a spoken command is far shorter)
MAX_LENGTH = 1000
#: longest lead-in clause tried before a command, in words after its subject
#: ("there 's a wristwatch on the couch side table | can you bring it to me" has 8)
MAX_LEAD_IN_WORDS = 16

_HERE = Path(__file__).resolve().parent

#: the words a lead-in clause begins with (its subject): "i need my watch, find it"
LEAD_IN_SUBJECTS = frozenset(
    "i i'm im i'd i've we we're we'd we've my our it it's its the this that there these those "
    "there's you're".split()
)
#: a tail right after one of these words continues the lead-in, it is no command:
#: "i want to | go to sleep", "do n't | go there", "if | ..."
_NOT_BEFORE_COMMAND = frozenset(
    "to not n't never don't dont won't cannot can't if when whether before after until unless "
    "and or but where what which who whom whose how why".split()
)
_WORD = re.compile(r"[^\s,.;:!?]+")


_LEAD_IN_TEXT = re.compile(r"^[\w\s',.;:!?-]*$")


#: the files of each grammar set (concatenated in this order) and its Transformer
_SETS: dict[Context, tuple[tuple[str, ...], type[FrameBuilder]]] = {
    Context.MOTION: (("common.lark", "manipulation.lark", "motion.lark"), MotionFrames),
    Context.CATEGORIZATION: (("common.lark", "categorization.lark"), CategorizationFrames),
    Context.CONFIRMATION: (("common.lark", "confirmation.lark"), ConfirmationFrames),
    Context.QUESTION: (("common.lark", "question.lark"), QuestionFrames),
}

#: how a question starts ("where is ...", "is there ...", "can you tell me ...", "do you
#: know ..."): such text, or text ending with "?", is tried with the question set first,
#: other text with it last
_QUESTION_START = re.compile(
    r"^\W*(?:(?:robot|hey|hi|so|ok|okay|um|uh|well|and|sorry|excuse\s+me)\b[\s,]*)*"
    r"(?:where|whereabouts|wheres|wher|what|what's|whats|wat|which|who|how|is|are|does|do|list|name|any\s+idea"
    r"|(?:in|inside)\s+(?:which|what)"
    r"|got\s+(?:any|a|an)|have\s+(?:we|you)\s+got"
    r"|(?:(?:can|could|would|will)\s+you\s+)?(?:tell|show)\s+(?:me|us)|i\s+wonder|i'?d\s+like\s+to\s+know)\b",
    re.IGNORECASE)


def _question_order(text: str, order: list[Context]) -> list[Context]:
    """``order`` with the question set first for text that reads as a question, else last.

    Right after a robot question (the confirmation set first) an answer still comes first.
    """
    rest = [c for c in order if c is not Context.QUESTION]
    asks = text.rstrip().endswith("?") or _QUESTION_START.match(text) is not None
    if not asks:
        return rest + [Context.QUESTION]
    if rest and rest[0] is Context.CONFIRMATION:
        return rest[:1] + [Context.QUESTION] + rest[1:]
    return [Context.QUESTION] + rest


def _grammar_text(files: tuple[str, ...]) -> str:
    return "\n".join((_HERE / name).read_text(encoding="utf-8") for name in files)


#: how every grammar set is built (LALR, contextual lexer, positions kept for the spans)
_LARK_OPTIONS = {"parser": "lalr", "lexer": "contextual", "propagate_positions": True, "maybe_placeholders": False}


def grammar_cache_dir() -> Path | None:
    """Where built parsers are kept between runs, or None when caching is off.

    ``$SEMMAP_CACHE_DIR``, else ``$XDG_CACHE_HOME/semmap``, else ``~/.cache/semmap``;
    ``SEMMAP_NO_GRAMMAR_CACHE=1`` turns the cache off.
    """
    if os.environ.get("SEMMAP_NO_GRAMMAR_CACHE") == "1":
        return None
    if os.environ.get("SEMMAP_CACHE_DIR"):
        return Path(os.environ["SEMMAP_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "semmap"


class _ParserPickler(pickle.Pickler):
    """Pickles a whole built :class:`Lark` object: modules by name, and the LALR
    table's Shift/Reduce markers as the very objects Lark compares them to with ``is``."""

    def reducer_override(self, obj):
        if isinstance(obj, types.ModuleType):
            return importlib.import_module, (obj.__name__,)
        if obj is lalr_analysis.Shift or obj is lalr_analysis.Reduce:
            return getattr, (lalr_analysis, obj.name)
        return NotImplemented


#: bumped when the cache files' format changes (part of their name)
_CACHE_FORMAT = 2


def build_grammar(text: str) -> Lark:
    """The LALR parser of a grammar text, loaded from the cache when it was built before.

    Building the motion set's tables takes seconds.  The cache keeps the whole built
    parser object pickled (loading it takes a third of the time Lark's own
    ``save``/``load`` takes, which rebuilds the table and the lexers in Python), so
    ``semmap parse`` and ``semmap run`` start quickly.  The cache file is named by a hash
    of the grammar text, the options, the cache format and Lark's version (a changed
    grammar never loads stale tables), written atomically, and loaded only if it belongs
    to this user and nobody else can write it (it is a pickle).  A cache that cannot be
    read or written is ignored: the parser is built as without one.
    """
    folder = grammar_cache_dir()
    if folder is None:
        return Lark(text, **_LARK_OPTIONS)
    key = hashlib.sha256(f"{lark_module.__version__}\n{_CACHE_FORMAT}\n{sorted(_LARK_OPTIONS.items())}\n{text}"
                         .encode()).hexdigest()
    path = folder / f"grammar-{key[:32]}.pickle"
    try:
        st = path.stat()
        if st.st_uid == os.getuid() and not st.st_mode & 0o022:
            with path.open("rb") as f:
                loaded = pickle.load(f)
            if isinstance(loaded, lark_module.Lark):
                return loaded
    except Exception:  # noqa: BLE001 - a missing, damaged or foreign cache file: build anew
        pass
    try:
        built = Lark(text, **_LARK_OPTIONS)
    except UnexpectedInput as exc:
        # a mistake in a .lark file, not in what the user said: never let the parse loop take it
        # for an utterance this grammar set does not accept
        raise RuntimeError(f"a grammar file does not read as a Lark grammar: {exc}") from None
    tmp = None
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".grammar-", suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            _ParserPickler(f, protocol=pickle.HIGHEST_PROTOCOL).dump(built)
        os.replace(tmp, path)
        tmp = None
    except (OSError, pickle.PicklingError, RecursionError, TypeError, AttributeError):
        pass  # a read-only home (or an object pickle cannot take): no cache, the parser still works
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
    return built


#: most alternative readings :func:`_reread_keywords_as_words` tries before giving up
MAX_REREADS = 32
_OPEN_WORD = re.compile(r"[^\W_]+(?:-[^\W_]+)*")
#: words never reread as nouns: "find the bottle and water the plant" keeps its "and"
_NEVER_NOUNS = frozenset("the a an and or then but".split())


def _reread_keywords_as_words(lark: Lark, text: str) -> "object | None":
    """The parse tree of ``text`` when some keyword is read as a plain word instead, or None.

    The contextual lexer makes a word a keyword wherever the grammar can take
    that keyword, and never looks back: in "search the living room for the
    remote control" the verb "control" may start a next command, so it is
    lexed as a verb and the parse fails at the end; in "take the corn can on
    the table" "can" is read as the modal of "can you".  This reparse keeps a
    choice point at every keyword the grammar could also take as an open-class
    word, and on failure resumes from the latest one with the word read as a
    noun (depth first, at most :data:`MAX_REREADS` resumptions).  It runs only
    when the ordinary parse has failed, so it never changes a reading the
    grammar gives directly.
    """
    interactive = lark.parse_interactive(text)
    lexers = interactive.lexer_thread.lexer.lexers
    choices: list[tuple[object, Token]] = []
    rereads = 0
    pending: Token | None = None
    while True:
        try:
            if pending is None:
                try:
                    token = lexers[interactive.parser_state.position].next_token(
                        interactive.lexer_thread.state, interactive.parser_state)
                except EOFError:
                    return interactive.feed_eof(interactive.lexer_thread.state.last_token)
                if (token.type not in ("WORD", "NAME") and "WORD" in interactive.choices()
                        and _OPEN_WORD.fullmatch(token.value) and token.value.lower() not in _NEVER_NOUNS):
                    # a deep copy: Lark reuses an inlined child's list as its parent's, so a shallow copy
                    # of the value stack would see the failed reading's words
                    choices.append((interactive.copy(deepcopy_values=True), Token.new_borrow_pos("WORD", token.value, token)))
            else:
                token, pending = pending, None
            interactive.feed_token(token)
            interactive.lexer_thread.state.last_token = token
        except UnexpectedInput:
            if not choices or rereads >= MAX_REREADS:
                return None
            rereads += 1
            interactive, pending = choices.pop()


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
                    lark = build_grammar(_grammar_text(files))
                    self._lark[context] = lark
        return lark

    def parse_in(self, text: str, context: Context) -> list[Frame]:
        """Frames of ``text`` in one grammar set; raises lark's UnexpectedInput.

        Clitics typed against their word are split first (:func:`split_clitics`);
        spans, and the position of a failure, are in ``text`` itself.
        """
        split, offsets = split_clitics(text)
        lark = self.grammar(context)
        try:
            tree = lark.parse(split)
        except UnexpectedInput as exc:
            tree = _reread_keywords_as_words(lark, split)
            if tree is None:
                if offsets is not None and isinstance(exc.pos_in_stream, int) and 0 <= exc.pos_in_stream < len(offsets):
                    exc.pos_in_stream = offsets[exc.pos_in_stream]
                raise
        _, builder = _SETS[context]
        try:
            return builder(text, offsets).transform(tree)
        except VisitError as exc:  # a transformer failure: report the original
            raise exc.orig_exc from None

    def parse(self, text: str, context: Context | str | None = None, *, fallback: bool = False) -> list[Frame]:
        """Frames of ``text``: the context's grammar set first, then the others.

        Args:
            text: the utterance.
            context: the grammar set to try first (None: commands, answers, statements).
            fallback: when no set accepts the text, return the frames
                :mod:`grammars.fallback` proposes (each ``proposed``: to be
                confirmed by the user before the robot acts) instead of raising.

        Raises:
            ParseError: no set accepts the text (and, with ``fallback``, there
                is no proposal); the message marks the position (in the set
                tried first) where parsing failed.
        """
        try:
            return self._parse(text, context)
        except ParseError:
            if not fallback:
                raise
            proposal = self.propose(text)
            if proposal:
                return proposal
            raise

    def propose(self, text: str) -> list[Frame]:
        """The fallback's frames for ``text`` (each ``proposed``), or [] (see :mod:`grammars.fallback`)."""
        if not isinstance(text, str) or len(text) > MAX_LENGTH:
            return []
        return _propose(text, self)

    def _parse(self, text: str, context: Context | str | None) -> list[Frame]:
        if not isinstance(text, str):
            raise ParseError(f"text to parse must be a string, got {type(text).__name__}")
        ctx = Context.of(context)
        if not text.strip():
            raise ParseError("nothing to parse: say a command, e.g. 'go to the kitchen'", text, 0)
        if len(text) > MAX_LENGTH:
            raise ParseError(f"utterance too long ({len(text)} characters, at most {MAX_LENGTH})", text, MAX_LENGTH)
        order = [ctx] if ctx else []
        order += [c for c in Context if c is not ctx]
        order = _question_order(text, order)
        errors: list[tuple[Context, UnexpectedInput]] = []
        deferred: list[Frame] = []
        for c in order:
            try:
                frames = self.parse_in(text, c)
            except UnexpectedInput as exc:
                errors.append((c, exc))
                continue
            if not frames:
                continue
            if c is Context.CONFIRMATION and ctx is not Context.CONFIRMATION and _more_than_an_answer(frames):
                # "that's the fridge" out of a question is a statement first, an answer second
                deferred = deferred or frames
                continue
            if c is Context.CATEGORIZATION:
                if _about_a_person(frames) or _asks(frames):
                    continue  # "we are hungry ...": a lead-in; "where is ...": a question no rule took
                if _crosses_a_clause(frames):
                    # "it's dark in here, turn on the light": a lead-in, then a command
                    command = self.after_lead_in(text, (Context.MOTION,))
                    if command:
                        return command
                if holds_a_command(self, frames):
                    # "my phone is on the bed bring it here": a statement, then a command
                    command = self.after_lead_in(text, (Context.MOTION,), located_first=True)
                    if command:
                        return command
            return frames
        if deferred:
            return deferred
        frames = self.after_lead_in(text)
        if frames:
            return frames
        repaired = without_repeats(text)
        if repaired != text:
            # "go to the the kitchen": a word said twice, read once (grammars/repair.py)
            try:
                frames = self._parse(repaired, context)
            except ParseError:
                pass
            else:
                frames[:] = [dataclasses.replace(f, text=text) for f in frames]
                return frames
        raise _parse_error(text, errors)

    def after_lead_in(self, text: str, sets: tuple[Context, ...] = (Context.MOTION, Context.CATEGORIZATION),
                      *, located_first: bool = False) -> list[Frame]:
        """Frames of the command that follows a lead-in clause, or [] if there is none.

        Only the command and statement sets are tried on the tail (an answer
        is never read out of a longer utterance).  A lead-in that says where
        a thing is ("my phone is on the bed") keeps its BEING_LOCATED frames,
        before the command's, as HuRIC annotates it; with ``located_first``
        only a lead-in that is a statement is accepted.

        Examples:
            >>> [f.name.value for f in default_parser().after_lead_in("i 'm tired switch off the light")]
            ['CHANGE_OPERATIONAL_STATE']
        """
        words = [(m.start(), m.group().lower()) for m in _WORD.finditer(text)]
        if len(words) < 3 or not _LEAD_IN_TEXT.match(text):
            return []
        subject = next((i for i, (_, w) in enumerate(words[:2]) if w in LEAD_IN_SUBJECTS), None)
        if subject is None:
            return []
        # the clause needs its subject and at least one word after it
        for k in range(subject + 2, min(len(words), subject + 2 + MAX_LEAD_IN_WORDS)):
            if words[k - 1][1] in _NOT_BEFORE_COMMAND:
                continue
            tail = text[words[k][0]:]
            for c in sets:
                try:
                    frames = self.parse_in(tail, c)
                except UnexpectedInput:
                    continue
                if c is Context.CATEGORIZATION and _about_a_person(frames):
                    continue
                if not frames:
                    continue
                lead = located_lead_in(self, text[:words[k][0]])
                if located_first and not ends_a_statement(self, text[:words[k][0]], words[k][1], lead):
                    break
                return [Frame(f.name, f.elements, f.lexical_unit, text) for f in (lead or []) + frames]
        return []


#: subjects that name people: "we are hungry" says nothing about the place
_PERSONS = frozenset("i we you he she they i'm we're you're".split())


_WH_WORDS = frozenset("where what which who whom whose how why when".split())


def _asks(frames: list[Frame]) -> bool:
    """True if a statement's first frame is said about a wh-word ("where is the nearest window
    to the lab" read as CATEGORIZATION with ITEM "where"): a question, never a statement."""
    f = frames[0] if frames else None
    words = (f.elements[0][1] if f is not None and f.elements else "").lower().split()
    return f is not None and not f.question and bool(words) and words[0] in _WH_WORDS


def _about_a_person(frames: list[Frame]) -> bool:
    """True if a CATEGORIZATION's ITEM is a personal pronoun (or starts with one).

    People are not tagged as places ("we are hungry"), though they may be
    located ("i am in the kitchen" stays a BEING_LOCATED).
    """
    for f in frames:
        if f.name is not FrameName.CATEGORIZATION:
            continue
        words = (f.get("ITEM") or "").lower().split()
        if words and words[0] in _PERSONS:
            return True
    return False


def _more_than_an_answer(frames: list[Frame]) -> bool:
    """True if a CONFIRMATION says more than yes or no, or says no yes or no at all."""
    return any(f.name is FrameName.CONFIRMATION and set(f.element_names) != {"ANSWER"} for f in frames)


_CLAUSE_BREAK = re.compile(r"[,;.!?]")


def _crosses_a_clause(frames: list[Frame]) -> bool:
    """True if a CATEGORIZATION's CATEGORY runs over a comma or a full stop."""
    return any(f.name is FrameName.CATEGORIZATION and _CLAUSE_BREAK.search(f.get("CATEGORY") or "")
               for f in frames)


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
    if isinstance(exc, UnexpectedEOF) or pos is None or pos < 0 or (
            isinstance(exc, UnexpectedToken) and exc.token.type == "$END"):
        return len(text)
    return pos


_default: Parser | None = None


def default_parser() -> Parser:
    """The process-wide parser (built on first use)."""
    global _default
    if _default is None:
        _default = Parser()
    return _default


def parse(text: str, context: Context | str | None = None, *, fallback: bool = False) -> list[Frame]:
    """Frames of ``text`` with the process-wide :class:`Parser` (see :meth:`Parser.parse`)."""
    return default_parser().parse(text, context, fallback=fallback)


def propose(text: str) -> list[Frame]:
    """The fallback's proposed frames for ``text`` with the process-wide :class:`Parser`."""
    return default_parser().propose(text)
