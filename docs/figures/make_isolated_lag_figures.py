"""Make the figures of docs/isolated_lag.md and docs/elastomer.md.

    python docs/figures/make_isolated_lag_figures.py

with the Python of the environment groundres is installed in (``pip install -e .``).
Writes docs/figures/{isolated_lag_comparison, isolated_lag_two_modes, isolated_lag_truncation,
elastomer_describing, elastomer_describing_tangent, elastomer_hysteresis}.png (about 20 s). The pages' tables come from
``docs/lag_tables.py``. Uses only the runtime (generated/ must be current).
"""

import warnings
from pathlib import Path

import numpy as np

from groundres.runtime import elastomer, isolated_lag as il, lag_figures
from groundres.runtime.parameters import Model

HERE = Path(__file__).resolve().parent
MODEL = Model()
MARKERS = {1: "k.", 2: "^", 4: "s", 8: "v"}


def comparison():
    """Mode 1: multiple scales, exact, time integration with 1, 4 and 8 modes, and the coupling correction."""
    tips = np.arange(0, 0.0301, 0.001)
    frame = il.frequency_amplitude(MODEL, tips, mode=1, order=7)
    blade = il.isolated_blade(MODEL)
    tip = frame.attrs["tip_per_modal_amplitude"]
    A = frame["modal_amplitude"].to_numpy()
    curves = {}
    for n in (1, 4, 8):
        omega, measured, _ = il.time_integrated_frequency(blade, A, modes=n)
        curves[f"time integration, {n} mode{'s' if n > 1 else ''}"] = (measured * tip, omega, MARKERS[n])
    coupled = frame["omega_exact_per_rev"].to_numpy() + il.coupling_shift(blade, A, 8)
    keep = A <= 0.006
    curves["single-mode exact + O(A^4) coupling of 8 modes"] = (tips[keep], coupled[keep], "-.")
    lag_figures.frequency_amplitude(frame, HERE / "isolated_lag_comparison.png", tip_at_2mm=frame.attrs["tip_at_calibrated_limit"],
                                    title="lag mode 1, 7th-order spring, 313.2 rpm, 8 Ritz functions", integrated=curves)


def two_modes_and_truncation():
    tips = np.arange(0, 0.0601, 0.002)
    frames = {mode: il.frequency_amplitude(MODEL, tips, mode=mode, order=7) for mode in (1, 2)}
    limits = {mode: frame.attrs["tip_at_calibrated_limit"] for mode, frame in frames.items()}
    lag_figures.two_modes(frames, HERE / "isolated_lag_two_modes.png", tips_at_2mm=limits,
                          title="first two lag modes, single-mode projections, 7th-order spring, 313.2 rpm")
    tips = np.arange(0, 0.0401, 0.001)
    by_order = {order: il.frequency_amplitude(MODEL, tips, mode=1, order=order) for order in (3, 5, 7)}
    lag_figures.truncations(by_order, HERE / "isolated_lag_truncation.png", tip_at_2mm=limits[1],
                            title="lag mode 1: spring truncated at 3rd, 5th and 7th order, 313.2 rpm")


def elastomer_figures():
    amplitude_mm = np.arange(0.05, 3.0001, 0.05)
    frames = {variant: elastomer.describing_table(MODEL, amplitude_mm, variant) for variant in ("exact", "published")}
    onset = elastomer.negative_stiffness_onset(MODEL)
    lag_figures.describing_functions(frames, HERE / "elastomer_describing.png", onset_mm=onset * 1e3,
                                     title="elastomer describing functions, both K7 coefficients")
    omega = elastomer.working_frequency(MODEL)
    loops = [elastomer.hysteresis_loop(MODEL, X, omega) for X in (1.5e-3, 2e-3)]
    lag_figures.hysteresis(loops, HERE / "elastomer_hysteresis.png", title=f"elastomer law driven at omega = {omega:.4g} rad/s (first lag mode, 313.2 rpm)")


def tangent_figure():
    """Both variants with the tangent law beyond x_c, on the grid of the page's command (0.05 to 5 mm)."""
    tangent = MODEL.replace(extrapolation="tangent")
    amplitude_mm = np.arange(0.05, 5.0001, 0.05)
    frames = {variant: elastomer.describing_table(tangent, amplitude_mm, variant) for variant in ("exact", "published")}
    lag_figures.describing_functions(frames, HERE / "elastomer_describing_tangent.png",
                                     title=f"elastomer describing functions (spec section 1), tangent beyond "
                                     f"{tangent.calibrated_deflection_m * 1e3:g} mm")


if __name__ == "__main__":
    warnings.simplefilter("ignore")  # the notes on rows beyond the calibrated range, as every figure here has them
    comparison()
    two_modes_and_truncation()
    elastomer_figures()
    tangent_figure()
