"""``groundres simulate`` and ``groundres stability-map``: the nonlinear time-domain response.

Both start from the default model of the time-domain studies,
``parameters.time_domain_model()`` (the spec's baseline with the landing-gear
damping of spec section 4, ``zeta_roll 0.082``, ``zeta_pitch 0.0529``), overlaid
by the fields of ``--config`` and then by the flags: a config file that does
not set ``zeta_*`` keeps the time-domain damping, exactly as ``simulate()``
and ``stability_map()`` do in Python when given no model.

The flags only parse; the library checks every value (the run options by
``RunOptions``) and its errors name the Python parameter, which the command
line spells as the flag. This module imports the solver only inside the run
functions, so that ``--help`` stays fast.
"""

import argparse
import os
import sys

from ..errors import ValidationError
from ..output import check_writable
from ..parameters import TIME_DOMAIN_DAMPING
from ..timedomain import constants as td

SPEEDS = td.RPM_RANGE.condition("rpm")
ANGLES = td.ANGLE_RANGE_DEG.condition("angle")
HUB = td.HUB_RANGE_MM.condition("displacement")

#: The flags of the seed's elastomer and kinematics (not model fields): flag -> dest. With a model of the
#: articulated rotor they are refused (its dampers are linear, its kinematics exact).
SEED_RUN_FLAGS = {"--elastomer": "elastomer", "--kinematics": "kinematics", "--eps": "eps_m_s"}


def _help(what, name, allowed, default):
    """``what; allowed range (default d)``, as the model options' help reads."""
    return f"{what}; {allowed.condition(name)} (default {default:g})"
from ..parameters import help_text
from .floquet import BLADE_OPTIONS, blade_list
from .options import add_model_options, check_outputs, model_from_args, range_type


def _add_common(parser):
    parser.add_argument("--elastomer", dest="elastomer", choices=("nonlinear", "linear"), default=None,
                        help="elastomer law: the full nonlinear law, or the linear K_eq, C_eq at --amplitude (default nonlinear; "
                        "the bearingless rotor's only)")
    parser.add_argument("--kinematics", choices=("nonlinear", "linear"), default=None,
                        help="blade/fuselage kinematics: full Lagrange result or linearised (default nonlinear; the bearingless "
                        "rotor's only: the articulated rotor's are exact)")
    parser.add_argument("--revs", type=float, default=100.0,
                        help=f"rotor revolutions to simulate; at most {td.MAX_SAMPLES // td.DEFAULT_POINTS_PER_REV} at "
                        f"{td.DEFAULT_POINTS_PER_REV} samples per revolution (default {td.DEFAULT_REVS:g})")
    parser.add_argument("--eps", dest="eps_m_s", type=float, default=None,
                        help=_help("Coulomb regularisation width: sgn(Ddot) ~ tanh(Ddot/eps) [m/s]", "eps", td.EPS_RANGE_M_S,
                                   td.DEFAULT_EPS_M_S))
    parser.add_argument("--solver", choices=("idas", "cvodes"), default="idas", help="IDAS on the implicit DAE (default) or CVODES on the explicit ODE")
    parser.add_argument("--rtol", type=float, default=None, help=_help("relative tolerance", "rtol", td.RTOL_RANGE, td.DEFAULT_RTOL))
    parser.add_argument("--atol", type=float, default=None,
                        help=_help("absolute tolerance on the nondimensional states", "atol", td.ATOL_RANGE, td.DEFAULT_ATOL))
    parser.add_argument("--describing", dest="describing", choices=("exact", "published"), default=None,
                        help="describing-function variant for the linear law's K_eq (default exact)")
    add_model_options(parser, elastomer_choices=None, law=True)
    for flag, field in BLADE_OPTIONS.items():
        parser.add_argument(flag, dest=field, type=blade_list(flag), default=None, metavar="A,B,..",
                            help=f"{help_text(field)}; one number per blade, blade 0 first (default every blade 1)")
    for action in parser._actions:
        if action.dest in TIME_DOMAIN_DAMPING:
            action.help = (f"landing-gear damping ratio in {action.dest.split('_')[1]} (default {TIME_DOMAIN_DAMPING[action.dest]}, "
                           "that of the time-domain studies, unless --config sets it)")


def register(subparsers):
    sim = subparsers.add_parser(
        "simulate",
        help="nonlinear time-domain response to an initial fuselage disturbance, with a stability verdict",
        description="Integrate the N blades (rotating frames) and fuselage pitch/roll from an initial roll/pitch "
        "disturbance with IDAS. Model: the baseline with the time-domain support damping (zeta_roll 0.082, "
        "zeta_pitch 0.0529), then --config, then the flags. CSV columns: t_s,tau,z_k...,deflection_k_mm...,pitch_deg,"
        "roll_deg, then the rates z_k_rate...,pitch_rate_deg_s,roll_rate_deg_s and the fixed-frame lag coordinates "
        "z_collective,z_cos_1,z_sin_1,...[,z_differential]. With a --config of rotor = bearingless and support = hub_xy: from "
        "the hub displaced by --hub-x0-mm (and --hub-y0-mm), the verdict on the hub's motion, x_mm,y_mm and x_rate_mm_s,"
        "y_rate_mm_s in place of the angles and their rates. With --config hammond1974 (or any model of rotor = articulated): "
        "from the hub displaced by --hub-x0-mm (and --hub-y0-mm), the verdict on the hub's motion; CSV columns "
        "t_s,tau,zeta_k_deg...,x_mm,y_mm,zeta_k_rate_deg_s...,x_rate_mm_s,y_rate_mm_s,z_collective_deg,z_cos_1_deg,... "
        "(on support = pitch_roll also theta_y_deg,theta_x_deg; docs/articulated.md).",
    )
    sim.add_argument("--rpm", type=float, required=True, help=f"rotor speed [rpm]; {SPEEDS}")
    sim.add_argument("--roll0-deg", type=float, default=None, help=f"initial roll angle [deg]; {ANGLES} (required but for "
                     "a model judged on the hub: the articulated rotor, the translating hub)")
    sim.add_argument("--pitch0-deg", type=float, default=None, help=f"initial pitch angle [deg]; {ANGLES} (default 0)")
    sim.add_argument("--hub-x0-mm", type=float, default=None, help=f"initial hub displacement in x [mm] of a model of "
                     f"rotor = articulated or support = hub_xy (required there, in place of --roll0-deg); {HUB}")
    sim.add_argument("--hub-y0-mm", type=float, default=None, help=f"initial hub displacement in y [mm] of a model of "
                     f"rotor = articulated or support = hub_xy; {HUB} (default 0)")
    _add_common(sim)
    sim.add_argument("--out", metavar="FILE.csv", help="time histories to write")
    sim.add_argument("--plot", metavar="FILE.png", help="figure of the time histories (.png, .svg or .pdf)")
    sim.add_argument("--compare", metavar="FILE.png", help="also run the other elastomer law (linear <-> nonlinear) and plot both")
    sim.add_argument("--json", action="store_true", help="print one JSON object: verdict, growth rate, elastomer flags, options")
    sim.set_defaults(run=run_simulate)

    smap = subparsers.add_parser(
        "stability-map",
        help="verdict over rotor speed x initial roll (parallel, resumable)",
        description="One nonlinear run per (rpm, roll0) cell, on the model of simulate. CSV columns: rpm,roll0_deg,verdict,"
        "growth_rate_per_s,max_elastomer_deflection_mm,left_calibrated_range,negative_stiffness_reached,status,message,"
        "computed. With a --config of rotor = bearingless and support = hub_xy: one run per (rpm, hub_x0) cell, column "
        "hub_x0_mm in place of roll0_deg. With --config hammond1974 (or any model of rotor = articulated): one run per (rpm, hub_x0) cell "
        "(--hub-x0-mm in place of --roll0-deg), columns hub_x0_mm in place of roll0_deg and max_lag_deg in place of "
        "max_elastomer_deflection_mm (the elastomer's flags False). With --adaptive only the cells near a change of verdict are run (see --coarse). Finished cells are "
        "appended as they finish; rerunning with the same --out and settings skips them "
        "(other settings are refused, naming the setting); Ctrl-C stops at once, keeping them.",
    )
    smap.add_argument("--rpm", type=range_type("--rpm"), required=True, help=f"rotor speeds start:stop:step [rpm], e.g. 250:700:10; {SPEEDS}")
    smap.add_argument("--roll0-deg", type=range_type("--roll0-deg"), default=None,
                      help=f"initial roll angles [deg], e.g. 0.1:10:0.1; {ANGLES}; at most {td.MAX_MAP_CELLS} cells in all "
                      "(required but for a model judged on the hub: the articulated rotor, the translating hub)")
    smap.add_argument("--hub-x0-mm", type=range_type("--hub-x0-mm"), default=None,
                      help=f"initial hub displacements in x [mm] of a model of rotor = articulated or support = hub_xy, e.g. 1:50:5; {HUB} "
                      "(required there, in place of --roll0-deg)")
    smap.add_argument("--boundary", action="store_true", help="bisect the initial roll per speed for the stability boundary "
                      "(between the smallest and largest --roll0-deg, down to their spacing; of a model judged on the hub, "
                      "--hub-x0-mm); writes FILE_boundary.csv too")
    smap.add_argument("--adaptive", action="store_true",
                      help="run a coarse subgrid, then, level by level down to the grid asked for, only the cells whose "
                      "neighbours differ in verdict, flags or status; the others are inferred (computed False)")
    smap.add_argument("--coarse", type=int, default=None,
                      help=f"first spacing of --adaptive in grid cells, a power of two from 1 to {td.MAX_COARSE}; islands of one "
                      f"verdict smaller than it can be missed (default {td.DEFAULT_COARSE})")
    smap.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    smap.add_argument("--scheduler", metavar="ADDRESS", default=None,
                      help="run on a Dask distributed scheduler, e.g. tcp://host:8786 (needs pip install 'groundres[dask]')")
    smap.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_common(smap)
    smap.add_argument("--out", metavar="FILE.csv", required=True, help="CSV to write (appended to and resumed from)")
    smap.add_argument("--plot", metavar="FILE.png", help="figure of the map with the eigenanalysis's unstable speeds")
    smap.set_defaults(run=run_stability_map)


def model_of(args):
    """``time_domain_model()`` overlaid by the fields of ``--config``, then by the model flags.

    A ``--config`` of another configuration than the seed's (the bearingless
    rotor on the translating hub, the articulated rotor) is its model as the
    file gives it; the flags that do not apply to it are then refused, naming
    the flag and the configuration.
    """
    from dataclasses import fields

    from .. import generated
    from ..contract import CONFIGURATIONS
    from ..parameters import BLADE_FACTORS, Model, read_config, time_domain_model

    # validates the file and the flags (over Model()'s defaults)
    model = model_from_args(args, configurations=CONFIGURATIONS)
    factors = {name: getattr(args, name) for name in BLADE_FACTORS if getattr(args, name, None) is not None}
    if (model.rotor, model.support) != (Model.rotor, Model.support):
        generated.for_model(model).check_blades(model)
        _refuse_flags(args, model)
        return model.replace(**factors)
    given = {f.name for f in fields(Model) if getattr(args, f.name, None) is not None} - set(factors)
    if getattr(args, "config", None):
        keys = set(read_config(args.config)[1])  # a file, or a shipped model's name
        given |= {"describing" if k == "elastomer" else k for k in keys} - {"rotor", "support"}  # elastomer: the variant's old key
    return time_domain_model(**{name: getattr(model, name) for name in given}).replace(**factors)


def _refuse_flags(args, model):
    """``ValidationError`` naming the first flag given that does not apply to ``model`` (not of the seed's configuration).

    The pitch/roll support's disturbance does not apply to a model judged on
    the hub; the seed's elastomer and kinematics flags, and
    ``--compare``, not to the articulated rotor. The messages spell the flags
    themselves (no ``parameter`` for ``cli.translate`` to replace).
    """
    from ..errors import ValidationError

    where = f"--config {args.config} is a model of rotor = {model.rotor} with support = {model.support}"
    articulated = model.rotor == "articulated"
    for flag, dest in SEED_RUN_FLAGS.items():
        if articulated and getattr(args, dest, None) is not None:
            raise ValidationError(f"{flag} is an option of the bearingless rotor's elastomer and kinematics; {where}, whose lag "
                                  "dampers are linear and whose hinge kinematics are exact: leave it out")
    for flag in ("--roll0-deg", "--pitch0-deg", "--compare"):
        dest = flag[2:].replace("-", "_")
        if (articulated or flag != "--compare") and getattr(args, dest, None) not in (None, False):
            raise ValidationError(f"{flag} is the pitch/roll support's; {where}: "
                                  + ("give --hub-x0-mm, the initial hub displacement" if "0-deg" in flag else
                                     "the articulated rotor has one damper law"))


def _initial(args, model):
    """The initial disturbance of the flags (``hub.disturbance_of``): ``hub_x0_mm`` for a model judged on the hub, ``roll0_deg`` for the seed, each required there."""
    from ..errors import ValidationError
    from ..timedomain.hub import disturbance_of

    wanted = disturbance_of(model)
    other = "roll0_deg" if wanted == "hub_x0_mm" else "hub_x0_mm"
    flag = "--" + wanted.replace("_", "-")
    where = f"a model of rotor = {model.rotor} with support = {model.support}"
    if getattr(args, other) is not None:
        raise ValidationError(f"--{other.replace('_', '-')} is not a disturbance of {where}: give {flag}")
    if getattr(args, wanted) is None:
        raise ValidationError(f"{flag} is required (the initial disturbance of {where})")
    return wanted


def _options(args):
    """The ``RunOptions`` of the flags (the others at their defaults)."""
    from ..timedomain import RunOptions

    names = ("revs", "elastomer", "kinematics", "eps_m_s", "solver", "rtol", "atol")
    return RunOptions(**{name: getattr(args, name) for name in names if getattr(args, name) is not None})


def run_simulate(args):
    from .. import timedomain_figures
    from ..output import write_csv
    from ..timedomain import HubInitialCondition, InitialCondition, simulate

    check_outputs(args)
    if args.compare:
        check_outputs(argparse.Namespace(plot=args.compare))
    model = model_of(args)
    options = _options(args)
    on_hub = _initial(args, model) == "hub_x0_mm"
    if model.rotor == "articulated":
        return _simulate_articulated(args, model, options)
    if on_hub:
        initial = HubInitialCondition(hub_x0_mm=args.hub_x0_mm, hub_y0_mm=args.hub_y0_mm if args.hub_y0_mm is not None else 0.0)
        disturbance = f"hub x0 {args.hub_x0_mm:g} mm"
    else:
        if args.hub_y0_mm is not None:
            raise ValidationError("--hub-y0-mm is not a disturbance of a model of rotor = bearingless with support = pitch_roll: "
                                  "give --roll0-deg")
        initial = InitialCondition(roll0_deg=args.roll0_deg, pitch0_deg=args.pitch0_deg if args.pitch0_deg is not None else 0.0)
        disturbance = f"roll0 {args.roll0_deg:g} deg"
    result = simulate(model, args.rpm, options=options, initial=initial)
    if args.out:
        write_csv(result.to_frame().reset_index(), args.out)
    title = model.describe(skip=("K1", "K3", "K5", "K7", "F", "h1"))
    if args.plot:
        timedomain_figures.time_histories(result, args.plot, title=title)
    if args.compare:
        law = options.elastomer
        other = simulate(model, args.rpm, elastomer="linear" if law == "nonlinear" else "nonlinear", options=options, initial=initial)
        nonlinear, linear = (result, other) if law == "nonlinear" else (other, result)
        timedomain_figures.elastomer_comparison(nonlinear, linear, args.compare)
    v = result.verdict
    return _finish(args, result, [
        f"{args.rpm:g} rpm, {disturbance}: {v.verdict} (growth rate {_rate(v)}; {v.reason})",
        f"largest elastomer deflection {v.max_elastomer_deflection_mm:.4g} mm"
        + ("; LEFT the calibrated range (2 mm)" if v.left_calibrated_range else "")
        + ("; REACHED the negative-stiffness region" if v.negative_stiffness_reached else ""),
    ])


def _simulate_articulated(args, model, options):
    """``groundres simulate`` of the articulated rotor."""
    from .. import timedomain_figures
    from ..output import write_csv
    from ..timedomain import simulate

    hub = {"hub_x0_mm": args.hub_x0_mm} | ({"hub_y0_mm": args.hub_y0_mm} if args.hub_y0_mm is not None else {})
    result = simulate(model, args.rpm, options=options, **hub)
    if args.out:
        write_csv(result.to_frame().reset_index(), args.out)
    if args.plot:
        timedomain_figures.hub_histories(result, args.plot, title=f"--config {args.config}: rotor = {model.rotor}, support = "
                                         f"{model.support}, {model.blades} blades")
    v = result.verdict
    return _finish(args, result, [
        f"{args.rpm:g} rpm, hub x0 {args.hub_x0_mm:g} mm: {v.verdict} (growth rate {_rate(v)}; {v.reason})",
        f"largest hub displacement {v.max_hub_mm:.4g} mm, largest lag angle {v.max_lag_deg:.4g} deg",
    ])


def _rate(verdict):
    import math

    return "n/a" if not math.isfinite(verdict.growth_rate_per_s) else f"{verdict.growth_rate_per_s:+.4g} 1/s"


def _finish(args, result, lines):
    """Print the run's JSON summary (``--json``), or ``lines`` and, when it did not succeed, a warning on stderr; exit code 0."""
    if args.json:
        import json

        print(json.dumps(result.summary()))
        return 0
    print("\n".join(lines))
    if not result.success:
        print(f"groundres simulate: warning: {result.message}", file=sys.stderr)
    return 0


def run_stability_map(args):
    from ..output import write_csv
    from ..timedomain import stability_boundary, stability_map

    check_outputs(args)
    if args.boundary and args.adaptive:
        raise ValidationError("adaptive and --boundary are two ways to find the boundary: choose one", parameter="adaptive")
    stem = args.out[:-4] if args.out.lower().endswith(".csv") else args.out
    boundary_path = f"{stem}_boundary.csv"
    if args.boundary:
        check_writable(boundary_path, "--boundary")
    model = model_of(args)
    wanted = _initial(args, model)
    disturbance = {wanted: getattr(args, wanted)}
    options = _options(args)
    run = {"out": args.out, "jobs": args.jobs if args.jobs is not None else (os.cpu_count() or 1), "scheduler": args.scheduler,
           "progress": not args.no_progress, "options": options.replace(stop_when_decayed=True)}
    boundary = None
    if args.boundary:
        frame, boundary = stability_boundary(model, args.rpm, **disturbance, **run)
        write_csv(boundary, boundary_path)
    else:
        frame = stability_map(model, args.rpm, adaptive=args.adaptive, coarse=args.coarse, **disturbance, **run)
    counts = frame["verdict"].value_counts().to_dict()
    runs = int(frame["computed"].sum())
    done = f"{len(frame)} runs" if runs == len(frame) else f"{len(frame)} cells, {runs} run, {len(frame) - runs} inferred"
    print(", ".join(f"{k}: {v}" for k, v in sorted(counts.items())) + f" ({done}, {args.out})")
    if frame["negative_stiffness_reached"].any():
        print(f"groundres stability-map: warning: {int(frame['negative_stiffness_reached'].sum())} "
              f"{'runs' if runs == len(frame) else 'cells (run or inferred)'} took the elastomer into the negative-stiffness "
              "region of the polynomial", file=sys.stderr)
    if args.plot:  # the figure's modules (Matplotlib, the eigenanalysis) only for a figure: the workers start sooner without them
        import numpy as np

        from .. import timedomain_figures
        from ..eigen import eigen_sweep
        from ..studies import unstable_ranges

        speeds = np.unique(args.rpm)
        sweep = eigen_sweep(model, speeds if speeds.size > 1 else np.r_[speeds[0], speeds[0] + 1])
        ranges = {mode: r for mode in sweep["mode"].unique() if (r := unstable_ranges(sweep, mode))}
        if model.rotor == "articulated":
            title = f"--config {args.config}: rotor = {model.rotor}, support = {model.support}, {options.revs:g} revs"
        else:
            title = (f"{options.elastomer} elastomer, {options.kinematics} kinematics, {options.revs:g} revs; eigenanalysis at "
                     f"X = {model.amplitude:g}; " + model.describe(skip=("K1", "K3", "K5", "K7", "F", "h1", "xi1", "xi2")))
        timedomain_figures.stability_map(frame, args.plot, unstable_ranges=ranges, boundary=boundary, title=title)
    return 0
