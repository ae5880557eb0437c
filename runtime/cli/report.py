"""``groundres report``: the whole study of the default rotor (or a model file) as HTML.

The analysis modules are imported inside ``run``, so that ``groundres --help``
does not load them.
"""

import os
from pathlib import Path

from ..errors import ValidationError
from ..parameters import Model


def register(subparsers):
    parser = subparsers.add_parser(
        "report",
        help="run every study and write an HTML report with figures, captions and CSVs",
        description="Run every study and write DIR/index.html, self-contained, with the CSV behind each figure "
        "beside it. Without --config the linear studies use the spec's baseline (no landing-gear damping) and the "
        "time-domain studies the baseline with the damping of spec section 4 (zeta_roll 0.082, zeta_pitch 0.0529); "
        "with --config every study uses that model as given.",
    )
    parser.add_argument("--out", metavar="DIR", default="report", help="folder to write (default ./report)")
    parser.add_argument("--quick", action="store_true", help="coarser grids, same studies (a few minutes on 2 cores)")
    parser.add_argument("--full-map", action="store_true", help="run every cell of the full report's stability map "
                        "(default: the adaptive map, which runs about a fifth of them and infers the rest; see "
                        "docs/timedomain.md)")
    parser.add_argument("--config", metavar="FILE", help="TOML file of model parameters, used by every study as given "
                        "(default: the spec's baseline, and its section-4 damping in the time domain)")
    parser.set_defaults(run=run)


def run(args):
    from ..report import run_report

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValidationError(f"--out {out} exists and is not a folder")
    parent = out if out.exists() else out.parent
    if not parent.exists() or not os.access(parent, os.W_OK):
        raise ValidationError(f"--out {out}: cannot create or write into {parent}")
    model = Model.load(args.config) if args.config else None
    index = run_report(model, out, quick=args.quick, full_map=args.full_map)
    print(f"wrote {index}")
    return 0
