"""The report: every section present, captions carry the model, CSVs are reproducible, the summary
and the key numbers name the least stable mode whatever its label, each study's default model."""

import html
import io
import re

import numpy as np
import pandas as pd
import pytest

from groundres.runtime import report
from groundres.runtime.parameters import Model


def _run(model, folder, **options):
    return report.run_report(model, folder, quick=True, progress=io.StringIO(), **options)


def _sections(page):
    """``{title: text of the section}`` (tags dropped, entities decoded)."""
    parts = re.split(r"<h2[^>]*>", page)[1:]
    return {p.split("</h2>")[0]: html.unescape(re.sub(r"<[^>]+>", " ", p.split("</h2>", 1)[1])) for p in parts}


def test_report_is_deterministic_and_reflects_the_model(tmp_path):
    first = _run(Model(), tmp_path / "a")
    second = _run(Model(), tmp_path / "b")
    written = sorted(p.name for p in (tmp_path / "a").iterdir() if p.suffix in (".csv", ".png", ".html"))
    assert written and all((tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes() for n in written)
    page = first.read_text()
    assert page.count("<h2 ") == len(report.STUDIES) + 1  # the summary, then one per study
    assert "data:image/png;base64," in page
    # self-contained: nothing is fetched (base64 figure data may spell "http" by chance, so look at links only)
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page)
    assert second.exists()
    changed = _run(Model(zeta_roll=0.03, K3=1.2e12), tmp_path / "c").read_text()
    titles = [s.split("</h2>")[0] for s in re.split(r"<h2[^>]*>", changed)[2:]]
    captions = dict(zip(titles, (c.split("</p>")[0] for c in changed.split("<p class='caption'>")[1:])))
    assert len(captions) == len(report.STUDIES)
    # every caption names the changed parameters it depends on, and no others
    assert all("K3=1.2e+12" in c for c in captions.values())
    assert "zeta_roll=0.03" in captions["Frequency and damping versus rotor speed"]
    isolated = captions["Lag frequency versus amplitude: modes 1 and 2"]
    assert "zeta_roll" not in isolated and "I_x" not in isolated


def test_support_damping_numbers_name_the_unstable_lag_labelled_mode(tmp_path):
    """Issue reproducer: with zeta 0.082/0.0529 the mode unstable near 525 rpm (+0.88 1/s) is lag-labelled."""
    page = _run(None, tmp_path, studies=(report.support_damping_study,)).read_text()
    text = _sections(page)["Support damping and elastomer location"]
    assert re.search(r"zeta 0\.082/0\.0529, xi 0\.1-0\.25\s+lag_regressive \+0\.8[78]\d 1/s at 5[23]0 rpm", text), text
    assert "480-660 rpm (lag_regressive 480-660 rpm)" in text
    summary = _sections(page)["Summary: stability of every configuration studied"]
    assert re.search(r"zeta 0\.082/0\.0529, xi 0\.1-0\.25\s+unstable\s+480-660 rpm", summary), summary


def test_summary_links_every_configuration_to_its_section(tmp_path):
    studies = (report.baseline_study, report.amplitude_study, report.location_surface_study)
    page = _run(None, tmp_path, studies=studies).read_text()
    summary = page.split("<h2 id='summary'>")[1].split("<h2 ")[0]
    rows = re.findall(r"<tr>(.*?)</tr>", summary)[1:]
    assert len(rows) == 1 + 4 + 1  # baseline, four amplitudes, the location grid
    anchors = set(re.findall(r"<h2 id='([^']+)'>", page))
    for row in rows:
        link = re.search(r"href='#([^']+)'", row).group(1)
        assert link in anchors
        assert ("stable" in row) and ("1/s" in row)
    baseline = html.unescape(re.sub(r"<[^>]+>", "|", rows[0]))
    assert "unstable" in baseline and "230-700 rpm" in baseline and "body_roll +1.676 1/s at 520 rpm" in baseline


def test_each_study_starts_from_its_default_model_unless_one_is_given(tmp_path):
    studies = (report.baseline_study, report.STUDIES[-4])  # the linear baseline and the 0.8 degree time response
    for model, linear, time_domain in ((None, "zeta_roll=0,", "zeta_roll=0.082,"), (Model(), "zeta_roll=0,", "zeta_roll=0,")):
        page = _run(model, tmp_path / str(model is None), studies=studies).read_text()
        captions = page.split("<p class='caption'>")[1:]
        assert linear in captions[0] and time_domain in captions[1]
    assert "time_domain_model()" in (tmp_path / "True" / "index.html").read_text()


def test_progress_is_a_bool_or_a_stream(tmp_path, capsys):
    report.run_report(None, tmp_path / "quiet", quick=True, studies=(report.elastomer_study,), progress=False)
    assert capsys.readouterr().err == ""
    report.run_report(None, tmp_path / "loud", quick=True, studies=(report.elastomer_study,))
    assert "[1/1] elastomer done" in capsys.readouterr().err
    stream = io.StringIO()
    report.run_report(None, tmp_path / "stream", quick=True, studies=(report.elastomer_study,), progress=stream)
    assert "[1/1] elastomer ..." in stream.getvalue()


def test_blade_bases_section_shows_both_bases_against_the_finite_element_reference(tmp_path):
    """The section's rows are the published basis' mode (linear_system of Model()) and the finite elements' converged one."""
    from groundres.runtime.eigen import linear_system

    page = _run(None, tmp_path, studies=(report.blade_bases_study,)).read_text()
    text = _sections(page)["First lag mode of the blade in both bases: cantilever functions and finite elements"]
    frame = pd.read_csv(tmp_path / "blade_bases.csv")
    assert list(frame["blade_basis"].unique()) == ["cantilever", "fe"] and frame["reference"].sum() == 1
    assert frame.loc[frame["reference"], ["blade_basis", "size"]].values.tolist() == [["fe", 40]]
    nominal = Model().omega_nominal_rad_s * 60 / (2 * np.pi)
    published = linear_system(Model(), nominal)
    row = frame[(frame["blade_basis"] == "cantilever") & (frame["size"] == 8)].iloc[0]
    assert row["Psi1"] == pytest.approx(float(published.Psi1), rel=1e-9) and f"{row['Psi1']:.7f}" in text
    assert re.search(r"finite elements, n = 40\s+0\.761056\d\s+-0\.0301015\s+reference", text), text
    # the finite elements converge to 1e-4 of the reference well before 40 elements; 16 functions do not
    errors = frame.set_index(["blade_basis", "size"])["Psi1_relative_error"].abs()
    assert errors["fe", 10] < 1e-4 < errors["cantilever", 16]


def test_the_full_reports_map_is_adaptive_unless_full_map_and_says_so(tmp_path):
    from dataclasses import replace

    from groundres.runtime.timedomain.constants import DEFAULT_COARSE

    assert report.Grids.make(False).map_coarse == DEFAULT_COARSE
    assert report.Grids.make(False, full_map=True).map_coarse is None and report.Grids.make(True).map_coarse is None
    small = replace(report.Grids.make(True), map_rpm=np.arange(450.0, 651.0, 50.0), map_roll0_deg=np.array([0.5, 2.0, 4.0, 6.0, 8.0]))
    pages = {}
    for coarse in (None, 2):
        folder = tmp_path / str(coarse)
        folder.mkdir()
        section = report.stability_map_study(report.time_domain_model(), replace(small, map_coarse=coarse), folder)
        frame = pd.read_csv(folder / "stability_map.csv", keep_default_na=False)
        pages[coarse] = section, frame
    (full, full_frame), (adaptive, adaptive_frame) = pages[None], pages[2]
    assert "Adaptive" not in full.caption and full_frame["computed"].astype(str).eq("True").all()
    run = int(adaptive_frame["computed"].astype(str).eq("True").sum())
    assert 0 < run < len(adaptive_frame) == 25
    assert f"{run} of 25 cells run" in adaptive.caption and "--full-map" in adaptive.caption
    assert ("polynomial: cells run (adaptive map)", f"{run} of 25, the others inferred") in adaptive.numbers


def test_the_report_command_passes_full_map(tmp_path, monkeypatch, capsys):
    from groundres.runtime.cli import main

    asked = []
    monkeypatch.setattr(report, "run_report", lambda model, out, **options: asked.append(options) or out / "index.html")
    assert main(["report", "--out", str(tmp_path / "a")]) == 0 and main(["report", "--full-map", "--out", str(tmp_path / "b")]) == 0
    assert [a["full_map"] for a in asked] == [False, True]
    capsys.readouterr()


def test_the_ten_degree_response_names_where_its_divergence_comes_from(tmp_path):
    """Both extrapolations at 450 rpm from 10 deg: the polynomial diverges past its negative-stiffness onset, the tangent
    law's run decays, and the describing function has no threshold there."""
    study = report._time_response_study(10.0)
    text = _sections(_run(None, tmp_path, studies=(study,)).read_text())["Time response at 450 rpm after a 10 degree roll disturbance"]
    assert re.search(r"nonlinear law, polynomial beyond 2 mm\s+unstable", text), text
    assert re.search(r"nonlinear law, tangent beyond 2 mm\s+stable", text), text
    assert "the polynomial's negative stiffness beyond 2.611 mm: the same run with the tangent beyond 2 mm is stable" in text
    assert "no threshold up to 8 mm" in text
    assert {p.name for p in tmp_path.glob("time_450rpm_10deg_*.csv")} == {
        "time_450rpm_10deg_nonlinear.csv", "time_450rpm_10deg_nonlinear_tangent.csv", "time_450rpm_10deg_linear.csv"}


def test_the_damper_inoperative_section_has_hammonds_floquet_result(tmp_path):
    """Hammond's rotor with blade 0's damper out: unstable on the grid where floquet says, the edges of floquet.unstable_speeds."""
    from groundres.runtime import floquet
    from groundres.runtime.parameters import load_model

    page = _run(None, tmp_path, studies=(report.damper_inoperative_study,)).read_text()
    text = " ".join(_sections(page)["One damper inoperative"].split())
    failed = load_model("hammond1974").replace(blade_damping_scale=(0, 1, 1, 1))
    rpm = np.arange(100.0, 400.5, 10.0)
    (low, high), = floquet.unstable_speeds(failed, rpm)
    assert f"edges of the unstable range (Brent's method on the largest sigma) {low:.2f}-{high:.2f} rpm" in text
    on_grid = rpm[floquet.floquet_analysis(failed, rpm).max_sigma_per_s > 0]
    assert f"hammond1974, one damper inoperative (Floquet) {on_grid[0]:g}-{on_grid[-1]:g} rpm" in text
    assert re.search(r"hammond1974, every damper \(eigen\) none lag_regressive -0\.33\d 1/s at 250 rpm \(energy: lag 0\.8\d, "
                     r"hub_x 0\.0\d, hub_y 0\.1\d\)", text), text
    frame = pd.read_csv(tmp_path / "damper_inoperative_hammond_floquet.csv")
    assert "hub_y_fraction" in frame and frame["rpm"].nunique() == rpm.size
    summary = _sections(page)["Summary: stability of every configuration studied"]
    assert "hammond1974, one damper inoperative (Floquet)" in summary
