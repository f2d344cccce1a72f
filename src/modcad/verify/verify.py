"""``verify()``: every check on a configuration, or on one of its behaviors, in one report.

Configuration check (one state, the default unless given): self-collision,
stability, connector and joint loads, loops, joint limits. Behavior check:
the exact kinematic run sampled every ``dt``, plus conflicts (static and
dynamic), limits of set-points and speeds, stability (unstable for longer
than ``t_max`` or at the end), loads, loops, the ground, and self-collision
between samples as :mod:`~modcad.verify.collision` explains.
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from modcad.behavior.nodes import Named, Node
from modcad.behavior.schedule import Run, execute
from modcad.collector import collector_paused
from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import LoopClosure
from modcad.configuration.shapes import COMPILED_STATES
from modcad.errors import ModcadError
from modcad.parallel import Background, Shares, can_fork
from modcad.verify import checks
from modcad.verify.collision import CollisionModel, SweepResult, collision_findings_for_run, collision_findings_for_state
from modcad.verify.force import Cut, Cuts, LoadModel, Loads
from modcad.verify.report import Finding, Report, Severity, Summary, WorstLoad
from modcad.verify.rest import Resting, come_to_rest
from modcad.verify.stability import CONTACT_TOLERANCE, Contacts

Array = NDArray[np.float64]
Progress = Callable[[str, float], None]
STABILITY_WARNING = 0.005  # m: a margin under this is reported as a warning
LOAD_WARNING = 0.8  # a load above this fraction of its limit is reported as a warning
PARALLEL_SAMPLES = 4_000  # samples from which the sweep and a share of the statics run on a second core (a fork costs ~0.1 s)
MAX_SAMPLES = 2_000_000  # samples of one behavior check: 5.5 hours of behavior at 10 ms, 33 minutes at 1 ms


_MODELS: weakref.WeakKeyDictionary[Configuration, tuple[CollisionModel, LoadModel]] = weakref.WeakKeyDictionary()


def _models(config: Configuration) -> tuple[CollisionModel, LoadModel]:
    """The collision and load models of a configuration, built once (configurations are immutable)."""
    if config not in _MODELS:
        with collector_paused():  # a large design's models (and its kinematics, tables) are many lasting objects
            _MODELS[config] = (CollisionModel(config), LoadModel(config))
    return _MODELS[config]


def verify(
    config: Configuration,
    behavior: str | Node | None = None,
    *,
    dt: float = 0.01,
    t_max: float = 0.5,
    min_duration: float | None = None,
    state: Array | None = None,
    progress: Progress | None = None,
) -> Report:
    """Check ``config`` (in ``state``, default its default state) or one of its behaviors.

    ``dt``: sampling time (s); ``t_max``: how long a behavior may be unstable (s);
    ``min_duration``: the shortest self-collision the between-sample check must not miss
    (default: :func:`default_min_duration`).
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ModcadError(f"dt must be a positive number of seconds, got {dt}")
    if not (t_max >= 0 and math.isfinite(t_max)):
        raise ModcadError(f"t_max must be a number of seconds ≥ 0, got {t_max}")
    if behavior is None:
        return verify_state(config, config.default_state if state is None else np.asarray(state, dtype=float))[0]
    node = config.behavior(behavior) if isinstance(behavior, str) else behavior
    name = behavior if isinstance(behavior, str) else (node.name if isinstance(node, Named) else "behavior")
    run = execute(config, node, state, name=name)
    samples = run.settled / dt
    if samples > MAX_SAMPLES:
        raise ModcadError(
            f"checking '{name}' ({run.settled:g} s) every {dt:g} s takes {samples:,.0f} samples; the most is "
            f"{MAX_SAMPLES:,}: sample every {run.settled / MAX_SAMPLES:.2g} s or more"
        )
    return _verify_run(config, node, name, run, dt, t_max, min_duration or default_min_duration(dt), progress)


def default_min_duration(dt: float) -> float:
    """The shortest collision the check promises to find: ``dt / 10``, but at least 1 ms and at most ``dt``."""
    return min(dt, max(dt / 10, 0.001))


@collector_paused()  # one state's check is bounded work, and a large design's makes many objects at once
def verify_state(config: Configuration, state: Array) -> tuple[Report, Resting]:
    """The configuration check of ``config`` in ``state`` (as :func:`verify` with ``state``), and where the
    design comes to rest in it (for a view that draws the support and the centre of mass)."""
    collision_model, load_model = _models(config)
    states = np.atleast_2d(state)
    findings: list[Finding] = []
    findings += checks.state_limits(config, state)
    solution = config.kinematics.solve(states)
    findings += checks.loop_findings(solution.loop_closures)
    findings += collision_findings_for_state(collision_model, state)
    resting = come_to_rest(config, solution)
    stable = resting.support
    margin, kind = float(stable.margin[0]), str(stable.kind[0])
    rolled = float(resting.rolled[0])
    findings += _stability_state(margin, kind, rolled, bool(resting.rolled_over[0]))
    loads = load_model.loads(resting.solution, *link_contact(config, resting.contacts))
    findings += _load_findings(loads, np.zeros(1))
    worst = _worst_of(load_model.cuts, loads.fraction.max(axis=0), np.argmax(loads.fraction, axis=0))
    summary = Summary(
        stability_margin_m=round(margin, 6),
        support=kind,
        rolled_deg=round(math.degrees(rolled), 3),
        worst_connector=worst["worst_connector"],
        worst_joint=worst["worst_joint"],
    )
    return Report(config.name, config.module_count, config.order, None, tuple(findings), "", summary), resting


def _stability_state(margin: float, kind: str, rolled: float = 0.0, rolled_over: bool = False) -> list[Finding]:
    after = f" after rolling {math.degrees(rolled):.1f}° on its wheels" if rolled > 0 and not rolled_over else ""
    if rolled_over:
        return [
            Finding(
                "stability",
                "error",
                f"unstable: it rolls over on its wheels ({math.degrees(rolled):.0f}° without anything else touching the "
                "ground); put something on the ground on the side it leans to, or move mass over its wheels",
                data={"margin_m": margin, "support": kind, "rolled_deg": math.degrees(rolled)},
            )
        ]
    if margin <= 0 or kind not in ("polygon", "wheels"):
        what = {"line": "balanced on a line", "point": "balanced on a point"}.get(kind, "tips over")
        return [
            Finding(
                "stability",
                "error",
                f"unstable{after}: {what}; the centre of mass is {abs(margin) * 1000:.1f} mm "
                f"{'outside' if margin < 0 else 'on the edge of'} the support polygon. Widen the base or move mass over it",
                data={"margin_m": margin, "support": kind, "rolled_deg": math.degrees(rolled)},
            )
        ]
    if margin < STABILITY_WARNING:
        return [
            Finding(
                "stability",
                "warning",
                f"barely stable{after}: the centre of mass is only {margin * 1000:.1f} mm inside the support polygon",
                data={"margin_m": margin, "rolled_deg": math.degrees(rolled)},
            )
        ]
    return []


def link_contact(config: Configuration, found: Contacts) -> tuple[NDArray[np.bool_], Array, Array]:
    """Which links touch the ground, (N, links of the design) in modules × links order; where (the
    mean of each touching link's contact points, (N, links, 3)); and how firmly (N, links)."""
    points, owners, touching = found.points, found.owners, found.touching
    table = config.kinematics.shapes
    offsets = np.concatenate([[0], np.cumsum([len(t.link_names) for t in config.module_types])])
    owner_link = table.owner_link if table.owner_link is not None else table.link
    global_link = offsets[table.module[owners]] + owner_link[owners]
    n, links = points.shape[0], int(offsets[-1])
    # By link, summing a link's points in their order: the points sorted by link (stably), summed in runs.
    order = np.argsort(global_link, kind="stable")
    if n >= COMPILED_STATES:  # a behavior's many states: the same arithmetic, compiled
        from modcad.verify.kernels import link_contact_kernel

        contact, point, stiffness = np.empty((n, links), dtype=bool), np.empty((n, links, 3)), np.empty((n, links))
        link_contact_kernel(points, touching, order, global_link, CONTACT_TOLERANCE, contact, point, stiffness)
        return contact, point, stiffness
    starts = np.flatnonzero(np.r_[True, np.diff(global_link[order]) != 0]) if order.size else order
    weight = touching[:, order].astype(float)
    count = np.zeros((n, links))
    total = np.zeros((n, links, 3))
    if order.size:
        used = global_link[order][starts]
        count[:, used] = np.add.reduceat(weight, starts, axis=1)
        total[:, used] = np.add.reduceat(weight[..., None] * points[:, order], starts, axis=1)
    contact = count > 0
    point = total / np.maximum(count, 1.0)[..., None]
    # How firmly each link stands: 1 on the lowest point, down to 0 at the edge of the contact tolerance.
    height = np.where(contact, point[..., 2], np.inf)
    height = height - height.min(axis=1, keepdims=True)
    stiffness = np.where(contact, np.clip(1.0 - height / CONTACT_TOLERANCE, 0.01, 1.0), 0.0)
    return contact, point, stiffness


def _load_findings(loads: Loads, times: Array) -> list[Finding]:
    out = []
    over = loads.fraction > LOAD_WARNING
    columns = np.flatnonzero(over.any(axis=0))  # only the cuts that come close to a limit
    for k, start, end in checks.column_runs(over[:, columns]):
        c = int(columns[k])
        cut, fraction = loads.cuts[c], loads.fraction[:, c]
        worst = start if start == end else int(np.argmax(fraction[start : end + 1])) + start
        value = float(fraction[worst])
        severity: Severity = "error" if value > 1.0 else "warning"
        detail = loads.detail[worst, c]
        hangs = detail[3] > 0
        load = f"{detail[3]:.2f} kg hanging from it" if hangs else "the weight between its supports on the ground"
        if cut.kind == "connector":
            what = (
                f"connector {cut.name} carries {load}: pull {max(detail[0], 0.0) + 0.0:.1f} N, "
                f"shear {detail[1]:.1f} N, bending {detail[2]:.2f} N·m, {value:.2f}× its limit"
            )
        else:
            held = f" ({detail[3]:.2f} kg hanging)" if hangs else " (standing on both sides)"
            what = f"joint {cut.name} must hold {detail[0]:.2f} N·m{held}, {value:.2f}× its torque limit"
        when = f" from {times[start]:.3f} s to {times[end]:.3f} s" if len(times) > 1 else ""
        if value <= 1:
            advice = "close to its limit"
        elif hangs:
            advice = "support that side on the ground or make it shorter/lighter"
        else:
            advice = "lighten the design, add supports, or bring the supports under the load"
        out.append(
            Finding(
                "force",
                severity,
                f"{what}{when}; {advice}",
                t_start=float(times[start]),
                t_end=float(times[end]),
                modules=cut.modules,
                joints=(cut.joint,) if cut.joint else (),
                data={"fraction": value, "cut": cut.name, "kind": cut.kind},
            )
        )
    return out


def _worst_of(cuts: Cuts, peak: Array, peak_at: NDArray[np.int64]) -> dict[str, WorstLoad | None]:
    """``worst_connector`` and ``worst_joint`` of :class:`Summary`, from each cut's largest fraction ``peak``
    (cuts,) and the first sample where it is reached: of a kind's cuts with the largest, the one that reaches
    it first (the first of those in order)."""
    out: dict[str, WorstLoad | None] = {"worst_connector": None, "worst_joint": None}
    for kind in ("connector", "joint"):
        columns = np.flatnonzero(cuts.kinds == kind)
        if not columns.size:
            continue
        top = columns[peak[columns] == peak[columns].max()]
        best = int(top[np.lexsort((top, peak_at[top]))[0]])
        out[f"worst_{kind}"] = WorstLoad(cuts[best].name, round(float(peak[best]), 4))
    return out


def _near_limit(cuts: Sequence[Cut], parts: list[_Statics]) -> Loads:
    """The loads of the cuts that come above :data:`LOAD_WARNING` in some chunk, over all samples (where
    a chunk did not keep a cut, it stayed below the warning there: 0 stands in)."""
    columns = np.unique(np.concatenate([part.load_columns for part in parts]))
    fraction = np.zeros((sum(len(part.margin) for part in parts), columns.size))
    detail = np.zeros(fraction.shape + (4,))
    row = 0
    for part in parts:
        n = len(part.margin)
        at = np.searchsorted(columns, part.load_columns)
        fraction[row : row + n, at], detail[row : row + n, at] = part.load_fraction, part.load_detail
        row += n
    return Loads(tuple(cuts[c] for c in columns.tolist()), fraction, detail)


def _verify_run(
    config: Configuration,
    node: Node,
    name: str,
    run: Run,
    dt: float,
    t_max: float,
    min_duration: float,
    progress: Progress | None,
) -> Report:
    times = np.arange(0.0, run.settled, dt)
    times = np.append(times, run.settled) if (len(times) == 0 or times[-1] < run.settled - 1e-12) else times
    payloads = run.payloads(times)
    chunks = checks.chunks(len(times))
    # A long behavior's work is shared with a second core: a forked child runs the collision sweep, then
    # takes chunks of the statics from the back while this process takes them from the front.
    background: Background[tuple[SweepResult, dict[int, _Statics]]] | None = None
    shares = None
    if len(times) >= PARALLEL_SAMPLES and can_fork():
        shares = Shares(len(chunks))
        background = Background(functools.partial(_sweep_and_statics, config, run, times, payloads, chunks, shares, min_duration))
        if not background.forked:
            background, shares = None, None
    try:
        return _check_run(config, node, name, run, times, payloads, chunks, dt, t_max, min_duration, progress, background, shares)
    finally:
        if background is not None:
            background.close()


@dataclass(frozen=True)
class _Statics:
    """The statics of one chunk of samples, kept as small as the findings allow (a child sends them)."""

    margin: Array
    kind: NDArray[np.str_]
    rolled: Array
    rolled_over: NDArray[np.bool_]
    load_peak: Array  # (cuts,) the largest fraction of its limit each cut reaches in the chunk
    load_peak_at: NDArray[np.int64]  # (cuts,) the first sample (of the whole run) where it does
    load_columns: NDArray[np.int64]  # (k,) the cuts above LOAD_WARNING somewhere in the chunk
    load_fraction: Array  # (n, k) theirs
    load_detail: Array  # (n, k, 4)
    lowest: Array  # (n, M) each module's lowest z, the root at the origin
    closures: tuple[LoopClosure, ...]
    module_centres: Array | None  # (n, M, 3), the root at the origin: the collision sweep's broad phase needs them


def _statics(
    config: Configuration, run: Run, times: Array, payloads: Array | None, chunk: slice, *, centres: bool = True
) -> _Statics:
    _, load_model = _models(config)
    rooted = config.kinematics.solve(run.sample(times[chunk]), placement="root")
    oriented = rooted.oriented()
    lowest = config.kinematics.shapes.lowest_z(oriented.module_poses, oriented.local)
    solution = oriented.on_ground(lowest)  # the same kinematics, lifted onto the ground
    payload = None if payloads is None else payloads[chunk]
    resting = come_to_rest(config, solution, payload, certify=True, lowest=lowest)  # where each state rests, rolled
    loads = load_model.loads(resting.solution, *link_contact(config, resting.contacts), payload=payload)
    columns = np.flatnonzero((loads.fraction > LOAD_WARNING).any(axis=0))
    return _Statics(
        resting.support.margin,
        resting.support.kind,
        resting.rolled,
        resting.rolled_over,
        loads.fraction.max(axis=0, initial=-np.inf),
        chunk.start + np.argmax(loads.fraction, axis=0) if len(loads.fraction) else np.zeros(len(loads.cuts), dtype=np.int64),
        columns,
        loads.fraction[:, columns],
        loads.detail[:, columns],
        checks.module_lowest(config, lowest),
        rooted.loop_closures,
        rooted.module_poses[:, :, :3, 3] if centres else None,
    )


def _sweep_and_statics(
    config: Configuration,
    run: Run,
    times: Array,
    payloads: Array | None,
    chunks: list[slice],
    shares: Shares,
    min_duration: float,
) -> tuple[SweepResult, dict[int, _Statics]]:
    """The second core's share of a behavior check: the collision sweep, then the statics of chunks taken
    from the back of ``shares`` until none is left."""
    collision_model, _ = _models(config)
    sweep = collision_findings_for_run(collision_model, run.sample, times, run.max_speeds(), min_duration, travel=run.travel)
    statics = {}
    while (k := shares.back()) is not None:
        statics[k] = _statics(config, run, times, payloads, chunks[k], centres=False)
    return sweep, statics


def _check_run(
    config: Configuration,
    node: Node,
    name: str,
    run: Run,
    times: Array,
    payloads: Array | None,
    chunks: list[slice],
    dt: float,
    t_max: float,
    min_duration: float,
    progress: Progress | None,
    background: Background[tuple[SweepResult, dict[int, _Statics]]] | None,
    shares: Shares | None,
) -> Report:
    """The checks of a sampled run: the statics of ``chunks`` (here, or shared with ``background``, which
    also runs the collision sweep, through ``shares``), then every finding."""
    collision_model, load_model = _models(config)
    report = progress or (lambda _stage, _fraction: None)
    findings: list[Finding] = []
    findings += checks.static_conflicts(node, name)
    findings += checks.dynamic_conflicts(run)
    findings += checks.state_limits(config, run.start_state)
    findings += checks.behavior_limits(config, run)
    done: dict[int, _Statics] = {}

    def statics(k: int) -> None:
        done[k] = _statics(config, run, times, payloads, chunks[k])
        report("statics", len(done) / len(chunks))

    if background is not None and shares is not None:
        while (k := shares.front()) is not None:
            statics(k)
        sweep, theirs = background.result()
        done.update(theirs)
    for k in range(len(chunks)):  # all of them when alone; any the child took but did not send
        if k not in done:
            statics(k)
    parts = [done[k] for k in range(len(chunks))]
    if background is None:
        report("collision", 0.0)
        centres = np.concatenate([part.module_centres for part in parts if part.module_centres is not None])
        sweep = collision_findings_for_run(
            collision_model, run.sample, times, run.max_speeds(), min_duration, centres, run.travel
        )
    report("collision", 1.0)
    margins = np.concatenate([part.margin for part in parts])
    kinds = np.concatenate([part.kind for part in parts])
    rolled = np.concatenate([part.rolled for part in parts])
    rolled_over = np.concatenate([part.rolled_over for part in parts])
    start_offset = -float(parts[0].lowest[0].min())  # the height the start state puts the root at
    closures = [part.closures for part in parts]
    findings += _stability_run(margins, np.where(rolled_over, "rolled", kinds), times, t_max, run.duration)
    near_limit = _near_limit(load_model.cuts, parts)
    findings += _load_findings(near_limit, times)
    findings += checks.ground_findings(config, np.concatenate([part.lowest for part in parts]) + start_offset, times)
    if closures and closures[0]:
        merged = tuple(
            LoopClosure(
                pieces[0].connection,
                np.concatenate([p.position_error for p in pieces]),
                np.concatenate([p.angle_error for p in pieces]),
            )
            for pieces in zip(*closures)
        )
        findings += checks.loop_findings(merged, times)
    findings += sweep.findings
    guarantee = (
        f"checked every {dt * 1000:g} ms ({sweep.samples} samples, {sweep.refined_samples} more between them where "
        f"parts came close); self-collisions lasting ≥ {min_duration * 1000:g} ms cannot be missed"
    )
    peaks = np.array([part.load_peak for part in parts])
    first = np.argmax(peaks == peaks.max(axis=0), axis=0)  # the first chunk where each cut peaks
    columns = np.arange(peaks.shape[1])
    worst = _worst_of(load_model.cuts, peaks[first, columns], np.array([part.load_peak_at for part in parts])[first, columns])
    summary = Summary(
        duration_s=round(run.duration, 6),
        samples=sweep.samples,
        refined_samples=sweep.refined_samples,
        stability_margin_m=round(float(margins.min()), 6),
        rolled_deg=round(math.degrees(float(rolled.max(initial=0.0))), 3),
        max_payload_kg=None if payloads is None else round(float(payloads.sum(axis=-1).max()), 6),
        worst_connector=worst["worst_connector"],
        worst_joint=worst["worst_joint"],
    )
    findings.sort(key=lambda f: (f.t_start, f.check))
    return Report(config.name, config.module_count, config.order, name, tuple(findings), guarantee, summary)


def _stability_run(margins: Array, kinds: NDArray[np.str_], times: Array, t_max: float, duration: float) -> list[Finding]:
    unstable = (margins <= 0) | ~np.isin(kinds, ("polygon", "wheels"))
    out = []
    for start, end in checks._runs(unstable):
        t0, t1 = float(times[start]), float(times[end])
        at_end = end == len(times) - 1
        worst = float(margins[start : end + 1].min())
        if t1 - t0 > t_max or at_end:
            why = "at the end of the behavior" if at_end and t1 - t0 <= t_max else f"for {t1 - t0:.2f} s (more than {t_max:g} s)"
            out.append(
                Finding(
                    "stability",
                    "error",
                    f"unstable {why}, from {t0:.3f} s to {t1:.3f} s: the centre of mass is up to {abs(worst) * 1000:.1f} mm "
                    "outside the support polygon; keep the mass over the feet (shift it first, or move one part at a time)",
                    t_start=t0,
                    t_end=t1,
                    data={"margin_m": worst},
                )
            )
        else:
            out.append(
                Finding(
                    "stability",
                    "warning",
                    f"briefly unstable for {t1 - t0:.3f} s from {t0:.3f} s (allowed up to {t_max:g} s)",
                    t_start=t0,
                    t_end=t1,
                    data={"margin_m": worst},
                )
            )
    return out
