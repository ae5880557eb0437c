"""Run the examples of a documentation page (its ``pycon`` blocks) as a doctest.

    python docs/run_examples.py notebook.md         # run them; the figures they write replace docs/figures/'s
    python docs/run_examples.py                     # every page with examples

The examples of a page run one after the other in one namespace, in a
working folder of their own (a temporary one); a page saves its figures as
``figures/NAME.png``, the path it embeds them by, and the command line copies
those into ``docs/figures/``. The output each
example prints must be the output the page shows (doctest with ``ELLIPSIS``
and ``NORMALIZE_WHITESPACE``). ``tests/test_docs.py`` runs every page's
examples in a temporary folder. Blocks fenced as ``python`` are not run; a page
says why (a derivation of another blade count, a long map).
"""

import contextlib
import doctest
import re
import shutil
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
BLOCK = re.compile(r"```pycon\n(.*?)```", flags=re.S)
FIGURE = re.compile(r"!\[[^\]]*\]\((figures/[^)]+)\)")


def pages() -> list[Path]:
    """The pages under ``docs/`` that have examples, by name."""
    return sorted(p for p in DOCS.rglob("*.md") if BLOCK.search(p.read_text()))


def embedded_figures(page: Path) -> set[str]:
    """``figures/NAME`` of every image the page shows."""
    return set(FIGURE.findall(page.read_text()))


def run(page: Path, folder: Path) -> tuple[int, int, str]:
    """Run the page's examples with ``folder`` as working folder: (failures, examples, report)."""
    text = "\n".join(BLOCK.findall(page.read_text()))
    test = doctest.DocTestParser().get_doctest(text, {"__name__": "__main__"}, page.name, str(page), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    report = []
    (folder / "figures").mkdir(parents=True, exist_ok=True)
    with contextlib.chdir(folder):
        runner.run(test, out=report.append)
    return runner.failures, runner.tries, "".join(report)


def main(argv=None) -> int:
    names = sys.argv[1:] if argv is None else argv
    import matplotlib

    matplotlib.use("Agg")  # files only
    failed = 0
    for page in [DOCS / name for name in names] or pages():
        with tempfile.TemporaryDirectory() as folder:
            failures, tries, report = run(page, Path(folder))
            written = sorted(embedded_figures(page) & {f"figures/{p.name}" for p in (Path(folder) / "figures").iterdir()})
            for figure in written:
                shutil.copyfile(Path(folder) / figure, DOCS / figure)
        print(f"{page.relative_to(DOCS)}: {tries} examples, {failures} failed; wrote {', '.join(written) or 'no figure'}")
        sys.stdout.write(report)
        failed += failures
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
