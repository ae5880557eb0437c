"""``groundres plane`` and ``groundres optimize``: stability planes and the best design in a box.

Both take every configuration: the seed's bearingless rotor, the bearingless
rotor on the translating hub and the articulated rotor (``--config
hammond1974`` or a model file, on either support). The heavy modules (CasADi, the eigenanalysis) are
imported inside the run functions, so that ``groundres --help`` stays fast.
"""

import argparse
import json
import math
import sys

import numpy as np

from ..errors import ValidationError
from ..output import atomic_path, write_csv
from ..contract import CONFIGURATIONS
from .options import add_model_options, add_output_options, check_outputs, model_from_args, parse_range, range_type

_ARTICULATED_HELP = ("With --config hammond1974 (or a model file of the articulated rotor) NAME is one of its SI fields "
                     "(lag_damper_n_m_s_per_rad, lag_spring_n_m_per_rad, hub_damping_x_n_s_per_m, hub_stiffness_x_n_per_m, "
                     "hub_mass_x_kg, blade_mass_kg, ..., or the support's fields on pitch_roll) or blade_damping_scale, "
                     "blade_stiffness_scale; its modes are lag_regressive, lag_progressive, hub_x, hub_y (body_pitch, "
                     "body_roll on the pitch/roll support), lag_collective, lag_differential. With a model file of the "
                     "bearingless rotor on the translating hub (support = hub_xy) NAME is one of the seed's rotor fields or "
                     "the hub's (hub_damping_y_n_s_per_m, hub_stiffness_x_n_per_m, ...); its modes lag_regressive, "
                     "lag_progressive, hub_x, hub_y.")


def _named(flag, bounds_only=False):
    """An argparse type for ``NAME=start:stop:step`` (or ``NAME=low:high`` with ``bounds_only``)."""

    def parse(text):
        name, equals, rest = text.partition("=")
        if not equals or not name.strip():
            form = "NAME=low:high" if bounds_only else "NAME=start:stop:step"
            raise argparse.ArgumentTypeError(f"{flag} {text!r} must read {form}, e.g. xi1=0.01:0.2{'' if bounds_only else ':0.01'}")
        try:
            if bounds_only:
                parts = [float(p) for p in rest.split(":")]
                if len(parts) != 2 or not all(math.isfinite(p) for p in parts):
                    raise ValueError
                return name.strip(), tuple(parts)
            values = parse_range(rest, f"{flag} {name.strip()}")
            return name.strip(), np.array([float(f"{v:.12g}") for v in values])  # 0.3, not 0.30000000000000004
        except ValidationError as err:
            raise argparse.ArgumentTypeError(str(err)) from None
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: low:high must be two finite numbers") from None

    return parse


def _finite(flag):
    """An argparse type for a finite number."""

    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {text!r} is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{flag} must be finite, got {text}")
        return value

    return parse


def _add_common(parser):
    parser.add_argument("--rpm", type=range_type("--rpm"), default="250:700:5", help="rotor speeds start:stop:step [rpm] (default 250:700:5)")
    parser.add_argument("--tie", action="append", default=[], metavar="TARGET=FACTOR*SOURCE",
                        help="keep a field proportional to a varied one, e.g. zeta_pitch=0.645*zeta_roll, or for the articulated "
                        "rotor hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m (repeatable)")
    add_model_options(parser)


def register(subparsers):
    plane = subparsers.add_parser(
        "plane",
        help="worst decay rate over a speed range at every point of a plane of two model parameters (bearingless or articulated rotor)",
        description="Stability plane. For each (x, y): the largest sigma over the speeds and every mode, the speed and "
        "the mode where it occurs. NAME is any scalar model field (zeta_roll, zeta_pitch, xi1, xi2, amplitude, K1, "
        "roll_frequency_hz, ...). CSV columns: x,y,max_sigma_per_s,rpm_at_max,mode_at_max,freq_hz_at_max,x_name,"
        "y_name, one column per field, valid,reason, then max_sigma_<mode>_per_s,rpm_at_max_<mode> per mode. A point "
        "that breaks a constraint of the model (xi1 < xi2, damping ratios below 1, also through --tie) is invalid: "
        "empty results, with the reason. " + _ARTICULATED_HELP + " E.g. groundres plane --config hammond1974 --rpm "
        "100:400:5 --x lag_damper_n_m_s_per_rad=0:6000:250 --y hub_damping_x_n_s_per_m=0:80000:4000 --tie "
        "hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m --out hammond_plane.csv",
    )
    plane.add_argument("--x", dest="x_axis", required=True, type=_named("--x"), metavar="NAME=start:stop:step", help="first parameter and its values")
    plane.add_argument("--y", dest="y_axis", required=True, type=_named("--y"), metavar="NAME=start:stop:step", help="second parameter and its values")
    plane.add_argument("--margin", type=_finite("--margin"), default=None, help="with --plot: also draw the line sigma = -MARGIN [1/s]")
    _add_common(plane)
    add_output_options(plane)
    plane.set_defaults(run=run_plane)

    optimize = subparsers.add_parser(
        "optimize",
        help="the design of least worst decay rate in a box of parameters, or the least value of one with a margin "
        "(bearingless or articulated rotor)",
        description="Optimization with IPOPT on the eigenvalues (exact derivatives through the whole chain), from several "
        "starting points of a coarse grid; every result checked by a full eigen sweep. --objective worst_sigma (default): "
        "minimize the largest sigma over the speeds and modes. --minimize FIELD --margin M: the least FIELD with every "
        "sigma <= -M. Prints a summary, or with --json the result: optimum, worst_sigma_per_s, rpm_at_worst, feasible, "
        "iterations, eigen_evaluations, starts_agree, and more. " + _ARTICULATED_HELP + " E.g. the least lag damper "
        "of Hammond's rotor with 0.1 1/s of margin: groundres optimize --config hammond1974 --rpm 100:400:5 --vary "
        "lag_damper_n_m_s_per_rad=0:10000 --minimize lag_damper_n_m_s_per_rad --margin 0.1",
    )
    optimize.add_argument("--vary", action="append", required=True, type=_named("--vary", bounds_only=True), metavar="NAME=low:high",
                          help="a varied field and its range (repeatable)")
    goal = optimize.add_mutually_exclusive_group()
    goal.add_argument("--objective", choices=("worst_sigma",), default="worst_sigma", help="minimize the worst sigma (default)")
    goal.add_argument("--minimize", metavar="FIELD", help="minimize this varied field subject to every sigma <= -margin")
    optimize.add_argument("--margin", type=_finite("--margin"), default=None, help="with --minimize: required damping margin M >= 0 [1/s] (default 0)")
    optimize.add_argument("--starts", type=int, default=3, help="most starting points (default 3)")
    optimize.add_argument("--grid", dest="grid_points", type=int, default=None,
                          help="coarse-grid points per axis for the starts (default 17 for one field, 5 for two, 3 for more)")
    _add_common(optimize)
    optimize.add_argument("--json", action="store_true", help="print the result as JSON")
    optimize.add_argument("--out", metavar="FILE.json", help="also write the JSON result to this file")
    optimize.set_defaults(run=run_optimize)


def _flagged(err, flags):
    """``err`` with the flag its parameter came from, if the parameter is one of ``flags``."""
    flag = flags.get(getattr(err, "parameter", None))
    return ValidationError(f"{flag}: {err}", err.parameter) if flag else err


def run_plane(args):
    from .. import design_figures
    from ..plane import assemble_plane, plane_chunks

    check_outputs(args)
    model = model_from_args(args, configurations=CONFIGURATIONS)
    (x_name, x_values), (y_name, y_values) = args.x_axis, args.y_axis
    chunks = []
    try:
        for chunk in plane_chunks(model, args.rpm, x_name, x_values, y_name, y_values, args.tie):
            chunks.append(chunk)
    except ValidationError as err:
        raise _flagged(err, {x_name: "--x", y_name: "--y", "x_name": "--x", "y_name": "--y", "ties": "--tie", "rpm": "--rpm"}) from None
    except KeyboardInterrupt:
        if chunks:
            write_csv(assemble_plane(model, args.rpm, chunks), args.out)
            print(f"groundres plane: interrupted; {sum(len(c) for c in chunks)} finished points written to {args.out}", file=sys.stderr)
        raise
    frame = assemble_plane(model, args.rpm, chunks)
    write_csv(frame, args.out)
    for note in frame.attrs["warnings"]:
        print(f"groundres plane: warning: {note}")
    if args.plot:
        from ..design_space import Tie

        ties = [Tie.parse(t) for t in args.tie]
        skip = (x_name, y_name, *(t.target for t in ties), "rotor", "support", "K1", "K3", "K5", "K7", "F", "h1")
        title = "; ".join([*(t.describe() for t in ties), model.describe(skip=skip)])
        design_figures.stability_plane(frame, args.plot, margin=args.margin, title=title)
    return 0


def run_optimize(args):
    from ..optimize import optimize_design

    check_outputs(args)
    if args.margin is not None and args.minimize is None:
        raise ValidationError("--margin needs --minimize FIELD")
    model = model_from_args(args, configurations=CONFIGURATIONS)
    vary = dict(args.vary)
    if len(vary) != len(args.vary):
        raise ValidationError("--vary: each field may be varied once")
    try:
        result = optimize_design(model, args.rpm, vary, minimize=args.minimize, margin=0.0 if args.margin is None else args.margin,
                                 ties=args.tie, starts=args.starts, grid_points=args.grid_points)
    except ValidationError as err:
        raise _flagged(err, {"vary": "--vary", "ties": "--tie", "minimize": "--minimize", "margin": "--margin",
                             "starts": "--starts", "grid_points": "--grid", "rpm": "--rpm", **{n: "--vary" for n in vary}}) from None
    data = result.to_dict()
    text = json.dumps(data, indent=2)
    for note in data["warnings"]:
        print(f"groundres optimize: warning: {note}", file=sys.stderr)
    if args.out:
        with atomic_path(args.out) as tmp:
            with open(tmp, "w") as fh:
                fh.write(text + "\n")
    if args.json:
        print(text)
    else:
        optimum = ", ".join(f"{k} = {v:.6g}" for k, v in {**data["optimum"], **data["tied"]}.items())
        print(f"optimum: {optimum}")
        print(f"worst sigma {data['worst_sigma_per_s']:.5g} 1/s at {data['rpm_at_worst']:g} rpm ({data['mode_at_worst']}); "
              f"feasible: {str(data['feasible']).lower()}")
        print(f"{data['iterations']} IPOPT iterations, {data['eigen_evaluations']} eigen evaluations; "
              f"best reached from {data['starts_at_best']} of {len(data['starts'])} starts")
        print(data["message"])
    return 0
