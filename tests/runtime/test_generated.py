"""Loading generated code: the C cache, the fallback to serialized functions, the warnings, sets of code per settings."""

import json
import os
import pickle
import subprocess
import sys

import pytest

from groundres.runtime import contract, generated
from groundres.runtime.errors import GeneratedCodeError, ValidationError
from groundres.runtime.parameters import Model

STUDY = """
import warnings, json
warnings.simplefilter("always")
from groundres.runtime.parameters import Model
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime import generated
with warnings.catch_warnings(record=True) as caught:
    frame = eigen_sweep(Model(), [300.0, 520.0])
    library = generated.compiled_library()
print(json.dumps({"sigma": frame["sigma_per_s"].tolist(), "library": str(library),
                  "warnings": [str(w.message) for w in caught]}))
"""


def _study(tmp_path, **env):
    environment = {**os.environ, "GROUNDRES_CACHE": str(tmp_path / "cache"), **env}
    result = subprocess.run([sys.executable, "-c", STUDY], capture_output=True, text=True, env=environment, check=True)
    return json.loads(result.stdout)


def test_compiled_library_is_cached_and_falls_back_without_a_compiler(tmp_path):
    compiled = _study(tmp_path)
    assert compiled["library"].endswith(".so") and os.path.exists(compiled["library"])
    fallback = _study(tmp_path / "other", CC="/bin/false")
    assert fallback["library"] == "None"
    assert any("using the serialized CasADi functions" in w for w in fallback["warnings"])
    assert fallback["sigma"] == pytest.approx(compiled["sigma"], rel=1e-12)


def test_stale_manifest_warns(monkeypatch):
    monkeypatch.setattr(generated, "_derivation_source_hash", lambda: "0" * 64)
    with pytest.warns(UserWarning, match="does not match the derivation sources"):
        generated.GeneratedCode(generated.generated_dir()).manifest


def test_unknown_backend_and_function(monkeypatch):
    monkeypatch.setenv("GROUNDRES_BACKEND", "fortran")
    with pytest.raises(GeneratedCodeError, match="GROUNDRES_BACKEND must be one of"):
        generated.backend()
    with pytest.raises(GeneratedCodeError, match="no function 'warp_drive'"):
        generated.load("warp_drive")


def test_the_shipped_set_serves_the_default_settings_and_the_module_functions():
    code = generated.for_model(Model())
    assert code is generated.shipped() is generated.for_settings({"blades": 4})
    assert code.settings == contract.DERIVATION_SETTINGS == generated.settings()
    assert generated.load(contract.BLADE_RITZ, "casadi") is code.load(contract.BLADE_RITZ, "casadi")
    assert pickle.loads(pickle.dumps(code)) is code  # a worker process opens the same folder


def test_a_missing_set_names_the_command_that_derives_it(tmp_path, monkeypatch):
    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    with pytest.raises(ValidationError, match=r"no generated code for blades = 5 .*run `groundres derive --blades 5`"):
        generated.for_model(Model(blades=5))
    with pytest.raises(ValidationError, match="blades must be an integer >= 3"):
        generated.for_settings({"blades": 2})


def test_a_derived_set_from_other_sources_is_refused(tmp_path, monkeypatch):
    """After an upgrade the cache may hold code of an older derivation: it is not used."""
    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    folder = generated.derived_dir({"blades": 3})
    folder.mkdir(parents=True)
    manifest = {**generated.manifest(), "settings": contract.derivation_settings(blades=3), "source_hash": "0" * 64}
    manifest[contract.MANIFEST_DIGEST] = contract.manifest_digest(manifest)
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(GeneratedCodeError, match=r"derived from other derivation sources.*groundres derive --blades 3"):
        generated.for_settings({"blades": 3})
