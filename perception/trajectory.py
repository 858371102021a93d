"""Trajectory files: the robot's poses along a run, with or without camera frames.

Two formats, both CSV with a header:

* a **frame trajectory** (what the places pipeline reads, :func:`read_trajectory`): a
  folder with ``trajectory.csv`` whose header is ``t,x,y,theta,image[,room,label]``
  (seconds, metres, radians, a PNG path relative to the folder, optionally the true room
  id and place category of each frame) and the frames themselves, written by
  :func:`write_frames` as ``frames/000000.png``, ...;
* a **pose trajectory** (:func:`write_poses` / :func:`read_poses`): one file
  ``t,x,y,theta``, a pose every odometry message, as ``semmap ingest`` saves the path a
  robot drove in a bag.

Poses are in the map frame (REP-103).  Writing is atomic for the pose file (a temporary
file renamed over the old one).

Examples:
    >>> import tempfile, numpy as np
    >>> d = tempfile.mkdtemp()
    >>> p = write_poses(f"{d}/trajectory.csv", [0.0, 0.2], [(1, 2, 0), (1.1, 2, 0.1)])
    >>> read_poses(p)[1].tolist()
    [[1.0, 2.0, 0.0], [1.1, 2.0, 0.1]]
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import cv2
import numpy as np

from kb.files import apply_umask
from perception.places import PlaceError

__all__ = ["TrajectoryFile", "read_trajectory", "write_frames", "write_poses", "read_poses"]


@dataclass(frozen=True)
class TrajectoryFile:
    """A frame trajectory read from disk (see the module docstring for the format).

    Attributes:
        folder: the trajectory folder.
        poses: float array (N, 3) of x, y, theta.
        times: float array (N,) seconds.
        images: image paths, one a frame.
        rooms: true room id of each frame, or None when the file has none.
        labels: true category of each frame, or None when the file has none.
    """

    folder: Path
    poses: np.ndarray
    times: np.ndarray
    images: tuple[Path, ...]
    rooms: tuple[int, ...] | None = None
    labels: tuple[str, ...] | None = None

    def __len__(self) -> int:
        return len(self.images)

    def image(self, i: int) -> np.ndarray:
        """Frame ``i`` as a grey uint8 image."""
        if not self.images[i].is_file():  # OpenCV would log a warning of its own
            raise PlaceError(f"{self.images[i]}: no such image file (frame {i} of {self.folder / 'trajectory.csv'})")
        img = cv2.imread(str(self.images[i]), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise PlaceError(f"{self.images[i]}: not a readable image (frame {i} of {self.folder / 'trajectory.csv'})")
        return img


def write_frames(folder: str | Path, times: Sequence[float], poses: Sequence[Sequence[float]],
                 images: Iterable[np.ndarray], rooms: Sequence[int] | None = None,
                 labels: Sequence[str] | None = None) -> Path:
    """Write a frame trajectory: ``FOLDER/trajectory.csv`` and ``FOLDER/frames/*.png``.

    Args:
        folder: the trajectory folder (created).
        times: seconds, one a frame.
        poses: (x, y, theta) in the map frame, one a frame.
        images: the frames (grey or BGR uint8), in order; may be a generator.
        rooms, labels: the true room id and category of each frame, when known.

    Returns:
        the path of ``trajectory.csv``.
    """
    folder = Path(folder)
    (folder / "frames").mkdir(parents=True, exist_ok=True)
    path = folder / "trajectory.csv"
    truth = rooms is not None and labels is not None
    with open(path, "w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(["t", "x", "y", "theta", "image"] + (["room", "label"] if truth else []))
        for i, (t, pose, img) in enumerate(zip(times, poses, images)):
            name = f"frames/{i:06d}.png"
            if not cv2.imwrite(str(folder / name), img):
                raise PlaceError(f"{folder / name}: could not write the frame")
            row = [f"{t:.3f}", f"{pose[0]:.4f}", f"{pose[1]:.4f}", f"{pose[2]:.4f}", name]
            out.writerow(row + ([int(rooms[i]), labels[i]] if truth else []))
    return path


def read_trajectory(path: str | Path) -> TrajectoryFile:
    """Read a frame trajectory folder (or its ``trajectory.csv``).

    Raises:
        PlaceError: the file is missing, lacks a needed column, or a value is malformed.
    """
    path = Path(path)
    csv_path = path / "trajectory.csv" if path.is_dir() else path
    if not csv_path.is_file():
        raise PlaceError(f"{csv_path}: no such trajectory file (expected a folder with trajectory.csv)")
    folder = csv_path.parent
    try:
        with open(csv_path, newline="", encoding="utf-8") as fh:
            return _read_trajectory_rows(csv.DictReader(fh), csv_path, folder)
    except (UnicodeDecodeError, csv.Error) as exc:
        raise PlaceError(f"{csv_path}: not a CSV text file ({exc})") from None


def _read_trajectory_rows(reader: csv.DictReader, csv_path: Path, folder: Path) -> TrajectoryFile:
    """The frames of an open trajectory.csv (see :func:`read_trajectory`)."""
    need = {"x", "y", "theta", "image"}
    cols = set(reader.fieldnames or ())
    if not need <= cols:
        raise PlaceError(f"{csv_path}: missing column(s) {sorted(need - cols)} (header must have t,x,y,theta,image[,room,label])")
    poses, times, images, rooms, labels = [], [], [], [], []
    for n, row in enumerate(reader, start=2):
        try:
            poses.append((float(row["x"]), float(row["y"]), float(row["theta"])))
            times.append(float(row["t"]) if row.get("t") not in (None, "") else float(n - 2))
            if "room" in cols and row["room"] not in (None, ""):
                rooms.append(int(row["room"]))
        except ValueError as exc:
            raise PlaceError(f"{csv_path}:{n}: malformed number ({exc})") from None
        except TypeError:  # DictReader gives None for the columns a short row lacks
            raise PlaceError(f"{csv_path}:{n}: the row has fewer values than the header has columns") from None
        if not row["image"]:
            raise PlaceError(f"{csv_path}:{n}: empty image path")
        images.append(folder / row["image"])
        if "label" in cols and row["label"]:
            labels.append(row["label"])
    if not images:
        raise PlaceError(f"{csv_path}: no frames")
    return TrajectoryFile(
        folder=folder,
        poses=np.asarray(poses, float),
        times=np.asarray(times, float),
        images=tuple(images),
        rooms=tuple(rooms) if len(rooms) == len(images) else None,
        labels=tuple(labels) if len(labels) == len(images) else None,
    )


def write_poses(path: str | Path, times: Sequence[float], poses: Sequence[Sequence[float]]) -> Path:
    """Write a pose trajectory (``t,x,y,theta``) atomically; returns its path."""
    path = Path(path)
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(["t", "x", "y", "theta"])
    for t, (x, y, th) in zip(times, poses):
        out.writerow([f"{t:.3f}", f"{x:.4f}", f"{y:.4f}", f"{th:.4f}"])
    fd, tmp = tempfile.mkstemp(dir=str(path.parent), prefix=f".{path.name}.", suffix=".tmp")
    apply_umask(fd)  # mkstemp makes it 0600: as the user's umask says
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(buf.getvalue())
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_poses(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """A pose trajectory as (times (N,), poses (N, 3)).

    Raises:
        PlaceError: the file is missing, lacks a column, or a value is malformed.
    """
    path = Path(path)
    if not path.is_file():
        raise PlaceError(f"{path}: no such trajectory file")
    times, poses = [], []
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        if not {"t", "x", "y", "theta"} <= set(reader.fieldnames or ()):
            raise PlaceError(f"{path}: the header must be t,x,y,theta")
        for n, row in enumerate(reader, start=2):
            try:
                times.append(float(row["t"]))
                poses.append((float(row["x"]), float(row["y"]), float(row["theta"])))
            except (TypeError, ValueError):
                raise PlaceError(f"{path}:{n}: malformed row") from None
    return np.asarray(times, float), np.asarray(poses, float).reshape(-1, 3)
