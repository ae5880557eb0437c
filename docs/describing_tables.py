"""The results table of docs/nonlinear_stability.md, generated from the runtime.

    python docs/describing_tables.py               # print the table
    python docs/describing_tables.py --write       # rewrite it in its page
    python docs/describing_tables.py --check       # exit 1 if the page's table differs from the code

The study of the page's command, ``groundres describing-stability`` with its
defaults (the time-domain model, 400 to 700 rpm by 5, 0.05 to 5 mm by 0.05),
once with the polynomial law and once with the tangent law; the rows are the
speeds the page discusses. ``tests/test_docs_numbers.py`` runs the check (about
2 s).
"""

import sys
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np

from groundres.runtime.describing_stability import describing_stability
from groundres.runtime.parameters import time_domain_model

DOCS = Path(__file__).resolve().parent
if str(DOCS) not in sys.path:  # also when a test loads this file by its path
    sys.path.insert(0, str(DOCS))
from page_tables import PageTables, markdown  # noqa: E402

LAWS = ("polynomial", "tangent")
#: The speeds of the table (rpm); consecutive ones without a crossing share a row.
RPM = (400, 450, 465, 470, 475, 480, 490, 500, 525, 550, 600, 635, 650, 700)
NAMES = {"threshold": "threshold", "unstable_cycle": "unstable cycle", "limit_cycle": "limit cycle",
         "unstable_at_rest": "unstable at rest"}


@lru_cache(maxsize=None)
def study(extrapolation: str):
    """The page's study with one law (the notes beyond the calibrated range, as the page says, silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return describing_stability(time_domain_model(extrapolation=extrapolation))


def crossings_text(extrapolation: str, rpm: float) -> str:
    """The crossings at ``rpm``: ``threshold 2.310 mm, 0.427 deg; limit cycle ...``."""
    frame = study(extrapolation).crossings
    rows = frame[frame["rpm"] == rpm]
    return "; ".join(f"{NAMES[r.kind]} {r.deflection_mm:#.4g} mm, {r.roll_deg:#.3g} deg" for r in rows.itertuples())


def largest_sigma(extrapolation: str, rpm: float) -> float:
    """The largest ``sigma`` (1/s) of the curve at ``rpm`` over the amplitudes where it is defined."""
    result = study(extrapolation)
    return float(np.nanmax(result.sigma_per_s[:, list(result.rpm).index(rpm)]))


def lowest_threshold_rpm(extrapolation: str = "polynomial") -> float:
    """The speed of the smallest threshold of the whole study (every speed of its grid)."""
    frame = study(extrapolation).crossings
    thresholds = frame[frame["kind"] == "threshold"]
    return float(thresholds.loc[thresholds["deflection_mm"].idxmin(), "rpm"])


def results_table() -> str:
    lowest = lowest_threshold_rpm()
    groups, quiet = [], []
    for rpm in RPM:
        texts = [crossings_text(law, rpm) for law in LAWS]
        if not any(texts):
            quiet.append(rpm)
            continue
        if quiet:
            groups.append((quiet, None))
            quiet = []
        groups.append(([rpm], texts))
    if quiet:
        groups.append((quiet, None))
    rows = []
    for speeds, texts in groups:
        sigmas = "; ".join(", ".join(f"{largest_sigma(law, rpm):.3f}" for law in LAWS) for rpm in speeds)
        if texts is None:
            cells = ["none: stable at every amplitude", "none", f"{sigmas} 1/s"]
        else:
            cells = [texts[0] + (" (the lowest)" if speeds == [lowest] else ""), "the same" if texts[1] == texts[0] else texts[1], sigmas]
        rows.append([", ".join(f"{rpm:g}" for rpm in speeds), *cells])
    return markdown(("rpm", "polynomial law", "tangent law", r"largest $\sigma$ up to 5 mm (polynomial, tangent)"), rows)


TABLES = {"describing-results": ("nonlinear_stability.md", results_table)}
PAGES = PageTables("docs/describing_tables.py", TABLES)
in_page = PAGES.in_page


if __name__ == "__main__":
    sys.exit(PAGES.main(__doc__.splitlines()[0]))
