r"""A potential must be real and finite, with its first three derivatives, wherever the model's bonds go.

Every kernel evaluates phi, phi', phi'' and phi''' (units d = kappa = 1) at the
bond distances of the strain path |gamma| <= gamma_max; a potential that is
NaN, complex, infinite or overflows there would turn into a silently wrong
spectrum (``log(r - d)``, ``sqrt(r - d)``, ``kappa/(r - 19/20)``). When a
:class:`~yieldphonon.model.Model` is built, :func:`check_potential` proves
it is not so, or raises ParameterError naming ``energy`` (a user potential)
or ``potential`` (a built-in).

How it works
------------
The bond set gives, per bond, the range of |R(gamma)| on the path (w =
lin gamma + quad gamma^2 is a parabola); the union of these ranges below the
cutoff is checked in three ways:

1. *Interval arithmetic* over the energy's expression tree (outward-rounded):
   on an interval of r every division must exclude 0, every square root,
   logarithm and fractional power must have a strictly positive argument, tan
   no pole and exp no overflow. Then phi is real-analytic on the interval and
   all its derivatives are finite. Intervals that cannot be proved are bisected
   (an overestimate shrinks with the width); one still unproved at width
   1e-12 r_c holds a singularity (or one within 1e-12 d) and is refused.
2. *Taylor arithmetic* (jets to third order, exact derivatives, vectorised in
   float64) at dense samples of the ranges, at the rest distances and the
   ends of the path: phi..phi''' must be finite in float64 (what the kernels
   compute), e.g. ``exp(1000000*(d - r))`` overflows.
3. Towards the cutoff (r_c - r down to 2^-50 r_c) the energy and the force
   must stay bounded (phi''' of a Hertz contact may diverge there, as it does).

The compiled kernels of a user potential are checked at the same samples when
they are loaded (:func:`check_kernel`). Results are cached per potential (the
proved ranges), so a map of many models of one potential pays once. The
built-in potentials are not user input: :func:`prove_builtin` proves each (for
the parameters' whole ranges, at their ends and inside) over every distance a
model can produce (r >= 1e-9 r_c, from the bounds on the spacing and on F), in
the test suite, rather than ~50 ms at every start of the command line.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import MAX_INT_EXPONENT, fold

__all__ = ["check_potential", "check_kernel", "prove_builtin", "jets", "interval", "R_FLOOR"]

R_FLOOR = 1e-9
"""Smallest bond distance any model can have, in units of r_c (spacing >= r_c / 1000, s_min(F) >= 1e-6)."""
_EDGE = 2.0**-50  # closest approach to the cutoff that is checked, relative to r_c
_MIN_WIDTH = 1e-12  # an interval narrower than this (times r_c) that cannot be proved is refused
_BUDGET = 4000  # interval evaluations per check
_PROVED: dict = {}  # potential key -> list of (lo, hi) proved


class _Fail(Exception):
    """An interval on which the expression cannot be proved real-analytic (with the reason)."""


# --------------------------------------------------------------------------- interval arithmetic
class _Iv:
    __slots__ = ("lo", "hi", "exact")

    def __init__(self, lo, hi, exact=None):
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise _Fail("overflow")
        self.lo, self.hi, self.exact = lo, hi, exact


def _out(lo, hi, ulps=1):
    for _ in range(ulps):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
    return lo, hi


def _iv_num(q):
    try:
        x = float(q)
    except OverflowError:
        raise _Fail("a number beyond float64") from None
    return _Iv(*_out(x, x), exact=q)


def _iv_const(c):
    x = math.pi if c == "pi" else math.e
    return _Iv(*_out(x, x))


def _iv_mul(a, b):
    p = (a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi)
    if not all(math.isfinite(x) for x in p):
        raise _Fail("overflow")
    return _Iv(*_out(min(p), max(p)))


def _iv_pow_int(a, n):
    try:
        lo, hi = math.pow(a.lo, n), math.pow(a.hi, n)
    except OverflowError:
        raise _Fail("overflow") from None
    if n % 2 == 1 or a.lo >= 0:
        return _Iv(*_out(min(lo, hi), max(lo, hi), 2))
    if a.hi <= 0:
        return _Iv(*_out(min(lo, hi), max(lo, hi), 2))
    return _Iv(0.0, _out(0.0, max(lo, hi), 2)[1])


def _iv_op(o, a, b):
    ex = None
    if a.exact is not None and b.exact is not None:
        try:
            if o == "+":
                ex = a.exact + b.exact
            elif o == "-":
                ex = a.exact - b.exact
            elif o == "*":
                ex = a.exact * b.exact
            elif o == "/" and b.exact != 0:
                ex = a.exact / b.exact
            elif o == "**" and b.exact.denominator == 1 and abs(b.exact) <= MAX_INT_EXPONENT and a.exact != 0:
                ex = a.exact ** int(b.exact)
        except (OverflowError, ZeroDivisionError):
            ex = None
    if o == "+":
        r = _Iv(*_out(a.lo + b.lo, a.hi + b.hi))
    elif o == "-":
        r = _Iv(*_out(a.lo - b.hi, a.hi - b.lo))
    elif o == "*":
        r = _iv_mul(a, b)
    elif o == "/":
        if b.lo <= 0 <= b.hi:
            raise _Fail("a division by zero")
        r = _iv_mul(a, _Iv(*_out(1 / b.hi, 1 / b.lo)))
    else:
        r = _iv_pow(a, b)
    r.exact = ex
    return r


def _iv_pow(a, b):
    e = b.exact
    if e is not None and e.denominator == 1 and abs(e) <= MAX_INT_EXPONENT:
        n = int(e)
        if n == 0:
            return _Iv(1.0, 1.0)
        if n > 0:
            return _iv_pow_int(a, n)
        if a.lo <= 0 <= a.hi:
            raise _Fail("a negative power of zero")
        p = _iv_pow_int(a, -n)
        return _Iv(*_out(1 / p.hi, 1 / p.lo))
    if not a.lo > 0:
        raise _Fail("a fractional power of a number that is not positive")
    if b.lo == b.hi or e is not None:  # a constant exponent: monotone in the base
        try:
            vals = [math.pow(x, y) for x in (a.lo, a.hi) for y in (b.lo, b.hi)]
        except OverflowError:
            raise _Fail("overflow") from None
        return _Iv(*_out(min(vals), max(vals), 2))
    return _iv_func("exp", _iv_mul(b, _iv_func("log", a)))


def _iv_func(f, a):
    lo, hi = a.lo, a.hi
    try:
        if f == "sqrt":
            if not lo > 0:
                raise _Fail("a square root of a number that is not positive")
            return _Iv(*_out(math.sqrt(lo), math.sqrt(hi), 2))
        if f == "log":
            if not lo > 0:
                raise _Fail("a logarithm of a number that is not positive")
            return _Iv(*_out(math.log(lo), math.log(hi), 2))
        if f == "exp":
            if hi > 709:
                raise _Fail("exp overflows")
            return _Iv(*_out(math.exp(lo), math.exp(hi), 2))
        if f in ("sin", "cos"):
            shift = 0.0 if f == "sin" else math.pi / 2  # cos x = sin(x + pi/2)
            lo_, hi_ = lo + shift, hi + shift
            if hi_ - lo_ >= 2 * math.pi:
                return _Iv(-1.0, 1.0)
            vals = [math.sin(lo_), math.sin(hi_)]
            k = math.ceil((lo_ - math.pi / 2) / (2 * math.pi))
            if math.pi / 2 + 2 * math.pi * k <= hi_:
                vals.append(1.0)
            k = math.ceil((lo_ + math.pi / 2) / (2 * math.pi))
            if -math.pi / 2 + 2 * math.pi * k <= hi_:
                vals.append(-1.0)
            l2, h2 = _out(min(vals), max(vals), 4)
            return _Iv(max(l2, -1.0), min(h2, 1.0))
        if f == "tan":
            k = math.ceil((lo - math.pi / 2) / math.pi)
            if math.pi / 2 + math.pi * k <= hi + 1e-15 * (1 + abs(hi)):
                raise _Fail("a pole of tan")
            return _Iv(*_out(math.tan(lo), math.tan(hi), 4))
        if f == "sinh":
            if max(abs(lo), abs(hi)) > 709:
                raise _Fail("sinh overflows")
            return _Iv(*_out(math.sinh(lo), math.sinh(hi), 2))
        if f == "cosh":
            if max(abs(lo), abs(hi)) > 709:
                raise _Fail("cosh overflows")
            top = max(math.cosh(lo), math.cosh(hi))
            bot = 1.0 if lo <= 0 <= hi else min(math.cosh(lo), math.cosh(hi))
            return _Iv(*_out(bot, top, 2))
        if f == "tanh":
            return _Iv(*_out(math.tanh(lo), math.tanh(hi), 2))
        if f == "atan":
            return _Iv(*_out(math.atan(lo), math.atan(hi), 2))
    except (OverflowError, ValueError):
        raise _Fail(f"{f} out of range") from None
    raise _Fail(f"the function {f}")


def interval(expr, lo, hi, env=None):
    """Bounds of ``expr`` for r in [lo, hi] (other names from ``env``), or raise _Fail with the reason.

    Succeeds only if every operation is defined and analytic on the whole
    interval (see the module docstring).
    """
    env = env or {}

    def name(n):
        if n == "r":
            return _Iv(lo, hi)
        x = float(env[n])
        return _Iv(x, x, exact=Fraction(x))

    v = fold(expr.node, _iv_num, _iv_const, name, _iv_func, _iv_op)
    return v.lo, v.hi


# --------------------------------------------------------------------------- Taylor arithmetic (jets)
class _Jet:
    """f(r + t) = c0 + c1 t + c2 t^2 + c3 t^3 + ..., coefficients arrays over the samples."""

    __slots__ = ("c", "exact")

    def __init__(self, c, exact=None):
        self.c, self.exact = c, exact


def _const_jet(x, exact=None):
    z = np.float64(0.0)
    return _Jet([np.float64(x), z, z, z], exact)


def _jmul(a, b):
    A, B = a.c, b.c
    return _Jet([A[0] * B[0], A[0] * B[1] + A[1] * B[0], A[0] * B[2] + A[1] * B[1] + A[2] * B[0],
                 A[0] * B[3] + A[1] * B[2] + A[2] * B[1] + A[3] * B[0]])


def _jdiv(a, b):
    A, B = a.c, b.c
    q = [A[0] / B[0]]
    for k in range(1, 4):
        q.append((A[k] - sum(B[j] * q[k - j] for j in range(1, k + 1))) / B[0])
    return _Jet(q)


def _jpow_real(a, p):
    """a ** p for a constant real p: y_k = 1/(k a0) sum_j ((p + 1) j - k) a_j y_{k-j}."""
    A = a.c
    y = [np.power(A[0], p)]
    for k in range(1, 4):
        y.append(sum(((p + 1) * j - k) * A[j] * y[k - j] for j in range(1, k + 1)) / (k * A[0]))
    return _Jet(y)


def _jpow_int(a, n):
    if n == 0:
        return _const_jet(1.0)
    out, base, m = None, a, abs(n)
    while m:
        if m & 1:
            out = base if out is None else _jmul(out, base)
        m >>= 1
        if m:
            base = _jmul(base, base)
    return out if n > 0 else _jdiv(_const_jet(1.0), out)


def _jexp(a):
    A = a.c
    e = [np.exp(A[0])]
    for k in range(1, 4):
        e.append(sum(j * A[j] * e[k - j] for j in range(1, k + 1)) / k)
    return _Jet(e)


def _jlog(a):
    A = a.c
    lg = [np.log(A[0])]
    for k in range(1, 4):
        lg.append((A[k] - sum(j * lg[j] * A[k - j] for j in range(1, k)) / k) / A[0])
    return _Jet(lg)


def _jsincos(a, hyperbolic=False):
    A = a.c
    s = [np.sinh(A[0]) if hyperbolic else np.sin(A[0])]
    c = [np.cosh(A[0]) if hyperbolic else np.cos(A[0])]
    sign = 1.0 if hyperbolic else -1.0
    for k in range(1, 4):
        s.append(sum(j * A[j] * c[k - j] for j in range(1, k + 1)) / k)
        c.append(sign * sum(j * A[j] * s[k - j] for j in range(1, k + 1)) / k)
    return _Jet(s), _Jet(c)


def _jode(a, y0, w_of):
    """y with y' = w(y) a' (w a jet function of y's jet so far): tan (1 + y^2), tanh (1 - y^2)."""
    A = a.c
    y = [y0, np.float64(0.0), np.float64(0.0), np.float64(0.0)]
    for k in range(1, 4):
        w = w_of(_Jet(list(y))).c
        y[k] = sum(j * A[j] * w[k - j] for j in range(1, k + 1)) / k
    return _Jet(y)


def _jfunc(f, a):
    if f == "sqrt":
        return _jpow_real(a, 0.5)
    if f == "exp":
        return _jexp(a)
    if f == "log":
        return _jlog(a)
    if f in ("sin", "cos"):
        s, c = _jsincos(a)
        return s if f == "sin" else c
    if f in ("sinh", "cosh"):
        s, c = _jsincos(a, hyperbolic=True)
        return s if f == "sinh" else c
    one = _const_jet(1.0)
    if f == "tan":
        return _jode(a, np.tan(a.c[0]), lambda y: _jet_add(one, _jmul(y, y), 1.0))
    if f == "tanh":
        return _jode(a, np.tanh(a.c[0]), lambda y: _jet_add(one, _jmul(y, y), -1.0))
    if f == "atan":  # y' = a' / (1 + a^2)
        da = _Jet([a.c[1], 2 * a.c[2], 3 * a.c[3], np.float64(0.0)])
        q = _jdiv(da, _jet_add(one, _jmul(a, a), 1.0)).c
        return _Jet([np.arctan(a.c[0]), q[0], q[1] / 2, q[2] / 3])
    nan = np.full_like(np.asarray(a.c[0], dtype=float), np.nan)
    return _Jet([nan, nan, nan, nan])


def _jet_add(a, b, sign):
    return _Jet([x + sign * y for x, y in zip(a.c, b.c)])


def _jop(o, a, b):
    ex = None
    if a.exact is not None and b.exact is not None:
        try:
            ex = {"+": lambda: a.exact + b.exact, "-": lambda: a.exact - b.exact, "*": lambda: a.exact * b.exact,
                  "/": lambda: a.exact / b.exact if b.exact != 0 else None,
                  "**": lambda: a.exact ** int(b.exact) if b.exact.denominator == 1 and abs(b.exact) <= MAX_INT_EXPONENT
                  and a.exact != 0 else None}[o]()
        except (OverflowError, ZeroDivisionError):
            ex = None
    if o in "+-":
        r = _jet_add(a, b, 1.0 if o == "+" else -1.0)
    elif o == "*":
        r = _jmul(a, b)
    elif o == "/":
        r = _jdiv(a, b)
    else:
        e = b.exact
        if e is not None and e.denominator == 1 and abs(e) <= MAX_INT_EXPONENT:
            r = _jpow_int(a, int(e))
        elif all(np.all(np.asarray(x) == 0) for x in b.c[1:]) and np.ndim(b.c[0]) == 0:
            r = _jpow_real(a, float(b.c[0]))
        else:
            r = _jexp(_jmul(b, _jlog(a)))
    r.exact = ex
    return r


def jets(expr, r, env=None):
    """(phi, phi', phi'', phi''') of ``expr`` at the points ``r`` (array), exactly differentiated, in float64.

    NaN where a value is not real (numpy's rules), inf where it overflows.
    """
    env = env or {}
    r = np.asarray(r, dtype=float)

    def num(q):
        try:
            x = float(q)
        except OverflowError:
            x = math.inf if q > 0 else -math.inf
        return _const_jet(x, exact=q)

    def const(c):
        return _const_jet(math.pi if c == "pi" else math.e)

    def name(n):
        if n == "r":
            return _Jet([r, np.ones_like(r), np.zeros_like(r), np.zeros_like(r)])
        return _const_jet(float(env[n]), exact=Fraction(float(env[n])))

    with np.errstate(all="ignore"):
        j = fold(expr.node, num, const, name, _jfunc, _jop)
        c = [np.broadcast_to(np.asarray(x, dtype=float), r.shape) for x in j.c]
        return c[0], c[1], 2 * c[2], 6 * c[3]


# --------------------------------------------------------------------------- the model's check
def _bond_ranges(model):
    """Merged [lo, hi] of |R(gamma)| below the cutoff over |gamma| <= gamma_max (units d), and the rest distances."""
    from yieldphonon.model.bonds import _w_min

    b = model.bonds
    g = model.gamma_max
    rc = model.potential.cutoff_value
    wmin = _w_min(b.lin, b.quad, g)
    wmax = np.maximum(b.lin * g, -b.lin * g) + b.quad * g * g
    r0 = model.spacing * b.norm
    lo = r0 * np.sqrt(np.maximum(1 + wmin, 0.0))
    hi = np.minimum(r0 * np.sqrt(1 + wmax), rc)
    keep = lo < rc
    spans = sorted(zip(lo[keep].tolist(), hi[keep].tolist()))
    merged = []
    for a, c in spans:
        if merged and a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], c)
        else:
            merged.append([a, c])
    return [tuple(x) for x in merged], r0[r0 < rc]


def _covered(proved, ranges):
    return all(any(p[0] <= lo and hi <= p[1] for p in proved) for lo, hi in ranges)


def _samples(lo, hi, n=1025):
    """Dense points of [lo, hi]: uniform, plus geometric clusters at both ends."""
    w = hi - lo
    pts = [np.linspace(lo, hi, n)]
    if w > 0:
        f = 2.0 ** -np.arange(1, 52)
        pts += [lo + w * f, hi - w * f]
    return np.unique(np.concatenate(pts))


def _where(x):
    return f"{x:.12g}"


def _prove(pot, lo, hi, name):
    """Raise ParameterError unless phi..phi''' are real and finite on [lo, hi] (hi < r_c) in exact and float64 terms."""
    env = {"d": 1.0, "kappa": 1.0}
    expr = pot.energy
    # 2. float64 jets at dense samples
    r = _samples(lo, hi)
    vals = jets(expr, r, env)
    for k, v in enumerate(vals):
        bad = ~np.isfinite(v)
        if np.any(bad):
            x = float(r[np.argmax(bad)])
            what = ("phi", "phi'", "phi''", "phi'''")[k]
            kind = "not a real number" if np.isnan(v[np.argmax(bad)]) else "infinite (overflows float64)"
            raise ParameterError(name, f"{pot.energy.text!r}: {what} is {kind} at r = {_where(x)} d, a bond distance on "
                                       f"the strain path (bonds reach r in [{_where(lo)}, {_where(hi)}] d)")
    # 1. interval proof, bisecting what cannot be proved at once
    stack, evals = [(lo, hi)], 0
    while stack:
        a, b = stack.pop()
        evals += 1
        if evals > _BUDGET:
            break  # an expression whose bounds overestimate everywhere: the dense float samples stand
        try:
            interval(expr, a, b, env)
        except _Fail as exc:
            if b - a <= _MIN_WIDTH * max(1.0, abs(hi)):
                raise ParameterError(name, f"{pot.energy.text!r} is singular or not real near r = {_where(a)} d "
                                           f"({exc}), a bond distance on the strain path (bonds reach r in "
                                           f"[{_where(lo)}, {_where(hi)}] d)") from None
            m = 0.5 * (a + b)
            stack += [(m, b), (a, m)]
    return r, vals


def _check_cutoff_limit(pot, rc, name):
    """phi and phi' stay bounded as r -> r_c from below (phi''' may diverge there, as Hertz's does)."""
    xi = rc * 2.0 ** -np.arange(20, 51)
    phi, dphi, _, _ = jets(pot.energy, rc - xi, {"d": 1.0, "kappa": 1.0})
    for what, v in (("phi", phi), ("phi'", dphi)):
        if not np.all(np.isfinite(v)):
            x = float(xi[np.argmax(~np.isfinite(v))])
            raise ParameterError(name, f"{pot.energy.text!r}: {what} is not finite just below the cutoff "
                                       f"{_where(rc)} d (at r_c - r = {x:.3g} d), which bonds reach on the strain path")
        ref = abs(float(v[0]))
        if np.max(np.abs(v)) > 1e3 * (1.0 + ref):
            raise ParameterError(name, f"{pot.energy.text!r}: {what} grows without bound as r approaches the cutoff "
                                       f"{_where(rc)} d (|{what}| = {float(np.max(np.abs(v))):.3g} at r_c - r = "
                                       f"{float(xi[np.argmax(np.abs(v))]):.3g} d)")


def _key(pot):
    return (pot.definition(), pot.kernel, pot.params)


def prove_builtin(pot):
    """Prove a built-in potential over r in [1e-9 r_c, r_c) (what :func:`check_potential` does for a user one).

    Returns the proved ranges; ParameterError (named ``potential``) if it cannot be proved.
    """
    rc = pot.cutoff_value
    top = rc * (1 - _EDGE)
    found = [(a, b) + _prove(pot, a, b, "potential") for a, b in [(rc * R_FLOOR, top)]]
    _check_cutoff_limit(pot, rc, "potential")
    return [(a, rc) for a, b, _, _ in found]


def check_potential(model):
    """Refuse a potential that is not real and finite (with phi', phi'', phi''') at the model's bond distances.

    Raises
    ------
    ParameterError
        Named ``energy`` for a user potential, ``potential`` for a built-in.
    """
    pot = model.potential
    if pot.kernel != "user":
        return  # the package's own potentials: proved over every distance a model can produce by the test suite
    key = _key(pot)
    proved = _PROVED.get(key)
    rc = pot.cutoff_value
    builtin = False
    ranges, rest = _bond_ranges(model)
    if proved is not None and _covered(proved, ranges):
        return
    name = "potential" if builtin else "energy"
    top = rc * (1 - _EDGE)
    proved = list(proved or [])
    if builtin:
        attempts = [[(rc * R_FLOOR, top)]]
    else:  # wider than needed first (later models of a map fall inside), else just what this model needs
        lo_all = min(lo for lo, _ in ranges)
        attempts = [[(max(0.5 * lo_all, rc * R_FLOOR), top)], [(lo, min(hi, top)) for lo, hi in ranges]]
    for i, spans in enumerate(attempts):
        try:
            found = [(a, b) + _prove(pot, a, b, name) for a, b in spans if b > a]
        except ParameterError:
            if i == len(attempts) - 1:
                raise
            continue
        if builtin or any(hi >= top for _, hi in ranges):  # bonds reach the cutoff: the limit there matters
            _check_cutoff_limit(pot, rc, name)
            proved += [(a, b if b < top else rc) for a, b, _, _ in found]
        else:
            proved += [(a, b) for a, b, _, _ in found if b < top] + [(a, top) for a, b, _, _ in found if b >= top]
        _PROVED[key] = proved
        _SAMPLES[key] = np.concatenate([r for _, _, r, _ in found] + [np.asarray(rest, dtype=float)])
        break


_SAMPLES: dict = {}  # potential key -> the r at which the float64 values were checked


_KERNEL_OK: set = set()


def check_kernel(potential, kernel):
    """Refuse compiled kernels that are not finite where the energy was proved finite (user potentials)."""
    key = _key(potential)
    r = _SAMPLES.get(key)
    if r is None or potential.kernel != "user" or (key, id(kernel.module)) in _KERNEL_OK:
        return
    rc = potential.cutoff_value
    xi = rc - r[r < rc]
    with np.errstate(all="ignore"):
        out = kernel.pair(xi)
    for k, v in enumerate(out):
        v = np.broadcast_to(np.asarray(v, dtype=float), xi.shape)
        if not np.all(np.isfinite(v)):
            x = float(rc - xi[np.argmax(~np.isfinite(v))])
            raise ParameterError("energy", f"the compiled kernel of {potential.name!r} gives a non-finite "
                                           f"{('phi', 'dphi', 'ddphi', 'dddphi')[k]} at r = {_where(x)} d, where the "
                                           "energy is finite")
    _KERNEL_OK.add((key, id(kernel.module)))
