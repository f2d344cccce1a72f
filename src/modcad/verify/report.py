"""The one report type of every check: findings and the verdict they add up to.

A finding says which check found it, how bad it is (``error``: the design or
behavior is wrong; ``warning``: it may work but deserves a look), when
(``t_start``/``t_end``, seconds; both 0 for a configuration check), which
modules and joints are involved, and a message that says what to change.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

Severity = Literal["error", "warning"]
CHECKS = ("conflict", "collision", "ground", "stability", "force", "loop", "limits")


@dataclass(frozen=True)
class Finding:
    check: str
    severity: Severity
    message: str
    t_start: float = 0.0
    t_end: float = 0.0
    modules: tuple[str, ...] = ()
    joints: tuple[str, ...] = ()
    data: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "check": self.check,
            "severity": self.severity,
            "t_start": round(self.t_start, 6),
            "t_end": round(self.t_end, 6),
            "modules": list(self.modules),
            "joints": list(self.joints),
            "message": self.message,
        }
        if self.data:
            out["data"] = self.data
        return out


@dataclass(frozen=True)
class WorstLoad:
    """The most loaded connector or joint: its name and its load as a fraction of its limit."""

    name: str
    fraction_of_limit: float

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "fraction_of_limit": self.fraction_of_limit}


@dataclass(frozen=True)
class Summary(Mapping[str, Any]):
    """The figures of a report, typed. A configuration check has ``support`` (the kind of support it
    rests on) and no ``duration_s``; a behavior check has ``duration_s`` and its sample counts, and its
    margin and roll are the run's smallest and largest. Read as a mapping, it is its JSON (the keys
    differ by mode: ``stability_margin_m`` / ``min_stability_margin_m``, ``rolled_deg`` / ``max_rolled_deg``)."""

    stability_margin_m: float | None = None
    rolled_deg: float = 0.0
    support: str | None = None
    worst_connector: WorstLoad | None = None
    worst_joint: WorstLoad | None = None
    duration_s: float | None = None  # None: a configuration check
    samples: int | None = None
    refined_samples: int | None = None
    max_payload_kg: float | None = None

    @property
    def of_behavior(self) -> bool:
        return self.duration_s is not None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if self.of_behavior:
            out |= {"duration_s": self.duration_s, "samples": self.samples, "refined_samples": self.refined_samples}
            if self.stability_margin_m is not None:
                out["min_stability_margin_m"] = self.stability_margin_m
            out["max_rolled_deg"] = self.rolled_deg
        else:
            if self.stability_margin_m is not None:
                out["stability_margin_m"] = self.stability_margin_m
            if self.support is not None:
                out["support"] = self.support
            out["rolled_deg"] = self.rolled_deg
        for kind, worst in (("connector", self.worst_connector), ("joint", self.worst_joint)):
            if worst is not None:
                out[f"worst_{kind}"] = worst.to_json()
        if self.max_payload_kg is not None:
            out["max_payload_kg"] = self.max_payload_kg
        return out

    def facts(self) -> list[str]:
        """The figures in words, for the command line and the studio alike."""
        out = []
        if self.stability_margin_m is not None:
            smallest = "smallest stability margin" if self.of_behavior else "stability margin"
            rolled = "up to " if self.of_behavior else ""
            where = f" where it rests (rolled on its wheels {rolled}{self.rolled_deg:.1f}°)" if self.rolled_deg else ""
            out.append(f"{smallest} {self.stability_margin_m * 1000:.1f} mm{where}")
        if self.max_payload_kg:
            out.append(f"carrying up to {self.max_payload_kg * 1000:.0f} g")
        return out + self.load_facts()

    def load_facts(self) -> list[str]:
        """The worst connector and joint loads in words (a part of :meth:`facts`)."""
        out = []
        for kind, worst in (("connector", self.worst_connector), ("joint", self.worst_joint)):
            if worst is not None:
                out.append(f"worst {kind} load {worst.fraction_of_limit * 100:.0f}% of its limit ({worst.name})")
        return out

    # --- read as its JSON ----------------------------------------------------
    def __getitem__(self, key: str) -> Any:
        return self.to_json()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_json())

    def __len__(self) -> int:
        return len(self.to_json())


@dataclass(frozen=True)
class Report:
    """The verdict on a configuration (``behavior`` None) or on one of its behaviors."""

    design: str
    modules: int
    order: int
    behavior: str | None
    findings: tuple[Finding, ...]
    guarantee: str = ""
    summary: Summary = field(default_factory=Summary)

    @property
    def valid(self) -> bool:
        """True when no finding is an error."""
        return not any(f.severity == "error" for f in self.findings)

    @property
    def errors(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "error")

    def by_check(self, check: str) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.check == check)

    def to_json(self) -> dict[str, Any]:
        return {
            "design": self.design,
            "modules": self.modules,
            "order": self.order,
            "behavior": self.behavior,
            "valid": self.valid,
            "findings": [f.to_json() for f in self.findings],
            "guarantee": self.guarantee,
            "summary": self.summary.to_json(),
        }
