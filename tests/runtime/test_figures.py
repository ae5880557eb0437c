"""Figures: given axes or their own, returned, written only to a path, the same bytes every time."""

import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
import pytest

from groundres.runtime import elastomer, figures, isolated_lag, lag_figures
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.parameters import TIME_DOMAIN_DAMPING, Model
from groundres.runtime.studies import configuration_sweeps, convergence_in_modes, location_study

RPM = np.arange(400, 651, 25.0)


@pytest.fixture(scope="module")
def data():
    model = Model()
    fa = isolated_lag.frequency_amplitude(model, np.linspace(0, 0.02, 5), mode=1, order=7)
    return {
        "sweep": eigen_sweep(model, RPM),
        "configurations": configuration_sweeps(model, RPM, {"plain": {}, "damped": dict(TIME_DOMAIN_DAMPING)}),
        "locations": location_study(model, [0.05, 0.1], [0.2, 0.3], RPM),
        "convergence": convergence_in_modes(model, RPM, modes=(4, 6)),
        "fa": fa,
        "describing": {"exact": elastomer.describing_table(model, np.linspace(0.1, 2, 5))},
        "loops": [elastomer.hysteresis_loop(model, 1.5e-3, elastomer.working_frequency(model))],
    }


#: (function, data key, number of axes it draws into, the keyword that takes them)
FIGURES = [
    (figures.frequency_and_damping, "sweep", 2, "axes"),
    (figures.damping_comparison, "configurations", 1, "ax"),
    (figures.location_map, "locations", 3, "axes"),
    (figures.convergence, "convergence", 1, "ax"),
    (lag_figures.frequency_amplitude, "fa", 1, "ax"),
    (lag_figures.two_modes, "fa", 1, "axes"),
    (lag_figures.truncations, "fa", 1, "ax"),
    (lag_figures.describing_functions, "describing", 3, "axes"),
    (lag_figures.hysteresis, "loops", 1, "ax"),
]


def _argument(key, data, function):
    if function in (lag_figures.two_modes,):
        return {1: data[key]}
    if function in (lag_figures.truncations,):
        return {7: data[key]}
    return data[key]


@pytest.mark.parametrize("function, key, n_axes, keyword", FIGURES, ids=[f[0].__name__ for f in FIGURES])
def test_figure_functions_draw_into_given_axes_and_return_the_figure(function, key, n_axes, keyword, data, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fig, axes = plt.subplots(1, n_axes, squeeze=False)
    given = axes[0, 0] if keyword == "ax" else list(axes[0])
    returned = function(_argument(key, data, function), **{keyword: given})
    assert returned is fig and all(ax.has_data() for ax in axes[0])
    assert list(tmp_path.iterdir()) == []  # no path, no file
    assert plt.fignum_exists(fig.number)  # the caller's figure stays open
    own = function(_argument(key, data, function), tmp_path / "own.svg")
    assert (tmp_path / "own.svg").stat().st_size > 1000 and not plt.fignum_exists(own.number)
    plt.close("all")


@pytest.mark.parametrize("suffix", ["png", "svg", "pdf"])
def test_the_same_figure_gives_the_same_bytes(suffix, data, tmp_path):
    written = []
    for name in ("a", "b"):
        path = tmp_path / f"{name}.{suffix}"
        figures.frequency_and_damping(data["sweep"], path, title="same")
        written.append(path.read_bytes())
    assert written[0] == written[1]


def test_two_models_on_one_plot(data):
    fig = figures.frequency_and_damping(data["sweep"], label="one")
    figures.frequency_and_damping(eigen_sweep(Model(xi1=0.05), RPM), axes=fig.axes, style="--", label="two")
    labels = [line.get_label() for line in fig.axes[1].lines]
    assert sum(label.endswith(", one") for label in labels) == 4 and sum(label.endswith(", two") for label in labels) == 4
    plt.close(fig)


def test_damping_comparison_draws_the_branch_that_goes_unstable(data):
    """With support damping the unstable mode is lag-labelled: it must be on the figure."""
    fig = figures.damping_comparison(data["configurations"])
    labels = [line.get_label() for line in fig.axes[0].lines]
    assert any("regressive lag" in label and label.endswith("damped") for label in labels)
    assert not any("progressive lag" in label for label in labels)  # stable everywhere: not drawn
    plt.close(fig)


@pytest.mark.parametrize("xi1, xi2", [([0.05], [0.2, 0.3]), ([0.05, 0.08], [0.3]), ([0.05], [0.3])])
def test_location_map_of_a_grid_that_cannot_be_contoured(xi1, xi2, tmp_path):
    frame = location_study(Model(), xi1, xi2, RPM)
    fig = figures.location_map(frame, tmp_path / "l.png")
    assert (tmp_path / "l.png").stat().st_size > 10_000
    assert all(len(ax.lines) >= 2 for ax in fig.axes)  # a line (or point) and the sigma = 0 line per panel


def test_importing_the_figure_and_report_modules_leaves_the_backend_alone():
    script = ("import matplotlib; matplotlib.use('svg'); "
              "import groundres.runtime.figures, groundres.runtime.lag_figures, groundres.runtime.report; "
              "print(matplotlib.get_backend())")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "svg"


def test_the_describing_functions_shade_beyond_the_models_calibrated_deflection():
    """The shaded band starts at the law's calibrated deflection, whatever it is (not always 2 mm)."""
    from matplotlib.patches import Rectangle

    def shaded_from(fig):
        (band,) = [p for p in fig.axes[0].patches if isinstance(p, Rectangle) and p.get_facecolor()[:3] == (0.85, 0.85, 0.85)]
        return band.get_x()

    frames = {"exact": elastomer.describing_table(Model(), np.linspace(0.1, 3.0, 5))}
    assert shaded_from(lag_figures.describing_functions(frames)) == pytest.approx(2.0)
    assert shaded_from(lag_figures.describing_functions(frames, calibrated_mm=1.5)) == pytest.approx(1.5)
