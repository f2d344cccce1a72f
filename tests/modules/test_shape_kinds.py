"""Shape kinds own their geometry; a module of another shape needs only a data file.

Each kind is checked against formulas worked out by hand (volume, inertia, lowest point, reach)
and against its own mesh (closed, facing outward, inside the bounding radius, its support the
farthest vertex). The ball module type (tests/modules/data/ball.yaml: a sphere with a spinning
cap) is loaded, placed, verified, exported and drawn without any code for spheres outside the
kinds module.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from modcad import compose, module_configuration
from modcad.errors import ModuleTypeError
from modcad.modules import ModuleType, load_module_type_file
from modcad.modules.inertia import link_mass_properties
from modcad.modules.shape_kinds import KINDS, RIM_POINTS, Box, Cylinder, Sphere, triangles
from modcad.transforms import rotation
from modcad.verify import verify
from modcad.verify.convex import Shapes, clearance_lower_bound, intersect

DATA = Path(__file__).with_name("data")
SRC = Path(__file__).parents[2] / "src" / "modcad"
CYLINDER = Cylinder(kind="cylinder", axis="y", centre=(0.0, 0.0, 0.0), radius=0.04, half_length=0.03, source="test")
BOX = Box(kind="box", centre=(0.0, 0.0, 0.0), half_extents=(0.01, 0.02, 0.03), source="test")
SPHERE = Sphere(kind="sphere", centre=(0.0, 0.0, 0.0), radius=0.05, source="test")
ALL = [CYLINDER, BOX, SPHERE]


@pytest.fixture(scope="module")
def ball() -> ModuleType:
    return load_module_type_file(DATA / "ball.yaml")


def test_volumes_and_inertias_by_hand() -> None:
    assert CYLINDER.volume() == pytest.approx(np.pi * 0.04**2 * 0.06)
    assert BOX.volume() == pytest.approx(0.02 * 0.04 * 0.06)
    assert SPHERE.volume() == pytest.approx(4 / 3 * np.pi * 0.05**3)
    # A 2 kg cylinder about y: m r²/2 along its axis, m (3r² + h²)/12 across.
    np.testing.assert_allclose(
        np.diag(CYLINDER.inertia(2.0)), [2 * (3 * 0.04**2 + 0.06**2) / 12, 2 * 0.04**2 / 2, 2 * (3 * 0.04**2 + 0.06**2) / 12]
    )
    np.testing.assert_allclose(np.diag(BOX.inertia(12.0)), [0.04**2 + 0.06**2, 0.02**2 + 0.06**2, 0.02**2 + 0.04**2])
    np.testing.assert_allclose(SPHERE.inertia(1.0), np.eye(3) * 0.4 * 0.05**2)


@pytest.mark.parametrize("shape", ALL, ids=lambda s: s.kind)
def test_the_mesh_is_closed_faces_outward_and_fits_the_bounding_radius(shape) -> None:  # noqa: ANN001
    vertices, faces = shape.mesh()
    edges: dict[tuple[int, int], int] = {}
    for face in faces:
        points = vertices[list(face)]
        normal = sum(np.cross(points[i], points[(i + 1) % len(points)]) for i in range(len(points)))
        assert normal @ points.mean(axis=0) > 0  # counter-clockwise seen from outside
        for a, b in zip(face, face[1:] + face[:1]):
            edges[(a, b)] = edges.get((a, b), 0) + 1
    assert all(edges.get((b, a)) == 1 for a, b in edges)  # every edge met once each way: closed
    size = np.array([shape.size()])
    assert np.linalg.norm(vertices, axis=1).max() <= type(shape).bounding_radius(size)[0] + 1e-12
    assert triangles(faces).shape[1] == 3


@pytest.mark.parametrize("shape", ALL, ids=lambda s: s.kind)
def test_support_point_reach_and_mesh_agree(shape) -> None:  # noqa: ANN001
    kind, size = type(shape), np.array([shape.size()])
    vertices, _ = shape.mesh(segments=720)
    for direction in np.random.default_rng(3).normal(size=(20, 3)):
        direction /= np.linalg.norm(direction)
        point = kind.support_point(direction[None], size)[0]
        reach = kind.reach(direction, size[0])
        assert point @ direction == pytest.approx(reach, abs=1e-12)
        assert (vertices @ direction).max() <= reach + 1e-12
        assert (vertices @ direction).max() == pytest.approx(reach, abs=2e-4)  # the mesh's sampling


def test_lowest_point_and_ground_points_by_hand() -> None:
    # The y-cylinder turned 90° about x stands on an end disc: lowest at -h. Turned 30°, its axis is
    # (0, cos 30°, sin 30°): lowest at -(h sin 30° + r cos 30°).
    for angle, lowest in ((np.pi / 2, -0.03), (np.pi / 6, -(0.03 * np.sin(np.pi / 6) + 0.04 * np.cos(np.pi / 6)))):
        world = rotation((1.0, 0.0, 0.0), angle)[:3, :3] @ CYLINDER.frame()
        size = np.array(CYLINDER.size())
        assert -Cylinder.reach(-world[2], size) == pytest.approx(lowest)
        points = Cylinder.ground_points(world[None, None], np.zeros((1, 1, 3)), size[None])
        assert points[..., 2].min() == pytest.approx(lowest)
    sphere = Sphere.ground_points(np.eye(3)[None, None], np.array([[[1.0, 2.0, 3.0]]]), np.array([SPHERE.size()]))
    np.testing.assert_allclose(sphere[0, 0], [[1.0, 2.0, 2.95]])
    corners = Box.ground_points(np.eye(3)[None, None], np.zeros((1, 1, 3)), np.array([BOX.size()]))
    assert corners.shape == (1, 1, 8, 3) and corners[..., 2].min() == pytest.approx(-0.03)


def _posed(shape, centre) -> Shapes:  # noqa: ANN001
    return Shapes(np.array([type(shape).code]), np.array([centre], dtype=float), shape.frame()[None], np.array([shape.size()]))


@pytest.mark.parametrize(
    ("other", "contact"),
    [(SPHERE, 0.10), (BOX, 0.06), (CYLINDER, 0.09)],  # centre distance along x at which each touches the ball
    ids=["sphere", "box", "cylinder"],
)
def test_a_ball_overlaps_exactly_when_closer_than_touching(other, contact: float) -> None:  # noqa: ANN001
    ball = _posed(SPHERE, (0.0, 0.0, 0.0))
    for gap in (-1e-4, 1e-4, 0.02):
        near = _posed(other, (contact + gap, 0.0, 0.0))
        assert bool(intersect(ball, near)[0]) == (gap < 0)
        bound = clearance_lower_bound(ball, near)[0]
        assert bound <= max(gap, 0.0) + 1e-12 and (gap <= 0 or bound >= 0.9 * gap)


def test_an_unknown_kind_is_one_message_naming_the_kinds(tmp_path: Path) -> None:
    text = (DATA / "ball.yaml").read_text().replace("kind: sphere, name: ball", "kind: cone, name: ball")
    (tmp_path / "cone.yaml").write_text(text)
    with pytest.raises(ModuleTypeError) as info:
        load_module_type_file(tmp_path / "cone.yaml")
    message = str(info.value)
    assert "links.0.shapes.0" in message and "'cone'" in message
    assert all(f"'{kind.model_fields['kind'].annotation.__args__[0]}'" in message for kind in KINDS)


def test_a_ball_module_from_its_data_file_alone(ball: ModuleType, tmp_path: Path) -> None:
    one = module_configuration(ball, "ball")
    table = one.kinematics.shapes
    # The knob is round about the spin axis, so it rides on the body: 0.05 + 0.008 above its centre.
    assert table.labels == ("ball", "cap", "knob") and table.link.tolist() == [0, 1, 0]
    np.testing.assert_allclose(table.centre[2], [0.0, 0.0, 0.058])
    solved = one.kinematics.solve(np.atleast_2d(one.default_state))
    assert solved.module_poses[0, 0, 2, 3] == pytest.approx(0.05)  # standing on the ball
    assert table.lowest_z(solved.module_poses, solved.local).min() == pytest.approx(0.0, abs=1e-12)
    props = link_mass_properties(ball.spec.links[0])
    np.testing.assert_allclose(props.inertia, np.eye(3) * 0.4 * 0.2 * 0.05**2)
    # Two balls stacked: a point of support (the lower ball), so it cannot stand; nothing collides.
    tower = compose({"a": one, "b": one}, [("a.top", "b.bottom", 0)], name="tower")
    report = verify(tower)
    assert not report.valid and [f.check for f in report.findings] == ["stability"]
    assert "balanced on a point" in report.findings[0].message


def test_a_ball_module_exports_and_draws(ball: ModuleType, tmp_path: Path) -> None:
    import mujoco

    from modcad.export.mjcf import mjcf_text
    from modcad.export.urdf import urdf_text
    from modcad.render import render_design

    one = module_configuration(ball, "ball")
    urdf = ET.fromstring(urdf_text(one))
    assert [s.get("radius") for s in urdf.iter("sphere")] == ["0.05", "0.05", "0.004", "0.004"]  # visual, collision
    model = mujoco.MjModel.from_xml_string(mjcf_text(one))
    spheres = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
    assert sorted(model.geom_size[spheres, 0].round(6).tolist()) == [0.004, 0.05]
    render_design(one, tmp_path / "ball.png")
    assert (tmp_path / "ball.png").read_bytes()[:4] == b"\x89PNG"


def test_nothing_outside_the_kinds_module_asks_which_kind_a_shape_is() -> None:
    pattern = re.compile(r"""["'](cylinder|box|sphere)["']|\.kind\s*[!=]=\s*[012]\b|\.(half_extents|half_length)\b""")
    offenders = [
        f"{path.relative_to(SRC)}:{n}"
        for path in SRC.rglob("*.py")
        if path.name != "shape_kinds.py"
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert offenders == []


def test_ground_points_of_cylinders_flat_and_on_their_sides_by_hand() -> None:
    """A disc lying flat offers its rims' points; a cylinder on its side only the lowest point of each end
    disc's rim (repeated in the rims' places), whatever the batch: three states of two cylinders of different
    sizes, one flat and one on its side in each state, the other way round in the last. The last two points
    are each end disc's lowest rim point (a flat disc's centre, as every rim point is as low)."""
    size = np.array([[0.04, 0.03, 0.0], [0.02, 0.05, 0.0]])  # radius, half length
    flat, side = np.eye(3), rotation((1.0, 0.0, 0.0), np.pi / 2)[:3, :3]  # on its side: its axis along −y
    lying = np.array([[True, False], [True, False], [False, True]])
    rotations = np.where(lying[..., None, None], flat, side)
    centres = np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]], [[0.5, 0.5, 0.5], [2.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]] * 2])
    points = Cylinder.ground_points(rotations, centres, size)
    assert points.shape == (3, 2, 2 * RIM_POINTS + 2, 3)
    for s in range(3):
        for k in range(2):
            radius, half = size[k, 0], size[k, 1]
            found = points[s, k] - centres[s, k]
            if lying[s, k]:
                rims, ends = found[: 2 * RIM_POINTS], np.array([[0.0, 0.0, half], [0.0, 0.0, -half]])
                np.testing.assert_allclose(np.hypot(rims[:, 0], rims[:, 1]), radius, atol=1e-12)  # around each rim
                np.testing.assert_allclose(rims[:, 2], [half] * RIM_POINTS + [-half] * RIM_POINTS, atol=1e-12)
            else:  # the end discs at y = ∓half, their lowest rim points a radius below the axis
                ends = np.array([[0.0, -half, -radius], [0.0, half, -radius]])
                np.testing.assert_allclose(found[: 2 * RIM_POINTS], np.repeat(ends, RIM_POINTS, axis=0), atol=1e-12)
            np.testing.assert_allclose(found[-2:], ends, atol=1e-12)
