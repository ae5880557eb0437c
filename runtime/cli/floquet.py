"""``groundres floquet``: Floquet stability of dissimilar blades (one damper inoperative, mistuned blades).

Both configurations: the seed's bearingless rotor (the default model, the
model options) and, with ``--config hammond1974`` or any model file of
``rotor = "articulated"``, ``support = "hub_xy"``, the articulated rotor on
the translating hub (its fields from the file; the per-blade flags scale each
blade's ``c_lag``, ``k_lag``; the bearingless rotor's flags are refused
naming themselves and the configuration).

The analysis modules are imported inside the run function, so that
``groundres --help`` does not load them.
"""

import argparse

from ..contract import CONFIGURATIONS
from ..output import write_csv
from ..parameters import BLADE_FACTORS, help_text
from .eigen import ELASTOMER_LAW
from .options import add_model_options, add_output_options, check_outputs, model_from_args, range_type

#: The per-blade flags: flag -> Model field (each also spelt as its field, ``--blade-damping-scale``).
BLADE_OPTIONS = dict(zip(("--blade-damping", "--blade-stiffness"), BLADE_FACTORS))


def blade_list(flag):
    """An argparse ``type`` for one number per blade, ``a,b,c,d``; errors are one line naming ``flag``."""

    def parse(text):
        try:
            return [float(v) for v in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: give one number per blade, a,b,c,d") from None

    return parse


def register(subparsers):
    floquet = subparsers.add_parser(
        "floquet",
        help="Floquet stability of dissimilar blades (a lag damper inoperative, mistuned blades) versus rotor speed",
        description="Floquet analysis of the linear periodic rotor/fuselage in the rotating frame (the linear elastomer "
        "at --amplitude, each blade's damping and stiffness scaled by --blade-damping, --blade-stiffness; blade k at "
        "azimuth Omega t + 2 pi k/N). CSV columns: rpm,mode,freq_hz,sigma_per_s,damping_ratio,multiplier_abs,"
        "multiplicity,harmonic_fraction,lag_fraction,roll_fraction,pitch_fraction,collective_fraction,cyclic_fraction,"
        "differential_fraction (one row per pair of characteristic exponents and speed; sigma = ln|mu|/T > 0 is "
        "unstable; freq_hz: the exponent's frequency resolved by the dominant harmonic of its periodic part in the "
        "fixed-frame coordinates, see docs/floquet.md). --plot: sigma and frequency against rotor speed with the "
        "identical-blade eigenanalysis (eigen, all factors 1) for comparison. With --config hammond1974 (or any model "
        "of rotor = articulated with support = hub_xy): the articulated rotor on the translating hub, each blade's lag "
        "damper c_lag and spring k_lag scaled by the factors; the modes lag_regressive, lag_progressive, hub_x, hub_y, "
        "lag_collective, lag_differential and the columns hub_x_fraction, hub_y_fraction in place of roll_fraction, "
        "pitch_fraction (docs/articulated.md).",
    )
    floquet.add_argument("--rpm", type=range_type("--rpm"), default="300:700:5",
                         help="rotor speeds start:stop:step [rpm], 10 to 10000 (default 300:700:5)")
    for flag, field in BLADE_OPTIONS.items():
        floquet.add_argument(flag, "--" + field.replace("_", "-"), dest=field, type=blade_list(flag), default=None, metavar="A,B,..",
                             help=f"{help_text(field)}; one number per blade, blade 0 first")
    add_model_options(floquet, law=True)
    add_output_options(floquet)
    floquet.set_defaults(run=run_floquet)


def run_floquet(args):
    from .. import floquet, floquet_figures
    from ..eigen import eigen_sweep

    check_outputs(args)
    model = model_from_args(args, configurations=CONFIGURATIONS)
    factors = {field: getattr(args, field) for field in BLADE_FACTORS if getattr(args, field) is not None}
    if factors:
        model = model.replace(**factors)
    frame = floquet.floquet_sweep(model, args.rpm)
    for note in frame.attrs.get("warnings", []):
        print(f"groundres floquet: warning: {note}")
    write_csv(frame, args.out)
    if args.plot:
        identical = eigen_sweep(model.replace(**{field: None for field in BLADE_FACTORS}), args.rpm)
        title = model.describe(skip=ELASTOMER_LAW) if model.rotor == "bearingless" else (
            f"{args.config}: rotor = {model.rotor}, support = {model.support}, {model.blades} blades, "
            + ", ".join(f"{field} = {','.join(f'{v:g}' for v in getattr(model, field))}" for field in BLADE_FACTORS))
        floquet_figures.exponents(frame, args.plot, comparison=identical, title=title)
    return 0
