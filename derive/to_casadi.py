"""Convert SymPy expressions to CasADi ``SX`` graphs.

The conversion walks each expression tree once; the caller owns a memo dict
(SymPy node -> SX) that it passes to every call, so that subexpressions shared
between outputs are converted, and evaluated, once. A node with no rule
raises ``TypeError`` naming its type: nothing is converted silently.
"""

import casadi as ca
import sympy as sp

_FUNCTIONS = {
    sp.sin: ca.sin,
    sp.cos: ca.cos,
    sp.tan: ca.tan,
    sp.exp: ca.exp,
    sp.log: ca.log,
    sp.sinh: ca.sinh,
    sp.cosh: ca.cosh,
    sp.tanh: ca.tanh,
    sp.sign: ca.sign,
    sp.Abs: ca.fabs,
    sp.acos: ca.acos,
    sp.asin: ca.asin,
    sp.atan: ca.atan,
}

#: SymPy relations -> CasADi comparisons (``SX`` that are 1 where true, 0 where false).
_RELATIONS = {
    sp.StrictLessThan: ca.lt,
    sp.LessThan: ca.le,
    sp.StrictGreaterThan: ca.gt,
    sp.GreaterThan: ca.ge,
    sp.Eq: ca.eq,
    sp.Ne: ca.ne,
}

#: SymPy n-ary nodes -> the binary CasADi function they fold with.
_FOLDS = {
    sp.Max: ca.fmax,
    sp.Min: ca.fmin,
    sp.And: ca.logic_and,
    sp.Or: ca.logic_or,
}


def _piecewise(expr, memo):
    """``Piecewise((e1, c1), (e2, c2), ..., (en, True))`` as nested ``if_else(c1, e1, if_else(c2, e2, ... en))``.

    ``if_else`` evaluates both branches and keeps the chosen one (a branch that
    is not finite where it is not chosen, like ``sqrt(X - x_c)`` below
    ``x_c``, does not reach the result, nor its derivatives). The last
    condition must be ``True``: a ``Piecewise`` undefined somewhere has no
    CasADi counterpart.
    """
    *branches, (otherwise, last) = expr.args
    if last is not sp.true:
        raise TypeError(f"Piecewise without a final True branch (undefined somewhere) has no CasADi conversion: {expr}")
    result = to_casadi(otherwise, memo)
    for value, condition in reversed(branches):
        result = ca.if_else(to_casadi(condition, memo), to_casadi(value, memo), result)
    return result


def to_casadi(expr, memo):
    """Return the ``SX`` of the SymPy ``expr``.

    ``memo`` maps SymPy nodes to ``SX``; it must already map every free
    symbol of ``expr`` and is extended with every converted node.
    """
    if expr in memo:
        return memo[expr]
    if expr.is_Symbol:
        raise TypeError(f"symbol {expr} has no CasADi counterpart: it is not an input of the function")
    if expr.is_Number or expr is sp.pi or expr is sp.E:
        result = ca.SX(float(expr))
    elif expr.is_Add:
        result = to_casadi(expr.args[0], memo)
        for arg in expr.args[1:]:
            result = result + to_casadi(arg, memo)
    elif expr.is_Mul:
        result = to_casadi(expr.args[0], memo)
        for arg in expr.args[1:]:
            result = result * to_casadi(arg, memo)
    elif expr.is_Pow:
        base, exponent = expr.args
        if exponent == sp.Rational(1, 2):
            result = ca.sqrt(to_casadi(base, memo))
        elif exponent.is_Integer and exponent < 0:
            result = 1 / ca.constpow(to_casadi(base, memo), float(-exponent))
        elif exponent.is_Number:
            result = ca.constpow(to_casadi(base, memo), float(exponent))
        else:
            result = ca.power(to_casadi(base, memo), to_casadi(exponent, memo))
    elif type(expr) in _FUNCTIONS:
        (arg,) = expr.args
        result = _FUNCTIONS[type(expr)](to_casadi(arg, memo))
    elif type(expr) in _RELATIONS:
        lhs, rhs = expr.args
        result = _RELATIONS[type(expr)](to_casadi(lhs, memo), to_casadi(rhs, memo))
    elif type(expr) in _FOLDS:
        # the arguments in SymPy's canonical order, so that the graph is reproducible
        first, *rest = expr.args
        result = to_casadi(first, memo)
        for arg in rest:
            result = _FOLDS[type(expr)](result, to_casadi(arg, memo))
    elif isinstance(expr, sp.Piecewise):
        result = _piecewise(expr, memo)
    else:
        raise TypeError(f"no CasADi conversion for SymPy node of type {type(expr).__name__}: {expr}")
    memo[expr] = result
    return result


def function(name, inputs, outputs, cse=True):
    """A ``casadi.Function`` from SymPy.

    ``inputs`` and ``outputs`` are sequences of ``(name, sympy.Matrix)``; each
    input matrix holds distinct symbols. With ``cse`` the outputs pass through
    ``sympy.cse`` first and each common subexpression becomes one ``SX`` node.
    """
    memo = {}
    sx_inputs = []
    for input_name, matrix in inputs:
        matrix = sp.Matrix(matrix)
        sx = ca.SX.sym(input_name, *matrix.shape)
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                memo[matrix[i, j]] = sx[i, j]
        sx_inputs.append(sx)
    matrices = [sp.Matrix(m) for _, m in outputs]
    flat = [e for m in matrices for e in m]
    if cse:
        replacements, flat = sp.cse(flat, symbols=sp.numbered_symbols("_cse"), optimizations="basic")
        for symbol, sub in replacements:
            memo[symbol] = to_casadi(sub, memo)
    sx_outputs = []
    position = 0
    for m in matrices:
        entries = [to_casadi(e, memo) for e in flat[position : position + len(m)]]
        position += len(m)
        # SymPy matrices are row-major, CasADi column-major.
        sx = ca.reshape(ca.vertcat(*entries), m.cols, m.rows).T if entries else ca.SX(m.rows, m.cols)
        sx_outputs.append(sx)
    return ca.Function(
        name, sx_inputs, sx_outputs, [n for n, _ in inputs], [n for n, _ in outputs]
    )
