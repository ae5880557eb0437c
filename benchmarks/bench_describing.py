"""Describing-function stability (61 speeds x 100 amplitudes): the whole study, and its refinement two ways.

- the study: ``describing_stability.describing_stability`` with its defaults (400 to 700 rpm by
  5, 0.05 to 5 mm by 0.05), both extrapolations, median of ``--repeat`` runs;
- the refinement of the crossings: all at once (``scipy.optimize.elementwise.find_root`` on
  the vectorized eigenanalysis, as the study does) against one ``scipy.optimize.brentq`` per
  crossing on the eigenanalysis at one point, same tolerances; the roots are checked equal.

Run: ``python benchmarks/bench_describing.py [--repeat 5]``.
"""

import argparse
import os
import statistics
import warnings

import numpy as np
from bench_design import _timed
from bench_locations import machine
from scipy.optimize import brentq

from groundres.runtime import describing_stability as ds
from groundres.runtime.parameters import time_domain_model


def timed(call, repeat):
    """``(median s, last result)`` of ``repeat`` calls."""
    result, times = _timed(call, repeat)
    return statistics.median(times), result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per timing (median)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(f"{machine()}, load average {os.getloadavg()[0]:.1f}")
    for extrapolation in ("polynomial", "tangent"):
        model = time_domain_model(extrapolation=extrapolation)
        seconds, study = timed(lambda: ds.describing_stability(model), args.repeat)
        frame = study.crossings
        print(f"{extrapolation}: study {seconds:.3f} s ({study.rpm.size} x {study.deflection_mm.size} points, "
              f"{len(frame)} crossings)")
        D = study.deflection_mm * 1e-3
        i = np.searchsorted(D, frame["deflection_mm"].to_numpy() * 1e-3) - 1
        rpm = frame["rpm"].to_numpy()
        together, roots = timed(lambda: ds._refine(model, rpm, D[i], D[i + 1]), args.repeat)

        def one_by_one():
            return np.array([brentq(lambda d: float(ds._critical(model, r, d)[0]), lo, hi,
                                    xtol=ds.DEFLECTION_ATOL_M, rtol=ds.DEFLECTION_RTOL) for r, lo, hi in zip(rpm, D[i], D[i + 1])])

        alone, single = timed(one_by_one, max(1, args.repeat // 2))
        assert np.allclose(roots, single, rtol=1e-9, atol=0), np.max(np.abs(roots / single - 1))
        print(f"  refinement of {len(frame)} crossings: together {together:.3f} s, one brentq each {alone:.3f} s, "
              f"ratio {alone / together:.1f}x (roots agree to {np.max(np.abs(roots / single - 1)):.1e})")


if __name__ == "__main__":
    main()
