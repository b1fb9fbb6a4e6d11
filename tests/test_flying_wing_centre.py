"""Mardanpour's flying wing (aircraft/flying_wing.toml): a method check of the centre section, infinite stiffness
against the rigid surfaces (in its own module, an xdist group of its own, so that the second CI stage's other process
can run it while one runs the paper's scenario, tests/test_flying_wing.py)."""

import pytest
from test_flying_wing import CG_APEX

pytestmark = pytest.mark.reference  # a second CI stage check: two flying-wing models built and swept


def test_rigid_centre_section_is_the_limit_of_a_stiff_one(root, tmp_path):
    """Infinite stiffness gives the rigid aircraft: the centre section as rigid lifting surfaces (no elastic
    coordinates, the shipped file) and as short beams of EI = GJ = 1e6 N m^2 (clamped frequencies 614 and
    2690 Hz) flutter at the same speed and frequency. With quasi-steady strips the stiff beams get a spurious
    root at about 14,000 rad/s (k ~ 270), unstable from the lowest speed; the rigid surfaces have none, and QS
    flutter (51.1 m/s, 21.2 rad/s) is the same for both. A method check, run on case a in the apex reading (a
    clean body-freedom crossing near 42 m/s with US) over four speeds that bracket both crossings (the crossings
    are refined; the name a mode gets from its track depends on where the grid starts, so the test compares the
    eigenvector's name at the crossing, mode_at_flutter). About a minute of CPU (57 s): four flying-wing models
    (two centre sections, each with US and QS strips), each built with its derivatives and first trimmed by IPOPT;
    the four speeds are the fewest that bracket both crossings."""
    text = (f'title = "centre section"\naircraft = "{(root / "aircraft" / "flying_wing.toml").as_posix()}"\n')
    for label, extra in (("rigid centre", {}),
                         ("stiff centre", {f"component.centre_{s}.{k}": 1 for s in ("right", "left")
                                           for k in ("n_flap", "n_torsion")})):
        ov = {"rigid.cg.x": CG_APEX, **extra}
        text += (f'\n[[step]]\nkind = "flutter"\nlabel = "{label}"\ncase = "UA:sym"\naero = ["US", "QS"]\n'
                 'methods = ["p"]\ndensity = 1.225\nthrust_limits = false\nspeeds = {min = 35.0, max = 60.0, n = 4}\n'
                 'overrides = {' + ", ".join(f'"{k}" = {v}' for k, v in ov.items()) + '}\n')
    (tmp_path / "s.toml").write_text(text)
    from flexsim.scenario import run_scenario

    res = run_scenario(tmp_path / "s.toml", tmp_path / "out", workers=1)
    e = {(f["step"], f["aero"]): f for f in res["flutter"]}
    rigid, beams = e[("rigid centre", "US")], e[("stiff centre", "US")]
    assert rigid["speed_m_s"] == pytest.approx(beams["speed_m_s"], rel=1e-4)
    assert rigid["frequency_rad_s"] == pytest.approx(beams["frequency_rad_s"], rel=1e-4)
    assert "unstable already" in e[("stiff centre", "QS")]["note"]  # the spurious stiff-beam root
    qs = e[("rigid centre", "QS")]
    assert "unstable already" not in (qs["note"] or ""), qs["note"]
    assert qs["speed_m_s"] == pytest.approx(e[("stiff centre", "QS")]["speed_m_s"], rel=1e-4)
    assert qs["frequency_rad_s"] == pytest.approx(e[("stiff centre", "QS")]["frequency_rad_s"], rel=1e-4)
    assert qs["mode_at_flutter"] == e[("stiff centre", "QS")]["mode_at_flutter"]
