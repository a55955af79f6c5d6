"""The look test: every figure kind the tool draws, rendered on small runs and
checked on matplotlib's objects — labels with units, no raw keys, legends in
words and outside the data, every line's data inside its axes, plain ticks on
log axes, one colour per controller, diverged runs marked and explained."""

import re

import numpy as np
import pytest

from fsmrac_cli import plotting
from fsmrac_cli.plotting import controller_color, plot_result, recording
from fsmrac_cli.running import simulate
from fsmrac_cli.storage import read_result, write_result
from fsmrac_cli.sweep.plots import plot_sweep
from fsmrac_cli.sweep.spec import Axis

from conftest import make

FS = "FS-MRAC (σ leakage)"
UNITS = re.compile(r"\((1|deg|rad|rad/s|Hz|ms|s|dB|dB re 1 s²|rad per unit of β)\)")
#: axis labels of categories or dimensionless ratios, in the figures that have them
UNITLESS = ("controller", "gust shape", "reference roll angle per unit command", "disturbance severity")


def _outside_math(text: str) -> str:
    return re.sub(r"\$[^$]*\$", "", text)


def _data_axes(fig):
    return [ax for ax in fig.axes if not hasattr(ax, "_colorbar") and ax.get_visible()]


def _legend_texts(fig) -> list[str]:
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    return [t.get_text() for legend in legends for t in legend.get_texts()]


def look(fig, unitless: tuple = ()) -> dict:
    """Check one figure; return its labels and legend entries for specific asserts.
    ``unitless``: axis labels that are categories or dimensionless (no units)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)  # a saved figure is closed: give it a canvas again
    canvas.draw()
    renderer = canvas.get_renderer()
    axes = _data_axes(fig)
    assert axes, "no axes"
    report = {"xlabels": [], "ylabels": [], "legend": _legend_texts(fig), "titles": []}
    for ax in axes:
        ylabel, xlabel = ax.get_ylabel(), ax.get_xlabel()
        report["ylabels"].append(ylabel)
        report["xlabels"].append(xlabel)
        report["titles"].append(ax.get_title())
        shares_y = any(other is not ax and other.get_ylabel() and ax.get_shared_y_axes().joined(ax, other)
                       for other in axes)
        assert ylabel or shares_y, f"axes without a y label (and no labelled shared y) in {report}"
        shares_x = any(other is not ax and other.get_xlabel() and ax.get_shared_x_axes().joined(ax, other)
                       for other in axes)
        assert xlabel or shares_x, f"axes without an x label (and no labelled shared x) in {report}"
        for label in (xlabel, ylabel):
            if label:
                assert label in unitless or UNITS.search(label), f"no units in {label!r}"
                plain = _outside_math(label)
                assert "_" not in plain and not re.search(r"[a-z]\.[a-z]", plain), f"raw key in {label!r}"
        # every line's data inside the axes' limits
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        for line in ax.get_lines():
            in_x, in_y = line.get_transform().contains_branch_seperately(ax.transData)
            x, y = np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float)
            finite = np.isfinite(x) & np.isfinite(y)
            tol_x, tol_y = 1e-9 * max(abs(x0), abs(x1), 1.0), 1e-9 * max(abs(y0), abs(y1), 1.0)
            if in_x and finite.any():
                assert x[finite].min() >= x0 - tol_x and x[finite].max() <= x1 + tol_x, (line.get_label(), (x0, x1))
            if in_y and finite.any():
                assert y[finite].min() >= y0 - tol_y and y[finite].max() <= y1 + tol_y, (line.get_label(), (y0, y1))
        for collection in ax.collections:  # bands
            for path in collection.get_paths():
                v = path.vertices[np.all(np.isfinite(path.vertices), axis=1)]
                if len(v):
                    assert v[:, 1].min() >= y0 - 1e-9 * abs(y0) and v[:, 1].max() <= y1 + 1e-9 * abs(y1)
        # tick labels never run into each other
        for axis in (ax.xaxis, ax.yaxis):
            low, high = sorted(axis.get_view_interval())
            boxes_ = [t.label1.get_window_extent(renderer) for t in axis.get_major_ticks() + axis.get_minor_ticks()
                      if t.label1.get_visible() and t.label1.get_text() and low <= t.get_loc() <= high]
            for i, a in enumerate(boxes_):
                for b in boxes_[i + 1:]:
                    overlap = min(a.x1, b.x1) - max(a.x0, b.x0), min(a.y1, b.y1) - max(a.y0, b.y0)
                    assert min(overlap) <= 0.5, f"tick labels overlap on {ax.get_xlabel() or ax.get_ylabel()!r}"
        # plain tick labels on log axes
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            if scale == "log":
                low, high = sorted(axis.get_view_interval())
                ticks = axis.get_major_ticks() + axis.get_minor_ticks()
                texts = [t.label1.get_text() for t in ticks
                         if t.label1.get_visible() and t.label1.get_text() and low <= t.get_loc() <= high]
                assert texts or axis is ax.xaxis and not xlabel, "log axis without tick labels"
                assert not any("10^" in t or "times" in t or "$" in t for t in texts), texts
    for text in report["legend"]:
        assert text.strip(), "empty legend entry"
        plain = _outside_math(text)
        assert "leakage=" not in plain and "controller=" not in plain and not re.search(r"[a-z]\.[a-z]", plain), text
    # legends outside the data
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    boxes = [ax.get_window_extent(renderer) for ax in axes]
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for frame in boxes:
            overlap = min(box.x1, frame.x1) - max(box.x0, frame.x0), min(box.y1, frame.y1) - max(box.y0, frame.y0)
            assert min(overlap) <= 1.0, f"legend over the data: {[t.get_text() for t in legend.get_texts()]}"
    return report


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    directory = tmp_path_factory.mktemp("figs")
    out = {}
    for name, controller in (("fs", {"kind": "fsmrac", "leakage": "sigma"}), ("mfc", {"kind": "mfc"}),
                             ("mrac", {"kind": "mrac"}), ("as_written", {"kind": "fsmrac", "leakage": "gamma_sigma"})):
        # the as-written run is let grow until |roll angle| passes 180 deg (no aileron/rate bound)
        result = simulate(make(name=name, duration=4.0, controller=controller,
                               command={"kind": "step_sequence", "amplitude_deg": 5.0, "period": 4.0},
                               simulation={"max_aileron_deg": 1e12, "max_roll_rate_deg_s": 1e12}))
        out[name] = (result, write_result(result, directory / f"{name}.h5"))
    assert out["as_written"][0].status == "diverged" and out["fs"][0].ok
    return directory, out


def _by_name(figures, suffix):
    return next(fig for path, fig in figures if path.name.endswith(suffix))


def test_run_figures(runs):
    directory, out = runs
    with recording() as figures:
        paths = plot_result(out["fs"][0], directory, "fs")
    assert [p.name for p in paths] == [f"fs_{k}.png" for k in ("roll_angle", "tracking_error", "aileron",
                                                                "disturbance", "weights")]
    for _, fig in figures:
        report = look(fig)
        assert FS in fig._suptitle.get_text()
    roll = look(_by_name(figures, "roll_angle.png"))
    assert roll["legend"] == ["command r", "reference model $φ_{r}$", f"plant φ ({FS})"]
    ax = _data_axes(_by_name(figures, "roll_angle.png"))[0]
    command, _, plant = ax.get_lines()[:3]
    # the step sequence's next period begins at the final sample: not drawn as a jump there
    assert command.get_xdata()[-1] < 4.0 and np.all(np.abs(command.get_ydata()[-5:]) == pytest.approx(5.0))
    assert plant.get_color() == controller_color(FS)
    assert ax.get_xlim() == (0.0, 4.0)

    disturbance = _by_name(figures, "disturbance.png")
    top, bottom = _data_axes(disturbance)
    estimate, true = top.get_lines()[:2]
    assert "estimate" in estimate.get_label() and "true" in true.get_label()
    # both visible: the estimate wide and light underneath, the truth thin on top
    assert estimate.get_linewidth() > 2 * true.get_linewidth() and estimate.get_alpha() < 1
    assert top.get_lines().index(true) > top.get_lines().index(estimate)
    assert bottom.get_ylabel() == "difference (deg)"
    np.testing.assert_allclose(bottom.get_lines()[0].get_ydata(), estimate.get_ydata() - true.get_ydata())

    weights = look(_by_name(figures, "weights.png"))
    assert len(weights["ylabels"]) == 4
    assert "bias" in weights["ylabels"][0] and "cos" in weights["ylabels"][1] and "sin" in weights["ylabels"][2]
    assert weights["ylabels"][3] == "norm ‖W‖ (rad)"
    assert weights["legend"] == ["1", "cos1", "cos10", "sin1", "sin10", "‖W‖"]


def test_state_basis_weights_and_mfc_figures(runs):
    directory, out = runs
    with recording() as figures:
        plot_result(out["mrac"][0], directory, "mrac")
        plot_result(out["mfc"][0], directory, "mfc")
    for _, fig in figures:
        look(fig)
    assert len(figures) == 9  # MFC adapts nothing: no weights figure
    mrac = look(_by_name(figures, "mrac_weights.png"))
    assert "state basis" in mrac["ylabels"][0] and mrac["legend"][:5] == ["phi", "p", "|phi| p", "|p| p", "p^3"]
    assert len(_data_axes(_by_name(figures, "mfc_disturbance.png"))) == 1


def test_diverged_run_figures_mark_the_divergence(runs):
    directory, out = runs
    result = out["as_written"][0]
    with recording() as figures:
        plot_result(result, directory, "as_written")
    for _, fig in figures:
        report = look(fig)
        assert f"diverged at {result.diverged_at:.3f} s" in " ".join(report["legend"])


def test_comparison_clips_a_diverged_run(runs):
    directory, out = runs
    files = [read_result(out[name][1]) for name in ("mfc", "mrac", "fs", "as_written")]
    labels = [f"{f['attrs']['name']}: {f['attrs']['controller_label']}" for f in files]
    with recording() as figures:
        plotting.compare_runs(files, labels, directory / "cmp.png", "comparison", zoom=((1.0, 3.0), (-6.0, 6.0)))
    (_, fig), = figures
    report = look(fig)
    main, zoom = _data_axes(fig)
    assert main.get_ylim()[1] < 10.0  # from the runs that stayed bounded (|command| = 5 deg)
    diverged = [t for t in report["legend"] if "diverged at" in t]
    assert diverged == [f"as_written: FS-MRAC (γσ leakage): diverged at {out['as_written'][0].diverged_at:.2f} s"]
    assert any("leaves the plot" in t for t in report["legend"])
    colors = {line.get_label(): line.get_color() for line in main.get_lines()}
    assert colors[f"fs: {FS}"] == controller_color(FS)
    assert len({colors[label] for label in labels[:3]}) == 3
    assert zoom.get_xlim() == (1.0, 3.0) and zoom.get_ylim() == (-6.0, 6.0)


def _rows(n_seeds: int, diverge: bool = True):
    """Synthetic sweep rows: actuator.omega x sample_time x controller x seeds."""
    rng = np.random.default_rng(0)
    rows = []
    for omega in (12.57, 50.27, 125.66, 628.3):
        for sample_time in (1e-4, 1e-3, 1e-2):
            for controller, words in (({"kind": "mfc"}, "MFC"), ({"kind": "fsmrac", "leakage": "sigma"}, FS)):
                for seed in range(n_seeds):
                    bad = diverge and words == "MFC" and sample_time > 1e-3
                    rows.append({
                        "point": {"actuator.omega": omega, "sample_time": sample_time, "controller": controller},
                        "labels": {"actuator.omega": f"{omega:g}", "sample_time": f"{sample_time:g}",
                                   "controller": controller["kind"] + ("(leakage=sigma)" if "leakage" in controller else "")},
                        "words": {"controller": words}, "seed": seed,
                        "status": "diverged" if bad else "ok",
                        "rms_error_deg": float(0.02 * (1 + 10 * sample_time / 1e-2) * (1 + rng.random())),
                    })
    axes = [Axis("actuator.omega", (12.57, 50.27, 125.66, 628.3)), Axis("sample_time", (1e-4, 1e-3, 1e-2)),
            Axis("controller", ({"kind": "mfc"}, {"kind": "fsmrac", "leakage": "sigma"}))]
    return rows, axes


def test_sweep_figures(tmp_path):
    rows, axes = _rows(2)
    with recording() as figures:
        paths = plot_sweep(rows, axes, tmp_path, scenario=make())
    assert sorted(p.name for p in paths) == ["map_actuator_omega_sample_time.png", "rms_error_deg_vs_actuator_omega.png",
                                             "rms_error_deg_vs_sample_time.png"]
    reports = {path.name: look(fig) for path, fig in figures}
    omega = reports["rms_error_deg_vs_actuator_omega.png"]
    assert omega["xlabels"] == ["actuator $ω_{c}$ (rad/s)"] and omega["ylabels"] == ["RMS tracking error φ − $φ_{r}$ (deg)"]
    assert reports["rms_error_deg_vs_sample_time.png"]["xlabels"] == ["sample time (ms)"]
    assert "sample time = 0.1 ms, MFC" in omega["legend"] and f"sample time = 10 ms, {FS}" in omega["legend"]
    assert "sample time = 10 ms, MFC: ✕ diverged or failed (8 of 8 runs)" in omega["legend"]
    assert omega["titles"] == ["mean of n = 2 seeds per point (no band below n = 5)"]
    fig = _by_name(figures, "vs_actuator_omega.png")
    ax = _data_axes(fig)[0]
    assert ax.get_xscale() == "log" and [t.get_text() for t in ax.get_xticklabels()] == ["12.57", "50.27", "125.66", "628.3"]
    assert not ax.collections  # two seeds: no band
    lines = {line.get_label(): line.get_color() for line in ax.get_lines()}
    assert lines[f"sample time = 0.1 ms, {FS}"] == controller_color(FS)
    sample = _data_axes(_by_name(figures, "vs_sample_time.png"))[0]
    assert [t.get_text() for t in sample.get_xticklabels()] == ["0.1", "1", "10"]
    mapped = reports["map_actuator_omega_sample_time.png"]
    assert mapped["legend"] == ["diverged or failed (any seed)"] and mapped["titles"] == ["MFC", FS]
    assert mapped["xlabels"] == ["actuator $ω_{c}$ (rad/s)"] * 2 and mapped["ylabels"] == ["sample time (ms)"] * 2


def test_many_axis_values_keep_their_tick_labels_apart(tmp_path):
    values = (12.57, 18.85, 25.13, 31.42, 37.7, 50.27, 62.83, 94.25, 125.66)
    rows = [{"point": {"actuator.omega": w}, "labels": {"actuator.omega": f"{w:g}"}, "words": {}, "seed": None,
             "status": "ok", "rms_error_deg": 1.0 + 0.01 * w} for w in values]
    with recording() as figures:
        plot_sweep(rows, [Axis("actuator.omega", values)], tmp_path, scenario=make())
    (_, fig), = figures
    look(fig)


def test_bands_only_with_enough_seeds(tmp_path):
    rows, axes = _rows(6, diverge=False)
    rows = [r for r in rows if r["point"].pop("sample_time") == 1e-4]
    with recording() as figures:
        plot_sweep(rows, axes[:1] + axes[2:], tmp_path, scenario=make())
    (_, fig), = figures
    report = look(fig)
    assert report["titles"] == ["mean of n = 6 seeds per point, band: 95 % interval"]
    assert len(_data_axes(fig)[0].collections) == 2


def test_groups_figure(tmp_path):
    rows, _ = _rows(6)
    rows = [r for r in rows if r["point"]["actuator.omega"] == 50.27 and r["point"]["sample_time"] == 1e-2]
    axes = [Axis("controller", ({"kind": "mfc"}, {"kind": "fsmrac", "leakage": "sigma"}))]
    with recording() as figures:
        plot_sweep(rows, axes, tmp_path, scenario=make())
    (_, fig), = figures
    report = look(fig, unitless=("controller",))
    assert report["xlabels"] == ["controller"]
    assert report["legend"] == ["MFC", FS, "mean, 95 % interval", "single runs (n = 0–6 runs)",
                                "diverged or failed (count/runs)"]
    ax = _data_axes(fig)[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["MFC", FS]
    assert [t.get_text() for t in ax.texts] == ["6/6"]  # all six MFC runs diverged


def test_two_categorical_axes_side_by_side(tmp_path):
    rows = []
    for severity in ("light", "moderate", "severe"):
        for controller, words in (({"kind": "mfc"}, "MFC"), ({"kind": "fsmrac", "leakage": "sigma"}, FS)):
            for seed in range(4):
                rows.append({"point": {"disturbance.severity": severity, "controller": controller},
                             "labels": {"disturbance.severity": severity, "controller": controller["kind"]},
                             "words": {"controller": words}, "seed": seed, "status": "ok",
                             "rms_error_deg": 0.1 + seed * 0.01 + (0.5 if words == "MFC" else 0.0)})
    axes = [Axis("disturbance.severity", ("light", "moderate", "severe")),
            Axis("controller", ({"kind": "mfc"}, {"kind": "fsmrac", "leakage": "sigma"}))]
    with recording() as figures:
        plot_sweep(rows, axes, tmp_path, scenario=make())
    (_, fig), = figures
    report = look(fig, unitless=("disturbance severity",))
    ax = _data_axes(fig)[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["light", "moderate", "severe"]
    assert report["legend"][:2] == ["MFC", FS] and "mean (interval from n = 5)" in report["legend"]
    means = [line for line in ax.get_lines() if line.get_marker() == "o"]
    assert len(means) == 6 and {line.get_color() for line in means} == {controller_color("MFC"), controller_color(FS)}
    # side by side: MFC left of FS-MRAC in every category
    xs = sorted((float(line.get_xdata()[0]), line.get_color()) for line in means)
    assert [c for _, c in xs] == [controller_color("MFC"), controller_color(FS)] * 3


def test_analysis_figures(tmp_path):
    from fsmrac_cli.analysis import frequency
    from fsmrac_cli.analysis.fourier import plot_lengths, plot_periods
    from fsmrac_cli.analysis.rejection import plot_rejection

    scenario = make()
    mfc = frequency.mfc_frequency_analysis(scenario)
    d = mfc["disturbance_to_roll_angle"]
    rows = [{"omega": w, "amplitude": a, "status": "ok" if w < 50 else "diverged", "ratio_db": -20.0 - 10 * np.log10(w)}
            for w in np.logspace(-2, 2, 5) for a in (100.0, 1.0, 0.01)]
    with recording() as figures:
        frequency.bode_plot(mfc["_tf"]["disturbance"], tmp_path / "bode.png", "disturbance to roll angle (2.38)",
                            (d["peak_frequency_rad_s"], d["peak_magnitude_db"]))
        plot_rejection(rows, scenario, tmp_path / "rejection.png")
        plot_periods(50.0, tmp_path / "fig_4_2.png")
        plot_lengths(50.0, tmp_path / "fig_4_3.png")
    reports = {path.name: look(fig) for path, fig in figures}
    bode = reports["bode.png"]
    assert bode["ylabels"] == ["magnitude (dB)", "phase (deg)"]
    assert f"peak {d['peak_magnitude_db']:.2f} dB\nat {d['peak_frequency_rad_s']:.3g} rad/s" in bode["legend"]
    phase = _data_axes(_by_name(figures, "bode.png"))[1].get_lines()[0].get_ydata()
    assert phase[0] == pytest.approx(90.0, abs=2.0) and phase[-1] == pytest.approx(-180.0, abs=5.0)
    rejection = reports["rejection.png"]
    assert rejection["ylabels"] == ["|φ| / A (dB re 1 s²)"]
    assert f"{FS}, A = 100 rad/s²" in rejection["legend"] and "A = 1 rad/s²: diverged or failed" in rejection["legend"]
    assert reports["fig_4_2.png"]["legend"][:2] == ["f(t) = t", "T = 1 x window"]


def test_margin_figure(tmp_path):
    from fsmrac_cli.analysis.margins import plot_sweep_margins

    points = []
    for controller, words in (("mrac", "MRAC"), ("fsmrac(leakage=sigma)", FS)):
        for gamma in (0.1, 1.0, 10.0, 100.0):
            bracket = [2e-3 * gamma ** 0.2, None if gamma > 50 else 3e-3 * gamma ** 0.2]
            points.append({"point": {"controller": controller, "controller.gamma": f"{gamma:g}"},
                           "values": {"controller": {"kind": controller}, "controller.gamma": gamma},
                           "words": {"controller": words, "controller.gamma": f"controller γ = {gamma:g}"},
                           "margins": {"sample_time": {"label": "largest stable sample time", "unit": "s",
                                                       "bracket": bracket}}})
    points[0]["margins"] = {}
    sweep = {"sweep": "gamma", "axes": ["controller", "controller.gamma"], "points": points}
    with recording() as figures:
        plot_sweep_margins(sweep, "sample_time", tmp_path / "sample_time.png", make(controller={"kind": "mrac"}))
    (_, fig), = figures
    report = look(fig, unitless=("controller γ",))
    assert report["xlabels"] == ["controller γ"]
    assert report["ylabels"] == ["largest stable sample time (ms)"]
    assert "MRAC: nominal run not ok" in report["legend"] and "open bracket: no loss found" in report["legend"]
    lines = {line.get_label(): line.get_color() for line in _data_axes(fig)[0].get_lines()}
    assert lines[FS] == controller_color(FS)


def test_reproduction_own_figures(runs, tmp_path):
    from fsmrac_cli.reproduce.figures import reference_step, signal_plot

    _, out = runs
    files = [(name, read_result(out[name][1])) for name in ("fs", "mfc")]
    with recording() as figures:
        reference_step(tmp_path / "fig_2_2.png", make())
        signal_plot(files, "gust", tmp_path / "fig_4_12.png", "gusts", "gust δ_ex, equivalent aileron (deg)")
    reports = [look(fig, unitless=("reference roll angle per unit command",)) for _, fig in figures]
    assert reports[1]["legend"] == ["fs", "mfc"]


def test_basis_groups_follow_the_labels():
    from fsmrac_cli.plotting import basis_groups

    labels = ("1", "cos1", "cos2", "sin1", "sin2", "phi", "p", "rbf(0,0)", "rbf(0,1)")
    assert basis_groups(labels) == [("bias 1", [0]), ("cos k ω₀ t", [1, 2]), ("sin k ω₀ t", [3, 4]),
                                    ("state basis", [5, 6]), ("rbf basis", [7, 8])]


def test_metrics_only_runs_draw_nothing_and_give_metrics(tmp_path):
    from fsmrac_cli import api

    result = simulate(make(duration=0.5, output={"traces": "none", "plots": False}))
    assert plot_result(result, tmp_path, "none") == [] and list(tmp_path.iterdir()) == []
    ds = api.to_dataset(read_result(write_result(result, tmp_path / "none.h5")))
    assert "time" not in ds.dims and float(ds.rms_error_deg) == result.metrics["rms_error_deg"]


def test_law_study_figures(tmp_path):
    import math

    from fsmrac_cli.studies.laws.figures import plot_matrix, plot_tradeoffs
    from fsmrac_cli.studies.laws.protocol import Constraints
    from fsmrac_cli.studies.laws.statistics import ranking

    constraints = Constraints(delay_margin_s=0.01, rms_factor=2.0, max_command_gap_deg=5.0)
    curves = {law: [{"point": (g,), "margin_s": 0.1 / g, "open": g == 1.0, "rms_error_deg": 1.0 / g + i,
                     "command_gap_deg": g, "command_rate_deg_s": 100 * g, "feasible": g < 5, "chosen": g == 3.0}
                    for g in (1.0, 3.0, 10.0)] for i, law in enumerate(("mrac", "l1"))}
    labels = {"mrac": "MRAC (thesis)", "l1": "L1 (piecewise constant)"}

    def rows(values):
        return [{"seed": k, "status": "ok" if math.isfinite(v) else "diverged", "rms_error_deg": v}
                for k, v in enumerate(values)]

    rankings = {"challenge": ranking({"mrac": rows([1.0] * 4), "l1": rows([0.5] * 4)}, "mrac"),
                "flight": ranking({"mrac": rows([2.0] * 4), "l1": rows([math.inf] * 4)}, "mrac")}
    with recording() as figures:
        plot_tradeoffs(curves, labels, constraints, tmp_path)
        plot_matrix(rankings, labels, {"challenge": "thesis challenge (x)", "flight": "flight-realistic: y"}, tmp_path)
    assert sorted(p.name for p, _ in figures) == ["laws_scenarios.png", "laws_tradeoff_activity.png",
                                                  "laws_tradeoff_delay.png"]
    reports = {p.name: look(fig, unitless=("scenario",)) for p, fig in figures}
    assert reports["laws_tradeoff_delay.png"]["xlabels"] == ["measurement-path delay margin (ms)"]
    assert "constraint: ≥ 10" in reports["laws_tradeoff_delay.png"]["legend"]
    assert "constraint: ≤ 5" in reports["laws_tradeoff_activity.png"]["legend"]
    assert {"MRAC (thesis)", "L1 (piecewise constant)", "tuned point"} <= set(reports["laws_tradeoff_delay.png"]["legend"])
    assert "median run diverged" in reports["laws_scenarios.png"]["legend"]