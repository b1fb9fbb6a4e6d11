"""Flutter steps: a speed sweep by each aerodynamic model and method, recorded as flutter, divergence and sweep
entries with their figures (damping and frequency, root locus or V-g, mode shapes at the crossings)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...errors import NotConverged, failure_text
from ...model.linearize import linear_family, linearize
from ...results import DivergenceRecord, FlutterRecord, SweepRecord
from ...stability.flutter import FlutterResult, Instability, p_method, pk_method, vg_method
from ..aero import QUASI_STEADY, check_method, model_aero, step_aero
from ..context import Conditions, StepContext
from ..loading import step_view


def method_result(ctx: StepContext, spec, step, aero: str, method: str, cond: Conditions) -> FlutterResult:
    """One method's result on the step's view over its speeds (p, p-k and V-g; QS p-k is the p method on
    the quasi-steady model, Steele 1982 eq. B-9)."""
    view, speeds = step_view(step), step.speeds.grid()
    check_method(step, aero, method, cond.kind, spec)
    if method == "p":
        model = ctx.model(spec, model_aero(step, aero), step)
        # the unsteady panels' state space is their fit (loaded form, aero = 'QS': the vortex lattice's own model)
        fam = linear_family(model, cond.equilibrium_of(model), view, fitted=step_aero(aero).unsteady)
        return p_method(fam, speeds, aero)
    qs = ctx.model(spec, QUASI_STEADY.name, step)
    unsteady = step_aero(aero).unsteady
    if method == "pk":
        if unsteady:
            return pk_method(linear_family(qs, cond.equilibrium_of(qs), view, circulatory=True), speeds)
        res = p_method(linear_family(qs, cond.equilibrium_of(qs), view), speeds, QUASI_STEADY.name)
        res.method = "pk"
        res.notes.append("quasi-steady p-k = p method on the quasi-steady model (Steele 1982 eq. B-9)")
        return res
    v_ref = step.v_ref or 0.5 * (step.speeds.min + step.speeds.max)
    k = np.geomspace(step.k_range.min, step.k_range.max, step.k_range.n)
    eq = cond.equilibrium_of(qs)(v_ref)
    if not eq.converged:
        raise NotConverged(f"no equilibrium at the V-g reference speed {v_ref:.6g} m/s: "
                           f"{failure_text(eq, view.kind)}", getattr(eq, "cause", None))
    lin = linearize(qs, eq, view, outputs=False, circulatory=True, winds=False)
    vacuum = linearize(qs, lin.point.in_vacuum(), view, outputs=False, circulatory=True,
                       winds=False)
    return vg_method(lin, vacuum, k, unsteady=unsteady, g_s=step.structural_damping_g,
                     speed_range=(float(speeds[0]), float(speeds[-1])))


@dataclass(frozen=True)
class MethodInputs:
    """Everything one method's result (``method_result``) depends on: the aircraft's content, the step's fields
    but its label, the aerodynamic model and method, the placement its model shares (model/placement.py) and the
    flight conditions. Two steps with equal inputs (a load_scale list's 0 and a step at no load) get one result."""

    spec: str  # RunContext.spec_key
    step: str  # the step's fields less its label (JSON)
    aero: str
    method: str
    placement: object
    conditions: tuple  # Conditions' kind, altitude, rho, g, fc, load_scale, fixed_mach


def method_inputs(ctx: StepContext, spec, step, aero: str, method: str, cond: Conditions) -> MethodInputs:
    return MethodInputs(ctx.run.spec_key(spec), step.model_dump_json(exclude={"label"}), aero, method,
                        ctx.placements.get(step.label), (cond.kind, cond.altitude, cond.rho, cond.g, cond.fc,
                                                         cond.load_scale, cond.fixed_mach))


def run(step, spec, ctx: StepContext) -> None:
    cond = ctx.conditions(spec, step)
    for aero in step.aero:
        for method in step.methods:
            ctx.progress(step, f"{aero} {method}")
            with ctx.attempt(step, f"{aero} {method}"):  # e.g. no trim at the first speed: a failure, go on
                computed = []
                res = ctx.run.analysis(method_inputs(ctx, spec, step, aero, method, cond), lambda: computed.append(
                    True) or method_result(ctx, spec, step, aero, method, cond))
                if not computed:  # an earlier step's result: none of its time was spent here
                    res = replace(res, seconds=0.0)
                record(ctx, step, res, cond)
    if step.at_speeds or step.at_machs:
        from . import stability

        stability.run(step, spec, ctx)


def _mode_fields(i: Instability) -> dict:
    return {"mode": i.mode.name, "mode_id": i.mode.to_json(), "trim": i.point.trim if i.point is not None else None}


def entries(ctx: StepContext, step, res: FlutterResult, cond: Conditions, case: str | None = None,
            **extra) -> tuple[FlutterRecord, DivergenceRecord]:
    """The flutter and divergence records of a method result."""
    speeds = step.speeds.grid() if res.speeds is None or not len(res.speeds) else np.asarray(res.speeds)
    base = {**ctx.tags(step), "case": case or step.case, "aero": res.aero, "method": res.method,
            "aero_model": res.aero_model, "altitude_m": cond.altitude, "density_kg_m3": cond.rho,
            "n_states": res.n_states, "seconds": res.seconds, "equilibrium": cond.kind}
    if res.aero_fit is not None:
        base["aero_fit"] = res.aero_fit
    rng = f"between {speeds[0]:.6g} and {speeds[-1]:.6g} m/s"
    stopped = [res.stopped] if res.stopped else []
    f = res.flutter
    normalized = getattr(step, "normalize_by", None) is not None
    cov = res.coverage  # p-k on the panels: the modes their grid lets it follow (stability/coverage.py)
    if f:
        verdict = []
    elif cov is not None and cov.unstable_below(None):
        verdict = ["flutter not determined (a failure entry says why)"]
    elif cov is not None and cov.suspect:
        verdict = [f"no flutter among the modes followed between {speeds[0]:.6g} and {speeds[-1]:.6g} m/s; not "
                   "established (a failure entry says why)"]
    elif cov is not None and cov.late:
        verdict = [f"no flutter between {cov.complete_from:.6g} and {speeds[-1]:.6g} m/s; below, not established "
                   "(a failure entry says why)"]
    elif res.undetermined:
        verdict = [f"no flutter found between {speeds[0]:.6g} and {speeds[-1]:.6g} m/s, not established (a failure "
                   "entry says why)"]
    else:
        verdict = [f"no flutter {rng}"]
    fl = FlutterRecord(**base, speed_m_s=f.speed if f else None, normalized=normalized,
                       note="; ".join(res.notes + stopped + verdict), **extra)
    if cov is not None:
        fl.aero_coverage = cov.to_json()
    if res.flight_dynamics:
        b_ref = res.flight_dynamics[0].linear.description.reference_semichord
        fl.flight_dynamics = [{"mode": c.mode.name, "speed_m_s": c.speed, "frequency_rad_s": c.frequency,
                               "reduced_frequency": c.frequency * b_ref / c.speed} for c in res.flight_dynamics]
    if f:
        body = f.shape.body if f.shape is not None else {}
        fl.frequency_rad_s, fl.reduced_frequency = f.frequency, f.reduced_frequency
        fl.mode_at_flutter = f.mode_at_crossing.name if f.mode_at_crossing is not None else None
        fl.body_freedom = f.body_freedom
        fl.body_participation = {k: list(v) for k, v in body.items()} or None
        for key, value in _mode_fields(f).items():
            setattr(fl, key, value)
    d = res.divergence
    dv = DivergenceRecord(**base, speed_m_s=d.speed if d else None,
                          note="; ".join(([] if d else [f"no divergence {rng}" if res.method != "vg"
                                                        else "no divergence"]) + stopped), **extra)
    if d:
        for key, value in _mode_fields(d).items():
            setattr(dv, key, value)
    return fl, dv


def record(ctx: StepContext, step, res: FlutterResult, cond: Conditions) -> None:
    fl, dv = entries(ctx, step, res, cond)
    ctx.add(fl)
    ctx.add(dv)
    if res.stopped:  # the speeds beyond the stop were not analysed: not "no flutter" there
        ctx.fail(step, f"{res.aero} {res.method}: {res.stopped}")
    if res.undetermined:  # modes the panels' grid does not cover at some speeds: not "no flutter" there
        ctx.fail(step, f"{res.aero} {res.method}: {res.undetermined}")
    sweep = sweep_record(ctx, step, res)
    if ctx.configuration:  # study points keep their entries only
        return
    label = ctx.label(step)
    name = f"{ctx.stem(step)}_{res.aero}_{res.method}.png"
    for kind, inst, rec in (("flutter", res.flutter, fl), ("divergence", res.divergence, dv)):
        if inst is not None and inst.shape is not None:
            rec.mode_shape_figure = ctx.draw(
                "mode_shape_plot", name.replace(".png", f"_{kind}_mode.png"), inst.shape.to_json(),
                f"{ctx.scen.title}: {label} ({step.case}, {res.aero}, {res.method}): {kind} mode '{rec.mode}' at "
                f"{rec.speed_m_s:.5g} m/s")
    title = f"{ctx.scen.title}: {label} ({step.case}, {res.aero} {res.aero_model}, {res.method})"
    marks = {"flutter": fl.speed_m_s, "divergence": dv.speed_m_s}
    data = sweep.to_json()
    sweep.figure = ctx.draw("vg_plot" if res.method == "vg" else "damping_frequency_plot", name, data, marks, title)
    if res.method in ("p", "pk"):
        sweep.root_locus = ctx.draw("root_locus_plot", name.replace(".png", "_locus.png"), data,
                                    f"{title}: root locus")
    ctx.add(sweep)


def sweep_record(ctx: StepContext, step, res: FlutterResult) -> SweepRecord:
    if res.method == "vg":
        modes = [{"name": b.mode.name, "g": b.g.tolist(), "omega": b.omega.tolist(), "V": b.V.tolist()}
                 for b in res.branches]
        return SweepRecord(**ctx.tags(step), case=step.case, aero=res.aero, method=res.method,
                           aero_model=res.aero_model, k=res.k.tolist(), modes=modes, omega_ref=res.omega_ref)
    modes = []
    for b in res.branches:
        m = {"name": b.mode.name, "re": b.re.tolist(), "im": b.im.tolist()}
        if b.mode.overdamped_structural:  # kept out of the figures' legends and ranges
            m["overdamped_structural"] = True
        if b.k is not None:
            m["k"] = b.k.tolist()
        modes.append(m)
    return SweepRecord(**ctx.tags(step), case=step.case, aero=res.aero, method=res.method, aero_model=res.aero_model,
                       speeds=np.asarray(res.speeds).tolist(), modes=modes)
