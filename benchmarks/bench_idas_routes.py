"""Is there a faster route to IDAS than CasADi's interface? scikit-SUNDAE's IDA on the same DAE, against CasADi's.

CasADi 3.8.2 reads ``std::clock`` before and after every call of the
integrator's functions (issue casadi/casadi#2703). scikit-SUNDAE (``sksundae``,
SUNDIALS' IDA through Cython, on PyPI) has no such timer, but calls the
residual and the Jacobian as Python functions. Both integrate the same
100-revolution run (the generated DAE of the nonlinear law and kinematics,
``x = (Y, Y')``, ``z = Y''``, ``0 = (x' - ode, alg)``) in one call over the
whole output grid, at the default tolerances:

(a) CasADi's IDAS, its functions compiled (``runtime.integrators``, as the runs use);
(b) ``sksundae.ida.IDA``: residual ``F(t, y, y') = (y'_x - ode, alg)`` through a
    ``FunctionBuffer`` of the generated C ``dae``, Jacobian ``dF/dy + c_j dF/dy'``
    through a ``FunctionBuffer`` of its CasADi expression; the algebraic states
    out of the error test, consistent ``y'`` computed by IDA (``calc_initcond="yp0"``).

It reports the time per run (median of ``--repeat``), the steps and residual
calls, the cost per residual call of each route, and the largest difference
of the two trajectories relative to the largest state, against the
difference of either from a run at rtol 1e-11.

Reproduce: ``pip install scikit-sundae``, then ``python benchmarks/bench_idas_routes.py``.
"""

import argparse
import statistics
import time
import timeit

import casadi as ca
import numpy as np

from groundres.runtime import generated, integrators
from groundres.runtime.contract import time_function
from groundres.runtime.parameters import time_domain_model
from groundres.runtime.timedomain import forms, time_domain_system, initial_accelerations

RPM, ROLL0_DEG, REVS, PPR = 450.0, 2.0, 100, 32
RTOL, ATOL = 1e-6, 1e-8


def casadi_route(system, grid, x0, z0, rtol, atol, compiled=True):
    options = {"abstol": atol, "reltol": rtol, "max_num_steps": 500, "calc_ic": True, "first_time": float(grid[0]),
               "suppress_algebraic": True}
    entry = integrators.get(("bench_idas_routes", rtol, atol), "idas_bench", "idas",
                            lambda: forms.oracle("nonlinear", "nonlinear", "polynomial", "idas", "free", False), grid, options, compiled)
    integrator = entry[0]

    def run():
        out = integrator(x0=x0, z0=z0, p=system.p)
        return np.asarray(out["xf"]).T, integrator.stats()

    return run


def sksundae_route(system, grid, x0, z0, rtol, atol):
    from sksundae.ida import IDA

    n = x0.size
    dae = generated.load(time_function("nonlinear", "nonlinear", "dae"), "c")
    buffer, evaluate = dae.buffer()
    t_in, ode, alg, p = np.zeros(1), np.empty(n), np.empty(z0.size), np.ascontiguousarray(system.p)
    buffer.set_arg(0, memoryview(t_in))
    buffer.set_arg(3, memoryview(p))
    buffer.set_res(0, memoryview(ode))
    buffer.set_res(1, memoryview(alg))
    calls = [0]

    def resfn(t, y, yp, res):
        calls[0] += 1
        t_in[0] = t
        buffer.set_arg(1, memoryview(y[:n]))
        buffer.set_arg(2, memoryview(y[n:]))
        evaluate()
        res[:n] = yp[:n] - ode
        res[n:] = alg

    # J = dF/dy + cj dF/dy', F = (y'_x - ode(y), alg(y)): dF/dy' = diag(1 on x, 0 on z)
    sx = generated.load(time_function("nonlinear", "nonlinear", "dae"), "casadi")
    T, Y, P = ca.SX.sym("t"), ca.SX.sym("y", n + z0.size), ca.SX.sym("p", p.size)
    o, a, _, _ = sx(T, Y[:n], Y[n:], P, ca.SX(0, 1))
    jac = ca.Function("residual_jacobian", [T, Y, P], [ca.densify(ca.jacobian(ca.vertcat(-o, a), Y))])
    jbuffer, jevaluate = jac.buffer()
    J = np.empty((n + z0.size, n + z0.size), order="F")
    jbuffer.set_arg(0, memoryview(t_in))
    jbuffer.set_arg(2, memoryview(p))
    jbuffer.set_res(0, memoryview(J.T))
    eye = np.r_[np.ones(n), np.zeros(z0.size)]

    def jacfn(t, y, yp, res, cj, JJ):
        t_in[0] = t
        jbuffer.set_arg(1, memoryview(np.ascontiguousarray(y)))
        jevaluate()
        JJ[:, :] = J + cj * np.diag(eye)

    solver = IDA(resfn, rtol=rtol, atol=atol, algebraic_idx=list(range(n, n + z0.size)), calc_initcond="yp0", jacfn=jacfn,
                 max_num_steps=500)
    y0 = np.r_[x0, z0]
    yp0 = np.r_[x0[n // 2 :], z0, np.zeros(z0.size)]
    tspan = np.r_[0.0, grid]

    def run():
        calls[0] = 0
        solution = solver.solve(tspan, y0, yp0)
        assert solution.success, solution.message
        return solution.y[1:, :n], {"residual_calls": calls[0]}

    return run


def median_time(run, repeat):
    """``(median CPU time of repeat calls, the output of one more)``."""
    out = run()
    return statistics.median(timeit.repeat(run, timer=time.process_time, number=1, repeat=repeat)), out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    model = time_domain_model()
    system = time_domain_system(model, RPM)
    n = system.blades + 2
    q, qd = np.zeros(n), np.zeros(n)
    q[-1] = np.radians(ROLL0_DEG)
    x0 = np.r_[q, qd]
    z0 = initial_accelerations(system, q, qd)
    grid = 2 * np.pi * np.arange(1, REVS * PPR + 1) / PPR
    t_casadi, (x_casadi, stats) = median_time(casadi_route(system, grid, x0, z0, RTOL, ATOL), args.repeat)
    reference, _ = casadi_route(system, grid, x0, z0, 1e-11, 1e-13, compiled=False)()
    scale = np.abs(reference).max()
    print(f"{RPM:g} rpm, roll0 {ROLL0_DEG:g} deg, {REVS} revs in one call, rtol {RTOL:g}, atol {ATOL:g}; CPU ms, median of {args.repeat}")
    calls = stats.get("n_call_daeF", 0) + stats.get("n_call_jacF", 0)
    print(f"(a) CasADi IDAS (compiled): {t_casadi * 1e3:7.1f} ms, {stats['nsteps']} steps, {stats['nfevals']} residual evaluations, "
          f"{calls} calls of its functions; {t_casadi / stats['nsteps'] * 1e6:.1f} us per step; "
          f"error against rtol 1e-11 {np.abs(x_casadi - reference).max() / scale:.1e}")
    try:
        route = sksundae_route(system, grid, x0, z0, RTOL, ATOL)
    except ImportError:
        print("(b) scikit-SUNDAE is not installed (pip install scikit-sundae)")
        return
    t_sk, (x_sk, sk_stats) = median_time(route, args.repeat)
    print(f"(b) scikit-SUNDAE IDA, Python residual and Jacobian: {t_sk * 1e3:7.1f} ms, {sk_stats['residual_calls']} residual calls "
          f"({t_sk / max(sk_stats['residual_calls'], 1) * 1e6:.1f} us per call, everything included); "
          f"error against rtol 1e-11 {np.abs(x_sk - reference).max() / scale:.1e}; difference from (a) "
          f"{np.abs(x_sk - x_casadi).max() / scale:.1e}")
    print(f"ratio (b)/(a): {t_sk / t_casadi:.2f}")


if __name__ == "__main__":
    main()
