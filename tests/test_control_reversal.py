"""Control reversal of a clamped uniform wing with a full-span flap: strips and the vortex lattice against the
closed-form strip-theory solution (why the business jet's lattice trims need much more elevator near 283 m/s
than its strips: README "Strips beside the vortex lattice", elevator near reversal).

The reference (Bisplinghoff, Ashley & Halfman, Aeroelasticity, 1955, sec. 8-4; Hodges & Pierce, Introduction to
Structural Dynamics and Aeroelasticity, 2nd ed., sec. 5.3, the uniform wing's aileron reversal): a uniform
cantilever of length L, chord c, torsional stiffness GJ, elastic axis e c behind the aerodynamic centre, held at
zero angle of attack, under strip theory with lift slope a, flap lift c_l_delta and flap moment about the quarter
chord c_m_delta:

    GJ theta'' + q c^2 (e a theta + (e c_l_delta + c_m_delta) delta) = 0,  theta(0) = theta'(L) = 0,

whose lift vanishes (reversal) where tan(lambda L) / (lambda L) = c_m_delta / (e c_l_delta + c_m_delta),
lambda^2 = q c^2 e a / GJ. With thin-airfoil coefficients (a = 2 pi, c_l_delta = 2 pi tau, and c_m_delta of
the flap chord fraction E whose effectiveness is tau: -sin(theta_h) (1 - cos(theta_h)) / 2, cos(theta_h) = 2E - 1,
Glauert 1927) it is the lattice's 2-D limit: lifting-line theory reduces the lift of a finite wing by its induced
angle but leaves the moment about the quarter chord unchanged, so the lattice's reversal tends to it as the
aspect ratio grows. The lattice enters this check through every candidate for a wrong hinge moment: the flap
panels' normals turned about the hinge, their load points' arm about the elastic axis, and the normals turned
by the section's twist (the feedback that makes reversal), for modal and exact beams.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

import flexsim
from flexsim.aero.panels.lattice import flap_chord_fraction
from flexsim.equilibrium.clamped import clamped_equilibrium
from flexsim.equilibrium.conditions import Condition

TAU = 0.5  # the business jet's elevator effectiveness
E_FLAP = flap_chord_fraction(TAU)  # 0.163: the lattice's flap for it
THETA_H = np.arccos(2.0 * E_FLAP - 1.0)
CM_DELTA = -0.5 * np.sin(THETA_H) * (1.0 - np.cos(THETA_H))  # -0.6185 per rad (thin airfoil, about c/4)
EA, AC, CHORD, GJ = 0.38, 0.25, 1.0, 2.0e5  # the jet tailplane's elastic axis and aerodynamic centre
SPEED = 100.0  # m/s (incompressible: the file has no [compressibility])


def wing_file(directory, L: float, nx: int, ny: int) -> str:
    """A uniform clamped wing of semispan L with a full-span flap (tau 0.5, thin-airfoil cm_delta)."""
    stations = "".join(f"""  [[component.station]]
  s = {s}
  EI_flap = 1.0e8
  GJ = {GJ}
  m = 20.0
  I_theta = 2.0
  chord = {CHORD}
  ea = {EA}
  ac = {AC}
  cla = {2.0 * np.pi}
""" for s in (0.0, L))
    text = f"""name = "uniform wing, full-span flap"
description = "control reversal check"
[reference]
area = {L * CHORD}
span = {L}
chord = {CHORD}
[[component]]
name = "wing"
kind = "wing"
side = "right"
root = [0.0, 0.0, 0.0]
n_flap = 2
n_torsion = 4
n_strips = {max(8, int(2 * L))}
panels = {{nx = {nx}, ny = {ny}}}
{stations}  [[component.control]]
  name = "flap"
  input = "elevator"
  s_start = 0.0
  s_end = {L}
  effectiveness = {TAU}
  cm_delta = {CM_DELTA}
  max_deg = 20.0
"""
    path = directory / f"uniform_{L:g}_{nx}x{ny}.toml"
    path.write_text(text)
    return str(path)


def analytic_reversal(L: float, fc: float = 1.0) -> float:
    """The uniform wing's reversal dynamic pressure (module docstring); ``fc`` scales every coefficient (2-D
    Prandtl-Glauert: the pressures of linearized subsonic flow scale together by 1 / sqrt(1 - M^2))."""
    e, a, cld, cmd = EA - AC, 2.0 * np.pi * fc, 2.0 * np.pi * TAU * fc, CM_DELTA * fc
    ratio = cmd / (e * cld + cmd)
    x = brentq(lambda x: np.tan(x) / x - ratio, 1e-6, np.pi / 2 - 1e-9)
    return x * x * GJ / (L * L * CHORD * CHORD * e * a)


_FLAP_ROWS: dict = {}  # id(model) -> (model, its flap_rows function): built once per model


def flap_rows(model):
    """(xdot, x, u, w, p) -> (J_qd,q, Bu_qd,flap, dshear/dq, dshear/dflap): the blocks of the model's exact
    jacobians (J = -dr/dx, Bu = -dr/du, the outputs' dy/dx, dy/du) that lift_per_flap reads, differentiated as
    rows of the residual and of the root shear alone, not as the whole E, J, Bu of lin_states and every output's
    jacobian in xdot, x, u, w (output_jacobians), which it does not read and which took most of this module's
    time (the lattice models' whole jacobians)."""
    if id(model) not in _FLAP_ROWS:
        s, lay = model.symbols, model.layout
        iq, iqd = list(lay.groups["q"]), list(lay.groups["qd"])
        q, flap = s.x[iq], s.u[0]
        r = s.residual[iqd]
        shear = model.functions.outputs()(*s.inputs)[model.output_names.index("wing.root_shear")]
        f = ca.Function("flap_rows", s.inputs, [-ca.jacobian(r, q), -ca.jacobian(r, flap), ca.jacobian(shear, q),
                                                ca.jacobian(shear, flap)])
        _FLAP_ROWS[id(model)] = (model, f)
    return _FLAP_ROWS[id(model)][1]


def lift_per_flap(model, q: float, fc: float = 1.0) -> float:
    """d(root shear)/d(delta) of the flexible clamped wing at dynamic pressure q (N/rad): the static aeroelastic
    increment solved with the model's exact jacobian about the undeformed equilibrium at zero incidence (its
    blocks: flap_rows)."""
    eq = clamped_equilibrium(model, Condition(SPEED, q / (0.5 * SPEED**2), fc=fc, g=0.0))
    xd = np.zeros_like(eq.x)
    J, Bu, dyq, dyu = (np.asarray(a) for a in flap_rows(model)(xd, eq.x, eq.u, eq.w, eq.p))
    dq = -np.linalg.solve(J, Bu[:, 0])
    return float(dyq[0] @ dq + dyu[0, 0])


def reversal(model, q_guess: float, fc: float = 1.0) -> float:
    """The dynamic pressure where the flexible wing's lift per flap deflection vanishes (Brent, bracketed below
    the divergence, which is 1.42 times the closed-form reversal for these wings)."""
    return brentq(lambda q: lift_per_flap(model, q, fc), 0.6 * q_guess, 1.3 * q_guess, xtol=1e-7 * q_guess)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("reversal")
    return {key: wing_file(d, *key) for key in ((4.0, 6, 8), (8.0, 6, 16))}


@pytest.fixture(scope="module")
def strips_4(files):
    """The L/c = 4 wing (modal beam) with strips: the model of two tests (read, not changed)."""
    return flexsim.build_model(flexsim.load_aircraft(files[(4.0, 6, 8)]), aero="QS")


def test_strip_reversal_is_the_closed_form(strips_4):
    """Strips with the thin-airfoil coefficients give the closed-form reversal (measured 3e-5: the 4 torsion
    shapes' truncation)."""
    model = strips_4
    qa = analytic_reversal(4.0)
    assert reversal(model, qa) == pytest.approx(qa, rel=1e-3)


@pytest.fixture(scope="module")
def lattice_errors(files):
    """The lattice's reversal over the closed form, less 1, at L/c = 4 and 8 (modal beams)."""
    err = {}
    for L, nx, ny in ((4.0, 6, 8), (8.0, 6, 16)):
        model = flexsim.build_model(flexsim.load_aircraft(files[(L, nx, ny)]), aero="QS", theory="vlm")
        qa = analytic_reversal(L)
        err[L] = reversal(model, qa) / qa - 1.0
    return err


def test_lattice_reversal_tends_to_the_closed_form(lattice_errors):
    """The lattice's reversal approaches the 2-D closed form as the aspect ratio grows (measured +8.0 % at
    L/c = 4, +3.4 % at 8 with 6 chordwise panels; with 12: +13.2 % (12 x 16), +6.1 %, and +2.6 % at L/c = 16):
    its flap moment, the load points' arm about the elastic axis and the twist's turning of the normals are
    those of thin-airfoil theory, the finite span's loss of lift the only difference."""
    err = [lattice_errors[4.0], lattice_errors[8.0]]
    assert 0.0 < err[1] < 0.6 * err[0] < 0.06, err


def test_exact_beam_turns_the_flap_normals_as_the_modal_beam(files, tmp_path, lattice_errors):
    """The same wing as an exact beam (16 elements): the normals turned by the sections' exact rotations give the
    modal beam's reversal (measured: lattice +3.52 % against the modal +3.35 %, strips +0.055 % from the closed
    form)."""
    text = open(files[(8.0, 6, 16)]).read()
    text = text.replace("n_flap = 2\n", 'beam = "exact"\nn_elements = 16\nn_flap = 2\n')
    text = text.replace("EI_flap = 1.0e8", "EI_flap = 1.0e8\n  EI_chord = 1.0e9")
    path = tmp_path / "exact.toml"
    path.write_text(text)
    spec = flexsim.load_aircraft(str(path))
    qa = analytic_reversal(8.0)
    strips = reversal(flexsim.build_model(spec, aero="QS"), qa)
    lattice = reversal(flexsim.build_model(spec, aero="QS", theory="vlm"), qa)
    assert strips == pytest.approx(qa, rel=2e-3)
    assert lattice / qa - 1.0 == pytest.approx(lattice_errors[8.0], abs=5e-3)


@pytest.mark.xfail(strict=True, reason="strips' compressibility factor fc multiplies the lift only, not cm0 and "
                   "cm_delta (model/parts/strips.py): at fc = 1.8132 (M 0.83, the jet's 283 m/s "
                   "at sea level) the flap's moment about the elastic axis is nose up (e c_l_delta fc + c_m_delta = "
                   "+0.12 per rad), so at the Prandtl-Glauert reversal q_R(0) / fc = 14.7 kPa the flexible wing has "
                   "1.32 times its rigid lift per flap and no reversal below its divergence near 21 kPa")
def test_strip_reversal_scales_with_prandtl_glauert(strips_4):
    """2-D Prandtl-Glauert similarity: every pressure coefficient scales by fc = 1 / sqrt(1 - M^2), so the
    reversal dynamic pressure is q_R(M = 0) / fc."""
    model = strips_4
    fc = 1.8132
    qa = analytic_reversal(4.0, fc)
    assert qa == pytest.approx(analytic_reversal(4.0) / fc, rel=1e-12)
    rigid = 2.0 * np.pi * TAU * fc * qa * CHORD * 4.0  # the rigid wing's lift per flap at qa (N/rad)
    assert abs(lift_per_flap(model, qa, fc)) < 1e-3 * rigid
