"""The one report type of every check: findings and the verdict they add up to.

A finding says which check found it, how bad it is (``error``: the design or
behavior is wrong; ``warning``: it may work but deserves a look), when
(``t_start``/``t_end``, seconds; both 0 for a configuration check), which
modules and joints are involved, and a message that says what to change.
"""

from __future__ import annotations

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
class Report:
    """The verdict on a configuration (``behavior`` None) or on one of its behaviors."""

    design: str
    modules: int
    order: int
    behavior: str | None
    findings: tuple[Finding, ...]
    guarantee: str = ""
    summary: dict[str, Any] = field(default_factory=dict)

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
            "summary": self.summary,
        }
