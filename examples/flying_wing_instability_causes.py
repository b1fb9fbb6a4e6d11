"""Mardanpour et al. 2013, cases a and b: which candidate cause can move flexsim's first instability at the paper's
c.g. (read at O) towards the paper's: case a (engines at eta = 0 and 0.5; flexsim unstable at or below 20 m/s)
above 35 m/s, towards its body-freedom flutter at 40.8 m/s, 9.56 rad/s; case b (engines at eta = 0.6 and 0.9;
flexsim's body-freedom flutter at 25.3 m/s) towards its first flutter at 88 m/s, 47.12 rad/s (README,
"Reference studies", the Mardanpour effect tables).

The scenario's cases (scenarios/flying_wing_engines.toml): the free aircraft's symmetric view (UA:sym), level
flexible trims at sea level, p method, modal wings with Jones lag states, no structural damping; case a swept at
20-60 m/s (9 speeds), case b at the scenario's 20-130 m/s (9 speeds). The first instability of each row is the
lowest speed at which a longitudinal (short period, phugoid excluded) or wing mode (chordwise bending excluded)
has Re > 0, as tests/test_flying_wing.py counts it (the phugoid and the undamped chordwise bending stay within
1e-3 of neutral): a crossing inside the sweep is refined by flexsim's sweep (stability/sweep.py) and named by
its low-speed identity and by the identity it earns at the crossing; whether it is body-freedom flutter or
flight dynamics is flexsim's rule (sweep.body_freedom: the rigid-body root followed into the aircraft without
the structure's inertia; flight dynamics if that root is unstable too, judged 1 % beyond the crossing). A root
already unstable at the lowest speed has no crossing: it is judged by the same rule at that speed. flexsim's
first flutter crossing (as the scenario reports it) is given beside. Candidates, each changed alone:

* the axis convention of the paper's c.g. statement, (0, -1, -0.1) m "with respect to the reference point" in
  NATASHA's axes (b1 spanwise: the c.g. is on the plane of symmetry). b2 towards the leading edge and the
  reference point at O, the root quarter chord (as shipped: x = -1.0 m); the reference point at the apex, the
  centre section's leading edge 0.3955 m ahead of O (x = -0.6045 m); b2 towards the trailing edge (the c.g. 1 m
  ahead of O, x = +1.0 m); b3 down (the c.g. 0.1 m above O's plane). The c.g. moves through the [rigid] block's
  centroid, dx 355 / 198.83 (the aircraft's mass unchanged);
* the mass estimates: the lumped centre mass 100 or 300 kg instead of 198.83 kg (total 256 or 456 kg instead of
  the Horten IV's 355 kg), the c.g. held at the paper's; its pitch inertia Iyy x 2 (x 5 would break the triangle
  inequality with Ixx 20, Izz 45);
* the planform estimate (the public encoding's 20 deg leading-edge sweep): the wings' elastic-axis sweep
  18.25 deg -/+ 5 deg, chords, stations and root unchanged, the c.g. held at the paper's (the centre mass moved
  by the wings' and engines' change of first moment, measured on the built model);
* Peters (N = 6, as NATASHA) instead of Jones;
* exact against modal wings: 8-element exact wings (the element study of scenarios/flying_wing_exact.toml: 8, 16
  and 45 elements move its flutter by 1.3 %).

    nice -n 5 python examples/flying_wing_instability_causes.py [a|b] [--rows 0,3,5]
      # case a 11 min of CPU, case b (README gives each case's measured CPU)
"""

import sys
from pathlib import Path

import numpy as np

import flexsim
from flexsim.model.linearize import linear_family
from flexsim.spec import load_aircraft
from flexsim.stability.eigen import eigen
from flexsim.stability.modes import classify
from flexsim.stability.sweep import body_freedom, sweep

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "aircraft" / "flying_wing.toml"
L_WING = 10.09536  # m, wing beam length
RIGID_Z, RIGID_MASS, TOTAL = 0.1785411, 198.8339, 355.0  # the file's [rigid] block
APEX = 0.3955  # m, the apex ahead of O
CASES = {  # engine stations and the [rigid] centroid that puts the c.g. at x = -1.0 m (the scenario's)
    "a": {"overrides": {}, "rigid_x": -0.855479, "speeds": np.linspace(20.0, 60.0, 9)},
    "b": {"overrides": {"engine.engine_inner_right.s": 0.6 * L_WING, "engine.engine_inner_left.s": 0.6 * L_WING,
                        "engine.engine_outer_right.s": 0.9 * L_WING, "engine.engine_outer_left.s": 0.9 * L_WING,
                        "rigid.cg.x": -0.537489},
          "rigid_x": -0.537489, "speeds": np.linspace(20.0, 130.0, 9)},
}
EXACT = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
         for k, v in (("beam", "exact"), ("n_elements", 8))}


def cg_x(rigid_x: float, x_cg: float) -> dict:
    """The [rigid] centroid that puts the aircraft's c.g. at body x = ``x_cg`` (shipped: -1.0 m)."""
    return {"rigid.cg.x": rigid_x + (x_cg + 1.0) * TOTAL / RIGID_MASS}


def centre_mass(rigid_x: float, mass: float) -> dict:
    """The lumped centre mass ``mass`` with the aircraft's c.g. held at x = -1.0 m (the rest's first moment kept)."""
    rest_mass = TOTAL - RIGID_MASS
    x_rest = (-1.0 * TOTAL - rigid_x * RIGID_MASS) / rest_mass
    return {"rigid.mass": mass, "rigid.cg.x": (-1.0 * (rest_mass + mass) - x_rest * rest_mass) / mass}


def mass_and_cg(overrides: dict) -> tuple[float, np.ndarray]:
    """Mass and c.g. (body axes) of the built model, from its rigid-body mass matrix (as tests/test_flying_wing.py)."""
    model = flexsim.build_model(load_aircraft(str(FILE), overrides), "qs")
    M = np.array(model.functions.kinetic()(np.zeros(model.n_x))[1])[:6, :6]
    S = M[3:6, 0:3]
    return M[0, 0], np.array([S[2, 1], S[0, 2], S[1, 0]]) / M[0, 0]


def sweep_held(base: dict, rigid_x: float, sweep_deg: float) -> dict:
    """The wings' sweep ``sweep_deg`` with the c.g. put back at x = -1.0 m through the centre mass's centroid."""
    over = {**base, "component.wing_right.sweep_deg": sweep_deg, "component.wing_left.sweep_deg": sweep_deg}
    mass, cg = mass_and_cg({**over, "rigid.cg.x": rigid_x})
    return {**over, "rigid.cg.x": rigid_x + (-1.0 - cg[0]) * mass / RIGID_MASS}


RTOL = 1e-4  # the crossings' speeds, relative


def cached(family):
    """``family`` with its linear models kept by speed (each longer grid sweeps its prefix again)."""
    store = {}

    def at(V: float):
        if V not in store:
            store[V] = family(V)
        return store[V]
    return at


def counted(mode) -> bool:
    """The modes the first instability counts (tests/test_flying_wing.py onset)."""
    n = mode.name
    return not (n == "phugoid" or "chord" in n or not n.startswith(("longitudinal", "short", "wing")))


def describe(mode_name: str, at_name: str | None, freq: float, kind: str, bff: bool | None, free) -> str:
    at = f" -> {at_name}" if at_name and at_name != mode_name else ""
    if kind == "divergence":
        verdict = "divergence"
    elif bff is None:
        verdict = "elastic flutter"
    else:
        verdict = "body-freedom flutter" if bff else "flight dynamics"
    inertia_free = f"; inertia-free root {free.real:+.2f} {free.imag:+.2f}j /s" if free is not None else ""
    return f"{mode_name}{at}, {freq:.2f} rad/s; {verdict}{inertia_free}"


def run(overrides: dict, aero: str, speeds) -> str:
    spec = load_aircraft(str(FILE), overrides)
    model = flexsim.build_model(spec, aero)
    try:
        family = cached(linear_family(model, flexsim.level_flight(model, 1.225, thrust_limits=False), "UA:sym"))
        for n in range(1, len(speeds) + 1):  # the grid swept up to its first counted instability, no further
            sw = sweep(family, speeds[:n], RTOL)
            if sw.stopped or any(counted(m) for m in sw.unstable_at_start) or any(counted(c.mode) for c in sw.crossings):
                break
    except Exception as exc:  # a trim that fails is the answer for this reading, reported as such
        return f"no trim: {str(exc).splitlines()[0]}"
    rows = []  # (speed, text)
    e0 = eigen(sw.first_linear)
    for b, mode in enumerate(sw.modes):
        lam = sw.values[0, b]
        if mode in sw.unstable_at_start and counted(mode) and lam.imag >= 0:
            if mode.rigid_body and lam.imag > 0:
                bff, free = body_freedom(e0, b)
            else:
                bff, free = (None, None)
            kind = "divergence" if lam.imag == 0 else "flutter"
            rows.append((speeds[0], f"at or below {speeds[0]:.0f} m/s (Re {lam.real:+.2f} /s; "
                         + describe(mode.name, classify(e0)[b].name, abs(lam.imag), kind, bff, free) + ")"))
    for c in sw.crossings:
        if counted(c.mode):
            bff = None if not c.mode.rigid_body or c.kind == "divergence" else (c.kind == "flutter")
            rows.append((c.speed, f"{c.speed:.2f} m/s ("
                         + describe(c.mode.name, c.at_crossing.name, c.frequency, c.kind, bff, c.inertia_free) + ")"))
    first = min(rows, key=lambda r: r[0])[1] if rows else f"stable to {sw.speeds[-1]:.0f} m/s"
    f = sw.first("flutter")
    tail = ""
    if f is not None and rows and f.speed > min(r[0] for r in rows) + 1e-6:
        tail = (f"; first flutter crossing {f.speed:.2f} m/s, {f.frequency:.2f} rad/s, {f.mode.name}"
                + (" (body-freedom flutter)" if f.body_freedom else ""))
    if sw.stopped:
        tail += f"; {sw.stopped}"
    return first + tail


def rows(case: str) -> dict:
    c = CASES[case]
    base, rx, speeds = c["overrides"], c["rigid_x"], c["speeds"]
    apex = {**base, **cg_x(rx, -1.0 + APEX)}
    return {
        "as shipped: b2 forward, reference point O (x_cg -1.0 m)": (base, "jones"),
        "reference point at the apex (x_cg -0.6045 m)": (apex, "jones"),
        "b2 towards the trailing edge (x_cg +1.0 m)": ({**base, **cg_x(rx, 1.0)}, "jones"),
        "b3 down (c.g. 0.1 m above O)": ({**base, "rigid.cg.z": RIGID_Z - 0.2 * TOTAL / RIGID_MASS}, "jones"),
        "centre mass 100 kg (total 256 kg), c.g. held": ({**base, **centre_mass(rx, 100.0)}, "jones"),
        "centre mass 300 kg (total 456 kg), c.g. held": ({**base, **centre_mass(rx, 300.0)}, "jones"),
        "centre-mass Iyy x 2 (60 kg m^2)": ({**base, "rigid.inertia.Iyy": 60.0}, "jones"),
        "wing sweep 13.25 deg (-5), c.g. held": (lambda: sweep_held(base, rx, 13.2491), "jones"),
        "wing sweep 23.25 deg (+5), c.g. held": (lambda: sweep_held(base, rx, 23.2491), "jones"),
        "Peters inflow (N = 6) instead of Jones": (base, "peters"),
        "Peters, reference point at the apex": (apex, "peters"),
        "Peters, reference point at the apex, from 30 m/s": (apex, "peters", speeds[speeds >= 30.0]),
        "exact wings (8 elements)": ({**base, **EXACT}, "jones"),
        "exact wings (8 elements), reference point at the apex": ({**apex, **EXACT}, "jones"),
    }


def main(argv: list[str]) -> None:
    case = argv[0] if argv and argv[0] in CASES else "a"
    table = rows(case)
    pick = range(len(table))
    if "--rows" in argv:
        pick = [int(i) for i in argv[argv.index("--rows") + 1].split(",")]
    paper = {"a": "body-freedom flutter 40.8 m/s, 9.56 rad/s", "b": "first flutter 88 m/s, 47.12 rad/s"}[case]
    print(f"| case {case}, modal wings unless said | first instability (mode, frequency; flexsim's rule) |")
    print("|---|---|")
    print(f"| Mardanpour 2013 (NATASHA, exact beams, Peters) | {paper} |")
    for i, (name, (over, aero, *speeds)) in enumerate(table.items()):
        if i not in pick:
            continue
        over = over() if callable(over) else over
        print(f"| {name} | {run(over, aero, speeds[0] if speeds else CASES[case]['speeds'])} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
