"""Location study (10 x 21 locations x 91 speeds): vectorized runtime versus a per-point loop.

Both routes use the same generated functions and the same mode labelling:

- vectorized: ``studies.location_study``, every point in one stacked call;
- per point: a plain Python loop calling ``eigen.linear_system`` for one
  ``(xi1, xi2, rpm)`` at a time, NumPy ``eig`` of its state matrix, then the
  same tracking along speed per location.

The loop runs over a sample of locations (``--sample``) and its time is
scaled to all 210; results of the sampled locations are checked equal.
Run: ``python benchmarks/bench_locations.py [--repeat 5] [--sample 6]``.
"""

import argparse
import statistics
import time

import numpy as np

from groundres.runtime import eigen
from groundres.runtime.parameters import Model
from groundres.runtime.studies import location_study

XI1 = np.round(np.arange(0.01, 0.1001, 0.01), 10)
XI2 = np.round(np.arange(0.15, 0.3501, 0.01), 10)
RPM = np.arange(250.0, 700.1, 5.0)


def per_point_location(model, xi1, xi2):
    """Worst roll sigma (1/s) and its rpm at one location, one speed at a time."""
    lams, vecs, masses, omegas = [], [], [], []
    for rpm in RPM:
        system = eigen.linear_system(model, np.array([rpm]), xi1, xi2)
        lam, vec = eigen.oscillatory_modes(eigen.state_matrix(system.M, system.C, system.K))
        lams.append(lam[0])
        vecs.append(vec[0])
        masses.append(np.diagonal(system.M[0]))
        omegas.append(system.Omega[0])
    tracked = eigen.track_modes(np.array(lams), np.array(vecs), np.array(masses))
    sigma = tracked[:, eigen.MODE_LABELS.index("body_roll")].real * np.array(omegas)
    return sigma.max(), RPM[np.argmax(sigma)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sample", type=int, default=6, help="locations timed in the per-point loop")
    args = parser.parse_args()
    model = Model()
    location_study(model, XI1[:2], XI2[:2], RPM)  # load / compile the generated code once

    vectorized = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        study = location_study(model, XI1, XI2, RPM)
        vectorized.append(time.perf_counter() - start)

    rng = np.random.default_rng(0)
    picks = rng.choice(len(study), size=args.sample, replace=False)
    per_location = []
    for i in picks:
        row = study.iloc[i]
        start = time.perf_counter()
        sigma, rpm = per_point_location(model, row.xi1, row.xi2)
        per_location.append(time.perf_counter() - start)
        assert abs(sigma - row.max_sigma_roll_per_s) <= 1e-9 * max(1.0, abs(sigma)) and rpm == row.rpm_at_max_roll
    loop_total = statistics.median(per_location) * len(study)
    median_vec = statistics.median(vectorized)
    points = len(study) * len(RPM)
    print(f"points: {len(study)} locations x {len(RPM)} speeds = {points}")
    print(f"vectorized location_study: median {median_vec:.3f} s over {args.repeat} runs "
          f"(min {min(vectorized):.3f}, max {max(vectorized):.3f})")
    print(f"per-point loop: median {statistics.median(per_location):.3f} s per location over {args.sample} sampled "
          f"locations -> {loop_total:.1f} s for all {len(study)}")
    print(f"ratio per-point / vectorized: {loop_total / median_vec:.0f}x; sampled results equal")


if __name__ == "__main__":
    main()
