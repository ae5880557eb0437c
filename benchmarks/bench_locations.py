"""Location study (10 x 21 locations x 91 speeds): vectorized runtime versus a per-point loop.

Both routes use the same generated functions and the same mode labelling:

- vectorized: ``studies.location_study``, every point in stacked calls
  (blocks of ``eigen.BLOCK_POINTS``);
- per point: a plain Python loop calling ``eigen.linear_system`` for one
  ``(xi1, xi2, rpm)`` at a time, NumPy ``eig`` of its state matrix, then the
  same tracking along speed per location.

The loop runs over a sample of locations (``--sample``) and its time is
scaled to all 210; results of the sampled locations are checked equal. A
round times ``--repeat`` vectorized studies (median) against the sampled loop;
``--rounds`` rounds give the range of the ratio, printed with the machine.
Run: ``python benchmarks/bench_locations.py [--rounds 3] [--repeat 5] [--sample 6]``.
"""

import argparse
import os
import platform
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
    lams, vecs, weights, omegas = [], [], [], []
    for rpm in RPM:
        system = eigen.linear_system(model, np.array([rpm]), xi1, xi2)
        lam, vec = eigen.oscillatory_modes(eigen.state_matrix(system.M, system.C, system.K))
        lams.append(lam[0])
        vecs.append(vec[0])
        weights.append(eigen.kinetic_energy_weights(model, system.M[0]))
        omegas.append(system.Omega[0])
    tracked, _ = eigen.track_modes(np.array(lams), np.array(vecs), np.array(weights))
    sigma = tracked[:, eigen.MODE_LABELS.index("body_roll")].real * np.array(omegas)
    return sigma.max(), RPM[np.argmax(sigma)]


def machine():
    """The processor and the cores this process may use, for the record."""
    name = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            name = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{name}, {len(os.sched_getaffinity(0))} cores usable, {platform.system()} {platform.release()}"


def one_round(model, repeat, sample, rng):
    """``(median vectorized s, per-point loop s scaled to every location)`` of one round."""
    vectorized = []
    for _ in range(repeat):
        start = time.perf_counter()
        study = location_study(model, XI1, XI2, RPM)
        vectorized.append(time.perf_counter() - start)
    per_location = []
    for i in rng.choice(len(study), size=sample, replace=False):
        row = study.iloc[i]
        start = time.perf_counter()
        sigma, rpm = per_point_location(model, row.xi1, row.xi2)
        per_location.append(time.perf_counter() - start)
        assert abs(sigma - row.max_sigma_roll_per_s) <= 1e-9 * max(1.0, abs(sigma)) and rpm == row.rpm_at_max_roll
    return statistics.median(vectorized), statistics.median(per_location) * len(study), vectorized


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds, each giving one ratio")
    parser.add_argument("--repeat", type=int, default=5, help="vectorized studies timed per round (median)")
    parser.add_argument("--sample", type=int, default=6, help="locations timed in the per-point loop per round")
    args = parser.parse_args()
    model = Model()
    location_study(model, XI1[:2], XI2[:2], RPM)  # load / compile the generated code once
    rng = np.random.default_rng(0)
    print(f"machine: {machine()}")
    print(f"points: {len(XI1) * len(XI2)} locations x {len(RPM)} speeds = {len(XI1) * len(XI2) * len(RPM)}")
    rounds = []
    for k in range(args.rounds):
        vectorized, loop, times = one_round(model, args.repeat, args.sample, rng)
        rounds.append((vectorized, loop))
        print(f"round {k + 1}: vectorized median {vectorized:.3f} s (min {min(times):.3f}, max {max(times):.3f}, "
              f"{args.repeat} runs); per-point loop {loop:.1f} s scaled from {args.sample} locations; "
              f"ratio {loop / vectorized:.1f}x; sampled results equal")
    ratios = [loop / vectorized for vectorized, loop in rounds]
    print(f"vectorized: {min(v for v, _ in rounds):.3f}-{max(v for v, _ in rounds):.3f} s; per-point loop: "
          f"{min(p for _, p in rounds):.1f}-{max(p for _, p in rounds):.1f} s; "
          f"ratio {min(ratios):.0f}x to {max(ratios):.0f}x over {len(rounds)} rounds")


if __name__ == "__main__":
    main()
