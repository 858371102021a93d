"""mapping/occupancy.py: map_server maps, their semantics and world <-> pixel conversion."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kb.errors import SemmapError
from mapping.occupancy import MapError, Mode, OccupancyMap, from_image, load_map, save_map

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
MAPS = DATA / "maps"


def _write_map(folder: Path, pixels: np.ndarray, **fields) -> Path:
    cv2.imwrite(str(folder / "m.pgm"), pixels)
    doc = {"image": "m.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc.update(fields)
    doc = {k: v for k, v in doc.items() if v is not _DROP}
    path = folder / "m.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


_DROP = object()


# ------------------------------------------------------------------ real robot maps
def test_turtlebot3_map_loads_with_its_size_resolution_and_origin():
    m = load_map(MAPS / "turtlebot3_world.yaml")
    assert (m.width, m.height) == (384, 384)
    assert m.resolution == pytest.approx(0.05)
    assert m.origin == (-10.0, -10.0, 0.0)
    assert m.mode is Mode.TRINARY and m.negate is False


def test_willow_map_free_and_occupied_counts_follow_the_thresholds():
    m = load_map(MAPS / "willow-2010-02-18-0.10.yaml")
    assert (m.width, m.height) == (566, 608)
    raw = cv2.imread(str(MAPS / "willow-2010-02-18-0.10.pgm"), cv2.IMREAD_GRAYSCALE)
    p = (255.0 - raw) / 255.0
    assert int(m.free.sum()) == int((p < 0.196).sum())
    assert int(m.occupied.sum()) == int((p > 0.65).sum())
    unknown = int((m.occupancy == -1).sum())
    assert unknown == raw.size - int(m.free.sum()) - int(m.occupied.sum())
    assert m.free.sum() > 100_000 and m.occupied.sum() > 0


def test_turtlebot3_map_keeps_the_image_row_order():
    m = load_map(MAPS / "turtlebot3_world.yaml")
    raw = cv2.imread(str(MAPS / "turtlebot3_world.pgm"), cv2.IMREAD_GRAYSCALE)
    assert np.array_equal(m.image, raw)
    assert np.array_equal(m.occupied, raw == 0)


def test_row_zero_is_the_top_of_the_map():
    m = load_map(MAPS / "turtlebot3_world.yaml")
    # The lower-left pixel (last row, first column) sits at the origin.
    assert m.pixel_to_world(m.height - 1, 0) == pytest.approx((-10.0 + 0.025, -10.0 + 0.025))
    # The top-left pixel is height * resolution above it.
    assert m.pixel_to_world(0, 0) == pytest.approx((-10.0 + 0.025, -10.0 + 383.5 * 0.05))
    assert m.world_to_pixel(-9.99, -9.99) == (383, 0)
    assert m.world_to_pixel(-9.99, 9.19) == (0, 0)


# ---------------------------------------------------------------------- semantics
def test_negate_makes_black_free_and_white_occupied(tmp_path):
    img = np.array([[0, 255]], np.uint8)
    m = load_map(_write_map(tmp_path, img, negate=1))
    assert m.occupancy.tolist() == [[0, 100]]


def test_trinary_mode_marks_values_between_thresholds_unknown(tmp_path):
    img = np.array([[255, 205, 0]], np.uint8)
    m = load_map(_write_map(tmp_path, img))
    assert m.occupancy.tolist() == [[0, -1, 100]]


def test_scale_mode_gives_values_between_the_thresholds_as_map_server(tmp_path):
    img = np.array([[255, 128, 0]], np.uint8)
    m = load_map(_write_map(tmp_path, img, mode="scale"))
    p = (255 - 128) / 255
    expected = int(1 + 98 * (p - 0.196) / (0.65 - 0.196))
    assert m.occupancy.tolist() == [[0, expected, 100]]


def test_raw_mode_keeps_the_grey_value(tmp_path):
    img = np.array([[0, 100, 127]], np.uint8)
    m = load_map(_write_map(tmp_path, img, mode="raw"))
    assert m.occupancy.tolist() == [[0, 100, 127]]


def test_colour_image_is_averaged_over_its_channels(tmp_path):
    img = np.zeros((1, 2, 3), np.uint8)
    img[0, 0] = (255, 255, 255)
    img[0, 1] = (255, 0, 0)  # mean 85 -> p = 0.667 > 0.65: occupied
    cv2.imwrite(str(tmp_path / "c.png"), img)
    (tmp_path / "c.yaml").write_text(
        "image: c.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    m = load_map(tmp_path / "c.yaml")
    assert m.occupancy.tolist() == [[0, 100]]
    assert m.image.tolist() == [[255, 85]]


def test_saved_map_loads_back_equal(tmp_path):
    m = load_map(MAPS / "willow-2010-02-18-0.10.yaml")
    save_map(m, tmp_path / "copy.yaml")
    back = load_map(tmp_path / "copy.yaml")
    assert (tmp_path / "copy.pgm").is_file()
    assert np.array_equal(back.image, m.image)
    assert np.array_equal(back.occupancy, m.occupancy)
    assert (back.resolution, back.origin, back.negate, back.mode) == (
        m.resolution, m.origin, m.negate, m.mode)
    assert (back.occupied_thresh, back.free_thresh) == (m.occupied_thresh, m.free_thresh)


def test_save_leaves_no_temporary_files(tmp_path):
    m = from_image(np.full((4, 5), 255, np.uint8))
    save_map(m, tmp_path / "a.yaml", image_name="a_img.pgm")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.yaml", "a_img.pgm"]


def test_from_image_reads_a_floor_plan_png():
    m = from_image(DATA / "rooms" / "office_a.png", resolution=0.05)
    assert (m.height, m.width) == (685, 1194)
    assert m.free.sum() > 0 and m.occupied.sum() > 0


def test_occupancy_layers_are_read_only():
    m = from_image(np.full((2, 2), 255, np.uint8))
    with pytest.raises(ValueError):
        m.occupancy[0, 0] = 100


# ---------------------------------------------------------------------- bad maps
@pytest.mark.parametrize("field, value, needle", [
    ("image", _DROP, "missing field 'image'"),
    ("resolution", -0.05, "resolution"),
    ("resolution", "fine", "resolution"),
    ("origin", [1.0, 2.0], "origin"),
    ("negate", 2, "negate"),
    ("occupied_thresh", 1.5, "occupied_thresh"),
    ("free_thresh", 0.9, "free_thresh"),
    ("mode", "fuzzy", "mode"),
    ("origin", [0.0, 0.0, 0.5], "origin yaw 0.5 is not 0"),
])
def test_malformed_map_raises_map_error_naming_the_field(tmp_path, field, value, needle):
    path = _write_map(tmp_path, np.full((3, 3), 255, np.uint8), **{field: value})
    with pytest.raises(MapError, match=needle) as info:
        load_map(path)
    assert str(path) in str(info.value)


def test_unknown_yaml_field_is_ignored_and_noted_as_map_server_does(tmp_path):
    m = load_map(_write_map(tmp_path, np.full((3, 3), 255, np.uint8), colour="red",
                            origin=[0.0, 0.0, 2 * math.pi]))
    assert m.free.all()
    assert len(m.notes) == 1 and "unknown field 'colour' ignored" in m.notes[0]


def test_pgm_with_maxval_below_255_is_scaled_as_map_server_scales_it(tmp_path):
    # map_server's loader (SDL_image) scales v to v * 255 // maxval: 100 -> white (free),
    # 50 -> 127 (p = 0.502: unknown), 0 -> black (occupied).
    (tmp_path / "m.pgm").write_bytes(b"P5\n3 1\n100\n" + bytes([100, 50, 0]))
    doc = {"image": "m.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))
    m = load_map(tmp_path / "m.yaml")
    assert m.image.tolist() == [[255, 127, 0]]
    assert m.occupancy.tolist() == [[0, -1, 100]]


@pytest.mark.parametrize("header", [b"P5\n50000 50000\n255\n", b"P2\n50000 50000\n255\n0\n"])
def test_a_header_claiming_a_huge_image_is_refused_before_decoding(tmp_path, header):
    (tmp_path / "m.pgm").write_bytes(header + bytes(64))
    doc = {"image": "m.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(MapError, match=r"claims 50000 x 50000 px"):
        load_map(tmp_path / "m.yaml")


def test_a_small_png_that_decodes_to_a_huge_image_is_refused(tmp_path):
    import zlib
    w = h = 20000
    raw = zlib.compress(b"".join(b"\x00" + bytes(w) for _ in range(8)), 9)  # a valid start

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (len(body).to_bytes(4, "big") + kind + body
                + zlib.crc32(kind + body).to_bytes(4, "big"))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", w.to_bytes(4, "big") + h.to_bytes(4, "big")
                                         + bytes([8, 0, 0, 0, 0]))
           + chunk(b"IDAT", raw) + chunk(b"IEND", b""))
    assert len(png) < 100_000
    path = tmp_path / "plan.png"
    path.write_bytes(png)
    with pytest.raises(MapError, match=r"20000 x 20000 px, more than"):
        from_image(path)


def test_saved_map_keeps_the_original_image_and_mode(tmp_path):
    rgba = np.zeros((4, 5, 4), np.uint8)
    rgba[..., :3] = 200
    rgba[..., 3] = 255
    rgba[0, 0, 3] = 0                    # fully transparent: unknown in scale mode
    rgba[1, 1, :3] = 120                 # between the thresholds: a scaled value
    cv2.imwrite(str(tmp_path / "m.png"), rgba)
    doc = {"image": "m.png", "resolution": 0.05, "origin": [1.0, 2.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "scale"}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))
    m = load_map(tmp_path / "m.yaml")
    out = tmp_path / "world"
    out.mkdir()
    assert save_map(m, out / "map.yaml", image_name="map.pgm") == "map.png"
    assert (out / "map.png").read_bytes() == (tmp_path / "m.png").read_bytes()
    back = load_map(out / "map.yaml")
    assert back.mode is Mode.SCALE
    assert np.array_equal(back.occupancy, m.occupancy)
    assert back.occupancy[0, 0] == -1 and 0 < back.occupancy[1, 1] < 100


def test_missing_image_file_raises_map_error_naming_it(tmp_path):
    path = _write_map(tmp_path, np.full((3, 3), 255, np.uint8), image="nowhere.pgm")
    with pytest.raises(MapError, match="nowhere.pgm"):
        load_map(path)


def test_unreadable_image_raises_map_error(tmp_path):
    path = _write_map(tmp_path, np.full((3, 3), 255, np.uint8))
    (tmp_path / "m.pgm").write_bytes(b"this is not an image")
    with pytest.raises(MapError, match="not a readable image"):
        load_map(path)


def test_missing_yaml_file_raises_map_error(tmp_path):
    with pytest.raises(MapError, match="cannot read"):
        load_map(tmp_path / "absent.yaml")


def test_map_error_is_a_semmap_error():
    assert issubclass(MapError, SemmapError)


_values = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 300), st.floats(allow_nan=True),
    st.text(max_size=8), st.lists(st.floats(-1e3, 1e3), max_size=4),
    st.sampled_from(["m.pgm", "trinary", "scale", "raw", "absent.pgm"]),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fields=st.dictionaries(
    st.sampled_from(["image", "resolution", "origin", "negate", "occupied_thresh",
                     "free_thresh", "mode", "extra"]), _values, max_size=8),
    keep=st.sets(st.sampled_from(["image", "resolution", "origin", "negate",
                                  "occupied_thresh", "free_thresh"])))
def test_any_yaml_gives_a_map_or_a_map_error(tmp_path, fields, keep):
    good = {"image": "m.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc = {k: v for k, v in good.items() if k in keep}
    doc.update(fields)
    cv2.imwrite(str(tmp_path / "m.pgm"), np.full((3, 4), 200, np.uint8))
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(doc))
    try:
        m = load_map(path)
    except MapError as exc:
        assert "\n" not in str(exc)
        return
    assert isinstance(m, OccupancyMap)
    assert m.occupancy.shape == (3, 4) and m.resolution > 0


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=60))
def test_any_text_as_yaml_gives_a_map_or_a_map_error(tmp_path, text):
    path = tmp_path / "t.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        load_map(path)
    except MapError:
        pass


# --------------------------------------------------------------- world <-> pixel
_maps = st.builds(
    lambda h, w, res, ox, oy: from_image(np.full((h, w), 255, np.uint8), resolution=res,
                                         origin=(ox, oy, 0.0)),
    st.integers(1, 50), st.integers(1, 50), st.floats(0.01, 1.0),
    st.floats(-100, 100), st.floats(-100, 100))


@given(m=_maps, data=st.data())
def test_pixel_centre_round_trips_to_the_same_pixel(m, data):
    row = data.draw(st.integers(0, m.height - 1))
    col = data.draw(st.integers(0, m.width - 1))
    x, y = m.pixel_to_world(row, col)
    assert m.world_to_pixel(x, y) == (row, col)
    assert m.contains(x, y)


@given(m=_maps, fx=st.floats(0, 0.999), fy=st.floats(0, 0.999))
def test_world_point_is_within_half_a_pixel_of_its_pixel_centre(m, fx, fy):
    x = m.origin[0] + fx * m.width * m.resolution
    y = m.origin[1] + fy * m.height * m.resolution
    row, col = m.world_to_pixel(x, y)
    cx, cy = m.pixel_to_world(row, col)
    assert abs(cx - x) <= m.resolution / 2 + 1e-9
    assert abs(cy - y) <= m.resolution / 2 + 1e-9


def test_points_off_the_map_are_not_contained():
    m = from_image(np.full((10, 20), 255, np.uint8), resolution=0.1, origin=(1.0, 2.0, 0.0))
    assert m.contains(1.0, 2.0) and m.contains(2.99, 2.99)
    assert not m.contains(0.99, 2.5)
    assert not m.contains(3.0, 2.5)
    assert not m.contains(1.5, 3.0)
    assert not m.contains(math.nan, 2.5)
