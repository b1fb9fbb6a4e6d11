"""Modes steps (Nguyen & Tuzcu 2009 Table 1 form): for the first modes of the view at a trim, the structural
frequency (the same state in vacuum), the aeroelastic frequency and damping ratio, the name and the symmetry;
aeroelastic and structural modes are paired by the one tracker (MAC in the mass metric, optimal assignment)."""

from __future__ import annotations

import numpy as np

from ...model.linearize import linearize
from ...results import ModesRecord
from ...stability import tracking
from ...stability.eigen import eigen
from ...stability.modes import classify
from ..context import StepContext
from ..loading import step_view
from .common import equilibria, mode_row


def run(step, spec, ctx: StepContext) -> None:
    view = step_view(step)
    cond = ctx.conditions(spec, step)
    for aero in step.aero:
        model = ctx.model(spec, aero, step)
        for V, eq in equilibria(ctx, step, model, aero, cond, "no modes"):
            with ctx.attempt(step, f"{aero} at {V:.6g} m/s"):
                lin = linearize(model, eq, view, outputs=False, winds=False)
                ea = eigen(lin)
                es = eigen(linearize(model, lin.point.in_vacuum(), view, outputs=False, winds=False))  # no gusts
                ka = [i for i in range(ea.values.size) if ea.values[i].imag >= 0]
                ks = [i for i in range(es.values.size) if es.values[i].imag >= 0]
                modes = classify(ea)
                pair, mac = tracking.pair(ea.vectors[:, ka], es.vectors[:, ks], lin.mass_metric)
                order = sorted(range(len(ka)), key=lambda i: abs(ea.values[ka[i]]))
                rows = []
                for i in order:
                    mode = modes[ka[i]]
                    if mode.kind == "lag":
                        continue
                    ls = es.values[ks[pair[i]]] if i in pair else None
                    rows.append(mode_row(mode, ea.values[ka[i]],
                                         structural_hz=abs(ls.imag) / (2 * np.pi) if ls is not None else None,
                                         mac=float(mac[i, pair[i]]) if i in pair else None))
                    if len(rows) >= step.n_modes:
                        break
                ctx.add(ModesRecord(**ctx.tags(step), case=step.case, aero=aero, aero_model=model.aero_model,
                                    speed_m_s=V, mach=cond.mach(V), altitude_m=cond.altitude, density_kg_m3=cond.rho,
                                    modes=rows))
