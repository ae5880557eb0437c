"""Spanwise integration of energy densities written with one blade mode.

A blade deflects in one mode, ``v = phi(xi) z``, with foreshortening
``u = -1/2 z^2 S(xi)``, ``S(xi) = int_0^xi phi'(s)^2 ds``. Energy densities are
then polynomials in ``xi``, ``phi``, ``S`` and ``phi''``, and their integrals over
the span are *modal integrals*: numbers of the mode shape that the runtime
evaluates by quadrature of the integrands recorded here.

Every blade has a mode of its own (dissimilar blades): the registry holds one
symbol ``J[...]`` per integrand, and blade ``k``'s integral of it is the
symbol ``J_k[...]`` (:func:`blade_symbol`), the same integrand evaluated on
blade ``k``'s mode.

Integrals of ``xi^c S`` are integrated by parts into local integrands,
``int_0^1 xi^c S dxi = int_0^1 (1 - xi^(c+1))/(c+1) phi'^2 dxi``; the
centrifugal stiffening ``1/2 int (1 - xi^2) phi'^2`` is the case ``c = 1``.
"""

import sympy as sp

from .blade import xi

phi = sp.Function("phi")(xi)
S = sp.Function("S")(xi)


def blade_symbol(symbol, k):
    """Blade ``k``'s own modal integral ``J_k[...]`` of the registry's symbol ``J[...]``."""
    return sp.Symbol(symbol.name.replace("J[", f"J_{k}[", 1), real=True)


def mode_deflection(z):
    """``(v, u)`` of a blade deflected by ``z`` in the mode ``phi``."""
    return phi * z, -sp.Rational(1, 2) * z**2 * S


def _span_factor(term):
    """Split a product into its factor that varies along the span and the rest."""
    span, rest = sp.Integer(1), sp.Integer(1)
    for factor in sp.Mul.make_args(term):
        if factor.has(xi):
            span *= factor
        else:
            rest *= factor
    return span, rest


def describe(integrand):
    """A short text of an integrand: ``dphi`` for ``phi'``, ``ddphi`` for ``phi''``."""
    text = sp.sstr(sp.factor(integrand))
    for long, short in (("Derivative(phi(xi), (xi, 2))", "ddphi"), ("Derivative(phi(xi), xi)", "dphi"), ("(xi)", "")):
        text = text.replace(long, short)
    return text.replace(" ", "")


class ModalIntegrals:
    """A registry of modal integrals: symbols and the integrands they stand for.

    ``integrate(density)`` returns ``int_0^1 density dxi`` with each distinct
    spanwise factor replaced by a symbol; ``integrands`` maps each symbol to its
    integrand in ``xi``, ``phi``, ``phi'``, ``phi''`` and ``S``.
    """

    def __init__(self):
        self.integrands = {}

    def symbol(self, integrand):
        """The symbol of ``int_0^1 integrand dxi``, created on first use."""
        for symbol, known in self.integrands.items():
            if sp.simplify(known - integrand) == 0:
                return symbol
        symbol = sp.Symbol(f"J[{describe(integrand)}]", real=True)
        self.integrands[symbol] = integrand
        return symbol

    def for_blade(self, k):
        """``{J[...]: J_k[...]}`` of every integral registered so far: the rule that makes an integral blade ``k``'s."""
        return {symbol: blade_symbol(symbol, k) for symbol in self.integrands}

    def integrate(self, density):
        """``int_0^1 density dxi`` in modal integrals."""
        total = sp.Integer(0)
        for term in sp.Add.make_args(sp.expand(density)):
            span, rest = _span_factor(term)
            if not span.has(phi, S, sp.Derivative):
                total += rest * sp.integrate(span, (xi, 0, 1))
                continue
            c = sp.Integer(0)
            for factor in sp.Mul.make_args(span):
                if factor.as_base_exp()[0] == xi:
                    c += factor.as_base_exp()[1]
            if span == S * xi**c:
                span = (1 - xi ** (c + 1)) / (c + 1) * phi.diff(xi) ** 2
            total += rest * self.symbol(sp.expand(span))
        return sp.expand(total)
