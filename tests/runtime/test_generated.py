"""Loading generated/: the C cache, the fallback to serialized functions, the warnings."""

import os
import subprocess
import sys

import pytest

from groundres.runtime import generated
from groundres.runtime.errors import GeneratedCodeError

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
    import json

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
    generated.manifest.cache_clear()
    monkeypatch.setattr(generated, "_derivation_source_hash", lambda: "0" * 64)
    with pytest.warns(UserWarning, match="does not match the derivation sources"):
        generated.manifest()
    generated.manifest.cache_clear()


def test_unknown_backend_and_function(monkeypatch):
    monkeypatch.setenv("GROUNDRES_BACKEND", "fortran")
    with pytest.raises(GeneratedCodeError, match="GROUNDRES_BACKEND must be one of"):
        generated.backend()
    with pytest.raises(GeneratedCodeError, match="no function 'warp_drive'"):
        generated.load("warp_drive")
