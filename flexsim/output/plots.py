"""Matplotlib figures of results (written atomically as PNG), from the results' plain data.

Figures are matplotlib ``Figure`` objects drawn with the Agg canvas directly: no pyplot, no global state, and
importing flexsim never changes matplotlib's backend.

Sweeps of many modes (an exact-beam aircraft has hundreds of roots) plot the modes that matter (plotted_modes):
at most MAX_PLOTTED, first the modes approaching or past instability (the least damped first: a damping ratio
below 0 somewhere in the sweep, or below WATCH_DAMPING and lower at the last speed than at the first), then the
others by their frequency at the first speed (lowest first, oscillatory before real roots); overdamped
structural roots, aerodynamic lag roots and the position and heading eigenvalues (at the origin all along)
never. Each plotted mode has its own colour (PALETTE, no repeats) and line style; the others are thin grey
lines under one legend entry; legends stand outside the axes; the frequency and root-locus axes span the
plotted modes. Titles are wrapped to the figure's width.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..atomic import atomic_path

MAX_PLOTTED = 12  # modes with a line and a legend entry of their own in a sweep's figures
WATCH_DAMPING = 0.05  # a mode whose damping ratio falls below this somewhere in the sweep is always plotted
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf",
           "#000000", "#000080", "#b8860b")  # matplotlib's tab10 less its grey, black, navy, dark goldenrod
STYLES = ("-", "--", "-.", ":")
OTHERS = "0.75"  # the modes not plotted


def plotted_modes(modes: list[dict], damping) -> tuple[list[int], list[int]]:
    """(plotted, others): indices into ``modes`` by the rule of the module docstring; ``damping(m)`` gives a
    mode's damping ratio over the sweep (nan where undefined). Overdamped structural, lag and zero roots are in
    neither."""
    def zero(m):  # a position or heading eigenvalue (at the origin over the whole sweep)
        if "re" not in m:
            return False
        return float(np.nanmax(np.abs(np.asarray(m["re"], float) + 1j * np.asarray(m["im"], float)))) <= 1e-6

    cand = [i for i, m in enumerate(modes)
            if not m.get("overdamped_structural") and m.get("kind") != "lag" and not zero(m)]
    low = []
    freq = {}
    for i in cand:
        z = np.asarray(damping(modes[i]), float)
        ok = z[np.isfinite(z)]
        zmin = ok.min() if ok.size else np.inf
        if zmin < 0.0 or (zmin < WATCH_DAMPING and ok[-1] < ok[0]):  # unstable, or losing its little damping
            low.append((zmin, i))
        f0 = modes[i].get("im", modes[i].get("omega", [0.0]))
        f0 = np.asarray(f0, float)
        f0 = float(np.abs(f0[np.isfinite(f0)][0])) if np.isfinite(f0).any() else np.inf
        freq[i] = (f0 <= 0.0, f0)  # oscillatory before real roots, then by frequency
    plotted = [i for _, i in sorted(low)][:MAX_PLOTTED]
    for i in sorted(cand, key=lambda i: freq[i]):
        if len(plotted) >= MAX_PLOTTED:
            break
        if i not in plotted:
            plotted.append(i)
    others = [i for i in cand if i not in plotted]
    return plotted, others


def _style(k: int) -> dict:
    return {"color": PALETTE[k % len(PALETTE)], "ls": STYLES[(k // len(PALETTE)) % len(STYLES)]}


def _wrapped(title: str, width_in: float, fontsize: float) -> str:
    """The title in lines that fit the figure's width (about 0.55 em per character)."""
    return "\n".join(textwrap.wrap(title, max(20, int(width_in * 72 / (0.55 * fontsize))))) or title


def _outside_legend(fig, ax, handles, labels, right_in: float) -> None:
    """A legend in the right margin of the figure (outside the axes), one column."""
    w = fig.get_size_inches()[0]
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1 - right_in / w + 0.01, 0.5), fontsize=7,
               frameon=False)


def _figure(*args, **kw):
    """(fig, axes) like pyplot.subplots, on a figure of its own."""
    layout = kw.pop("layout", None)
    fig = Figure(figsize=kw.pop("figsize", None), layout=layout)
    return fig, fig.subplots(*args, **kw)


def _margins(fig, left=0.85, right=0.2, bottom=0.6, top=0.45, hspace=None, wspace=None) -> None:
    """Fixed margins in inches (a layout that costs nothing: tight and constrained layouts measure every text,
    which took a third of a figure's time)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h, hspace=hspace,
                        wspace=wspace)


# PNGs at zlib level 1 (Pillow's default is 6): the same pixels, 10-18 % less CPU per figure, files 16 % larger
PNG_OPTIONS = {"compress_level": 1}


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png", pil_kwargs=PNG_OPTIONS)
    return path


def _marks(ax, marks: dict, which):
    """Vertical lines at the flutter and divergence speeds (``marks``: {'flutter': V or None, ...})."""
    for key, style in (("flutter", "r--"), ("divergence", "k:")):
        V = marks.get(key)
        if V is not None:
            ax.axvline(V, color=style[0], ls=style[1:], lw=1, label=f"{key} {V:.2f} m/s" if which == 0 else None)


def _zeta(m: dict) -> np.ndarray:
    lam = np.asarray(m["re"], float) + 1j * np.asarray(m["im"], float)
    return -lam.real / np.maximum(np.abs(lam), 1e-12)


LEGEND_IN = 2.6  # inches of right margin for the legend


def damping_frequency_figure(sweep: dict, marks: dict, title: str) -> Figure:
    """Damping ratio and frequency vs speed of the tracked modes of a p or p-k sweep (a sweeps entry): the
    plotted modes (module docstring) in their own styles, the others grey."""
    V = np.asarray(sweep["speeds"])
    fig, axes = _figure(2, 1, figsize=(10, 7), sharex=True)
    modes = sweep["modes"]
    plotted, others = plotted_modes(modes, _zeta)
    for i in others:
        m = modes[i]
        axes[0].plot(V, _zeta(m), lw=0.6, color=OTHERS, zorder=1)
        axes[1].plot(V, np.abs(np.asarray(m["im"], float)), lw=0.6, color=OTHERS, zorder=1)
    handles, labels = [], []
    zs, fs = [], []
    for k, i in enumerate(plotted):
        m = modes[i]
        z, f = _zeta(m), np.abs(np.asarray(m["im"], float))
        (line,) = axes[0].plot(V, z, lw=1.3, zorder=3, **_style(k))
        axes[1].plot(V, f, lw=1.3, zorder=3, **_style(k))
        handles.append(line)
        labels.append(m["name"])
        zs.append(z)
        fs.append(f)
    if others:
        (grey,) = axes[0].plot([], [], lw=0.6, color=OTHERS)
        handles.append(grey)
        labels.append(f"{len(others)} other modes")
    for i, ax in enumerate(axes):
        ax.axhline(0.0, color="0.5", lw=0.6) if i == 0 else None
        _marks(ax, marks, i)
        ax.grid(alpha=0.3)
    if fs:
        fmax = max(float(np.nanmax(f)) for f in fs)
        axes[1].set_ylim(0.0, 1.08 * fmax if fmax > 0 else 1.0)
        lo = min(float(np.nanmin(z)) for z in zs)
        hi = max(float(np.nanmax(z)) for z in zs)
        lo, hi = min(lo, -0.02), max(hi, 0.05)
        pad = 0.05 * (hi - lo)
        axes[0].set_ylim(max(lo - pad, -1.05), min(hi + pad, 1.05))
    axes[0].set_ylabel("damping ratio  -Re/|p|")
    axes[1].set_ylabel("frequency |Im p| (rad/s)")
    axes[1].set_xlabel("speed (m/s)")
    for key in ("flutter", "divergence"):  # the marks' legend entries
        for line in axes[0].get_lines():
            if line.get_label().startswith(key):
                handles.append(line)
                labels.append(line.get_label())
    text = _wrapped(title, 10 - LEGEND_IN, 10)
    axes[0].set_title(text, fontsize=10)
    _outside_legend(fig, axes[0], handles, labels, LEGEND_IN)
    _margins(fig, right=LEGEND_IN, top=0.45 + 0.17 * text.count("\n"), hspace=0.08)
    return fig


def damping_frequency_plot(sweep: dict, marks: dict, title: str, path: Path) -> Path:
    return _save(damping_frequency_figure(sweep, marks, title), path)


def vg_figure(sweep: dict, marks: dict, title: str) -> Figure:
    """Four panels as in Ramaiah's V-g study: g vs V, frequency ratio vs V, k vs V, frequency (Hz) vs V; the
    plotted modes (module docstring, damping ratio g / 2) in their own styles, the others grey."""
    k = np.asarray(sweep["k"])
    w_ref = sweep["omega_ref"]
    fig, ax = _figure(2, 2, figsize=(12.5, 7.5), sharex=True)
    modes = sweep["modes"]
    plotted, others = plotted_modes(modes, lambda m: 0.5 * np.asarray(m["g"], float))
    handles, labels = [], []
    for rank, i in enumerate([*plotted, *others]):
        m = modes[i]
        V, g, om = (np.asarray(m[key], dtype=float) for key in ("V", "g", "omega"))
        style = _style(rank) if rank < len(plotted) else {"color": OTHERS}
        lw = 1.2 if rank < len(plotted) else 0.6
        (line,) = ax[0, 0].plot(V, g, lw=lw, **style)
        ax[0, 1].plot(V, om / w_ref, lw=lw, **style)
        ax[1, 0].plot(V, k, lw=lw, **style)
        ax[1, 1].plot(V, om / (2 * np.pi), lw=lw, **style)
        if rank < len(plotted):
            handles.append(line)
            labels.append(m["name"])
        elif rank == len(plotted):
            handles.append(line)
            labels.append(f"{len(others)} other modes")
    ax[0, 0].axhline(0.0, color="0.5", lw=0.6)
    names = ["damping g", "frequency ratio omega/omega_1", "reduced frequency k", "frequency (Hz)"]
    for i, a in enumerate(ax.flat):
        a.set_ylabel(names[i])
        a.grid(alpha=0.3)
        _marks(a, marks, i)
    ax[0, 0].set_ylim(-1.0, 0.5)
    if plotted:
        top = max(np.nanmax(np.asarray(modes[i]["omega"], float)) for i in plotted)
        ax[0, 1].set_ylim(0.0, 1.08 * top / w_ref)
        ax[1, 1].set_ylim(0.0, 1.08 * top / (2 * np.pi))
    fig_v = [m["V"] for m in modes]
    vmax = np.nanmax([np.nanmax(np.asarray(v, float)) for v in fig_v])
    fl = marks.get("flutter")
    ax[1, 0].set_xlim(0, min(vmax, 2.5 * fl) if fl else vmax)
    ax[1, 0].set_xlabel("speed (m/s)")
    ax[1, 1].set_xlabel("speed (m/s)")
    for line in ax[0, 0].get_lines():
        if line.get_label().startswith(("flutter", "divergence")):
            handles.append(line)
            labels.append(line.get_label())
    text = _wrapped(title, 12.5 - LEGEND_IN, 10)
    fig.suptitle(text, fontsize=10)
    _outside_legend(fig, ax[0, 0], handles, labels, LEGEND_IN)
    _margins(fig, right=LEGEND_IN, top=0.5 + 0.17 * text.count("\n"), hspace=0.1, wspace=0.28)
    return fig


def vg_plot(sweep: dict, marks: dict, title: str, path: Path) -> Path:
    return _save(vg_figure(sweep, marks, title), path)


def correction_plot(entry: dict, title: str, path: Path) -> Path:
    """Potential divergence and flutter curves (fc, or the doublet lattice's fixed Mach number, vs lowest unstable
    speed) with the correction curve of the altitude (the flight's fc, or its Mach number V / a), as Tuzcu 2008
    Figs. 4-9."""
    fig, ax = _figure(figsize=(7.5, 5))
    key = "mach" if entry.get("mach") is not None else "fc"
    fc = np.asarray(entry[key])
    for kind, style in (("flutter", "o-"), ("divergence", "s--")):
        V = np.array([np.nan if v is None else v for v in entry[f"potential_{kind}_m_s"]], dtype=float)
        if np.isfinite(V).any():
            ax.plot(V, fc, style, ms=4, label=f"potential {kind} curve")
        hit = entry.get(f"{kind}_intersection") or {}
        if hit.get("speed_m_s") is not None:
            ax.plot(hit["speed_m_s"], hit[key], "k*", ms=12)
            ax.annotate(f"{kind} {hit['speed_m_s']:.1f} m/s", (hit["speed_m_s"], hit[key]), xytext=(6, 6),
                        textcoords="offset points", fontsize=8)
    cV = np.asarray(entry["correction_speed_m_s"], float)
    cf = np.array([np.nan if v is None else v for v in entry[f"correction_{key}"]], dtype=float)
    curve = "correction curve" if key == "fc" else "flight Mach number V / a"
    ax.plot(cV, cf, "r-", lw=2, label=f"{curve}, h = {entry['altitude_m']:g} m")
    ax.set_xlabel("speed (m/s)")
    ax.set_ylabel("compressibility correction factor fc" if key == "fc" else "Mach number (fixed in the lattice)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    _margins(fig, left=0.7)
    return _save(fig, path)


def time_history_plot(history, title: str, path: Path, outputs=None) -> Path:
    """Main time histories: load factor, wing root bending, tip deflections, angles, altitude, inputs;
    ``outputs``: what each output column is (flexsim.linear.model.Output)."""
    t = history.t
    fig, ax = _figure(3, 2, figsize=(11, 8), sharex=True)
    ax[0, 0].plot(t, history.output("load_factor"))
    ax[0, 0].set_ylabel("load factor")
    for j, o in enumerate(outputs or []):
        if o.quantity == "root_bending" and o.component_kind == "wing":
            ax[0, 1].plot(t, history.y[:, j] / 1e3, label=o.component)
        if o.quantity == "tip_deflection" and o.component_kind in ("wing", "htail", "vtail"):
            ax[1, 0].plot(t, history.y[:, j], label=o.component)
    ax[0, 1].set_ylabel("root bending (kN m)")
    ax[1, 0].set_ylabel("tip deflection (m)")
    ax[1, 1].plot(t, np.degrees(history.output("alpha")), label="alpha")
    ax[1, 1].plot(t, np.degrees(history.output("beta")), label="beta")
    ax[1, 1].set_ylabel("angle (deg)")
    ax[2, 0].plot(t, history.output("altitude"))
    ax[2, 0].set_ylabel("altitude (m)")
    for j, n in enumerate(history.control_names):
        ax[2, 1].plot(t, history.u[:, j] if n == "throttle" else np.degrees(history.u[:, j]), label=n)
    for j, n in enumerate(("wind N", "wind E", "wind D")):
        if np.any(history.wind[:, j]):
            ax[2, 1].plot(t, history.wind[:, j], "--", label=f"{n} (m/s)")
    ax[2, 1].set_ylabel("inputs (deg, throttle, m/s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    for a in ax[2]:
        a.set_xlabel("time (s)")
    status = "" if history.complete else f"  [INCOMPLETE: {history.message}]"
    model = "" if history.model in title else f" ({history.model})"  # the condition said once
    fig.suptitle(_wrapped(f"{title}{model}{status}", 11, 10), fontsize=10)
    _margins(fig, top=0.5, hspace=0.12, wspace=0.25)
    return _save(fig, path)


def study_plot(study: dict, title: str, path: Path) -> Path | None:
    """Flutter (and divergence) speed over a parameter study: lines for one parameter, a contour map for two.
    V/V_DC is shown instead of the speed where the entries carry it."""
    params = study["parameters"]
    if len(params) not in (1, 2):
        return None
    series: dict = {}
    for p in study["points"]:
        for e in p["flutter"]:
            key = (e.get("step"), e["aero"], e["method"])
            val = e.get("V_over_VDC") if e.get("V_over_VDC") is not None else e["speed_m_s"]
            series.setdefault(key, {})[p["index"]] = np.nan if val is None else val
    if not series:
        return None
    normalized = any(e.get("V_over_VDC") is not None for p in study["points"] for e in p["flutter"])
    ylabel = "flutter speed / V_DC" if normalized else "flutter speed (m/s)"
    grid_vals = np.array(study["grid"], dtype=float)
    if len(params) == 1:
        fig, ax = _figure(figsize=(7.5, 5))
        x = grid_vals[:, 0]
        for (step, aero, method), vals in sorted(series.items(), key=lambda kv: str(kv[0])):
            y = np.array([vals.get(i, np.nan) for i in range(len(x))])
            ax.plot(x, y, "o-", label=f"{step} {aero} {method}")
        ax.set_xlabel(params[0]["name"])
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    else:
        keys = sorted(series, key=str)
        fig, axes = _figure(1, len(keys), figsize=(6.5 * len(keys), 5), squeeze=False)
        n0, n1 = len(params[0]["values"]), len(params[1]["values"])
        for ax, key in zip(axes[0], keys):
            Z = np.array([series[key].get(i, np.nan) for i in range(n0 * n1)]).reshape(n0, n1)
            cs = ax.contourf(params[1]["values"], params[0]["values"], Z, levels=12, cmap="viridis")
            fig.colorbar(cs, ax=ax, label=ylabel)
            ax.plot(np.repeat(params[1]["values"], n0), np.tile(params[0]["values"], n1), "k.", ms=3)
            ax.set_xlabel(params[1]["name"])
            ax.set_ylabel(params[0]["name"])
            ax.set_title(f"{key[0]} {key[1]} {key[2]}", fontsize=9)
    fig.suptitle(title, fontsize=10)
    _margins(fig, top=0.5, wspace=0.3)
    return _save(fig, path)


def root_locus_figure(sweep: dict, title: str) -> Figure:
    """Roots of the tracked modes in the complex plane (Steele 1982 Figs. 3-7): the plotted modes (module
    docstring) as lines in their own styles with markers coloured by speed, named in the legend; the others grey;
    the axes span the plotted modes."""
    V = np.asarray(sweep["speeds"], float)
    fig, ax = _figure(figsize=(10, 6.5))
    modes = sweep["modes"]
    plotted, others = plotted_modes(modes, _zeta)
    for i in others:
        ax.plot(modes[i]["re"], modes[i]["im"], "-", color=OTHERS, lw=0.6, zorder=1)
    handles, labels = [], []
    sc = None
    re_all, im_all = [], []
    for k, i in enumerate(plotted):
        re, im = np.asarray(modes[i]["re"], float), np.asarray(modes[i]["im"], float)
        (line,) = ax.plot(re, im, lw=1.2, zorder=2, **_style(k))
        sc = ax.scatter(re, im, c=V, s=9, cmap="plasma", vmin=V.min(), vmax=max(V.max(), V.min() + 1e-9), zorder=3)
        ax.plot(re[0], im[0], "o", mfc="none", color=_style(k)["color"], ms=6, zorder=4)  # the first speed
        handles.append(line)
        labels.append(modes[i]["name"])
        re_all.append(re)
        im_all.append(im)
    if others:
        (grey,) = ax.plot([], [], color=OTHERS, lw=0.6)
        handles.append(grey)
        labels.append(f"{len(others)} other modes")
    ax.axvline(0.0, color="k", lw=0.8)
    if re_all:
        re_c, im_c = np.concatenate(re_all), np.concatenate(im_all)
        x0, x1 = min(np.nanmin(re_c), 0.0), max(np.nanmax(re_c), 0.0)
        y0, y1 = min(np.nanmin(im_c), 0.0), max(np.nanmax(im_c), 0.0)
        ax.set_xlim(x0 - 0.05 * (x1 - x0 or 1.0), x1 + 0.05 * (x1 - x0 or 1.0))
        ax.set_ylim(y0 - 0.03 * (y1 - y0 or 1.0), y1 + 0.05 * (y1 - y0 or 1.0))
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="speed (m/s)", pad=0.02)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    text = _wrapped(title, 10 - LEGEND_IN - 1.0, 9)
    ax.set_title(text, fontsize=9)
    ax.grid(alpha=0.3)
    _outside_legend(fig, ax, handles, labels, LEGEND_IN)
    _margins(fig, right=LEGEND_IN, top=0.45 + 0.15 * text.count("\n"))
    return fig


def root_locus_plot(sweep: dict, title: str, path: Path) -> Path:
    return _save(root_locus_figure(sweep, title), path)


def eigenvalue_map(entries: list[dict], title: str, path: Path) -> Path:
    """Eigenvalues of one view at several flight conditions, coloured by Mach number (Tuzcu 2008 Fig. 3);
    aerodynamic lag roots and overdamped structural roots left out; the right panel enlarges the neighbourhood
    of the origin."""
    fig, axes = _figure(1, 2, figsize=(11, 5))
    mach = np.array([e["mach"] for e in entries])
    pts = [(m["re"], m["im"], e["mach"]) for e in entries for m in e["modes"]
           if m["kind"] != "lag" and not m.get("overdamped_structural")]
    re, im, c = (np.array(v) for v in zip(*pts)) if pts else (np.zeros(0),) * 3
    mag = np.abs(re + 1j * im)
    slow_limit = min(1.0, 0.1 * mag.max(initial=1.0))
    slow = mag < slow_limit
    for ax, sel, sub in ((axes[0], np.ones_like(slow), "all roots"), (axes[1], slow, f"|lambda| < {slow_limit:.3g} (phugoid, spiral, zero roots)")):
        sc = ax.scatter(re[sel], im[sel], c=c[sel], s=14, cmap="viridis", vmin=mach.min(), vmax=max(mach.max(),
                        mach.min() + 1e-6))
        ax.axvline(0.0, color="k", lw=0.8)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("real part (1/s)")
        ax.set_ylabel("imaginary part (rad/s)")
        ax.set_title(sub, fontsize=9)
        ax.grid(alpha=0.3)
    fig.colorbar(sc, ax=axes, label="Mach number")
    fig.suptitle(title, fontsize=9)
    _margins(fig, right=0.1, top=0.5, wspace=0.25)
    return _save(fig, path)


def mode_shape_plot(shape: dict, title: str, path: Path) -> Path:
    """Flap, chordwise and twist deflection of every component along its span (real part in the phase of
    the largest flap deflection, which is 1) for a flutter or divergence mode."""
    fig, axes = _figure(1, 3, figsize=(12, 4))
    body = shape.get("_body")
    if body:  # rigid-body participation of the mode (body-freedom flutter), per unit largest flap
        title += "\nbody per unit flap: " + ", ".join(f"{k} {m:.3g} at {ph:+.0f} deg" for k, (m, ph) in body.items()
                                                        if m > 0)
    for name, v in shape.items():
        if name == "_body":
            continue
        s = np.asarray(v["s"])
        x = s / s[-1] if s[-1] > 0 else s
        for ax, key in zip(axes, ("flap", "chord", "twist")):
            ax.plot(x, v[key], label=name, ls="--" if "left" in name else "-")  # mirrored halves overlap
    for ax, lab in zip(axes, ("flap deflection (normalized)", "chordwise deflection (normalized)",
                              "twist (rad per unit flap)")):
        ax.set_xlabel("s / L")
        ax.set_ylabel(lab)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    _margins(fig, top=0.45 + 0.15 * title.count("\n"), wspace=0.3)
    return _save(fig, path)
