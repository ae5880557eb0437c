"""The tables of docs/elastomer.md and docs/isolated_lag.md, generated from the runtime.

    python docs/lag_tables.py                      # print the tables
    python docs/lag_tables.py --write --slow       # rewrite every table in its page
    python docs/lag_tables.py --check              # exit 1 if a page's table differs from the code

``tests/test_docs_numbers.py`` checks every table but one on each run (about
3 s). The table of time integrations (about 10 s) differs between machines in
the last digit of its errors of 1e-11 and is checked by hand (``--check --slow``). The figures of both pages
come from ``docs/figures/make_isolated_lag_figures.py``. Spec parameters
(``Model()``), nominal speed 313.2 rpm, 8 Ritz functions.
"""

import sys
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np

from groundres.runtime import elastomer, isolated_lag as il
from groundres.runtime.parameters import Model

DOCS = Path(__file__).resolve().parent
if str(DOCS) not in sys.path:  # also when a test loads this file by its path
    sys.path.insert(0, str(DOCS))
from page_tables import PageTables, markdown  # noqa: E402

MODEL = Model()
AMPLITUDES_MM = (0.5, 1.0, 1.5, 2.0, 2.5)


def sci(value: float, digits: int) -> str:
    """``value`` with ``digits`` significant digits, exponents without ``+`` or leading zeros (``2.44078e6``)."""
    text = f"{value:.{digits - 1}e}"
    mantissa, exponent = text.split("e")
    exponent = int(exponent)
    return mantissa if exponent == 0 else f"{mantissa}e{exponent}"



def describing_table() -> str:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 2.5 mm is beyond the calibrated range, as the page says
        frames = {v: elastomer.describing_table(MODEL, AMPLITUDES_MM, v) for v in ("exact", "published")}
    exact, published = frames["exact"], frames["published"]
    rows = [[f"{x:.1f}", sci(k, 6), sci(q, 6), f"{le:.4f}", f"{lp:.4f}"] for x, k, q, le, lp in zip(
        exact["amplitude_mm"], exact["k_in_phase_n_per_m"], exact["k_quadrature_n_per_m"], exact["loss_factor"], published["loss_factor"])]
    return markdown(("$X$ (mm)", "$K'$ exact (N/m)", "$K''$ (N/m)", "loss factor, exact", "loss factor, published"), rows)


TANGENT_AMPLITUDES_MM = (2.0, 2.5, 3.0, 4.0, 5.0, 10.0)


def tangent_table() -> str:
    """``K'`` of both extrapolations beyond ``x_c``, and the tangent law's ``K''``, loss factor and published ``K'``."""
    tangent = MODEL.replace(extrapolation="tangent")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # beyond the calibrated range and past K' = 0, as the page says
        polynomial = elastomer.describing_table(MODEL, TANGENT_AMPLITUDES_MM)
        exact = elastomer.describing_table(tangent, TANGENT_AMPLITUDES_MM)
        published = elastomer.describing_table(tangent, TANGENT_AMPLITUDES_MM, "published")
    rows = [[f"{x:.1f}", sci(kp, 6), sci(k, 6), sci(q, 6), f"{loss:.4f}", sci(kpub, 6)] for x, kp, k, q, loss, kpub in zip(
        exact["amplitude_mm"], polynomial["k_in_phase_n_per_m"], exact["k_in_phase_n_per_m"], exact["k_quadrature_n_per_m"],
        exact["loss_factor"], published["k_in_phase_n_per_m"])]
    return markdown(("$X$ (mm)", "$K'$ polynomial (N/m)", "$K'$ tangent (N/m)", "$K''$ (N/m)", "loss factor, tangent",
                     "$K'$ published, tangent (N/m)"), rows)


def _four(value: float) -> str:
    """Four significant digits, plain up to 9999 (``23.26``, ``1489``, ``1.696e4``)."""
    return f"{value:.4g}" if abs(value) < 1e4 else sci(value, 4)


def _relative(value: float) -> str:
    return f"{100 * value:.3g} %" if value >= 0.01 else sci(value, 2)


def c7_table() -> str:
    table = elastomer.c7_difference_table(MODEL, AMPLITUDES_MM)
    rows = [[f"{r.amplitude_mm:.1f}", sci(r.k_exact_n_per_m, 6), sci(r.k_published_n_per_m, 6), _four(r.difference_n_per_m),
             _relative(r.relative_difference)] for r in table.itertuples()]
    return markdown(("$X$ (mm)", "$K'$ exact (N/m)", "$K'$ published (N/m)", "published - exact (N/m)", "relative to exact"), rows)


def _error(value: float) -> str:
    return "< 1e-15" if abs(value) < 1e-15 else sci(value, 2)


def loops_table() -> str:
    omega = elastomer.working_frequency(MODEL)
    rows = []
    for X in (1.5e-3, 2e-3):
        loop = elastomer.hysteresis_loop(MODEL, X, omega)
        rows.append([f"{X * 1e3:.1f} mm", f"{loop.k_in_phase:.3f}", f"{loop.k_in_phase_closed:.3f}", _error(loop.in_phase_error),
                     f"{loop.k_quadrature:.3f}", f"{loop.k_quadrature_closed:.3f}", _error(loop.quadrature_error), f"{loop.dissipated_j:.3f} J"])
    return markdown(("$X$", "$K'$ loop (N/m)", "$K'$ closed form", "rel. error", "$K''$ loop (N/m)", "$K''$ closed form", "rel. error",
                     "energy per cycle"), rows)


@lru_cache(maxsize=None)
def _frame(tips: tuple, mode=1, order=7, model=MODEL):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the notes on rows beyond the calibrated range: every table here has them
        return il.frequency_amplitude(model, np.array(tips), mode=mode, order=order)


def _tips(start, stop, step):
    return tuple(np.round(np.arange(start, stop + step / 2, step), 6))


def perturbation_table() -> str:
    frame = _frame(_tips(0.0, 0.03, 0.001))
    blade = il.isolated_blade(MODEL)
    w = il.single_mode(blade, 1, 7).w
    rows = []
    for r in frame.itertuples():
        if round(r.tip_amplitude * 1000) in (2, 5, 10, 15, 20, 25, 30):
            exact, pert = r.omega_exact_per_rev, r.omega_perturbation_per_rev
            rows.append([f"{r.tip_amplitude:.3f}", f"{r.modal_amplitude:.5f}", f"{r.modal_amplitude * abs(blade.Psi[0]) * MODEL.length * 1e3:.2f}",
                         f"{exact:.6f}", sci((pert - exact) / exact, 2), sci((exact - w) / w, 3 if abs(exact - w) / w >= 0.01 else 2)])
    return markdown((r"$v_\text{tip}$", "$A$", "elastomer (mm)", r"$\omega$ exact (/rev)", "(pert - exact)/exact", "(exact - linear)/linear"), rows)


def asymptotic_table() -> str:
    tips = _tips(0.026, 0.044, 0.002)
    frame = _frame(tips)
    osc = il.single_mode(il.isolated_blade(MODEL), 1, 7)
    A = frame["modal_amplitude"].to_numpy()
    terms = il.perturbation_terms(osc, A, 7)
    series = il.perturbation_frequency(osc, A, 7)
    rows = []
    for k, r in enumerate(frame.itertuples()):
        exact = r.omega_exact_per_rev
        confined = np.isfinite(exact)
        rows.append([f"{r.tip_amplitude:.3f}", *(f"{t:+.4f}" for t in terms[k]), f"{series[k]:.4f}", f"{exact:.4f}" if confined else "-",
                     f"{(series[k] - exact) / exact:+.2e}" if confined else "no confined orbit",
                     "yes" if np.isfinite(r.omega_perturbation_per_rev) else "**empty**"])
    return markdown((r"$v_\text{tip}$", r"$\omega_1$", r"$\omega_2$", r"$\omega_3$", "series", "exact", "(series - exact)/exact", "kept"), rows)


def time_integration_table() -> str:
    frame = _frame(_tips(0.0, 0.03, 0.001))
    blade = il.isolated_blade(MODEL)
    osc = il.single_mode(blade, 1, 7)
    keep = [k for k, v in enumerate(frame["tip_amplitude"]) if 0 < v <= 0.02 + 1e-9 and round(v * 1000) in (2, 4, 6, 8, 10, 14, 16, 20)]
    A = frame["modal_amplitude"].to_numpy()[keep]
    runs = {n: il.time_integrated_frequency(blade, A, modes=n)[:2] for n in (1, 2, 4, 8)}
    rows = []
    for i, k in enumerate(keep):
        cells = []
        for n in (1, 2, 4, 8):
            omega, measured = runs[n]
            cells.append(sci(omega[i] - float(osc.frequency_at_first_harmonic(measured[i])), 2 if n < 8 else 3) if np.isfinite(omega[i]) else "escapes")
        omega8, measured8 = runs[8]
        if np.isfinite(omega8[i]):
            residual = omega8[i] - float(osc.frequency_at_first_harmonic(measured8[i])) - float(il.coupling_shift(blade, measured8[i], 8))
            cells.append(sci(residual, 2))
        else:
            cells.append("")
        rows.append([f"{frame['tip_amplitude'].iloc[k]:.3f}", *cells])
    return markdown((r"$v_\text{tip}$", "1 mode", "2 modes", "4 modes", "8 modes", "8 modes minus coupling correction"), rows)


def truncation_table() -> str:
    tips = _tips(0.0, 0.03, 0.001)
    by_order = {order: _frame(tips, order=order) for order in (3, 5, 7)}
    rows = []
    for k, v in enumerate(tips):
        if round(v * 1000) in (5, 10, 15, 20, 25, 30):
            cells = []
            for order in (3, 5, 7):
                f = by_order[order]
                e = f["omega_exact_per_rev"].iloc[k]
                cells.append(sci(e / f["omega_linear_per_rev"].iloc[0] - 1, 3) if np.isfinite(e) else "not confined")
            rows.append([f"{v:.3f}", *cells])
    return markdown((r"$v_\text{tip}$", "order 3", "order 5", "order 7"), rows)


def ritz_table() -> str:
    """The first mode and its single-mode oscillator in 4 to 16 cantilever functions and in 20 and 40 finite elements."""
    rows = []
    bases = [(f"{n} cantilever functions{' (default)' if n == 8 else ''}", MODEL.replace(modes=n)) for n in (4, 8, 12, 16)]
    bases += [(f"{e} finite elements", MODEL.replace(blade_basis="fe", elements=e)) for e in (20, 40)]
    for name, model in bases:
        frame = _frame((0.01,), model=model)
        blade = il.isolated_blade(model)
        osc = il.single_mode(blade, 1, 7)
        shift = frame["omega_exact_per_rev"].iloc[0] - osc.w
        rows.append([name, f"{osc.w:.5f}", f"{blade.Psi[0]:.5f}", f"{blade.tip[0]:.5f}", f"{osc.a3:.1f}",
                     sci(shift, 4), f"{frame.attrs['tip_at_calibrated_limit']:.4f}"])
    return markdown(("blade basis", r"$\omega_1$", r"$\Psi_1$", r"$\phi_1(1)$", "$a_3$", r"exact shift at $v_\text{tip} = 0.01$",
                     r"$v_\text{tip}$ at 2 mm"), rows)


TABLES = {
    "elastomer-describing": ("elastomer.md", describing_table),
    "elastomer-c7": ("elastomer.md", c7_table),
    "elastomer-loops": ("elastomer.md", loops_table),
    "elastomer-tangent": ("elastomer.md", tangent_table),
    "lag-perturbation": ("isolated_lag.md", perturbation_table),
    "lag-asymptotic": ("isolated_lag.md", asymptotic_table),
    "lag-time-integration": ("isolated_lag.md", time_integration_table),
    "lag-truncation": ("isolated_lag.md", truncation_table),
    "lag-ritz": ("isolated_lag.md", ritz_table),
}
#: Time integrations of the modal equations, whose last digits (errors of 1e-11) depend on the machine.
SLOW = ("lag-time-integration",)
PAGES = PageTables("docs/lag_tables.py", TABLES, SLOW, slow_help="also the time-integration table (about 10 s; its last digits depend on the machine)")
in_page = PAGES.in_page


if __name__ == "__main__":
    sys.exit(PAGES.main(__doc__.splitlines()[0]))
