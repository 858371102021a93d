"""Files as the user's umask says: a file semmap writes through a temporary file
(``tempfile.mkstemp``, which makes it 0600) gets the mode ``open()`` would give it.

Pure Python, no Prolog engine: every part may use it.

Examples:
    >>> 0 <= new_file_mode() <= 0o666
    True
"""

from __future__ import annotations

import os

__all__ = ["new_file_mode", "apply_umask"]

_MODE: int | None = None


def new_file_mode() -> int:
    """``0o666`` less the process's umask (read without changing it, so threads are safe)."""
    global _MODE
    if _MODE is None:
        mask = None
        try:
            with open("/proc/self/status", encoding="ascii", errors="replace") as f:
                for line in f:
                    if line.startswith("Umask:"):
                        mask = int(line.split()[1], 8)
                        break
        except (OSError, ValueError):
            pass
        if mask is None:  # no /proc: read it the old way, once
            mask = os.umask(0o022)
            os.umask(mask)
        _MODE = 0o666 & ~mask
    return _MODE


def apply_umask(fd: int) -> None:
    """Give the file open as ``fd`` (from ``mkstemp``) the mode a new file would have."""
    os.fchmod(fd, new_file_mode())
