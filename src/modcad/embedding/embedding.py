"""Embedding: where a design (the sub) sits inside another (the design), and how its joints map there.

A design embeds the sub when the sub's modules map one to one onto some of the design's so that
the sub's behaviors can run there (after Mantzouratos, Tosun, Khanna and Yim, *On Embeddability of
Modular Robot Designs*, ICRA 2015). Three levels, each marked in an :class:`Embedding`:

1. **Exact** (``exact``): every connection of the sub maps to a connection of the design between
   the images, with the same faces and offset; every joint maps to the same joint of its image.
2. **Up to the module's symmetries** (``exact`` false): an image may be its module turned (see
   :mod:`modcad.embedding.symmetry`), so a sub connection maps to a design connection between the
   faces the turns give, with the offset the turns give; each joint then maps with a sign and an
   offset.
3. **General** (``held`` not empty): a sub connection of a tree may map to a short path of design
   modules outside the images, whose joints are held at angles found by inverse kinematics so that
   the far image sits where the sub's module would (:mod:`modcad.embedding.kinematic`).

:func:`modcad.embedding.search.embed` runs the levels in turn.

Levels 1 and 2 match on the whole connection graph (a subgraph monomorphism, rustworkx's VF2 with
module types on nodes and face labels on edges), so loops in the sub must be loops in the design.
A match is kept only when the meaning holds: for random states ``q`` of the sub, the design with
``joint = sign·q + offset`` on the mapped joints and ``held`` on the held ones places the images
with the same relative module positions as the sub (up to one rigid motion).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np
import rustworkx as rx
from numpy.typing import NDArray

from modcad import naming
from modcad.configuration.configuration import Configuration
from modcad.configuration.connection import Connection
from modcad.embedding.symmetry import Symmetry, face_orbits, symmetries, type_key
from modcad.modules.kinematics import link_poses
from modcad.transforms import joining_transform, rigid_inverse

Array = NDArray[np.float64]
POSITION_TOLERANCE = 1e-6  # m: how closely the images must sit where the sub's modules do
TRIALS = 6  # random sub states of the check (besides the zero state)
SEARCH_LIMIT = 100_000  # partial assignments the symmetry search visits before it keeps the best found


@dataclass(frozen=True)
class JointMap:
    """A sub joint's image: ``design joint = sign · q + offset`` (radians)."""

    joint: str
    sign: int
    offset: float


@dataclass(frozen=True)
class Route:
    """How a sub connection from module ``start`` to ``end`` is reached in the design: the design
    connections walked from ``start``'s image to ``end``'s (one for levels 1 and 2)."""

    start: str  # sub module
    end: str  # sub module
    steps: tuple[tuple[str, str, float], ...]  # (design face left, design face entered, offset deg), full paths
    connection: Connection | None = None  # the sub connection it carries


@dataclass(frozen=True)
class Embedding:
    """One way the sub sits in the design (see the module docstring for the meaning)."""

    exact: bool
    modules: dict[str, str]  # sub module path -> design module path
    joints: dict[str, JointMap]  # sub joint -> its image
    held: dict[str, float] = field(default_factory=dict)  # design joint -> radians
    routes: tuple[Route, ...] = ()  # one per sub connection (tree and loops)
    turns: dict[str, Array] = field(default_factory=dict, compare=False, repr=False)  # sub module -> its image's turn

    @property
    def level(self) -> int:
        """1 exact, 2 up to the modules' symmetries, 3 with a connection carried by a path."""
        return 1 if self.exact else 3 if any(len(r.steps) > 1 for r in self.routes) else 2

    def to_json(self) -> dict[str, Any]:
        return {
            "exact": self.exact,
            "modules": dict(self.modules),
            "joints": {j: {"joint": m.joint, "sign": m.sign, "offset": m.offset} for j, m in self.joints.items()},
            "held": dict(self.held),
        }

    def design_state(self, sub: Configuration, design: Configuration, sub_states: Array) -> Array:
        """Design states (N, design joints) for sub states (N, sub joints): the design's default state
        with the held joints held and the mapped joints at ``sign · q + offset``."""
        q = np.atleast_2d(np.asarray(sub_states, dtype=float))
        out = np.tile(design.default_state, (len(q), 1))
        index = design.joint_index
        for joint, value in self.held.items():
            out[:, index[joint]] = value
        sub_index = sub.joint_index
        for joint, image in self.joints.items():
            out[:, index[image.joint]] = image.sign * q[:, sub_index[joint]] + image.offset
        return out


# --- graphs ------------------------------------------------------------------------------------------


def connection_graph(config: Configuration) -> nx.DiGraph:
    """Modules as nodes (``type``), each connection as two directed edges whose ``links`` list the
    (face here, face there, offset) of every connection between the two modules."""
    graph = nx.DiGraph()
    kinds = {id(t): type_key(t) for t in config.module_types}
    for module, module_type in zip(config.modules, config.module_types):
        graph.add_node(module, type=module_type, kind=kinds[id(module_type)])
    for c in config.connections:
        (a, fa), (b, fb) = naming.split(c.face_a), naming.split(c.face_b)
        offset = round(c.offset_deg % 360.0, 6) % 360.0  # so that 359.9999999 and 0 are one offset
        for here, there, face_here, face_there in ((a, b, fa, fb), (b, a, fb, fa)):
            if graph.has_edge(here, there):
                graph.edges[here, there]["links"].append((face_here, face_there, offset))
            else:
                graph.add_edge(here, there, links=[(face_here, face_there, offset)])
    return graph


def structural_matches(sub: nx.DiGraph, design: nx.DiGraph, *, exact: bool) -> Iterator[dict[str, str]]:
    """Sub module → design module maps that keep module types and connections (faces and offsets for
    ``exact``, else faces up to the module's symmetries): rustworkx's VF2 (subgraph monomorphism)."""

    def compiled(graph: nx.DiGraph) -> tuple[rx.PyDiGraph, list[str]]:
        out, names = rx.PyDiGraph(), list(graph.nodes)
        index = {name: out.add_node(graph.nodes[name]["kind"]) for name in names}
        for here, there, data in graph.edges(data=True):
            if exact:
                label = frozenset(data["links"])
            else:
                t_here, t_there = graph.nodes[here]["type"], graph.nodes[there]["type"]
                here_orbits, there_orbits = face_orbits(t_here), face_orbits(t_there)
                label = frozenset((here_orbits[f], there_orbits[g]) for f, g, _ in data["links"])
            out.add_edge(index[here], index[there], label)
        return out, names

    (design_rx, design_names), (sub_rx, sub_names) = compiled(design), compiled(sub)
    for mapping in rx.vf2_mapping(
        design_rx,
        sub_rx,
        node_matcher=lambda d, s: d == s,
        edge_matcher=lambda d, s: s <= d,
        subgraph=True,
        induced=False,
        id_order=False,
    ):
        yield {sub_names[s]: design_names[d] for d, s in mapping.items()}


def connections_among(design_graph: nx.DiGraph, modules: frozenset[str]) -> int:
    """How many design connections join two of ``modules``."""
    return sum(len(data["links"]) for here, there, data in design_graph.subgraph(modules).edges(data=True)) // 2


# --- symmetries per module: a small constraint problem -----------------------------------------------


def _turns_for(
    sub: Configuration, design_graph: nx.DiGraph, mapping: Mapping[str, str], exact: bool
) -> tuple[dict[str, Symmetry], dict[Connection, tuple[str, str, float]]] | None:
    """A symmetry for every sub module such that every sub connection maps to a design connection
    between the images (faces and offset as the symmetries give), as few turns and offsets as can be,
    and the design connection each sub connection maps to; None when there is none.

    A small constraint problem: each connection allows some pairs of its two modules' symmetries;
    arc consistency prunes the choices, then branch and bound (with forward checking, and the cheapest
    choice left for each module as the bound) finds the cheapest (all identities when the map is exact).
    """
    connections: dict[str, list[Connection]] = {m: [] for m in sub.modules}
    for c in sub.connections:
        connections[naming.owner(c.face_a)].append(c)
        connections[naming.owner(c.face_b)].append(c)
    candidates = {
        m: distinct_on(symmetries(t)[:1] if exact else symmetries(t), faces_used(m, connections[m]))
        for m, t in zip(sub.modules, sub.module_types)
    }
    # allowed[c][(i, j)]: the design connection c maps to with symmetry i of its first module and j of its second.
    allowed: dict[Connection, dict[tuple[int, int], tuple[str, str, float]]] = {}
    for c in sub.connections:
        (a, fa), (b, fb) = naming.split(c.face_a), naming.split(c.face_b)
        links = design_graph.edges[mapping[a], mapping[b]]["links"]
        pairs = {}
        for i, sa in enumerate(candidates[a]):
            for j, sb in enumerate(candidates[b]):
                ia, ib = sa.faces[fa], sb.faces[fb]
                offset = (c.offset_deg - ia.turn_deg - ib.turn_deg) % 360.0
                link = next((k for k in links if k[0] == ia.face and k[1] == ib.face and same_degrees(k[2], offset)), None)
                if link is not None:
                    pairs[(i, j)] = link
        if not pairs:
            return None
        allowed[c] = pairs
    domains = {m: set(range(len(candidates[m]))) for m in sub.modules}
    if not _arc_consistent(sub, connections, allowed, domains):
        return None
    joined = nx.Graph()
    joined.add_nodes_from(sub.modules)
    joined.add_edges_from((naming.owner(c.face_a), naming.owner(c.face_b)) for c in sub.connections)
    order = list(nx.bfs_tree(joined, sub.root))
    costs = {m: [candidates[m][i].cost for i in range(len(candidates[m]))] for m in sub.modules}
    chosen: dict[str, int] = {}
    best: list[Any] = [None, np.inf]
    visits = [0]

    def assign(k: int, cost: float, live: dict[str, set[int]]) -> None:
        bound = cost + sum(min(costs[m][i] for i in live[m]) for m in order[k:])
        if bound >= best[1] or visits[0] > SEARCH_LIMIT:
            return
        if k == len(order):
            best[0], best[1] = dict(chosen), cost
            return
        visits[0] += 1
        module = order[k]
        for i in sorted(live[module], key=lambda i: costs[module][i]):
            chosen[module] = i
            narrowed = _forward_checked(module, i, connections[module], allowed, live, chosen)
            if narrowed is not None:
                assign(k + 1, cost + costs[module][i], narrowed)
            del chosen[module]

    assign(0, 0.0, domains)
    if best[0] is None:
        return None
    picked = {m: candidates[m][i] for m, i in best[0].items()}
    used = {}
    for c in sub.connections:
        a, b = naming.owner(c.face_a), naming.owner(c.face_b)
        used[c] = allowed[c][(best[0][a], best[0][b])]
    return picked, used


def _arc_consistent(
    sub: Configuration,
    connections: Mapping[str, list[Connection]],
    allowed: Mapping[Connection, Mapping[tuple[int, int], Any]],
    domains: dict[str, set[int]],
) -> bool:
    """Drop every choice that some connection leaves no partner for (AC-3); False when one runs out."""
    queue = list(sub.connections)
    while queue:
        c = queue.pop()
        a, b = naming.owner(c.face_a), naming.owner(c.face_b)
        pairs = allowed[c]
        for here, there, first in ((a, b, True), (b, a, False)):
            keep = {i for i in domains[here] if any(((i, j) if first else (j, i)) in pairs for j in domains[there])}
            if keep != domains[here]:
                if not keep:
                    return False
                domains[here] = keep
                queue.extend(d for d in connections[here] if d is not c)
    return True


def _forward_checked(
    module: str,
    choice: int,
    connections: Sequence[Connection],
    allowed: Mapping[Connection, Mapping[tuple[int, int], Any]],
    live: Mapping[str, set[int]],
    chosen: Mapping[str, int],
) -> dict[str, set[int]] | None:
    """The choices left to the other modules once ``module`` takes ``choice``; None if one has none."""
    out = dict(live)
    out[module] = {choice}
    for c in connections:
        a, b = naming.owner(c.face_a), naming.owner(c.face_b)
        other, first = (b, True) if a == module else (a, False)
        if other in chosen and other != module:
            pair = (choice, chosen[other]) if first else (chosen[other], choice)
            if pair not in allowed[c]:
                return None
            continue
        keep = {j for j in out[other] if ((choice, j) if first else (j, choice)) in allowed[c]}
        if not keep:
            return None
        out[other] = keep
    return out


def faces_used(module: str, connections: Sequence[Connection]) -> tuple[str, ...]:
    faces = []
    for c in connections:
        for face in (c.face_a, c.face_b):
            owner, name = naming.split(face)
            if owner == module:
                faces.append(name)
    return tuple(sorted(set(faces)))


def distinct_on(candidates: Sequence[Symmetry], faces: tuple[str, ...]) -> list[Symmetry]:
    """One symmetry for each way of placing the given faces (the first, so the simplest, of each):
    the others differ only on faces the sub leaves free, and would be tried in vain."""
    seen: dict[tuple[tuple[str, float], ...], Symmetry] = {}
    for symmetry in candidates:
        key = tuple((symmetry.faces[f].face, symmetry.faces[f].turn_deg % 360.0) for f in faces)
        seen.setdefault(key, symmetry)
    return list(seen.values())


def same_degrees(a: float, b: float) -> bool:
    return abs((a - b + 180.0) % 360.0 - 180.0) < 1e-6


# --- the search ----------------------------------------------------------------------------------------


def connection_embeddings(
    sub: Configuration, design: Configuration, design_graph: nx.DiGraph, *, exact: bool, check: bool = True
) -> dict[frozenset[str], Embedding]:
    """Levels 1 and 2: every embedding whose connections are design connections, by its set of design
    modules (the exact one when several share a set). ``exact`` keeps level 1 only; ``check`` False
    skips the random-state check (for a part of a map that is checked whole)."""
    found: dict[frozenset[str], Embedding] = {}
    for mapping in structural_matches(connection_graph(sub), design_graph, exact=exact):
        key = frozenset(mapping.values())
        if key in found and found[key].exact:
            continue
        if connections_among(design_graph, key) != len(sub.connections):
            continue  # the design joins the images more than the sub does: not every sub state is possible
        solved = _turns_for(sub, design_graph, mapping, exact)
        if solved is None:
            continue
        turns, links = solved
        embedding = _embedding(sub, mapping, turns, links)
        if key in found and not embedding.exact:
            continue
        if not check or reproduces(sub, design, embedding):
            found[key] = embedding
    return found


def _embedding(
    sub: Configuration,
    mapping: Mapping[str, str],
    turns: Mapping[str, Symmetry],
    links: Mapping[Connection, tuple[str, str, float]],
) -> Embedding:
    joints: dict[str, JointMap] = {}
    for module, module_type in zip(sub.modules, sub.module_types):
        for j, name in enumerate(module_type.joint_names):
            image = turns[module].joints[j]
            joints[naming.join(module, name)] = JointMap(
                naming.join(mapping[module], module_type.joint_names[image.joint]), int(image.sign), wrapped_angle(image.offset)
            )
    routes = []
    for c in sub.connections:
        (a, _), (b, _) = naming.split(c.face_a), naming.split(c.face_b)
        face_left, face_entered, offset = links[c]
        routes.append(Route(a, b, ((naming.join(mapping[a], face_left), naming.join(mapping[b], face_entered), offset),), c))
    exact = all(turns[m].is_identity for m in sub.modules)
    return Embedding(exact, dict(mapping), joints, {}, tuple(routes), {m: s.turn for m, s in turns.items()})


def wrapped_angle(radians: float) -> float:
    """An angle in (-π, π] (a full turn is 0, never a rounding error away from it)."""
    wrapped = float(np.pi - (np.pi - radians) % (2 * np.pi))
    return 0.0 if abs(wrapped) < 1e-12 else wrapped


# --- the meaning, checked --------------------------------------------------------------------------------


def module_positions(
    config: Configuration,
    states: Array,
    edges: Sequence[tuple[str, str, tuple[tuple[str, str, float], ...]]],
    root: str,
    links: LinkPoses | None = None,
) -> dict[str, Array]:
    """Module centres (N, 3) in ``root``'s frame for states (N, joints), walking ``edges`` (from module,
    to module, the connections walked: (face left, face entered, offset deg), full paths) from ``root``;
    ``links``, the link poses at those states when already at hand."""
    q = np.atleast_2d(states)
    poses = {root: np.broadcast_to(np.eye(4), (len(q), 4, 4))}
    module_links = links if links is not None else LinkPoses(config, q)
    for start, end, steps in edges:
        poses[end] = poses[start] @ walk(config, steps, module_links)
    return {m: p[:, :3, 3] for m, p in poses.items()}


def walk(config: Configuration, steps: Sequence[tuple[str, str, float]], module_links: Any) -> Array:
    """The pose (N, 4, 4) of the last step's module in the first step's, across the joined faces."""
    pose = None
    for face_left, face_entered, offset in steps:
        step = face_to_face(config, face_left, face_entered, offset, module_links)
        pose = step if pose is None else pose @ step
    assert pose is not None
    return pose


def face_to_face(config: Configuration, face_a: str, face_b: str, offset_deg: float, module_links: Any) -> Array:
    """The pose (N, 4, 4) of face_b's module in face_a's module's frame when the two faces are joined."""
    (a, fa), (b, fb) = naming.split(face_a), naming.split(face_b)
    ta, tb = config.module_type_of(a), config.module_type_of(b)
    la = module_links(a)[:, ta.link_names.index(ta.face(fa).link)]
    lb = module_links(b)[:, tb.link_names.index(tb.face(fb).link)]
    joined = ta.face_frames[fa] @ joining_transform(np.radians(offset_deg)) @ tb.face_frame_inverses[fb]
    return la @ joined @ rigid_inverse(lb)


def reproduces(sub: Configuration, design: Configuration, embedding: Embedding, trials: int = TRIALS, seed: int = 0) -> bool:
    """Whether ``embedding`` means what it says, at the zero state and ``trials`` random sub states:
    the images sit where the sub's modules do, up to one rigid motion, within POSITION_TOLERANCE."""
    rng = np.random.default_rng(seed)
    limits = np.clip(np.vstack([t.joint_limits for t in sub.module_types]), -np.pi, np.pi)
    states = np.vstack([np.zeros(sub.joint_count), rng.uniform(limits[:, 0], limits[:, 1], (trials, sub.joint_count))])
    tree = _sub_tree(sub)
    sub_edges = [(e.start, e.end, (_sub_step(e.connection, e.start),)) for e in tree]
    sub_links = LinkPoses(sub, states)
    ours = module_positions(sub, states, sub_edges, sub.root, sub_links)
    routes = {r.connection: r for r in embedding.routes}
    if set(routes) != set(sub.connections):
        return False
    design_edges = []
    for e in tree:
        route = routes[e.connection]
        if route.start != e.start:
            route = _reversed(route)
        design_edges.append((embedding.modules[e.start], embedding.modules[e.end], route.steps))
    design_states = embedding.design_state(sub, design, states)
    design_links = LinkPoses(design, design_states)
    theirs = module_positions(design, design_states, design_edges, embedding.modules[sub.root], design_links)
    a = np.stack([ours[m] for m in sub.modules], axis=1)
    b = np.stack([theirs[embedding.modules[m]] for m in sub.modules], axis=1)
    if not all(_rigidly_equal(x, y) for x, y in zip(a, b)):
        return False
    # Each connection the design carries as one connection relates the two images as it relates the two
    # sub modules, orientation included (so a reversed joint must be reversed, not just in place), and so
    # the sub's loops close the same way (the walk above used a tree).
    return all(
        _relates(sub, design, embedding, routes[c], c, sub_links, design_links)
        for c in sub.connections
        if len(routes[c].steps) == 1
    )


@dataclass(frozen=True)
class _TreeEdge:
    start: str
    end: str
    connection: Connection


def _sub_tree(sub: Configuration) -> list[_TreeEdge]:
    graph = nx.Graph()
    graph.add_nodes_from(sub.modules)
    for c in sub.connections:
        a, b = naming.owner(c.face_a), naming.owner(c.face_b)
        if not graph.has_edge(a, b):
            graph.add_edge(a, b, connection=c)
    return [_TreeEdge(a, b, graph.edges[a, b]["connection"]) for a, b in nx.bfs_edges(graph, sub.root)]


def _sub_step(c: Connection, start: str) -> tuple[str, str, float]:
    return (c.face_a, c.face_b, c.offset_deg) if naming.owner(c.face_a) == start else (c.face_b, c.face_a, c.offset_deg)


def _reversed(route: Route) -> Route:
    """The same route walked the other way (a joining is its own inverse, so offsets stay)."""
    steps = tuple((entered, left, offset) for left, entered, offset in reversed(route.steps))
    return Route(route.end, route.start, steps, route.connection)


def _relates(
    sub: Configuration,
    design: Configuration,
    embedding: Embedding,
    route: Route,
    c: Connection,
    sub_links: LinkPoses,
    design_links: LinkPoses,
) -> bool:
    """``design pose = turn_a⁻¹ · sub pose · turn_b`` for connection ``c`` and the route carrying it."""
    a, b = naming.owner(c.face_a), naming.owner(c.face_b)
    if route.start != a:
        route = _reversed(route)
    ours = walk(sub, [(c.face_a, c.face_b, c.offset_deg)], sub_links)
    theirs = walk(design, route.steps, design_links)
    expected = rigid_inverse(embedding.turns[a]) @ ours @ embedding.turns[b]
    return bool(np.allclose(theirs, expected, atol=POSITION_TOLERANCE))


class LinkPoses:
    """A module's link poses (N, links, 4, 4) at the states, computed when first asked for."""

    def __init__(self, config: Configuration, states: Array) -> None:
        self.config, self.states = config, states
        self.cache: dict[str, Array] = {}

    def __call__(self, module: str) -> Array:
        if module not in self.cache:
            index = self.config.module_index[module]
            self.cache[module] = link_poses(self.config.module_types[index], self.states[:, self.config.joint_slices[index]])
        return self.cache[module]


def _rigidly_equal(a: Array, b: Array) -> bool:
    """Whether point sets a and b (n, 3) are one rigid motion apart (Kabsch), within the tolerance."""
    ca, cb = a - a.mean(axis=0), b - b.mean(axis=0)
    u, _, vt = np.linalg.svd(ca.T @ cb)
    d = 1.0 if np.linalg.det(vt.T @ u.T) >= 0 else -1.0
    rotation = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return bool(np.max(np.linalg.norm(ca @ rotation.T - cb, axis=1)) < POSITION_TOLERANCE)
