"""Options shared by the commands: ranges, model parameters, output files."""

import argparse
import math

import numpy as np

from ..errors import ValidationError
from ..output import check_writable
from ..parameters import Model, help_text

#: Model options of the analysis commands: flag -> Model field.
MODEL_OPTIONS = {
    "--xi1": "xi1",
    "--xi2": "xi2",
    "--amplitude": "amplitude",
    "--zeta-roll": "zeta_roll",
    "--zeta-pitch": "zeta_pitch",
    "--modes": "modes",
}

MAX_RANGE_POINTS = 100_000


def parse_range(text, name):
    """``start:stop:step`` (stop included when on the grid), or one value, or ``a,b,c``.

    Raises ``ValidationError`` naming ``name`` for malformed or empty ranges.
    """
    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if not all(math.isfinite(p) for p in parts):
                raise ValueError
            if step <= 0:
                raise ValidationError(f"{name} {text}: the step must be > 0")
            if stop < start:
                raise ValidationError(f"{name} {text}: stop must be >= start (ranges are start:stop:step)")
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            if count > MAX_RANGE_POINTS:
                raise ValidationError(f"{name} {text}: {count} points, at most {MAX_RANGE_POINTS} allowed")
            return start + step * np.arange(count)
        values = np.array([float(p) for p in text.split(",")])
        if not np.all(np.isfinite(values)):
            raise ValueError
        return values
    except ValidationError:
        raise
    except ValueError:
        raise ValidationError(f"{name} {text!r} is not a number, a list a,b,c or a range start:stop:step") from None


def add_model_options(parser, include=tuple(MODEL_OPTIONS), elastomer_choices=("exact", "published")):
    """Add ``--config`` and the model options; defaults come from the spec's baseline."""
    parser.add_argument("--config", metavar="FILE", help="TOML file of model parameters (any Model field); options override it")
    for flag in include:
        field = MODEL_OPTIONS[flag]
        kind = int if field == "modes" else float
        parser.add_argument(flag, dest=field, type=kind, default=None, help=help_text(field))
    if elastomer_choices:
        parser.add_argument("--elastomer", dest="describing", choices=elastomer_choices, default=None, help="describing-function variant (default exact)")


def model_from_args(args):
    """The Model of ``--config`` (or the defaults) with the command-line overrides."""
    overrides = {field: getattr(args, field) for field in set(MODEL_OPTIONS.values()) | {"describing"} if getattr(args, field, None) is not None}
    if getattr(args, "config", None):
        return Model.load(args.config, **overrides)
    return Model(**overrides)


def add_output_options(parser, plot=True, out_required=True):
    parser.add_argument("--out", metavar="FILE.csv", required=out_required, help="CSV file to write")
    if plot:
        parser.add_argument("--plot", metavar="FILE.png", help="figure to write (.png or .svg)")


def check_outputs(args):
    """Fail early on output paths that cannot be written or have an unknown figure suffix."""
    if getattr(args, "out", None):
        check_writable(args.out, "--out")
    if getattr(args, "plot", None):
        check_writable(args.plot, "--plot")
        if not str(args.plot).lower().endswith((".png", ".svg", ".pdf")):
            raise ValidationError(f"--plot {args.plot}: the figure must end in .png, .svg or .pdf")


def range_type(name):
    """An argparse ``type`` that parses a range and reports errors as ``ValidationError`` later."""

    def parse(text):
        try:
            return parse_range(text, name)
        except ValidationError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    return parse
