"""Emitting generated code: staleness, where it is written, what `groundres derive` refuses, reproducibility."""

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca
import pytest

from groundres.derive import emit, nonlinear
from groundres.runtime import contract, generated
from groundres.runtime.cli import main

#: NumPy and OpenBLAS kernels other than the ones this machine picks (baseline
#: SIMD, a 2008 CPU's BLAS): where a derivation leans on them, its last bits move.
OTHER_CPU = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR", "OPENBLAS_CORETYPE": "Nehalem"}


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    """Every test here has a cache folder of its own (never the user's)."""
    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path / "cache"))


@pytest.fixture
def copy_of_generated(tmp_path):
    folder = tmp_path / "generated"
    shutil.copytree(emit.GENERATED_DIR, folder)
    return folder


def _edit_manifest(folder, change, reseal):
    path = folder / "manifest.json"
    manifest = json.loads(path.read_text())
    change(manifest)
    if reseal:
        manifest[contract.MANIFEST_DIGEST] = contract.manifest_digest(manifest)
    path.write_text(json.dumps(manifest))


@pytest.fixture
def tiny_derivation(monkeypatch):
    """Replace the derivation by one small function, so that emitting takes milliseconds."""
    x = ca.SX.sym("x")
    monkeypatch.setattr(emit, "functions", lambda settings, families=None: [(ca.Function("twice", [x], [2 * x], ["x"], ["y"]), "2 x")])
    monkeypatch.setattr(nonlinear, "modal_integral_symbols", lambda N, support="pitch_roll": [])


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
    _edit_manifest(copy_of_generated, lambda m: m.update(source_hash="0" * 64), reseal=True)
    assert any("derive/ changed" in p for p in emit.check(copy_of_generated))
    (copy_of_generated / "manifest.json").unlink()
    assert any("does not exist" in p for p in emit.check(copy_of_generated))


def test_hand_edited_manifest_fails_the_check_and_is_refused_by_the_runtime(copy_of_generated):
    """blades 4 -> 5 in the manifest: the code is still the 4-bladed one, so neither derive nor the runtime may believe it."""
    _edit_manifest(copy_of_generated, lambda m: m["settings"].update(blades=5), reseal=False)
    assert emit.check(copy_of_generated) == [f"{copy_of_generated / 'manifest.json'} was changed after derive wrote it (its digest does not match)"]
    assert main(["derive", "--check", "--out", str(copy_of_generated)]) == 1
    with pytest.raises(generated.GeneratedCodeError, match="was changed after groundres derive wrote it"):
        generated.GeneratedCode(copy_of_generated).settings


def test_manifest_that_is_not_json_is_one_error_naming_it(copy_of_generated):
    (copy_of_generated / "manifest.json").write_bytes(b"{ not json \xff")
    assert emit.check(copy_of_generated)[0].startswith(f"{copy_of_generated / 'manifest.json'} is not valid JSON")
    with pytest.raises(generated.GeneratedCodeError, match=r"manifest.json is not valid JSON"):
        generated.GeneratedCode(copy_of_generated).manifest


def test_derive_check_checks_every_shipped_set(capsys):
    """Without settings both shipped sets are checked; --config hammond1974 checks the articulated one alone."""
    articulated = emit.GENERATED_DIR / "articulated_hub_xy"
    assert main(["derive", "--check"]) == 0
    out = capsys.readouterr().out
    assert f"{emit.GENERATED_DIR} is up to date" in out and f"{articulated} is up to date" in out
    assert main(["derive", "--check", "--config", "hammond1974"]) == 0
    assert capsys.readouterr().out.strip() == f"{articulated} is up to date"
    # the shipped set's folder is written only in a development checkout; an installed package is never written over
    settings = contract.derivation_settings(rotor="articulated", support="hub_xy")
    expected = articulated if emit.development_checkout() else generated.derived_dir(settings)
    assert emit.destination(settings) == expected


def test_derive_check_exit_codes(monkeypatch, capsys):
    assert main(["derive", "--check"]) == 0
    monkeypatch.setattr(emit, "check", lambda folder, settings=None: ["derive/ changed since generated/ was written"])
    assert main(["derive", "--check"]) == 1
    assert "stale: derive/ changed" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["derive", "--blades", "2"], "groundres derive: error: --blades must be an integer >= 3, got 2"),
        (["derive", "--check", "--blades", "2"], "groundres derive: error: --blades must be an integer >= 3, got 2"),
        (["derive", "--blades", "3", "--config", "x.toml"], "groundres derive: error: argument --config: not allowed with argument --blades"),
    ],
)
def test_derive_refuses_bad_settings_in_one_line(argv, message, capsys, monkeypatch):
    monkeypatch.setattr(emit, "functions", lambda *a, **k: pytest.fail("the derivation must not start"))
    assert main(argv) == 2
    assert capsys.readouterr().err == message + "\n"


@pytest.mark.parametrize("text, message", [
    ("blades = 5\nrotor_count = 2\n", "unknown key(s) rotor_count"),
    ("blades = 2\n", "blades must satisfy 3 <= blades <= 100, got 2"),
    ("blades = 3.5\n", "blades must be of type int"),
])
def test_derive_config_refuses_unknown_and_invalid_fields(text, message, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(emit, "functions", lambda *a, **k: pytest.fail("the derivation must not start"))
    (tmp_path / "m.toml").write_text(text)
    assert main(["derive", "--config", str(tmp_path / "m.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("groundres derive: error: ") and message in err and err.count("\n") == 1


def test_check_with_blades_checks_the_code_for_those_blades(tmp_path, capsys):
    """`--check --blades 3` looks at the set for three blades (here: none yet), not at the shipped four-bladed one."""
    assert main(["derive", "--check", "--blades", "3"]) == 1
    err = capsys.readouterr().err
    assert "does not exist" in err and "run `groundres derive --blades 3`" in err
    (tmp_path / "three.toml").write_text("blades = 3\n")
    assert main(["derive", "--check", "--config", str(tmp_path / "three.toml")]) == 1
    assert main(["derive", "--check", "--blades", "4"]) == 0  # the shipped set


def test_an_unwritable_destination_fails_before_deriving(tmp_path, capsys, monkeypatch):
    """A read-only installation or cache, or --out under a file: one line, exit 2, before the derivation's tens of seconds."""
    monkeypatch.setattr(emit, "functions", lambda *a, **k: pytest.fail("the derivation must not start"))
    assert main(["derive", "--out", "/dev/null/generated"]) == 2
    assert capsys.readouterr().err == "groundres derive: error: cannot write the generated code into /dev/null/generated: Not a directory\n"
    monkeypatch.setattr(emit, "GENERATED_DIR", Path("/dev/null/generated"))  # a package folder that cannot be written
    monkeypatch.setattr(emit, "development_checkout", lambda: True)
    assert main(["derive"]) == 2
    assert "cannot write the generated code into /dev/null/generated" in capsys.readouterr().err
    monkeypatch.setattr(emit, "development_checkout", lambda: False)
    monkeypatch.setenv("GROUNDRES_CACHE", "/dev/null/cache")
    assert main(["derive", "--blades", "3"]) == 2
    assert "cannot write the generated code into /dev/null/cache/derived/" in capsys.readouterr().err


def test_outside_a_development_checkout_derive_writes_into_the_cache_where_the_runtime_finds_it(tmp_path, monkeypatch, tiny_derivation, capsys):
    monkeypatch.setattr(emit, "development_checkout", lambda: False)
    before = {p.name: p.read_bytes() for p in emit.GENERATED_DIR.iterdir() if p.is_file()}
    assert main(["derive"]) == 0  # the shipped settings, but an installed package is never written over
    assert main(["derive", "--blades", "3"]) == 0
    assert {p.name: p.read_bytes() for p in emit.GENERATED_DIR.iterdir() if p.is_file()} == before
    folder = generated.derived_dir({"blades": 3})
    assert str(folder) in capsys.readouterr().out
    assert generated.for_settings({"blades": 3}).folder == folder
    assert main(["derive", "--check", "--blades", "3"]) == 0
    assert not [p for p in folder.iterdir() if p.name.startswith(emit.STAGING_PREFIX)]  # no staging folder left


def test_temporary_files_are_written_beside_their_destination(tmp_path, monkeypatch, tiny_derivation):
    """With the temporary folder on another file system, os.replace cannot cross devices (EXDEV)."""
    other = Path("/dev/shm")
    if not other.is_dir() or other.stat().st_dev == tmp_path.stat().st_dev:
        pytest.skip("no second file system (/dev/shm) to put the temporary folder on")
    with tempfile.TemporaryDirectory(dir=other) as elsewhere:
        monkeypatch.setattr(tempfile, "tempdir", elsewhere)
        manifest = emit.emit(tmp_path / "out", {"blades": 4})
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted([*manifest["files"], "manifest.json"])


def test_another_set_removes_only_the_files_of_the_previous_set(tmp_path, tiny_derivation):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.c").write_text("/* mine */")
    (out / "old.casadi").write_text("x")
    (out / "manifest.json").write_text(json.dumps({"files": {"old.casadi": "0"}}))
    emit.emit(out, {"blades": 4})
    assert (out / "notes.c").exists() and not (out / "old.casadi").exists()


# Reproducibility: the same sources and tool versions give the same bytes.

HASH_OF_RITZ = """
import hashlib, sympy
from groundres.derive import blade
ritz = blade.ritz_matrices(6)
print(hashlib.sha256("".join(sympy.srepr(ritz[k]) for k in ("M", "K", "Phi", "Psi")).encode()).hexdigest())
"""


def _in_two_processes(argv, tmp_path):
    """Run ``argv`` (with ``{out}`` replaced) in two processes at once: hash seeds 0 and 4242, the second on OTHER_CPU."""
    runs = []
    for seed, extra in (("0", {}), ("4242", OTHER_CPU)):
        out = tmp_path / f"seed{seed}"
        env = {**os.environ, "PYTHONHASHSEED": seed, **extra}
        runs.append((out, subprocess.Popen([a.replace("{out}", str(out)) for a in argv], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    outputs = []
    for out, process in runs:
        stdout, stderr = process.communicate()
        assert process.returncode == 0, stderr[-3000:]
        outputs.append((out, stdout))
    return outputs


def _same_files(a, b):
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    return [name for name in names if (a / name).read_bytes() != (b / name).read_bytes()]


def test_rayleigh_ritz_matrices_do_not_depend_on_the_cpu_or_the_hash_seed(tmp_path):
    """The quadrature ran through NumPy's SIMD exp/sin and a BLAS dot product: other CPUs emitted other last bits."""
    (a, first), (b, second) = _in_two_processes([sys.executable, "-c", HASH_OF_RITZ], tmp_path)
    assert first == second


REDUCED = """
import sys
from groundres.derive import emit
emit.emit(sys.argv[1], {"blades": 3, "n_max": 6}, families=("elastomer", "blade", "blade_fe"))
"""


def test_derivation_is_byte_identical_in_two_processes(tmp_path):
    """The elastomer and the blade in both bases (fewer Ritz functions): the emission, the quadrature; the slow test derives everything."""
    (a, _), (b, _) = _in_two_processes([sys.executable, "-c", REDUCED, "{out}"], tmp_path)
    assert _same_files(a, b) == []
    assert len(json.loads((a / "manifest.json").read_text())["functions"]) == 13  # 8 of the elastomer (both laws), 2 of the blade, 3 of its elements


@pytest.mark.slow
def test_full_derivation_is_byte_identical_in_two_processes_and_to_generated(tmp_path):
    """`groundres derive --out DIR` twice (about a minute on two cores), compared file by file, and with the committed generated/."""
    (a, _), (b, _) = _in_two_processes([sys.executable, "-m", "groundres.runtime.cli", "derive", "--out", "{out}"], tmp_path)
    assert _same_files(a, b) == []
    shipped = json.loads((emit.GENERATED_DIR / "manifest.json").read_text())
    ours = json.loads((a / "manifest.json").read_text())
    if shipped["versions"] != ours["versions"]:
        pytest.skip(f"generated/ was written with {shipped['versions']}, this is {ours['versions']}")
    assert [p.name for p in sorted(a.iterdir()) if p.read_bytes() != (emit.GENERATED_DIR / p.name).read_bytes()] == []


ARTICULATED = """
import sys
from groundres.derive import emit
emit.emit(sys.argv[1], {"rotor": "articulated", "support": "hub_xy"})
"""


def test_articulated_set_is_byte_identical_in_two_processes_and_to_the_shipped_one(tmp_path):
    """The articulated rotor on the translating hub's set (a few seconds), twice, and against generated/articulated_hub_xy."""
    (a, _), (b, _) = _in_two_processes([sys.executable, "-c", ARTICULATED, "{out}"], tmp_path)
    assert _same_files(a, b) == []
    shipped = emit.GENERATED_DIR / contract.shipped_folder({"rotor": "articulated", "support": "hub_xy"})
    assert shipped != emit.GENERATED_DIR
    assert _same_files(a, shipped) == []
