"""Collision shapes of a configuration as flat arrays, and their lowest points.

Shapes come from the module types (cylinders about an axis, boxes), each on
one link of one module. Gathering them into arrays once lets placement,
rendering and the checks work on every shape of every state at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from modcad.modules.module_type import ModuleType

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class ShapeTable:
    """One row a shape: which module and link carries it, and its dimensions.

    ``kind`` is 0 for a cylinder (``axis`` index, ``radius``, ``half_length``)
    and 1 for a box (``half_extents``). Positions are in the link frame.
    """

    module: NDArray[np.int64]
    link: NDArray[np.int64]
    kind: NDArray[np.int64]
    centre: NDArray[np.float64]
    axis: NDArray[np.int64]
    radius: NDArray[np.float64]
    half_length: NDArray[np.float64]
    half_extents: NDArray[np.float64]

    @property
    def count(self) -> int:
        return int(self.module.shape[0])

    @staticmethod
    def build(module_types: tuple[ModuleType, ...]) -> ShapeTable:
        rows: list[tuple[int, int, int, tuple[float, ...], int, float, float, tuple[float, ...]]] = []
        for m, module_type in enumerate(module_types):
            for li, link in enumerate(module_type.spec.links):
                for shape in link.shapes:
                    if shape.kind == "cylinder":
                        rows.append((m, li, 0, shape.centre, _AXES[shape.axis or "x"], shape.radius or 0.0,
                                     shape.half_length or 0.0, (0.0, 0.0, 0.0)))
                    else:
                        rows.append((m, li, 1, shape.centre, 0, 0.0, 0.0, shape.half_extents or (0.0, 0.0, 0.0)))
        columns = list(zip(*rows)) if rows else [()] * 8
        return ShapeTable(
            module=np.array(columns[0], dtype=np.int64),
            link=np.array(columns[1], dtype=np.int64),
            kind=np.array(columns[2], dtype=np.int64),
            centre=np.array(columns[3], dtype=float).reshape(-1, 3),
            axis=np.array(columns[4], dtype=np.int64),
            radius=np.array(columns[5], dtype=float),
            half_length=np.array(columns[6], dtype=float),
            half_extents=np.array(columns[7], dtype=float).reshape(-1, 3),
        )

    def world_frames(self, link_poses: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Centres ``(N, S, 3)`` and rotations ``(N, S, 3, 3)`` of every shape in the world."""
        poses = link_poses[:, self.module, self.link]
        rotations = poses[..., :3, :3]
        centres = np.einsum("nsij,sj->nsi", rotations, self.centre) + poses[..., :3, 3]
        return centres, rotations

    def lowest_z(self, link_poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """The lowest z of every shape, ``(N, S)``, from world link poses ``(N, M, L, 4, 4)``."""
        centres, rotations = self.world_frames(link_poses)
        # z components of each shape axis in the world: row 2 of the rotation.
        z_row = rotations[..., 2, :]
        cylinder_axis_z = np.take_along_axis(z_row, self.axis[None, :, None], axis=2)[..., 0]
        cylinder_drop = np.abs(cylinder_axis_z) * self.half_length + self.radius * np.sqrt(
            np.clip(1.0 - cylinder_axis_z**2, 0.0, 1.0)
        )
        box_drop = np.einsum("nsi,si->ns", np.abs(z_row), self.half_extents)
        drop = np.where(self.kind == 0, cylinder_drop, box_drop)
        return centres[..., 2] - drop
