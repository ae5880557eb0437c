"""The report: every section present, captions carry the model, CSVs are reproducible."""

import io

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
    assert "data:image/png;base64," in page and "http" not in page.replace("http-equiv", "")
    assert second.exists()
    changed = _run(Model(zeta_roll=0.03), tmp_path / "c").read_text()
    assert changed.count("zeta_roll=0.03") >= len(report.STUDIES) - 1  # the support-damping study varies it, and says so
