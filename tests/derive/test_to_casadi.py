"""SymPy -> CasADi conversion of the nodes of piecewise laws: Piecewise, relations, Min/Max, acos."""

import casadi as ca
import numpy as np
import pytest
import sympy as sp

from groundres.derive.to_casadi import function

x, y = sp.symbols("x y", real=True)


def _numbers(expr, points, cse=True):
    f = function("f", [("x", [x]), ("y", [y])], [("out", [expr])], cse=cse)
    return np.array([float(f(a, b)) for a, b in points])


POINTS = [(-2.0, 0.5), (-0.5, 0.5), (0.0, 0.5), (0.5, 0.5), (0.5, 0.7), (3.0, 0.5)]


@pytest.mark.parametrize("cse", [True, False])
@pytest.mark.parametrize("expr", [
    sp.Piecewise((x**2, x > y), (-x, x < -y), (sp.sqrt(y - sp.Abs(x)) * 3, True)),
    sp.Piecewise((1, x <= y), (sp.acos(y / x), True)),  # the other branch is not finite where not chosen
    sp.Max(x, y, 0.1) - sp.Min(x, 2 * y),
    sp.Piecewise((x, sp.And(x > 0, x < y)), (y, sp.Or(x >= y, sp.Eq(x, -2))), (0, True)),
])
def test_conversion_equals_sympy(expr, cse):
    want = np.array([float(expr.subs({x: a, y: b})) for a, b in POINTS])
    np.testing.assert_allclose(_numbers(expr, POINTS, cse), want, rtol=1e-15, atol=0)


def test_derivative_of_a_piecewise_skips_the_branch_not_chosen():
    expr = sp.Piecewise((x**3, x <= y), (sp.sqrt(x - y) + y**3, True))
    xs = ca.SX.sym("x")
    f = function("f", [("x", [x]), ("y", [y])], [("out", [expr])])
    d = ca.Function("d", [xs], [ca.jacobian(f(xs, 1.0), xs)])
    assert float(d(0.5)) == pytest.approx(0.75, rel=1e-15)
    assert float(d(2.0)) == pytest.approx(0.5, rel=1e-15)


def test_piecewise_undefined_somewhere_is_refused():
    with pytest.raises(TypeError, match="final True branch"):
        function("f", [("x", [x]), ("y", [y])], [("out", [sp.Piecewise((x, x > y))])])
