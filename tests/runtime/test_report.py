"""The report: every section present, captions carry the model, CSVs are reproducible."""

import io
import re

from groundres.runtime import report
from groundres.runtime.parameters import Model


def _run(model, folder):
    return report.run_report(model, folder, quick=True, progress=io.StringIO())


def test_report_is_deterministic_and_reflects_the_model(tmp_path):
    first = _run(Model(), tmp_path / "a")
    second = _run(Model(), tmp_path / "b")
    csvs = sorted(p.name for p in (tmp_path / "a").glob("*.csv"))
    assert csvs and all((tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes() for n in csvs)
    page = first.read_text()
    assert page.count("<h2>") == len(report.STUDIES)
    assert "data:image/png;base64," in page
    # self-contained: nothing is fetched (base64 figure data may spell "http" by chance, so look at links only)
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page)
    assert second.exists()
    changed = _run(Model(zeta_roll=0.03, K3=1.2e12), tmp_path / "c").read_text()
    titles = [s.split("</h2>")[0] for s in changed.split("<h2>")[1:]]
    captions = dict(zip(titles, (c.split("</p>")[0] for c in changed.split("<p class='caption'>")[1:])))
    assert len(captions) == len(report.STUDIES)
    # every caption names the changed parameters it depends on, and no others
    assert all("K3=1.2e+12" in c for c in captions.values())
    assert "zeta_roll=0.03" in captions["Frequency and damping versus rotor speed"]
    isolated = captions["Lag frequency versus amplitude: modes 1 and 2"]
    assert "zeta_roll" not in isolated and "I_x" not in isolated
