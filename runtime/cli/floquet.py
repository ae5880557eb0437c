"""``groundres floquet``: Floquet stability of dissimilar blades (one damper inoperative, mistuned blades).

The analysis modules are imported inside the run function, so that
``groundres --help`` does not load them.
"""

import argparse

from ..output import write_csv
from ..parameters import BLADE_FACTORS, help_text
from .options import add_model_options, add_output_options, check_outputs, model_from_args, range_type

#: The per-blade flags: flag -> Model field.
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
        "identical-blade eigenanalysis (eigen, all factors 1) for comparison.",
    )
    floquet.add_argument("--rpm", type=range_type("--rpm"), default="300:700:5",
                         help="rotor speeds start:stop:step [rpm], 10 to 10000 (default 300:700:5)")
    for flag, field in BLADE_OPTIONS.items():
        floquet.add_argument(flag, dest=field, type=blade_list(flag), default=None, metavar="A,B,..",
                             help=f"{help_text(field)}; one number per blade, blade 0 first")
    add_model_options(floquet)
    add_output_options(floquet)
    floquet.set_defaults(run=run_floquet)


def run_floquet(args):
    from .. import floquet, floquet_figures
    from ..eigen import eigen_sweep

    check_outputs(args)
    model = model_from_args(args)
    factors = {field: getattr(args, field) for field in BLADE_FACTORS if getattr(args, field) is not None}
    if factors:
        model = model.replace(**factors)
    frame = floquet.floquet_sweep(model, args.rpm)
    for note in frame.attrs.get("warnings", []):
        print(f"groundres floquet: warning: {note}")
    write_csv(frame, args.out)
    if args.plot:
        identical = eigen_sweep(model.replace(**{field: None for field in BLADE_FACTORS}), args.rpm)
        floquet_figures.exponents(frame, args.plot, comparison=identical, title=model.describe(skip=("K1", "K3", "K5", "K7", "F", "h1")))
    return 0
