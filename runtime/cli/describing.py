"""``groundres describing-stability``: where the rotor/fuselage goes unstable, by elastomer amplitude.

The model defaults to the support damping of the time-domain studies (``zeta_roll 0.082``,
``zeta_pitch 0.0529``, ``parameters.time_domain_model``), since the two are compared, unless
``--zeta-roll``/``--zeta-pitch`` or the ``--config`` file set it. The analysis is imported
inside :func:`run`.
"""

from ..output import write_csv
from ..parameters import TIME_DOMAIN_DAMPING, time_domain_model
from .options import BEARINGLESS_ROTOR, MODEL_OPTIONS, add_model_options, add_output_options, check_outputs, model_from_args, range_type


def register(subparsers):
    parser = subparsers.add_parser(
        "describing-stability",
        help="stability thresholds and limit cycles against elastomer amplitude (describing functions)",
        description="For each speed, the least stable mode's decay rate sigma(D) of the eigenanalysis with the "
        "elastomer's equivalent elements K'(D), K''(D), and the amplitudes D where it crosses zero. CSV columns: "
        "rpm,deflection_mm,roll_deg,kind,mode,sigma_slope_per_s_per_mm,peak_deflection_mm,note (one row per "
        "crossing: kind threshold = the edge of the stable rest state's basin, unstable_cycle, limit_cycle (stable), "
        "unstable_at_rest; roll_deg the fuselage roll amplitude of the critical mode at that elastomer amplitude). "
        "With a model of the bearingless rotor on support = hub_xy (--config FILE): hub_y_mm, the hub's amplitude in y, "
        "in place of roll_deg, and the modes hub_x, hub_y. See docs/nonlinear_stability.md.",
        allow_abbrev=False,  # --amplitude (the model option of the other commands) is not --amplitudes-mm
    )
    parser.add_argument("--rpm", type=range_type("--rpm"), default="400:700:5", help="rotor speeds start:stop:step [rpm] (default 400:700:5)")
    parser.add_argument("--amplitudes-mm", dest="amplitude_mm", type=range_type("--amplitudes-mm"), default="0.05:5:0.05",
                        help="elastomer amplitudes D (first harmonic of the deflection), increasing, start:stop:step or "
                        "a,b,c [mm] (default 0.05:5:0.05)")
    add_model_options(parser, include=tuple(flag for flag in MODEL_OPTIONS if flag != "--amplitude"), law=True)
    for action in parser._actions:
        if action.dest in TIME_DOMAIN_DAMPING:
            action.help = (f"landing-gear damping ratio in {action.dest.split('_')[1]} (default "
                           f"{TIME_DOMAIN_DAMPING[action.dest]}, the time-domain studies')")
    add_output_options(parser)
    parser.set_defaults(run=run)


#: The support's damping in the summary line and the figure's title.
SUPPORT_DAMPING = {"pitch_roll": "zeta_roll {model.zeta_roll:g}, zeta_pitch {model.zeta_pitch:g}",
                   "hub_xy": "hub damping x {model.hub_damping_x_n_s_per_m:g}, y {model.hub_damping_y_n_s_per_m:g} N s/m"}
#: How the summary line names the crossings' support amplitude.
AMPLITUDE_WORDS = {"roll_deg": ("roll", "deg"), "hub_y_mm": ("hub y", "mm")}


def run(args):
    from .. import describing_figures
    from ..describing_stability import SUPPORT_AMPLITUDE, describing_stability

    check_outputs(args)
    model = model_from_args(args, default=time_domain_model, configurations=BEARINGLESS_ROTOR)
    result = describing_stability(model, args.rpm, args.amplitude_mm)
    support = SUPPORT_DAMPING[model.support].format(model=model)
    amplitude = SUPPORT_AMPLITUDE[model.support]
    frame = result.crossings
    write_csv(frame, args.out)
    kinds = ", ".join(f"{kind} at {frame.loc[frame['kind'] == kind, 'rpm'].nunique()} speeds"
                      for kind in frame["kind"].unique()) or "no crossing: sigma < 0 at every amplitude"
    print(f"{result.rpm.size} speeds x {result.deflection_mm.size} amplitudes, {model.extrapolation} law, {support}: {kinds}")
    thresholds = frame[frame["kind"] == "threshold"]
    if len(thresholds):
        lowest = thresholds.loc[thresholds["deflection_mm"].idxmin()]
        what, unit = AMPLITUDE_WORDS[amplitude]
        print(f"lowest threshold D = {lowest['deflection_mm']:.4g} mm ({what} {lowest[amplitude]:.3g} {unit}) at {lowest['rpm']:g} rpm")
    if args.plot:
        describing_figures.describing_stability(
            result, args.plot, title=f"describing-function stability, {model.extrapolation} law beyond "
            f"{model.calibrated_deflection_m * 1e3:g} mm, {model.describing} K', {support}")
    return 0
