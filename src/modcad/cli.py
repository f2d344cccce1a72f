"""The ``modcad`` command: a thin shell over the library.

Bad input (unknown design, broken file, wrong option) gives one message on
stderr naming the culprit and exit code 2, never a traceback.
"""

from __future__ import annotations

import json
import sys
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.tree import Tree

from modcad.configuration.configuration import Configuration
from modcad.errors import ModcadError

app = typer.Typer(
    help="Compositional design and verification for modular robots.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
console = Console()

DesignArgument = Annotated[str, typer.Argument(help="a library design name (car) or a design file path")]


class ExportFormat(StrEnum):
    yaml = "yaml"
    json = "json"
    urdf = "urdf"
    mjcf = "mjcf"


def _summary(config: Configuration) -> dict[str, Any]:
    return {
        "name": config.name,
        "description": config.description,
        "order": config.order,
        "modules": config.module_count,
        "joints": config.joint_count,
        "behaviors": sorted(config.behaviors),
        "module_types": sorted({t.name for t in config.module_types}),
    }


@app.command()
def library(
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
    names: Annotated[bool, typer.Option("--names", help="print only the names, one a line")] = False,
    metrics: Annotated[
        bool, typer.Option("--metrics", help="measure every design: height, footprint, mass, payload, and speed in simulation")
    ] = False,
    simulate: Annotated[
        bool, typer.Option("--simulate/--no-simulate", help="with --metrics: simulate locomotion for speeds")
    ] = True,
    where: Annotated[
        list[str] | None, typer.Option("--where", help='keep designs whose metrics meet a condition, e.g. "height_m < 0.2"')
    ] = None,
) -> None:
    """List every design of the standard library (with --metrics or --where: what each measures)."""
    from modcad.library import library_names
    from modcad.loading import load

    if names:
        print("\n".join(library_names()))
        return
    if metrics or where:
        _library_metrics(where or [], simulate, as_json)
        return
    designs = sorted((load(n) for n in library_names()), key=lambda c: (c.order, c.name))
    if as_json:
        print(json.dumps([_summary(c) for c in designs], indent=2))
        return
    table = Table(title="modcad standard library")
    for column in ("name", "order", "modules", "joints", "module types", "behaviors", "description"):
        table.add_column(column, overflow="fold")
    for c in designs:
        table.add_row(
            c.name,
            str(c.order),
            str(c.module_count),
            str(c.joint_count),
            ", ".join(sorted({t.name for t in c.module_types})),
            ", ".join(sorted(c.behaviors)) or "-",
            c.description,
        )
    console.print(table)


def _library_metrics(where: list[str], simulate: bool, as_json: bool) -> None:
    from modcad.explore.metrics import METRICS, PAYLOAD_CAP, library_metrics
    from modcad.explore.where import parse_conditions, select

    condition = parse_conditions(where, METRICS) if where else None  # a bad condition fails before any measuring
    err = Console(stderr=True, soft_wrap=True)
    with err.status("measuring the library" + (" (simulating locomotion)" if simulate else ""), spinner="dots"):
        rows = library_metrics(simulate=simulate)
    chosen = select(rows, condition) if condition is not None else rows
    if as_json:
        print(json.dumps(chosen, indent=2, default=str))
        return
    table = Table(title="modcad standard library: metrics" + (f" where {' and '.join(where)}" if where else ""))
    for column in ("name", "modules", "mass", "height", "footprint", "payload", "limited by", "speed", "fastest"):
        table.add_column(column, overflow="fold")

    def number(value: object, scale: float, unit: str, digits: int = 1) -> str:
        return "-" if not isinstance(value, int | float) else f"{value * scale:.{digits}f} {unit}"

    for row in chosen:
        table.add_row(
            str(row["name"]),
            str(row["modules"]),
            number(row["mass_kg"], 1, "kg", 3),
            number(row["height_m"], 100, "cm"),
            number(row["footprint_m2"], 1e4, "cm²", 0),
            f"≥ {number(row['payload_kg'], 1000, 'g', 0)}"
            if row.get("payload_kg") == PAYLOAD_CAP
            else number(row["payload_kg"], 1000, "g", 0),
            str(row.get("payload_limited_by") or "-"),
            number(row.get("speed_cm_s"), 1, "cm/s"),
            str(row.get("fastest") or "-"),
        )
    console.print(table)
    if not chosen:
        err.print("no design meets " + " and ".join(where), highlight=False)


@app.command()
def modules(
    types: Annotated[
        list[str] | None, typer.Argument(help="module type names or module-type files (default: every built-in type)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON: a list of module types")] = False,
) -> None:
    """List the module types: joints (kind, range, speed, torque), faces and their connector types,
    masses, connector limits, and the source of every number."""
    from modcad.loading import resolve_module_type
    from modcad.modules import module_type_names

    chosen = [resolve_module_type(t, Path.cwd()) for t in (types or module_type_names())]
    summaries = [t.summary() for t in chosen]
    if as_json:
        print(json.dumps(summaries, indent=2))
        return
    overview = Table(title="module types")
    for column in ("name", "mass", "pitch", "joints", "faces (connector)", "connector limits"):
        overview.add_column(column, overflow="fold")
    for t in summaries:
        faces: dict[str, list[str]] = {}
        for face in t["faces"]:
            faces.setdefault(face["connector"], []).append(face["name"])
        overview.add_row(
            t["name"],
            f"{t['mass_kg']:.3f} kg",
            f"{t['pitch_m']['value'] * 1000:g} mm",
            "\n".join(f"{j['name']}: {_joint_text(j)}" for j in t["joints"]) or "none",
            "\n".join(f"{', '.join(names)} ({connector})" for connector, names in faces.items()),
            "\n".join(
                f"{c['name']}: {_quantity_text(c['normal_force'])} pull, {_quantity_text(c['shear_force'])} shear, "
                f"{_quantity_text(c['bending_moment'])} bending; joins {', '.join(c['joins']) or 'nothing'}"
                for c in t["connectors"]
            ),
        )
    console.print(overview)
    for t in summaries:
        console.print(_sources_table(t))


def _joint_text(joint: dict[str, Any]) -> str:
    span = f"{joint['range_deg'][0]:g}° to {joint['range_deg'][1]:g}°" if "range_deg" in joint else "continuous"
    return f"{span}, {_quantity_text(joint['max_speed'])}, {_quantity_text(joint['max_torque'])}"


def _quantity_text(q: dict[str, Any]) -> str:
    return f"{q['value']:g} {q['unit'].replace('*', '·')}"


def _sources_table(t: dict[str, Any]) -> Table:
    """One module type's numbers, each with its source."""
    table = Table(title=f"{t['name']}: {t['description']}", title_justify="left")
    for column in ("quantity", "value", "source"):
        table.add_column(column, overflow="fold")
    table.add_row("pitch", _quantity_text(t["pitch_m"]), t["pitch_m"]["source"])
    for mass in t["masses"]:
        table.add_row(f"mass of {mass['link']}", _quantity_text(mass), mass["source"])
    for joint in t["joints"]:
        for key in ("lower", "upper", "max_speed", "max_torque"):
            if key in joint:
                table.add_row(f"{joint['name']} {key.replace('_', ' ')}", _quantity_text(joint[key]), joint[key]["source"])
    for connector in t["connectors"]:
        table.add_row(
            f"connector {connector['name']}",
            f"joins {', '.join(connector['joins']) or 'nothing'}; offsets {', '.join(map(str, connector['offsets_deg']))}°",
            connector["description"],
        )
        for key in ("normal_force", "shear_force", "bending_moment"):
            table.add_row(f"  {key.replace('_', ' ')}", _quantity_text(connector[key]), connector[key]["source"])
    return table


def _tree_json(config: Configuration) -> dict[str, Any]:
    out: dict[str, Any] = {"design": config.name, "order": config.order, "modules": config.module_count}
    if config.parts:
        out["parts"] = {instance: _tree_json(part) for instance, part in config.parts}
    return out


def _tree(config: Configuration, label: str) -> Tree:
    if config.is_module:
        return Tree(f"[bold]{label}[/]: {config.name}")
    tree = Tree(f"[bold]{label}[/]: {config.name} (order {config.order}, {config.module_count} modules)")
    for instance, part in config.parts:
        tree.add(_tree(part, instance))
    return tree


@app.command()
def show(
    design: DesignArgument,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
    everything: Annotated[bool, typer.Option("--all", help="list the behaviors of parts at every depth")] = False,
) -> None:
    """Show a design: its composition tree, counts, order, connections, its own behaviors and its parts'."""
    from modcad.loading import load

    config = load(design)
    catalog = config.behavior_catalog
    by_part = {instance: [f"{instance}.{name}" for name in part.behavior_catalog.own] for instance, part in config.parts}
    loops = [str(e.connection) for e in config.kinematics.loop_edges]
    facts = _summary(config) | {
        "mass_kg": round(config.mass, 4),
        "root": config.root,
        "composition": _tree_json(config),
        "connections": [[c.face_a, c.face_b, c.offset_deg] for c in config.connections],
        "loops": loops,
        "free_faces": len(config.free_faces),
        "own_behaviors": {name: config.behaviors[name] for name in config.behavior_catalog.own},
        "inherited_behaviors": sorted(catalog.inherited),
        "part_behaviors": {instance: names for instance, names in by_part.items() if names},
    }
    if as_json:
        print(json.dumps(facts, indent=2))
        return
    console.print(_tree(config, config.name))
    console.print(
        f"order {config.order} · {config.module_count} modules · {config.joint_count} joints · "
        f"{config.mass:.3f} kg · root {config.root} · {len(config.connections)} connections "
        f"({len(loops)} closing loops) · {len(config.free_faces)} free faces"
    )
    if not catalog.all:
        console.print("no behaviors")
        return
    table = Table(title="behaviors" if everything else "behaviors: its own and its parts'")
    table.add_column("name")
    table.add_column("from")
    table.add_column("actions", justify="right")
    table.add_column("definition", overflow="fold")
    for name, node in catalog.own.items():
        table.add_row(name, "own", str(node.action_count), config.behaviors[name])
    shown = set(catalog.own)
    for instance, names in by_part.items():  # grouped by part, in the design's order of parts
        if names:
            table.add_section()
        for name in names:
            node = catalog.inherited[name]
            table.add_row(name, f"part {instance}", str(node.action_count), node.text())
            shown.add(name)
    hidden = [name for name in catalog.inherited if name not in shown]
    if everything:
        if hidden:
            table.add_section()
        for name in hidden:
            node = catalog.inherited[name]
            table.add_row(name, name.rsplit(".", 1)[0], str(node.action_count), node.text())
    console.print(table)
    if hidden and not everything:
        console.print(f"and {len(hidden)} more of deeper parts (e.g. {hidden[0]}): modcad show {design} --all lists them")


@app.command()
def export(
    design: DesignArgument,
    format: Annotated[ExportFormat, typer.Option("--format", "-f", help="yaml, json, urdf or mjcf")],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="file to write (default: stdout)")] = None,
) -> None:
    """Write a design as a design file (yaml/json), a URDF robot description or a MuJoCo model (mjcf)."""
    from modcad.loading import load, to_spec

    config = load(design)
    relative_to = output.resolve().parent if output is not None else Path.cwd()
    if format is ExportFormat.yaml:
        from modcad.configuration.design_file import design_text

        text = design_text(to_spec(config, relative_to))
    elif format is ExportFormat.json:
        text = to_spec(config, relative_to).model_dump_json(indent=2, exclude_defaults=True) + "\n"
    elif format is ExportFormat.mjcf:
        from modcad.export.mjcf import mjcf_text

        text = mjcf_text(config)
    else:
        from modcad.export.urdf import urdf_text

        text = urdf_text(config)
    _write(text, output)


@app.command()
def schema(
    output: Annotated[Path | None, typer.Option("-o", "--output", help="file to write (default: stdout)")] = None,
) -> None:
    """Print the JSON Schema of the design file format (for editors)."""
    from modcad.configuration.design_file import design_schema

    _write(json.dumps(design_schema(), indent=2) + "\n", output)


@app.command()
def render(
    design: Annotated[str | None, typer.Argument(help="a library design name or a design file path")] = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="image file (PNG), or a folder with --all")] = Path("design.png"),
    all_designs: Annotated[bool, typer.Option("--all", help="render every library design into the folder -o")] = False,
) -> None:
    """Draw a design in its default state (modules, wheels, faces, ground) to a PNG."""
    from modcad.library import library_names
    from modcad.loading import load
    from modcad.render import render_design

    if all_designs == (design is not None):
        raise ModcadError("give either a DESIGN or --all (with -o FOLDER)")
    if all_designs:
        output.mkdir(parents=True, exist_ok=True)
        for name in library_names():
            render_design(load(name), output / f"{name}.png")
            console.print(f"rendered {output / f'{name}.png'}")
        return
    assert design is not None
    if output.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ModcadError(f"output '{output}': choose an image file ending in .png, .svg or .pdf")
    render_design(load(design), output)
    console.print(f"rendered {output}")


BehaviorOption = Annotated[str, typer.Option("--behavior", "-b", help="a behavior of the design (own or c1.drive)")]


@app.command()
def run(
    design: DesignArgument,
    behavior: BehaviorOption,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Run a behavior under the kinematic model: every action's start, end and why, and the final state."""
    from modcad.behavior.schedule import execute
    from modcad.loading import load

    config = load(design)
    result = execute(config, config.behavior(behavior), name=behavior)
    if as_json:
        print(json.dumps(result.to_json() | {"design": config.name}, indent=2))
        return
    table = Table(title=f"{config.name}: {behavior} ({result.duration:.3f} s, {len(result.records)} actions)")
    for column in ("start (s)", "end (s)", "why", "action", "where"):
        table.add_column(column, overflow="fold")
    for record in result.records:
        table.add_row(f"{record.start:.3f}", f"{record.end:.3f}", record.reason, record.node.text(), record.path)
    console.print(table)
    final = {j: v for j, v in zip(config.joints, result.final_state) if abs(v) > 1e-12}
    console.print("final state (deg): " + (", ".join(f"{j} {np.rad2deg(v):.1f}" for j, v in final.items()) or "all 0"))


@app.command()
def plot(
    design: DesignArgument,
    behavior: BehaviorOption,
    output: Annotated[Path, typer.Option("-o", "--output", help="image file (PNG)")] = Path("timeline.png"),
) -> None:
    """Draw a behavior's timeline: its structure, a Gantt chart of actions per joint, and joint angles."""
    from modcad.behavior.schedule import execute
    from modcad.loading import load
    from modcad.render.timeline import plot_timeline

    if output.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ModcadError(f"output '{output}': choose an image file ending in .png, .svg or .pdf")
    config = load(design)
    plot_timeline(execute(config, config.behavior(behavior), name=behavior), output)
    console.print(f"plotted {output}")


@app.command()
def verify(
    design: DesignArgument,
    behavior: Annotated[str | None, typer.Option("--behavior", "-b", help="check this behavior")] = None,
    all_behaviors: Annotated[bool, typer.Option("--all-behaviors", help="check the design and every behavior")] = False,
    dt: Annotated[float, typer.Option("--dt", help="sampling time of a behavior check, seconds")] = 0.01,
    t_max: Annotated[float, typer.Option("--t-max", help="how long a behavior may be unstable, seconds")] = 0.5,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Verify a design (default state) or its behaviors: exit 0 when valid, 1 when any finding is an error."""
    from modcad.loading import load
    from modcad.verify import verify as run_verify

    if behavior is not None and all_behaviors:
        raise ModcadError("give --behavior NAME or --all-behaviors, not both")
    if not (dt > 0) or dt > 10:
        raise ModcadError(f"--dt must be a time step in seconds between 0 and 10 (e.g. 0.01), got {dt}")
    if not (t_max >= 0):
        raise ModcadError(f"--t-max must be a time in seconds ≥ 0, got {t_max}")
    config = load(design)
    targets: list[str | None] = [behavior] if behavior is not None else [None]
    if all_behaviors:
        targets += list(config.behavior_catalog.own)
    elif behavior is not None:
        config.behavior(behavior)  # an unknown name is bad input: exit 2 before any work
    reports = []
    from rich.progress import Progress

    with Progress(transient=True, console=Console(stderr=True), disable=as_json) as bar:
        for target in targets:
            label = target or "configuration"
            task = bar.add_task(f"{config.name}: {label}", total=1.0)

            def report_progress(stage: str, done: float, task: Any = task, label: str = label) -> None:
                bar.update(task, completed=done, description=f"{label}: {stage}")

            reports.append(run_verify(config, target, dt=dt, t_max=t_max, progress=report_progress))
            bar.update(task, completed=1.0)
    if as_json:
        payload = [r.to_json() for r in reports]
        print(json.dumps(payload[0] if len(payload) == 1 else payload, indent=2))
    else:
        for report in reports:
            _print_report(report)
    raise typer.Exit(0 if all(r.valid for r in reports) else 1)


def _print_report(report: Any) -> None:
    title = report.design + (f" · behavior {report.behavior}" if report.behavior else " · configuration")
    verdict = "[bold green]valid[/]" if report.valid else "[bold red]not valid[/]"
    console.print(f"[bold]{title}[/]: {verdict} ({report.modules} modules, order {report.order})")
    if report.guarantee:
        console.print(f"  {report.guarantee}")
    facts = report.summary.facts()
    if facts:
        console.print("  " + "; ".join(facts))
    if not report.findings:
        console.print("  no findings")
        return
    shown = 6
    for check in sorted({f.check for f in report.findings}):
        group = [f for f in report.findings if f.check == check]
        errors = sum(f.severity == "error" for f in group)
        warnings = len(group) - errors
        counts = ", ".join(
            part
            for part in (
                f"{errors} error{'s' * (errors != 1)}" if errors else "",
                f"{warnings} warning{'s' * (warnings != 1)}" if warnings else "",
            )
            if part
        )
        console.print(f"  [bold]{check}[/] ({counts})")
        for finding in sorted(group, key=lambda f: (f.severity != "error", f.t_start))[:shown]:
            colour = "red" if finding.severity == "error" else "yellow"
            when = "" if finding.t_end == 0 and finding.t_start == 0 else f"{finding.t_start:.3f}–{finding.t_end:.3f} s  "
            console.print(f"    [{colour}]{finding.severity}[/] {when}{escape(finding.message)}", highlight=False)
        if len(group) > shown:
            console.print(f"    … and {len(group) - shown} more (--json lists them all)")


def _warn_unbuildable(config: Configuration, err: Console) -> None:
    """Say, before simulating, which connections cannot be made in the design's state: MuJoCo welds every
    connection, so it pulls those faces together at the start, which a real robot could not be built to do."""
    from modcad.verify.checks import loop_findings

    for closure in config.kinematics.loop_closures(config.default_state):
        for finding in loop_findings((closure,)):  # the one state: a finding when the faces are apart
            apart = f"{finding.data['position_error_m'] * 1000:.1f} mm and {finding.data['angle_error_deg']:.1f}°"
            err.print(
                f"[yellow]warning:[/] connection {escape(str(closure.connection))} cannot be made in the design's state: "
                f"its faces are {apart} apart, and the simulation's weld pulls them together at the start",
                highlight=False,
            )


@app.command()
def simulate(
    design: DesignArgument,
    behavior: Annotated[str | None, typer.Option("--behavior", "-b", help="run this behavior")] = None,
    duration: Annotated[float | None, typer.Option("--duration", help="seconds (default: the behavior + 1 s)")] = None,
    video: Annotated[Path | None, typer.Option("--video", help="film it: FILE.mp4 or FILE.gif")] = None,
    scene: Annotated[Path | None, typer.Option("--scene", help="objects around the design: a scene file (YAML)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Simulate a design (and a behavior) in MuJoCo: exit 0 when no error event, 1 otherwise."""
    from modcad.loading import load
    from modcad.sim import simulate as run_simulation
    from modcad.sim.scene import load_scene
    from modcad.sim.video import check_video_path

    if video is not None:
        check_video_path(video)
    props = load_scene(scene) if scene is not None else ()
    if duration is not None and not (0 < duration <= 3600):
        raise ModcadError(f"--duration must be a number of seconds between 0 and 3600, got {duration}")
    config = load(design)
    if behavior is not None:
        config.behavior(behavior)
    elif duration is None:
        duration = 2.0
    err = Console(stderr=True, soft_wrap=True)
    _warn_unbuildable(config, err)
    from rich.progress import Progress

    with Progress(transient=True, console=err, disable=as_json) as bar:
        task = bar.add_task(f"simulating {config.name}", total=1.0)
        result = run_simulation(
            config,
            behavior,
            duration=duration,
            video=video,
            props=props,
            progress=lambda done: bar.update(task, completed=done),
        )
    if as_json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        verdict = "[bold green]valid[/]" if result.report.valid else "[bold red]not valid[/]"
        console.print(
            f"[bold]{config.name}[/]{' · ' + behavior if behavior else ''}: {verdict} — simulated "
            f"{result.duration:.2f} s at {result.real_time_factor:.1f}× real time; travelled "
            f"{result.travelled:.3f} m, turned {np.rad2deg(result.heading_change):.1f}°"
        )
        for name, (start, end) in result.props.items():
            console.print(
                f"  {name} moved from ({', '.join(f'{v:.3f}' for v in start)}) to ({', '.join(f'{v:.3f}' for v in end)}) m",
                highlight=False,
            )
        for event in result.events:
            console.print(f"  {event.time:7.3f} s  {event.kind:<13} {escape(event.message)}", highlight=False)
        if not result.events:
            console.print("  no events")
    raise typer.Exit(0 if result.report.valid else 1)


@app.command()
def studio(
    design: Annotated[str, typer.Argument(help="the design to open (default: a single module)")] = "module",
    port: Annotated[int, typer.Option("--port", help="port to serve on")] = 8080,
    workspace: Annotated[Path, typer.Option("--workspace", help="folder of your designs (read and written)")] = Path("workspace"),
    host: Annotated[str, typer.Option("--host", help="address to serve on (default: this machine only)")] = "127.0.0.1",
) -> None:
    """The design studio in the browser: build, pose, program, verify and simulate designs."""
    from modcad.studio.app import serve

    if not 0 < port < 65536:
        raise ModcadError(f"--port must be between 1 and 65535, got {port}")
    err = Console(stderr=True, soft_wrap=True)
    if host not in ("127.0.0.1", "localhost", "::1"):
        err.print(f"[bold yellow]warning:[/] serving on {escape(host)}: anyone who can reach this machine can use the studio")
    server = serve(workspace, design, host=host, port=port)
    shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host
    console.print(f"modcad studio on [bold]http://{shown}:{server.get_port()}[/] (workspace {escape(str(workspace.resolve()))})")
    console.print("press Ctrl+C to stop")
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        server.stop()


@app.command()
def embed(
    sub: Annotated[
        str,
        typer.Argument(help="the design to look for (a library name or a design file); with --library, the design to look in"),
    ],
    design: Annotated[str | None, typer.Argument(help="the design to look in (a library name or a design file)")] = None,
    exact: Annotated[bool, typer.Option("--exact", help="only exact embeddings (same faces, offsets and joints)")] = False,
    library_designs: Annotated[
        bool, typer.Option("--library", help="which standard-library designs the design contains")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="write the design with the found designs' behaviors adopted (a .yaml design file)"),
    ] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace an existing output file")] = False,
) -> None:
    """Find where one design sits inside another (exit 0 when found, 1 when not), or with --library which library
    designs a design contains; -o writes the design with their behaviors adopted through every embedding."""
    from modcad.embedding import adopt, adopt_all, contents_text, embedding_labels, library_contents
    from modcad.embedding import embed as find
    from modcad.library import library_names
    from modcad.loading import load

    if library_designs:
        if design is not None:
            raise ModcadError(f"--library takes one design, not two ('{sub}' and '{design}'): modcad embed --library DESIGN")
        target = load(sub)
        _check_output(output, overwrite)
        found = library_contents(target, exact=exact)
        if output is not None:
            _save_if(found, lambda: adopt_all(target, {c.name: load(c.name) for c in found}, found), output)
        if as_json:
            rows = [{"name": c.name, "count": c.count, "embeddings": [e.to_json() for e in c.embeddings]} for c in found]
            print(json.dumps({"design": target.name, "contains": rows}, indent=2))
        else:
            console.print(f"{target.name} contains {contents_text(found)}", highlight=False)
        raise typer.Exit(0 if found else 1)
    if design is None:
        raise ModcadError(
            f"give the design to look for '{sub}' in: modcad embed SUB DESIGN (or modcad embed --library DESIGN); "
            f"library designs are {', '.join(library_names())}"
        )
    part, target = load(sub), load(design)
    _check_output(output, overwrite)
    embeddings = find(part, target, exact=exact)
    if output is not None:
        _save_if(embeddings, lambda: adopt(target, part, embeddings), output)
    if as_json:
        print(json.dumps({"sub": part.name, "design": target.name, "embeddings": [e.to_json() for e in embeddings]}, indent=2))
    else:
        console.print(
            f"{part.name} in {target.name}: {len(embeddings)} embedding{'s' if len(embeddings) != 1 else ''}", highlight=False
        )
        for k, (e, label) in enumerate(zip(embeddings, embedding_labels(part, embeddings)), start=1):
            level = {1: "exact", 2: "up to the modules' symmetries", 3: "through a path of held modules"}[e.level]
            turned = sorted(j for j, m in e.joints.items() if m.sign < 0 or m.offset != 0.0)
            console.print(
                f"  {k}. {level}: {part.root} at {e.modules[part.root]}; behaviors as {label}_<name>"
                + (f"; reversed or offset joints: {', '.join(turned)}" if turned else "")
                + (f"; held: {', '.join(f'{j}={np.degrees(v):.1f}deg' for j, v in e.held.items())}" if e.held else ""),
                highlight=False,
            )
    raise typer.Exit(0 if embeddings else 1)


def _check_output(output: Path | None, overwrite: bool) -> None:
    """Refuse, before any work, an output that would replace a file or go into a folder that does not exist."""
    if output is None:
        return
    if output.suffix not in (".yaml", ".yml"):
        raise ModcadError(f"cannot write '{output}': choose a design file ending in .yaml")
    if output.exists() and not overwrite:
        raise ModcadError(f"'{output}' already exists; choose another name or pass --overwrite")
    if not output.parent.resolve().is_dir():
        raise ModcadError(f"cannot write '{output}': folder '{output.parent}' does not exist")


def _save_if(found: Any, adopted: Any, output: Path) -> None:
    """Write the adopted design when something was found (else say so and write nothing)."""
    from modcad.loading import save

    err = Console(stderr=True, soft_wrap=True)
    if not found:
        err.print(f"nothing found, so nothing to adopt: {output} not written", highlight=False)
        return
    save(adopted(), output, overwrite=True)
    err.print(f"wrote {output}", highlight=False)


def _cluster(workers: int | None, scheduler: str | None) -> Any:
    from modcad.explore.search import Cluster

    return Cluster(workers=workers, scheduler=scheduler)


WorkersOption = Annotated[int | None, typer.Option("--workers", help="check on a local Dask cluster of N processes")]
SchedulerOption = Annotated[
    str | None, typer.Option("--scheduler", help="check on the Dask cluster of this scheduler (tcp://HOST:PORT)")
]


@app.command()
def explore(
    design: DesignArgument,
    offset: Annotated[
        list[str] | None,
        typer.Option("--offset", help="vary the offset of the connection at this face (either face, inside parts too)"),
    ] = None,
    joint: Annotated[
        list[str] | None,
        typer.Option("--joint", help="vary a starting angle: JOINT=START:STOP:STEP (e.g. a.m1.tilt=-30deg:30deg:15deg)"),
    ] = None,
    face: Annotated[
        list[str] | None,
        typer.Option("--face", help="vary where the connection at this face joins: each free face of its module that fits"),
    ] = None,
    behavior: Annotated[str | None, typer.Option("--behavior", "-b", help="check this behavior too")] = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    top: Annotated[int, typer.Option("--top", help="show the best K variants")] = 10,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
    output: Annotated[Path | None, typer.Option("--output", "-o", help="write the best valid variant as a design file")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace an existing -o file")] = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="a picture of the space: margin against worst load (PNG)")] = None,
) -> None:
    """Check every combination of the given choices and rank the valid variants (stability margin, then
    worst load); exit 0 when some variant is valid, 1 when none is."""
    from rich.progress import Progress

    from modcad.explore.report import changes_text, explore_json, space_plot
    from modcad.explore.search import combinations, face_axis, joint_axis, offset_axis, run_variants
    from modcad.explore.variants import vary
    from modcad.loading import load, save

    config = load(design)
    cluster = _cluster(workers, scheduler)
    if behavior is not None:
        config.behavior(behavior)  # an unknown name is an error now, not in every variant
    axes = [offset_axis(config, f) for f in offset or []] + [joint_axis(config, text) for text in joint or []]
    axes += [face_axis(config, f) for f in face or []]
    _one_choice_each(axes)
    if not axes:
        raise ModcadError("nothing to vary: give --offset FACE, --joint JOINT=START:STOP:STEP or --face FACE (one or more)")
    _check_output(output, overwrite)
    if plot is not None and plot.suffix.lower() != ".png":
        raise ModcadError(f"--plot {plot}: choose an image file ending in .png")
    variants = combinations(axes)
    outcomes = []
    err = Console(stderr=True, soft_wrap=True)
    try:
        with Progress(console=err, transient=True, disable=as_json) as bar:
            task = bar.add_task(f"checking {len(variants)} variants", total=len(variants))
            for outcome in run_variants(config, variants, behavior, cluster=cluster):
                outcomes.append(outcome)
                bar.advance(task)
    except KeyboardInterrupt:
        err.print(f"stopped: {len(outcomes)} of {len(variants)} variants checked", highlight=False)
        if not outcomes:
            raise typer.Exit(130) from None
    result = explore_json(outcomes)
    ranked = sorted(outcomes, key=lambda o: o.rank())
    if plot is not None:
        space_plot(outcomes, plot, f"{config.name}: {len(outcomes)} variants, {result['valid']} valid")
    best = next((o for o in ranked if o.valid), None)
    if output is not None and best is not None:
        save(vary(config, best.changes), output, overwrite=True)
    if as_json:
        print(json.dumps(result, indent=2))
    else:
        table = Table(title=f"{config.name}: {result['valid']} of {result['checked']} variants valid")
        for column in ("#", "changes", "valid", "margin", "worst load", "why not"):
            table.add_column(column, overflow="fold")
        for k, o in enumerate(ranked[:top], start=1):
            table.add_row(
                str(k),
                changes_text(o),
                "yes" if o.valid else "no",
                "-" if o.margin_m is None else f"{o.margin_m * 1000:.1f} mm",
                "-" if o.worst_load is None else f"{o.worst_load:.0%}",
                o.error or ("" if o.valid else f"{o.errors} error finding(s)"),
            )
        console.print(table)
    if output is not None:
        err.print(f"wrote {output}" if best is not None else f"no valid variant: nothing written to {output}", highlight=False)
    if plot is not None:
        err.print(f"drew {plot}", highlight=False)
    raise typer.Exit(0 if best is not None else 1)


def _one_choice_each(axes: list[Any]) -> None:
    """Refuse two choices of one connection or joint: their changes would overwrite each other."""
    seen: dict[frozenset[str], str] = {}
    for axis in axes:
        change = next((c for c in axis if c is not None), None)
        if change is None:
            continue
        for faces, name in seen.items():
            if faces & change.faces():
                raise ModcadError(
                    f"{change.target} and {name} vary the same connection or joint; give each connection and joint once"
                )
        seen[change.faces()] = change.target


@app.command()
def repair(
    design: DesignArgument,
    behavior: Annotated[str | None, typer.Option("--behavior", "-b", help="make this behavior valid too")] = None,
    output: Annotated[Path | None, typer.Option("--output", "-o", help="write the repaired design here")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace an existing -o file")] = False,
    max_changes: Annotated[int, typer.Option("--max-changes", help="the most changes a repair may make")] = 2,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """The fewest changes (connection offsets, starting joint angles, which free face a part joins) that
    make the verdict valid; exit 0 when fixed, 1 when no fix was found within the limits."""
    from rich.progress import Progress

    from modcad.explore.repair import repair as run_repair
    from modcad.explore.report import changes_text, explore_json
    from modcad.explore.variants import vary
    from modcad.loading import load, save

    if not 1 <= max_changes <= 4:
        raise ModcadError(f"--max-changes must be 1 to 4, not {max_changes}")
    config = load(design)
    cluster = _cluster(workers, scheduler)
    if behavior is not None:
        config.behavior(behavior)
    _check_output(output, overwrite)
    err = Console(stderr=True, soft_wrap=True)
    with Progress(console=err, transient=True, disable=as_json) as bar:
        task = bar.add_task("searching", total=None)
        result = run_repair(
            config, behavior, max_changes=max_changes, cluster=cluster, progress=lambda n: bar.update(task, completed=n)
        )
    tried = ", ".join(f"{n} {kind} changes" for kind, n in result.candidates.items()) or "nothing"
    if as_json:
        # The exploration's shape (DESIGN.md §5) with what the repair adds beside it; "best" is the repair.
        found = explore_json(result.outcomes) | {"best": result.fixed.to_json() if result.fixed else None}
        extra = {
            "design": config.name,
            "valid_before": result.original.valid,
            "fixed": result.fixed is not None,
            "candidates": result.candidates,
            "changes": [c.text() for c in result.fixed.changes] if result.fixed else None,
        }
        print(json.dumps(found | extra, indent=2))
    elif result.original.valid:
        console.print(f"{config.name} is already valid: nothing to change")
    elif result.fixed is None:
        console.print(
            f"no fix found for {config.name} with up to {max_changes} changes: checked {result.checked} variants "
            f"(single changes tried: {tried})"
        )
    else:
        margin = result.fixed.margin_m
        console.print(
            f"{config.name}: {len(result.fixed.changes)} change(s) make it valid"
            + (f" (stability margin {margin * 1000:.1f} mm)" if margin is not None else "")
            + f", found among {result.checked} variants:"
        )
        console.print(changes_text(result.fixed), highlight=False)
    if output is not None and result.fixed is not None:
        save(vary(config, result.fixed.changes), output, overwrite=True)
        err.print(f"wrote {output}", highlight=False)
    raise typer.Exit(0 if result.fixed is not None else 1)


@app.command("import")
def import_command(
    file: Annotated[Path, typer.Argument(help="a .conf, .struct, .gait or .control file of the original SMORES tool")],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="design file to write (default: stdout)")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace existing files")] = False,
    adopt: Annotated[bool, typer.Option("--adopt", help="add the behaviors of the library designs found in it")] = False,
) -> None:
    """Import a design or gait from the SMORES lab's original design tool as a modcad design file, and say which
    library designs it contains."""
    from dataclasses import replace

    from modcad.embedding import adopt_all, contents_text, library_contents
    from modcad.importer import import_file
    from modcad.loading import dumps, load, save

    result = import_file(file)
    err = Console(stderr=True, soft_wrap=True)
    err.print(
        f"imported {file}: {result.config.module_count} modules, order {result.config.order}"
        + (f", behavior {result.behavior}" if result.behavior else "")
        + f"; largest deviation from the recorded positions {result.deviation * 1000:.3f} mm",
        highlight=False,
    )
    for warning in result.warnings:
        err.print(f"[yellow]warning:[/] {warning}", highlight=False)
    if output is None and result.parts:
        what = (
            f"comes apart into {len(result.groups)} unconnected groups, one design each"
            if len(result.groups) > 1
            else f"is composed of {len(result.parts)} part designs"
        )
        raise ModcadError(f"{file} {what}; give -o DESIGN.yaml to write them beside it")
    targets = [] if output is None else [output] + [output.parent / name for name in result.parts]
    if not overwrite:
        for target in targets:
            if target.exists():
                raise ModcadError(f"'{target}' already exists; choose another name or pass --overwrite")
    if output is not None and not output.parent.is_dir():
        raise ModcadError(f"cannot write '{output}': folder '{output.parent}' does not exist")
    found = library_contents(result.config)
    if adopt and found:
        result = replace(result, config=adopt_all(result.config, {c.name: load(c.name) for c in found}, found))
    err.print(
        f"it contains {contents_text(found)}"
        + ("; their behaviors are adopted" if adopt and found else "; --adopt adds their behaviors" if found else ""),
        highlight=False,
    )
    if output is None:
        sys.stdout.write(dumps(result.config, relative_to=Path.cwd()))
        return
    for name, part in result.parts.items():  # parts first, then the design that names them
        save(part, output.parent / name, overwrite=True)
    save(result.config, output, overwrite=True)
    err.print(f"wrote {', '.join(str(t) for t in targets)}", highlight=False)


def _write(text: str, output: Path | None) -> None:
    if output is None:
        sys.stdout.write(text)
        return
    try:
        output.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise ModcadError(f"cannot write '{output}': {exc.strerror}") from None


def main() -> None:
    """Entry point: run the app, turning input errors into one line and exit code 2."""
    try:
        app()
    except ModcadError as exc:
        Console(stderr=True, soft_wrap=True).print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False, markup=True)
        sys.exit(2)
    except OSError as exc:  # a file or folder named on the command line that cannot be read or written
        where = f"'{exc.filename}'" if exc.filename else "a file"
        Console(stderr=True, soft_wrap=True).print(
            f"[bold red]error:[/] cannot use {escape(where)}: {escape(str(exc.strerror or exc))}", highlight=False, markup=True
        )
        sys.exit(2)


if __name__ == "__main__":
    main()
