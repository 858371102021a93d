"""Occupancy maps in the ROS map_server format (yaml + pgm/png), with its exact semantics.

A map is an image plus a yaml file::

    image: map.pgm            # relative to the yaml file's folder
    resolution: 0.05          # metres per pixel, > 0
    origin: [-10.0, -10.0, 0.0]   # pose (x, y, yaw) of the LOWER-LEFT pixel
    negate: 0                 # 0/1 (or false/true)
    occupied_thresh: 0.65
    free_thresh: 0.196
    mode: trinary             # optional: trinary (default), scale, raw

Each pixel's value ``v`` (the mean of its colour channels) becomes, as map_server's
``image_loader.cpp`` computes it: ``v = 255 - v`` when ``negate``; ``p = (255 - v) / 255``;
``p > occupied_thresh`` -> 100 (occupied), ``p < free_thresh`` -> 0 (free), otherwise
-1 (unknown) in trinary mode, ``1 + 98 * (p - free) / (occ - free)`` in scale mode (or -1
for a fully transparent pixel), and ``v`` itself in raw mode.

Image row 0 is the *top* of the map; the origin is the lower-left pixel, so world y grows
upwards while rows grow downwards (the row flip). A non-zero origin yaw is refused with a
message (map_server and move_base ignore it, which would place a rotated map wrongly).
Unknown yaml keys are ignored, as map_server ignores them, and listed in
:attr:`OccupancyMap.notes`. A binary PGM with maxval < 255 is scaled as map_server's
loader scales it. An image whose header claims (or that decodes to) more than
:data:`MAX_PIXELS` pixels is refused before it is allocated. :func:`save_map` keeps the
original image file (its bytes, format and channels) when the map was read from one.
"""

from __future__ import annotations

import enum
import math
import os
import re
import tempfile
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from kb.errors import SemmapError
from kb.files import apply_umask

__all__ = ["MapError", "Mode", "OccupancyMap", "load_map", "save_map", "from_image", "MAX_PIXELS"]


class MapError(SemmapError):
    """A map (or a pose on it) is malformed; the message names the file and field."""


class Mode(enum.Enum):
    """How pixel values become occupancy values (map_server's ``mode``)."""

    TRINARY = "trinary"
    """Occupied (100), free (0) or unknown (-1)."""
    SCALE = "scale"
    """Occupied, free, and values 1..99 in between (unknown only when fully transparent)."""
    RAW = "raw"
    """The (negated) grey value itself, 0..255, stored in int8 as map_server does."""


_KNOWN_KEYS = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}


def _occupancy_from_grey(
    grey: np.ndarray,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    mode: Mode,
    transparent: np.ndarray | None = None,
) -> np.ndarray:
    """map_server's per-pixel rule on a grey (float or uint8) image; see the module doc.

    A uint8 image (without a transparency mask) goes through a 256-entry table of the
    same rule: the same values, without float images of the map's size (800 MB each on
    a map of 10^8 px).
    """
    if grey.dtype == np.uint8 and transparent is None:
        table = _occupancy_from_grey(np.arange(256, dtype=np.float64), negate,
                                     occupied_thresh, free_thresh, mode)
        return cv2.LUT(grey, table.view(np.uint8)).view(np.int8)
    v = grey.astype(np.float64)
    if negate:
        v = 255.0 - v
    if mode is Mode.RAW:
        # map_server writes the (double) value into an int8 slot: values above 127 wrap.
        return np.floor(v).astype(np.uint8).view(np.int8)
    p = (255.0 - v) / 255.0
    out = np.full(grey.shape, -1, dtype=np.int8)
    occ = p > occupied_thresh
    free = p < free_thresh
    if mode is Mode.SCALE:
        mid = ~occ & ~free
        span = occupied_thresh - free_thresh
        if span > 0:
            ratio = (p - free_thresh) / span
            scaled = np.trunc(1.0 + 98.0 * ratio)
            out[mid] = np.clip(scaled[mid], -128, 127).astype(np.int8)
        if transparent is not None:
            out[mid & transparent] = -1
    out[occ] = 100
    out[free] = 0
    return out


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """A metric occupancy map with map_server semantics.

    Attributes:
        image: uint8 (H, W) grey image as in the file (mean of the colour channels), row 0
            = top.
        resolution: metres per pixel.
        origin: pose (x, y, yaw) of the lower-left pixel, metres and radians.
        negate: whether white means occupied.
        occupied_thresh: probability above which a pixel is occupied.
        free_thresh: probability below which a pixel is free.
        mode: how values become occupancy (:class:`Mode`).
        image_path: the image file this map was read from, if any.
        notes: what loading it ignored (unknown yaml fields), for the user to read.

    Examples:
        >>> import numpy as np
        >>> m = from_image(np.array([[255, 0], [255, 255]], dtype=np.uint8), resolution=0.5)
        >>> m.occupancy.tolist()
        [[0, 100], [0, 0]]
        >>> m.pixel_to_world(0, 1)      # the top-right pixel's centre
        (0.75, 0.75)
        >>> m.world_to_pixel(0.75, 0.75)
        (0, 1)
    """

    image: np.ndarray
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    negate: bool = False
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    mode: Mode = Mode.TRINARY
    image_path: Path | None = None
    _exact_occupancy: np.ndarray | None = field(default=None, repr=False)
    notes: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        where = str(self.image_path) if self.image_path else "map"
        img = self.image
        if not isinstance(img, np.ndarray) or img.ndim != 2 or img.dtype != np.uint8:
            raise MapError(f"{where}: image must be a uint8 (H, W) array, got "
                           f"{getattr(img, 'dtype', type(img).__name__)} {getattr(img, 'shape', '')}")
        if img.shape[0] == 0 or img.shape[1] == 0:
            raise MapError(f"{where}: image is empty, shape {img.shape}")
        _check_resolution(self.resolution, where)
        object.__setattr__(self, "origin", _check_origin(self.origin, where))
        _check_thresholds(self.occupied_thresh, self.free_thresh, where)
        if not isinstance(self.mode, Mode):
            raise MapError(f"{where}: mode must be a Mode, got {self.mode!r}")

    # ----------------------------------------------------------------- derived layers
    @property
    def height(self) -> int:
        """Number of pixel rows."""
        return int(self.image.shape[0])

    @property
    def width(self) -> int:
        """Number of pixel columns."""
        return int(self.image.shape[1])

    @cached_property
    def occupancy(self) -> np.ndarray:
        """int8 (H, W): 100 occupied, 0 free, -1 unknown (SCALE: 1..99; RAW: the value)."""
        if self._exact_occupancy is not None:
            out = self._exact_occupancy
        else:
            out = _occupancy_from_grey(self.image, self.negate, self.occupied_thresh,
                                       self.free_thresh, self.mode)
        out.setflags(write=False)
        return out

    @cached_property
    def free(self) -> np.ndarray:
        """bool (H, W): pixels whose occupancy is 0 (free)."""
        out = self.occupancy == 0
        out.setflags(write=False)
        return out

    @cached_property
    def occupied(self) -> np.ndarray:
        """bool (H, W): pixels whose occupancy is 100 (occupied)."""
        out = self.occupancy == 100
        out.setflags(write=False)
        return out

    # ------------------------------------------------------------ world <-> pixel
    def world_to_pixel(self, x: float, y: float) -> tuple[int, int]:
        """The (row, col) of the pixel holding world point (x, y); row 0 = top.

        The result may lie outside the image; check with :meth:`contains`.
        """
        ox, oy, _ = self.origin
        col = math.floor((x - ox) / self.resolution)
        row = self.height - 1 - math.floor((y - oy) / self.resolution)
        return int(row), int(col)

    def pixel_to_world(self, row: int | float, col: int | float) -> tuple[float, float]:
        """World (x, y) of the centre of pixel (row, col)."""
        ox, oy, _ = self.origin
        x = ox + (col + 0.5) * self.resolution
        y = oy + (self.height - 1 - row + 0.5) * self.resolution
        return float(x), float(y)

    def contains(self, x: float, y: float) -> bool:
        """Whether world point (x, y) falls on a pixel of the map."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        row, col = self.world_to_pixel(x, y)
        return 0 <= row < self.height and 0 <= col < self.width


# -------------------------------------------------------------------- validation
def _is_number(v: Any) -> bool:
    """A finite int or float (not a bool)."""
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:  # an int too big for a float
        return False


def _check_resolution(res: Any, where: str) -> None:
    if not _is_number(res) or res <= 0:
        raise MapError(f"{where}: resolution must be a number > 0, got {res!r}")


def _check_origin(origin: Any, where: str) -> tuple[float, float, float]:
    if not isinstance(origin, (list, tuple)) or len(origin) != 3 or not all(
        _is_number(v) for v in origin
    ):
        raise MapError(f"{where}: origin must be [x, y, yaw] (3 finite numbers), got {origin!r}")
    return (float(origin[0]), float(origin[1]), float(origin[2]))


def _check_thresholds(occ: Any, free: Any, where: str) -> None:
    for key, v in (("occupied_thresh", occ), ("free_thresh", free)):
        if not _is_number(v) or not 0.0 <= v <= 1.0:
            raise MapError(f"{where}: {key} must be a number in [0, 1], got {v!r}")
    if free > occ:
        raise MapError(f"{where}: free_thresh ({free}) must not exceed occupied_thresh ({occ})")


def _parse_negate(v: Any, where: str) -> bool:
    if isinstance(v, bool):
        return v
    if isinstance(v, int) and v in (0, 1):
        return bool(v)
    raise MapError(f"{where}: negate must be 0 or 1, got {v!r}")


def _parse_mode(v: Any, where: str) -> Mode:
    try:
        return Mode(str(v).lower()) if isinstance(v, str) else Mode(v)
    except (ValueError, TypeError):
        raise MapError(f"{where}: mode must be one of trinary, scale, raw; got {v!r}") from None


MAX_PIXELS = 150_000_000
"""The largest map image read (about 12,000 x 12,000 px): a header claiming more, or an
image that decodes to more, is refused before gigabytes are allocated."""

_PNM_TOKEN = re.compile(rb"(?:\s|#[^\n]*\n)*(\S+)")


def _pnm_header(data: bytes) -> tuple[bytes, int, int, int] | None:
    """(magic, width, height, maxval) of a PNM image (``P1``..``P6``), or None."""
    if len(data) < 2 or data[:1] != b"P" or data[1:2] not in b"123456":
        return None
    pos, vals = 2, []
    want = 2 if data[1:2] in b"14" else 3
    while len(vals) < want:
        m = _PNM_TOKEN.match(data, pos)
        if m is None or not m.group(1).isdigit():
            return None
        vals.append(int(m.group(1)))
        pos = m.end()
    return data[:2], vals[0], vals[1], (vals[2] if want == 3 else 1)


def _claimed_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) an image's header claims, for PNM and PNG; None for others."""
    pnm = _pnm_header(data[:4096])
    if pnm is not None:
        return pnm[1], pnm[2]
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 24 and data[12:16] == b"IHDR":
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    return None


def _check_pixels(w: int, h: int, path: Path, where: str, what: str) -> None:
    if w * h > MAX_PIXELS:
        raise MapError(f"{where}: image {path} {what} {w} x {h} px, more than the "
                       f"{MAX_PIXELS:,} px a map may have; crop or downsample it")


def _read_image(path: Path, where: str) -> tuple[np.ndarray, np.ndarray | None]:
    """(the 8-bit pixels, (H, W) or (H, W, C); the alpha == 0 mask, or None without alpha).

    A binary PGM whose maxval is below 255 is scaled to 0..255 as map_server's image
    loader (SDL_image) scales it: ``v * 255 // maxval``.
    """
    if not path.is_file():
        raise MapError(f"{where}: image file {path} does not exist")
    data = np.fromfile(str(path), dtype=np.uint8)
    head = data[:4096].tobytes()
    claimed = _claimed_size(head)
    if claimed is not None:
        _check_pixels(*claimed, path, where, "claims")
    img = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    if img is None:
        raise MapError(f"{where}: image {path} is not a readable image")
    _check_pixels(img.shape[1], img.shape[0], path, where, "decodes to")
    pnm = _pnm_header(head)
    if pnm is not None and pnm[0] in (b"P5", b"P6") and 0 < pnm[3] < 255 and img.dtype == np.uint8:
        img = np.minimum(img.astype(np.uint16) * 255 // pnm[3], 255).astype(np.uint8)
    if img.dtype == np.uint16:  # a 16-bit image: keep its high byte (8-bit semantics)
        img = (img >> 8).astype(np.uint8)
    if img.dtype != np.uint8:
        raise MapError(f"{where}: image {path} must be 8-bit, got {img.dtype}")
    if img.ndim == 2:
        return img, None
    channels = img.shape[2]
    if channels == 1:
        return img[:, :, 0], None
    has_alpha = channels in (2, 4)
    return img, (img[:, :, -1] == 0 if has_alpha else None)  # averaged by the caller


def load_map(yaml_path: str | os.PathLike) -> OccupancyMap:
    """Read a ROS map_server map (yaml + image).

    Args:
        yaml_path: the map's yaml file; its ``image`` is relative to the yaml's folder.

    Returns:
        The map, its occupancy computed exactly as map_server does.

    Raises:
        MapError: an unreadable file, a missing or invalid field (named in the message).
    """
    path = Path(yaml_path)
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{where}: cannot read the map file ({exc.__class__.__name__}: {exc})") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        msg = str(exc).replace("\n", " ")
        raise MapError(f"{where}: not valid YAML ({msg})") from None
    if not isinstance(doc, dict):
        raise MapError(f"{where}: must be a YAML mapping with image, resolution, origin, ...; "
                       f"got {type(doc).__name__}")
    # map_server ignores the keys it does not know: so do we, but say so.
    notes = tuple(f"{where}: unknown field {str(k)!r} ignored (known: "
                  f"{', '.join(sorted(_KNOWN_KEYS))})" for k in sorted(map(str, doc))
                  if k not in _KNOWN_KEYS)
    for key in ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"):
        if key not in doc:
            raise MapError(f"{where}: missing field {key!r}")
    image_name = doc["image"]
    if not isinstance(image_name, str) or not image_name.strip():
        raise MapError(f"{where}: image must be a file name, got {image_name!r}")
    _check_resolution(doc["resolution"], where)
    origin = _check_origin(doc["origin"], where)
    if abs(math.remainder(origin[2], 2 * math.pi)) > 1e-9:
        raise MapError(f"{where}: origin yaw {origin[2]!r} is not 0: semmap does not rotate "
                       f"maps (map_server and move_base ignore the yaw, so the map would be "
                       f"placed wrongly); rotate the image and set the yaw to 0")
    negate = _parse_negate(doc["negate"], where)
    occ_t, free_t = doc["occupied_thresh"], doc["free_thresh"]
    _check_thresholds(occ_t, free_t, where)
    mode = _parse_mode(doc.get("mode", "trinary"), where)

    image_path = Path(image_name)
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    raw, transparent = _read_image(image_path, f"{where}: field 'image'")
    exact = None
    if raw.ndim == 3:
        channels = raw.shape[2]
        # map_server: alpha is averaged in with the colours in trinary mode only.
        avg_channels = channels if (mode is Mode.TRINARY or transparent is None) else channels - 1
        mean = raw[:, :, :avg_channels].astype(np.float64).mean(axis=2)
        grey = np.clip(np.rint(mean), 0, 255).astype(np.uint8)
        exact = _occupancy_from_grey(mean, negate, float(occ_t), float(free_t), mode, transparent)
    else:
        grey = raw
    return OccupancyMap(
        image=grey, resolution=float(doc["resolution"]), origin=origin, negate=negate,
        occupied_thresh=float(occ_t), free_thresh=float(free_t), mode=mode,
        image_path=image_path, _exact_occupancy=exact, notes=notes,
    )


def _atomic_write(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(dir=str(path.parent), prefix=f".{path.name}.", suffix=".tmp")
    apply_umask(fd)  # mkstemp makes it 0600: as the user's umask says
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def save_map(m: OccupancyMap, yaml_path: str | os.PathLike, image_name: str | None = None,
             *, keep_original: bool = True) -> str:
    """Write ``m`` as a map_server map: the yaml and its image beside it.

    When ``m`` was read from an image file (and ``keep_original``), that file's bytes are
    copied unchanged, under ``image_name`` with the original's suffix, so nothing of it is
    lost (an RGBA scale-mode map keeps its alpha, a PGM its maxval); otherwise the grey
    image is written as a binary PGM (P5). Each file is written to a temporary file,
    fsync'd and renamed, so a reader never sees a half-written map. The image is written
    first, so the yaml never names a missing one.

    Args:
        m: the map.
        yaml_path: where to write the yaml.
        image_name: the image's file name in the yaml's folder (default: yaml stem + .pgm).
        keep_original: copy the image file the map was read from, when there is one.

    Returns:
        The file name of the image written.
    """
    ypath = Path(yaml_path)
    name = image_name or (ypath.stem + ".pgm")
    if Path(name).name != name:
        raise MapError(f"{ypath}: image_name must be a plain file name, got {name!r}")
    src = m.image_path
    if keep_original and src is not None and Path(src).is_file():
        name = Path(name).stem + Path(src).suffix.lower()
        img_bytes = Path(src).read_bytes()
    elif name.lower().endswith(".pgm"):
        header = f"P5\n{m.width} {m.height}\n255\n".encode("ascii")
        img_bytes = header + np.ascontiguousarray(m.image).tobytes()
    else:
        ok, buf = cv2.imencode(Path(name).suffix or ".png", m.image)
        if not ok:
            raise MapError(f"{ypath}: cannot encode the image as {name!r}")
        img_bytes = buf.tobytes()
    doc = {
        "image": name,
        "resolution": float(m.resolution),
        "origin": [float(v) for v in m.origin],
        "negate": int(m.negate),
        "occupied_thresh": float(m.occupied_thresh),
        "free_thresh": float(m.free_thresh),
        "mode": m.mode.value,
    }
    _atomic_write(ypath.parent / name, img_bytes)
    _atomic_write(ypath, yaml.safe_dump(doc, sort_keys=False).encode("utf-8"))
    return name


def from_image(
    path_or_array: str | os.PathLike | np.ndarray,
    resolution: float = 0.05,
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
    *,
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.196,
    mode: Mode = Mode.TRINARY,
) -> OccupancyMap:
    """A plain image (a floor plan PNG, or a grey array) as a map, without a yaml.

    Colour images are averaged over their colour channels (alpha ignored).

    Raises:
        MapError: an unreadable image or bad parameters.
    """
    if isinstance(path_or_array, np.ndarray):
        arr, image_path = path_or_array, None
        if arr.ndim == 3:
            arr = np.clip(np.rint(arr[:, :, :3].astype(np.float64).mean(axis=2)), 0, 255).astype(np.uint8)
    else:
        image_path = Path(path_or_array)
        raw, transparent = _read_image(image_path, str(image_path))
        if raw.ndim == 3:
            channels = raw.shape[2] - (1 if transparent is not None else 0)
            arr = np.clip(np.rint(raw[:, :, :channels].astype(np.float64).mean(axis=2)), 0, 255)
            arr = arr.astype(np.uint8)
        else:
            arr = raw
    return OccupancyMap(image=arr, resolution=resolution, origin=tuple(origin), negate=negate,
                        occupied_thresh=occupied_thresh, free_thresh=free_thresh, mode=mode,
                        image_path=image_path)
