"""What one fleet sync did: :class:`SyncReport`, and the lines ``semmap sync`` prints."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["SyncReport"]


@dataclass
class SyncReport:
    """What one sync did."""

    robot: str
    pushed_added: int = 0
    pushed_retracted: int = 0
    batch: int | None = None
    pulled_applied: int = 0
    pulled_superseded: int = 0
    robots_pulled: list[str] = field(default_factory=list)
    moves: list[str] = field(default_factory=list)
    clashes: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def pushed(self) -> int:
        return self.pushed_added + self.pushed_retracted

    def lines(self) -> list[str]:
        """The report as the CLI prints it."""
        out = list(self.notes)
        if self.pushed:
            out.append(f"pushed {_count(self.pushed, 'change')} as robot {self.robot} (batch {self.batch}): "
                       f"{self.pushed_added} added, {self.pushed_retracted} retracted")
        else:
            out.append(f"pushed nothing as robot {self.robot} (no change since the last sync)")
        if self.robots_pulled:
            out.append(f"pulled {_count(self.pulled_applied + self.pulled_superseded, 'change')} from "
                       f"{_count(len(self.robots_pulled), 'robot')} ({', '.join(sorted(self.robots_pulled))}): "
                       f"{self.pulled_applied} applied, {self.pulled_superseded} superseded")
        else:
            out.append("pulled nothing (no other robot changed anything)")
        out += [f"move conflict: {m}" for m in self.moves]
        out += [f"name clash: {c}" for c in self.clashes]
        return out


def _count(n: int, noun: str) -> str:
    """``1 change``, ``2 changes``: a count with its noun in the right number."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"
