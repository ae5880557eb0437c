"""The documentation: built strictly (API reference, CLI reference, mathematics), and its examples run.

- ``mkdocs build --strict`` (warnings are errors: a broken link, a docstring
  griffe cannot parse, a ``:::`` that names nothing);
- every formula of the built site typeset by the KaTeX the site ships, with
  errors raised (Node.js runs it; skipped, visibly, without Node.js);
- every page's ``pycon`` examples as doctests (``docs/run_examples.py``): the
  output printed must be the output the page shows, and the figures the
  examples write are the ones the page embeds.
"""

import html
import importlib.util
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
_spec = importlib.util.spec_from_file_location("run_examples", DOCS / "run_examples.py")
run_examples = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_examples)

MKDOCS = shutil.which("mkdocs") or str(Path(sys.executable).with_name("mkdocs"))
MATH = re.compile(r'<(span|div) class="arithmatex">(.*?)</\1>', flags=re.S)
#: Render each formula with errors raised; print the ones KaTeX refuses.
KATEX_CHECK = """
const katex = require(process.argv[1]);
const formulas = JSON.parse(require("fs").readFileSync(0, "utf8"));
const bad = [];
for (const [page, tex] of formulas) {
  const display = tex.startsWith("\\\\[");
  try { katex.renderToString(tex.slice(2, -2), {displayMode: display, throwOnError: true}); }
  catch (err) { bad.push(page + ": " + err.message); }
}
console.log(JSON.stringify(bad));
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    if not Path(MKDOCS).exists():
        pytest.skip("mkdocs is not installed (pip install '.[test]')")
    folder = tmp_path_factory.mktemp("site")
    result = subprocess.run([MKDOCS, "build", "--strict", "--site-dir", str(folder)], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-3000:]
    return folder


def test_docs_build_strict_with_the_references_generated(site):
    cli = (site / "cli" / "index.html").read_text()
    for command in ("groundres eigen", "groundres locations", "groundres report", "groundres derive"):
        assert command in cli
    for page, names in {"linear": ("eigen_sweep", "mode_shapes", "location_study", "unstable_ranges"),
                        "model": ("Model", "time_domain_model", "INPUT_RANGES"),
                        "design": ("stability_plane", "optimize_design", "EigenvalueChain"),
                        "elastomer_lag": ("describing_functions", "hysteresis_loop", "frequency_amplitude"),
                        "timedomain": ("simulate", "RunOptions", "SimulationResult", "stability_map", "stability_boundary"),
                        "describing": ("describing_stability", "crossing_kinds", "DescribingStability"),
                        "floquet": ("floquet_sweep", "floquet_analysis", "periodic_system", "FloquetModes"),
                        "generated": ("GeneratedCode", "evaluate_mapped"),
                        "errors": ("ValidationError", "GroundresWarning")}.items():
        text = (site / "reference" / page / "index.html").read_text()
        for name in names:
            assert re.search(rf'id="groundres\.runtime\.[\w.]*\b{name}"', text), (page, name)
    assert ":func:" not in (site / "reference" / "timedomain" / "index.html").read_text()


def test_every_formula_typesets(site):
    node = shutil.which("node")
    if node is None:
        pytest.skip("Node.js is not installed: the formulas are not typeset here")
    formulas = [(str(path.relative_to(site)), html.unescape(tex).strip())
                for path in site.rglob("*.html") for _, tex in MATH.findall(path.read_text())]
    assert len(formulas) > 300
    result = subprocess.run([node, "-e", KATEX_CHECK, str(DOCS / "javascripts" / "katex" / "katex.min.js")],
                            input=json.dumps(formulas), capture_output=True, text=True, check=True)
    assert json.loads(result.stdout) == []


@pytest.mark.parametrize("page", run_examples.pages(), ids=lambda p: str(p.relative_to(DOCS)))
def test_page_examples_print_what_the_page_shows(page, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    failures, tries, report = run_examples.run(page, tmp_path)
    assert tries > 0
    assert failures == 0, report
    written = {f"figures/{p.name}" for p in (tmp_path / "figures").iterdir()}
    assert written <= run_examples.embedded_figures(page), "a figure the examples write is not on the page"
    for figure in written:
        assert (DOCS / figure).stat().st_size > 10_000, f"run python docs/run_examples.py {page.name}"
