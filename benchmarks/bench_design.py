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

Run: ``python benchmarks/bench_design.py [--repeat 3] [--only plane|optimize|damping]``.
"""

import argparse
import statistics
import time

import numpy as np

from groundres.runtime.optimize import optimize_design
from groundres.runtime.parameters import Model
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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", choices=("plane", "optimize", "damping"))
    args = parser.parse_args()
    for name, bench in (("plane", bench_plane), ("optimize", bench_optimize), ("damping", bench_damping)):
        if args.only in (None, name):
            bench(args.repeat)


if __name__ == "__main__":
    main()
