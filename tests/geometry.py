"""A plain exact overlap test for tests: oriented boxes and the separating axis theorem.

Used by the library tests until the verification checks exist; kept
independent of modcad's own collision code on purpose.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

from modcad import Configuration

# Boxes that contain each part of a SMORES module (body frame or plate frame).
BODY_HALF = np.array([0.048, 0.046, 0.044])
PLATE_CENTRE = np.array([0.0, -0.004, 0.0])
PLATE_HALF = np.array([0.040, 0.004, 0.0425])


def boxes_overlap(
    c1: NDArray[np.float64],
    r1: NDArray[np.float64],
    h1: NDArray[np.float64],
    c2: NDArray[np.float64],
    r2: NDArray[np.float64],
    h2: NDArray[np.float64],
    margin: float = 1e-6,
) -> bool:
    """True when two oriented boxes (centre, rotation columns = axes, half sizes) overlap by more than ``margin``."""
    axes = [r1[:, i] for i in range(3)] + [r2[:, i] for i in range(3)]
    axes += [np.cross(r1[:, i], r2[:, j]) for i in range(3) for j in range(3)]
    d = c2 - c1
    for axis in axes:
        norm = np.linalg.norm(axis)
        if norm < 1e-9:
            continue
        axis = axis / norm
        reach = np.abs(r1.T @ axis) @ h1 + np.abs(r2.T @ axis) @ h2
        if abs(d @ axis) >= reach - margin:
            return False
    return True


def overlapping_modules(config: Configuration, state: NDArray[np.float64] | None = None) -> list[tuple[str, str]]:
    """Pairs of modules, not joined to each other, whose boxes (body, front plate) overlap.

    Joined modules meet at their shared face and turn about the round body there, which
    boxes would misread as overlap; the verification checks handle them with exact shapes.
    """
    solution = config.kinematics.solve(np.atleast_2d(config.default_state if state is None else state))
    joined = {frozenset((c.face_a.rpartition(".")[0], c.face_b.rpartition(".")[0])) for c in config.connections}
    pieces = []
    for m, module_type in enumerate(config.module_types):
        body = solution.link_poses[0, m, 0]
        plate = solution.link_poses[0, m, module_type.link_names.index("front_plate")]
        pieces.append((body[:3, 3], body[:3, :3], BODY_HALF, plate[:3, :3] @ PLATE_CENTRE + plate[:3, 3], plate[:3, :3]))
    out = []
    for i, j in itertools.combinations(range(config.module_count), 2):
        ci, ri, hi, pci, pri = pieces[i]
        cj, rj, hj, pcj, prj = pieces[j]
        if frozenset((config.modules[i], config.modules[j])) in joined:
            continue
        if (
            boxes_overlap(ci, ri, hi, cj, rj, hj)
            or boxes_overlap(pci, pri, PLATE_HALF, cj, rj, hj)
            or boxes_overlap(pcj, prj, PLATE_HALF, ci, ri, hi)
        ):
            out.append((config.modules[i], config.modules[j]))
    return out
