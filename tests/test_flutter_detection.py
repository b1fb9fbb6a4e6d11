"""Flutter detection that a neutral mode cannot fool: a uniform high-aspect-ratio cantilever wing at zero
incidence with chordwise bending shapes and no structural damping (tests/data/hale_wing.toml: the wing of
Patil, Hodges & Cesnik, J. Aircraft 38(1), 2001, at 20 km). Its in-plane bending has no aerodynamic damping at
all (real part zero up to round-off): no method may call it flutter, and the bending-torsion flutter must be
found by p (Jones and Peters), p-k and V-g alike. Patil et al. find 32.21 m/s and 22.61 rad/s for the
undeformed wing (their Table 2, linear analysis; the same strip theory with Peters inflow)."""

import numpy as np
import pytest

from flexsim.errors import AnalysisError
from flexsim.equilibrium import Condition, clamped_equilibrium
from flexsim.model.build import build_model
from flexsim.model.linearize import linear_family, linearize
from flexsim.spec import load_aircraft
from flexsim.stability.flutter import p_method, pk_method, vg_method

RHO = 0.0889
SPEEDS = np.linspace(2.0, 50.0, 49)


@pytest.fixture(scope="module")
def hale(root):
    spec = load_aircraft(root / "tests" / "data" / "hale_wing.toml")
    out = {}
    qs = build_model(spec, "qs")

    def tunnel(m):
        return lambda V: clamped_equilibrium(m, Condition(V, RHO, g=0.0))

    out["pk"] = pk_method(linear_family(qs, tunnel(qs), "CW:wing", circulatory=True), SPEEDS)
    for aero in ("jones", "peters"):
        m = build_model(spec, aero)
        out[aero] = p_method(linear_family(m, tunnel(m), "CW:wing"), SPEEDS)
    lin = linear_family(qs, tunnel(qs), "CW:wing", circulatory=True)(25.0)
    vacuum = linearize(qs, lin.point.in_vacuum(), "CW:wing", circulatory=True)
    out["vg"] = vg_method(lin, vacuum, np.geomspace(0.01, 3.0, 300))
    return out


@pytest.mark.parametrize("method", ["pk", "vg", "jones", "peters"])
def test_no_spurious_flutter_of_the_undamped_in_plane_mode(hale, method):
    f = hale[method].flutter
    assert f is not None
    assert f.mode.motion == "torsion" and f.mode.kind == "elastic", f.mode
    assert not any("chord" in n for n in hale[method].notes), hale[method].notes


@pytest.mark.parametrize("method", ["pk", "vg", "jones", "peters"])
def test_bending_torsion_flutter_agrees_across_methods_and_with_patil(hale, method):
    """Patil, Hodges & Cesnik 2001: 32.21 m/s, 22.61 rad/s; p-k and V-g (Theodorsen strips) give 32.51 m/s
    (+0.9 %), Jones 32.65, Peters 32.12 m/s."""
    f = hale[method].flutter
    assert f.speed == pytest.approx(hale["pk"].flutter.speed, rel=0.015)
    assert f.speed == pytest.approx(32.21, rel=0.015)
    assert f.frequency == pytest.approx(22.61, rel=0.03)


def test_divergence_is_the_same_static_limit_for_every_method(hale):
    speeds = [hale[m].divergence.speed for m in ("pk", "vg", "jones", "peters")]
    assert np.ptp(speeds) < 1e-5 * np.mean(speeds)
    # uniform cantilever strip wing: V_D^2 = (pi / 2L)^2 GJ / (1/2 rho c cla e), e = (0.5 - 0.25) c
    vd = np.sqrt((np.pi / (2 * 16.0)) ** 2 * 1.0e4 / (0.5 * RHO * 1.0 * 2 * np.pi * 0.25))
    assert np.mean(speeds) == pytest.approx(vd, rel=5e-3)


@pytest.fixture(scope="module")
def swept(root):
    """The untuned swept, tapered wing at sea level: p-k and V-g on the same quasi-steady model."""
    spec = load_aircraft(root / "tests" / "data" / "swept_tapered_wing.toml")
    qs = build_model(spec, "qs")
    fam = linear_family(qs, lambda V: clamped_equilibrium(qs, Condition(V, 1.225, g=0.0)), "CW:wing",
                        circulatory=True)
    speeds = np.linspace(10.0, 300.0, 59)
    lin = fam(155.0)
    vacuum = linearize(qs, lin.point.in_vacuum(), "CW:wing", circulatory=True)
    k = np.geomspace(0.02, 3.0, 300)
    def no_trim_above_200(V):  # as an aircraft whose trim fails beyond some speed
        if V > 200.0:
            raise AnalysisError(f"no equilibrium at V = {V:.6g} m/s")
        return fam(V)

    return {"pk": pk_method(fam, speeds), "vg": vg_method(lin, vacuum, k, speed_range=(10.0, 300.0)),
            "vg_all": vg_method(lin, vacuum, k), "pk_stopped": pk_method(no_trim_above_200, speeds)}


def test_vg_on_an_untuned_swept_wing_is_the_pk_answer(swept):
    """V-g and p-k solve the same flutter determinant at g = 0: the same speed and frequency. (V-g once
    reported a 'crossing' of a branch with no real frequency, Re Lambda < 0, as flutter at NaN m/s.)"""
    pk, vg = swept["pk"].flutter, swept["vg"].flutter
    assert pk is not None and vg is not None
    assert vg.speed == pytest.approx(pk.speed, rel=1e-4) and vg.frequency == pytest.approx(pk.frequency, rel=1e-4)
    assert np.isfinite(swept["vg_all"].flutter.speed)  # the lowest crossing is a real one without a range too


def test_vg_reports_no_crossing_outside_the_speeds_asked_for(swept):
    vg = swept["vg"]
    assert 10.0 <= vg.flutter.speed <= 300.0
    assert any("outside 10-300 m/s, not reported" in n for n in vg.notes)


def test_pk_sweep_ends_where_the_equilibria_do(swept):
    """p-k over speeds some of which have no equilibrium: the sweep stops there, as the p method's, and what
    lies below is still found (it once failed as a whole)."""
    full, part = swept["pk"], swept["pk_stopped"]
    assert part.stopped.startswith("sweep stopped at 20") and "no equilibrium" in part.stopped
    assert part.flutter.speed == pytest.approx(full.flutter.speed, rel=1e-9)
    assert max(part.speeds) <= 200.0
