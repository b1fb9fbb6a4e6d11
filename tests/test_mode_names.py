"""Modes named from their eigenvectors, never from their rank (flexsim/stability/modes.py), on an exact-beam
aircraft with stiffness-proportional damping: the HALE aircraft (aircraft/hale_aircraft.toml) with 4-element
exact wings and damping_ratio 0.05, trimmed at 25 m/s, 20 km (quasi-steady strips). D = (2 zeta / omega_1) K
makes the wings' element modes overdamped: each splits into a fast root near -2 zeta omega^2 / omega_1 (down
to -2e5 /s here) and a slow one at or above omega_1 / (2 zeta) (the cluster near -22 /s); before, the largest of
them was named 'roll subsidence' (kind rigid) and the real roll subsidence 'lateral aperiodic 1'. Over 60 s:
the module builds one exact-beam aircraft and trims it five times (measured 25 s with the model's functions in
the cache on a quiet machine, 80 s without; 90-140 s at a load of 4-8), the least an exact-beam aircraft with
more than 40 modes costs."""

import numpy as np
import pytest

import flexsim
from flexsim.equilibrium import FlightCondition, TrimSolver
from flexsim.stability.eigen import eigen
from flexsim.stability.modes import classify


RHO = float(flexsim.atmosphere.density(20000.0))


@pytest.fixture(scope="module")
def hale_model(root):
    over = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
            for k, v in (("n_elements", 4), ("damping_ratio", 0.05))}
    spec = flexsim.load_aircraft(root / "aircraft" / "hale_aircraft.toml", over)
    return flexsim.build_model(spec, "qs")


@pytest.fixture(scope="module")
def hale(hale_model):
    model = hale_model
    tr = TrimSolver(model, "flexible").solve(FlightCondition("level", 25.0, RHO, altitude=20000.0))
    assert tr.converged
    e = eigen(flexsim.linearize(model, tr, "UA", outputs=False, winds=False))  # the roots and vectors only
    omega1 = next(cs.omega1 for cs in model.structures if cs.component.name == "wing_right")
    return e, classify(e), omega1


def _roll_momentum_share(e, j) -> float:
    """h_x^2 / (M_pp 2T): the root's angular momentum about the body x axis (row p of M nu) against what a rigid
    roll of its kinetic energy T would carry; 1 for a rigid roll, 0 for a free vibration."""
    lin = e.linear
    lay = lin.layout
    M = lin.point.mass_matrix
    nu = e.full_vectors(j)[lay.velocities]
    ip = list(lay.names[i] for i in lay.velocities).index("p")
    h = (M @ nu)[ip]
    return float(abs(h) ** 2 / (M[ip, ip] * np.real(nu.conj() @ M @ nu)))


def test_roll_subsidence_is_the_root_with_the_rolling_eigenvector(hale):
    e, modes, _ = hale
    roll = [j for j, m in enumerate(modes) if m.name == "roll subsidence"]
    assert len(roll) == 1
    j = roll[0]
    lam = e.values[j]
    assert lam.imag == 0 and -20.0 < lam.real < -5.0  # measured -11.91 /s (before: named 'lateral aperiodic 1')
    moving = np.abs(e.values) > 1e-6  # not the position and heading eigenvalues (no motion)
    share = [_roll_momentum_share(e, k) if moving[k] else 0.0 for k in range(e.values.size)]
    assert int(np.argmax(share)) == j and share[j] > 0.8  # measured 0.857 (the flexible wings lag the body)


def test_flight_modes_once_each_and_overdamped_roots_structural(hale):
    e, modes, omega1 = hale
    names = [m.name for m, z in zip(modes, e.values) if z.imag >= 0]
    for name in ("phugoid", "Dutch roll", "roll subsidence", "spiral"):
        assert names.count(name) == 1, name
    rigid = [z for m, z in zip(modes, e.values) if m.kind == "rigid"]
    assert max(abs(z) for z in rigid) < 15.0  # every flight mode within the aircraft's rates
    fast = [m for m, z in zip(modes, e.values) if z.imag == 0 and abs(z) > 100.0]
    assert len(fast) >= 15 and all(m.overdamped_structural and m.component == "wing" for m in fast)
    assert all(m.to_json()["overdamped_structural"] for m in fast)
    # the slow roots of the element modes lie at or above omega_1 / (2 zeta) (omega_1 the wing's lowest clamped
    # frequency): none is slower
    structural = [abs(z) for m, z in zip(modes, e.values) if m.overdamped_structural]
    assert min(structural) >= 0.95 * omega1 / (2 * 0.05)


def test_sweep_figures_read_at_many_modes(hale_model, tmp_path):
    """A p-method sweep of the free aircraft (UA, trims at 24-30 m/s; 60-120 s at load 2-8: four trims of the
    exact wings) has more than 40 tracked modes, element roots down to -2e5 /s among them: its figures plot at most MAX_PLOTTED modes in distinct colours (one legend
    entry more for the rest), keep the overdamped structural roots out of the legend and the axes (frequency axis
    to the plotted modes, root locus within a few hundred 1/s), and put the legend outside the axes."""
    from flexsim.equilibrium import TrimContinuation
    from flexsim.output import plots
    from flexsim.stability.flutter import p_method

    cont = TrimContinuation(TrimSolver(hale_model, "flexible"))
    fam = flexsim.linear_family(hale_model, lambda V: cont(FlightCondition("level", V, RHO, altitude=20000.0)), "UA")
    res = p_method(fam, np.linspace(24.0, 30.0, 4), aero="QS")
    modes = [{"name": b.mode.name, "re": b.re.tolist(), "im": b.im.tolist(),
              **({"overdamped_structural": True} if b.mode.overdamped_structural else {})} for b in res.branches]
    sweep = {"speeds": res.speeds.tolist(), "modes": modes}
    structural = [m for m in modes if m.get("overdamped_structural")]
    assert len(modes) >= 40 and len(structural) >= 15
    plotted, others = plots.plotted_modes(modes, plots._zeta)
    assert len(plotted) == plots.MAX_PLOTTED and not {id(modes[i]) for i in plotted + others} & set(map(id, structural))
    fig = plots.damping_frequency_figure(sweep, {"flutter": None, "divergence": None}, "HALE " * 40)
    legend = fig.legends[0]
    texts = [t.get_text() for t in legend.get_texts()]
    assert len(texts) == plots.MAX_PLOTTED + 1 and texts[-1] == f"{len(others)} other modes"
    assert not {m["name"] for m in structural} & set(texts[:-1])
    colours = [h.get_color() for h in legend.legend_handles[:-1]]
    assert len(set(colours)) == len(colours)
    top = max(np.abs(modes[i]["im"]).max() for i in plotted)
    assert fig.axes[1].get_ylim()[1] == pytest.approx(1.08 * top) and top < 100.0
    ax_box = fig.axes[0].get_position()
    fig.canvas.draw()
    leg_box = legend.get_window_extent().transformed(fig.transFigure.inverted())
    assert leg_box.x0 >= ax_box.x1  # outside the axes
    assert fig.axes[0].get_title().count("\n") >= 2  # a long title wraps
    locus = plots.root_locus_figure(sweep, "HALE")
    assert locus.axes[0].get_xlim()[0] > -500.0  # not stretched to the element roots (-2e5 /s)
    plots._save(fig, tmp_path / "damping.png")
    plots._save(locus, tmp_path / "locus.png")
