"""Rung 1: exact identities of the symbolic layer, proved with generic symbols.

Each identity is checked for arbitrary bond blocks K_q and bond vectors R_q
(generic symbols), so it holds for every central potential.
"""

import sympy as sp

from yieldphonon.symbolic import dynmat, small_k
from yieldphonon.symbolic.symbols import chi, k, kx, ky, theta


def _generic_bonds(n=3):
    out = []
    for q in range(n):
        Rx, Ry = sp.symbols(f"R{q}x R{q}y", real=True)
        a, b, c = sp.symbols(f"K{q}xx K{q}xy K{q}yy", real=True)
        out.append((sp.Matrix([Rx, Ry]), sp.Matrix([[a, b], [b, c]])))
    return out


def _sym2(name):
    a, b, c = sp.symbols(f"{name}xx {name}xy {name}yy", real=True)
    return sp.Matrix([[a, b], [b, c]])


def test_six_neighbour_sum_reduces_to_three_bond_cosine_form():
    bonds = _generic_bonds()
    six = sp.zeros(2, 2)
    three = sp.zeros(2, 2)
    for R, K in bonds:
        for sign in (1, -1):  # q' and q'+3: R -> -R, same K
            six += (1 - sp.exp(sp.I * sign * (kx * R[0] + ky * R[1]))) * K
        three += 2 * (1 - sp.cos(kx * R[0] + ky * R[1])) * K
    diff = (six - three).applyfunc(lambda e: sp.simplify(e.rewrite(sp.cos)))
    assert diff == sp.zeros(2, 2)


def test_stable_eigenvalue_forms_equal_paper_form():
    L = _sym2("L")
    tr, det = dynmat.trace_det(L)
    assert sp.expand(dynmat.discriminant(L) - (tr**2 - 4 * det)) == 0
    m_stable, p_stable = dynmat.omega2_pm(L, stable=True)
    m_paper, p_paper = dynmat.omega2_pm(L, stable=False)
    # 2 det/(tr + s) - (tr - s)/2 = (4 det - tr^2 + s^2) / (2 (tr + s)) with s^2 = disc
    s = sp.Symbol("s", positive=True)
    num = sp.together((m_stable - m_paper).subs(sp.sqrt(dynmat.discriminant(L)), s).subs(sp.sqrt(tr**2 - 4 * det), s))
    assert sp.expand(sp.numer(num).subs(s**2, tr**2 - 4 * det)) == 0
    assert sp.expand((p_stable - p_paper).subs(sp.sqrt(dynmat.discriminant(L)), s).subs(sp.sqrt(tr**2 - 4 * det), s)) == 0


def test_eigenvector_forms_are_eigenvectors():
    L = _sym2("L")
    w = sp.Symbol("w")
    charpoly = sp.expand((L[0, 0] - w) * (L[1, 1] - w) - L[0, 1] ** 2)
    for v in dynmat.eigenvector(L, w):
        res = (L - w * sp.eye(2)) * v
        for comp in res:
            assert sp.rem(sp.expand(comp), charpoly, w) == 0


def test_k2_k4_coefficients_of_lambda():
    c2, c4 = small_k.cosine_series_coefficients()
    mu = sp.Symbol("mu", real=True)
    assert c2 == mu**2 and c4 == mu**4 / 12
    # Lambda(k) - Lambda_2 k^2 + Lambda_4 k^4 = O(k^6) for generic bonds
    bonds = _generic_bonds()
    L = sp.zeros(2, 2)
    for R, K in bonds:
        L += 2 * (1 - sp.cos(k * small_k.mu(R))) * K
    L2 = sum((small_k.mu(R) ** 2 * K for R, K in bonds), sp.zeros(2, 2))
    L4 = sum((small_k.mu(R) ** 4 / 12 * K for R, K in bonds), sp.zeros(2, 2))
    rest = (L - L2 * k**2 + L4 * k**4).applyfunc(lambda e: sp.series(e, k, 0, 6).removeO())
    assert rest.applyfunc(sp.expand) == sp.zeros(2, 2)


def test_omega4_equals_paper_formula():
    L2, L4 = _sym2("A"), _sym2("B")
    O2, O4 = small_k.omega2_omega4(L2, L4)
    tr2, det2 = dynmat.trace_det(L2)
    tr4 = L4.trace()
    paper_O4 = -(((tr2**2 - det2) * tr4 - tr2 * (L2 * L4).trace()) / tr2**2)
    assert sp.simplify(O2 - det2 / tr2) == 0
    assert sp.simplify(O4 - paper_O4) == 0
    # at det Lambda_2 = 0 it reduces to the form of eqmain:O4
    at_yield = ((L2 * L4).trace() - tr2 * tr4) / tr2
    assert sp.simplify((paper_O4 - at_yield).subs(L2[1, 1], L2[0, 1] ** 2 / L2[0, 0])) == 0


def test_abc_decomposition_is_exact_and_paper_abc_are_half():
    c, s = sp.symbols("c s", real=True)
    bonds = _generic_bonds()
    L2 = sum((small_k.mu(R) ** 2 * K for R, K in bonds), sp.zeros(2, 2))
    A = B = C = sp.zeros(2, 2)
    Ap = Bp = Cp = sp.zeros(2, 2)
    for R, K in bonds:
        a0, ac, as_ = small_k._quadratic_form_to_fourier((R[0] * c + R[1] * s) ** 2, c, s)
        A, B, C = A + a0 * K, B + ac * K, C + as_ * K
        Ap += (R[0] ** 2 + R[1] ** 2) / 4 * K
        Bp += (R[0] ** 2 - R[1] ** 2) / 4 * K
        Cp += R[0] * R[1] / 2 * K
    rebuilt = A + B * sp.cos(2 * theta) + C * sp.sin(2 * theta)
    assert (L2 - rebuilt).applyfunc(lambda e: sp.simplify(sp.expand_trig(e))) == sp.zeros(2, 2)
    # the End Matter prints half of these (an erratum that does not change gamma_c, theta_c)
    assert (A - 2 * Ap).applyfunc(sp.expand) == sp.zeros(2, 2)
    assert (B - 2 * Bp).applyfunc(sp.expand) == sp.zeros(2, 2)
    assert (C - 2 * Cp).applyfunc(sp.expand) == sp.zeros(2, 2)


def test_alphas_equal_paper_formulas_and_rebuild_det():
    A, B, C = _sym2("A"), _sym2("B"), _sym2("C")
    al = small_k.alphas_from_abc(A, B, C)
    tr = lambda M: M.trace()  # noqa: E731
    paper = {
        "a0": A.det() + (B.det() + C.det()) / 2,
        "a2c": tr(A) * tr(B) - tr(A * B),
        "a2s": tr(A) * tr(C) - tr(A * C),
        "a4c": (B.det() - C.det()) / 2,
        "a4s": (tr(B) * tr(C) - tr(B * C)) / 2,
    }
    for name, expr in paper.items():
        assert sp.expand(getattr(al, name) - expr) == 0, name
    L2 = A + B * sp.cos(2 * theta) + C * sp.sin(2 * theta)
    assert sp.simplify(sp.expand_trig(L2.det() - al.det(theta))) == 0


def test_chi_numerators_equal_paper():
    a0, a2c, a2s, a4c, a4s = sp.symbols("a0 a2c a2s a4c a4s", real=True)
    al = small_k.Alphas(a0, a2c, a2s, a4c, a4s)
    num1, num2 = small_k.chi_numerators(al)
    paper1 = [a0 + a2c + a4c, 2 * a2s + 4 * a4s, 2 * a0 - 6 * a4c, 2 * a2s - 4 * a4s, a0 - a2c + a4c]
    paper2 = [2 * a2s + 4 * a4s, -4 * a2c - 16 * a4c, -24 * a4s, -4 * a2c + 16 * a4c, -2 * a2s + 4 * a4s]
    assert [sp.expand(x - y) for x, y in zip(num1, paper1)] == [0] * 5
    assert [sp.expand(x - y) for x, y in zip(num2, paper2)] == [0] * 5
    # and the quartic over (1 + chi^2)^2 is det Lambda_2 at theta = atan(chi)
    quartic = sum(c * chi**i for i, c in enumerate(num1)) / (1 + chi**2) ** 2
    t = sp.Symbol("t", real=True)
    assert sp.simplify(sp.expand_trig(al.det(t).subs(t, sp.atan(chi))) - quartic) == 0
