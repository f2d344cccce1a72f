"""A connection: two faces joined, with the offset about their normal (the data both a configuration and
its kinematics use, so neither has to import the other for it)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Connection:
    """Two faces joined, with the offset (degrees) about the face normal."""

    face_a: str
    face_b: str
    offset_deg: float = 0.0

    def __str__(self) -> str:
        return f"{self.face_a} : {self.face_b} ({self.offset_deg:g} deg)"


ConnectionLike = Connection | tuple[str, str] | tuple[str, str, float]


def as_connection(item: ConnectionLike) -> Connection:
    return item if isinstance(item, Connection) else Connection(*item)
