"""Collision shapes of a configuration as flat arrays, and their lowest points.

Shapes come from the module types (cylinders about an axis, boxes), each on
one link of one module. Gathering them into arrays once lets placement,
rendering and the checks work on every shape of every state at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from modcad.modules.module_type import ModuleType, ShapeSpec

_AXES = {"x": 0, "y": 1, "z": 2}


def _label(link: str, shape: ShapeSpec) -> str:
    """A short name for a shape: the link it is on, and 'plate' for a box off the body's centre."""
    name = link.replace("_", " ")
    if shape.kind == "box" and link == "body":
        return "back plate"
    return name if shape.kind == "cylinder" or "plate" in name else f"{name} box"


def _invariant_carrier(module_type: ModuleType, link_index: int, shape: ShapeSpec) -> tuple[int, tuple[float, ...]]:
    """The link that can carry ``shape`` unchanged, and the shape's centre in that link's frame.

    A cylinder whose axis is its link's joint axis, centred on that axis (a
    wheel), looks the same at every angle of the joint: it can ride on the
    parent link instead, which spares computing the joint's rotation. Applied
    up the tree while it holds.
    """
    centre = np.asarray(shape.centre, dtype=float)
    while link_index > 0 and shape.kind == "cylinder":
        link = module_type.spec.links[link_index]
        axis = np.zeros(3)
        axis[_AXES[shape.axis or "x"]] = 1.0
        if (
            link.axis is None
            or abs(abs(np.dot(axis, link.axis)) - 1.0) > 1e-12
            or np.linalg.norm(np.cross(centre, link.axis)) > 1e-12
        ):
            break
        centre = centre + np.asarray(link.origin)
        link_index = module_type.link_names.index(link.parent or "")
    return link_index, tuple(centre)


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
    per_module: int | None = None  # shapes per module when every module has the same type (rows module-major)
    labels: tuple[str, ...] = ()  # what each shape is, for messages: "front plate"
    owner_link: NDArray[np.int64] | None = None  # the link a shape belongs to (``link`` may be an ancestor)

    @property
    def count(self) -> int:
        return int(self.module.shape[0])

    @staticmethod
    def build(module_types: tuple[ModuleType, ...]) -> ShapeTable:
        rows: list[tuple[int, int, int, tuple[float, ...], int, float, float, tuple[float, ...]]] = []
        labels: list[str] = []
        owners: list[int] = []
        for m, module_type in enumerate(module_types):
            for li, link in enumerate(module_type.spec.links):
                for shape in link.shapes:
                    labels.append(_label(link.name, shape))
                    owners.append(li)
                    carrier, centre = _invariant_carrier(module_type, li, shape)
                    if shape.kind == "cylinder":
                        rows.append(
                            (
                                m,
                                carrier,
                                0,
                                centre,
                                _AXES[shape.axis or "x"],
                                shape.radius or 0.0,
                                shape.half_length or 0.0,
                                (0.0, 0.0, 0.0),
                            )
                        )
                    else:
                        rows.append((m, carrier, 1, centre, 0, 0.0, 0.0, shape.half_extents or (0.0, 0.0, 0.0)))
        columns = list(zip(*rows)) if rows else [()] * 8
        uniform = len(set(module_types)) == 1 and rows
        return ShapeTable(
            per_module=len(rows) // len(module_types) if uniform else None,
            labels=tuple(labels),
            owner_link=np.array(owners, dtype=np.int64),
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

    def lowest_z(self, module_poses: NDArray[np.float64], local: NDArray[np.float64]) -> NDArray[np.float64]:
        """The lowest z of every shape, ``(N, S)``, from world module poses ``(N, M, 4, 4)`` and
        local link poses ``(N, M, L, 4, 4)``.

        Only the z row of each shape's world frame is needed, so only that is computed,
        one link at a time over all modules.
        """
        n = module_poses.shape[0]
        module_z = module_poses[:, :, 2, :]
        if self.per_module is not None:
            return self._lowest_z_uniform(module_z, local)
        out = np.empty((n, self.count))
        for link in np.unique(self.link):
            rows = np.flatnonzero(self.link == link)
            modules = self.module[rows]
            z = np.einsum("nsj,nsjk->nsk", module_z[:, modules], local[:, modules, link])
            axes_z = z[..., :3]  # z components of the link's axes in the world
            centre_z = np.einsum("nsi,si->ns", axes_z, self.centre[rows]) + z[..., 3]
            cylinder_axis_z = np.take_along_axis(axes_z, self.axis[rows][None, :, None], axis=2)[..., 0]
            cylinder_drop = np.abs(cylinder_axis_z) * self.half_length[rows] + self.radius[rows] * np.sqrt(
                np.clip(1.0 - cylinder_axis_z**2, 0.0, 1.0)
            )
            box_drop = np.einsum("nsi,si->ns", np.abs(axes_z), self.half_extents[rows])
            out[:, rows] = centre_z - np.where(self.kind[rows] == 0, cylinder_drop, box_drop)
        return out

    def _lowest_z_uniform(self, module_z: NDArray[np.float64], local: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`lowest_z` when all modules share one type: one pass per shape of the type."""
        n, count = module_z.shape[:2]
        per = self.per_module or 0
        out = np.empty((n, count, per))
        link_z: dict[int, NDArray[np.float64]] = {}
        for k in range(per):
            link = int(self.link[k])
            if link not in link_z:  # z row of the link frame in the world, (N, M, 4)
                link_z[link] = module_z if link == 0 else np.einsum("nmj,nmjk->nmk", module_z, local[:, :, link])
            z = link_z[link]
            centre_z = z[..., :3] @ self.centre[k] + z[..., 3]
            if self.kind[k] == 0:
                axis_z = z[..., self.axis[k]]
                drop = np.abs(axis_z) * self.half_length[k] + self.radius[k] * np.sqrt(np.clip(1.0 - axis_z**2, 0.0, 1.0))
            else:
                drop = np.abs(z[..., :3]) @ self.half_extents[k]
            out[:, :, k] = centre_z - drop
        return out.reshape(n, count * per)
