"""The business jet of aircraft/business_jet.toml: the quasi-rigid aircraft over M 0.5-0.85 (Tuzcu 2008 Fig. 3)."""

import numpy as np
import pytest

from flexsim import atmosphere
from flexsim.equilibrium import FlightCondition, TrimSolver
from flexsim.model.linearize import linearize
from flexsim.stability.eigen import eigen
from flexsim.stability.modes import classify
from flexsim.structure.assembly import clamped_frequencies


@pytest.fixture(scope="module")
def jet(business_jet_qs):
    spec, model = business_jet_qs  # quasi-steady strips (conftest.py: shared with test_shapes)
    return spec, model, TrimSolver(model, "flexible", thrust_limits=False)


def test_elastic_dof_and_wing_frequency(jet):
    spec, model, _ = jet
    assert model.structure.n_q == 32  # as Tuzcu: two shapes per displacement component
    f1 = clamped_frequencies(model.component_structure("wing_right"))[0] / (2 * np.pi)
    assert 3.0 <= f1 <= 6.0


@pytest.mark.parametrize("mach", [0.5, 0.7, 0.85])
def test_quasi_rigid_modes_over_mach(jet, mach):
    spec, model, solver = jet
    a = float(atmosphere.speed_of_sound(0.0))
    tr = solver.solve(FlightCondition("level", mach * a, 1.225, spec.compressibility.factor(mach)))
    assert tr.converged and tr.residual < 1e-8
    e = eigen(linearize(model, tr, "QR", outputs=False, winds=False))  # the roots only
    names = [m.name for m in classify(e)]
    assert e.values.shape == (12,)
    assert sum(abs(z) < 1e-9 for z in e.values) == 4  # position x, y, z and heading
    assert {"position x", "position y", "altitude", "heading"} <= set(names)
    for mode, count in (("phugoid", 2), ("Dutch roll", 2), ("roll subsidence", 1), ("spiral", 1)):
        assert names.count(mode) == count
    # the short period: a pair, or (at M 0.85, heavily damped by the tail's downwash lag and apparent mass,
    # with every lift slope x 1.9 for compressibility) two real longitudinal roots
    assert names.count("short period") == 2 or sum(n.startswith("longitudinal aperiodic") for n in names) == 2
    moving = [z for z in e.values if abs(z) > 1e-9]
    assert max(z.real for z in moving) < 0  # stable (Tuzcu's jet has a slowly divergent spiral instead)


def test_trim_near_tuzcu_flutter_point(jet):
    """Tuzcu 2008 Table 1 at sea level near 220 m/s: alpha 0.47-0.64 deg, thrust 9.3-11.7 kN."""
    spec, model, solver = jet
    tr = solver.solve(FlightCondition("level", 220.0, 1.225, spec.compressibility.factor(220.0 / 340.294)))
    assert tr.converged
    assert 0.3 < tr.unknowns["alpha_deg"] < 1.0 and 8e3 < tr.unknowns["thrust_N"] < 16e3


def test_static_margin_inside_the_envelope(jet):
    """The c.g. (set to the Citation II's published range, 18-30 % MAC) and the neutral point (predicted: the
    strips, the DATCOM downwash and the fuselage's slender-body loads): statically stable at the Citation's
    V_MO (135 m/s at sea level), with the elastic deflection settling less stable than quasi-rigid."""
    from flexsim.model.linearize import full_linear_model
    from flexsim.stability.static_margin import static_margin

    spec, model, solver = jet
    tr = solver.solve(FlightCondition("level", 135.0, 1.225, spec.compressibility.factor(135.0 / 340.294)))
    lin = full_linear_model(model, tr, outputs=False)
    rigid, elastic = static_margin(lin), static_margin(lin, elastic=True)
    cg_percent, _ = rigid.percent_mac_aft_of(0.37 * 2.124)  # MAC leading edge: the elastic axis at 37 % chord
    assert 18.0 <= cg_percent <= 30.0
    assert rigid.margin > 0 and 0 < elastic.margin < rigid.margin
