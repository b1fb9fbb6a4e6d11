"""Tuzcu 2008 (Aerosp. Sci. Technol. 12, 376-384), the cantilever wing (CW) and restrained aircraft (RA) flutter
speeds: which of the two compressibility candidates moves flexsim's CW and RA speeds (QS: +45 % and +11 % at sea
level) towards the paper's, and what Tuzcu's own flutter speeds against Mach number tell (README, "Reference
studies", the Tuzcu effect table).

The scenario's modelling (scenarios/tuzcu_business_jet.toml, the paper's secs. 2-5): zero-order rigid trim,
circulatory-only strips (no apparent mass), 0.5 % damping proportional to each component's stiffness at its
lowest frequency, the compressibility factor fc(M) of the aircraft file (Prandtl-Glauert at Tuzcu's Mach numbers,
linear between them; his Fig. 2 is not given numerically) and the correction-curve procedure (potential flutter
curve at fixed fc against the correction curve fc(V / a(h))). Candidates:

1. fc multiplies the strips' lift only, not their cm0 and cm_delta (flexsim/model/parts/strips.py). Prandtl-Glauert
   scales every steady section coefficient alike, so here every strip's cm0 and every control's cm_delta is
   multiplied by fc as well: on each potential flutter curve fc is held fixed, so one aircraft per fc of the grid
   carries cm0 x fc and cm_delta x fc (the trim and the linear model both see them). The potential curves are
   found on the grid FC_GRID and their product V fc interpolated (cubic) between grid points, the same way for
   both rows; the shipped row's intersections differ from the scenario's exact ones (Brent on the exact curve) by
   the interpolation error printed.
2. Prandtl-Glauert times Theodorsen's C(k) is not Possio's compressible unsteady lift. At k -> 0 both are the
   steady 2 pi / beta, so this candidate cannot touch the QS results at all; the table gives, at the flutter
   points' Mach number and reduced frequency, the lift per radian of pitch about the elastic axis (37 % chord) of
   the paper's strip, fc 2 pi C(k) (1 + 2 i k (0.75 - 0.37)) (circulatory only; with Theodorsen's apparent mass
   beside it), against flexsim's doublet lattice on the mid-span strip of an aspect ratio 100 wing (within
   1.2-3.7 % of Possio's values at M 0.5 and 0.8: tests/test_compressible_unsteady.py; the lattice's is the whole
   lift, circulatory and not).

Then the test the paper allows, its own flutter speed against Mach: his four CW QS speeds (M 0.51 at
sea level to 0.68 at 4572 m) with flexsim's CW whose torsion damping is set so that the sea-level speed is his
174.38 m/s (the wing's damping ratio 0.00241 for 0.005: CALIBRATED, one number; Tuzcu publishes zeta = 0.5 % but
not his wing's omega_t / omega_1, which sets the torsion's share): PG on the lift (the paper's fc), and for
contrast fc = 1 (no compressibility). The RA row sets both wings' damping so that RA QS at sea level is his
228.98 m/s. Tuzcu's own rows are also reduced to rho V fc_PG(M), which a single-mode torsion flutter of constant
structural damping holds constant (its QS aerodynamic damping grows as rho V fc).

    nice -n 5 python examples/tuzcu_compressibility_causes.py [mach] [2] [1]   # the parts (all by default): 31 s, 5 s, 95 s of CPU
"""

from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from flexsim import atmosphere
from flexsim.aero.lift_deficiency import theodorsen
from flexsim.aero.panels.strip_lift import mid_span_lift
from flexsim.equilibrium import Condition, FlightCondition, TrimSolver, clamped_equilibrium
from flexsim.model.build import build_model
from flexsim.model.linearize import linear_family
from flexsim.spec import load_aircraft
from flexsim.spec.load import read_toml
from flexsim.stability.correction import correction_curve, intersect
from flexsim.stability.flutter import p_method

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "aircraft" / "tuzcu_business_jet.toml"
ALTITUDES = (0.0, 1524.0, 3048.0, 4572.0)
FC_GRID = np.array([1.4, 1.5, 1.6, 1.7, 1.8, 1.9])
CASES = {"CW": "CW:wing_right", "RA": "RA"}
# Tuzcu 2008 Table 1, flutter speed (m/s) at 0, 1524, 3048, 4572 m (None: no intersection)
TABLE_1 = {("CW", "QS"): (174.38, 190.53, 207.21, 220.21), ("RA", "QS"): (228.98, 237.90, 246.21, 251.99),
           ("UA", "QS"): (235.68, 244.68, 251.15, None), ("CW", "US"): (174.30, 185.03, 196.77, 208.11),
           ("RA", "US"): (210.0, 219.29, 226.47, 233.40), ("UA", "US"): (216.81, 225.42, 232.12, 238.82)}
SCENARIO_QS = {"CW": (253.55, 265.70, 275.43, None), "RA": (253.55, 265.70, 275.43, None)}  # exact intersections
ZETA_CW = 0.00241  # the wing's damping ratio for which flexsim's CW QS speed at sea level is Tuzcu's 174.38 m/s
V_MAX = 330.0  # m/s: the potential points looked for (the scenario's sweeps end at 310 m/s)
EA, B_REF = 0.37, 0.5 * 2.124  # elastic axis (chord fraction, every wing station); reference semichord (MAC / 2)
LIFT_POINTS = (  # (label, M, k = omega b_ref / V): QS is k -> 0; the US points at their flutter frequency
    ("QS (k -> 0), M of Tuzcu's CW", 174.38 / 340.294, 0.0),
    ("QS (k -> 0), M of flexsim's CW", 253.55 / 340.294, 0.0),
    ("Tuzcu CW US, 0 m", 174.30 / 340.294, 248.25 * B_REF / 174.30),
    ("Tuzcu UA US, 0 m", 216.81 / 340.294, 250.48 * B_REF / 216.81),
    ("M 0.75, k 0.2", 0.75, 0.2),
)


def spec_with(cm_factor: float = 1.0, overrides: dict | None = None):
    """The Tuzcu jet with every strip's cm0 and every control's cm_delta times ``cm_factor``."""
    data = read_toml(FILE)
    for comp in data["component"]:
        for st in comp.get("station", []):
            if "cm0" in st:
                st["cm0"] *= cm_factor
        for ctl in comp.get("control", []):
            if "cm_delta" in ctl:
                ctl["cm_delta"] *= cm_factor
    return load_aircraft(FILE, overrides, data=data)


class Jet:
    """One aircraft's QS model (circulatory only), its rigid trim and the flutter of a view at given fc or fc(M)."""

    def __init__(self, spec, aero: str = "qs"):
        self.spec = spec
        self.model = build_model(spec, aero, apparent_mass=False)
        self.trim = TrimSolver(self.model, "rigid", thrust_limits=False)

    def flutter(self, view: str, h: float, fc, speeds, clamped: bool = False):
        """First flutter of ``view`` over ``speeds`` at altitude h; fc a number or None (fc(V / a) of the file)."""
        a, rho = float(atmosphere.speed_of_sound(h)), float(atmosphere.density(h))

        def fc_at(V):
            return self.spec.compressibility.factor(V / a) if fc is None else fc

        if clamped:
            def eq(V):
                return clamped_equilibrium(self.model, Condition(V, rho, fc_at(V), g=0.0))
        else:
            def eq(V):
                return self.trim.solve(FlightCondition("level", V, rho, fc_at(V)))
        return p_method(linear_family(self.model, eq, view), np.asarray(speeds, float)).flutter


def first_flutter(jet: Jet, view: str, h: float, fc, guess: float, clamped: bool = False):
    """Flutter near ``guess`` (a narrow sweep, widened once if it holds none)."""
    for spread in (0.08, 0.3):
        f = jet.flutter(view, h, fc, guess * np.linspace(1 - spread, 1 + spread, 5), clamped)
        if f is not None:
            return f
    return None


def guess_at(fc: float, h: float) -> float:
    """The potential flutter speed of the shipped QS wing torsion, V fc rho nearly constant (253.6 m/s at fc 1.5)."""
    return 253.6 * 1.5 / fc * 1.225 / float(atmosphere.density(h))


def intersection(vpot: np.ndarray, h: float, comp) -> float | None:
    """The potential curve (V fc interpolated cubically over the finite points of FC_GRID) met with the correction
    curve at h (flexsim/stability/correction.py's ``intersect``, with a potential point past the table's end)."""
    ok = np.isfinite(vpot)
    if ok.sum() < 3:
        return None
    spline = CubicSpline(FC_GRID[ok], vpot[ok] * FC_GRID[ok])  # three points: the parabola through them
    lo, hi = FC_GRID[ok][0], FC_GRID[ok][-1]

    def exact(fc):
        return float(spline(fc) / fc) if lo <= fc <= hi else None

    return intersect(FC_GRID, vpot, correction_curve(comp, h), exact, xtol=1e-10).speed


def candidate_1() -> None:
    print("\nCandidate 1: fc on cm0 and cm_delta as well as on the lift (QS, correction-curve intersections)")
    shipped = Jet(spec_with())
    comp = shipped.spec.compressibility
    pots = {("shipped", c, h): [] for c in CASES for h in ALTITUDES}
    pots.update({("cm x fc", c, h): [] for c in CASES for h in ALTITUDES})
    elev = {}
    for fc in FC_GRID:
        scaled = Jet(spec_with(fc))
        for row, jet in (("shipped", shipped), ("cm x fc", scaled)):
            elev[(row, fc)] = jet.trim.solve(FlightCondition("level", 250.0, 1.225, fc)).unknowns["elevator_deg"]
            for c, view in CASES.items():
                for h in ALTITUDES:
                    g = guess_at(fc, h)  # beyond V_MAX the correction curve has ended (M 0.85 at 0 m: 289 m/s)
                    f = first_flutter(jet, view, h, float(fc), g) if g < V_MAX else None
                    pots[(row, c, h)].append(f.speed if f is not None else np.nan)
    print("  elevator at 250 m/s, sea level, fc 1.5: shipped %.3f deg, cm x fc %.3f deg"
          % (elev[("shipped", 1.5)], elev[("cm x fc", 1.5)]))
    print("  %-8s %-3s %10s %10s %10s %10s" % ("row", "", *(f"{h:g} m" for h in ALTITUDES)))
    for key, v in pots.items():
        print("  potential flutter speeds %-8s %s %6g m: %s" % (key[0], key[1], key[2], np.round(v, 3)))
    got = {}
    for row in ("shipped", "cm x fc"):
        for c in CASES:
            v = [intersection(np.array(pots[(row, c, h)]), h, comp) for h in ALTITUDES]
            got[(row, c)] = v
            print("  %-8s %-3s %s" % (row, c, " ".join("%10s" % ("none" if x is None else f"{x:.3f}") for x in v)))
    for c in CASES:
        ex = SCENARIO_QS[c]
        err = [f"{100 * (g / e - 1):+.3f} %" for g, e in zip(got[("shipped", c)], ex) if g is not None and e]
        eff = [f"{100 * (b / a - 1):+.4f} %" for a, b in zip(got[("shipped", c)], got[("cm x fc", c)])
               if a is not None and b is not None]
        print(f"  {c}: interpolated against the scenario's exact intersections {', '.join(err)}; "
              f"effect of candidate 1 {', '.join(eff)}")


def candidate_2(comp) -> None:
    print("\nCandidate 2: lift per rad of pitch about the elastic axis (37 % chord): the paper's strip fc 2 pi C(k) "
          "(1 + 2ik (0.75 - 0.37)) (circulatory only), the same with Theodorsen's apparent mass pi (ik + a k^2), "
          "a = -0.26, and the compressible lattice strip (AR 100, ~Possio)")
    print("  %-32s %6s %6s %16s %16s %16s %7s" % ("point", "M", "k", "paper's strip", "+ apparent mass",
                                                 "lattice", "|p/l|"))
    for label, M, k in LIFT_POINTS:
        kk = max(k, 1e-3)  # the lattice at k = 0.001 for the steady limit
        paper = comp.factor(M) * 2 * np.pi * complex(theodorsen(kk)) * (1 + 2j * kk * (0.75 - EA))
        full = paper + np.pi * (1j * kk + (2 * EA - 1) * kk**2)
        lh, la = mid_span_lift(M, kk)
        lat = complex(la - 2 * (EA - 0.25) * lh)  # pitch about the elastic axis
        print("  %-32s %6.3f %6.3f %16s %16s %16s %7.3f" % (label, M, kk, f"{paper:.3f}", f"{full:.3f}",
                                                            f"{lat:.3f}", abs(paper) / abs(lat)))


def set_level(view: str, target: float, zeta0: float, components: tuple[str, ...]) -> tuple[float, Jet]:
    """The damping ratio of ``components`` for which ``view``'s QS flutter speed at sea level (fc of the file)
    is ``target`` within 0.1 % (secant), and its jet."""
    def speed(z):
        jet = Jet(spec_with(overrides={f"component.{c}.damping_ratio": z for c in components}))
        f = first_flutter(jet, view, 0.0, None, target, clamped=view.startswith("CW"))
        return f.speed, jet

    z0, (v0, jet) = zeta0, speed(zeta0)
    if abs(v0 / target - 1) < 1e-3:
        return z0, jet
    z1 = z0 * target / v0
    for _ in range(6):
        v1, jet = speed(z1)
        if abs(v1 / target - 1) < 1e-3:
            return z1, jet
        z0, v0, z1 = z1, v1, z1 + (target - v1) * (z1 - z0) / (v1 - v0)
    return z1, jet


def against_mach(comp) -> None:
    print("\nTuzcu's flutter speed against Mach: rho V fc_PG(M) at his Table 1 points (constant for a single-mode "
          "torsion of fixed structural damping)")
    for key, row in TABLE_1.items():
        vals = []
        for h, V in zip(ALTITUDES, row):
            if V is not None:
                vals.append(float(atmosphere.density(h)) * V * comp.factor(V / float(atmosphere.speed_of_sound(h))))
        print(f"  {key[0]} {key[1]}: " + ", ".join(f"{v:.1f}" for v in vals)
              + f"  ({100 * (vals[-1] / vals[0] - 1):+.1f} % from sea level)")
    print("\nflexsim with the level set at sea level (CALIBRATED: the wing damping ratio), speeds at 0/1524/3048/"
          "4572 m against Tuzcu's")
    zeta, jet = set_level("CW:wing_right", TABLE_1[("CW", "QS")][0], ZETA_CW, ("wing_right",))
    for tag, fc in (("PG on the lift (the paper's fc)", None), ("fc = 1 (no compressibility)", 1.0)):
        got = []
        for h, paper in zip(ALTITUDES, TABLE_1[("CW", "QS")]):
            g = paper if fc is None else paper * 1.25
            f = first_flutter(jet, "CW:wing_right", h, fc, g, clamped=True)
            got.append(f)
        v0 = got[0].speed
        print(f"  CW QS, wing damping ratio {zeta:.6g}, {tag}: "
              + ", ".join(f"{f.speed:.2f} ({f.frequency:.1f} rad/s)" for f in got))
        print("      V(h)/V(0) " + ", ".join(f"{f.speed / v0:.4f}" for f in got) + "  Tuzcu "
              + ", ".join(f"{p / TABLE_1[('CW', 'QS')][0]:.4f}" for p in TABLE_1[("CW", "QS")]))
    us = Jet(jet.spec, "jones")
    f = us.flutter("CW:wing_right", 0.0, None, np.linspace(100.0, 285.0, 10), clamped=True)
    print(f"  CW US (Jones) at that damping, sea level, 100-285 m/s: "
          f"{'none' if f is None else f'{f.speed:.2f} m/s'} (Tuzcu 174.30)")
    zeta_ra, jet_ra = set_level("RA", TABLE_1[("RA", "QS")][0], 0.0041, ("wing_right", "wing_left"))
    got = [first_flutter(jet_ra, "RA", h, None, p) for h, p in zip(ALTITUDES, TABLE_1[("RA", "QS")])]
    print(f"  RA QS, both wings' damping ratio {zeta_ra:.6g}: "
          + ", ".join("none" if f is None else f"{f.speed:.2f} ({100 * (f.speed / p - 1):+.1f} %)"
                      for f, p in zip(got, TABLE_1[("RA", "QS")])))


def main(parts=("mach", "2", "1")) -> None:
    comp = load_aircraft(FILE).compressibility
    if "mach" in parts:
        against_mach(comp)
    if "2" in parts:
        candidate_2(comp)
    if "1" in parts:
        candidate_1()


if __name__ == "__main__":
    import sys

    main(tuple(sys.argv[1:]) or ("mach", "2", "1"))
