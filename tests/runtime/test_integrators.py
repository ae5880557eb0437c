"""Integrators compiled once per machine: equal to the interpreted ones, reused by later processes, optional, per set of code.

The test problem is the oscillator ``x'' + 4 x = 0`` from rest at ``x = 1``
(``x = cos 2t``), small enough that every route compiles in a second.
"""

import os
import subprocess
import sys

import hashlib
import json
import shutil

import casadi as ca
import numpy as np
import pytest

from groundres.runtime import contract, generated, integrators

GRID = np.linspace(0.1, 2.0, 20)


def oscillator():
    t, x, p, none = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("p"), ca.SX(0, 1)
    return ca.Function("ode", [t, x, none, p, none], [ca.vertcat(x[1], -p * x[0]), none, none, none], ca.dyn_in(), ca.dyn_out())


def solve(compiled):
    """``(integrator, x(GRID))`` of the oscillator from ``integrators.get``."""
    integrator, _ = integrators.get("oscillator", "oscillator", "cvodes", oscillator, GRID, {"reltol": 1e-10, "abstol": 1e-12}, compiled)
    return integrator, np.asarray(integrator(x0=[1.0, 0.0], p=4.0)["xf"])[0]


#: A second process: this file's ``solve(True)``.
SECOND_PROCESS = f"""
import importlib.util
spec = importlib.util.spec_from_file_location("problem", {__file__!r})
problem = importlib.util.module_from_spec(spec)
spec.loader.exec_module(problem)
integrator, x = problem.solve(True)
print(integrator.get_function("daeF").class_name(), abs(x[-1] - problem.np.cos(4.0)) < 1e-8)
"""


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache folder; yields the folder of the compiled integrators."""
    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    integrators.clear()
    yield generated.cache_dir() / "integrators"
    integrators.clear()


def test_compiled_equals_interpreted_and_the_exact_solution(cache):
    compiled, x = solve(True)
    assert compiled.get_function("daeF").class_name() == "External"  # the generated C, loaded
    assert np.abs(x - np.cos(2 * GRID)).max() < 1e-8
    integrators.clear()
    interpreted, y = solve(False)
    assert interpreted.get_function("daeF").class_name() == "SXFunction"
    assert np.abs(x - y).max() < 1e-12
    assert len(list(cache.glob("*.record.json"))) == 1


def test_a_later_process_loads_the_compiled_integrator_without_compiling(cache):
    solve(True)
    # a compiler that always fails: the second process must not need it
    done = subprocess.run([sys.executable, "-W", "error", "-c", SECOND_PROCESS], capture_output=True, text=True,
                          env={**os.environ, "CC": "/bin/false"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["External", "True"]
    assert len([path for path in cache.iterdir() if path.is_dir()]) == 1  # one compilation, kept


def test_without_a_working_compiler_the_integrator_is_interpreted_with_a_warning(cache, monkeypatch):
    monkeypatch.setenv("CC", "/bin/false")
    with pytest.warns(UserWarning, match="compiling the integrator oscillator failed"):
        integrator, x = solve(True)
    assert integrator.get_function("daeF").class_name() == "SXFunction"
    assert np.abs(x - np.cos(2 * GRID)).max() < 1e-8
    assert not list(cache.iterdir())  # nothing half-built is left


def test_each_set_of_generated_code_has_its_own_integrators(cache, tmp_path):
    """The same caller's key for two sets: two integrators, each compiled into its set's cache folder."""
    other = tmp_path / "copy"
    shutil.copytree(generated.generated_dir(), other)
    copy = generated.GeneratedCode(other)
    with open(other / "groundres_generated.c", "a") as fh:  # other files, so another set
        fh.write("\n")
    manifest = json.loads((other / "manifest.json").read_text())
    manifest["files"]["groundres_generated.c"] = hashlib.sha256((other / "groundres_generated.c").read_bytes()).hexdigest()
    manifest[contract.MANIFEST_DIGEST] = contract.manifest_digest(manifest)
    (other / "manifest.json").write_text(json.dumps(manifest))
    first, _ = integrators.get("oscillator", "oscillator", "cvodes", oscillator, GRID, {"reltol": 1e-10}, True)
    second, _ = integrators.get("oscillator", "oscillator", "cvodes", oscillator, GRID, {"reltol": 1e-10}, True, code=copy)
    assert first is not second and copy.key != generated.shipped().key
    assert len(list((copy.cache_dir() / "integrators").glob("*.record.json"))) == 1
    assert len(list(cache.glob("*.record.json"))) == 1


def test_an_entry_unpacks_as_integrator_and_lock_and_keeps_one_buffer(cache):
    entry = integrators.get("oscillator", "oscillator", "cvodes", oscillator, GRID, {"reltol": 1e-10, "abstol": 1e-12}, False)
    integrator, lock = entry
    assert entry.buffer() is entry.buffer()
    buffer, evaluate = entry.buffer()
    x0, p, out = np.array([1.0, 0.0]), np.array([4.0]), np.empty((GRID.size, 2))
    for i, value in ((0, x0), (2, p)):
        buffer.set_arg(i, memoryview(value))
    buffer.set_res(0, memoryview(out))
    with lock:
        evaluate()
    np.testing.assert_array_equal(out[:, 0], np.asarray(integrator(x0=x0, p=p)["xf"])[0])
