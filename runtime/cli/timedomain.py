"""``groundres simulate`` and ``groundres stability-map``: the nonlinear time-domain response.

Both default to the support damping of spec section 4 (``zeta_roll 0.082``,
``zeta_pitch 0.0529``) unless ``--zeta-roll``/``--zeta-pitch`` or the
``--config`` file set it.
"""

import argparse
import json
import math
import sys
import tomllib

import numpy as np

from ..errors import ValidationError
from ..timedomain import DEFAULT_ATOL, DEFAULT_EPS_M_S, DEFAULT_RTOL, DIVERGENCE_ANGLE_DEG
from ..output import write_csv
from .options import add_model_options, check_outputs, model_from_args, range_type

#: Support damping of the time-domain studies (spec section 4).
TIME_DOMAIN_DAMPING = {"zeta_roll": 0.082, "zeta_pitch": 0.0529}


def _number(name, kind=float, positive=False):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise ValidationError(f"{name} {text!r} is not {'an integer' if kind is int else 'a number'}") from None
        if kind is float and not math.isfinite(value):
            raise ValidationError(f"{name} must be finite, got {text}")
        if positive and not value > 0:
            raise ValidationError(f"{name} must be > 0, got {text}")
        return value

    def argparse_type(text):
        import argparse

        try:
            return parse(text)
        except ValidationError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    return argparse_type


def _add_common(parser):
    parser.add_argument("--elastomer", dest="law", choices=("nonlinear", "linear"), default="nonlinear",
                        help="elastomer law: the full nonlinear law, or the linear K_eq, C_eq at --amplitude (default nonlinear)")
    parser.add_argument("--kinematics", choices=("nonlinear", "linear"), default="nonlinear",
                        help="blade/fuselage kinematics: full Lagrange result or linearised (default nonlinear)")
    parser.add_argument("--revs", type=_number("--revs", positive=True), default=100.0, help="rotor revolutions to simulate (default 100)")
    parser.add_argument("--eps", dest="eps_m_s", type=_number("--eps", positive=True), default=DEFAULT_EPS_M_S,
                        help=f"Coulomb regularisation width: sgn(Ddot) ~ tanh(Ddot/eps) [m/s] (default {DEFAULT_EPS_M_S:g})")
    parser.add_argument("--solver", choices=("idas", "cvodes"), default="idas", help="IDAS on the implicit DAE (default) or CVODES on the explicit ODE")
    parser.add_argument("--rtol", type=_number("--rtol", positive=True), default=DEFAULT_RTOL, help=f"relative tolerance (default {DEFAULT_RTOL:g})")
    parser.add_argument("--atol", type=_number("--atol", positive=True), default=DEFAULT_ATOL,
                        help=f"absolute tolerance on the nondimensional states (default {DEFAULT_ATOL:g})")
    parser.add_argument("--describing", dest="describing", choices=("exact", "published"), default=None,
                        help="describing-function variant for the linear law's K_eq (default exact)")
    add_model_options(parser, elastomer_choices=None)
    for action in parser._actions:
        if action.dest in TIME_DOMAIN_DAMPING:
            action.help = f"landing-gear damping ratio in {action.dest.split('_')[1]} (default {TIME_DOMAIN_DAMPING[action.dest]} for the time domain)"


def register(subparsers):
    sim = subparsers.add_parser(
        "simulate",
        help="nonlinear time-domain response to an initial fuselage disturbance, with a stability verdict",
        description="Integrate the N blades (rotating frames) and fuselage pitch/roll from an initial roll/pitch "
        "disturbance with IDAS. CSV columns: t_s,tau,z_k...,deflection_k_mm...,pitch_deg,roll_deg.",
    )
    sim.add_argument("--rpm", type=_number("--rpm", positive=True), required=True, help="rotor speed [rpm]")
    sim.add_argument("--roll0-deg", type=_number("--roll0-deg"), required=True, help="initial roll angle [deg]")
    sim.add_argument("--pitch0-deg", type=_number("--pitch0-deg"), default=0.0, help="initial pitch angle [deg] (default 0)")
    _add_common(sim)
    sim.add_argument("--out", metavar="FILE.csv", help="time histories to write")
    sim.add_argument("--plot", metavar="FILE.png", help="figure of the time histories (.png, .svg or .pdf)")
    sim.add_argument("--compare", metavar="FILE.png", help="also run the other elastomer law (linear <-> nonlinear) and plot both")
    sim.add_argument("--json", action="store_true", help="print one JSON object: verdict, growth rate, elastomer flags")
    sim.set_defaults(run=run_simulate)

    smap = subparsers.add_parser(
        "stability-map",
        help="verdict over rotor speed x initial roll (parallel, resumable)",
        description="One nonlinear run per (rpm, roll0) cell. CSV columns: rpm,roll0_deg,verdict,growth_rate_per_s,"
        "max_elastomer_deflection_mm,left_calibrated_range,negative_stiffness_reached,status. Finished cells are "
        "appended as they arrive; rerunning with the same --out skips them.",
    )
    smap.add_argument("--rpm", type=range_type("--rpm"), required=True, help="rotor speeds start:stop:step [rpm], e.g. 250:700:10")
    smap.add_argument("--roll0-deg", type=range_type("--roll0-deg"), required=True, help="initial roll angles [deg], e.g. 0.1:10:0.1")
    smap.add_argument("--boundary", action="store_true", help="bisect the initial roll per speed for the stability boundary "
                      "(between the smallest and largest --roll0-deg, down to their spacing); writes FILE_boundary.csv too")
    smap.add_argument("--jobs", type=_number("--jobs", kind=int, positive=True), default=None, help="worker processes (default: all cores)")
    smap.add_argument("--scheduler", metavar="ADDRESS", default=None, help="run on a Dask distributed scheduler, e.g. tcp://host:8786")
    smap.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_common(smap)
    smap.add_argument("--out", metavar="FILE.csv", required=True, help="CSV to write (appended to and resumed from)")
    smap.add_argument("--plot", metavar="FILE.png", help="figure of the map with the eigenanalysis's unstable speeds")
    smap.set_defaults(run=run_stability_map)


def time_domain_model(args):
    """The Model of the options, with the time-domain support damping where neither option nor config sets it."""
    model = model_from_args(args)
    configured = set()
    if getattr(args, "config", None):
        with open(args.config, "rb") as fh:
            configured = set(tomllib.load(fh))
    defaults = {k: v for k, v in TIME_DOMAIN_DAMPING.items() if getattr(args, k, None) is None and k not in configured}
    return model.replace(**defaults) if defaults else model


def _simulate_options(args):
    if not (args.rtol < 1 and args.atol < 1):
        raise ValidationError(f"--rtol and --atol must be < 1, got --rtol {args.rtol:g} --atol {args.atol:g}")
    return {
        "revs": args.revs, "elastomer": args.law, "kinematics": args.kinematics, "eps_m_s": args.eps_m_s,
        "solver": args.solver, "rtol": args.rtol, "atol": args.atol,
    }


def _check_angles(**angles):
    for flag, values in angles.items():
        values = np.atleast_1d(values)
        if np.any(np.abs(values) >= DIVERGENCE_ANGLE_DEG):
            raise ValidationError(f"{flag} must be below {DIVERGENCE_ANGLE_DEG:g} degrees in magnitude, got {np.abs(values).max():g}")


def run_simulate(args):
    from .. import timedomain_figures
    from ..timedomain import negative_stiffness_onset_m, simulate

    check_outputs(args)
    if args.compare:
        check_outputs(argparse.Namespace(plot=args.compare))
    _check_angles(**{"--roll0-deg": args.roll0_deg, "--pitch0-deg": args.pitch0_deg})
    model = time_domain_model(args)
    result = simulate(model, args.rpm, args.roll0_deg, args.pitch0_deg, **_simulate_options(args))
    if args.out:
        write_csv(result.to_frame(), args.out)
    if args.plot:
        timedomain_figures.time_histories(
            result, args.plot, onset_mm=negative_stiffness_onset_m(model) * 1e3,
            title=model.describe(skip=("K1", "K3", "K5", "K7", "F", "h1")),
        )
    if args.compare:
        other = simulate(model, args.rpm, args.roll0_deg, args.pitch0_deg, **{**_simulate_options(args),
                                                                              "elastomer": "linear" if args.law == "nonlinear" else "nonlinear"})
        nonlinear, linear = (result, other) if args.law == "nonlinear" else (other, result)
        timedomain_figures.elastomer_comparison(nonlinear, linear, args.compare, onset_mm=negative_stiffness_onset_m(model) * 1e3)
    summary = result.summary()
    if args.json:
        print(json.dumps(_jsonable(summary)))
    else:
        v = result.verdict
        rate = "n/a" if not np.isfinite(v.growth_rate_per_s) else f"{v.growth_rate_per_s:+.4g} 1/s"
        print(f"{args.rpm:g} rpm, roll0 {args.roll0_deg:g} deg: {v.verdict} (growth rate {rate}; {v.reason})")
        print(f"largest elastomer deflection {v.max_elastomer_deflection_mm:.4g} mm"
              + ("; LEFT the calibrated range (2 mm)" if v.left_calibrated_range else "")
              + ("; REACHED the negative-stiffness region" if v.negative_stiffness_reached else ""))
        if not result.success:
            print(f"groundres simulate: warning: {result.message}", file=sys.stderr)
    return 0


def _jsonable(d):
    out = {}
    for k, v in d.items():
        if isinstance(v, (np.floating, float)):
            v = float(v)
            v = v if math.isfinite(v) else None
        elif isinstance(v, np.bool_):
            v = bool(v)
        elif isinstance(v, np.integer):
            v = int(v)
        out[k] = v
    return out


def run_stability_map(args):
    from .. import timedomain_figures
    from ..eigen import eigen_sweep
    from ..stability_map import stability_boundary, stability_map
    from ..studies import unstable_ranges

    check_outputs(args)
    _check_angles(**{"--roll0-deg": args.roll0_deg})
    model = time_domain_model(args)
    options = _simulate_options(args)
    progress = not args.no_progress
    boundary = None
    if args.boundary:
        stem = args.out[:-4] if args.out.lower().endswith(".csv") else args.out
        runs, boundary = stability_boundary(model, args.rpm, args.roll0_deg, out=args.out, jobs=args.jobs,
                                            scheduler=args.scheduler, progress=progress, **options)
        write_csv(boundary, f"{stem}_boundary.csv")
        frame = runs
    else:
        frame = stability_map(model, args.rpm, args.roll0_deg, out=args.out, jobs=args.jobs,
                              scheduler=args.scheduler, progress=progress, **options)
    counts = frame["verdict"].value_counts().to_dict()
    print(", ".join(f"{k}: {v}" for k, v in sorted(counts.items())) + f" ({len(frame)} runs, {args.out})")
    if frame["negative_stiffness_reached"].astype(bool).any():
        print(f"groundres stability-map: warning: {int(frame['negative_stiffness_reached'].astype(bool).sum())} runs "
              "took the elastomer into the negative-stiffness region of the polynomial", file=sys.stderr)
    if args.plot:
        sweep = eigen_sweep(model, np.unique(args.rpm) if np.unique(args.rpm).size > 1 else np.r_[args.rpm[0], args.rpm[0] + 1])
        ranges = {mode: r for mode in sweep["mode"].unique() if (r := unstable_ranges(sweep, mode))}
        timedomain_figures.stability_map(
            frame, args.plot, unstable_ranges=ranges, boundary=boundary,
            title=f"{args.law} elastomer, {args.kinematics} kinematics, {args.revs:g} revs; eigenanalysis at X = {model.amplitude:g}; "
            + model.describe(skip=("K1", "K3", "K5", "K7", "F", "h1", "xi1", "xi2")),
        )
    return 0
