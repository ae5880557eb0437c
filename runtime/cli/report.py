"""``groundres report``: the whole study of the default rotor (or a model file) as HTML.

A model file of another configuration than the seed's (the articulated rotor,
the translating hub) gets the studies of ``configuration_report``, on its own
speed range and hub displacements (``--rpm``, ``--hub-x0-mm``).

The analysis modules are imported inside ``run``, so that ``groundres --help``
does not load them.
"""

import os
from pathlib import Path

from ..errors import ValidationError
from ..parameters import Model, load_model
from .options import range_type


def register(subparsers):
    parser = subparsers.add_parser(
        "report",
        help="run every study and write an HTML report with figures, captions and CSVs",
        description="Run every study and write DIR/index.html, self-contained, with the CSV behind each figure "
        "beside it. Without --config the linear studies use the spec's baseline (no landing-gear damping) and the "
        "time-domain studies the baseline with the damping of spec section 4 (zeta_roll 0.082, zeta_pitch 0.0529); "
        "with --config every study uses that model as given. A --config of another configuration (rotor = articulated, "
        "or support = hub_xy; e.g. --config hammond1974) gets the studies that apply to it: eigenanalysis, one damper "
        "inoperative (Floquet), the time response at the least stable speed, the stability map over rpm x initial hub "
        "displacement, and for the articulated rotor the plane of its lag damper and landing-gear damping (docs/articulated.md).",
    )
    parser.add_argument("--out", metavar="DIR", default="report", help="folder to write (default ./report)")
    parser.add_argument("--quick", action="store_true", help="coarser grids, same studies (a few minutes on 2 cores)")
    parser.add_argument("--full-map", action="store_true", help="run every cell of the full report's stability map "
                        "(default: the adaptive map, which runs about a fifth of them and infers the rest; see "
                        "docs/timedomain.md)")
    parser.add_argument("--config", metavar="FILE", help="TOML file of model parameters, used by every study as given "
                        "(default: the spec's baseline, and its section-4 damping in the time domain)")
    parser.add_argument("--rpm", type=range_type("--rpm"), default=None,
                        help="speeds start:stop:step [rpm] of a report of another configuration than the seed's (default: "
                        "250:700 for the bearingless rotor, 100:400 for the articulated)")
    parser.add_argument("--hub-x0-mm", type=range_type("--hub-x0-mm"), default=None,
                        help="initial hub displacements start:stop:step [mm] of that report's stability map (default: 10:200 "
                        "for the bearingless rotor, 5:100 for the articulated)")
    parser.set_defaults(run=run)


def run(args):
    from ..report import run_report

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValidationError(f"--out {out} exists and is not a folder")
    parent = out if out.exists() else out.parent
    if not parent.exists() or not os.access(parent, os.W_OK):
        raise ValidationError(f"--out {out}: cannot create or write into {parent}")
    model = load_model(args.config) if args.config else None
    if model is None or (model.rotor, model.support) == (Model.rotor, Model.support):
        for flag, value in (("--rpm", args.rpm), ("--hub-x0-mm", args.hub_x0_mm)):
            if value is not None:
                raise ValidationError(f"{flag} sets the grid of a report of another configuration than the seed's (rotor = "
                                      "articulated, or support = hub_xy); the seed's report has its own grids: leave it out")
        index = run_report(model, out, quick=args.quick, full_map=args.full_map)
    else:
        from ..configuration_report import ConfigurationGrids

        grids = ConfigurationGrids.make(model, args.quick, args.full_map, args.rpm, args.hub_x0_mm)
        index = run_report(model, out, quick=args.quick, grids=grids)
    print(f"wrote {index}")
    return 0
