"""Benchmark of the time domain: generated code + IDAS against SciPy on a lambdified right-hand side.

The same simulations (same equations, same tolerances, 100 revolutions):

(a) ``groundres.runtime.timedomain.simulate``: the generated C functions,
    CasADi's IDAS on the implicit DAE (and CVODES on the explicit form);
(b) ``scipy.integrate.solve_ivp`` on ``x' = (Y', M^-1 F)`` with ``M`` and
    ``F`` the SymPy expressions of ``derive/nonlinear.py`` turned into NumPy
    functions by ``sympy.lambdify`` (one ``numpy.linalg.solve`` per call).

The answers are checked equal (states within ``ANSWER_TOLERANCE`` of each
other relative to their largest value, same verdict) before any time is
reported. Times are medians over ``--repeat`` runs; the ratio is (b)/(a).
Also measured: the median 100-revolution run over a grid of map cells; the
first run on a machine (an empty cache: the C library and the integrators are
compiled) against a later one; (``--precision``) error against a tight
reference and time of IDAS and RK45 over a range of tolerances (the same
tolerance does not give the same accuracy); (``--map``) a full 46 x 100
stability map on ``--jobs`` cores.

``--against DIR`` measures, side by side, this tree and the one whose
``groundres`` package is in ``DIR`` (e.g. ``git archive main runtime generated
derive`` unpacked into ``DIR/groundres``): the per-run time over the map cells
and a small map in one process (``--map-grid``), in CPU time, in alternating
child processes, ``--rounds`` times each; it prints the medians and their ratio.

Reproduce (from the repository root)::

    python benchmarks/bench_timedomain.py --precision --map --jobs 2
    python benchmarks/bench_timedomain.py --against /tmp/before --rounds 5

This script may import SymPy and the derivation; the runtime it measures never does.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from groundres.derive import nonlinear
from groundres.runtime import generated
from groundres.runtime import timedomain as td
from groundres.runtime.parameters import Model
from groundres.runtime.timedomain import judge

MODEL = Model(zeta_roll=0.082, zeta_pitch=0.0529)
#: Cases of the comparison with SciPy: runs that stay bounded (SciPy has no
#: divergence handling), stable and self-sustained, 100 revolutions each.
CASES = [(300.0, 5.0), (450.0, 2.0), (650.0, 3.0), (700.0, 5.0)]
#: Cells of the per-run timing: the kind of mix a stability map contains.
MAP_CELLS = [(r, a) for r in (300.0, 400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0) for a in (0.3, 1.0, 3.0, 10.0)]
RTOL, ATOL = td.constants.DEFAULT_RTOL, td.constants.DEFAULT_ATOL
ANSWER_TOLERANCE = 1e-3


def lambdified_rhs(system):
    """``f(tau, x)`` from ``sympy.lambdify`` of the derived ``M`` and ``F`` (the same equations as generated/)."""
    N = system.blades
    n = N + 2
    M, F, _ = nonlinear.mass_and_forcing(N, system.elastomer, system.kinematics)
    q, qd, _ = nonlinear.state_symbols(N)
    parameters = list(nonlinear.PARAMETERS) + list(nonlinear.modal_integral_symbols(N))
    tau = sp.Symbol("tau", real=True)
    args = [tau, *q, *qd, *parameters]
    mass = sp.lambdify(args, M, "numpy", cse=True)
    forcing = sp.lambdify(args, F, "numpy", cse=True)
    p = list(system.p)

    def f(t, x):
        values = [t, *x, *p]
        return np.concatenate([x[n:], np.linalg.solve(mass(*values), np.ravel(forcing(*values)))])

    return f


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def compare_with_scipy(repeat, methods):
    """Rows ``(rpm, roll0, verdict, t_idas, t_cvodes, {method: (t_scipy, error, nfev)})``; answers checked equal."""
    rows = []
    for rpm, roll0 in CASES:
        td.simulate(MODEL, rpm, roll0)  # warm: load functions, build integrators
        td.simulate(MODEL, rpm, roll0, solver="cvodes")
        t_idas, ours = median_time(lambda: td.simulate(MODEL, rpm, roll0), repeat)
        t_cvodes, theirs_cv = median_time(lambda: td.simulate(MODEL, rpm, roll0, solver="cvodes"), repeat)
        assert ours.status == 0, (rpm, roll0, ours.message)
        error_cv = np.abs(theirs_cv.state - ours.state).max() / np.abs(ours.state).max()
        assert error_cv < ANSWER_TOLERANCE and theirs_cv.verdict.verdict == ours.verdict.verdict, (rpm, roll0, error_cv)
        rhs = lambdified_rhs(ours.system)
        system, N = ours.system, ours.system.blades
        scipy = {}
        for method in methods:
            t_scipy, sol = median_time(
                lambda: solve_ivp(rhs, (0.0, ours.tau[-1]), ours.state[0], method=method, t_eval=ours.tau, rtol=RTOL, atol=ATOL),
                max(1, repeat // 5),
            )
            assert sol.success, (rpm, roll0, method, sol.message)
            error = np.abs(sol.y.T - ours.state).max() / np.abs(ours.state).max()
            assert error < ANSWER_TOLERANCE, (rpm, roll0, method, error)
            theirs = judge(sol.t / system.Omega, sol.y[N + 1], system.deflection_m(sol.y[:N].T), 0, "",
                           td.negative_stiffness_onset_m(MODEL), 2 * np.pi / system.Omega, atol=ATOL)
            assert theirs.verdict == ours.verdict.verdict, (rpm, roll0, method, theirs, ours.verdict)
            scipy[method] = (t_scipy, error, sol.nfev)
        rows.append((rpm, roll0, ours.verdict.verdict, t_idas, t_cvodes, scipy))
    return rows


def map_cell_times(repeat):
    for cell in MAP_CELLS:
        td.simulate(MODEL, *cell)
    medians = []
    for cell in MAP_CELLS:
        medians.append(median_time(lambda: td.simulate(MODEL, *cell), repeat)[0])
    return medians


def precision(repeat, tolerances=(1e-5, 1e-6, 1e-7, 1e-8)):
    """Rows ``(rpm, roll0, tol, idas_error, t_idas, rk45_error, t_rk45)``: errors against ``rtol = 1e-11``, relative to the largest state."""
    rows = []
    for rpm, roll0 in CASES:
        reference = td.simulate(MODEL, rpm, roll0, rtol=1e-11, atol=1e-13)
        scale = np.abs(reference.state).max()
        rhs = lambdified_rhs(reference.system)
        for tol in tolerances:
            td.simulate(MODEL, rpm, roll0, rtol=tol, atol=tol * 1e-2)
            t_idas, ours = median_time(lambda: td.simulate(MODEL, rpm, roll0, rtol=tol, atol=tol * 1e-2), repeat)
            t_rk45, sol = median_time(
                lambda: solve_ivp(rhs, (0.0, reference.tau[-1]), reference.state[0], method="RK45", t_eval=reference.tau,
                                  rtol=tol, atol=tol * 1e-2),
                1,
            )
            rows.append((rpm, roll0, tol, np.abs(ours.state - reference.state).max() / scale, t_idas,
                         np.abs(sol.y.T - reference.state).max() / scale, t_rk45))
    return rows


def first_run():
    """Wall times (s) of one 100-revolution run in a new process: with an empty cache, then again."""
    script = "from groundres.runtime.timedomain import simulate; from groundres.runtime.parameters import Model; simulate(Model(), 450, 2.0)"
    times = []
    with tempfile.TemporaryDirectory() as cache:
        for _ in range(2):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-c", script], check=True, env={**os.environ, "GROUNDRES_CACHE": cache})
            times.append(time.perf_counter() - start)
    return times


#: A child of ``--against``: per-cell medians of 100-revolution runs, and a small map in this process (jobs=1),
#: in CPU time of the process (``time.process_time``: on a shared machine, less sensitive to the others' load).
#: It uses only what every version of the API has: ``simulate(model, rpm, roll0)`` and ``stability_map``.
SIDE_BY_SIDE = """
import json, statistics, sys, time
import numpy as np
from groundres.runtime.parameters import Model
from groundres.runtime.timedomain import simulate
try:
    from groundres.runtime.timedomain import stability_map
except ImportError:
    from groundres.runtime.stability_map import stability_map
model = Model(zeta_roll=0.082, zeta_pitch=0.0529)
cells, repeat, grid = json.loads(sys.argv[1])
for cell in cells:
    simulate(model, *cell)
medians = []
for cell in cells:
    times = []
    for _ in range(repeat):
        start = time.process_time()
        simulate(model, *cell)
        times.append(time.process_time() - start)
    medians.append(statistics.median(times))
rpm, roll0 = (np.arange(*g) for g in grid)
stability_map(model, rpm[:1], roll0[:1], jobs=1, progress=False)
start = time.process_time()
frame = stability_map(model, rpm, roll0, jobs=1, progress=False)
print(json.dumps({"cells": medians, "map_s": time.process_time() - start, "verdicts": frame["verdict"].tolist()}))
"""


def side_by_side(other, rounds, repeat, grid):
    """``{tree: [round results]}`` of :data:`SIDE_BY_SIDE` in this tree and in ``other``, alternating."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    results = {"before (--against)": [], "this tree": []}
    for _ in range(rounds):
        for name, path in (("before (--against)", other), ("this tree", None)):
            env = {**os.environ, "PYTHONPATH": path} if path else dict(os.environ)
            done = subprocess.run([sys.executable, "-c", SIDE_BY_SIDE, json.dumps([MAP_CELLS, repeat, grid])], env=env,
                                  capture_output=True, text=True, cwd=path or here, check=True)
            results[name].append(json.loads(done.stdout.splitlines()[-1]))
    return results


def full_map(jobs):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "map.csv")
        command = [os.path.join(os.path.dirname(sys.executable), "groundres"), "stability-map", "--rpm", "250:700:10",
                   "--roll0-deg", "0.1:10:0.1", "--jobs", str(jobs), "--no-progress", "--out", out]
        start = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True)
        elapsed = time.perf_counter() - start
        if done.returncode != 0:
            raise RuntimeError(done.stderr)
        return elapsed, done.stdout.strip()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=11, help="runs per timing (median)")
    parser.add_argument("--methods", default="RK45,LSODA,BDF", help="solve_ivp methods of (b), comma-separated (default RK45,LSODA,BDF)")
    parser.add_argument("--precision", action="store_true", help="also measure error and time of IDAS and RK45 against tolerance")
    parser.add_argument("--map", action="store_true", help="also time the full 46 x 100 stability map")
    parser.add_argument("--jobs", type=int, default=2, help="cores for the map (default 2)")
    parser.add_argument("--against", metavar="DIR", help="only the side-by-side per-run and small-map timing against the tree in DIR")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of --against, alternating the trees (default 5)")
    parser.add_argument("--map-grid", type=float, nargs=6, default=[400, 700, 50, 0.5, 10.01, 1.5], metavar=("RPM0", "RPM1", "STEP",
                        "ROLL0", "ROLL1", "STEP"), help="small map of --against, numpy.arange ranges (default 400 700 50 0.5 10.01 1.5)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    if args.against:
        grid = [args.map_grid[:3], args.map_grid[3:]]
        results = side_by_side(args.against, args.rounds, args.repeat, grid)
        print(f"side by side, {args.rounds} alternating rounds, {len(MAP_CELLS)} map cells x {args.repeat} runs of 100 revs, "
              f"and a {grid} map on one core; cores {os.cpu_count()}")
        medians = {}
        for name, rounds in results.items():
            per_run = [statistics.median(r["cells"]) for r in rounds]
            maps = [r["map_s"] for r in rounds]
            medians[name] = (statistics.median(per_run), statistics.median(maps))
            print(f"  {name:20s} per-run median {medians[name][0] * 1e3:6.2f} ms (rounds {min(per_run) * 1e3:.2f}-{max(per_run) * 1e3:.2f}); "
                  f"map {medians[name][1]:6.2f} s (rounds {min(maps):.2f}-{max(maps):.2f})")
        (b_run, b_map), (a_run, a_map) = medians.values()
        same = all(r["verdicts"] == results["before (--against)"][0]["verdicts"] for rs in results.values() for r in rs)
        print(f"  ratio this/before: per-run {a_run / b_run:.3f}, map {a_map / b_map:.3f}; same verdicts in every map: {same}")
        return
    print(f"backend {generated.backend()}, rtol {RTOL:g}, atol {ATOL:g}, 100 revs per run, cores {os.cpu_count()}")
    methods = args.methods.split(",")
    print(f"\n(a) generated + IDAS (and CVODES) vs (b) solve_ivp on a lambdified rhs; medians of {args.repeat} (b: of {max(1, args.repeat // 5)})")
    print("rpm  roll0  verdict      IDAS ms  CVODES ms  " + "  ".join(f"{m:>7s} ms  ratio  rel.diff" for m in methods))
    ratios = {m: [] for m in methods}
    for rpm, roll0, verdict, a, cv, scipy in compare_with_scipy(args.repeat, methods):
        cells = []
        for m in methods:
            b, error, _ = scipy[m]
            ratios[m].append(b / a)
            cells.append(f"{b * 1e3:10.0f} {b / a:6.0f} {error:9.1e}")
        print(f"{rpm:4.0f} {roll0:5.1f}  {verdict:11s} {a * 1e3:8.1f} {cv * 1e3:10.1f}  " + "  ".join(cells))
    for m in methods:
        print(f"median ratio (b: {m})/(a: IDAS): {statistics.median(ratios[m]):.0f}x")
    medians = map_cell_times(args.repeat)
    print(f"\n100-rev runs over {len(MAP_CELLS)} map cells (rpm 300-700 x roll0 0.3-10 deg): "
          f"median {statistics.median(medians) * 1e3:.1f} ms, mean {np.mean(medians) * 1e3:.1f} ms, "
          f"max {max(medians) * 1e3:.1f} ms")
    cold, warm = first_run()
    print(f"\none run in a new process (450 rpm, 2 deg, 100 revs): {cold:.1f} s with an empty cache (compiling), {warm:.1f} s after")
    if args.precision:
        print("\nerror against rtol 1e-11 (max over the run, relative to the largest state) and time; atol = rtol/100")
        print("rpm  roll0    tol   IDAS err  IDAS ms   RK45 err  RK45 ms")
        rows = precision(max(1, args.repeat // 2))
        for rpm, roll0, tol, e_idas, t_idas, e_rk45, t_rk45 in rows:
            print(f"{rpm:4.0f} {roll0:5.1f} {tol:6.0e} {e_idas:10.1e} {t_idas * 1e3:8.1f} {e_rk45:10.1e} {t_rk45 * 1e3:8.0f}")
        print("equal accuracy: the fastest RK45 run at least as accurate as IDAS at the default tolerances")
        equal = []
        for rpm, roll0 in CASES:
            case = [row for row in rows if row[:2] == (rpm, roll0)]
            e_default, t_default = next((row[3], row[4]) for row in case if row[2] == RTOL)
            matching = [row for row in case if row[5] <= e_default]
            if matching:
                _, _, tol, _, _, e_rk45, t_rk45 = min(matching, key=lambda row: row[6])
                equal.append(t_rk45 / t_default)
                print(f"  {rpm:.0f} rpm {roll0:g} deg: IDAS {e_default:.1e} in {t_default * 1e3:.1f} ms, RK45 at rtol {tol:g} "
                      f"{e_rk45:.1e} in {t_rk45 * 1e3:.0f} ms: {equal[-1]:.0f}x")
            else:
                print(f"  {rpm:.0f} rpm {roll0:g} deg: no RK45 run as accurate as IDAS's {e_default:.1e}")
        if equal:
            print(f"median ratio at equal accuracy (RK45/IDAS): {statistics.median(equal):.0f}x")
    if args.map:
        elapsed, summary = full_map(args.jobs)
        print(f"\nstability map 46 x 100 (250:700:10 rpm x 0.1:10:0.1 deg, 100 revs) on {args.jobs} cores: {elapsed:.1f} s")
        print(f"  {summary}")


if __name__ == "__main__":
    main()
