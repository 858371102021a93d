"""Generate the bundled example worlds: ``examples/office`` and ``examples/home``.

Each example is a ROS map_server map (``map.yaml`` + ``map.pgm``, 0.05 m/px, walls
0.15 m thick, doorways 0.9 m), its ``tags.yaml`` (area and object tags) and a
``scene.yaml`` (objects present in the building but not yet in the map, for the
acquisition tour).  The output is reproducible: the same script writes the same bytes
(the only randomness, chair jitter and laser speckle, is seeded).

Run from the project root::

    .venv/bin/python examples/make_examples.py          # rewrites both examples
    .venv/bin/python examples/make_examples.py --out /tmp/ex
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from mapping.occupancy import from_image, save_map  # noqa: E402

RES = 0.05
WALL = 0.15
DOOR_W = 0.9
FREE, OCC, UNKNOWN = 254, 0, 205
PI = round(math.pi, 4)
HALF_PI = round(math.pi / 2, 4)


class Plan:
    """A floor plan drawn in metres onto a map image (origin = lower-left pixel at 0, 0)."""

    def __init__(self, width_m: float, height_m: float):
        self.w = int(round(width_m / RES))
        self.h = int(round(height_m / RES))
        self.img = np.full((self.h, self.w), UNKNOWN, np.uint8)

    def _px(self, x0, y0, x1, y1):
        c0, c1 = int(round(min(x0, x1) / RES)), int(round(max(x0, x1) / RES))
        r0, r1 = self.h - int(round(max(y0, y1) / RES)), self.h - int(round(min(y0, y1) / RES))
        return r0, r1, c0, c1

    def fill(self, x0, y0, x1, y1, value):
        r0, r1, c0, c1 = self._px(x0, y0, x1, y1)
        self.img[max(r0, 0):r1, max(c0, 0):c1] = value

    def hwall(self, y, x0, x1):
        self.fill(x0 - WALL / 2, y - WALL / 2, x1 + WALL / 2, y + WALL / 2, OCC)

    def vwall(self, x, y0, y1):
        self.fill(x - WALL / 2, y0 - WALL / 2, x + WALL / 2, y1 + WALL / 2, OCC)

    def doorway(self, x, y, horizontal_wall: bool):
        if horizontal_wall:
            self.fill(x - DOOR_W / 2, y - WALL, x + DOOR_W / 2, y + WALL, FREE)
        else:
            self.fill(x - WALL, y - DOOR_W / 2, x + WALL, y + DOOR_W / 2, FREE)

    def obstacle(self, obj):
        """Draw a furniture object's footprint as occupied (what the laser saw)."""
        w, d, _ = obj["size"]
        th = obj.get("theta", 0.0)
        fx, fy = math.cos(th), math.sin(th)
        lx, ly = -fy, fx
        pts = []
        for sd, sw in ((1, -1), (1, 1), (-1, 1), (-1, -1)):
            x = obj["x"] + sd * d / 2 * fx + sw * w / 2 * lx
            y = obj["y"] + sd * d / 2 * fy + sw * w / 2 * ly
            pts.append([x / RES, self.h - y / RES])
        import cv2
        cv2.fillPoly(self.img, [np.rint(np.array(pts)).astype(np.int32)], OCC)

    def speckle(self, rng, n):
        """A few unknown pixels inside free space, as a real laser map has."""
        rows, cols = np.nonzero(self.img == FREE)
        pick = rng.choice(rows.size, size=n, replace=False)
        self.img[rows[pick], cols[pick]] = UNKNOWN


def obj(name, otype, x, y, theta, size, **extra):
    d = {"name": name, "type": otype, "x": round(float(x), 3), "y": round(float(y), 3), "theta": theta,
         "size": [round(s, 3) for s in size]}
    d.update(extra)
    return d


# ------------------------------------------------------------------------------ office
def office():
    """A department floor like paper 000's: a corridor with a hall, five rooms off it."""
    rng = np.random.default_rng(2013)
    p = Plan(25.0, 13.0)
    x0, x1, y0, y1 = 0.5, 24.5, 0.5, 12.5
    p.fill(x0, y0, x1, y1, FREE)
    p.hwall(y0, x0, x1); p.hwall(y1, x0, x1); p.vwall(x0, y0, y1); p.vwall(x1, y0, y1)
    # corridor y 5..7 along the whole floor; the hall x 14.5..24.5 north of it is corridor too
    p.hwall(5.0, x0, x1)
    p.hwall(7.0, x0, 14.5)
    for x in (8.5, 16.5):
        p.vwall(x, y0, 5.0)
    for x in (10.5, 14.5):
        p.vwall(x, 7.0, y1)
    doors = [("door1", 4.5, 5.0, "phdRoom"), ("door2", 12.5, 5.0, "laboratory"),
             ("door3", 20.5, 5.0, "meetingRoom")]
    north_doors = [("door4", 5.5, 7.0, "professorOffice"), ("door5", 12.5, 7.0, "bathroom")]
    for _, x, y, _r in doors + north_doors:
        p.doorway(x, y, True)
    areas = [
        {"name": "phdRoom", "label": "phd room", "x": 3.0, "y": 2.5},
        {"name": "laboratory", "label": "lab", "x": 12.0, "y": 2.5},
        {"name": "meetingRoom", "label": "meeting room", "x": 20.0, "y": 3.0},
        {"name": "professorOffice", "label": "professor office", "x": 4.0, "y": 10.0},
        {"name": "bathroom", "x": 12.5, "y": 9.0},
        {"name": "corridor", "x": 10.0, "y": 6.0},
    ]
    door_size = [DOOR_W, WALL, 2.1]
    objects = []
    for name, x, y, _r in doors:       # south rooms: the door faces the corridor (north)
        objects.append(obj(name, "Door", x, y, HALF_PI, door_size, properties={"color": "brown"}))
    for name, x, y, _r in north_doors:  # north rooms: facing the corridor (south)
        objects.append(obj(name, "Door", x, y, -HALF_PI, door_size, properties={"color": "brown"}))
    objects.append(obj("window1", "Window", x0 + WALL / 2, 6.0, 0.0, [1.2, WALL, 1.0],
                       label="corridor window", properties={"open": False}))
    furniture = [
        obj("desk1", "Desk", 1.6, 1.3, HALF_PI, [1.6, 0.8, 0.75], properties={"color": "white"}),
        obj("desk2", "Desk", 4.2, 1.3, HALF_PI, [1.6, 0.8, 0.75], properties={"color": "white"}),
        obj("desk3", "Desk", 7.4, 3.0, PI, [1.6, 0.8, 0.75], properties={"color": "grey"}),
        obj("desk4", "Desk", 10.4, 1.3, HALF_PI, [1.6, 0.8, 0.75]),
        obj("cabinet1", "Cabinet", 15.8, 2.0, PI, [1.0, 0.5, 1.9], properties={"material": "metal"}),
        obj("table1", "Table", 20.5, 2.2, HALF_PI, [2.4, 1.2, 0.75], label="meeting table"),
        obj("desk5", "Desk", 3.0, 11.4, -HALF_PI, [1.8, 0.9, 0.75], properties={"color": "brown"}),
        obj("bookshelf1", "Bookshelf", 9.9, 10.0, PI, [1.8, 0.4, 2.0]),
        obj("sofa1", "Sofa", 18.0, 12.0, -HALF_PI, [2.0, 0.9, 0.8], properties={"color": "red"}),
    ]
    objects.extend(furniture)
    objects.extend([
        obj("whiteboard1", "Whiteboard", 24.5 - WALL / 2 - 0.03, 2.8, PI, [2.0, 0.06, 1.2]),
        obj("sink1", "Sink", 11.2, 12.15, -HALF_PI, [0.6, 0.45, 0.85]),
        obj("toilet1", "Toilet", 13.9, 11.9, PI, [0.4, 0.7, 0.8]),
        obj("coffeeMachine1", "CoffeeMachine", 24.1, 9.0, PI, [0.4, 0.45, 0.5],
            properties={"color": "black", "on": False}),
        obj("plant1", "Plant", 15.0, 12.0, 0.0, [0.5, 0.5, 1.2]),
    ])
    for f in objects:
        if f["type"] in ("Desk", "Cabinet", "Table", "Bookshelf", "Sofa", "Toilet"):
            p.obstacle(f)
    p.speckle(rng, 60)
    scene = [
        obj("printer1", "Printer", 15.9, 4.2, PI, [0.6, 0.5, 0.5], properties={"color": "white"}),
        obj("emergencyDoor1", "EmergencyDoor", x1, 10.5, PI, [1.2, WALL, 2.1],
            properties={"color": "green"}),
        obj("fireExtinguisher1", "FireExtinguisher", 16.5, 6.8, -HALF_PI, [0.2, 0.2, 0.6],
            properties={"color": "red"}),
        obj("trashBin1", "TrashBin", 8.0, 0.9, HALF_PI, [0.35, 0.35, 0.5]),
    ]
    readme = f"""# Example: office

A department floor like paper 000's experiment (6 areas, 20 objects): a corridor
running the length of the floor, widening into a hall at the east end, with the
phd room, the lab and the meeting room on its south side and the professor's office
and the bathroom on its north side. Each room has one door (0.9 m) onto the corridor;
the corridor's west end has a closed window (`open: false`).

- `map.yaml`, `map.pgm`: {p.w} x {p.h} px at {RES} m/px (25 m x 13 m), walls {WALL} m;
  furniture the laser sees (desks, cabinet, table, bookshelf, sofa, toilet) is drawn
  as occupied.
- `tags.yaml`: 6 area tags and 20 object tags ({', '.join(sorted({o['type'] for o in objects}))}).
- `scene.yaml`: objects present in the building but not yet in the map, for the
  acquisition tour: {', '.join(o['name'] + ' (' + o['type'] + ')' for o in scene)}.

Regenerate with `python examples/make_examples.py` (reproducible, seeded); build with

    semmap init -w world --example office
    semmap query -w world 'position(phdRoom, P)'
"""
    return p, areas, objects, scene, readme


# -------------------------------------------------------------------------------- home
def home():
    """A home of two rooms (living room, kitchen) with 41 objects, a fireplace among them."""
    rng = np.random.default_rng(1303)
    p = Plan(13.0, 9.0)
    x0, x1, y0, y1 = 0.5, 12.5, 0.5, 8.5
    wall_x = 8.0  # living room x0..8, kitchen 8..x1
    p.fill(x0, y0, x1, y1, FREE)
    p.hwall(y0, x0, x1); p.hwall(y1, x0, x1); p.vwall(x0, y0, y1); p.vwall(x1, y0, y1)
    p.vwall(wall_x, y0, y1)
    p.doorway(wall_x, 4.5, False)
    areas = [
        {"name": "livingRoom", "label": "living room", "x": 4.0, "y": 3.5},
        {"name": "kitchen", "x": 10.5, "y": 4.5},
    ]
    W2 = WALL / 2
    # The fireplace stands in the room (the laser sees it) but is not yet in the map:
    # the home tour tags it on line, as in paper 000's Fig. 3.
    fireplace = obj("fireplace1", "Fireplace", x0 + W2 + 0.3, 6.0, 0.0, [1.5, 0.6, 1.1],
                    properties={"material": "stone"})
    objects = [
        obj("door1", "Door", wall_x, 4.5, PI, [DOOR_W, WALL, 2.1], label="kitchen door",
            properties={"color": "white"}),
        obj("frontDoor1", "Door", 3.0, y0, HALF_PI, [DOOR_W, WALL, 2.1], label="front door",
            properties={"color": "brown"}),
        obj("sofa1", "Sofa", 4.0, 7.6, -HALF_PI, [2.2, 0.9, 0.8], properties={"color": "grey"}),
        obj("armchair1", "Armchair", 2.2, 4.2, 0.0, [0.8, 0.8, 0.9], properties={"color": "green"}),
        obj("armchair2", "Armchair", 2.2, 2.6, 0.0, [0.8, 0.8, 0.9], properties={"color": "green"}),
        obj("coffeeTable1", "CoffeeTable", 4.0, 5.8, 0.0, [1.2, 0.6, 0.45]),
        obj("tv1", "Television", 7.8, 2.4, PI, [1.2, 0.1, 0.7], label="tv", properties={"on": False}),
        obj("tvStand1", "Cabinet", 7.6, 2.4, PI, [1.4, 0.45, 0.5], label="tv stand"),
        obj("bookshelf1", "Bookshelf", 6.4, y1 - W2 - 0.2, -HALF_PI, [1.6, 0.35, 2.0]),
        obj("window1", "Window", 0.5 + W2, 2.5, 0.0, [1.4, WALL, 1.2], properties={"open": False}),
        obj("window2", "Window", 5.5, y0 + W2, HALF_PI, [1.4, WALL, 1.2], properties={"open": True}),
        obj("lamp1", "Lamp", 1.1, 7.8, 0.0, [0.4, 0.4, 1.6], label="floor lamp"),
        obj("lamp2", "Lamp", 6.9, 7.7, 0.0, [0.3, 0.3, 0.5], label="table lamp"),
        obj("plant1", "Plant", 7.5, 7.9, 0.0, [0.5, 0.5, 1.0]),
        obj("plant2", "Plant", 1.1, 1.1, 0.0, [0.4, 0.4, 0.8]),
        obj("painting1", "Painting", 4.0, y1 - W2 - 0.03, -HALF_PI, [1.0, 0.04, 0.7]),
        obj("rug1", "Rug", 4.0, 4.6, 0.0, [2.0, 1.4, 0.01]),
        obj("diningTable1", "DiningTable", 5.2, 3.0, 0.0, [1.6, 0.9, 0.75], label="dining table"),
    ]
    for k, (dx, dy, th) in enumerate([(-0.55, 0.8, -HALF_PI), (0.55, 0.8, -HALF_PI),
                                      (-0.55, -0.8, HALF_PI), (0.55, -0.8, HALF_PI)], 1):
        jx, jy = rng.uniform(-0.05, 0.05, 2)
        objects.append(obj(f"chair{k}", "Chair", 5.2 + dx + jx, 3.0 + dy + jy, th,
                           [0.45, 0.45, 0.9], properties={"color": "brown"}))
    kitchen = [
        obj("fridge1", "Fridge", x1 - W2 - 0.35, 7.7, PI, [0.7, 0.7, 1.8], label="fridge"),
        obj("oven1", "Oven", 9.2, y1 - W2 - 0.3, -HALF_PI, [0.6, 0.6, 0.9]),
        obj("sink1", "Sink", 10.0, y1 - W2 - 0.3, -HALF_PI, [0.8, 0.6, 0.9]),
        obj("dishwasher1", "Dishwasher", 10.8, y1 - W2 - 0.3, -HALF_PI, [0.6, 0.6, 0.85]),
        obj("counter1", "Counter", 11.9, 3.5, PI, [3.0, 0.6, 0.9], label="kitchen counter"),
        obj("microwave1", "Microwave", 11.9, 2.8, PI, [0.5, 0.4, 0.3]),
        obj("kettle1", "Kettle", 11.9, 3.6, PI, [0.2, 0.2, 0.25]),
        obj("kitchenTable1", "Table", 10.0, 2.6, 0.0, [1.2, 0.8, 0.75], label="kitchen table"),
        obj("stool1", "Stool", 9.2, 2.6, 0.0, [0.35, 0.35, 0.65]),
        obj("stool2", "Stool", 10.8, 2.6, PI, [0.35, 0.35, 0.65]),
        obj("cupboard1", "Cupboard", 8.6, 1.1, HALF_PI, [0.8, 0.5, 2.0]),
        obj("trashBin1", "TrashBin", 11.9, 1.0, PI, [0.35, 0.35, 0.6]),
        obj("window3", "Window", 10.3, y0 + W2, HALF_PI, [1.2, WALL, 1.0], properties={"open": False}),
        obj("clock1", "Clock", 8.0 + W2 + 0.02, 6.5, 0.0, [0.3, 0.04, 0.3]),
        obj("radiator1", "Radiator", 11.0, y0 + W2 + 0.1, HALF_PI, [1.0, 0.1, 0.6]),
    ]
    objects.extend(kitchen)
    # small things in the living room
    objects.extend([
        obj("remote1", "RemoteControl", 4.2, 5.8, 0.0, [0.05, 0.18, 0.02], label="remote"),
        obj("vase1", "Vase", 3.6, 5.8, 0.0, [0.15, 0.15, 0.3], properties={"color": "blue"}),
        obj("cushion1", "Cushion", 4.6, 7.55, -HALF_PI, [0.45, 0.15, 0.45], properties={"color": "yellow"}),
    ])
    assert len(objects) + 1 == 41, len(objects)  # and the fireplace, in the scene
    # the front door (south wall) is closed: the laser saw it as wall, so it stays wall
    solid = {"Sofa", "Armchair", "CoffeeTable", "Cabinet", "Bookshelf", "Table", "DiningTable", "Chair",
             "Fridge", "Oven", "Sink", "Dishwasher", "Counter", "Cupboard", "Fireplace",
             "Stool", "TrashBin", "Speaker"}
    for o in objects + [fireplace]:
        if o["type"] in solid:
            p.obstacle(o)
    p.speckle(rng, 30)
    scene = [
        fireplace,
        obj("book1", "Book", 6.4, y1 - W2 - 0.2, -HALF_PI, [0.15, 0.22, 0.03], properties={"color": "red"}),
        obj("mug1", "Mug", 10.0, 2.6, 0.0, [0.08, 0.08, 0.1], properties={"color": "white"}),
        obj("laptop1", "Laptop", 5.2, 3.0, 0.0, [0.35, 0.25, 0.02]),
        obj("slippers1", "Slippers", 1.3, 5.0, 0.0, [0.3, 0.3, 0.1]),
    ]
    readme = f"""# Example: home

A home of two rooms like paper 000's second experiment (2 areas, 41 objects: 40 in the
map, and the fireplace, which the home tour tags on line as in the paper's Fig. 3): a
living room with a fireplace, sofa, armchairs, a dining table with four chairs, and a kitchen
through a 0.9 m doorway in the wall between them (`door1`); the front door on the
living room's south wall is closed (drawn as wall).

- `map.yaml`, `map.pgm`: {p.w} x {p.h} px at {RES} m/px (13 m x 9 m), walls {WALL} m;
  the furniture a laser sees is drawn as occupied.
- `tags.yaml`: 2 area tags and {len(objects)} object tags ({len({o['type'] for o in objects})} classes:
  {', '.join(sorted({o['type'] for o in objects}))}).
- `scene.yaml`: objects present but not yet in the map: {', '.join(o['name'] + ' (' + o['type'] + ')' for o in scene)}.

Regenerate with `python examples/make_examples.py` (reproducible, seeded); build with

    semmap init -w world --example home
    semmap query -w world 'position(sofa1, P)'
    semmap demo --example home       # the tour: tag the fireplace, go to it
"""
    return p, areas, objects, scene, readme


def write(out: Path, name: str, plan: Plan, areas, objects, scene, readme) -> None:
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    save_map(from_image(plan.img, resolution=RES, origin=(0.0, 0.0, 0.0)), folder / "map.yaml",
             image_name="map.pgm")
    for f in ("map.yaml", "map.pgm"):
        (folder / f).chmod(0o644)
    dump = lambda doc: yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=110)
    header = f"# {name}: area and object tags (metres, map frame; theta = the way the object faces)\n"
    (folder / "tags.yaml").write_text(header + dump({"areas": areas, "objects": objects}), encoding="utf-8")
    (folder / "scene.yaml").write_text(
        f"# {name}: objects present in the building but not yet in the map (same format as tags)\n"
        + dump({"objects": scene}), encoding="utf-8")
    (folder / "README.md").write_text(readme, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent,
                    help="folder to write office/ and home/ into (default: examples/)")
    args = ap.parse_args(argv)
    for name, make in (("office", office), ("home", home)):
        write(args.out, name, *make())
        print(f"wrote {args.out / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
