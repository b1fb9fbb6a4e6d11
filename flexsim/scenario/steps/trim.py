"""Trim steps: free-flight trims at given speeds, each recorded (a trim that does not converge is a failure),
with the stick-fixed static margin where asked (flexsim/stability/static_margin.py)."""

from __future__ import annotations

from ..context import StepContext
from .common import trim_record


def margins(model, tr) -> dict:
    """The quasi-rigid and static aeroelastic neutral points at a converged trim (trim record fields)."""
    from ...model.linearize import full_linear_model
    from ...stability.static_margin import static_margin

    lin = full_linear_model(model, tr, outputs=False, winds=False)
    rigid, elastic = static_margin(lin), static_margin(lin, elastic=True)
    return {"cg_x_m": rigid.x_cg, "neutral_point_x_m": rigid.x_neutral, "static_margin_pct": 100 * rigid.margin,
            "neutral_point_elastic_x_m": elastic.x_neutral, "static_margin_elastic_pct": 100 * elastic.margin}


def run(step, spec, ctx: StepContext) -> None:
    cond = ctx.conditions(spec, step)
    for aero in step.aero:
        model = ctx.model(spec, aero, step)
        eq_of = cond.equilibrium_of(model)
        for V in ctx.speeds_of(step):
            with ctx.attempt(step, f"{aero} at {V:.6g} m/s"):
                tr = eq_of(V)
                rec = trim_record(ctx, step, tr, aero, cond)
                if step.static_margin and tr.converged:
                    rec.static_margin = margins(model, tr)
