"""The header above the panels, always shown: the design's name and size, the status line, the
verdicts of the design in its pose (stability with the margin, collisions, loads) and their latency.

The texts are made by functions of the session and its verdict, so they are tested without a browser.
"""

from __future__ import annotations

import viser

from modcad.errors import BehaviorError
from modcad.studio.session import Session, Verdict

MOST_FINDINGS = 5  # load, limit, loop and ground findings listed; the rest are counted


def title_text(session: Session) -> str:
    """The header: ``### module`` and ``1 module, order 0``."""
    return f"### {session.design.name}\n{session.size_text()}"


def verdict_text(verdict: Verdict, size: str) -> str:
    """The verdicts as markdown, their first line the design and its ``size`` (:meth:`Session.size_text`)."""
    report = verdict.report
    lines = [f"**{report.design}** · {size}"]
    margin = float(verdict.support.margin[0])
    rolled = f" after rolling {verdict.rolled_deg:.1f}° on its wheels" if verdict.rolled_deg > 0 else ""
    if bool(verdict.resting.rolled_over[0]):
        lines.append(f"**UNSTABLE**: it rolls over on its wheels ({verdict.rolled_deg:.0f}°)")
    elif verdict.stable:
        lines.append(f"**stable**{rolled}: margin {margin * 1000:.1f} mm")
    else:
        lines.append(
            f"**UNSTABLE**: the centre of mass is {abs(margin) * 1000:.1f} mm outside the support (margin {margin * 1000:.1f} mm)"
        )
    collisions = report.by_check("collision")
    if collisions:
        lines.append("**COLLISION**: " + "; ".join(" and ".join(f.modules) for f in collisions))
    else:
        lines.append("no collisions")
    others = [f for f in report.findings if f.check in ("force", "limits", "loop", "ground") and f.severity != "info"]
    others.sort(key=lambda f: f.severity != "error")
    lines += [f"- {f.severity}: {f.message}" for f in others[:MOST_FINDINGS]]
    if len(others) > MOST_FINDINGS:
        lines.append(f"- … and {len(others) - MOST_FINDINGS} more")
    summary = report.summary
    lines += summary.load_facts()
    return "\n\n".join(lines)


def error_text(error: Exception) -> str:
    """An error for the page: a behavior's with its line and column."""
    if isinstance(error, BehaviorError) and getattr(error, "line", None):
        return f"line {error.line}, column {error.column}: {error}"
    return str(error)


class Header:
    """The widgets above the panel tabs."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.title = gui.add_markdown("### modcad studio")
        self.status_line = gui.add_markdown(" ")
        self.verdict = gui.add_markdown("")
        self.latency = gui.add_markdown("")

    def show_title(self, session: Session) -> None:
        self.title.content = title_text(session)

    def status(self, text: str) -> None:
        self.status_line.content = text or " "

    def show_verdict(self, verdict: Verdict, size: str) -> None:
        self.verdict.content = verdict_text(verdict, size)

    def show_latency(self, milliseconds: float) -> None:
        self.latency.content = f"verdicts in {milliseconds:.0f} ms"
