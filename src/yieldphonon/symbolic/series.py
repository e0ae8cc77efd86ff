"""Truncated power series with exact coefficients.

:class:`TSeries` is c_0 + c_1 e + ... + c_{N-1} e^{N-1} + O(e^N) in one small
variable e. Coefficients live in a *domain*: SymPy expressions
(:data:`EXPR`, general, slow) or a SymPy polynomial ring over an algebraic
number field (:class:`RingDomain`, e.g. Q(sqrt 2, sqrt 3)[u_0, t_1, ...], fast
and exact). Every operation keeps the truncation order honest (a product is
known only to the order its factors determine). :class:`HSeries` is h^lam
times a TSeries in e with h = e^D, for results with fractional leading powers
such as h^{-3/2} or h^{-7/8}.

This is what replaces Mathematica's ``Series`` for the h-expansions of
:mod:`yieldphonon.symbolic.yielding`.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp


class ExprDomain:
    """Coefficients are SymPy expressions, expanded after every operation."""

    def conv(self, x):
        return sp.expand(sp.sympify(x, strict=True))

    zero = sp.Integer(0)
    one = sp.Integer(1)

    def is_zero(self, x):
        return x == 0 or sp.expand(x) == 0

    def inv_const(self, c):
        if self.is_zero(c):
            raise ZeroDivisionError("zero constant term")
        return 1 / c

    def pow_const(self, c, p):
        return c**p

    def to_expr(self, x):
        return x

    def depends_on(self, x, syms):
        return bool(x.free_symbols & set(syms))

    def scale(self, x, factor):
        return sp.expand(x * factor)


EXPR = ExprDomain()


class RingDomain:
    """Coefficients are elements of a SymPy PolyRing over an algebraic field.

    Parameters
    ----------
    gens : sequence of sympy.Symbol
        Unknowns of the ansatz (ring generators).
    radicals : sequence of sympy.Expr
        Generators of the number field (e.g. sqrt(2), sqrt(3)); every number
        that appears must lie in it, else a CoercionFailed is raised.
    """

    def __init__(self, gens, radicals):
        radicals = [x for x in radicals if not x.is_Rational]
        self.K = sp.QQ.algebraic_field(*radicals) if radicals else sp.QQ
        self.R, *self.gens = sp.ring(list(gens), self.K)
        self.sym = dict(zip(gens, self.gens))
        self.zero = self.R.zero
        self.one = self.R.one

    def conv(self, x):
        if isinstance(x, type(self.R.zero)):
            return x
        return self.R(sp.sympify(x, strict=True))

    def is_zero(self, x):
        return not x

    def _ground(self, c):
        if c.is_ground:
            return c.LC if c else self.K.zero
        raise ZeroDivisionError("constant term depends on an unknown; use the EXPR domain")

    def inv_const(self, c):
        g = self._ground(c)
        if not g:
            raise ZeroDivisionError("zero constant term")
        return self.R.ground_new(self.K.one / g)

    def pow_const(self, c, p):
        g = self.K.to_sympy(self._ground(c))
        return self.R(sp.radsimp(g**p))

    def to_expr(self, x):
        return sp.expand(x.as_expr())

    def depends_on(self, x, syms):
        return any(x.degree(self.sym[s]) > 0 for s in syms if s in self.sym)

    def scale(self, x, factor):
        return x * self.conv(factor)


class TSeries:
    """A truncated power series sum_i c_i e^i + O(e^N).

    Parameters
    ----------
    coeffs : sequence of sympy.Expr
        c_0, c_1, ...; entries at index >= N are dropped.
    N : int
        Truncation order (the series is exact below e^N).
    """

    __slots__ = ("c", "N", "dom")

    def __init__(self, coeffs, N: int, dom=EXPR):
        c = [dom.conv(x) for x in list(coeffs)[:N]]
        c += [dom.zero] * (N - len(c))
        self.c = c
        self.N = N
        self.dom = dom

    def _new(self, coeffs, N):
        return TSeries(coeffs, N, self.dom)

    # -- construction -------------------------------------------------------
    @classmethod
    def const(cls, value, N, dom=EXPR):
        """The constant ``value`` to order N."""
        return cls([value], N, dom)

    @classmethod
    def monomial(cls, power, N, coeff=1, dom=EXPR):
        """``coeff * e**power`` to order N."""
        c = [0] * N
        if power < N:
            c[power] = coeff
        return cls(c, N, dom)

    def valuation(self) -> int:
        """Index of the first coefficient that is not identically zero (N if none)."""
        for i, x in enumerate(self.c):
            if not self.dom.is_zero(x):
                return i
        return self.N

    # -- arithmetic ---------------------------------------------------------
    def _coerce(self, other):
        if isinstance(other, TSeries):
            return other
        return TSeries.const(other, self.N, self.dom)

    def __add__(self, other):
        o = self._coerce(other)
        N = min(self.N, o.N)
        return self._new([self.c[i] + o.c[i] for i in range(N)], N)

    __radd__ = __add__

    def __neg__(self):
        return self._new([-x for x in self.c], self.N)

    def __sub__(self, other):
        return self + (-self._coerce(other))

    def __rsub__(self, other):
        return self._coerce(other) - self

    def __mul__(self, other):
        if not isinstance(other, TSeries):
            return self._new([self.dom.scale(x, other) for x in self.c], self.N)
        va, vb = self.valuation(), other.valuation()
        N = min(self.N + vb, other.N + va)
        dom = self.dom
        out = [dom.zero] * N
        for i in range(va, min(self.N, N)):
            ai = self.c[i]
            if dom.is_zero(ai):
                continue
            for j in range(vb, min(other.N, N - i)):
                bj = other.c[j]
                if not dom.is_zero(bj):
                    out[i + j] = out[i + j] + ai * bj
        if dom is EXPR:
            out = [sp.expand(x) for x in out]
        return self._new(out, N)

    __rmul__ = __mul__

    def __truediv__(self, other):
        if not isinstance(other, TSeries):
            return self * (1 / sp.sympify(other, strict=True))
        return self * other.inv()

    def __rtruediv__(self, other):
        return self._coerce(other) * self.inv()

    def shift(self, n: int):
        """Multiply by e^n (n may be negative if the low coefficients vanish)."""
        if n >= 0:
            return self._new([0] * n + self.c, self.N + n)
        if any(not self.dom.is_zero(x) for x in self.c[:-n]):
            raise ValueError("cannot divide by e^%d: low coefficients are nonzero" % -n)
        return self._new(self.c[-n:], self.N + n)

    def inv(self):
        """1 / self; the constant term must be a nonzero constant of the domain."""
        dom = self.dom
        ic0 = dom.inv_const(self.c[0])
        N = self.N
        b = [dom.zero] * N
        b[0] = ic0
        for n in range(1, N):
            acc = dom.zero
            for j in range(1, n + 1):
                acc = acc + self.c[j] * b[n - j]
            b[n] = -acc * ic0
            if dom is EXPR:
                b[n] = sp.expand(b[n])
        return self._new(b, N)

    def pow(self, p, c0_power=None):
        """self**p for rational (or symbolic) p; the constant term must be nonzero.

        Uses the J.C.P. Miller recurrence for (c0 + ...)^p. ``c0_power`` may
        supply c0**p in a preferred exact form.
        """
        p = sp.sympify(p, strict=True)
        if p.is_Integer and p >= 0:
            out = TSeries.const(1, self.N, self.dom)
            for _ in range(int(p)):
                out = out * self
            return out
        dom = self.dom
        c0 = self.c[0]
        ic0 = dom.inv_const(c0)
        N = self.N
        b = [dom.zero] * N
        b[0] = dom.pow_const(c0, p) if c0_power is None else dom.conv(c0_power)
        for n in range(1, N):
            acc = dom.zero
            for j in range(1, n + 1):
                if not dom.is_zero(self.c[j]):
                    acc = acc + dom.scale(self.c[j] * b[n - j], p * j - (n - j))
            b[n] = dom.scale(acc * ic0, sp.Rational(1, n))
        return self._new(b, N)

    def sqrt(self):
        """self**(1/2)."""
        return self.pow(sp.Rational(1, 2))

    def _taylor(self, derivs_at_0):
        """sum_k f^(k)(0)/k! self^k for a series with zero constant term."""
        if not self.dom.is_zero(self.c[0]):
            raise ValueError("composition needs a zero constant term")
        out = TSeries.const(derivs_at_0[0], self.N, self.dom)
        power = TSeries.const(1, self.N, self.dom)
        for kk in range(1, self.N):
            power = power * self
            if derivs_at_0[kk % len(derivs_at_0)] != 0:
                out = out + power * (sp.Integer(derivs_at_0[kk % len(derivs_at_0)]) / sp.factorial(kk))
        return out

    def sin(self):
        """sin(self), zero constant term."""
        return self._taylor([0, 1, 0, -1])

    def cos(self):
        """cos(self), zero constant term."""
        return self._taylor([1, 0, -1, 0])

    def subs(self, mapping):
        """Substitute exact values for unknowns in every coefficient."""
        if self.dom is EXPR:
            return self._new([x.subs(mapping) for x in self.c], self.N)
        dom = self.dom
        pairs = [(dom.sym[k], dom.K.from_sympy(sp.sympify(v, strict=True))) for k, v in mapping.items() if k in dom.sym]
        return self._new([x.subs(pairs) if pairs else x for x in self.c], self.N)

    def diff(self, sym):
        """Differentiate every coefficient by the unknown ``sym``."""
        if self.dom is EXPR:
            return self._new([sp.diff(x, sym) for x in self.c], self.N)
        g = self.dom.sym[sym]
        return self._new([x.diff(g) for x in self.c], self.N)

    def to_expr(self):
        """The same series with SymPy-expression coefficients."""
        return TSeries([self.dom.to_expr(x) for x in self.c], self.N, EXPR)

    def depends_on(self, i, syms):
        """Whether coefficient i involves any of the unknowns ``syms``."""
        return self.dom.depends_on(self.c[i], syms)

    def __repr__(self):
        terms = " + ".join(f"({self.dom.to_expr(x)})*e**{i}" for i, x in enumerate(self.c) if not self.dom.is_zero(x))
        return f"TSeries({terms or '0'} + O(e**{self.N}))"


@dataclass(frozen=True)
class Term:
    """One term ``coefficient * h**power`` of an h-series."""

    power: sp.Rational
    coefficient: sp.Expr


@dataclass(frozen=True)
class HSeries:
    """h**lam * S(e) with h = e**D: a series in fractional powers of h.

    Attributes
    ----------
    lam : sympy.Rational
        Leading power of h factored out.
    S : TSeries
        The rest, in e = h**(1/D).
    D : int
    """

    lam: sp.Expr
    S: TSeries
    D: int

    def __mul__(self, other):
        if isinstance(other, HSeries):
            assert other.D == self.D
            return HSeries(self.lam + other.lam, self.S * other.S, self.D).normalized()
        return HSeries(self.lam, self.S * other, self.D)

    __rmul__ = __mul__

    def __add__(self, other):
        assert isinstance(other, HSeries) and other.D == self.D
        lo, hi = (self, other) if self.lam <= other.lam else (other, self)
        n = (hi.lam - lo.lam) * self.D
        if not n.is_Integer:
            raise ValueError("HSeries powers differ by a non-multiple of 1/D")
        return HSeries(lo.lam, lo.S + hi.S.shift(int(n)), self.D).normalized()

    def __neg__(self):
        return HSeries(self.lam, -self.S, self.D)

    def __sub__(self, other):
        return self + (-other)

    def __truediv__(self, other):
        if isinstance(other, HSeries):
            return self * other.pow(-1)
        return HSeries(self.lam, self.S / other, self.D)

    def normalized(self):
        """Move leading zero coefficients of S into lam."""
        v = self.S.valuation()
        if v == 0 or v >= self.S.N:
            return self
        return HSeries(self.lam + sp.Rational(v, self.D), self.S.shift(-v), self.D)

    def pow(self, p):
        """(h**lam S)**p = h**(lam p) S**p."""
        n = self.normalized()
        return HSeries(n.lam * p, n.S.pow(p), self.D)

    def terms(self, count=None, exclude=()):
        """The determined nonzero terms, lowest power first.

        Parameters
        ----------
        count : int, optional
            Return at most this many terms.
        exclude : set of sympy.Symbol
            Stop at the first coefficient that depends on any of these (it is
            not determined by the perturbation orders solved so far).
        """
        out = []
        for i, c in enumerate(self.S.c):
            if c.free_symbols & set(exclude):
                break
            c = sp.radsimp(sp.nsimplify(c) if c.is_number and c.is_Float else c)
            if c != 0:
                out.append(Term(self.lam + sp.Rational(i, self.D), c))
            if count is not None and len(out) >= count:
                break
        return out
