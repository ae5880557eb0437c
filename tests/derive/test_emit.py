"""Staleness of generated/: what `groundres derive --check` reports."""

import json
import shutil

import pytest

from groundres.derive import emit
from groundres.runtime.cli import main


@pytest.fixture
def copy_of_generated(tmp_path):
    folder = tmp_path / "generated"
    shutil.copytree(emit.GENERATED_DIR, folder)
    return folder


def test_committed_generated_folder_is_up_to_date(copy_of_generated):
    assert emit.check(copy_of_generated) == []


def test_hand_edit_and_missing_file_are_reported(copy_of_generated):
    manifest = json.loads((copy_of_generated / "manifest.json").read_text())
    edited, removed = sorted(manifest["files"])[:2]
    with open(copy_of_generated / edited, "ab") as fh:
        fh.write(b" ")
    (copy_of_generated / removed).unlink()
    problems = emit.check(copy_of_generated)
    assert f"{edited} differs from what derive wrote" in problems
    assert f"{removed} is missing" in problems


def test_changed_derivation_sources_are_reported(copy_of_generated):
    path = copy_of_generated / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["source_hash"] = "0" * 64
    path.write_text(json.dumps(manifest))
    assert any("derive/ changed" in p for p in emit.check(copy_of_generated))
    (copy_of_generated / "manifest.json").unlink()
    assert any("does not exist" in p for p in emit.check(copy_of_generated))


def test_derive_check_exit_codes(monkeypatch, capsys):
    assert main(["derive", "--check"]) == 0
    monkeypatch.setattr(emit, "check", lambda: ["derive/ changed since generated/ was written"])
    assert main(["derive", "--check"]) == 1
    assert "stale: derive/ changed" in capsys.readouterr().err
