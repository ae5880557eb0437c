"""``groundres eigen`` and ``groundres locations``: the linear eigenanalysis from the command line.

The analysis modules are imported inside the run functions, so that
``groundres --help`` does not load them.
"""

from ..contract import CONFIGURATIONS
from ..output import write_csv
from .options import BEARINGLESS_ROTOR, add_model_options, add_output_options, check_outputs, model_from_args, range_type

#: The skipped parameters of the figure titles (the elastomer law).
ELASTOMER_LAW = ("K1", "K3", "K5", "K7", "F", "h1")


def register(subparsers):
    eigen = subparsers.add_parser(
        "eigen",
        help="frequencies and decay rates of the coupled rotor/fuselage versus rotor speed",
        description="Linear eigenanalysis versus rotor speed. CSV columns: rpm,mode,freq_hz,sigma_per_s,"
        "damping_ratio,lag_fraction,roll_fraction,pitch_fraction (one row per mode and speed; sigma > 0 is "
        "unstable; damping_ratio = -sigma/|s|; the fractions are the mode's kinetic energy in the blades' lag, "
        "fuselage roll and pitch, summing to 1: a label is the judgement they support, see docs/eigen.md). "
        "With a model of support = hub_xy (--config hammond1974, or the bearingless rotor on that hub): the modes "
        "lag_regressive, lag_progressive, hub_x, hub_y and the columns lag_fraction, hub_x_fraction, hub_y_fraction in "
        "place of roll_fraction, pitch_fraction; the articulated rotor's also lag_collective, lag_differential, which "
        "on support = pitch_roll come with the seed's modes and columns (docs/articulated.md).",
    )
    eigen.add_argument("--rpm", type=range_type("--rpm"), default="50:700:5", help="rotor speeds start:stop:step [rpm] (default 50:700:5)")
    add_model_options(eigen, law=True)
    add_output_options(eigen)
    eigen.set_defaults(run=run_eigen)

    locations = subparsers.add_parser(
        "locations",
        help="worst decay rate over a speed range for a grid of elastomer stations",
        description="Location study. CSV columns: xi1,xi2,max_sigma_roll_per_s,rpm_at_max_roll,"
        "max_sigma_pitch_per_s,rpm_at_max_pitch,max_sigma_per_s,rpm_at_max,mode_at_max (the last three: the "
        "least stable mode whatever its label). With a model of the bearingless rotor on support = hub_xy (--config "
        "FILE): max_sigma_hub_y_per_s,rpm_at_max_hub_y,max_sigma_hub_x_per_s,rpm_at_max_hub_x in place of the roll's "
        "and pitch's columns. At most 1,000,000 points xi1 x xi2 x rpm.",
    )
    locations.add_argument("--xi1", dest="xi1_grid", type=range_type("--xi1"), default="0.01:0.1:0.01", help="elastomer stations (default 0.01:0.1:0.01)")
    locations.add_argument("--xi2", dest="xi2_grid", type=range_type("--xi2"), default="0.15:0.35:0.01", help="torque-tube attachments (default 0.15:0.35:0.01)")
    locations.add_argument("--rpm", type=range_type("--rpm"), default="250:700:5", help="rotor speeds [rpm] (default 250:700:5)")
    add_model_options(locations, include=("--amplitude", "--zeta-roll", "--zeta-pitch", "--modes"), law=True)
    add_output_options(locations)
    locations.set_defaults(run=run_locations)


def run_eigen(args):
    from .. import figures
    from ..eigen import eigen_sweep

    check_outputs(args)
    model = model_from_args(args, configurations=CONFIGURATIONS)
    frame = eigen_sweep(model, args.rpm)
    for note in frame.attrs.get("warnings", []):
        print(f"groundres eigen: warning: {note}")
    write_csv(frame, args.out)
    if args.plot:
        title = model.describe(skip=ELASTOMER_LAW) if model.rotor == "bearingless" else (
            f"{args.config}: rotor = {model.rotor}, support = {model.support}, {model.blades} blades")
        figures.frequency_and_damping(frame, args.plot, title=title)
    return 0


def run_locations(args):
    from .. import figures
    from ..studies import location_study

    check_outputs(args)
    model = model_from_args(args, configurations=BEARINGLESS_ROTOR)
    frame = location_study(model, args.xi1_grid, args.xi2_grid, args.rpm)
    write_csv(frame, args.out)
    if args.plot:
        figures.location_map(frame, args.plot, title=model.describe(skip=("xi1", "xi2") + ELASTOMER_LAW))
    return 0
