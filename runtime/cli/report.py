"""``groundres report``: the whole study of the default rotor (or a model file) as HTML."""

import os
from pathlib import Path

from ..errors import ValidationError
from ..parameters import Model


def register(subparsers):
    parser = subparsers.add_parser(
        "report",
        help="run every study and write an HTML report with figures, captions and CSVs",
        description="Run every study on the defaults (or --config) and write DIR/index.html, "
        "self-contained, with the CSV behind each figure beside it.",
    )
    parser.add_argument("--out", metavar="DIR", default="report", help="folder to write (default ./report)")
    parser.add_argument("--quick", action="store_true", help="coarser grids, same studies (a few minutes on 2 cores)")
    parser.add_argument("--config", metavar="FILE", help="TOML file of model parameters (default: the spec's baseline)")
    parser.set_defaults(run=run)


def run(args):
    from ..report import run_report

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValidationError(f"--out {out} exists and is not a folder")
    parent = out if out.exists() else out.parent
    if not parent.exists() or not os.access(parent, os.W_OK):
        raise ValidationError(f"--out {out}: cannot create or write into {parent}")
    model = Model.load(args.config) if args.config else Model()
    index = run_report(model, out, quick=args.quick)
    print(f"wrote {index}")
    return 0
