"""Make the figures and print the tables of docs/isolated_lag.md and docs/elastomer.md.

    python docs/figures/make_isolated_lag_figures.py

with the Python of the environment groundres is installed in (``pip install -e .``).
Writes docs/figures/{isolated_lag_comparison, isolated_lag_two_modes, isolated_lag_truncation,
elastomer_describing, elastomer_hysteresis}.png and prints the numbers quoted in the docs
(about 30 s). Uses only the runtime (generated/ must be current).
"""

import warnings
from pathlib import Path

import numpy as np

from groundres.runtime import elastomer, isolated_lag as il, lag_figures
from groundres.runtime.parameters import Model

HERE = Path(__file__).resolve().parent
MODEL = Model()


def comparison():
    tips = np.arange(0, 0.0301, 0.001)
    frame = il.frequency_amplitude(MODEL, tips, mode=1, order=7)
    blade = il.isolated_blade(MODEL)
    osc = il.single_mode(blade, 1, 7)
    tip = frame.attrs["tip_per_modal_amplitude"]
    curves = {}
    print("\n## time integration against the single-mode exact frequency (mode 1, 7th order)")
    print("| v_tip | A | exact | " + " | ".join(f"{n} modes: omega - exact" for n in (1, 2, 4, 8)) + " | 8 modes - exact - coupling |")
    print("|---|---|---|" + "---|" * 5)
    rows = {}
    for n in (1, 2, 4, 8):
        omega, measured, _ = il.time_integrated_frequency(blade, frame["modal_amplitude"].to_numpy(), modes=n)
        curves[f"time integration, {n} mode{'s' if n > 1 else ''}"] = (measured * tip, omega, {1: "k.", 2: "^", 4: "s", 8: "v"}[n])
        rows[n] = (omega, measured)
    for k, v in enumerate(tips):
        if not 0 < v <= 0.02 or round(v * 1000) % 2:
            continue
        cells = []
        for n in (1, 2, 4, 8):
            omega, measured = rows[n]
            if np.isfinite(omega[k]):
                exact = float(osc.frequency_at_first_harmonic(measured[k]))
                cells.append(f"{omega[k] - exact:.2e}")
            else:
                cells.append("escapes")
        omega8, measured8 = rows[8]
        if np.isfinite(omega8[k]):
            residual = omega8[k] - float(osc.frequency_at_first_harmonic(measured8[k])) - float(il.coupling_shift(blade, measured8[k], 8))
            cells.append(f"{residual:.2e}")
        else:
            cells.append("-")
        print(f"| {v:.3f} | {frame['modal_amplitude'].iloc[k]:.5f} | {frame['omega_exact_per_rev'].iloc[k]:.6f} | " + " | ".join(cells) + " |")
    A = frame["modal_amplitude"].to_numpy()
    coupled = frame["omega_exact_per_rev"].to_numpy() + il.coupling_shift(blade, A, 8)
    keep = A <= 0.006
    curves["single-mode exact + O(A^4) coupling of 8 modes"] = (tips[keep], coupled[keep], "-.")
    del curves["time integration, 2 modes"]
    lag_figures.frequency_amplitude(frame, HERE / "isolated_lag_comparison.png", tip_at_2mm=frame.attrs["tip_at_calibrated_limit"],
                                    title="lag mode 1, 7th-order spring, 313.2 rpm, 8 Ritz functions", integrated=curves)
    print("\n## perturbation against exact (mode 1, 7th order)")
    print("| v_tip | A | elastomer mm | omega exact | (pert - exact)/exact | (exact - linear)/linear |")
    print("|---|---|---|---|---|---|")
    for k, v in enumerate(tips):
        if round(v * 1000) in (2, 5, 10, 15, 20, 25, 30):
            e, p, w = frame["omega_exact_per_rev"].iloc[k], frame["omega_perturbation_per_rev"].iloc[k], osc.w
            print(f"| {v:.3f} | {A[k]:.5f} | {A[k] * abs(blade.Psi[0]) * MODEL.length * 1e3:.3f} | {e:.6f} | {(p - e) / e:.2e} | {(e - w) / w:.2e} |")
    print("tip at 2 mm:", frame.attrs["tip_at_calibrated_limit"], "well edge z:", osc.well_edge(), "tip of edge", osc.well_edge() * tip)


def asymptotic_criterion():
    """Where the multiple-scales series is left empty, against the exact frequency (mode 1, 7th order)."""
    tips = np.arange(0.026, 0.0441, 0.002)
    frame = il.frequency_amplitude(MODEL, tips, mode=1, order=7)
    osc = il.single_mode(il.isolated_blade(MODEL), 1, 7)
    A = frame["modal_amplitude"].to_numpy()
    terms = il.perturbation_terms(osc, A, 7)
    series = il.perturbation_frequency(osc, A, 7)
    print("\n## where the series stops being asymptotic (mode 1, 7th order)")
    print("| v_tip | omega_1 | omega_2 | omega_3 | series | exact | (series - exact)/exact | kept |")
    print("|---|---|---|---|---|---|---|---|")
    for k, v in enumerate(tips):
        exact = frame["omega_exact_per_rev"].iloc[k]
        error = f"{(series[k] - exact) / exact:+.2e}" if np.isfinite(exact) else "no confined orbit"
        exact_text = f"{exact:.4f}" if np.isfinite(exact) else "-"
        kept = "yes" if np.isfinite(frame["omega_perturbation_per_rev"].iloc[k]) else "**empty**"
        print(f"| {v:.3f} | {terms[k, 0]:+.4f} | {terms[k, 1]:+.4f} | {terms[k, 2]:+.4f} | {series[k]:.4f} | "
              f"{exact_text} | {error} | {kept} |")


def two_modes_and_truncation():
    tips = np.arange(0, 0.0601, 0.002)
    frames, limits = {}, {}
    for mode in (1, 2):
        frames[mode] = il.frequency_amplitude(MODEL, tips, mode=mode, order=7)
        limits[mode] = frames[mode].attrs["tip_at_calibrated_limit"]
        first_empty = frames[mode]["tip_amplitude"][frames[mode]["omega_exact_per_rev"].isna()]
        print(f"mode {mode}: exact empty from v_tip = {first_empty.min() if len(first_empty) else None}, 2 mm at v_tip = {limits[mode]:.4f}; "
              f"shift at 0.03 = {frames[mode]['omega_exact_per_rev'].iloc[15] / frames[mode]['omega_linear_per_rev'].iloc[0] - 1:.3e}")
    lag_figures.two_modes(frames, HERE / "isolated_lag_two_modes.png", tips_at_2mm=limits,
                          title="first two lag modes, single-mode projections, 7th-order spring, 313.2 rpm")
    tips = np.arange(0, 0.0401, 0.001)
    by_order = {order: il.frequency_amplitude(MODEL, tips, mode=1, order=order) for order in (3, 5, 7)}
    lag_figures.truncations(by_order, HERE / "isolated_lag_truncation.png", tip_at_2mm=limits[1],
                            title="lag mode 1: spring truncated at 3rd, 5th and 7th order, 313.2 rpm")
    print("\n## truncation (mode 1): exact relative shift")
    print("| v_tip | order 3 | order 5 | order 7 |")
    print("|---|---|---|---|")
    for k, v in enumerate(tips):
        if round(v * 1000) in (5, 10, 15, 20, 25, 30):
            cells = []
            for order in (3, 5, 7):
                f = by_order[order]
                e = f["omega_exact_per_rev"].iloc[k]
                cells.append(f"{e / f['omega_linear_per_rev'].iloc[0] - 1:.2e}" if np.isfinite(e) else "not confined")
            print(f"| {v:.3f} | " + " | ".join(cells) + " |")


def ritz_convergence():
    print("\n## Ritz convergence (mode 1)")
    print("| Ritz functions | omega_1 | Psi_1 | phi_1(1) | a3 | exact shift at v_tip = 0.01 | v_tip at 2 mm |")
    print("|---|---|---|---|---|---|---|")
    for n in (4, 8, 12, 16):
        model = MODEL.replace(modes=n)
        frame = il.frequency_amplitude(model, np.array([0.01]), mode=1, order=7)
        blade = il.isolated_blade(model)
        osc = il.single_mode(blade, 1, 7)
        shift = frame["omega_exact_per_rev"].iloc[0] - osc.w
        print(f"| {n} | {osc.w:.5f} | {blade.Psi[0]:.5f} | {blade.tip[0]:.5f} | {osc.a3:.1f} | {shift:.3e} | {frame.attrs['tip_at_calibrated_limit']:.4f} |")


def elastomer_figures():
    amplitude_mm = np.arange(0.05, 3.0001, 0.05)
    frames = {variant: elastomer.describing_table(MODEL, amplitude_mm, variant) for variant in ("exact", "published")}
    onset = elastomer.negative_stiffness_onset(MODEL)
    lag_figures.describing_functions(frames, HERE / "elastomer_describing.png", onset_mm=onset * 1e3,
                                     title="elastomer describing functions, both K7 coefficients")
    omega = elastomer.working_frequency(MODEL)
    loops = [elastomer.hysteresis_loop(MODEL, X, omega) for X in (1.5e-3, 2e-3)]
    lag_figures.hysteresis(loops, HERE / "elastomer_hysteresis.png", title=f"elastomer law driven at omega = {omega:.4g} rad/s (first lag mode, 313.2 rpm)")
    print(f"\nnegative stiffness onset {onset * 1e3:.4f} mm; K' = 0 at {elastomer.in_phase_zero(MODEL, 'exact') * 1e3:.4f} mm (exact), "
          f"{elastomer.in_phase_zero(MODEL, 'published') * 1e3:.4f} mm (published); omega_e = {omega:.5f} rad/s")
    print("\n## c7 table")
    table = elastomer.c7_difference_table(MODEL)
    print("| X (mm) | K' exact (N/m) | K' published (N/m) | difference (N/m) | relative |")
    print("|---|---|---|---|---|")
    for row in table.itertuples():
        print(f"| {row.amplitude_mm:g} | {row.k_exact_n_per_m:.6g} | {row.k_published_n_per_m:.6g} | {row.difference_n_per_m:.4g} | {row.relative_difference:.2e} |")
    print("\n## loss factor")
    for X in (0.5, 1.0, 1.5, 2.0, 2.5):
        k = {v: frames[v].loc[np.isclose(frames[v]["amplitude_mm"], X)].iloc[0] for v in frames}
        print(f"| {X:g} | {k['exact'].k_quadrature_n_per_m:.6g} | {k['exact'].loss_factor:.4f} | {k['published'].loss_factor:.4f} |")
    print("\n## Fourier recovery")
    for loop in loops:
        print(f"X = {loop.amplitude_m * 1e3:g} mm: K' loop {loop.k_in_phase:.10g} closed {loop.k_in_phase_closed:.10g} rel {loop.k_in_phase / loop.k_in_phase_closed - 1:.1e}; "
              f"K'' loop {loop.k_quadrature:.10g} closed {loop.k_quadrature_closed:.10g} rel {loop.k_quadrature / loop.k_quadrature_closed - 1:.2e}; "
              f"energy {loop.dissipated_j:.6g} J")


if __name__ == "__main__":
    warnings.simplefilter("ignore")  # the notes on rows beyond the calibrated range, as every table here has them
    asymptotic_criterion()
    comparison()
    two_modes_and_truncation()
    ritz_convergence()
    elastomer_figures()
