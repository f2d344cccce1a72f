"""Measures of designs and behaviors, for a table of the library (``modcad library --metrics``).

A design's measures come from its default state, as it is placed (root upright or ``rest`` face down,
its lowest point on the ground: what :meth:`Kinematics.solve` gives and the pictures show):

- ``height_m``: the top of its highest collision shape above the ground.
- ``footprint_m2``: the area of the convex hull of its whole projection on the ground (every
  collision shape's shadow from above, not only its ground contacts: a wheeled module touches the
  ground on two lines, which enclose no area, but takes 0.1 × 0.09 m of floor).
- ``payload_kg``: the heaviest mass its *end module* can hold at its centre before, quasi-statically,
  it loses its stability or a connector or joint passes its limit, as ``verify`` judges a carried
  payload (where the design comes to rest; the ground's share of the weight; every connector and
  joint). The end module is the one farthest from the design's root along connections (the tip of
  an arm or a finger), the first by name among equals. Found by bisection to :data:`PAYLOAD_PRECISION`
  up to :data:`PAYLOAD_CAP`; ``payload_limited_by`` says what gives way first.

A behavior's speed is measured in simulation (MuJoCo, seconds a behavior), so only behaviors that
may move the design are simulated: those that turn a joint with a ground contact on its far side
from the root (a wheel, a leg), in some state of the kinematic run (:func:`moves_ground_contacts`,
cheap). Simulated, a behavior is *locomotion* when the root's centre ends at least
:data:`LOCOMOTION_MIN_M` from where it started; its ``speed_cm_s`` is that net distance (start to
end on the ground, so a square driven back to its start scores little) over the behavior's own
duration (the simulation's second of settling after it is not counted in the time, what the design
coasts in it is in the distance).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import networkx as nx
import numpy as np
import scipy.spatial
from numpy.typing import NDArray

from modcad import naming
from modcad.behavior.nodes import Named, Node
from modcad.behavior.schedule import Run, execute
from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import Solution
from modcad.verify.force import LoadModel
from modcad.verify.rest import come_to_rest
from modcad.verify.stability import contacts
from modcad.verify.verify import link_contact  # verify's own mapping of contacts to links: one home

Array = NDArray[np.float64]
Row = dict[str, Any]

# The numeric columns a condition (modcad.explore.where) can test, with what each means.
METRICS: dict[str, str] = {
    "order": "composition depth: a module is 0, a design of modules 1, ...",
    "modules": "number of modules",
    "joints": "number of joints",
    "mass_kg": "total mass, kg",
    "height_m": "top of the highest collision shape above the ground, default state as placed, m",
    "footprint_m2": "area of the convex hull of the design's projection on the ground, m²",
    "payload_kg": "heaviest mass the end module holds at its centre before a limit or stability is lost, kg",
    "speed_cm_s": "net speed of the fastest locomotion behavior in simulation, cm/s",
}
PAYLOAD_CAP = 10.0  # kg: the payload search stops here ("holds at least this")
GROUND_CLEARANCE = 0.005  # m: a module whose lowest point is this high is off the ground
PAYLOAD_PRECISION = 0.001  # kg: the bisection stops when the bracket is this narrow
LOCOMOTION_MIN_M = 0.01  # m: a simulated behavior that moves the root less than this is not locomotion
FOOTPRINT_DIRECTIONS = 720  # horizontal directions whose support points outline the footprint
RUN_SAMPLES = 200  # states of a kinematic run looked at for the cheap locomotion rule
_MOVED = 1e-9  # rad: a joint whose angle changes by less than this in a run is not moved by it


# --- designs ------------------------------------------------------------------------------------


def design_metrics(config: Configuration) -> Row:
    """``name``, ``order``, ``modules``, ``joints``, ``mass_kg``, ``height_m``, ``footprint_m2``,
    ``payload_kg`` and the module holding it (``payload_module``) and what limits it
    (``payload_limited_by``: ``"stability"``, a connector or joint, or ``None`` when it holds
    :data:`PAYLOAD_CAP`)."""
    solution = config.kinematics.solve(config.default_state)
    payload, limit = payload_capacity(config)
    return {
        "name": config.name,
        "order": config.order,
        "modules": config.module_count,
        "joints": config.joint_count,
        "mass_kg": round(config.mass, 6),
        "height_m": round(height(config, solution), 6),
        "footprint_m2": round(footprint(config, solution), 6),
        "payload_kg": round(payload, 6),
        "payload_module": end_module(config),
        "payload_limited_by": limit,
    }


def height(config: Configuration, solution: Solution | None = None) -> float:
    """How high the top of the design's highest collision shape is above its lowest point, m
    (default: its default state as placed)."""
    solution = solution or config.kinematics.solve(config.default_state)
    table = config.kinematics.shapes
    centres, rotations = table.world_frames(solution.link_poses[:1])
    up = rotations[0, :, 2, :]  # the world's z axis in each shape's frame
    top = centres[0, :, 2] + table.reach(np.arange(table.count), up)
    bottom = table.lowest_z(solution.module_poses[:1], solution.local[:1])
    return float(top.max() - bottom.min())


def footprint(config: Configuration, solution: Solution | None = None) -> float:
    """The area (m²) of the convex hull of the design's projection on the ground (default: its default
    state as placed): the hull of every shape's support points along :data:`FOOTPRINT_DIRECTIONS`
    horizontal directions (exact for boxes; a round shape's outline is inscribed to 10⁻⁵)."""
    solution = solution or config.kinematics.solve(config.default_state)
    table = config.kinematics.shapes
    centres, rotations = table.world_frames(solution.link_poses[:1])
    angles = (np.arange(FOOTPRINT_DIRECTIONS) + 0.5) * (2 * math.pi / FOOTPRINT_DIRECTIONS)
    directions = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)  # (D, 3)
    points = []
    for kind, rows in table.kinds():
        turn = rotations[0, rows]  # (R, 3, 3): each shape's axes in the world
        local = np.einsum("rji,dj->rdi", turn, directions).reshape(-1, 3)  # each direction in each shape's frame
        size = np.repeat(table.size[rows], FOOTPRINT_DIRECTIONS, axis=0)
        support = kind.support_point(local, size).reshape(len(rows), FOOTPRINT_DIRECTIONS, 3)
        points.append((np.einsum("rij,rdj->rdi", turn, support) + centres[0, rows, None, :])[..., :2].reshape(-1, 2))
    flat = np.concatenate(points)
    try:
        return float(scipy.spatial.ConvexHull(flat).volume)  # in the plane, the hull's "volume" is its area
    except scipy.spatial.QhullError:  # every point on a line: no area
        return 0.0


def end_module(config: Configuration) -> str:
    """The module farthest from the root along connections among those off the ground in the default
    state (an arm's hand, not a wheel that stands on the ground and would carry anything); when every
    module touches the ground, among all. Among equals, the first by name."""
    graph = nx.Graph()
    graph.add_nodes_from(config.modules)
    graph.add_edges_from((naming.owner(c.face_a), naming.owner(c.face_b)) for c in config.connections)
    distance = nx.single_source_shortest_path_length(graph, config.root)
    solution = config.kinematics.solve(config.default_state)
    table = config.kinematics.shapes
    lowest = np.full(config.module_count, np.inf)
    np.minimum.at(lowest, table.module, table.lowest_z(solution.module_poses, solution.local)[0])  # by module
    off_ground = {m for m, z in zip(config.modules, lowest, strict=True) if z > GROUND_CLEARANCE}
    candidates = {m: d for m, d in distance.items() if m in off_ground} or distance
    farthest = max(candidates.values())
    return min(m for m, d in candidates.items() if d == farthest)


def payload_capacity(config: Configuration, module: str | None = None) -> tuple[float, str | None]:
    """The heaviest payload (kg) ``module`` (default :func:`end_module`) holds at its centre in the
    default state, and what gives way just beyond it (``None``: it holds :data:`PAYLOAD_CAP`).

    Bisection between a mass that holds and one that does not, to :data:`PAYLOAD_PRECISION`; a design
    that fails with nothing held holds 0 kg. Loads grow with the payload and the centre of mass moves
    steadily toward it, so the first failure is the only one in the bracket.
    """
    module = end_module(config) if module is None else module
    holder = config.module_index[module]
    loads = LoadModel(config)
    solution = config.kinematics.solve(config.default_state)

    def fails(mass: float) -> str | None:
        return _what_fails(config, loads, solution, holder, mass)

    first = fails(0.0)
    if first is not None:
        return 0.0, first
    if fails(PAYLOAD_CAP) is None:
        return PAYLOAD_CAP, None
    holds, breaks = 0.0, PAYLOAD_CAP
    while breaks - holds > PAYLOAD_PRECISION:
        middle = (holds + breaks) / 2
        if fails(middle) is None:
            holds = middle
        else:
            breaks = middle
    return holds, fails(breaks)


def _what_fails(config: Configuration, loads: LoadModel, solution: Solution, holder: int, mass: float) -> str | None:
    """What gives way with ``mass`` kg at module ``holder``'s centre: ``"stability"``, ``"connector …"``
    or ``"joint …"`` (the cut most over its limit), or ``None``; judged as ``verify`` judges a carried
    payload: where the design comes to rest, against every connector's and joint's limits."""
    payload = np.zeros((1, config.module_count))
    payload[0, holder] = mass
    resting = come_to_rest(config, solution, payload)
    margin, kind = float(resting.support.margin[0]), str(resting.support.kind[0])
    if resting.rolled_over[0] or margin <= 0 or kind not in ("polygon", "wheels"):
        return "stability"
    found = loads.loads(resting.solution, *link_contact(config, resting.contacts), payload=payload)
    if not found.cuts:
        return None
    worst = int(np.argmax(found.fraction[0]))
    if found.fraction[0, worst] <= 1.0:
        return None
    cut = found.cuts[worst]
    return f"{cut.kind} {cut.name}"


# --- behaviors ----------------------------------------------------------------------------------


def moves_ground_contacts(config: Configuration, behavior: str | Node) -> bool:
    """Whether ``behavior`` turns a joint whose far side from the root touches the ground (a wheel, a
    leg's foot) in some state of its kinematic run: the cheap test of whether it may move the design.
    Arms swinging in the air, or a base turning what stands on it, do not."""
    return _moves_ground_contacts(config, _run(config, behavior))


def _moves_ground_contacts(config: Configuration, run: Run) -> bool:
    times = np.linspace(0.0, run.settled, RUN_SAMPLES) if run.settled > 0 else np.zeros(1)
    states = run.sample(times)
    moved = np.ptp(states, axis=0) > _MOVED  # (joints,)
    if not moved.any():
        return False
    solution = config.kinematics.solve(states)
    on_ground: NDArray[np.bool_] = link_contact(config, contacts(config, solution))[0]
    touching: NDArray[np.bool_] = np.any(on_ground, axis=0)  # (links,): ever on the ground
    model = LoadModel(config)  # its joint cuts know each joint's far side, as links in depth-first order
    cuts = model.cuts
    return any(
        cut.joint is not None and moved[config.joint_index[cut.joint]] and touching[model.order[cut.first : cut.last]].any()
        for cut in (cuts[int(k)] for k in np.flatnonzero(cuts.kinds == "joint"))  # made only for the joints
    )


def behavior_metrics(config: Configuration, behavior: str | Node, *, simulate: bool = True) -> Row:
    """``behavior``, ``duration_s`` (kinematic), ``moves_ground_contacts`` (the cheap rule) and, when
    it does and ``simulate`` is on, from MuJoCo: ``travelled_m``, ``heading_change_deg``,
    ``locomotion`` and ``speed_cm_s``. ``None`` where not measured (``locomotion`` is ``False`` without
    simulating when the behavior moves no ground contact; ``speed_cm_s`` is ``None`` unless locomotion)."""
    run = _run(config, behavior)
    name = behavior if isinstance(behavior, str) else (behavior.name if isinstance(behavior, Named) else "behavior")
    moves = _moves_ground_contacts(config, run)
    row: Row = {
        "behavior": name,
        "duration_s": round(run.duration, 6),
        "moves_ground_contacts": moves,
        "travelled_m": None,
        "heading_change_deg": None,
        "locomotion": None if moves else False,
        "speed_cm_s": None,
    }
    if not (simulate and moves):
        return row
    import modcad  # the simulation loads MuJoCo on first use

    result = modcad.simulate(config, behavior)
    locomotion = result.travelled >= LOCOMOTION_MIN_M and run.duration > 0
    row.update(
        travelled_m=round(result.travelled, 4),
        heading_change_deg=round(math.degrees(result.heading_change), 2),
        locomotion=locomotion,
        speed_cm_s=round(100 * result.travelled / run.duration, 3) if locomotion else None,
    )
    return row


def _run(config: Configuration, behavior: str | Node) -> Run:
    node = config.behavior(behavior) if isinstance(behavior, str) else behavior
    return execute(config, node)


# --- the library --------------------------------------------------------------------------------


def library_metrics(names: Iterable[str] | None = None, *, simulate: bool = True) -> list[Row]:
    """One row a design (default: every library design, by order then name): :func:`design_metrics`,
    ``behaviors`` (its own behaviors' :func:`behavior_metrics`), ``speed_cm_s`` and ``fastest`` (its
    fastest locomotion behavior; ``None`` when none is, or ``simulate`` is off). Plain values only:
    ready for a table or JSON."""
    from modcad.library import library_names
    from modcad.loading import load

    designs = [load(name) for name in (library_names() if names is None else names)]
    rows = []
    for config in sorted(designs, key=lambda c: (c.order, c.name)):
        row = design_metrics(config)
        behaviors = [behavior_metrics(config, name, simulate=simulate) for name in config.behaviors]
        moving = [b for b in behaviors if b["speed_cm_s"] is not None]
        fastest = max(moving, key=lambda b: b["speed_cm_s"], default=None)
        row.update(
            speed_cm_s=None if fastest is None else fastest["speed_cm_s"],
            fastest=None if fastest is None else fastest["behavior"],
            behaviors=behaviors,
        )
        rows.append(row)
    return rows
