"""Physical plausibility of an aircraft beyond its file's schema: what the structure of each component gives
(a positive definite mass matrix, finite natural frequencies in a computable range, a state count a run can
hold) is an error when it fails, and values outside the range of real aircraft that are legal but suspect are
warnings (README "Limits"). Run on every aircraft that is loaded, so ``flexsim check`` and ``flexsim run`` reject
the same files.

One limit is an analysis's, not the file's: an exact beam's highest clamped natural frequency is the mode of its
shortest elements and grows with their number; above MAX_FREQUENCY_HZ such a beam is accepted when loaded (a
warning, and a FineMesh on the spec: trims and static equilibria do not follow the modes) and refused by the steps
that follow every mode (FOLLOWING_STEPS, ``check_followed``: exit 2 before anything runs)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SpecError
from .schema import MAX_ELEMENT_ROTATION

MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ = 1e-4, 1e6  # clamped natural frequencies flexsim can follow
# the scenario steps whose answers follow every mode of the linear model (its whole spectrum: modes, stability,
# flutter, a correction's sweeps, an exported state space) or march every state in time (time runs, loads envelopes)
FOLLOWING_STEPS = ("modes", "stability", "flutter", "correction", "linearize", "time", "loads")
MAX_STATES = 4000  # states of a model: 12 rigid, 2 per elastic coordinate, lag states per strip
SUSPECT = {  # (low, high) of real aircraft; outside: a warning
    "m": (0.05, 3e4),  # kg/m
    "chord": (0.02, 20.0),  # m
    "cla": (0.5, 7.0),  # 1/rad: thin-airfoil theory gives 2 pi
    "length": (0.05, 100.0),  # m
    "stiffness": (0.0, 1e12),  # N m^2
    "frequency_hz": (0.1, 500.0),  # first clamped frequency of a component
}


@dataclass(frozen=True)
class FineMesh:
    """An exact beam whose highest clamped natural frequency is above MAX_FREQUENCY_HZ because of its elements
    (fewer elements bring it within): loadable, refused by the analyses that follow every mode (check_followed)."""

    where: str  # the file and component
    highest_hz: float
    n_elements: int
    element_length: float  # m
    passing_elements: int  # the most elements found to pass
    passing_hz: float  # their highest clamped frequency

    def text(self) -> str:
        return (f"{self.where}: its highest clamped natural frequency, {self.highest_hz:.3g} Hz, is above the "
                f"{MAX_FREQUENCY_HZ:g} Hz flexsim can follow: it is the mode of its {self.n_elements} elements of "
                f"{self.element_length:.3g} m, which grows with their number; use fewer elements (n_elements = "
                f"{self.passing_elements} gives {self.passing_hz:.3g} Hz)")


def check_followed(spec, kind: str, where: str) -> None:
    """SpecError if a step of ``kind`` (one of FOLLOWING_STEPS: it follows every mode) takes an aircraft with an exact
    beam above MAX_FREQUENCY_HZ (``spec.fine_meshes``); trims and static steps take it."""
    if kind in FOLLOWING_STEPS and spec.fine_meshes:
        raise SpecError(f"{where}: a {kind} step follows every mode: {spec.fine_meshes[0].text()} (trim and static "
                        "steps take it)")


def check_aircraft(spec, source) -> tuple[tuple[str, ...], tuple[FineMesh, ...]]:
    """Errors (SpecError naming the file and component), the warnings of a converted aircraft and its exact beams
    above MAX_FREQUENCY_HZ by their elements (FineMesh: a warning too)."""
    from ..structure.assembly import build_component

    warnings: list[str] = []
    fine: list[FineMesh] = []
    # counted from the file before any structure is built (a component of many elements takes long to build)
    check_states(sum(c.n_dof for c in spec.components), sum(c.n_strips for c in spec.components), 2, source)
    for c in spec.components:
        where = f"{source}: component {c.name!r}"
        lo, hi = SUSPECT["length"]
        if not lo <= c.length <= hi:
            warnings.append(f"{where}: length {c.length:g} m is outside {lo:g}-{hi:g} m (real aircraft)")
        for j, st in enumerate(c.stations):
            at = f"{where}, station {j + 1}"
            lo, hi = SUSPECT["m"]
            if not lo <= st.m <= hi:
                warnings.append(f"{at}: m = {st.m:g} kg/m is outside {lo:g}-{hi:g} kg/m (real aircraft)")
            if c.n_strips:
                lo, hi = SUSPECT["chord"]
                if not lo <= st.chord <= hi:
                    warnings.append(f"{at}: chord = {st.chord:g} m is outside {lo:g}-{hi:g} m (real aircraft)")
                lo, hi = SUSPECT["cla"]
                if not lo <= st.cla <= hi:
                    warnings.append(f"{at}: cla = {st.cla:g} /rad is outside {lo:g}-{hi:g} /rad (thin-airfoil "
                                    "theory gives 2 pi)")
            for key in ("EI_flap", "EI_chord", "GJ"):
                if getattr(st, key) > SUSPECT["stiffness"][1]:
                    warnings.append(f"{at}: {key} = {getattr(st, key):g} N m^2 is above "
                                    f"{SUSPECT['stiffness'][1]:g} (real aircraft)")
        if not c.n_dof:
            continue
        if c.exact:
            _check_crossing(c, where)
        try:
            cs = build_component(c, spec)
        except (np.linalg.LinAlgError, ValueError, FloatingPointError) as e:
            raise SpecError(f"{where}: its structure cannot be assembled ({type(e).__name__}: {e})") from None
        M, K = cs.M, cs.K
        if not (np.all(np.isfinite(M)) and np.all(np.isfinite(K))):
            raise SpecError(f"{where}: its mass or stiffness matrix is not finite (check the station values)")
        try:
            L = np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise SpecError(f"{where}: its mass matrix is not positive definite: a shape function moves no mass "
                            "(torsion shapes need I_theta > 0, chordwise and flap shapes need m > 0)") from None
        Li = np.linalg.inv(L)
        w2 = np.linalg.eigvalsh(0.5 * (Li @ K @ Li.T + (Li @ K @ Li.T).T))
        f = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
        if c.shapes != "rigid" or np.any(w2 > 0):
            mesh = None
            if c.exact and np.all(np.isfinite(f)) and f.min() >= MIN_FREQUENCY_HZ and f.max() > MAX_FREQUENCY_HZ:
                mesh = _too_fine(c, spec, f.max(), where)
            if mesh is not None:
                fine.append(mesh)
                warnings.append(mesh.text() + ": the analyses that follow every mode (" + ", ".join(FOLLOWING_STEPS)
                                + " steps) refuse it; trims and static steps take it")
            elif not np.all(np.isfinite(f)) or f.min() < MIN_FREQUENCY_HZ or f.max() > MAX_FREQUENCY_HZ:
                raise SpecError(f"{where}: clamped natural frequencies {f.min():.3g} to {f.max():.3g} Hz are outside "
                                f"what flexsim can follow ({MIN_FREQUENCY_HZ:g} to {MAX_FREQUENCY_HZ:g} Hz): check "
                                "the stiffness and mass per length")
            lo, hi = SUSPECT["frequency_hz"]
            if not lo <= f.min() <= hi:
                warnings.append(f"{where}: first clamped frequency {f.min():.3g} Hz is outside {lo:g}-{hi:g} Hz "
                                "(real aircraft)")
    return tuple(warnings), tuple(fine)


def _highest_frequency(c, spec) -> float:
    """The highest clamped natural frequency (Hz) of component ``c``."""
    from ..structure.assembly import build_component, clamped_frequencies

    return float(clamped_frequencies(build_component(c, spec)).max() / (2 * np.pi))


def _too_fine(c, spec, f_max: float, where: str) -> FineMesh | None:
    """An exact beam whose highest clamped frequency is above MAX_FREQUENCY_HZ: if fewer elements bring it within
    (the highest mode is then that of its shortest elements, and grows with their number), the FineMesh saying so
    with the most elements found to pass; else None (the stiffness and mass are the cause: the caller says so).
    A few builds with fewer elements (one for a curved beam, which takes far longer to build), each guess from a
    power law in the number of elements fitted through the nearest two tried; the fewest elements tried are the
    fewest the initial curvature allows (schema.py)."""
    from dataclasses import replace

    kappa = max(np.hypot(st.curvature_flap, st.curvature_chord) for st in c.stations)
    lo = max(2, int(np.ceil(2 * kappa * c.length / MAX_ELEMENT_ROTATION)))
    hi, f_hi = c.n_elements, f_max
    if hi <= lo:
        return None
    f_lo = _highest_frequency(replace(c, n_elements=lo), spec)
    if not f_lo <= MAX_FREQUENCY_HZ:
        return None
    for _ in range(1 if kappa > 0 else 4):  # lo passes, hi does not
        if hi - lo <= 1:
            break
        power = np.log(f_hi / f_lo) / np.log(hi / lo)
        guess = int(lo * (MAX_FREQUENCY_HZ / f_lo) ** (1 / power)) if power > 0 else (lo + hi) // 2
        n = min(max(guess, lo + 1), hi - 1)
        f_n = _highest_frequency(replace(c, n_elements=n), spec)
        if f_n <= MAX_FREQUENCY_HZ:
            lo, f_lo = n, f_n
        else:
            hi, f_hi = n, f_n
    return FineMesh(where, float(f_max), c.n_elements, c.length / c.n_elements, lo, float(f_lo))


CROSSING_FRACTION = 0.25  # of an element's length: closer than this, two parts of an unloaded beam touch


def _check_crossing(c, where: str) -> None:
    """A curved exact beam must not cross or touch itself unloaded (an initial curvature winding it around
    more than once): SpecError naming where."""
    from ..structure.strain_beam import StrainBeam

    beam = StrainBeam.of(c)
    if not beam.curved:
        return
    from ..structure.crossing import closest_approach  # (scipy.spatial: 0.1-0.2 s to import, for curved beams only)

    within = CROSSING_FRACTION * c.length / c.n_elements
    hit = closest_approach(beam, within)
    if hit is not None:
        d, s1, s2 = hit
        raise SpecError(f"{where}: its initial curvature (curvature_flap, curvature_chord) makes the unloaded beam "
                        f"cross itself: the points at s = {s1:.4g} m and s = {s2:.4g} m are {d:.3g} m apart, less "
                        f"than {CROSSING_FRACTION:g} of an element's length ({within:.3g} m)")


def check_states(n_q: int, n_strips: int, lag_per_strip: int, where) -> int:
    """The state count of a model (12 rigid, 2 per elastic coordinate, lag states per strip) within MAX_STATES."""
    n = 12 + 2 * n_q + lag_per_strip * n_strips
    if n > MAX_STATES:
        raise SpecError(f"{where}: {n} states (12 rigid, {2 * n_q} elastic, {lag_per_strip * n_strips} lag on "
                        f"{n_strips} strips) exceed {MAX_STATES}: use fewer strips, shapes or lag states")
    return n
