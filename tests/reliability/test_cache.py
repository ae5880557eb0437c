"""A damaged or unusable cache, and a damaged installation, never crash a run and never change its numbers.

Each case runs a small study in a fresh process on a cache folder of its own
(``GROUNDRES_CACHE``/``XDG_CACHE_HOME``): the compiled elastomer force of a
set of generated code (a reduced derivation made once here, the elastomer
family only, whose C compiles in a fraction of a second) and a compiled
integrator of ``x'' + 4 x = 0``. The force is compared with the law of spec
section 1 evaluated by NumPy, the integration with ``cos 2t``.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from groundres.runtime import cache, generated
from groundres.runtime.cli import main

ELASTOMER = [2.6739e6, 1.3152e12, 3.5195e17, 3.17625e22, 4.7973e2, 4.5691e5]
X, XDOT, OMEGA = 1e-3, 0.1, 30.0

STUDY = r"""
import json, sys, warnings
warnings.simplefilter("always")
if "--no-home" in sys.argv:  # a user without a home: no HOME, and no entry in the password database
    import pwd
    def no_entry(uid):
        raise KeyError(uid)
    pwd.getpwuid = no_entry
import casadi as ca
from groundres.runtime import generated, integrators
code = generated.GeneratedCode(sys.argv[1])
def ode():
    t, x, p, none = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("p"), ca.SX(0, 1)
    return ca.Function("ode", [t, x, none, p, none], [ca.vertcat(x[1], -p * x[0]), none, none, none], ca.dyn_in(), ca.dyn_out())
with warnings.catch_warnings(record=True) as caught:
    force = code.load("elastomer_force", "c")
    f = float(force(%(x)r, %(xdot)r, %(omega)r, %(params)r))
    integrator, _ = integrators.get("oscillator", "oscillator", "cvodes", ode, [0.5, 1.0], {"reltol": 1e-10, "abstol": 1e-12}, True, code=code)
    x = float(integrator(x0=[1.0, 0.0], p=4.0)["xf"][0, -1])
print(json.dumps({"force": f, "force_class": force.class_name(), "x": x,
                  "integrator_class": integrator.get_function("daeF").class_name(),
                  "library": str(code.library()), "warnings": [str(w.message) for w in caught]}))
""" % {"x": X, "xdot": XDOT, "omega": OMEGA, "params": ELASTOMER}


def law():
    """Spec section 1: ``f = K1 x - K3 x^3 + K5 x^5 - K7 x^7 + F sgn(xdot) + (h1/omega) xdot``."""
    K1, K3, K5, K7, F, h1 = ELASTOMER
    return K1 * X - K3 * X**3 + K5 * X**5 - K7 * X**7 + F * np.sign(XDOT) + h1 / OMEGA * XDOT


@pytest.fixture(scope="module")
def code_folder(tmp_path_factory):
    """A set of generated code with the elastomer's functions (a reduced derivation)."""
    from groundres.derive import emit

    folder = tmp_path_factory.mktemp("set")
    emit.emit(folder, {"blades": 4}, families=("elastomer",))
    return folder


def study(folder, *extra, env=None, drop=()):
    """Run STUDY in a new process; returns its JSON, after checking it ran and got the right numbers.

    The process sees no cache variable but those of ``env``, and none of the variables ``drop``.
    """
    environment = {k: v for k, v in os.environ.items() if k not in ("GROUNDRES_CACHE", "XDG_CACHE_HOME", *drop)}
    environment.update(env or {})
    done = subprocess.run([sys.executable, "-c", STUDY, str(folder), *extra], capture_output=True, text=True, env=environment)
    assert done.returncode == 0, done.stderr[-3000:]
    out = json.loads(done.stdout)
    assert out["force"] == pytest.approx(law(), rel=1e-13)
    assert abs(out["x"] - np.cos(2.0)) < 1e-8
    return out


def cache_warnings(out):
    return [w for w in out["warnings"] if "cache" in w or "damaged" in w or "compil" in w]


def compiled_files(root):
    """``{kind: path}`` of the compiled library and the integrator's library in a cache."""
    (record,) = root.glob("*/groundres_generated" + cache.RECORD_SUFFIX)
    (integrator,) = root.glob("*/integrators/*" + cache.RECORD_SUFFIX)
    folder = integrator.parent / json.loads(integrator.read_text())["folder"]
    (so,) = folder.glob("*.so")
    return {"library": record.parent / json.loads(record.read_text())["folder"] / generated.LIBRARY, "integrator": so}


def test_a_fresh_cache_compiles_once_and_later_processes_load_it(tmp_path, code_folder):
    env = {"GROUNDRES_CACHE": str(tmp_path / "cache")}
    first = study(code_folder, env=env)
    assert (first["force_class"], first["integrator_class"]) == ("External", "External")
    assert cache_warnings(first) == []
    second = study(code_folder, env={**env, "CC": "/bin/false"})  # nothing left to compile
    assert (second["force_class"], second["integrator_class"], second["warnings"]) == ("External", "External", [])


@pytest.mark.parametrize("damage", ["truncated", "garbage of the same size"])
@pytest.mark.parametrize("kind", ["library", "integrator"])
def test_a_damaged_compiled_file_is_never_loaded_but_rebuilt(tmp_path, code_folder, kind, damage):
    """`truncate -s 1000` of a compiled library gave `Bus error` on every later run; garbage gave a traceback."""
    env = {"GROUNDRES_CACHE": str(tmp_path / "cache")}
    study(code_folder, env=env)
    path = compiled_files(tmp_path / "cache")[kind]
    size = path.stat().st_size
    if damage == "truncated":
        os.truncate(path, 1000)
    else:
        path.write_bytes(np.random.default_rng(1).bytes(size))
    again = study(code_folder, env=env)
    (warning,) = cache_warnings(again)
    assert "is damaged" in warning and "compiling it again" in warning
    assert (again["force_class"], again["integrator_class"]) == ("External", "External")
    rebuilt = compiled_files(tmp_path / "cache")[kind]
    assert rebuilt != path and rebuilt.stat().st_size == size and not path.exists()
    if kind == "library" and damage == "truncated":
        assert cache_warnings(study(code_folder, env=env)) == []  # and the rebuilt one is used from then on


@pytest.mark.parametrize(
    "case",
    ["XDG_CACHE_HOME=/dev/null/x", "a folder that cannot be made", "a read-only cache", "written by another user", "HOME unset"],
)
def test_an_unusable_cache_gives_one_warning_and_the_same_numbers(tmp_path, code_folder, case, request):
    extra, env, drop = [], {}, ()
    if case == "XDG_CACHE_HOME=/dev/null/x":
        env = {"XDG_CACHE_HOME": "/dev/null/x"}
    elif case == "a folder that cannot be made":
        env = {"GROUNDRES_CACHE": "/proc/groundres-cache"}
    elif case == "a read-only cache":
        (tmp_path / "cache").mkdir(mode=0o555)
        if os.geteuid() == 0:  # root writes into a folder of mode 555, not into an immutable one
            if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(tmp_path / "cache")]).returncode != 0:
                pytest.skip("root writes into read-only folders, and this file system has no immutable attribute")
            request.addfinalizer(lambda: subprocess.run(["chattr", "-i", str(tmp_path / "cache")]))
        env = {"GROUNDRES_CACHE": str(tmp_path / "cache")}
    elif case == "written by another user":
        if os.geteuid() != 0:
            pytest.skip("only root can make a folder belong to another user")
        (tmp_path / "cache").mkdir()
        os.chown(tmp_path / "cache", 54321, 54321)
        env = {"GROUNDRES_CACHE": str(tmp_path / "cache")}
    else:
        extra, drop = ["--no-home"], ("HOME",)
    out = study(code_folder, *extra, env=env, drop=drop)
    (warning,) = out["warnings"]
    assert "cannot be used" in warning and "serialized CasADi functions" in warning
    assert (out["force_class"], out["integrator_class"], out["library"]) == ("SXFunction", "SXFunction", "None")


def test_a_process_killed_while_compiling_leaves_a_folder_that_a_later_build_removes(tmp_path, code_folder):
    root = tmp_path / "cache"
    slow = tmp_path / "slow-cc"
    slow.write_text("#!/bin/sh\nsleep 60\n")
    slow.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k not in ("XDG_CACHE_HOME",)}
    process = subprocess.Popen([sys.executable, "-c", STUDY, str(code_folder)], env={**env, "GROUNDRES_CACHE": str(root), "CC": str(slow)},
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        for _ in range(300):
            builds = list(root.glob("*/build-*"))
            if builds:
                break
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    (orphan,) = builds
    assert orphan.exists()
    study(code_folder, env={"GROUNDRES_CACHE": str(root)})
    assert orphan.exists()  # too young to be told from a build in progress elsewhere
    cache.remove(next(root.glob("*/groundres_generated" + cache.RECORD_SUFFIX)))
    os.utime(orphan, (time.time() - 2 * cache.ORPHAN_AGE_S,) * 2)
    study(code_folder, env={"GROUNDRES_CACHE": str(root)})
    assert not orphan.exists()


def test_a_build_in_progress_is_not_an_orphan(tmp_path):
    with cache.Build(tmp_path) as build:
        os.utime(build.path, (time.time() - 2 * cache.ORPHAN_AGE_S,) * 2)
        assert cache.remove_orphans(tmp_path) == []  # locked by this process
    published = cache.Build(tmp_path)
    with published:
        (published.path / "lib.so").write_bytes(b"x")
        published.publish(tmp_path / ("lib" + cache.RECORD_SUFFIX))
    os.utime(published.path, (time.time() - 2 * cache.ORPHAN_AGE_S,) * 2)
    assert cache.remove_orphans(tmp_path) == []  # named by its record
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([published.path.name, "lib" + cache.RECORD_SUFFIX])


def _entry(folder, name, size):
    build = cache.Build(folder)
    with build:
        (build.path / "lib.so").write_bytes(b"\0" * size)
        build.publish(folder / (name + cache.RECORD_SUFFIX))
    return folder / (name + cache.RECORD_SUFFIX)


def test_the_cache_is_bounded_least_recently_used_first(tmp_path, monkeypatch):
    monkeypatch.setenv("GROUNDRES_CACHE_MAX_MB", "1")
    folder = tmp_path / ("0" * 16) / "integrators"
    folder.mkdir(parents=True)
    records = [_entry(folder, name, 400 * 1024) for name in "abc"]
    for age, record in zip((30, 20, 10), records):
        os.utime(record, (time.time() - age,) * 2)
    cache.verified(records[0])  # a is used: now the most recent
    assert cache.enforce_bound(tmp_path) == 400 * 1024
    assert [r.exists() for r in records] == [True, False, True]
    assert len(list(folder.glob(cache.BUILD_PREFIX + "*"))) == 2


def test_each_compilation_keeps_the_cache_within_its_bound(tmp_path, code_folder):
    env = {"GROUNDRES_CACHE": str(tmp_path / "cache"), "GROUNDRES_CACHE_MAX_MB": "0"}
    study(code_folder, env=env)
    # bound 0: each publication removes every other entry; the last one (the integrator) stays
    assert len(list((tmp_path / "cache").glob("*/*" + cache.RECORD_SUFFIX))) == 0
    assert len(list((tmp_path / "cache").glob("*/integrators/*" + cache.RECORD_SUFFIX))) == 1


def test_groundres_cache_says_where_and_how_big_and_clears(tmp_path, code_folder, monkeypatch, capsys):
    root = tmp_path / "cache"
    study(code_folder, env={"GROUNDRES_CACHE": str(root)})
    (root / "mine.txt").write_text("not groundres'")
    monkeypatch.setenv("GROUNDRES_CACHE", str(root))
    assert main(["cache"]) == 0
    out = capsys.readouterr().out
    assert f"cache: {root}" in out and "compiled libraries: 1" in out and "compiled integrators: 1" in out
    assert main(["cache", "--clear"]) == 0
    assert capsys.readouterr().out.startswith("removed ")
    assert [p.name for p in root.iterdir()] == ["mine.txt"]
    monkeypatch.setenv("GROUNDRES_CACHE", "/dev/null/x")
    assert main(["cache"]) == 0
    assert "cannot be used (Not a directory)" in capsys.readouterr().out


# The installation: generated code that is damaged is refused with one line naming the file.


@pytest.fixture
def broken_shipped_set(tmp_path, monkeypatch):
    """A copy of generated/ standing in for the installed one; the test damages it."""
    folder = tmp_path / "generated"
    shutil.copytree(generated.generated_dir(), folder)
    monkeypatch.setattr(generated, "generated_dir", lambda: folder)
    monkeypatch.setattr(generated, "_SETS", {})
    return folder


def test_a_manifest_that_is_not_json_is_one_line_naming_it(broken_shipped_set, tmp_path, capsys):
    (broken_shipped_set / "manifest.json").write_text('{"functions": ')
    assert main(["eigen", "--rpm", "300", "--out", str(tmp_path / "e.csv")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(f"groundres eigen: error: {broken_shipped_set / 'manifest.json'} is not valid JSON")


def test_a_damaged_generated_function_is_refused_naming_it(broken_shipped_set):
    path = broken_shipped_set / "blade_ritz.casadi"
    os.truncate(path, 1000)
    with pytest.raises(generated.GeneratedCodeError, match=f"{path} differs from what groundres derive wrote"):
        generated.load("blade_ritz", "casadi")
