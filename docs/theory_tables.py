"""The table of error slopes in docs/theory/multiple_scales.md, from the test's own cases.

    python docs/theory_tables.py            # print it
    python docs/theory_tables.py --write    # rewrite it in its page
    python docs/theory_tables.py --check    # exit 1 if the page differs from what the code gives

The oscillators, amplitudes, truncations and slope fit are those of
``tests/derive/test_multiple_scales.py``, imported from it (one definition):
the test asserts each slope to 0.5, this table gives the fitted values to two
decimals, and ``tests/test_docs_numbers.py`` checks the page against it. It
derives the multiple-scales series with SymPy (about 2 s).
"""

import importlib.util
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
if str(DOCS) not in sys.path:  # also when a test loads this file by its path
    sys.path.insert(0, str(DOCS))
from page_tables import PageTables, markdown  # noqa: E402

TEST = DOCS.parent / "tests" / "derive" / "test_multiple_scales.py"


def _test_module():
    spec = importlib.util.spec_from_file_location("test_multiple_scales", TEST)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def slope_table() -> str:
    """Log-log slopes of the errors against the exact quadrature, cubic and 7th-order oscillators."""
    from groundres.derive.multiple_scales import frequency_amplitude, frequency_peak_amplitude, peak_amplitude, published_frequency_amplitude

    t = _test_module()
    S, A = t.S, t.AMPLITUDES
    exact = {order: osc.frequency_shift(osc.peak_for_first_harmonic(A)) for order, osc in t.CASES.items()}

    def truncation(corrections):
        return [t._slope(A, t._numeric(t._truncated(frequency_amplitude(o), corrections) - S.w)(A) - exact[o]) for o in t.CASES]

    rows = [("$w$ + $A^2$ term", truncation(1), "4"), ("+ $A^4$ terms", truncation(2), "6"),
            ("+ $A^6$ terms (full result)", truncation(3), "8"),
            ("published formula", [t._slope(A, t._numeric(published_frequency_amplitude().subs({S.a5: 0, S.a7: 0}) - S.w)(A) - exact[3]),
                                   t._slope(A, t._numeric(published_frequency_amplitude() - S.w)(A) - exact[7])], "(8 if it were right)"),
            ("peak form vs exact at the peak", [t._slope(A, t._numeric(frequency_peak_amplitude(o) - S.w)(A) - osc.frequency_shift(A))
                                                for o, osc in t.CASES.items()], "8"),
            ("$Z_\\text{max}(A)$, relative error", [t._slope(A, t._numeric(peak_amplitude(o))(A) / osc.peak_for_first_harmonic(A) - 1)
                                                   for o, osc in t.CASES.items()], "8")]
    return markdown(("truncation", "cubic only", "7th order", "expected"),
                    [[name, *(f"{s:.2f}" for s in slopes), expected] for name, slopes, expected in rows])


def full_result_error(order: int, amplitude: float = 1.0) -> float:
    """``|omega_MMS - omega_exact|`` of the three-term series at a first-harmonic amplitude, the test's oscillator of ``order``."""
    from groundres.derive.multiple_scales import frequency_amplitude

    t = _test_module()
    osc = t.CASES[order]
    return abs(float(t._numeric(frequency_amplitude(order) - t.S.w)(amplitude)) - float(osc.frequency_shift(osc.peak_for_first_harmonic(amplitude))))


TABLES = {"multiple-scales-slopes": ("theory/multiple_scales.md", slope_table)}
PAGES = PageTables("docs/theory_tables.py", TABLES)
in_page = PAGES.in_page


if __name__ == "__main__":
    sys.exit(PAGES.main(__doc__.splitlines()[0]))
