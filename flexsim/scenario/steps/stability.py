"""Stability steps: eigenvalues and named modes of the step's view at given speeds (and an eigenvalue map over
the conditions, coloured by Mach number)."""

from __future__ import annotations

from ...errors import NotAvailable
from ...model.linearize import fitted_linearize, linearize
from ...results import StabilityRecord
from ...stability.eigen import eigen
from ...stability.modes import classify
from ..aero import check_method, model_aero, step_aero
from ..context import StepContext
from ..loading import step_view
from .common import equilibria, mode_rows


def run(step, spec, ctx: StepContext) -> None:
    view = step_view(step)
    cond = ctx.conditions(spec, step)
    for aero in step.aero:
        try:
            check_method(step, aero, "p", cond.kind, spec)
        except NotAvailable as e:  # e.g. aero = 'QS' with the doublet lattice: the step goes on with the next
            ctx.fail(step, f"{aero}: {e}")
            continue
        try:
            model = ctx.model(spec, model_aero(step, aero), step)
        except NotAvailable as e:  # e.g. aero = 'US' with the (steady) vortex lattice: the step goes on
            ctx.fail(step, f"{aero}: {e}")
            continue
        done = []
        for V, eq in equilibria(ctx, step, model, aero, cond, "no eigenvalues"):
            with ctx.attempt(step, f"{aero} at {V:.6g} m/s"):
                # the unsteady panels' state space is their fit (loaded form, aero = 'QS': the vortex lattice's)
                lin = (fitted_linearize if step_aero(aero).unsteady else linearize)(model, eq, view, outputs=False,
                                                                                    winds=False)
                e = eigen(lin)
                modes = classify(e)
                fit = lin.aero_fit.to_json() if lin.aero_fit is not None else None  # the doublet lattice's fit
                name = lin.description.aero_model if fit else model.aero_model
                done.append(ctx.add(StabilityRecord(
                    **ctx.tags(step), case=step.case, aero=aero, aero_model=name, speed_m_s=V, aero_fit=fit,
                    mach=cond.mach(V), altitude_m=cond.altitude, density_kg_m3=cond.rho, n_states=int(e.values.size),
                    trim=cond.kind, eigenvalues=[[z.real, z.imag] for z in e.values], modes=mode_rows(e, modes))))
        if len(done) > 1:
            ctx.draw("eigenvalue_map", f"{ctx.stem(step)}_{aero}_eigenvalues.png", [d.to_json() for d in done],
                     f"{ctx.scen.title}: {ctx.label(step)} ({step.case}, {aero}, h = {cond.altitude:g} m)")
