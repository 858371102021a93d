"""The one SWI-Prolog engine of the process, reached through its C API.

pyswip starts the engine; this module talks to its C API directly, so that a
ground query such as ``position(obj777, P)`` costs a handful of C calls rather
than the parse-and-convert of ``Prolog.query``: through the C accelerator
``kb._fastkb`` (kb/_fastkb.c) when it was built, otherwise through ctypes
(the same semantics; tests/kb/test_engine.py checks that both agree).  Everything that
touches the engine goes through :data:`ENGINE`, which serialises calls with a
lock and attaches a Prolog engine to each Python thread that uses it.

Only kb/store.py should need this module.
"""

from __future__ import annotations

import ctypes
import re
import threading
from ctypes import POINTER, byref, c_char_p, c_double, c_int, c_int64, c_size_t, c_void_p
from pathlib import Path
from typing import Any, Iterator

from kb.errors import KBError

_MAX_DIGITS = 4300
"""The longest integer an answer may hold (Python's default limit on int(str))."""


def _too_long(digits: int) -> KBError:
    return KBError(f"an answer holds an integer of {digits} digits, more than the {_MAX_DIGITS} semmap reads "
                   "back: ask for part of it (e.g. its digits with number_codes/2 and length/2) instead")
from kb.terms import Compound, String, Var, to_text

__all__ = ["Engine", "ENGINE", "PrologException", "get_engine"]

# SWI-Prolog.h constants (version 9)
_PL_VARIABLE, _PL_ATOM, _PL_INTEGER, _PL_RATIONAL, _PL_FLOAT, _PL_STRING, _PL_TERM = 1, 2, 3, 4, 5, 6, 7
_PL_NIL, _PL_BLOB, _PL_LIST_PAIR, _PL_DICT = 8, 9, 10, 44
_PL_Q_NODEBUG, _PL_Q_CATCH_EXCEPTION, _PL_Q_EXT_STATUS = 0x04, 0x08, 0x40
_PL_S_EXCEPTION, _PL_S_FALSE, _PL_S_TRUE, _PL_S_LAST = -1, 0, 1, 2
_FLAGS = _PL_Q_NODEBUG | _PL_Q_CATCH_EXCEPTION | _PL_Q_EXT_STATUS
_CVT_ATOM, _CVT_STRING, _CVT_WRITEQ, _CVT_WRITE_CANONICAL = 0x1, 0x2, 0x200, 0x100
_BUF_STACK, _REP_UTF8 = 0x10000, 0x100000
_PL_ATOM_FLAG, _PL_STRING_FLAG = 2, 6  # PL_put_chars types

_KB_DIR = Path(__file__).resolve().parent

# Control constructs are run through call/1 rather than looked up as predicates.
_CONTROL = {(",", 2), (";", 2), ("->", 2), ("*->", 2), ("\\+", 1), ("call", 1)}


_CANONICAL_FLAGS = 0x100 | 0x10000 | 0x100000  # CVT_WRITE_CANONICAL | BUF_STACK | REP_UTF8
_FLAT = re.compile(rb"([a-z][A-Za-z0-9_]*)\(([-+.eA-Za-z0-9_,]*)\)")
_NUMBER_START = frozenset(b"-0123456789")
_PLAIN_ATOM = re.compile(rb"[a-z][A-Za-z0-9_]*")


def _read_flat(text: bytes) -> Compound | None:
    """``f(1.5,-2,abc)`` -> Compound; None when the text is anything richer."""
    m = _FLAT.fullmatch(text)
    if m is None:
        return None
    args: list[Any] = []
    for part in m.group(2).split(b","):
        if not part:
            return None
        if part[0] in _NUMBER_START:
            try:
                args.append(float(part) if (b"." in part or b"e" in part) else int(part))
            except ValueError:  # 1.0Inf, 1.5NaN, 0'c, 0x1F ...: let the walker read it
                return None
            if b"Inf" in part or b"NaN" in part:
                return None
        elif _PLAIN_ATOM.fullmatch(part):
            args.append(part.decode())
        else:
            return None
    return Compound(m.group(1).decode(), tuple(args))


class PrologException(Exception):
    """A Prolog exception caught at the C boundary; ``message`` is Prolog's text."""

    def __init__(self, message: str, term_text: str):
        super().__init__(message)
        self.message = message
        self.term_text = term_text


def _bind(lib: ctypes.CDLL, name: str, restype: Any, *argtypes: Any) -> Any:
    fn = getattr(lib, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


class Engine:
    """The process's Prolog engine: term building, queries, and the lock."""

    def __init__(self) -> None:
        import pyswip  # noqa: F401  (starts the engine)
        from pyswip import core

        # A CDLL of our own over the same library: setting argtypes on
        # pyswip's function objects would change them for pyswip too.
        lib = ctypes.CDLL(core._lib._name, handle=core._lib._handle)
        u = c_size_t  # term_t, atom_t, functor_t, module_t, predicate_t, qid_t, fid_t
        self.lock = threading.RLock()
        self._local = threading.local()
        self._new_term_refs = _bind(lib, "PL_new_term_refs", u, c_int)
        self._new_term_ref = _bind(lib, "PL_new_term_ref", u)
        self._new_atom = _bind(lib, "PL_new_atom_mbchars", u, c_int, c_size_t, c_char_p)
        self._register_atom = _bind(lib, "PL_register_atom", None, u)
        self._new_functor = _bind(lib, "PL_new_functor_sz", u, u, c_size_t)
        self._new_module = _bind(lib, "PL_new_module", u, u)
        self._pred = _bind(lib, "PL_pred", u, u, u)
        self._put_atom = _bind(lib, "PL_put_atom", c_int, u, u)
        self._put_chars = _bind(lib, "PL_put_chars", c_int, u, c_int, c_size_t, c_char_p)
        self._put_float = _bind(lib, "PL_put_float", c_int, u, c_double)
        self._put_int64 = _bind(lib, "PL_put_int64", c_int, u, c_int64)
        self._put_nil = _bind(lib, "PL_put_nil", c_int, u)
        self._put_term = _bind(lib, "PL_put_term", c_int, u, u)
        self._put_variable = _bind(lib, "PL_put_variable", c_int, u)
        self._put_from_chars = _bind(lib, "PL_put_term_from_chars", c_int, u, c_int, c_size_t, c_char_p)
        self._cons_functor_v = _bind(lib, "PL_cons_functor_v", c_int, u, u, u)
        self._cons_list = _bind(lib, "PL_cons_list", c_int, u, u, u)
        self._term_type = _bind(lib, "PL_term_type", c_int, u)
        self._get_atom = _bind(lib, "PL_get_atom", c_int, u, POINTER(u))
        self._get_nchars = _bind(lib, "PL_get_nchars", c_int, u, POINTER(c_size_t), POINTER(c_char_p), ctypes.c_uint)
        self._get_float = _bind(lib, "PL_get_float", c_int, u, POINTER(c_double))
        self._get_int64 = _bind(lib, "PL_get_int64", c_int, u, POINTER(c_int64))
        self._get_name_arity = _bind(lib, "PL_get_name_arity_sz", c_int, u, POINTER(u), POINTER(c_size_t))
        self._get_arg = _bind(lib, "PL_get_arg_sz", c_int, c_size_t, u, u)
        self._get_list = _bind(lib, "PL_get_list", c_int, u, u, u)
        self._atom_nchars = _bind(lib, "PL_atom_mbchars", c_int, u, POINTER(c_size_t), POINTER(c_char_p), ctypes.c_uint)
        self._open_query = _bind(lib, "PL_open_query", u, u, c_int, u, u)
        self._next_solution = _bind(lib, "PL_next_solution", c_int, u)
        self._cut_query = _bind(lib, "PL_cut_query", c_int, u)
        self._close_query = _bind(lib, "PL_close_query", c_int, u)
        self._exception = _bind(lib, "PL_exception", u, u)
        self._open_frame = _bind(lib, "PL_open_foreign_frame", u)
        self._discard_frame = _bind(lib, "PL_discard_foreign_frame", None, u)
        self._thread_self = _bind(lib, "PL_thread_self", c_int)
        self._thread_attach = _bind(lib, "PL_thread_attach_engine", c_int, c_void_p)
        self._thread_destroy = _bind(lib, "PL_thread_destroy_engine", c_int)
        self._call = _bind(lib, "PL_call", c_int, u, u)
        self._mark_strings = _bind(lib, "PL_mark_string_buffers", None, POINTER(c_size_t))
        self._release_strings = _bind(lib, "PL_release_string_buffers_from_mark", None, c_size_t)
        self._strings_mark = c_size_t()
        self._strings_mark_ptr = byref(self._strings_mark)
        self._atoms: dict[str, int] = {}
        self._atom_text: dict[int, str] = {}
        self._functors: dict[tuple[str, int], int] = {}
        self._modules: dict[str, int] = {}
        self._preds: dict[tuple[int, str, int], int] = {}
        self._len = c_size_t()
        self._chars = c_char_p()
        self._atom_ref = c_size_t()
        self._float = c_double()
        self._int = c_int64()
        self._arity = c_size_t()
        self._atom_ptr, self._arity_ptr, self._float_ptr = byref(self._atom_ref), byref(self._arity), byref(self._float)
        self._len_ptr, self._chars_ptr = byref(self._len), byref(self._chars)
        self._fast = None
        with self.lock:
            self.run("consult", str(_KB_DIR / "world.pl"), module="user")
            self.run("consult", str(_KB_DIR / "kbapi.pl"), module="user")
        self._fast = _load_fast(lib)

    # -- handles -----------------------------------------------------------
    def atom(self, text: str) -> int:
        """The (registered, so never recycled) atom handle of ``text``."""
        a = self._atoms.get(text)
        if a is None:
            data = text.encode("utf-8", "surrogatepass")
            a = self._new_atom(_REP_UTF8, len(data), data)
            self._atoms[text] = a
            self._atom_text[a] = text
        return a

    def functor(self, name: str, arity: int) -> int:
        key = (name, arity)
        f = self._functors.get(key)
        if f is None:
            f = self._new_functor(self.atom(name), arity)
            self._functors[key] = f
        return f

    def module(self, name: str) -> int:
        m = self._modules.get(name)
        if m is None:
            m = self._new_module(self.atom(name))
            self._modules[name] = m
        return m

    def predicate(self, module: int, name: str, arity: int) -> int:
        key = (module, name, arity)
        p = self._preds.get(key)
        if p is None:
            p = self._pred(self.functor(name, arity), module)
            self._preds[key] = p
        return p

    def attach(self) -> None:
        """Give the calling Python thread a Prolog engine (once)."""
        # Remembered in a thread-local (which dies with its thread), never by
        # thread ident: Python reuses idents, and a Prolog engine dies with
        # its thread.
        if self._thread_self() == -1:
            if self._thread_attach(None) < 0:
                raise KBError("could not attach a Prolog engine to this thread")
            # Dropped with the thread's locals as the thread ends, in that thread:
            # its Prolog engine goes with it.
            self._local.guard = _EngineGuard(self._thread_destroy)
        self._local.attached = True

    # -- Python -> Prolog ---------------------------------------------------
    def put(self, t: int, value: Any, variables: dict[str, int]) -> None:
        """Put the Prolog term for ``value`` into term reference ``t``."""
        if isinstance(value, str):
            self._put_atom(t, self.atom(value))
        elif isinstance(value, bool):
            self._put_atom(t, self.atom("true" if value else "false"))
        elif isinstance(value, int):
            if -(2**63) <= value < 2**63:
                self._put_int64(t, value)
            else:
                data = str(value).encode()
                self._put_from_chars(t, _REP_UTF8, len(data), data)
        elif isinstance(value, float):
            self._put_float(t, value)
        elif isinstance(value, Compound):
            n = len(value.args)
            a0 = self._new_term_refs(n)
            for i, arg in enumerate(value.args):
                self.put(a0 + i, arg, variables)
            if not self._cons_functor_v(t, self.functor(value.functor, n), a0):
                raise KBError(f"cannot build term {value.functor}/{n}")
        elif isinstance(value, Var):
            if value.name == "_":
                self._put_variable(t)
            else:
                ref = variables.get(value.name)
                if ref is None:
                    self._put_variable(t)
                    ref = self._new_term_ref()
                    self._put_term(ref, t)
                    variables[value.name] = ref
                else:
                    self._put_term(t, ref)
        elif isinstance(value, (list, tuple)):
            self._put_nil(t)
            if value:
                head = self._new_term_ref()
                for item in reversed(value):
                    self.put(head, item, variables)
                    self._cons_list(t, head, t)
        elif isinstance(value, String):
            data = value.value.encode("utf-8", "surrogatepass")
            self._put_chars(t, _PL_STRING_FLAG | _REP_UTF8, len(data), data)
        elif isinstance(value, dict):
            self.put(t, [Compound("-", (k, v)) for k, v in value.items()], variables)
        elif hasattr(value, "item") and callable(value.item):
            self.put(t, value.item(), variables)
        else:
            raise KBError(f"cannot turn {type(value).__name__} into a Prolog term: {value!r}")

    # -- Prolog -> Python ---------------------------------------------------
    def _text(self, t: int) -> str:
        if not self._get_nchars(t, byref(self._len), byref(self._chars),
                                _CVT_ATOM | _CVT_STRING | _BUF_STACK | _REP_UTF8):
            raise KBError("cannot read text from a Prolog term")
        return ctypes.string_at(self._chars, self._len.value).decode("utf-8", "surrogatepass")

    def get(self, t: int) -> Any:
        """The Python value of the Prolog term in ``t``."""
        kind = self._term_type(t)
        if kind == _PL_ATOM:
            self._get_atom(t, self._atom_ptr)
            a = self._atom_ref.value
            text = self._atom_text.get(a)
            if text is None:
                text = self._text(t)
                self._register_atom(a)
                self._atom_text[a] = text
                self._atoms.setdefault(text, a)
            return text
        if kind == _PL_FLOAT:
            self._get_float(t, byref(self._float))
            return self._float.value
        if kind == _PL_INTEGER:
            if self._get_int64(t, byref(self._int)):
                return self._int.value
            digits = self.write(t)
            if len(digits.lstrip("-")) > _MAX_DIGITS:
                raise _too_long(len(digits.lstrip("-")))
            return int(digits)
        if kind == _PL_TERM:
            # Flat compounds of numbers and plain atoms (poses, sizes, the bulk of
            # answers) are read from their canonical text in one C call; anything
            # else is walked argument by argument.
            if self._get_nchars(t, self._len_ptr, self._chars_ptr, _CANONICAL_FLAGS):
                flat = _read_flat(ctypes.string_at(self._chars, self._len.value))
                if flat is not None:
                    return flat
            self._get_name_arity(t, self._atom_ptr, self._arity_ptr)
            name_atom, arity = self._atom_ref.value, self._arity.value
            name = self._atom_text.get(name_atom)
            if name is None:
                name = self._atom_name(name_atom)
            arg = self._new_term_ref()
            args = []
            get_arg, term_type, get_float, fptr, fval = (
                self._get_arg, self._term_type, self._get_float, self._float_ptr, self._float)
            for i in range(1, arity + 1):
                get_arg(i, t, arg)
                if term_type(arg) == _PL_FLOAT:  # the common case (poses, sizes), inlined
                    get_float(arg, fptr)
                    args.append(fval.value)
                else:
                    args.append(self.get(arg))
            return Compound(name, tuple(args))
        if kind == _PL_LIST_PAIR:
            out = []
            head, tail = self._new_term_ref(), self._new_term_ref()
            self._put_term(tail, t)
            while self._get_list(tail, head, tail):
                out.append(self.get(head))
            if self._term_type(tail) != _PL_NIL:  # a partial list: keep its tail
                out.append(Compound("|", (self.get(tail),)))
            return out
        if kind == _PL_NIL:
            return []
        if kind == _PL_STRING:
            return String(self._text(t))
        if kind == _PL_VARIABLE:
            return Var("_")
        if kind == _PL_RATIONAL:
            return self.write(t)
        return String(self.write(t))

    def _atom_name(self, a: int) -> str:
        if not self._atom_nchars(a, byref(self._len), byref(self._chars), _REP_UTF8):
            raise KBError("cannot read an atom name")
        text = ctypes.string_at(self._chars, self._len.value).decode("utf-8", "surrogatepass")
        self._register_atom(a)
        self._atom_text[a] = text
        return text

    def write(self, t: int) -> str:
        """``writeq`` text of the term in ``t``."""
        if not self._get_nchars(t, byref(self._len), byref(self._chars),
                                _CVT_WRITEQ | _BUF_STACK | _REP_UTF8):
            raise KBError("cannot write a Prolog term")
        return ctypes.string_at(self._chars, self._len.value).decode("utf-8", "surrogatepass")

    # -- running goals ----------------------------------------------------
    def _prepare(self, module: str, goal: Any, variables: dict[str, int]) -> tuple[int, int, int]:
        """Build ``goal``'s arguments; (module handle, predicate, first argument)."""
        mod = self._modules.get(module) or self.module(module)
        if type(goal) is Compound:
            args = goal.args
            n = len(args)
            pred = self._preds.get((mod, goal.functor, n))
            if pred is None:
                if (goal.functor, n) in _CONTROL:
                    return self._prepare_call(mod, goal, variables)
                pred = self.predicate(mod, goal.functor, n)
            a0 = self._new_term_refs(n)
            atoms = self._atoms
            for i, arg in enumerate(args):
                kind = type(arg)
                if kind is str:  # the common case, inlined: an atom
                    a = atoms.get(arg)
                    self._put_atom(a0 + i, a if a is not None else self.atom(arg))
                elif kind is Var and arg.name not in variables and arg.name != "_":
                    variables[arg.name] = a0 + i  # a fresh term ref is a fresh variable
                else:
                    self.put(a0 + i, arg, variables)
            return mod, pred, a0
        return self._prepare_call(mod, goal, variables)

    def _prepare_call(self, mod: int, goal: Any, variables: dict[str, int]) -> tuple[int, int, int]:
        if isinstance(goal, (Compound, str)):
            a0 = self._new_term_refs(1)
            self.put(a0, goal, variables)
            return mod, self._pred(self.functor("call", 1), mod), a0
        raise KBError(f"a goal must be an atom or a compound term, got {goal!r}")

    def _read(self, variables: dict[str, int], reader: Any) -> Any:
        # The texts read for one answer are released after it: a query with a
        # million answers would otherwise stack a million of them, which
        # SWI-Prolog ends with the fatal error "Too many stacked strings".
        self._mark_strings(self._strings_mark_ptr)
        mark = self._strings_mark.value
        try:
            if reader is None:
                return {name: self.get(ref) for name, ref in variables.items()}
            return reader(variables)
        finally:
            self._release_strings(mark)

    def solutions(self, module: str, goal: Any, limit: int | None = None,
                  reader: Any = None) -> list:
        """Run ``goal`` (a Python term) in ``module``; a list of answers.

        Each answer is ``reader(variables)`` where ``variables`` maps each
        variable name of the goal to its term reference; by default, a dict
        name -> Python value.  Raises :class:`PrologException`.
        """
        with self.lock:
            if not getattr(self._local, "attached", False):
                self.attach()
            if self._fast is not None and reader is None and type(goal) is Compound:
                answers = self._fast_solutions(module, goal, limit)
                if answers is not None:
                    return answers
            fid = self._open_frame()
            try:
                variables: dict[str, int] = {}
                mod, pred, a0 = self._prepare(module, goal, variables)
                qid = self._open_query(mod, _FLAGS, pred, a0)
                answers = []
                try:
                    while limit is None or len(answers) < limit:
                        status = self._step(qid)
                        if status == _PL_S_FALSE:
                            break
                        answers.append(self._read(variables, reader))
                        if status == _PL_S_LAST:
                            break
                finally:
                    self._cut_query(qid)
                return answers
            finally:
                self._discard_frame(fid)

    def _fast_solutions(self, module: str, goal: Compound, limit: int | None) -> list | None:
        """The C path (kb/_fastkb.c); None when it does not handle the goal's values."""
        mod = self._modules.get(module) or self.module(module)
        n = len(goal.args)
        pred = self._preds.get((mod, goal.functor, n))
        if pred is None:
            if (goal.functor, n) in _CONTROL:
                return None
            pred = self.predicate(mod, goal.functor, n)
        try:
            result = self._fast.query(mod, pred, goal.args, -1 if limit is None else limit)
        except ValueError as exc:  # the C path reads a big integer with int(str): Python's digit limit
            m = re.search(r"value has (\d+) digits", str(exc))
            if m is None:
                raise
            raise _too_long(int(m.group(1))) from None
        if type(result) is tuple:
            raise PrologException(result[1].replace("'$c_call_prolog'/0: ", ""), result[2])
        return result

    def _step(self, qid: int) -> int:
        """The next solution: PL_S_TRUE (more may follow), PL_S_LAST or PL_S_FALSE."""
        status = self._next_solution(qid)
        if status == _PL_S_EXCEPTION:
            raise self._prolog_exception(self._exception(qid))
        return status

    def iterate(self, module: str, goal: Any, reader: Any = None, guard: Any = None) -> Iterator[Any]:
        """Answers of ``goal`` one at a time, the query kept open in between.

        The engine stays locked by this thread until the generator is
        exhausted or closed: close it (``gen.close()``) when done.  A
        ``guard`` (:class:`kb.sandbox.GoalGuard`) is told when Prolog runs
        (``resume()``, with this thread's Prolog thread id) and when it stops
        (``pause()``): reading an answer counts as running.
        """
        with self.lock:
            if not getattr(self._local, "attached", False):
                self.attach()
            fid = self._open_frame()
            try:
                variables: dict[str, int] = {}
                mod, pred, a0 = self._prepare(module, goal, variables)
                qid = self._open_query(mod, _FLAGS, pred, a0)
                tid = self._thread_self()
                try:
                    status = _PL_S_TRUE
                    while status == _PL_S_TRUE:
                        if guard is not None:
                            guard.resume(tid)
                        try:
                            status = self._step(qid)
                            answer = self._read(variables, reader) if status != _PL_S_FALSE else None
                        finally:
                            if guard is not None:
                                guard.pause()
                        if status != _PL_S_FALSE:
                            yield answer
                finally:
                    self._cut_query(qid)
            finally:
                self._discard_frame(fid)

    def thread_id(self) -> int:
        """The Prolog thread id of the calling thread (attached on first use)."""
        if not getattr(self._local, "attached", False):
            self.attach()
        return self._thread_self()

    def signal_thread(self, thread_id: int, goal_text: str) -> bool:
        """Run ``goal_text`` in Prolog thread ``thread_id`` at its next safe point
        (``thread_signal/2``), from any Python thread and without the lock: how a
        running goal is stopped while its thread holds the engine.  False when the
        signal could not be sent (the thread is gone)."""
        # A Prolog engine of its own for this call only: a watchdog thread that
        # kept one would stop SWI-Prolog from cleaning up at exit.
        borrowed = self._thread_self() == -1
        if borrowed and self._thread_attach(None) < 0:
            return False
        try:
            fid = self._open_frame()
            try:
                t = self._new_term_ref()
                data = f"catch(thread_signal({int(thread_id)}, {goal_text}), _, fail)".encode("utf-8")
                if not self._put_from_chars(t, _REP_UTF8, len(data), data):
                    return False
                return bool(self._call(t, self.module("user")))
            finally:
                self._discard_frame(fid)
        finally:
            if borrowed:
                self._thread_destroy()

    def first(self, module: str, name: str, *args: Any) -> dict | None:
        """The first answer of ``name(args...)`` in ``module``, or None."""
        answers = self.solutions(module, Compound(name, args), limit=1)
        return answers[0] if answers else None

    def run(self, name: str, *args: Any, module: str = "user") -> dict:
        """Run ``name(args...)`` once; raise :class:`KBError` when it fails."""
        answers = self.solutions(module, Compound(name, args), limit=1)
        if not answers:
            raise KBError("goal failed", goal=to_text(Compound(name, args)))
        return answers[0]

    def _prolog_exception(self, exc: int) -> PrologException:
        term_text = self.write(exc)
        # The message is computed in a nested query while the exception term
        # is still alive.
        var = self._new_term_refs(2)
        self._put_term(var, exc)
        pred = self.predicate(self.module("kbapi"), "kb_message", 2)
        qid = self._open_query(self.module("kbapi"), _PL_Q_NODEBUG | _PL_Q_CATCH_EXCEPTION, pred, var)
        try:
            message = self._text(var + 1) if self._next_solution(qid) > 0 else term_text
        finally:
            self._cut_query(qid)
        return PrologException(message.replace("'$c_call_prolog'/0: ", ""), term_text)


def _load_fast(lib: ctypes.CDLL) -> Any:
    """The C accelerator, when it was built and talks to this very engine.

    ``SEMMAP_NO_FASTKB=1`` turns it off (the ctypes path then serves every call).
    """
    import os

    if os.environ.get("SEMMAP_NO_FASTKB"):
        return None
    try:
        from kb import _fastkb
    except ImportError:
        return None
    # One engine, not two: the extension must resolve libswipl to the library
    # pyswip loaded, or its calls would reach an engine nobody started.
    if _fastkb.symbol() != ctypes.cast(lib.PL_new_term_ref, c_void_p).value:
        return None
    _fastkb.init(Compound, Var, String)
    return _fastkb


class _EngineGuard:
    """Destroys the Prolog engine of a Python thread when the thread ends."""

    def __init__(self, destroy: Any):
        self._destroy = destroy
        self._owner = threading.get_ident()

    def __del__(self) -> None:
        if threading.get_ident() == self._owner:
            self._destroy()


def get_engine() -> Engine:
    """The process's engine, started on first use."""
    if _LazyEngine._engine is None:
        with _LazyEngine._lock:
            if _LazyEngine._engine is None:
                _LazyEngine._engine = Engine()
    return _LazyEngine._engine


class _LazyEngine:
    """Starts the engine on first use, so importing kb costs nothing."""

    _engine: Engine | None = None
    _lock = threading.Lock()

    def __getattr__(self, name: str) -> Any:
        return getattr(get_engine(), name)


ENGINE: Engine = _LazyEngine()  # type: ignore[assignment]
