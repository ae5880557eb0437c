"""docs/api.md's examples run, and print what the page says they print (doctest of its ``pycon`` blocks)."""

import doctest
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parent.parent / "docs" / "api.md"


def test_api_page_examples(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the examples write their figure into the working folder
    blocks = re.findall(r"```pycon\n(.*?)```", PAGE.read_text(), flags=re.S)
    assert blocks
    test = doctest.DocTestParser().get_doctest("\n".join(blocks), {}, PAGE.name, str(PAGE), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    failures = []
    runner.run(test, out=failures.append)
    assert runner.failures == 0, "".join(failures)
    assert (tmp_path / "two_models.png").stat().st_size > 10_000
