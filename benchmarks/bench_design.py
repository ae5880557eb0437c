"""Design studies at full resolution: plane speed, optimizer against the plane, the damping answer.

1. ``plane``: a 41 x 41 plane over 91 speeds (250-700 rpm, 5 rpm), twice:
   ``xi1 x xi2`` (every point its own blade mode) and ``zeta_roll x
   zeta_pitch`` (one blade mode per speed, shared by the plane), each beside
   ``studies.location_study`` on the same number of points (the vectorized
   baseline); medians over ``--repeat`` runs.
2. ``optimize``: the seed rotor with support damping (zeta_roll 0.082,
   zeta_pitch 0.0529), ``xi1`` in [0.01, 0.2], ``xi2`` in [0.1, 0.5]: the
   optimizer's least worst sigma against the best point of the 0.01-step
   plane over the same box, eigen evaluations and times of both, and the
   optimum's worst sigma on a 0.5-rpm speed grid (the optimization is over the
   5-rpm grid: how much does it gain between grid speeds?).
3. ``damping``: how much landing-gear damping (``zeta_pitch = 0.645
   zeta_roll``) the seed rotor needs at ``xi1 = 0.04`` and ``0.1``: the worst
   sigma at zeta_roll 0.2, 0.3, 0.5, 0.8, the stable windows of a 0.01 scan,
   and the least zeta_roll for margins 0, 0.05 and 0.1 1/s (optimizer, checked
   against the scan).
4. ``hammond``: Hammond's articulated rotor (``hammond1974``, 100-400 rpm,
   5 rpm, ``C_y = C_x/2``): the 25 x 21 plane ``lag_damper_n_m_s_per_rad x
   hub_damping_x_n_s_per_m`` beside an ``eigen_sweep`` of each point's model
   (the per-model route; every seventh point, scaled to the plane), and the
   least lag damper for margins 0, 0.1, 0.2, 0.3 1/s against a bisection
   (Brent) on ``c_lag`` of ``eigen_sweep``.

Run: ``python benchmarks/bench_design.py [--repeat 3] [--only plane|optimize|damping|hammond]``.
"""

import argparse
import statistics
import time

import numpy as np
from scipy.optimize import brentq

from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.optimize import optimize_design
from groundres.runtime.parameters import Model, load_model
from groundres.runtime.plane import best_point, stability_plane
from groundres.runtime.studies import location_study

RPM = np.arange(250.0, 700.1, 5.0)
DAMPED = Model(zeta_roll=0.082, zeta_pitch=0.0529)
TIE = "zeta_pitch=0.645*zeta_roll"


def _grid(start, stop, step):
    return np.round(np.arange(start, stop + step / 2, step), 10)


def _timed(function, repeat):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return result, times


def _summary(times):
    return f"median {statistics.median(times):.2f} s (min {min(times):.2f}, max {max(times):.2f}, {len(times)} runs)"


def bench_plane(repeat):
    print("## 41 x 41 planes over 91 speeds")
    xi1, xi2 = np.linspace(0.01, 0.09, 41), np.linspace(0.15, 0.35, 41)
    stability_plane(DAMPED, RPM[:2], "xi1", xi1[:2], "xi2", xi2[:2])  # load the generated code once
    frame, plane_times = _timed(lambda: stability_plane(DAMPED, RPM, "xi1", xi1, "xi2", xi2), repeat)
    study, study_times = _timed(lambda: location_study(DAMPED, xi1, xi2, RPM), repeat)
    same = np.allclose(frame["max_sigma_body_roll_per_s"], study["max_sigma_roll_per_s"], rtol=1e-12)
    print(f"xi1 x xi2: {frame.attrs['eigen_evaluations']} eigen evaluations")
    print(f"  stability_plane  {_summary(plane_times)}")
    print(f"  location_study   {_summary(study_times)}  (same roll results: {same})")
    print(f"  ratio plane / location_study: {statistics.median(plane_times) / statistics.median(study_times):.2f}")
    zeta = np.linspace(0.0, 0.8, 41)
    _, damping_times = _timed(lambda: stability_plane(DAMPED, RPM, "zeta_roll", zeta, "zeta_pitch", zeta), repeat)
    print(f"zeta_roll x zeta_pitch: stability_plane {_summary(damping_times)}")


def bench_optimize(repeat):
    print("## optimizer against the 0.01-step plane (support damping, xi1 0.01-0.2, xi2 0.1-0.5, 91 speeds)")
    xi1, xi2 = _grid(0.01, 0.2, 0.01), _grid(0.1, 0.5, 0.01)
    frame, plane_times = _timed(lambda: stability_plane(DAMPED, RPM, "xi1", xi1, "xi2", xi2), 1)
    best = best_point(frame)
    result, times = _timed(lambda: optimize_design(DAMPED, RPM, {"xi1": (0.01, 0.2), "xi2": (0.1, 0.5)}), repeat)
    print(f"plane: best xi1 = {best['xi1']:g}, xi2 = {best['xi2']:g}: {best['max_sigma_per_s']:.5f} 1/s at "
          f"{best['rpm_at_max']:g} rpm; {frame.attrs['eigen_evaluations']} eigen evaluations, {plane_times[0]:.2f} s")
    print(f"optimizer: xi1 = {result.optimum['xi1']:.5f}, xi2 = {result.optimum['xi2']:.5f}: {result.worst_sigma_per_s:.5f} 1/s "
          f"at {result.rpm_at_worst:g} rpm ({result.mode_at_worst}); {result.eigen_evaluations} eigen evaluations "
          f"({result.eigen_evaluations / frame.attrs['eigen_evaluations']:.1%} of the plane's), {result.iterations} IPOPT "
          f"iterations, best from {result.starts_at_best} of {len(result.starts)} starts; {_summary(times)}")
    fine = np.arange(250.0, 700.01, 0.5)
    on_fine = stability_plane(DAMPED, fine, "xi1", [result.optimum["xi1"]], "xi2", [result.optimum["xi2"]]).iloc[0]
    plane_fine = stability_plane(DAMPED, fine, "xi1", [best["xi1"]], "xi2", [best["xi2"]]).iloc[0]
    print(f"on a 0.5-rpm grid: optimum {on_fine['max_sigma_per_s']:.5f} 1/s at {on_fine['rpm_at_max']:g} rpm; "
          f"plane's best point {plane_fine['max_sigma_per_s']:.5f} 1/s at {plane_fine['rpm_at_max']:g} rpm")


def bench_damping(repeat):
    print("## how much landing-gear damping? (zeta_pitch = 0.645 zeta_roll, 91 speeds)")
    zeta = _grid(0.0, 0.99, 0.01)
    for xi1 in (0.04, 0.1):
        model = Model(xi1=xi1)
        scan = stability_plane(model, RPM, "zeta_roll", zeta, "xi1", [xi1], ties=[TIE])
        quoted = scan[np.isin(np.round(scan["zeta_roll"], 10), (0.2, 0.3, 0.5, 0.8))]
        print(f"xi1 = {xi1:g}: " + "; ".join(f"zeta_roll {r.zeta_roll:g}: {r.max_sigma_per_s:+.4f} 1/s at {r.rpm_at_max:g} rpm"
                                             for r in quoted.itertuples()))
        for margin in (0.0, 0.05, 0.1):
            ok = scan["max_sigma_per_s"].to_numpy() <= -margin
            edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(int), [0]])))
            windows = [(zeta[a], zeta[b - 1]) for a, b in zip(edges[::2], edges[1::2])]
            result, times = _timed(lambda: optimize_design(model, RPM, {"zeta_roll": (0.0, 0.99)}, minimize="zeta_roll",
                                                            margin=margin, ties=[TIE]), repeat)
            answer = (f"least zeta_roll {result.optimum['zeta_roll']:.4f}, worst {result.worst_sigma_per_s:+.4f} 1/s at "
                      f"{result.rpm_at_worst:g} rpm" if result.feasible else f"infeasible: least worst sigma "
                      f"{result.worst_sigma_per_s:+.4f} 1/s at zeta_roll {result.optimum['zeta_roll']:.4f}")
            print(f"  margin {margin:g}: scan windows {', '.join(f'{a:g}-{b:g}' for a, b in windows) or 'none'}; "
                  f"optimizer: {answer}; {result.eigen_evaluations} eigen evaluations, {_summary(times)}")
        least = scan.loc[scan["max_sigma_per_s"].idxmin()]
        print(f"  scan's least worst sigma {least['max_sigma_per_s']:+.4f} 1/s at zeta_roll {least['zeta_roll']:g}")


def bench_hammond(repeat):
    print("## Hammond's rotor: lag damper x hub damping (C_y = C_x/2), 100-400 rpm, 61 speeds")
    hammond, rpm = load_model("hammond1974"), np.arange(100.0, 400.1, 5.0)
    tie = "hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m"
    c_lag, c_x = np.arange(0.0, 6001.0, 250.0), np.arange(0.0, 80001.0, 4000.0)

    def damped(c, x):
        return hammond.replace(lag_damper_n_m_s_per_rad=c, hub_damping_x_n_s_per_m=x, hub_damping_y_n_s_per_m=0.5 * x)

    frame, plane_times = _timed(lambda: stability_plane(hammond, rpm, "lag_damper_n_m_s_per_rad", c_lag, "hub_damping_x_n_s_per_m",
                                                        c_x, ties=[tie]), repeat)
    sample = frame.iloc[::7]
    sweeps, sweep_times = _timed(lambda: [eigen_sweep(damped(r.x, r.y), rpm)["sigma_per_s"].max() for r in sample.itertuples()], repeat)
    per_point = statistics.median(sweep_times) / len(sample)
    print(f"plane {len(frame)} points: {frame.attrs['eigen_evaluations']} eigen evaluations, {_summary(plane_times)}")
    print(f"  eigen_sweep per point: median {per_point * 1e3:.1f} ms ({len(sample)} points), so {per_point * len(frame):.2f} s "
          f"for the plane, ratio {per_point * len(frame) / statistics.median(plane_times):.1f}; largest difference of the worst "
          f"sigma {np.abs(np.array(sweeps) - sample['max_sigma_per_s'].to_numpy()).max():.1e} 1/s")

    def worst(c):
        return eigen_sweep(hammond.replace(lag_damper_n_m_s_per_rad=c), rpm)["sigma_per_s"].max()

    for margin in (0.0, 0.1, 0.2, 0.3):
        result, times = _timed(lambda: optimize_design(hammond, rpm, {"lag_damper_n_m_s_per_rad": (0.0, 10000.0)},
                                                        minimize="lag_damper_n_m_s_per_rad", margin=margin), repeat)
        least = result.optimum["lag_damper_n_m_s_per_rad"]
        bisected = brentq(lambda c: worst(c) + margin, 0.0, 6000.0, xtol=1e-6)
        print(f"  margin {margin:g}: least c_lag {least:.2f} N m s/rad (bisection {bisected:.2f}, {abs(least / bisected - 1):.1e} "
              f"relative), worst {result.worst_sigma_per_s:+.4f} 1/s at {result.rpm_at_worst:g} rpm ({result.mode_at_worst}); "
              f"{result.eigen_evaluations} eigen evaluations, {_summary(times)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", choices=("plane", "optimize", "damping", "hammond"))
    args = parser.parse_args()
    for name, bench in (("plane", bench_plane), ("optimize", bench_optimize), ("damping", bench_damping), ("hammond", bench_hammond)):
        if args.only in (None, name):
            bench(args.repeat)


if __name__ == "__main__":
    main()
