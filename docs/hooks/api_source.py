"""MkDocs hook: let mkdocstrings read the checkout's source as the package ``groundres``.

The layers sit at the top of the repository (``runtime/``, ``derive/``,
``generated/``) and install as ``groundres.runtime`` and so on, a mapping that
griffe's static finder cannot follow (and an editable install's path hook
hides). This hook lays out a temporary ``groundres/`` of links to the three
folders and puts it first on the Python handler's search paths, so the API
reference documents the source being built, whether groundres is installed
editable, from a wheel, or not at all.
"""

import shutil
import tempfile
from pathlib import Path

from mkdocs.plugins import event_priority

ROOT = Path(__file__).resolve().parents[2]
LAYERS = ("runtime", "derive", "generated")
_made = []


@event_priority(100)  # before mkdocstrings reads its handlers' options
def on_config(config):
    tree = Path(tempfile.mkdtemp(prefix="groundres-api-"))
    _made.append(tree)
    for layer in LAYERS:
        (tree / "groundres").mkdir(exist_ok=True)
        (tree / "groundres" / layer).symlink_to(ROOT / layer, target_is_directory=True)
    python = config.plugins["mkdocstrings"].config.handlers.setdefault("python", {})
    python["paths"] = [str(tree)]
    return config


def on_shutdown():
    while _made:
        shutil.rmtree(_made.pop(), ignore_errors=True)
