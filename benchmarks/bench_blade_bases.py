"""The blade's two bases side by side: cost of an eigenanalysis sweep and of a block of blade modes.

- sweep: ``eigen.eigen_sweep`` of the baseline over 440-620 rpm in steps of
  0.5 rpm (361 speeds, the convergence table's grid) in each basis;
- block: ``blade_modes.rotating_modes`` at ``BLOCK`` = 1024 operating points
  (a quarter of a study's block, ``eigen.BLOCK_POINTS``), speeds from
  250 to 700 rpm.

Each is timed ``--repeat`` times (median), and the ratio to the published
basis (cantilever, 8 functions) is printed with the machine, its load and
the BLAS threads asked for (``OPENBLAS_NUM_THREADS``): the finite-element
eigenproblems (``numpy.linalg.eigh`` on stacks of ``2E x 2E`` matrices) slow
down many times on a loaded machine when OpenBLAS runs them on several threads.
Run: ``python benchmarks/bench_blade_bases.py [--repeat 5]``.
"""

import argparse
import os
import statistics
import time

import numpy as np
from bench_locations import machine

from groundres.runtime.blade_modes import rotating_modes
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.operating_point import blade_alpha, rpm_to_rad_s, stiffness_ratio
from groundres.runtime.parameters import Model

PEAK_RPM = np.arange(440.0, 620.25, 0.5)
#: (basis, functions or elements); the first is the published method, the reference of the ratios.
CASES = (("cantilever", 8), ("cantilever", 16), ("fe", 10), ("fe", 20), ("fe", 40))
BLOCK = 1024


def _median(run, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timings per case (the median is printed)")
    args = parser.parse_args()
    base = Model()
    Omega = rpm_to_rad_s(np.linspace(250.0, 700.0, BLOCK))
    alpha, khat = blade_alpha(base, Omega), stiffness_ratio(base, base.K1, Omega)
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    print(f"{machine()}, load average {os.getloadavg()[0]:.1f}, OPENBLAS_NUM_THREADS {threads}")
    print(f"| basis | n | sweep of 361 speeds | ratio | {BLOCK} blade modes | ratio |")
    print("|---|---|---|---|---|---|")
    reference = None
    for basis, size in CASES:
        model = Model(blade_basis=basis, **{"modes" if basis == "cantilever" else "elements": size})
        sweep = _median(lambda: eigen_sweep(model, PEAK_RPM), args.repeat)
        block = _median(lambda: rotating_modes(alpha, khat, base.xi1, base.xi2, size, basis=basis), args.repeat)
        reference = reference or (sweep, block)
        print(f"| {basis} | {size} | {sweep:.3f} s | {sweep / reference[0]:.1f}x | {block:.3f} s | {block / reference[1]:.1f}x |")


if __name__ == "__main__":
    main()
