"""The closed vocabularies that name the frame of a statement or a question.

"the chair is green" is a COLOR frame because "green" is a colour word; "the heater
is on" a STATE_OF_ENTITY because "on" is a state word (with the property it sets);
"what size is the table" a DIMENSION because "size" is an attribute noun.  Below the
transformer (grammars.frames) and the answering module (semmap.questions): it imports
nothing.
"""

from __future__ import annotations

__all__ = ["COLOURS", "MATERIALS", "STATES", "ROOM_WORDS", "PERSON_WORDS", "attribute_of"]


#: colour words: "the chair is green" is a COLOR frame, "is the sofa red?" asks one
COLOURS = frozenset(
    "red green blue yellow white black grey gray brown orange purple pink beige violet cyan magenta "
    "silver golden gold turquoise cream navy maroon".split())
#: material words (and their adjectives): "the cabinet is wooden" is a SUBSTANCE frame
MATERIALS = {
    "wood": "wood", "wooden": "wood", "metal": "metal", "metallic": "metal", "steel": "steel",
    "iron": "iron", "aluminium": "aluminium", "aluminum": "aluminium", "plastic": "plastic",
    "glass": "glass", "leather": "leather", "fabric": "fabric", "cotton": "cotton", "wool": "wool",
    "woollen": "wool", "stone": "stone", "marble": "marble", "ceramic": "ceramic", "paper": "paper",
    "cardboard": "cardboard", "concrete": "concrete", "brick": "brick", "rubber": "rubber",
}
#: state words -> (property key, value): "the heater is on" sets on-true, "the door is
#: closed" open-false
STATES = {
    "open": ("open", "true"), "opened": ("open", "true"), "ajar": ("open", "true"),
    "closed": ("open", "false"), "shut": ("open", "false"),
    "on": ("on", "true"), "off": ("on", "false"),
    "locked": ("locked", "true"), "unlocked": ("locked", "false"),
    "broken": ("broken", "true"), "working": ("broken", "false"),
    "empty": ("empty", "true"), "full": ("empty", "false"),
}
#: head words of a phrase naming rooms, not things: "which rooms are next to the corridor"
ROOM_WORDS = frozenset("room rooms area areas place places part parts".split())
#: the person words of a wh-question's holder: "which rooms do *you* know"
PERSON_WORDS = frozenset("i we you me us".split())

#: the attribute a wh-phrase or "the X of" asks for
_ATTRIBUTES = {
    "colour": "COLOR", "color": "COLOR", "colours": "COLOR", "colors": "COLOR",
    "size": "DIMENSION", "dimensions": "DIMENSION", "height": "DIMENSION", "width": "DIMENSION",
    "length": "DIMENSION", "depth": "DIMENSION",
    "material": "SUBSTANCE", "materials": "SUBSTANCE", "substance": "SUBSTANCE",
    "kind": "TYPE", "type": "TYPE", "sort": "TYPE",
}


def attribute_of(word: str) -> str | None:
    """The frame an attribute noun asks for: "colour" -> "COLOR", "size" -> "DIMENSION", or None.

    Examples:
        >>> attribute_of("Colour"), attribute_of("height"), attribute_of("desk")
        ('COLOR', 'DIMENSION', None)
    """
    return _ATTRIBUTES.get(word.lower())
