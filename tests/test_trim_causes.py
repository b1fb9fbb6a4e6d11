"""Trims that say why and gliding flight (issue 24): a sailplane (tests/data/sailplane.toml, no engine) trims in
a glide whose L/D, taken from the aerodynamic force, is the cotangent of the glide angle, taken from the attitude
(an unpowered steady glide: the air force balances the weight alone); without `maneuver = "glide"` it fails on
the missing freedom; a trim beyond an elevator or the thrust limit fails naming the control or the engines and the
value it needed, which is the value the same trim finds where the limit does not bind; a cantilever-wing
flutter step whose free trim fails on the thrust limit says so and names the way out."""

import json
import re

import numpy as np
import pytest

from flexsim.cli import main
from flexsim.equilibrium import FlightCondition, trim
from flexsim.model.build import build_model
from flexsim.model.linearize import equilibrium_rates
from flexsim.output.report import best_glide
from flexsim.spec import load_aircraft

RHO = 1.225
NARROW = {"component.htail_right.control.elevator_right.max_deg": 2.0,
          "component.htail_left.control.elevator_left.max_deg": 2.0}


@pytest.fixture(scope="module")
def runs():
    """One run context (flexsim.context.RunContext) for the module's models and its scenario runs
    (``flexsim.cli.main``'s ``context``): the runs on the trainer and the sailplane take the quasi-steady models
    the fixtures below built (the same build_model, one per aircraft); a run's results do not depend on what its
    context built before (tests/test_runner.py)."""
    from flexsim.context import RunContext

    return RunContext()


@pytest.fixture(scope="module")
def sailplane(root, runs):
    return runs.model(load_aircraft(root / "tests" / "data" / "sailplane.toml"))  # quasi-steady strips


@pytest.fixture(scope="module")
def trainer(root, runs):
    return runs.model(load_aircraft(root / "tests" / "data" / "trainer.toml"))  # quasi-steady strips


@pytest.fixture(scope="module")
def glides(sailplane):
    return {V: trim(sailplane, FlightCondition("glide", V, RHO)) for V in (24.0, 30.0, 40.0)}


def test_glide_lift_to_drag_is_the_cotangent_of_the_glide_angle(sailplane, glides):
    for V, g in glides.items():
        assert g.converged and g.residual < 1e-8, g.status
        u = g.unknowns
        gamma = np.radians(u["gamma_deg"])
        assert gamma < 0  # descending
        # L/D from the aerodynamic force (wind axes) against the flight path from the attitude
        assert u["lift_to_drag"] == pytest.approx(1.0 / np.tan(-gamma), rel=1e-6)
        # wings level without sideslip: gamma = theta - alpha (Euler angles, not the rotation matrix)
        assert u["gamma_deg"] == pytest.approx(u["theta_deg"] - u["alpha_deg"], abs=1e-9)
        assert u["sink_rate_m_s"] == pytest.approx(V * np.sin(-gamma), rel=1e-9)
        assert u["thrust_N"] == 0.0
    # the aerodynamic force of the L/D (the residual with and without air) is the model's own aerodynamic load
    g = glides[30.0]
    xd = equilibrium_rates(sailplane, g.x)
    f_aero = np.array(sailplane.functions.loads()(xd, g.x, g.u, g.w, g.p)).ravel()[0:3]
    V = g.x[sailplane.layout.groups["V"]]
    xw = V / np.linalg.norm(V)
    zw = np.cross(xw, [0.0, 1.0, 0.0])
    assert g.unknowns["lift_to_drag"] == pytest.approx((f_aero @ zw) / (f_aero @ xw), rel=1e-9)


def test_best_glide_line_is_the_best_of_the_sweep(glides):
    records = [{"label": "glide", "aero": "QS", "kind": "flexible", "maneuver": "glide", "converged": True,
                "speed_m_s": V, **g.unknowns} for V, g in glides.items()]
    best = max(glides, key=lambda V: glides[V].unknowns["lift_to_drag"])
    line = best_glide(records)[0]
    assert f"best L/D {glides[best].unknowns['lift_to_drag']:.4g} at {best:.4g} m/s" in line
    assert glides[24.0].unknowns["lift_to_drag"] > glides[40.0].unknowns["lift_to_drag"]  # beyond best L/D


def test_level_trim_without_thrust_names_the_missing_freedom(sailplane, glides):
    tr = trim(sailplane, FlightCondition("level", 30.0, RHO))
    assert not tr.converged
    assert "Solve_Succeeded" not in tr.status or "unbalanced" in tr.status  # never "succeeded" alone
    c = tr.cause
    assert c.kind == "missing_freedom" and "no thrust and a fixed flight-path angle" in c.freedom
    assert 'maneuver = "glide"' in c.way_out
    assert f"gamma_deg = {glides[30.0].unknowns['gamma_deg']:.4g}" in c.text()


def test_trim_beyond_the_elevator_limit_names_it_and_what_it_needs(root, trainer):
    narrow = build_model(load_aircraft(root / "tests" / "data" / "trainer.toml", NARROW), "qs")
    cond = FlightCondition("level", 35.0, RHO)
    tr = trim(narrow, cond)
    free = trim(trainer, cond)  # the same aircraft with its 25 deg elevators: the limit does not bind
    assert not tr.converged and free.converged
    assert tr.cause.kind == "limit" and [n.name for n in tr.cause.limits] == ["elevator"]
    need = tr.cause.limits[0]
    assert need.unit == "deg" and need.limit == pytest.approx(2.0, rel=1e-12)
    assert need.needed == pytest.approx(free.unknowns["elevator_deg"], rel=1e-6, abs=1e-6)
    assert abs(need.needed) > 2.0 and "max_deg" in tr.cause.way_out
    assert f"elevator needs {need.needed:.4g} deg, limit ±2 deg" in tr.cause.text()


def test_trim_beyond_the_thrust_limit_names_the_engines_and_the_thrust(trainer):
    cond = FlightCondition("level", 140.0, RHO)
    tr = trim(trainer, cond)
    beyond = trim(trainer, cond, thrust_limits=False)
    assert not tr.converged and beyond.converged
    need = tr.cause.limits[0]
    assert tr.cause.kind == "limit" and need.name == "thrust" and need.unit == "N" and need.engines == ("prop",)
    assert need.limit == 4000.0 and need.needed == pytest.approx(beyond.unknowns["thrust_N"], rel=1e-6)
    assert "thrust_limits = false" in tr.cause.way_out


def test_trim_without_a_pitch_control_names_the_unbalanced_equation(root, tmp_path):
    """The trainer without its elevators: nothing balances the pitching moment (no limit is involved)."""
    text = (root / "tests" / "data" / "trainer.toml").read_text()
    elevator = r'  \[\[component.control\]\]\n  name = "elevator_(right|left)"\n(  .*\n)*?  cm_delta = -0.3\n'
    text = re.sub(elevator, "", text)
    assert "elevator" not in text
    (tmp_path / "no_elevator.toml").write_text(text)
    tr = trim(build_model(load_aircraft(tmp_path / "no_elevator.toml"), "qs"), FlightCondition("level", 60.0, RHO))
    assert not tr.converged and tr.cause.kind == "unbalanced"
    assert tr.cause.equation == "pitching moment equation" and tr.cause.residual == pytest.approx(tr.residual)
    assert "unbalanced" in tr.status


def test_cantilever_flutter_on_a_thrust_limited_trim_says_so_and_the_way_out(tmp_path, root, runs, trainer):
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    step = '''[[step]]
kind = "flutter"
label = "{label}"
case = "CW:wing_right"
aero = ["QS"]
speeds = {{min = 120.0, max = 150.0, n = 4}}
{extra}'''
    (tmp_path / "s.toml").write_text('title = "cw"\naircraft = "trainer.toml"\n' + step.format(label="free", extra="")
                                     + step.format(label="clamped", extra='trim = "clamped"\n')
                                     + '[[step]]\nkind = "trim"\nlabel = "trim"\naero = ["QS"]\nat_speeds = [140.0]\n')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet", "--no-figures"],
                context=runs) == 3
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    failures = [f for f in res["failures"] if f.startswith("free")]
    assert len(failures) == 1 and "sweep stopped at 140 m/s" in failures[0]
    assert failures and all("thrust needs" in f and "limit 4000 N" in f and 'trim = "clamped"' in f for f in failures)
    assert not [f for f in res["failures"] if f.startswith("clamped")]
    eq = {e["label"]: e["equilibrium"] for e in res["flutter"]}
    assert eq == {"free": "flexible", "clamped": "clamped"}
    failed = [t for t in res["trim"] if not t["converged"]]
    assert failed and failed[0]["cause"]["kind"] == "limit" and failed[0]["cause"]["limits"][0]["name"] == "thrust"


def test_glide_step_records_the_flight_path_and_the_report_the_best_lift_to_drag(tmp_path, root, capsys, runs,
                                                                                  sailplane):
    (tmp_path / "sailplane.toml").write_text((root / "tests" / "data" / "sailplane.toml").read_text())
    step = '[[step]]\nkind = "trim"\nlabel = "glide"\naero = ["QS"]\nmaneuver = "glide"\nat_speeds = [24.0, 30.0]\n'
    (tmp_path / "bad.toml").write_text('title = "g"\naircraft = "sailplane.toml"\n' + step + "gamma_deg = -2.0\n")
    assert main(["check", str(tmp_path / "bad.toml")]) == 2
    assert "a glide solves for its flight-path angle" in capsys.readouterr().err
    (tmp_path / "s.toml").write_text('title = "g"\naircraft = "sailplane.toml"\n' + step)
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet", "--no-figures"],
                context=runs) == 0
    trims = json.loads((tmp_path / "out" / "results.json").read_text())["trim"]
    assert [t["maneuver"] for t in trims] == ["glide", "glide"] and all(t["converged"] for t in trims)
    for t in trims:
        assert t["lift_to_drag"] == pytest.approx(1.0 / np.tan(-np.radians(t["gamma_deg"])), rel=1e-6)
        assert "cause" not in t
    best = max(trims, key=lambda t: t["lift_to_drag"])
    report = (tmp_path / "out" / "report.md").read_text()
    assert f"best L/D {best['lift_to_drag']:.4g} at {best['speed_m_s']:.4g} m/s" in report


def test_clamped_newton_out_of_iterations_names_the_unbalanced_equation():
    """A clamped equilibrium (a typical section at 150 m/s, alpha 3 deg, no gravity) stopped before its first
    Newton step: the cause is 'unbalanced', the plunge (flap) equation, whose residual at the undeformed section
    is the lift's component along the section normal, q c 2 pi alpha cos(alpha) (the strip's lift is normal to the
    wind), over the convergence test's scale 1 + rho U^2. With enough iterations the same equilibrium
    converges."""
    from flexsim.equilibrium.clamped import clamped_equilibrium
    from flexsim.equilibrium.conditions import Condition
    from flexsim.spec.sections import typical_section

    model = build_model(typical_section(-0.2, -0.1, 20.0, 0.24, 0.4, 1.0, 100.0, RHO), "qs")
    U, alpha = 150.0, np.radians(3.0)
    cond = Condition(U, RHO, g=0.0, alpha=alpha)
    eq = clamped_equilibrium(model, cond, max_iter=0)
    normal_force = 0.5 * RHO * U ** 2 * 2.0 * 2 * np.pi * alpha * np.cos(alpha)  # chord 2 m, unit span
    assert not eq.converged and eq.cause.kind == "unbalanced"
    assert eq.cause.equation == "elastic equation of section (flap1)"
    assert eq.residual == pytest.approx(normal_force, rel=1e-9)
    assert eq.cause.residual == pytest.approx(normal_force / (1 + RHO * U ** 2), rel=1e-9)
    assert "no convergence in 0 Newton iterations" in eq.status
    assert clamped_equilibrium(model, cond).converged and clamped_equilibrium(model, cond).cause is None
