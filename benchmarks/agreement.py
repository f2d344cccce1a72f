"""Where verification and physics disagree: every library design and behavior, and every example.

For each case, the quasi-static verdict (``modcad verify``) and the MuJoCo verdict
(``modcad simulate``) are reduced to three questions: does it become unstable (a stability error /
a fall), do parts collide (a collision error / a collision event), is something overloaded (a
force error / a disconnection or tracking event)? The table lists every case and marks where the
answers differ, so disagreements are seen, not hidden.

    python benchmarks/agreement.py [--json]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import modcad.loading as loading
from modcad.library import library_names
from modcad.sim import simulate
from modcad.sim.scene import load_scene
from modcad.verify import verify

EXAMPLES = Path(__file__).parents[1] / "examples"
QUESTIONS = ("unstable", "collision", "overload")
# Behaviors run among props as well: the centaur picks the box of this scene up (verify counts the
# box as the behavior's payload, MuJoCo as a free body between its fingers).
SCENES = {("centaur", "pick_and_carry"): EXAMPLES / "scenes" / "box_beside.yaml"}


def _verify_answers(report) -> dict[str, bool]:  # noqa: ANN001
    errors = {f.check for f in report.findings if f.severity == "error"}
    return {"unstable": "stability" in errors, "collision": "collision" in errors, "overload": "force" in errors}


def _simulate_answers(result) -> dict[str, bool]:  # noqa: ANN001
    kinds = {e.kind for e in result.events}
    return {
        "unstable": "fall" in kinds,
        "collision": "collision" in kinds,
        "overload": bool(kinds & {"disconnection", "tracking"}),
    }


def cases() -> list[tuple[str, str | None, Path | None]]:
    """(design, behavior or None for the design standing, scene or None)."""
    out: list[tuple[str, str | None, Path | None]] = []
    for name in library_names():
        out.append((name, None, None))
        out += [(name, b, None) for b in loading.load(name).behaviors]
    out += [(design, behavior, scene) for (design, behavior), scene in SCENES.items()]
    for path in sorted(EXAMPLES.glob("*.yaml")):
        config = loading.load(path)
        out.append((str(path), None, None))
        out += [(str(path), b, None) for b in config.behaviors]
    return out


def main() -> None:
    rows = []
    for design, behavior, scene in cases():
        config = loading.load(design)
        static = _verify_answers(verify(config, behavior))
        props = load_scene(scene) if scene else ()
        result = simulate(config, behavior, duration=None if behavior else 2.0, props=props)
        physics = _simulate_answers(result)
        differ = [q for q in QUESTIONS if static[q] != physics[q]]
        rows.append(
            {
                "design": Path(design).stem,
                "behavior": behavior,
                "scene": scene.stem if scene else None,
                "verify": static,
                "simulate": physics,
                "disagree": differ,
                "events": [e.message for e in result.events][:3],
            }
        )
    if "--json" in sys.argv:
        print(json.dumps(rows, indent=2))
        return
    print(f"{'design':<24} {'behavior':<20} " + " ".join(f"{q:>22}" for q in QUESTIONS))
    for row in rows:
        cells = []
        for q in QUESTIONS:
            mark = "  <-- differs" if q in row["disagree"] else ""
            cells.append(f"{'yes' if row['verify'][q] else 'no':>3}/{'yes' if row['simulate'][q] else 'no':<3}{mark:>14}")
        behavior = str(row["behavior"] or "-") + (f" in {row['scene']}" if row["scene"] else "")
        print(f"{row['design']:<24} {behavior:<20} " + " ".join(cells))
    disagreements = sum(bool(r["disagree"]) for r in rows)
    print(f"\n{len(rows)} cases (verify/simulate answers); {disagreements} with a disagreement")


if __name__ == "__main__":
    main()
