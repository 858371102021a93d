"""The source of the packaged ``domain.owl``: the classes, their labels and typical values.

``domain.owl`` is generated from this table through the same edit API users
have (:meth:`Taxonomy.add_class`, :meth:`Taxonomy.set_property`), so the file
is always one the taxonomy can read and write.  Regenerate it after changing
the table::

    .venv/bin/python -m ontology.domain_source

The environments covered: the university department and the home of paper 000
(office, phd room, laboratory, printer area, emergency door, ...), and the homes
of the HuRIC corpus (kitchen, bedroom, fridge, mug, remote, towel, ...).

Each row: ``(name, parents, values, label, alternative labels)``; the label
defaults to the name in words (``PhdRoom`` -> ``phd room``).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ontology.taxonomy import DEFAULT_DOMAIN, Taxonomy
from ontology.vocabulary import SIZE_PARTS, PropertyKey

__all__ = ["CLASSES", "DISJOINT_TOPS", "build_domain", "main"]

F, T = False, True

CLASSES: list[tuple] = [
    # ---------------------------------------------------------------- places
    ("Place", ["Thing"], {"movable": F, "graspable": F, "isPassage": F, "canBeOpened": F}, None, ["area", "location", "zone"]),
    ("Room", ["Place"], {}, None, []),
    ("Office", ["Room"], {}, None, ["study"]),
    ("PhdRoom", ["Office"], {}, None, ["phd students room", "phd office"]),
    ("ProfessorOffice", ["Office"], {}, None, ["professor's office"]),
    ("SecretaryOffice", ["Office"], {}, None, ["secretariat"]),
    ("Laboratory", ["Room"], {}, None, ["lab"]),
    ("RoboticsLab", ["Laboratory"], {}, "robotics lab", ["robotics laboratory"]),
    ("ComputerLab", ["Laboratory"], {}, "computer lab", ["computer room"]),
    ("MeetingRoom", ["Room"], {}, None, ["conference room"]),
    ("Classroom", ["Room"], {}, None, ["lecture room"]),
    ("Library", ["Room"], {}, None, []),
    ("Restroom", ["Room"], {}, None, ["rest room", "toilets", "wc"]),
    ("Kitchen", ["Room"], {}, None, ["kitchenette"]),
    ("Bathroom", ["Room"], {}, None, ["bath room"]),
    ("Bedroom", ["Room"], {}, None, ["bed room"]),
    ("LivingRoom", ["Room"], {}, None, ["livingroom", "lounge", "sitting room"]),
    ("DiningRoom", ["Room"], {}, None, ["dining area"]),
    ("Studio", ["Room"], {}, None, []),
    ("Pantry", ["Room"], {}, None, ["larder"]),
    ("Laundry", ["Room"], {}, None, ["laundry room"]),
    ("Garage", ["Room"], {}, None, []),
    ("Corridor", ["Place"], {}, None, ["hallway", "hall", "passage"]),
    ("Entrance", ["Place"], {}, None, ["entry", "lobby"]),
    ("PrinterArea", ["Place"], {}, None, ["printer room", "copy room"]),
    ("ElevatorArea", ["Place"], {}, None, ["elevator hall", "lift area"]),
    ("Staircase", ["Place"], {}, None, ["stairs", "stairway"]),
    ("Garden", ["Place"], {}, None, ["yard"]),
    ("Balcony", ["Place"], {}, None, ["terrace"]),
    # ---------------------------------------------------------------- building elements
    ("BuildingElement", ["Thing"], {"movable": F, "graspable": F}, "building element", []),
    ("Opening", ["BuildingElement"], {"canBeOpened": T}, None, []),
    ("Door", ["Opening"], {"isPassage": T, "size": (0.9, 0.05, 2.1), "color": "brown"}, None, ["doorway"]),
    ("EmergencyDoor", ["Door"], {"size": (1.2, 0.08, 2.1), "color": "red", "typicalLocation": ["Corridor", "Staircase"]},
     None, ["emergency exit", "fire door", "fire exit"]),
    ("SlidingDoor", ["Door"], {}, None, []),
    ("Window", ["Opening"], {"isPassage": F, "size": (1.2, 0.1, 1.4)}, None, []),
    ("Elevator", ["BuildingElement"], {"isPassage": T, "canBeOpened": F, "typicalLocation": ["ElevatorArea"]}, None, ["lift"]),
    ("Wall", ["BuildingElement"], {"isPassage": F, "canBeOpened": F}, None, []),
    ("Blinds", ["BuildingElement"], {"canBeOpened": T, "typicalLocation": ["Bedroom", "LivingRoom", "Office"]}, None,
     ["shutters", "roller blind"]),
    ("Curtain", ["BuildingElement"], {"canBeOpened": T, "movable": F, "typicalLocation": ["Bedroom", "LivingRoom"]}, None,
     ["curtains"]),
    # ---------------------------------------------------------------- agents
    ("Agent", ["Thing"], {"movable": T, "graspable": F}, None, []),
    ("Person", ["Agent"], {"size": (0.5, 0.3, 1.7)}, None, ["human", "man", "woman", "guy", "people"]),
    ("Robot", ["Agent"], {}, None, []),
    # ---------------------------------------------------------------- objects
    ("PhysicalObject", ["Thing"], {"movable": T, "canBeOpened": F, "isPassage": F}, "physical object", ["object", "thing", "item"]),
    ("Furniture", ["PhysicalObject"], {"movable": F, "graspable": F}, None, []),
    ("Table", ["Furniture"], {"size": (1.2, 0.8, 0.75)}, None, []),
    ("Desk", ["Table"], {"size": (1.4, 0.7, 0.75), "typicalLocation": ["Office", "Studio", "Bedroom"]}, None, ["writing desk"]),
    ("DiningTable", ["Table"], {"size": (1.6, 0.9, 0.75), "typicalLocation": ["DiningRoom", "Kitchen"]}, None, ["kitchen table"]),
    ("CoffeeTable", ["Table"], {"size": (1.0, 0.6, 0.45), "typicalLocation": ["LivingRoom"]}, None, ["tea table"]),
    ("Nightstand", ["Table", "StorageFurniture"], {"size": (0.45, 0.4, 0.55), "canBeOpened": T, "typicalLocation": ["Bedroom"]},
     None, ["bedstand", "bedside table", "night table"]),
    ("Counter", ["Furniture"], {"size": (2.0, 0.6, 0.9), "typicalLocation": ["Kitchen"]}, None, ["worktop", "kitchen counter"]),
    ("Seat", ["Furniture"], {}, None, []),
    ("Chair", ["Seat"], {"size": (0.45, 0.5, 0.9), "movable": T}, None, []),
    ("Armchair", ["Seat"], {"size": (0.8, 0.8, 0.9), "typicalLocation": ["LivingRoom"]}, None, ["arm chair"]),
    ("Sofa", ["Seat"], {"size": (2.0, 0.9, 0.85), "typicalLocation": ["LivingRoom"]}, None, ["couch", "settee"]),
    ("Bench", ["Seat"], {"size": (1.5, 0.4, 0.45)}, None, []),
    ("Stool", ["Seat"], {"size": (0.35, 0.35, 0.65), "movable": T}, None, []),
    ("Bed", ["Furniture"], {"size": (1.6, 2.0, 0.5), "typicalLocation": ["Bedroom"]}, None, []),
    ("StorageFurniture", ["Furniture"], {"canBeOpened": T}, "storage furniture", []),
    ("Cabinet", ["StorageFurniture"], {"size": (0.8, 0.45, 1.0)}, None, []),
    ("Cupboard", ["StorageFurniture"], {"size": (1.0, 0.45, 1.9), "typicalLocation": ["Kitchen", "DiningRoom"]}, None, []),
    ("Wardrobe", ["StorageFurniture"], {"size": (1.5, 0.6, 2.0), "typicalLocation": ["Bedroom"]}, None, ["closet"]),
    ("Dresser", ["StorageFurniture"], {"size": (1.0, 0.5, 0.9), "typicalLocation": ["Bedroom"]}, None, ["chest of drawers"]),
    ("Drawer", ["StorageFurniture"], {"size": (0.5, 0.45, 0.2)}, None, []),
    ("Bookshelf", ["StorageFurniture"], {"size": (0.9, 0.3, 1.8), "canBeOpened": F, "typicalLocation": ["Library", "LivingRoom", "Office"]},
     None, ["bookcase", "shelf", "shelves"]),
    ("Whiteboard", ["Furniture"], {"size": (1.8, 0.05, 1.2), "color": "white", "typicalLocation": ["MeetingRoom", "Classroom", "Laboratory"]},
     None, ["white board", "board"]),
    ("Mirror", ["Furniture"], {"size": (0.6, 0.03, 0.9), "typicalLocation": ["Bathroom", "Bedroom"]}, None, []),
    # fixtures
    ("Fixture", ["PhysicalObject"], {"movable": F, "graspable": F}, None, []),
    ("Sink", ["Fixture"], {"size": (0.6, 0.5, 0.9), "typicalLocation": ["Bathroom", "Kitchen"]}, None, ["washbasin", "basin"]),
    ("Bathtub", ["Fixture"], {"size": (1.7, 0.75, 0.6), "typicalLocation": ["Bathroom"]}, None, ["bath tub", "bath-tub", "tub"]),
    ("Shower", ["Fixture"], {"size": (0.9, 0.9, 2.1), "canBeOpened": T, "typicalLocation": ["Bathroom"]}, None, []),
    ("Toilet", ["Fixture"], {"size": (0.4, 0.65, 0.8), "color": "white", "typicalLocation": ["Bathroom", "Restroom"]}, None, []),
    ("Tap", ["Fixture"], {"size": (0.05, 0.2, 0.25), "typicalLocation": ["Bathroom", "Kitchen"]}, None, ["faucet"]),
    ("LightSwitch", ["Fixture"], {"size": (0.08, 0.02, 0.08), "color": "white"}, "light switch", ["switch"]),
    ("Thermostat", ["Fixture"], {"size": (0.1, 0.03, 0.1)}, None, []),
    ("Radiator", ["Fixture"], {"size": (1.0, 0.1, 0.6), "color": "white"}, None, ["heater", "heating"]),
    ("FireExtinguisher", ["Fixture"], {"size": (0.2, 0.2, 0.6), "color": "red", "movable": T, "typicalLocation": ["Corridor"]},
     "fire extinguisher", []),
    # appliances
    ("Appliance", ["PhysicalObject"], {"movable": F, "graspable": F}, None, []),
    ("KitchenAppliance", ["Appliance"], {"typicalLocation": ["Kitchen"]}, "kitchen appliance", []),
    ("Fridge", ["KitchenAppliance"], {"size": (0.6, 0.65, 1.8), "canBeOpened": T, "color": "white"}, None, ["refrigerator", "freezer"]),
    ("Oven", ["KitchenAppliance"], {"size": (0.6, 0.6, 0.6), "canBeOpened": T}, None, []),
    ("Stove", ["KitchenAppliance"], {"size": (0.6, 0.6, 0.9)}, None, ["cooker", "hob"]),
    ("Microwave", ["KitchenAppliance"], {"size": (0.5, 0.4, 0.3), "canBeOpened": T}, None, ["microwave oven"]),
    ("Dishwasher", ["KitchenAppliance"], {"size": (0.6, 0.6, 0.85), "canBeOpened": T}, None, ["dish washer"]),
    ("CoffeeMachine", ["KitchenAppliance"], {"size": (0.3, 0.35, 0.4), "typicalLocation": ["Kitchen", "Office"]}, "coffee machine",
     ["coffee maker"]),
    ("Kettle", ["KitchenAppliance", "HandheldObject"], {"size": (0.2, 0.15, 0.25), "canBeOpened": T}, None, []),
    ("Toaster", ["KitchenAppliance"], {"size": (0.3, 0.2, 0.2)}, None, []),
    ("WashingMachine", ["Appliance"], {"size": (0.6, 0.6, 0.85), "canBeOpened": T, "color": "white",
                                       "typicalLocation": ["Bathroom", "Laundry"]}, "washing machine", ["washer"]),
    ("Boiler", ["Appliance"], {"size": (0.45, 0.35, 0.7), "typicalLocation": ["Bathroom", "Kitchen"]}, None, ["water heater"]),
    # electronic devices
    ("ElectronicDevice", ["PhysicalObject"], {"movable": F, "graspable": F}, "electronic device", ["device"]),
    ("Television", ["ElectronicDevice"], {"size": (1.0, 0.1, 0.6), "color": "black", "typicalLocation": ["LivingRoom", "Bedroom"]},
     None, ["tv", "telly", "tv set"]),
    ("Radio", ["ElectronicDevice"], {"size": (0.25, 0.1, 0.15), "typicalLocation": ["Kitchen", "LivingRoom"]}, None, []),
    ("Stereo", ["ElectronicDevice"], {"size": (0.45, 0.35, 0.15), "typicalLocation": ["LivingRoom"]}, None, ["hifi", "stereo system"]),
    ("Computer", ["ElectronicDevice"], {"typicalLocation": ["Office", "Laboratory", "Studio"]}, None, []),
    ("DesktopComputer", ["Computer"], {"size": (0.2, 0.45, 0.45)}, "desktop computer", ["pc", "desktop"]),
    ("Monitor", ["ElectronicDevice"], {"size": (0.55, 0.2, 0.4), "color": "black", "typicalLocation": ["Office", "Laboratory"]}, None,
     ["screen", "display"]),
    ("Printer", ["ElectronicDevice"], {"size": (0.5, 0.45, 0.4), "canBeOpened": T, "color": "grey",
                                       "typicalLocation": ["Office", "PrinterArea"]}, None, ["copier", "photocopier"]),
    ("Projector", ["ElectronicDevice"], {"size": (0.3, 0.25, 0.1), "typicalLocation": ["MeetingRoom", "Classroom"]}, None, ["beamer"]),
    ("Lamp", ["ElectronicDevice"], {"size": (0.3, 0.3, 0.5)}, None, ["light", "lights", "lamps"]),
    ("Router", ["ElectronicDevice"], {"size": (0.2, 0.15, 0.04)}, None, ["wifi", "modem"]),
    ("HandheldDevice", ["ElectronicDevice", "HandheldObject"], {"movable": T, "graspable": T}, "handheld device", ["gadget"]),
    ("Laptop", ["Computer", "HandheldDevice"], {"size": (0.35, 0.25, 0.03), "canBeOpened": T}, None, ["notebook computer"]),
    ("Tablet", ["HandheldDevice"], {"size": (0.25, 0.17, 0.01)}, None, ["ipad"]),
    ("Phone", ["HandheldDevice"], {"size": (0.07, 0.01, 0.15)}, None, ["cellphone", "cell phone", "mobile phone", "mobile", "smartphone"]),
    ("Telephone", ["ElectronicDevice"], {"size": (0.2, 0.2, 0.1), "typicalLocation": ["Office", "LivingRoom", "Entrance"]}, None,
     ["landline"]),
    ("RemoteControl", ["HandheldDevice"], {"size": (0.05, 0.02, 0.18), "color": "black", "typicalLocation": ["LivingRoom"]},
     "remote control", ["remote", "remote controller", "controller"]),
    # small objects people name in HuRIC
    ("HandheldObject", ["PhysicalObject"], {"movable": T, "graspable": T}, "handheld object", ["small object"]),
    ("Container", ["HandheldObject"], {"canBeOpened": F}, None, []),
    ("Tableware", ["HandheldObject"], {"typicalLocation": ["Kitchen", "DiningRoom"]}, None, ["dishes", "crockery"]),
    ("Mug", ["Container", "Tableware"], {"size": (0.08, 0.08, 0.1)}, None, ["coffee mug"]),
    ("Cup", ["Container", "Tableware"], {"size": (0.08, 0.08, 0.08)}, None, ["teacup"]),
    ("Glass", ["Container", "Tableware"], {"size": (0.07, 0.07, 0.12)}, None, ["drinking glass", "tumbler"]),
    ("Plate", ["Tableware"], {"size": (0.25, 0.25, 0.02), "color": "white"}, None, ["dish"]),
    ("Bowl", ["Container", "Tableware"], {"size": (0.15, 0.15, 0.07)}, None, []),
    ("Cutlery", ["Tableware"], {"size": (0.02, 0.02, 0.2)}, None, ["silverware"]),
    ("Fork", ["Cutlery"], {}, None, []),
    ("Knife", ["Cutlery"], {"size": (0.02, 0.02, 0.22)}, None, []),
    ("Spoon", ["Cutlery"], {"size": (0.03, 0.02, 0.16)}, None, []),
    ("Tray", ["Tableware"], {"size": (0.45, 0.3, 0.03)}, None, []),
    ("Pot", ["Container"], {"size": (0.25, 0.25, 0.15), "canBeOpened": T, "typicalLocation": ["Kitchen"]}, None, ["saucepan"]),
    ("Pan", ["Container"], {"size": (0.28, 0.28, 0.05), "typicalLocation": ["Kitchen"]}, None, ["frying pan"]),
    ("Bottle", ["Container"], {"size": (0.08, 0.08, 0.3), "canBeOpened": T}, None, []),
    ("Jar", ["Container"], {"size": (0.09, 0.09, 0.14), "canBeOpened": T, "typicalLocation": ["Kitchen", "Pantry"]}, None, []),
    ("Can", ["Container"], {"size": (0.066, 0.066, 0.12), "canBeOpened": T}, None, ["tin"]),
    ("Box", ["Container"], {"size": (0.3, 0.2, 0.2), "canBeOpened": T}, None, ["carton"]),
    ("Vase", ["Container"], {"size": (0.15, 0.15, 0.3), "typicalLocation": ["LivingRoom", "DiningRoom"]}, None, []),
    ("TrashBin", ["Container"], {"size": (0.3, 0.3, 0.45), "canBeOpened": T, "graspable": F}, "bin",
     ["trash", "trash bin", "trash can", "garbage", "garbage bin", "waste bin", "bin"]),
    ("Bag", ["Container"], {"size": (0.35, 0.15, 0.4), "canBeOpened": T}, None, ["handbag", "backpack"]),
    ("ReadingMaterial", ["HandheldObject"], {"typicalLocation": ["LivingRoom", "Office", "Library"]}, "reading material", []),
    ("Book", ["ReadingMaterial"], {"size": (0.15, 0.03, 0.22), "canBeOpened": T}, None, ["paperback", "novel"]),
    ("Magazine", ["ReadingMaterial"], {"size": (0.21, 0.005, 0.28)}, None, ["catalogue"]),
    ("Newspaper", ["ReadingMaterial"], {"size": (0.3, 0.01, 0.4)}, None, ["paper"]),
    ("Document", ["ReadingMaterial"], {"size": (0.21, 0.001, 0.297), "typicalLocation": ["Office", "PrinterArea"]}, None,
     ["sheet", "papers"]),
    ("Envelope", ["ReadingMaterial"], {"size": (0.22, 0.005, 0.11)}, None, ["letter", "postcard"]),
    ("Folder", ["ReadingMaterial"], {"size": (0.24, 0.03, 0.32), "canBeOpened": T}, None, ["binder"]),
    ("Textile", ["HandheldObject"], {}, None, []),
    ("Towel", ["Textile"], {"size": (0.5, 0.05, 1.0), "typicalLocation": ["Bathroom"]}, None, []),
    ("Pillow", ["Textile"], {"size": (0.5, 0.3, 0.15), "typicalLocation": ["Bedroom", "LivingRoom"]}, None, []),
    ("Cushion", ["Textile"], {"size": (0.45, 0.45, 0.15), "typicalLocation": ["LivingRoom"]}, None, []),
    ("Blanket", ["Textile"], {"size": (1.5, 2.0, 0.02), "typicalLocation": ["Bedroom", "LivingRoom"]}, None, []),
    ("Tablecloth", ["Textile"], {"size": (1.5, 1.0, 0.01), "typicalLocation": ["DiningRoom", "Kitchen"]}, None, ["napkin", "rag"]),
    ("Clothing", ["Textile"], {"typicalLocation": ["Bedroom"]}, None, ["clothes"]),
    ("Jacket", ["Clothing"], {}, None, ["coat"]),
    ("TShirt", ["Clothing"], {}, "t-shirt", ["tshirt", "shirt"]),
    ("Trousers", ["Clothing"], {}, "trousers", ["pants", "jeans"]),
    ("Hat", ["Clothing"], {}, None, ["cap"]),
    ("Slippers", ["Clothing"], {}, "slippers", ["shoes"]),
    ("PersonalItem", ["HandheldObject"], {}, "personal item", []),
    ("Wallet", ["PersonalItem"], {"size": (0.11, 0.02, 0.09)}, None, ["purse"]),
    ("Keys", ["PersonalItem"], {"size": (0.08, 0.02, 0.03)}, "keys", ["key"]),
    ("Eyeglasses", ["PersonalItem"], {"size": (0.14, 0.05, 0.04), "canBeOpened": T}, "glasses",
     ["eyeglasses", "eyeglass", "spectacles", "sunglasses"]),
    ("Wristwatch", ["PersonalItem"], {"size": (0.04, 0.01, 0.2)}, None, ["watch"]),
    ("Pen", ["PersonalItem"], {"size": (0.01, 0.01, 0.14), "typicalLocation": ["Office"]}, None, ["pencil"]),
    ("Scissors", ["PersonalItem"], {"size": (0.08, 0.01, 0.2)}, "scissors", []),
    ("Cigarettes", ["PersonalItem"], {"size": (0.055, 0.022, 0.088), "canBeOpened": T}, "cigarettes", ["cigarette pack"]),
    ("Toiletry", ["HandheldObject"], {"typicalLocation": ["Bathroom"]}, None, []),
    ("Soap", ["Toiletry"], {"size": (0.09, 0.06, 0.03)}, None, []),
    ("Shampoo", ["Toiletry", "Container"], {"size": (0.07, 0.05, 0.2), "canBeOpened": T}, None, []),
    ("Detergent", ["Toiletry", "Container"], {"size": (0.1, 0.07, 0.25), "canBeOpened": T, "typicalLocation": ["Laundry", "Kitchen"]},
     None, ["washing-up liquid"]),
    ("Toothbrush", ["Toiletry"], {"size": (0.02, 0.02, 0.19)}, None, []),
    ("Tool", ["HandheldObject"], {"typicalLocation": ["Garage", "Laboratory"]}, None, ["tools"]),
    ("Screwdriver", ["Tool"], {"size": (0.03, 0.03, 0.2)}, None, []),
    ("Wrench", ["Tool"], {"size": (0.05, 0.01, 0.25)}, None, ["spanner"]),
    ("Food", ["HandheldObject"], {"typicalLocation": ["Kitchen", "Pantry"]}, None, []),
    ("Fruit", ["Food"], {"size": (0.08, 0.08, 0.08)}, None, []),
    ("Apple", ["Fruit"], {"color": "red"}, None, []),
    ("Banana", ["Fruit"], {"size": (0.2, 0.04, 0.04), "color": "yellow"}, None, []),
    ("Bread", ["Food"], {"size": (0.3, 0.12, 0.1)}, None, ["loaf"]),
    ("Pasta", ["Food"], {"size": (0.1, 0.05, 0.25)}, None, []),
    ("Cereal", ["Food"], {"size": (0.2, 0.07, 0.3)}, None, ["cereals", "cornflakes", "corn"]),
    ("Yogurt", ["Food"], {"size": (0.07, 0.07, 0.08)}, None, ["yoghurt"]),
    ("Condiment", ["Food"], {"size": (0.06, 0.06, 0.15)}, None, ["mustard", "mayo", "mayonnaise", "ketchup"]),
    ("Beverage", ["Food"], {}, None, ["drink"]),
    ("Water", ["Beverage"], {}, None, []),
    ("Milk", ["Beverage"], {"color": "white"}, None, []),
    ("Juice", ["Beverage"], {}, None, []),
    ("Coffee", ["Beverage"], {}, None, []),
    ("Wine", ["Beverage"], {}, None, []),
    ("Beer", ["Beverage"], {}, None, ["beers"]),
    ("Coke", ["Beverage"], {"color": "black"}, None, ["soda", "cola"]),
    ("Medicine", ["HandheldObject"], {"size": (0.05, 0.02, 0.1), "typicalLocation": ["Bathroom", "Kitchen"]}, None,
     ["aspirin", "pills"]),
    ("Plant", ["PhysicalObject"], {"movable": F, "graspable": F, "size": (0.4, 0.4, 0.8)}, None, ["flowers", "flower"]),
    ("Decoration", ["PhysicalObject"], {"movable": F, "graspable": F}, None, ["ornament"]),
    ("Poster", ["Decoration"], {"size": (0.6, 0.01, 0.9)}, None, []),
    ("Painting", ["Decoration"], {"size": (0.8, 0.03, 0.6), "typicalLocation": ["LivingRoom", "Office", "Corridor"]}, None,
     ["picture", "artwork"]),
    ("Clock", ["Decoration"], {"size": (0.3, 0.05, 0.3)}, None, ["wall clock"]),
    ("Rug", ["Decoration"], {"size": (2.0, 1.4, 0.01), "typicalLocation": ["LivingRoom", "Bedroom"]}, None, ["carpet", "mat"]),
    ("Fireplace", ["Fixture"], {"size": (1.2, 0.5, 1.1), "typicalLocation": ["LivingRoom"]}, None, ["hearth"]),
]

DISJOINT_TOPS = ["Agent", "BuildingElement", "PhysicalObject", "Place"]
"""Top classes declared pairwise disjoint, so ``ontology check`` finds a class under two of them."""


def build_domain() -> Taxonomy:
    """The packaged taxonomy built from :data:`CLASSES` (in memory)."""
    import owlready2

    tax = Taxonomy.empty()
    pending = list(CLASSES)
    while pending:  # rows may name a parent defined later in the table
        rest = []
        for row in pending:
            name, parents, _values, label, alts = row
            if all(p == "Thing" or tax.is_class(p) for p in parents):
                tax.add_class(name, parents, label=label, alt_labels=alts)
            else:
                rest.append(row)
        if len(rest) == len(pending):
            raise SystemExit(f"domain_source: unknown parents in {[r[0] for r in rest]}")
        pending = rest
    for name, _parents, values, _label, _alts in CLASSES:
        for key, value in values.items():
            tax.set_property(name, key, value)
    with tax.owl_ontology:
        owlready2.AllDisjoint([tax.owl_class(c) for c in DISJOINT_TOPS])
    onto = tax.owl_ontology
    for key in PropertyKey:
        if key is not PropertyKey.SIZE:
            onto[key.value].comment = [f"semmap class property: {key.doc} ({key.kind.value})"]
    for part in SIZE_PARTS:
        onto[part].comment = [f"semmap class property: typical {part} in metres (with the other two: size)"]
    onto.metadata.comment = [
        "semmap domain taxonomy: places, building elements, agents and objects of a university "
        "department and of homes, with typical properties as annotations (canBeOpened, isPassage, "
        "movable, graspable, color, width/depth/height in metres, typicalLocation)."
    ]
    return tax


def main(argv: list[str] | None = None) -> int:
    """Write the packaged ``domain.owl`` (or the path given) from the table."""
    argv = sys.argv[1:] if argv is None else argv
    target = Path(argv[0]) if argv else DEFAULT_DOMAIN
    tax = build_domain()
    tax.save(target)
    print(f"{target}: {len(tax)} classes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
