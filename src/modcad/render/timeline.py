"""A behavior drawn as a timeline: structure, actions per joint (Gantt), and joint angles.

Top: every composite node of the run (named behaviors, series, parallel,
repeat) as a bar at its depth, so the nesting is visible. Middle: one row a
joint, a bar for each action on it, coloured by the named behavior it came
from, hatched where it ended by interrupt and outlined red where it was
preempted. Bottom: the joints' angles (degrees) over time.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from modcad.behavior.schedule import Run  # noqa: E402
from modcad.naming import innermost_behavior  # noqa: E402
from modcad.render.palette import PALETTE  # noqa: E402

_KIND_COLOUR = {"series": "#9ecae1", "parallel": "#fdae6b", "repeat": "#c7e9c0", "behavior": "#d9d9d9"}


@dataclass(frozen=True)
class TimeAxis:
    """Where the time axis lies in the picture, as fractions of its width and height (from the top):
    ``t`` seconds is at ``left + (right - left) * t / end`` across, and the plots span ``top`` to ``bottom``."""

    left: float
    right: float
    top: float
    bottom: float
    end: float

    def x(self, t: float) -> float:
        return self.left + (self.right - self.left) * min(max(t, 0.0), self.end) / self.end


def plot_timeline(run: Run, path: str | os.PathLike[str], title: str | None = None) -> TimeAxis:
    """Draw ``run`` to an image file; where its time axis lies in the picture."""
    joints = list(run.config.joints)
    used = sorted({r.joint for r in run.records if r.joint is not None}, key=joints.index)
    depth = max((s.depth for s in run.spans), default=0) + 1
    heights = [max(1.2, 0.35 * depth), max(1.5, 0.32 * len(used)), 2.4]
    figure, (top, middle, bottom) = plt.subplots(
        3, 1, figsize=(13, sum(heights) + 1.2), sharex=True, gridspec_kw={"height_ratios": heights}
    )
    end = max(run.settled, 1e-3)
    for span in run.spans:
        top.barh(
            span.depth,
            span.end - span.start,
            left=span.start,
            height=0.8,
            color=_KIND_COLOUR[span.kind],
            edgecolor="#555555",
            linewidth=0.6,
        )
        if span.end - span.start > 0.04 * end:
            top.text(span.start + 0.005 * end, span.depth, span.label, va="center", fontsize=7, clip_on=True)
    top.set_ylim(depth, -0.6)
    top.set_yticks([])
    top.set_ylabel("structure")
    top.legend(
        handles=[Patch(color=c, label=k) for k, c in _KIND_COLOUR.items()],
        loc="upper left",
        bbox_to_anchor=(1.005, 1.0),
        fontsize=7,
        title="node",
        title_fontsize=7,
    )
    owners = sorted({innermost_behavior(r.path) for r in run.records if r.joint is not None})
    palette = PALETTE if len(owners) <= len(PALETTE) else [matplotlib.colormaps["tab20"](i % 20) for i in range(20)]
    colour = {o: palette[i % len(palette)] for i, o in enumerate(owners)}
    row = {j: i for i, j in enumerate(used)}
    for record in run.records:
        if record.joint is None:
            continue
        width = max(record.end - record.start, end * 0.002)
        middle.barh(
            row[record.joint],
            width,
            left=record.start,
            height=0.7,
            color=colour[innermost_behavior(record.path)],
            hatch="//" if record.reason == "interrupt" else None,
            edgecolor="#D62728" if record.reason == "preempted" else "#333333",
            linewidth=1.5 if record.reason == "preempted" else 0.4,
        )
    middle.set_yticks(range(len(used)), used, fontsize=7)
    middle.set_ylim(len(used) - 0.4, -0.6)
    middle.set_ylabel("actions")
    if owners:
        middle.legend(
            handles=[Patch(color=colour[o], label=o) for o in owners[:16]],
            loc="upper left",
            bbox_to_anchor=(1.005, 1.0),
            fontsize=7,
            title="from behavior",
            title_fontsize=7,
        )
    times = np.linspace(0.0, end, 600)
    states = run.sample(times)
    for j in used:
        bottom.plot(times, np.rad2deg(states[:, joints.index(j)]), linewidth=1.0, label=j)
    bottom.set_ylabel("angle (deg)")
    bottom.set_xlabel("time (s)")
    if len(used) <= 16:
        bottom.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0))
    if run.settled > run.duration:
        for axes in (top, middle, bottom):
            axes.axvline(run.duration, color="#888888", linestyle="--", linewidth=0.8)
    bottom.set_xlim(0, end)
    figure.suptitle(title or f"{run.config.name}: {run.name} ({run.duration:.2f} s, {len(run.records)} actions)")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    low, high = bottom.get_position(), top.get_position()
    plt.close(figure)
    return TimeAxis(float(low.x0), float(low.x1), 1.0 - float(high.y1), 1.0 - float(low.y0), end)
