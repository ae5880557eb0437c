"""The adaptive map's rule replayed on a full map: which cells each variant of the signature runs, and what it infers.

A full map (``groundres stability-map ... --out FULL.csv``, every cell run) holds
the row every cell of an adaptive map would get if it were run (runs are
deterministic), so the rule of :mod:`groundres.runtime.timedomain.refine` can
be replayed on it stage by stage without integrating: for each variant of what
neighbours must share (``VARIANTS``), the cells run, and of the cells inferred
how many agree with the full map in verdict, and in verdict, flags and status.
With ``--cpu CPU.csv`` (``rpm,roll0_deg,cpu_s`` per cell), the share of the
full map's CPU each variant runs.

Reproduce (from the repository root)::

    groundres stability-map --rpm 250:700:10 --roll0-deg 0.1:10:0.1 --jobs 2 --out /tmp/full.csv
    python benchmarks/replay_adaptive.py /tmp/full.csv
"""

import argparse

import pandas as pd

from groundres.runtime.timedomain import refine
from groundres.runtime.timedomain.constants import DEFAULT_COARSE
from groundres.runtime.timedomain.table import key

FLAGS = ["left_calibrated_range", "negative_stiffness_reached"]

#: name -> the columns neighbours must share to infer (an inferred cell takes the first neighbour's row)
VARIANTS = {
    "verdict, flags, status (refine.SIGNATURE)": ["verdict", *FLAGS, "status"],
    "verdict, flags": ["verdict", *FLAGS],
    "verdict alone": ["verdict"],
}


def replay(rows, speeds, angles, coarse, columns):
    """``(run, inferred)``: the cells run and ``{cell: neighbours' rows}`` of the cells inferred, stage by stage."""
    refinement = refine.Refinement(speeds, angles, coarse)
    known = {cell: rows[cell] for cell in refinement.first()}
    run, inferred = set(known), {}
    for spacing in refinement.spacings[:-1]:
        for cell, neighbours, _ in (entry for stage in refinement.stages(spacing) for entry in stage):
            found = [known[c] for c in neighbours]
            if len({tuple(row[c] for c in columns) for row in found}) == 1:
                inferred[cell] = found
                known[cell] = {**rows[cell], **{c: found[0][c] for c in ["verdict", *FLAGS, "status"]}}
            else:
                run.add(cell)
                known[cell] = rows[cell]
    return run, inferred


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("full", help="a full map's CSV")
    parser.add_argument("--coarse", type=int, default=DEFAULT_COARSE)
    parser.add_argument("--cpu", help="CSV of rpm, roll0_deg, cpu_s per cell")
    args = parser.parse_args()
    frame = pd.read_csv(args.full, keep_default_na=False)
    rows = {key(r["rpm"], r["roll0_deg"]): r for r in frame.to_dict("records")}
    speeds, angles = sorted({c[0] for c in rows}), sorted({c[1] for c in rows})
    cpu = None
    if args.cpu:
        times = pd.read_csv(args.cpu)
        cpu = {key(r["rpm"], r["roll0_deg"]): r["cpu_s"] for r in times.to_dict("records")}
    print(f"{args.full}: {len(rows)} cells, coarse {args.coarse}")
    for name, columns in VARIANTS.items():
        run, inferred = replay(rows, speeds, angles, args.coarse, columns)
        verdict = sum(rows[c]["verdict"] == n[0]["verdict"] for c, n in inferred.items())
        whole = sum(all(rows[c][k] == n[0][k] for k in ["verdict", *FLAGS, "status"]) for c, n in inferred.items())
        mixed = [c for c, n in inferred.items() if len({row["status"] for row in n}) > 1]
        wrong = sum(rows[c]["status"] != inferred[c][0]["status"] for c in mixed)
        n = len(rows)
        share = f", {sum(cpu[c] for c in run) / sum(cpu.values()):.1%} of the CPU" if cpu else ""
        print(f"  {name}: {len(run)} run ({len(run) / n:.1%}{share}); verdict equal {len(run) + verdict} "
              f"({(len(run) + verdict) / n:.2%}); verdict, flags and status equal {len(run) + whole} ({(len(run) + whole) / n:.2%}); "
              f"inferred between neighbours of different statuses: {len(mixed)}, of which the full map has another status than "
              f"the first neighbour's in {wrong}")


if __name__ == "__main__":
    main()
