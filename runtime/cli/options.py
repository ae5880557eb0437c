"""Options shared by the commands: ranges, model parameters, output files.

Light on purpose (no NumPy at import): every command's parser is built from
these when ``groundres --help`` runs.
"""

import argparse
import math
import sys

from ..contract import BLADE_BASES, CONFIGURATIONS, DESCRIBING_VARIANTS, EXTRAPOLATIONS, describe_configurations
from ..errors import ValidationError
from ..output import check_writable
from ..parameters import Model, configuration_of, help_text, load_model, read_config

#: Model options of the analysis commands: flag -> Model field.
MODEL_OPTIONS = {
    "--xi1": "xi1",
    "--xi2": "xi2",
    "--amplitude": "amplitude",
    "--zeta-roll": "zeta_roll",
    "--zeta-pitch": "zeta_pitch",
    "--modes": "modes",
}

#: Options of the blade's basis, offered with ``--modes`` (the size of the cantilever basis): flag -> Model field.
BLADE_OPTIONS = {
    "--blade-basis": "blade_basis",
    "--elements": "elements",
}

#: Options of the elastomer law beyond its calibrated deflection (``add_model_options(..., law=True)``): flag -> Model field.
LAW_OPTIONS = {
    "--extrapolation": "extrapolation",
    "--calibrated-deflection-m": "calibrated_deflection_m",
}

MAX_RANGE_POINTS = 100_000


def parse_range(text, name):
    """``start:stop:step`` (stop included when on the grid), or one value, or ``a,b,c``, as a float array.

    Raises ``ValidationError`` naming ``name`` for malformed or empty ranges,
    values that are not finite, and grids of more than ``MAX_RANGE_POINTS``.
    """
    import numpy as np

    try:
        parts = [float(p) for p in text.split(":" if ":" in text else ",")]
    except ValueError:
        raise ValidationError(f"{name} {text!r} is not a number, a list a,b,c or a range start:stop:step") from None
    if not all(math.isfinite(p) for p in parts):
        raise ValidationError(f"{name} {text}: every value must be finite")
    if ":" not in text:
        return np.array(parts)
    if len(parts) != 3:
        raise ValidationError(f"{name} {text!r} is not a number, a list a,b,c or a range start:stop:step")
    start, stop, step = parts
    if step <= 0:
        raise ValidationError(f"{name} {text}: the step must be > 0")
    if stop < start:
        raise ValidationError(f"{name} {text}: stop must be >= start (ranges are start:stop:step)")
    intervals = (stop - start) / step  # inf when the span overflows or the step underflows
    if not intervals < MAX_RANGE_POINTS:
        raise ValidationError(f"{name} {text}: {intervals + 1:.3g} points, at most {MAX_RANGE_POINTS} allowed")
    return start + step * np.arange(int(math.floor(intervals + 1e-9)) + 1)


class DeprecatedAlias(argparse.Action):
    """An old spelling of an option: stores into the same ``dest`` and prints a warning naming the new one."""

    deprecated_alias = True

    def __init__(self, option_strings, dest, replacement, **kwargs):
        super().__init__(option_strings, dest, **kwargs)
        self.replacement = replacement

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog}: warning: {option_string} is deprecated, use {self.replacement}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_model_options(parser, include=tuple(MODEL_OPTIONS), elastomer_choices=DESCRIBING_VARIANTS, law=False):
    """Add ``--config``, the model options and ``--describing``; help gives each one's range and default.

    With ``--modes`` come ``--blade-basis`` and ``--elements``
    (``BLADE_OPTIONS``): the blade mode's basis and the size of the
    finite-element one.
    ``elastomer_choices``: the variants ``--describing`` offers (with
    ``--elastomer``, its deprecated alias), or ``None`` for no such option.
    ``law``: also ``--extrapolation`` and ``--calibrated-deflection-m``
    (``LAW_OPTIONS``), for the commands whose analysis follows the elastomer
    law beyond its calibrated deflection.
    """
    parser.add_argument("--config", metavar="FILE|NAME", help="TOML file of model parameters (any field of its configuration), "
                        "or a shipped model: seed, hammond1974; options override it")
    for flag in include:
        field = MODEL_OPTIONS[flag]
        kind = int if field == "modes" else float
        parser.add_argument(flag, dest=field, type=kind, default=None, help=help_text(field))
    if "--modes" in include:
        parser.add_argument("--blade-basis", dest="blade_basis", choices=BLADE_BASES, default=None,
                            help="basis of the blade's lag modes: cantilever (Rayleigh-Ritz on --modes functions, the "
                            "published method; default) or fe (--elements Hermite cubic finite elements, converged)")
        parser.add_argument("--elements", dest="elements", type=int, default=None, help=help_text("elements"))
    if elastomer_choices:
        parser.add_argument("--describing", dest="describing", choices=elastomer_choices, default=None,
                            help="describing-function variant of K' (default exact)")
        parser.add_argument("--elastomer", dest="describing", choices=elastomer_choices, action=DeprecatedAlias,
                            replacement="--describing", help="deprecated spelling of --describing")
    if law:
        parser.add_argument("--extrapolation", dest="extrapolation", choices=EXTRAPOLATIONS, default=None,
                            help="elastomer spring beyond --calibrated-deflection-m: polynomial (the fit everywhere, "
                            "published; default) or tangent (the fit's tangent there: no negative stiffness)")
        parser.add_argument("--calibrated-deflection-m", dest="calibrated_deflection_m", type=float, default=None,
                            help=help_text("calibrated_deflection_m"))


#: The configurations ``(rotor, support)`` of the commands that analyse the seed's alone.
SEED_ONLY = CONFIGURATIONS[:1]
#: The configurations of the bearingless rotor: the commands of its elastomer and isolated blade (the support does not enter).
BEARINGLESS_ROTOR = tuple(c for c in CONFIGURATIONS if c[0] == "bearingless")


def model_from_args(args, default=Model, configurations=SEED_ONLY):
    """The Model of ``--config`` (a file or a shipped model's name, or ``default(**overrides)``) with the command-line overrides.

    ``default``: the model without ``--config``, a callable of the overrides
    (``Model``, or ``parameters.time_domain_model`` for the studies compared
    with the time domain); a ``--config`` file is used as given.
    ``configurations``: the ``(rotor, support)`` the command analyses; a
    model of another is refused with a message naming ``rotor``, ``support``
    and the supported ones. The model options are the bearingless rotor's
    (and the pitch/roll support's): with a model of another configuration
    they are refused.
    """
    names = set(MODEL_OPTIONS.values()) | set(BLADE_OPTIONS.values()) | set(LAW_OPTIONS.values()) | {"describing"}
    overrides = {field: getattr(args, field) for field in names if getattr(args, field, None) is not None}
    if getattr(args, "config", None):
        _, data = read_config(args.config)
        rotor, support = configuration_of(data)
        if (rotor, support) in CONFIGURATIONS and (rotor, support) not in configurations:
            raise ValidationError(
                f"--config {args.config} is a model of rotor = {rotor} with support = {support}: groundres {args.command} "
                f"supports {describe_configurations(configurations)} only (groundres eigen supports "
                f"{describe_configurations()})", ("rotor", "support"),
            )
        if (rotor, support) != (Model.rotor, Model.support) and overrides:
            raise ValidationError(
                f"{', '.join(sorted(overrides))}: field(s) of rotor = bearingless with support = pitch_roll, and "
                f"--config {args.config} is a model of rotor = {rotor} with support = {support} (set its fields in the file)",
                tuple(sorted(overrides)),
            )
        return load_model(args.config, **overrides)
    return default(**overrides)


def add_output_options(parser, plot=True, out_required=True):
    """Add ``--out FILE.csv`` (and ``--plot FILE.png``)."""
    parser.add_argument("--out", metavar="FILE.csv", required=out_required, help="CSV file to write")
    if plot:
        parser.add_argument("--plot", metavar="FILE.png", help="figure to write (.png, .svg or .pdf)")


def check_outputs(args):
    """Fail early on output paths that cannot be written or have an unknown figure suffix."""
    if getattr(args, "out", None):
        check_writable(args.out, "--out")
    if getattr(args, "plot", None):
        check_writable(args.plot, "--plot")
        if not str(args.plot).lower().endswith((".png", ".svg", ".pdf")):
            raise ValidationError(f"--plot {args.plot}: the figure must end in .png, .svg or .pdf")


def range_type(name):
    """An argparse ``type`` that parses a range; errors are one line naming ``name``."""

    def parse(text):
        try:
            return parse_range(text, name)
        except ValidationError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    return parse
