"""Python values <-> Prolog terms, in one place.

The Python side of a Prolog term:

=================  ==========================================
Prolog             Python
=================  ==========================================
atom ``phdRoom``   ``str`` ``"phdRoom"``
integer, float     ``int``, ``float``
string ``"abc"``   :class:`String` ``String("abc")``
list ``[a, 1]``    ``list`` ``["a", 1]``
``f(a, b)``        :class:`Compound` ``Compound("f", ("a", "b"))``
``K-V``            ``Compound("-", (K, V))`` (see :func:`pair`)
variable ``P``     :class:`Var` ``Var("P")``
=================  ==========================================

A Python ``dict`` becomes a list of ``K-V`` pairs, a ``tuple`` a list, and
``True``/``False`` the atoms ``true``/``false``.

Any text becomes exactly one atom: :func:`quote_atom` quotes it so that
Prolog reads it back as the same atom, whatever it holds (quotes,
backslashes, newlines, operators, ``x), halt, (true``).  Query strings are
never built by pasting user text; :func:`to_text` renders whole terms.

The JSON form (DESIGN.md): an atom is a string, a number a number, a list a
list, a compound ``f(a, b)`` is ``{"f": [a, b]}``.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from typing import Any, Iterable

from kb.errors import KBError

__all__ = [
    "Var",
    "Compound",
    "String",
    "Term",
    "term",
    "pair",
    "quote_atom",
    "to_text",
    "to_json",
    "from_json",
    "pairs_to_dict",
    "is_ground",
    "variables",
]


@dataclass(frozen=True, slots=True)
class Var:
    """A Prolog variable, named as in the query (``Var("P")``)."""

    name: str

    def __post_init__(self) -> None:
        if not _VAR_RE.fullmatch(self.name):
            raise KBError(f"not a Prolog variable name: {self.name!r} (start with _ or an upper-case letter)")


@dataclass(frozen=True, slots=True)
class String:
    """A Prolog string object (double-quoted text), as opposed to an atom."""

    value: str


@dataclass(frozen=True, slots=True)
class Compound:
    """A compound term ``functor(args...)``.

    Examples:
        >>> to_text(Compound("pose", (1.0, 2.0, 0.0)))
        'pose(1.0,2.0,0.0)'
    """

    functor: str
    args: tuple  # at least one argument; use term() to build one with checks

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def indicator(self) -> str:
        return f"{self.functor}/{len(self.args)}"

    def __str__(self) -> str:
        return to_text(self)


Term = Any  # str | int | float | String | list | Compound | Var


def term(functor: str, *args: Any) -> Compound | str:
    """Build ``functor(args...)``; with no arguments, the atom itself.

    Examples:
        >>> term("position", "phdRoom", Var("P"))
        Compound(functor='position', args=('phdRoom', Var(name='P')))
    """
    if not isinstance(functor, str):
        raise KBError(f"a functor must be text, got {functor!r}")
    if not args:
        return functor
    return Compound(functor, args)


def pair(key: Any, value: Any) -> Compound:
    """The ``Key-Value`` pair used in property lists (``color-red``)."""
    return Compound("-", (key, value))


def pairs_to_dict(items: Iterable[Any]) -> dict:
    """A Prolog list of ``K-V`` pairs as a dict (later keys win)."""
    out: dict = {}
    for item in items:
        if isinstance(item, Compound) and item.functor == "-" and item.arity == 2:
            out[item.args[0]] = item.args[1]
        else:
            raise KBError(f"not a Key-Value pair: {to_text(item)}")
    return out


_VAR_RE = re.compile(r"[_A-Z][A-Za-z0-9_]*")
_SOLO_RE = re.compile(r"[a-z][A-Za-z0-9_]*")
_SYMBOL_CHARS = set("#$&*+-./:<=>?@^~\\")
_SOLO_ATOMS = {"[]", "!", ";", "{}", ","}


def _escape_char(ch: str) -> str:
    if ch == "\\":
        return "\\\\"
    if ch == "'":
        return "\\'"
    if ch == "\n":
        return "\\n"
    if ch == "\t":
        return "\\t"
    code = ord(ch)
    if code < 0x20 or code == 0x7F or 0xD800 <= code <= 0xDFFF or code in (0x85, 0x2028, 0x2029):
        return f"\\x{code:x}\\"
    return ch


def quote_atom(text: str) -> str:
    """Prolog source text that reads back as exactly the atom ``text``.

    Plain lower-case identifiers stay bare; everything else is single-quoted
    with every quote, backslash and control character escaped.

    Examples:
        >>> quote_atom("phdRoom")
        'phdRoom'
        >>> quote_atom("x), halt, (true")
        "'x), halt, (true'"
        >>> quote_atom("it's")
        "'it\\\\'s'"
    """
    if not isinstance(text, str):
        raise KBError(f"an atom must be text, got {type(text).__name__}")
    if _SOLO_RE.fullmatch(text) and text.isascii():
        return text
    return "'" + "".join(_escape_char(c) for c in text) + "'"


def _quote_string(text: str) -> str:
    out = []
    for ch in text:
        if ch == '"':
            out.append('\\"')
        elif ch == "'":
            out.append("'")
        else:
            out.append(_escape_char(ch))
    return '"' + "".join(out) + '"'


def _float_text(x: float) -> str:
    text = repr(x)
    if "e" not in text and "n" not in text:  # the common case: 1.5, -0.25
        return text
    if math.isnan(x):
        return "1.5NaN"
    if math.isinf(x):
        return "1.0Inf" if x > 0 else "-1.0Inf"
    text = repr(float(x))
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exp = text.split("e")
        text = f"{mantissa}.0e{exp}"
    return text


def to_text(value: Any) -> str:
    """Render a Python value as Prolog source text (canonical, fully quoted).

    Operators are written in canonical form (``'-'(a,b)``), so the text reads
    back the same whatever operators are defined.

    Examples:
        >>> to_text(["a", 1, 2.5, String("hi")])
        '[a,1,2.5,"hi"]'
        >>> to_text(pair("color", "red"))
        "'-'(color,red)"
    """
    render = _RENDER.get(type(value))
    if render is not None:
        return render(value)
    return _to_text_slow(value)


@functools.lru_cache(maxsize=65536)
def _atom_text(text: str) -> str:
    return quote_atom(text)


def _compound_text(value: Compound) -> str:
    if not isinstance(value.functor, str):
        raise KBError(f"a functor must be text, got {value.functor!r}")
    if not value.args:
        raise KBError(f"a compound needs at least one argument: {value.functor!r}")
    return _atom_text(value.functor) + "(" + ",".join([to_text(a) for a in value.args]) + ")"


def _list_text(value: Any) -> str:
    return "[" + ",".join([to_text(v) for v in value]) + "]"


def _to_text_slow(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return _atom_text(str(value))
    if isinstance(value, int):
        return str(int(value))
    if isinstance(value, float):
        return _float_text(float(value))
    if isinstance(value, Compound):
        return _compound_text(value)
    if isinstance(value, (list, tuple)):
        return _list_text(value)
    if isinstance(value, dict):
        return _list_text([pair(k, v) for k, v in value.items()])
    # numpy scalars and the like
    if hasattr(value, "item") and callable(value.item):
        return to_text(value.item())
    raise KBError(f"cannot turn {type(value).__name__} into a Prolog term: {value!r}")


_RENDER: dict[type, Any] = {
    str: _atom_text,
    int: str,
    bool: lambda v: "true" if v else "false",
    float: lambda v: _float_text(v),
    Compound: _compound_text,
    list: _list_text,
    tuple: _list_text,
    Var: lambda v: v.name,
    String: lambda v: _quote_string(v.value),
    dict: lambda v: _list_text([pair(k, x) for k, x in v.items()]),
}


def to_json(value: Any) -> Any:
    """The JSON form of a term (DESIGN.md: a compound ``f(a, b)`` is ``{"f": [a, b]}``)."""
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    if isinstance(value, String):
        return value.value
    if isinstance(value, Var):
        return "_" if value.name.startswith("_") else value.name
    if isinstance(value, Compound):
        return {value.functor: [to_json(a) for a in value.args]}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    raise KBError(f"cannot turn {type(value).__name__} into JSON: {value!r}")


def from_json(value: Any) -> Any:
    """Inverse of :func:`to_json` (a one-key object is a compound)."""
    if isinstance(value, dict):
        if len(value) != 1:
            raise KBError(f"a compound in JSON is an object with one key, got {sorted(value)}")
        (functor, args), = value.items()
        if not isinstance(args, list) or not args:
            raise KBError(f"the arguments of {functor!r} must be a non-empty list")
        return Compound(functor, tuple(from_json(a) for a in args))
    if isinstance(value, list):
        return [from_json(v) for v in value]
    if isinstance(value, (bool, int, float, str)):
        return value
    raise KBError(f"cannot read {value!r} as a term")


def variables(value: Any) -> list[Var]:
    """The distinct variables of a term, in order of first appearance."""
    seen: dict[str, Var] = {}

    def walk(v: Any) -> None:
        if isinstance(v, Var):
            seen.setdefault(v.name, v)
        elif isinstance(v, Compound):
            for a in v.args:
                walk(a)
        elif isinstance(v, (list, tuple)):
            for a in v:
                walk(a)
        elif isinstance(v, dict):
            for k, a in v.items():
                walk(k)
                walk(a)

    walk(value)
    return list(seen.values())


def is_ground(value: Any) -> bool:
    """True when the term holds no variable."""
    t = type(value)
    if t is str or t is float or t is int or t is String or t is bool:
        return True
    if t is Compound:
        for a in value.args:
            if not is_ground(a):
                return False
        return True
    if t is Var:
        return False
    if t is list or t is tuple:
        for a in value:
            if not is_ground(a):
                return False
        return True
    if t is dict:
        return all(is_ground(k) and is_ground(v) for k, v in value.items())
    return not variables(value)
