"""``groundres frequency-amplitude``, ``groundres elastomer``, ``groundres hysteresis``.

The isolated blade's lag frequency against amplitude, and the elastomer alone:
studies of the bearingless rotor whatever its support (a ``--config`` of the
bearingless rotor on the translating hub gives the seed's numbers for the same
rotor fields; the articulated rotor is refused). The options' ranges are the library's (``parameters.INPUT_RANGES``); the
library checks them and :func:`groundres.runtime.cli.main` names the flags.
"""

import math
import warnings

from ..contract import ISOLATED_LAG_MODES_MAX, SPRING_ORDERS
from ..output import write_csv
from ..parameters import INPUT_RANGES
from .options import BEARINGLESS_ROTOR, add_model_options, add_output_options, check_outputs, model_from_args, range_type


def _allowed(name, symbol=None):
    return INPUT_RANGES[name].describe(symbol or name)


def register(subparsers):
    fa = subparsers.add_parser(
        "frequency-amplitude",
        help="lag frequency of the isolated blade against tip amplitude (multiple scales, exact, time integration)",
        description="Frequency of one lag mode of the isolated rotating blade against its amplitude, with the "
        "elastomer spring projected on the mode. CSV columns: tip_amplitude (first harmonic of the tip deflection / L), "
        "modal_amplitude (A, first harmonic of the modal coordinate, v_tip = |phi_i(1)| A), omega_linear_per_rev, "
        "omega_perturbation_per_rev (multiple scales; empty where its series is not asymptotic, the last retained "
        "correction larger than the one before it, or not positive), omega_exact_per_rev (energy integral; empty where the "
        "single-mode potential well does not confine the orbit); with --integrate also "
        "omega_time_integration_per_rev and modal_amplitude_time_integration.",
    )
    fa.add_argument("--mode", type=int, default=1, help="lag mode, 1 <= mode <= --modes (--blade-basis fe: <= 8) (default 1)")
    fa.add_argument("--tip-amplitude", dest="tip_amplitude", type=range_type("--tip-amplitude"), default="0:0.06:0.002",
                    help="tip amplitudes v_tip = tip deflection / L, nondimensional, start:stop:step or a,b,c; "
                    f"{_allowed('tip_amplitude', 'v_tip')} (default 0:0.06:0.002)")
    fa.add_argument("--order", type=int, choices=SPRING_ORDERS, default=7, help="spring truncation: highest power of the force, 3, 5 or 7 (default 7)")
    fa.add_argument("--rpm", type=float, default=None,
                    help=f"rotor speed; {_allowed('rpm')} (default: the nominal 32.8 rad/s = 313.2 rpm)")
    fa.add_argument("--integrate", type=int, default=0, metavar="N",
                    help="also integrate the N-mode nonlinear equations in time (CVODES) from rest in --mode, "
                    f"--mode <= N <= {ISOLATED_LAG_MODES_MAX} and <= --modes; 0 = off (default 0)")
    add_model_options(fa, include=("--xi1", "--xi2", "--modes"), elastomer_choices=None, law=True)
    add_output_options(fa)
    fa.set_defaults(run=run_frequency_amplitude)

    el = subparsers.add_parser(
        "elastomer",
        help="describing functions K', K'' and loss factor of the elastomer against amplitude",
        description="The elastomer alone under harmonic motion x = X cos(omega t). CSV columns: amplitude_mm, "
        "k_in_phase_n_per_m (K'), k_quadrature_n_per_m (K''), loss_factor (K''/K'). The plot shows both variants.",
    )
    el.add_argument("--amplitude-mm", dest="amplitude_mm", type=range_type("--amplitude-mm"), default="0.05:3:0.05",
                    help=f"amplitudes X, start:stop:step or a,b,c; {_allowed('amplitude_mm', 'X')} (default 0.05:3:0.05)")
    add_model_options(el, include=(), law=True)
    add_output_options(el)
    el.set_defaults(run=run_elastomer)

    hy = subparsers.add_parser(
        "hysteresis",
        help="force-deflection loops of the elastomer driven harmonically, with K', K'' recovered by Fourier analysis",
        description="Drives the elastomer law through one cycle of x = X cos(omega t) per amplitude, prints K' and K'' "
        "recovered from the loop against the closed forms. CSV columns: amplitude_mm, time_s, phase_rad, "
        "deflection_mm, rate_mm_s, force_n.",
    )
    hy.add_argument("--amplitude-mm", dest="amplitude_mm", type=range_type("--amplitude-mm"), default="1.5,2",
                    help=f"amplitudes X, a,b,c or start:stop:step; {_allowed('amplitude_mm', 'X')} (default 1.5,2)")
    hy.add_argument("--frequency-rad-s", dest="frequency_rad_s", type=float, default=None,
                    help=f"drive frequency omega, also the hysteretic element's omega; {_allowed('frequency_rad_s', 'omega')} "
                    "(default: the blade's first rotating lag frequency at the nominal speed with K1, about 25.47 rad/s); "
                    "the loop does not depend on it")
    hy.add_argument("--samples", type=int, default=4096, help=f"samples per cycle, even, {_allowed('samples', 'N')} (default 4096)")
    add_model_options(hy, include=("--xi1", "--xi2", "--modes"), law=True)
    add_output_options(hy, out_required=False)
    hy.set_defaults(run=run_hysteresis)


def run_frequency_amplitude(args):
    from .. import lag_figures
    from ..blade_modes import describe_basis
    from ..isolated_lag import frequency_amplitude, nominal_rpm

    check_outputs(args)
    model = model_from_args(args, configurations=BEARINGLESS_ROTOR)
    frame = frequency_amplitude(model, args.tip_amplitude, mode=args.mode, order=args.order, rpm=args.rpm, integrate=args.integrate)
    write_csv(frame, args.out)
    if args.plot:
        rpm = nominal_rpm(model) if args.rpm is None else args.rpm
        lag_figures.frequency_amplitude(
            frame, args.plot, tip_at_2mm=frame.attrs["tip_at_calibrated_limit"],
            title=f"lag mode {args.mode}, spring to x^{args.order}, {rpm:.1f} rpm, {describe_basis(model)}"
            + (f", time integration of {args.integrate} modes" if args.integrate else ""),
        )
    return 0


def run_elastomer(args):
    from .. import lag_figures
    from ..elastomer import describing_table, negative_stiffness_onset

    check_outputs(args)
    model = model_from_args(args, configurations=BEARINGLESS_ROTOR)
    frame = describing_table(model, args.amplitude_mm)
    write_csv(frame, args.out)
    if args.plot:
        with warnings.catch_warnings():  # the table above has said it for the chosen variant
            warnings.simplefilter("ignore")
            frames = {variant: describing_table(model, args.amplitude_mm, variant) for variant in ("exact", "published")}
        onset = negative_stiffness_onset(model)
        lag_figures.describing_functions(frames, args.plot, onset_mm=onset * 1e3 if math.isfinite(onset) else None,
                                         calibrated_mm=model.calibrated_deflection_m * 1e3,
                                         title=f"elastomer describing functions (spec section 1), {model.extrapolation} beyond "
                                         f"{model.calibrated_deflection_m * 1e3:g} mm")
    return 0


def run_hysteresis(args):
    from .. import lag_figures
    from ..elastomer import hysteresis_loops, loops_frame

    check_outputs(args)
    model = model_from_args(args, configurations=BEARINGLESS_ROTOR)
    loops = hysteresis_loops(model, args.amplitude_mm, args.frequency_rad_s, args.samples)
    omega = loops[0].frequency_rad_s
    print(f"omega = {omega:.6g} rad/s, {args.samples} samples per cycle, closed forms: {model.describing} variant")
    print("amplitude_mm  K'_loop_N/m  K'_closed_N/m  rel_err  K''_loop_N/m  K''_closed_N/m  rel_err  energy_J_per_cycle")
    for loop in loops:
        print(
            f"{loop.amplitude_m * 1e3:12.6g}  {loop.k_in_phase:11.7g}  {loop.k_in_phase_closed:13.7g}  "
            f"{loop.in_phase_error:7.1e}  {loop.k_quadrature:12.7g}  {loop.k_quadrature_closed:14.7g}  "
            f"{loop.quadrature_error:7.1e}  {loop.dissipated_j:.6g}"
        )
    if args.out:
        write_csv(loops_frame(loops), args.out)
    if args.plot:
        lag_figures.hysteresis(loops, args.plot, title=f"elastomer law driven at omega = {omega:.4g} rad/s")
    return 0
