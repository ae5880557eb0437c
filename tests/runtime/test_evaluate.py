"""Mapped evaluation: one map per function object (not per name), threads that do not oversubscribe."""

import re

import casadi as ca
import numpy as np
import pytest

from groundres.runtime import contract, evaluate, generated
from groundres.runtime.errors import ValidationError


def _named_f(offset):
    x = ca.SX.sym("x")
    return ca.Function("f", [x], [x + offset])


def test_functions_of_one_name_get_their_own_maps():
    """The "c" and "casadi" backends give functions of the same name: a map keyed by name evaluates the first for both."""
    one, two = _named_f(1.0), _named_f(2.0)
    x = np.arange(5.0)
    assert np.array_equal(evaluate.evaluate_mapped(one, x)[0][:, 0], x + 1)
    assert np.array_equal(evaluate.evaluate_mapped(two, x)[0][:, 0], x + 2)


def test_each_backend_gets_its_own_map():
    if generated.compiled_library() is None:
        pytest.skip("no C compiler: the c backend falls back to the serialized functions")
    c, serialized = (generated.load(contract.BLADE_RITZ, which) for which in ("c", "casadi"))
    assert c.name() == serialized.name() and c.class_name() != serialized.class_name()
    assert evaluate._chunk_map(c, 8) is not evaluate._chunk_map(serialized, 8)
    args = (np.array([0.05, 0.03]), np.array([2.0, 3.0]), 0.1, 0.25)
    for a, b in zip(evaluate.evaluate_mapped(c, *args), evaluate.evaluate_mapped(serialized, *args)):
        assert np.allclose(a, b, rtol=1e-13, atol=0)


def _map_threads(f, size):
    """Threads of the map behind ``_chunk_map``, from CasADi's names: ``threadmap<n>_...`` (a serial ``map<size>_...``: 1)."""
    mapped = evaluate._chunk_map(f, size)
    names = [mapped.name()]
    if mapped.class_name() == "MXFunction":  # a wrapper around the thread map
        names += [str(mapped.instruction_MX(i)) for i in range(mapped.n_instructions())]
    found = re.search(r"threadmap(\d+)_", " ".join(names))
    return int(found.group(1)) if found else 1


def test_set_threads_bounds_the_threads_of_every_new_map(monkeypatch):
    f = _named_f(3.0)
    try:
        evaluate.set_threads(1)
        assert evaluate.threads() == 1 and _map_threads(f, 8) == 1
        evaluate.set_threads(2)
        assert _map_threads(f, 8) == 2 and _map_threads(f, 1) == 1  # never more threads than points
        evaluate.set_threads(None)
        monkeypatch.setenv("GROUNDRES_THREADS", "1")
        assert evaluate.threads() == 1
    finally:
        evaluate.set_threads(None)


@pytest.mark.parametrize("n", [0, -1, 1.5, True, "2"])
def test_set_threads_refuses_what_is_not_a_positive_integer(n):
    with pytest.raises(ValidationError, match="n must be an integer >= 1"):
        evaluate.set_threads(n)


def test_bad_thread_environment_variable(monkeypatch):
    monkeypatch.setenv("GROUNDRES_THREADS", "many")
    with pytest.raises(ValidationError, match="GROUNDRES_THREADS must be an integer >= 1, got 'many'"):
        evaluate.threads()

