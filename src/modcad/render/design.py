"""A design drawn in 3D: every module's collision shapes, shaded, faces marked, on the ground.

Colours: one per top-level part (legend), by each shape's look in the module
type's data: its part's colour, a darker shade of it, or rubber grey (tyres);
a free face is a white dot, a joined face is hidden between its two modules.
"""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from modcad import naming  # noqa: E402
from modcad.configuration.configuration import Configuration  # noqa: E402
from modcad.modules.shape_kinds import KINDS  # noqa: E402
from modcad.render.palette import part_colours  # noqa: E402

_LIGHT = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])


def _shade(polys: list[NDArray[np.float64]], colour: str) -> list[tuple[float, float, float, float]]:
    base = np.array(matplotlib.colors.to_rgba(colour))
    out = []
    for p in polys:
        normal = np.cross(p[1] - p[0], p[2] - p[0])
        norm = np.linalg.norm(normal)
        k = 0.55 + 0.45 * abs(normal @ _LIGHT) / norm if norm > 0 else 0.8
        red, green, blue = (float(c) for c in base[:3] * k)
        out.append((red, green, blue, 1.0))
    return out


def render_design(
    config: Configuration,
    path: str | os.PathLike[str],
    state: NDArray[np.float64] | None = None,
    title: str | None = None,
    highlight: set[str] | None = None,
    bare: bool = False,
) -> None:
    """Draw ``config`` in ``state`` (default: its default state) to an image file; ``bare``: the design
    alone, filling the picture (no axes, title or legend), as for a thumbnail."""
    # mplot3d's projection overflows harmlessly on its own off-screen helper points.
    with np.errstate(over="ignore", invalid="ignore"):
        _draw(config, path, state, title, highlight, bare)


def _draw(
    config: Configuration,
    path: str | os.PathLike[str],
    state: NDArray[np.float64] | None,
    title: str | None,
    highlight: set[str] | None,
    bare: bool = False,
) -> None:
    solution = config.kinematics.solve(np.atleast_2d(config.default_state if state is None else state))
    names = list(config.part_names) or [config.name]
    colour_of = part_colours(names)
    polys: list[NDArray[np.float64]] = []
    colours: list[tuple[float, float, float, float]] = []
    edges: list[tuple[float, float, float, float]] = []  # outlines on flat faces only, not across curved ones
    table = config.kinematics.shapes
    centres, rotations = table.world_frames(solution.link_poses)
    meshes: dict[tuple[float, ...], tuple[NDArray[np.float64], list[tuple[int, ...]]]] = {}
    for s in range(table.count):
        module = config.modules[table.module[s]]
        part = naming.top(module) if config.parts else config.name
        colour = "#D62728" if highlight and module in highlight else colour_of[part]
        key = (float(table.kind[s]), *table.size[s].tolist())
        if key not in meshes:
            meshes[key] = KINDS[int(table.kind[s])].mesh_of(table.size[s], 20)
        vertices, faces = meshes[key]
        world = vertices @ rotations[0, s].T + centres[0, s]
        placed = [world[list(face)] for face in faces]
        polys += placed
        colours += _shade(placed, {"part": colour, "shade": _darker(colour), "rubber": "#444444"}[table.looks[s]])
        edges += [(0.0, 0.0, 0.0, 0.25 if KINDS[int(table.kind[s])].flat_shaded or len(face) > 4 else 0.0) for face in faces]
    figure = plt.figure(figsize=(4, 3.25) if bare else (8, 6.5), dpi=110)
    axes: Axes3D = (  # type: ignore[assignment]
        figure.add_axes((0.0, 0.0, 1.0, 1.0), projection="3d") if bare else figure.add_subplot(projection="3d")
    )
    axes.computed_zorder = False
    everything = np.concatenate(polys)
    low, high = everything.min(axis=0), everything.max(axis=0)
    span = max(float((high - low).max()), 0.12 if bare else 0.3)
    middle = (low + high) / 2
    _ground(axes, middle, 0.75 * span)
    axes.add_collection3d(
        Poly3DCollection(polys, facecolors=colours, edgecolors=edges, linewidths=0.3, zorder=2),
        autolim=False,
    )
    frames = solution.face_poses[0]
    used = config.used_faces
    centres = frames[:, :3, 3] + 0.006 * frames[:, :3, 2]
    free = np.array([f not in used for f in config.faces])
    if free.any():
        axes.scatter(*centres[free].T, s=14, c="white", edgecolors="black", linewidths=0.6, depthshade=False, zorder=4)
    axes.set_xlim(middle[0] - span / 2, middle[0] + span / 2)
    axes.set_ylim(middle[1] - span / 2, middle[1] + span / 2)
    axes.set_zlim(0, span)
    axes.set_box_aspect((1, 1, 1))
    axes.view_init(elev=24, azim=-58)
    if bare:
        axes.set_axis_off()
        axes.set_zlim(-0.02 * span, span)
        figure.savefig(path)
        plt.close(figure)
        return
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_zlabel("z (m)")
    heading = title or f"{config.name}: {config.module_count} modules, order {config.order}"
    axes.set_title(heading)
    if config.parts:
        figure.legend(handles=[Patch(color=colour_of[n], label=n) for n in names], loc="upper right", title="parts")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def _ground(axes: Axes3D, middle: NDArray[np.float64], half: float) -> None:
    """A light square on z = 0 with a 10 cm grid to measure by."""
    x0, x1, y0, y1 = middle[0] - half, middle[0] + half, middle[1] - half, middle[1] + half
    square = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]])
    axes.add_collection3d(Poly3DCollection([square], facecolors="#E6E6E6", edgecolors="none", zorder=0), autolim=False)
    lines = [[(g, y0, 0), (g, y1, 0)] for g in np.arange(np.ceil(x0 * 10) / 10, x1, 0.1)]
    lines += [[(x0, g, 0), (x1, g, 0)] for g in np.arange(np.ceil(y0 * 10) / 10, y1, 0.1)]
    axes.add_collection3d(Line3DCollection(lines, colors="#C4C4C4", linewidths=0.5, zorder=1), autolim=False)


def _darker(colour: str) -> str:
    r, g, b, _ = matplotlib.colors.to_rgba(colour)
    return matplotlib.colors.to_hex((r * 0.65, g * 0.65, b * 0.65))
