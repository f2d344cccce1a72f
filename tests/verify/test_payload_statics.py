"""A carried payload in stability and loads, with hand-computed answers.

SMORES link masses (smores.yaml, DESIGN.md section 2): body 0.310 kg at the centre, wheels 0.037 kg each
on the axle (symmetric about the centre), U-hinge 0.128 kg 0.030 m toward the front face, front plate
0.046 kg 0.046 m toward it (0.050 − 0.004). A module weighs their sum, 0.558 kg (DESIGN.md's table says
0.557 kg, but its parts add up to 0.558), and its centre of mass lies
(0.128·0.030 + 0.046·0.046) / 0.558 = 0.005956 / 0.558 = 0.010674 m toward its front face when untilted.
A payload is held at the holding module's centre (its body frame's origin).

Two designs stand on a chain of three lying on its wheels (m1, m2, m3 along +y at y = −0.1, 0, 0.1, centres
0.045 m up, root m2): support x ∈ [−0.05, 0.05] (the wheels' outer faces), y ∈ [−0.1, 0.1] (the axles).
m3's front face is tilted up (90°) and carries a tower module t (centre (0, 0.1, 0.145)), whose front
face is tilted to horizontal and carries an arm module a: toward −y in the *crane* (a's centre at
(0, 0, 0.145), over m2) and toward +y in the *outreach* (a at (0, 0.2, 0.145), past m3's axle).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import modcad
from modcad import Configuration, compose
from modcad.verify import verify
from modcad.verify.force import LoadModel
from modcad.verify.stability import centre_of_mass, support
from tests.behavior.helpers import behavior

G = 9.81
MODULE = 0.310 + 2 * 0.037 + 0.128 + 0.046  # 0.558 kg
HINGE_MOMENT = 0.128 * 0.030 + 0.046 * 0.046  # kg·m: the hinge and plate about the module's centre, 0.005956
COM_OFFSET = HINGE_MOMENT / MODULE  # 0.010674 m
# Moment (kg·m) about the tower's axis (the vertical line through m3 and t) of what the crane's arm side puts
# there: t's hinge and plate (horizontal) and the arm module a, whose centre is 0.1 m out and whose centre of
# mass is 0.010674 m further: 0.005956 + 0.558·0.110674 = 0.067712.
ARM_MOMENT = HINGE_MOMENT + MODULE * (0.1 + COM_OFFSET)
TILT_LIMIT, BENDING_LIMIT, SHEAR_LIMIT = 2.3, 3.0, 40.0


def _tower(module: Configuration, tower_tilt: float, name: str) -> Configuration:
    return compose(
        {"m1": module, "m2": module, "m3": module, "t": module, "a": module},
        [("m1.front", "m2.back", 0), ("m2.front", "m3.back", 0), ("m3.front", "t.back", 0), ("t.front", "a.back", 0)],
        root="m2",
        state={"m3.tilt": math.pi / 2, "t.tilt": tower_tilt},
        name=name,
    )


@pytest.fixture(scope="module")
def crane(module: Configuration) -> Configuration:
    return _tower(module, math.pi / 2, "crane")


@pytest.fixture(scope="module")
def outreach(module: Configuration) -> Configuration:
    return _tower(module, -math.pi / 2, "outreach")


@pytest.fixture(scope="module")
def chain3() -> Configuration:
    return modcad.load("chain3")


def _payload(config: Configuration, **held: float) -> np.ndarray:
    row = np.zeros((1, config.module_count))
    for name, mass in held.items():
        row[0, config.module_index[name]] = mass
    return row


def test_the_hand_figures_match_the_library(
    chain3: Configuration,
    crane: Configuration,
    outreach: Configuration,
) -> None:
    assert chain3.module_types[0].mass == pytest.approx(MODULE, abs=1e-12)
    centres = {m: pose[:3, 3] for m, pose in chain3.forward_kinematics().items()}
    for name, y in (("m1", -0.1), ("m2", 0.0), ("m3", 0.1)):
        np.testing.assert_allclose(centres[name], [0.0, y, 0.045], atol=1e-9)
    for design, arm_y in ((crane, 0.0), (outreach, 0.2)):
        centres = {m: pose[:3, 3] for m, pose in design.forward_kinematics().items()}
        np.testing.assert_allclose(centres["t"], [0.0, 0.1, 0.145], atol=1e-9)
        np.testing.assert_allclose(centres["a"], [0.0, arm_y, 0.145], atol=1e-9)
    np.testing.assert_allclose(
        centre_of_mass(chain3, chain3.kinematics.solve(chain3.default_state)), [[0, COM_OFFSET, 0.045]], atol=1e-9
    )


# --- centre of mass and support ---------------------------------------------------------------------------


def test_a_payload_at_the_end_of_a_chain_moves_its_centre_of_mass(chain3: Configuration) -> None:
    """0.2 kg at m3's centre (0, 0.1, 0.045): y = (3·0.558·0.010674 + 0.2·0.1) / (3·0.558 + 0.2)
    = (0.017868 + 0.02) / 1.874 = 0.020207 m, a shift of 0.2·(0.1 − 0.010674)/1.874 = 0.009533 m.
    (Were the modules' centres of mass at their centres, the shift would be 0.2·0.1/1.874.)"""
    solution = chain3.kinematics.solve(chain3.default_state)
    com = centre_of_mass(chain3, solution, _payload(chain3, m3=0.2))
    expected_y = (3 * MODULE * COM_OFFSET + 0.2 * 0.1) / (3 * MODULE + 0.2)
    assert expected_y == pytest.approx(0.020207, abs=1e-6)
    np.testing.assert_allclose(com, [[0.0, expected_y, 0.045]], atol=1e-9)
    shift = com[0, 1] - centre_of_mass(chain3, solution)[0, 1]
    assert shift == pytest.approx(0.2 * (0.1 - COM_OFFSET) / (3 * MODULE + 0.2), abs=1e-9)
    np.testing.assert_allclose(centre_of_mass(chain3, solution, _payload(chain3)), centre_of_mass(chain3, solution))


def test_the_centre_of_mass_with_payloads_is_the_mass_weighted_mean_in_any_state(chain3: Configuration) -> None:
    """(M·c₀ + Σ pᵢ·xᵢ) / (M + Σ pᵢ), with c₀ the design's own centre of mass and xᵢ the holders'
    centres, for two states at once, each with its own payloads."""
    states = np.stack(
        [
            chain3.state({"m1.tilt": math.radians(-20), "m2.tilt": math.radians(40), "m3.pan": math.radians(30)}),
            chain3.state({"m2.tilt": math.radians(-60), "m2.pan": math.radians(90), "m1.left": 1.0}),
        ]
    )
    payload = np.array([[0.3, 0.0, 0.1], [0.0, 0.25, 0.05]])
    solution = chain3.kinematics.solve(states)
    alone = centre_of_mass(chain3, solution)
    centres = np.stack([chain3.forward_kinematics(states)[m][:, :3, 3] for m in chain3.modules], axis=1)  # (2, 3, 3)
    mass = 3 * MODULE
    expected = (mass * alone + np.einsum("nm,nmi->ni", payload, centres)) / (mass + payload.sum(axis=1))[:, None]
    np.testing.assert_allclose(centre_of_mass(chain3, solution, payload), expected, atol=1e-12)
    assert not np.allclose(expected, alone, atol=1e-3)  # the payloads do move it


def test_a_heavy_payload_at_the_end_of_a_chain_narrows_its_margin(chain3: Configuration) -> None:
    """Without a payload the margin is 0.05 m, to the wheels' outer faces (y = 0.010674 is 0.089 m from
    the axles). 0.2 kg at m3 leaves y = 0.0202: still 0.05. 2 kg puts y at (0.017868 + 0.2)/3.674 = 0.059300:
    0.040700 m from m3's axle."""
    solution = chain3.kinematics.solve(chain3.default_state)
    margins = {p: support(chain3, solution, payload=_payload(chain3, m3=p)) for p in (0.0, 0.2, 2.0)}
    assert support(chain3, solution).margin[0] == pytest.approx(0.05, abs=1e-9)
    assert margins[0.2].margin[0] == pytest.approx(0.05, abs=1e-9)
    com_y = (3 * MODULE * COM_OFFSET + 2.0 * 0.1) / (3 * MODULE + 2.0)
    assert com_y == pytest.approx(0.059300, abs=1e-6)
    assert margins[2.0].margin[0] == pytest.approx(0.1 - com_y, abs=1e-9) and margins[2.0].kind[0] == "polygon"
    np.testing.assert_allclose(margins[2.0].centre_of_mass, [[0.0, com_y, 0.045]], atol=1e-9)


OUTREACH_Y_MOMENT = MODULE * (-0.1 + 0.0 + 0.1 + 0.1 + 0.2) + 4 * HINGE_MOMENT  # kg·m: 0.191224


@pytest.mark.parametrize(("payload", "margin"), [(0.0, 0.031461), (0.5, 0.011482), (1.5, -0.014504)])
def test_a_payload_on_the_outreach_arm_moves_it_toward_tipping(
    outreach: Configuration,
    payload: float,
    margin: float,
) -> None:
    """Centre of mass y: m1, m2 and a have their hinge moments along +y, t has it along +y (its front face
    points there), m3's points up. Σ m·y = 0.558·(−0.1 + 0 + 0.1 + 0.1 + 0.2) + 4·0.005956 = 0.191224 kg·m
    over 2.79 kg: y = 0.068539, margin 0.1 − y = 0.031461 (less than the 0.05 to the sides). A payload p at
    a's centre (y = 0.2): y = (0.191224 + 0.2·p)/(2.79 + p): 0.5 kg → 0.088518 (margin 0.011482); past
    p = 0.87776 kg it is beyond m3's axle: 1.5 kg → 0.114504, 0.014504 m outside."""
    com_y = (OUTREACH_Y_MOMENT + 0.2 * payload) / (5 * MODULE + payload)
    assert 0.1 - com_y == pytest.approx(margin, abs=1e-6)
    found = support(outreach, outreach.kinematics.solve(outreach.default_state), payload=_payload(outreach, a=payload))
    assert found.kind[0] == "polygon"
    assert found.margin[0] == pytest.approx(0.1 - com_y, abs=1e-9)
    assert found.centre_of_mass[0, 1] == pytest.approx(com_y, abs=1e-9)


def test_verify_finds_the_outreach_unstable_only_with_the_heavy_payload(outreach: Configuration) -> None:
    """Carried from 0.2 s to the end (1.2 s): 0.5 kg keeps the margin at 0.011482 m; 1.5 kg puts the centre
    of mass 0.014504 m beyond m3's axle, for 1 s (more than t_max = 0.5 s) and at the end."""
    light = verify(outreach, behavior(outreach, "series(wait(0.2s), carry(500g, a), wait(1s))"))
    assert light.valid and light.by_check("stability") == ()
    assert light.summary["min_stability_margin_m"] == pytest.approx(0.011482, abs=2e-6)
    heavy = verify(outreach, behavior(outreach, "series(wait(0.2s), carry(1.5kg, a), wait(1s))"))
    assert not heavy.valid
    (finding,) = [f for f in heavy.by_check("stability") if f.severity == "error"]
    assert finding.t_start == pytest.approx(0.2, abs=1e-9) and finding.t_end == pytest.approx(1.2, abs=1e-9)
    assert finding.data["margin_m"] == pytest.approx(-0.014504, abs=2e-6)
    assert heavy.summary["min_stability_margin_m"] == pytest.approx(-0.014504, abs=2e-6)


# --- loads -----------------------------------------------------------------------------------------------


def _loads_on_the_base_wheels(config: Configuration, payload: np.ndarray) -> dict[str, np.ndarray]:
    """LoadModel loads with the ground under the wheels of m1, m2 and m3 (the arm hangs, so its cuts carry
    its weight whatever the ground does): {cut name: (pull, shear, bending or torque, hanging kg)}."""
    solution = config.kinematics.solve(config.default_state)
    names = config.module_types[0].link_names
    links = len(names)
    touching = np.zeros((1, config.module_count * links), dtype=bool)
    where = np.zeros((1, config.module_count * links, 3))
    for module in ("m1", "m2", "m3"):
        m = config.module_index[module]
        for wheel in ("left_wheel", "right_wheel"):
            link = names.index(wheel)
            touching[0, m * links + link] = True
            where[0, m * links + link, :2] = solution.link_poses[0, m, link, :2, 3]
    loads = LoadModel(config).loads(solution, touching, where, payload=payload)
    return {cut.name: loads.detail[0, k] for k, cut in enumerate(loads.cuts)}


ROOT_CUT = "m3.front : t.back (0 deg)"  # where the cantilever (t and a) leaves the base
ARM_CUT = "t.front : a.back (0 deg)"


def test_a_payload_on_a_cantilever_adds_its_weight_times_its_lever(crane: Configuration) -> None:
    """0.5 kg at a's centre. At the root cut (m3's upward front face, on the tower's axis): the lever is
    0.1 m, so the bending grows from 9.81·0.067712 = 0.664255 N·m by 0.5·9.81·0.1 = 0.4905 N·m; the force
    is vertical, along the face normal, and presses (pull −(1.116 + 0.5)·9.81 N). At the arm's connector (a
    horizontal face 0.05 m from a's centre): shear 0.558·9.81 = 5.474 N grows by 0.5·9.81 = 4.905 N and
    bending 9.81·0.558·0.060674 = 0.332 N·m by 0.5·9.81·0.05 = 0.24525 N·m. The tilt joints of m3 and t
    both hold the whole arm side: 0.664255 N·m + 0.4905 N·m."""
    without = _loads_on_the_base_wheels(crane, _payload(crane))
    held = _loads_on_the_base_wheels(crane, _payload(crane, a=0.5))
    assert without[ROOT_CUT][2] == pytest.approx(G * ARM_MOMENT, abs=1e-9)
    assert held[ROOT_CUT][2] - without[ROOT_CUT][2] == pytest.approx(0.5 * G * 0.1, abs=1e-9)
    assert held[ROOT_CUT][0] == pytest.approx(-(2 * MODULE + 0.5) * G, abs=1e-9)
    assert held[ROOT_CUT][1] == pytest.approx(0.0, abs=1e-9)
    assert (without[ROOT_CUT][3], held[ROOT_CUT][3]) == pytest.approx((2 * MODULE, 2 * MODULE + 0.5), abs=1e-9)
    assert without[ARM_CUT][1] == pytest.approx(MODULE * G, abs=1e-9)
    assert held[ARM_CUT][1] - without[ARM_CUT][1] == pytest.approx(0.5 * G, abs=1e-9)
    assert without[ARM_CUT][2] == pytest.approx(G * MODULE * (0.05 + COM_OFFSET), abs=1e-9)
    assert held[ARM_CUT][2] - without[ARM_CUT][2] == pytest.approx(0.5 * G * 0.05, abs=1e-9)
    assert held[ARM_CUT][3] == pytest.approx(MODULE + 0.5, abs=1e-9)
    for joint in ("m3.tilt", "t.tilt"):
        assert without[joint][0] == pytest.approx(G * ARM_MOMENT, abs=1e-9)
        assert held[joint][0] == pytest.approx(G * (ARM_MOMENT + 0.5 * 0.1), abs=1e-9)
    # a's own tilt holds only its hinge and plate; the payload hangs on its body, on the near side.
    assert held["a.tilt"][0] == pytest.approx(without["a.tilt"][0], abs=1e-12)
    assert held["a.tilt"][0] == pytest.approx(G * HINGE_MOMENT, abs=1e-9)


def test_verify_reports_the_payload_it_counted(chain3: Configuration) -> None:
    lift = "series(set(m1.tilt, 30deg), carry(100g, m1, m3), set(m1.tilt, 0deg), drop(m1, m3), wait(1s))"
    report = verify(chain3, behavior(chain3, lift))
    assert report.summary["max_payload_kg"] == pytest.approx(0.1, abs=1e-9)
    # Two carries at once add up (50 g + 30 g), and the largest total over the run is reported.
    steps = ["carry(50g, m1)", "wait(0.5s)", "carry(30g, m2, m3)", "wait(0.5s)", "drop(m1, m2, m3)", "carry(70g, m2)"]
    both = f"series({', '.join(steps)}, wait(0.5s))"
    assert verify(chain3, behavior(chain3, both)).summary["max_payload_kg"] == pytest.approx(0.08, abs=1e-9)
    assert "max_payload_kg" not in verify(chain3, "drive").summary


def _crane_lift(mass: str) -> str:
    return f"series(wait(0.2s), carry({mass}, a), wait(0.3s), drop(a), wait(0.2s))"


def test_the_crane_is_valid_without_a_payload(crane: Configuration) -> None:
    report = verify(crane, behavior(crane, "series(wait(0.2s), wait(0.5s))"))
    assert report.valid and report.findings == ()
    assert report.summary["worst_joint"]["fraction_of_limit"] == pytest.approx(G * ARM_MOMENT / TILT_LIMIT, abs=1e-4)


@pytest.mark.parametrize(
    ("mass", "kg", "joint_severity", "connector_severity"),
    [
        ("1kg", 1.0, None, None),  # 0.715 of the tilt limit: below the 0.8 warning
        ("1.6kg", 1.6, "warning", None),  # 0.971
        ("1.75kg", 1.75, "error", None),  # 1.035: past p* = (2.3/9.81 − 0.067712)/0.1 = 1.667 kg
        ("2kg", 2.0, "error", "warning"),  # joints 1.142; the root connector bends 2.626 N·m, 0.875 of 3
        ("2500g", 2.5, "error", "error"),  # connector past p = (3/9.81 − 0.067712)/0.1 = 2.381 kg: 1.039
    ],
)
def test_a_heavy_payload_overloads_the_crane(
    crane: Configuration, mass: str, kg: float, joint_severity: str | None, connector_severity: str | None
) -> None:
    """The tilt joints of m3 and t hold 9.81·(0.067712 + 0.1·p) N·m against 2.3 N·m while a holds p kg
    (0.2 s to the drop at 0.5 s); the root connector bends as much against 3 N·m. The arm's connector
    stays below its limits: shear (0.558 + 2.5)·9.81 = 30.0 N of 40, bending 1.56 N·m of 3."""
    report = verify(crane, behavior(crane, _crane_lift(mass)))
    torque = G * (ARM_MOMENT + 0.1 * kg)
    assert report.summary["max_payload_kg"] == pytest.approx(kg, abs=1e-9)
    assert report.summary["worst_joint"]["fraction_of_limit"] == pytest.approx(torque / TILT_LIMIT, abs=1e-4)
    assert report.summary["worst_connector"]["name"] == ROOT_CUT
    assert report.summary["worst_connector"]["fraction_of_limit"] == pytest.approx(torque / BENDING_LIMIT, abs=1e-4)
    force = {f.data["cut"]: f for f in report.by_check("force")}
    expected = {}
    if joint_severity is not None:
        expected |= {"m3.tilt": joint_severity, "t.tilt": joint_severity}
    if connector_severity is not None:
        expected[ROOT_CUT] = connector_severity
    assert {cut: f.severity for cut, f in force.items()} == expected
    for cut, finding in force.items():
        limit = BENDING_LIMIT if cut == ROOT_CUT else TILT_LIMIT
        assert finding.data["fraction"] == pytest.approx(torque / limit, rel=1e-6)
        # From the carry at 0.2 s to the last sample (every 10 ms) before the drop at 0.5 s.
        assert finding.t_start == pytest.approx(0.2, abs=1e-9) and finding.t_end == pytest.approx(0.49, abs=1e-9)
    assert report.valid == (joint_severity != "error")
    assert report.by_check("stability") == ()  # the payload sits over m2, inside the support


# --- the simulation ---------------------------------------------------------------------------------------


def test_the_simulation_adds_the_payload_to_the_holding_bodies(chain3: Configuration) -> None:
    """0.3 kg shared by m1 and m3 from 0.2 s to 0.5 s: each of their body links (0.310 kg) weighs 0.150 kg
    more in the MuJoCo model meanwhile, m2's does not, and the model's masses are restored after the run."""
    import mujoco

    from modcad.sim import Simulation

    simulation = Simulation(chain3)
    bodies = [mujoco.mj_name2id(simulation.model, mujoco.mjtObj.mjOBJ_BODY, m) for m in chain3.modules]
    base = simulation.model.body_mass[bodies].copy()
    np.testing.assert_allclose(base, [0.310] * 3, atol=1e-9)
    total = float(simulation.model.body_mass.sum())
    assert total == pytest.approx(3 * MODULE, abs=1e-9)
    seen: list[tuple[float, np.ndarray, float]] = []

    def record(s: Simulation) -> None:
        seen.append((float(s.data.time), s.model.body_mass[bodies].copy(), float(s.model.body_mass.sum())))

    node = behavior(chain3, "series(wait(0.2s), carry(300g, m1, m3), wait(0.3s), drop(m1, m3), wait(0.2s))")
    simulation.run(node, duration=0.8, on_step=record)
    during = [(masses, whole) for t, masses, whole in seen if 0.25 <= t <= 0.45]
    before_or_after = [masses for t, masses, _ in seen if t <= 0.15 or t >= 0.6]
    assert during and before_or_after
    for masses, whole in during:
        np.testing.assert_allclose(masses - base, [0.15, 0.0, 0.15], atol=1e-9)
        assert whole == pytest.approx(total + 0.3, abs=1e-9)
    for masses in before_or_after:
        np.testing.assert_allclose(masses, base, atol=1e-12)
    np.testing.assert_allclose(simulation.model.body_mass[bodies], base, atol=1e-12)


def test_the_simulation_among_props_leaves_the_load_to_them(chain3: Configuration) -> None:
    """With a scene the objects themselves are the load: carry() adds no mass."""
    import mujoco

    from modcad.sim import Simulation
    from modcad.sim.scene import Prop

    simulation = Simulation(chain3, (Prop("post", (0.05, 0.05, 0.05), (1.0, 1.0, 0.025)),))
    bodies = [mujoco.mj_name2id(simulation.model, mujoco.mjtObj.mjOBJ_BODY, m) for m in chain3.modules]
    base = simulation.model.body_mass[bodies].copy()
    seen: list[np.ndarray] = []
    node = behavior(chain3, "series(carry(300g, m1, m3), wait(0.3s))")
    simulation.run(node, duration=0.3, on_step=lambda s: seen.append(s.model.body_mass[bodies].copy()))
    assert seen
    for masses in seen:
        np.testing.assert_allclose(masses, base, atol=1e-12)
