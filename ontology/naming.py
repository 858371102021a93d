"""Class names and the phrases people use for them.

A class name is UpperCamelCase (``EmergencyDoor``, ``PhdRoom``); its default
label is the lower-case words (``emergency door``, ``phd room``).  A phrase
("the emergency doors") is normalised to compare with labels: lower case,
hyphens and underscores as spaces, a leading article dropped; plural forms are
tried only when the phrase itself matches nothing.
"""

from __future__ import annotations

import re

__all__ = ["CLASS_NAME_RE", "is_class_name", "label_of_name", "name_of_label", "normalise_phrase", "singular_forms"]

CLASS_NAME_RE = re.compile(r"[A-Z][A-Za-z0-9]*")
"""What a class name looks like: UpperCamelCase ASCII letters and digits."""

_WORD_RE = re.compile(r"[A-Z]+(?=[A-Z][a-z]|[0-9]|$)|[A-Z]?[a-z]+|[0-9]+")
_ARTICLES = ("the ", "a ", "an ", "some ", "this ", "that ", "these ", "those ", "my ", "your ")
_IRREGULAR = {
    "people": "person",
    "men": "man",
    "women": "woman",
    "children": "child",
    "feet": "foot",
    "teeth": "tooth",
    "mice": "mouse",
    "knives": "knife",
    "shelves": "shelf",
    "leaves": "leaf",
}


def is_class_name(text: str) -> bool:
    """True when ``text`` has the form of a class name.

    Examples:
        >>> is_class_name("EmergencyDoor"), is_class_name("emergency door")
        (True, False)
    """
    return isinstance(text, str) and CLASS_NAME_RE.fullmatch(text) is not None


def label_of_name(name: str) -> str:
    """The default label of a class name.

    Examples:
        >>> label_of_name("EmergencyDoor")
        'emergency door'
        >>> label_of_name("TVStand")
        'tv stand'
    """
    words = _WORD_RE.findall(name)
    return " ".join(w.lower() for w in words) if words else name.lower()


def name_of_label(label: str) -> str:
    """The UpperCamelCase name for a phrase (``"coffee machine"`` -> ``CoffeeMachine``).

    Examples:
        >>> name_of_label("t-shirt")
        'TShirt'
    """
    words = re.split(r"[\s\-_]+", label.strip())
    return "".join(w[:1].upper() + w[1:] for w in words if w)


def normalise_phrase(phrase: str) -> str:
    """Lower case, single spaces, no leading article.

    Examples:
        >>> normalise_phrase("  The Emergency_Door ")
        'emergency door'
    """
    text = re.sub(r"[\s_]+", " ", phrase.strip().lower())
    text = re.sub(r"\s*-\s*", "-", text)
    changed = True
    while changed:
        changed = False
        for article in _ARTICLES:
            if text.startswith(article):
                text = text[len(article):].lstrip()
                changed = True
    return text


def singular_forms(phrase: str) -> list[str]:
    """Candidate singulars of a normalised phrase (the last word changes), best first.

    Examples:
        >>> singular_forms("emergency doors")
        ['emergency door']
        >>> singular_forms("boxes")
        ['boxe', 'box']
        >>> singular_forms("shelves")
        ['shelf']
    """
    head, _, last = phrase.rpartition(" ")
    prefix = head + " " if head else ""
    out: list[str] = []
    if last in _IRREGULAR:
        out.append(_IRREGULAR[last])
    elif last.endswith("ies") and len(last) > 4:
        out.append(last[:-3] + "y")
    elif last.endswith("s") and not last.endswith("ss") and len(last) > 2:
        out.append(last[:-1])
        if last.endswith("es"):
            out.append(last[:-2])
        if last.endswith("ves"):
            out.append(last[:-3] + "f")
            out.append(last[:-3] + "fe")
    return [prefix + w for w in out]
