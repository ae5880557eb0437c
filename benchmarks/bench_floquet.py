"""Floquet sweep speed: 81 rotor speeds (300-700 rpm, 5 rpm) of the four-bladed rotor, 12 states, one damper inoperative.

Times ``floquet.floquet_sweep`` (operating points, the transition matrices on
the usable cores, multipliers, frequencies, labels) beside the multiblade
``eigen.eigen_sweep`` of the same rotor with identical blades (its baseline),
medians over ``--repeat`` runs, each on a new model so that no operating
point is cached; then the stages of one sweep: operating points
(``periodic_system``), integration (``_transitions``), analysis. ``--threads``
sets the threads of the mapped integration (default: the usable cores).

Goal: 81 speeds in under 5 s on 2 cores.

Run: ``python benchmarks/bench_floquet.py [--repeat 5] [--threads 1]``.
"""

import argparse
import os
import platform
import statistics
import time

import numpy as np

from groundres.runtime import evaluate, floquet
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.parameters import Model
from groundres.runtime.periodic import periodic_system

RPM = np.arange(300.0, 700.1, 5.0)
ROTOR = Model(xi1=0.04, zeta_roll=0.20, zeta_pitch=0.0529)


def _median(function, repeat):
    times = []
    for i in range(repeat):
        start = time.perf_counter()
        function(i)
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times), max(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--threads", type=int, default=None, help="threads of the mapped integration")
    args = parser.parse_args()
    evaluate.set_threads(args.threads)
    failed = ROTOR.replace(blade_damping_scale=(0.0, 1.0, 1.0, 1.0))
    floquet.floquet_sweep(failed, RPM[:2])  # load the generated code and build the integrator once
    eigen_sweep(ROTOR, RPM[:2])
    # each run a new model (another roll damping), so that no operating point comes from the cache
    sweep = _median(lambda i: floquet.floquet_sweep(failed.replace(zeta_roll=0.2 + 1e-6 * (i + 1)), RPM), args.repeat)
    baseline = _median(lambda i: eigen_sweep(ROTOR.replace(zeta_roll=0.2 + 1e-6 * (i + 1)), RPM), args.repeat)
    model = failed.replace(zeta_roll=0.3)
    start = time.perf_counter()
    systems = [periodic_system(model, float(r)) for r in RPM]
    built = time.perf_counter()
    Phi = floquet._transitions(systems)
    integrated = time.perf_counter()
    weights = floquet.fixed_frame_weights(model)
    for P in Phi:
        floquet._rows_at(P, weights, model.blades)
    analysed = time.perf_counter()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, load average {load:.1f}, "
          f"threads {evaluate.threads()}")
    print(f"floquet_sweep, {RPM.size} speeds, one damper inoperative: median {sweep[0]:.2f} s "
          f"(min {sweep[1]:.2f}, max {sweep[2]:.2f}, {args.repeat} runs); goal < 5 s")
    print(f"eigen_sweep, identical blades, same speeds: median {baseline[0]:.3f} s; ratio {sweep[0] / baseline[0]:.0f}x")
    print(f"stages: operating points {built - start:.2f} s, transition matrices {integrated - built:.2f} s, "
          f"multipliers and frequencies {analysed - integrated:.2f} s")


if __name__ == "__main__":
    main()
