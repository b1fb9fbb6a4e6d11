"""The figure of a loads envelope: for the main loads, the peak (max and min over time) of every gust case
against its gradient H, one line per flight condition and mass case, and the envelope values (the case that
sets each) marked. A matplotlib ``Figure`` on the Agg canvas, no pyplot (as flexsim.output.plots), from plain
data, written atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from ..atomic import atomic_path
from .plots import PNG_OPTIONS

ORDER = ("load_factor", "root_bending", "root_shear", "root_torsion", "tip_deflection", "tip_twist", "alpha", "beta")
SCALE = {"N": (1e-3, "kN"), "N m": (1e-3, "kN m"), "rad": (180 / np.pi, "deg")}


def panels(envelope: list[dict], n: int = 6) -> list[int]:
    """Indices of the outputs drawn: per quantity (in ORDER) the one whose envelope spans most, up to n."""
    chosen = []
    for q in ORDER:
        cand = [(e["max"] - e["min"], j) for j, e in enumerate(envelope)
                if e["quantity"] == q and e["max"] is not None]
        if cand:
            chosen.append(max(cand)[1])
    return chosen[:n]


def envelope_plot(data: dict, title: str, path: Path) -> Path | None:
    """``data``: ``envelope`` (the record's list), per case ``H`` (c,), ``condition`` (c,) labels (one line
    each: the max and min over its senses), ``complete`` (c,), ``max`` and ``min`` (c, r) in the envelope's
    output order. None if no case is complete."""
    env = data["envelope"]
    idx = panels(env)
    complete = np.asarray(data["complete"], bool)
    if not idx or not complete.any():
        return None
    H = np.asarray(data["H"], float)
    cond = np.asarray(data["condition"], dtype=object)
    labels = list(dict.fromkeys(cond[complete]))
    colors = [f"C{i % 10}" for i in range(len(labels))] if len(labels) <= 10 else \
        [tuple(c) for c in colormaps["viridis"](np.linspace(0, 1, len(labels)))]
    rows = int(np.ceil(len(idx) / 2))
    fig = Figure(figsize=(11, 3.0 * rows + 0.8))
    axes = np.atleast_1d(fig.subplots(rows, 2, sharex=True)).ravel()
    for ax, j in zip(axes, idx):
        e = env[j]
        k, unit = SCALE.get(e["unit"], (1.0, e["unit"]))
        for label, color in zip(labels, colors):
            sel = complete & (cond == label)
            hs = np.unique(H[sel])
            for key, style, reduce in (("max", "-", np.max), ("min", "--", np.min)):
                values = np.asarray(data[key])[:, j] * k
                ax.plot(hs, [reduce(values[sel & (H == h)]) for h in hs], style, color=color, lw=1.0, marker=".",
                        ms=4, label=label if key == "max" else None)
        for key, mark in (("max", "*"), ("min", "*")):
            case = e[f"{key}_case"]
            if case is not None:
                ax.plot([case["H_m"]], [e[key] * k], mark, color="k", ms=11, zorder=5)
        name = e["name"].replace("_", " ")
        ax.set_ylabel(f"{name} ({unit})" if unit else name, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[len(idx):]:
        ax.set_visible(False)
    for ax in axes[max(len(idx) - 2, 0):len(idx)]:
        ax.set_xlabel("gust gradient H (m)")
    if len(labels) <= 12:
        axes[0].legend(fontsize=6, ncol=2, loc="best")
    fig.suptitle(f"{title}\npeak max (solid) and min (dashed) over time and senses per condition; * the envelope",
                 fontsize=9)
    w, hgt = fig.get_size_inches()
    fig.subplots_adjust(left=0.9 / w, right=1 - 0.2 / w, bottom=0.55 / hgt, top=1 - 0.75 / hgt, hspace=0.15,
                        wspace=0.25)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png", pil_kwargs=PNG_OPTIONS)
    return path
