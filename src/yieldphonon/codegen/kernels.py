r"""Kernel specifications: the pair functions of a potential and the stable symmetric eigen-solvers.

Pair kernels
------------
``pair(xi, *params)`` returns phi and its first three r-derivatives at the
*gap* xi = r_c - r, with the operand masked (xi -> max(xi, 0)) and every
output multiplied by the contact switch Theta(xi): an open bond gives exact
zeros, never NaN, and a contact's fractional powers act on the overlap itself
(no cancellation near contact loss). The geometry (which bonds, their lengths
and gaps along the loading path) is the model's bond set, evaluated in
:mod:`yieldphonon.numeric.geometry`; the kernels hold only what depends on the
potential. ``powerlaw`` takes alpha and ``lj`` takes r_c as runtime
parameters, so one module serves every exponent and cutoff.

Accuracy: a gap-form contact (hertz, hooke, powerlaw) is exact to a few ulps
relative at any xi > 0. The rational potentials (wca, lj) are sums of powers
of r whose terms cancel near the cutoff: there phi and dphi carry an absolute
error of a few ulps of their largest term (relative eps r_c / xi, so 1e-4 for
the WCA force at xi = 1e-12), at any working precision; ddphi (the stiffness
that decides yield) does not cancel. ``tests/codegen`` asserts both limits.

Eigen-solvers
-------------
``eig2x2``: omega_-^2 = 2 det / (tr + sqrt(disc)), omega_+^2 = (tr + sqrt(disc))/2,
disc = (Lxx - Lyy)^2 + 4 Lxy^2 (eqmain:eigenvalue without cancellation) and the
branch-safe eigenvectors of eqmain:eigenvector.

``eig3x3``: the trigonometric closed form of a symmetric 3x3 matrix (Smith,
CACM 4, 168 (1961)): q = tr/3, p^2 = tr((A - q)^2)/6, r = det((A - q)/p)/2,
lambda = q + 2 p cos(acos(r)/3 + 2 pi j/3). Every eigenvalue has an absolute
error of a few ulps of the largest (backward stable, the best the entries
allow); the soft one's relative error is then that times lambda_max/|lambda_min|,
as in 2D. Eigenvectors are the largest cross product of two rows of
A - lambda I.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.codegen.functions import Clip, CopySign, Maximum, Minimum, Pos, SafeDiv
from yieldphonon.codegen.generator import KernelSpec
from yieldphonon.symbolic import dynmat
from yieldphonon.symbolic.expr import to_sympy
from yieldphonon.symbolic.symbols import UNITS, d, kappa, r

XI = sp.Symbol("xi", real=True)
ALPHA = sp.Symbol("alpha", positive=True)
RC = sp.Symbol("rc", positive=True)

Lxx, Lxy, Lyy = sp.symbols("Lxx Lxy Lyy", real=True)
A3 = sp.symbols("Axx Ayy Azz Axy Ayz Axz", real=True)


def generic_energy(kernel, potential=None):
    """(energy in r, cutoff, parameter symbols) of a kernel module.

    ``powerlaw`` and ``lj`` are written with symbolic alpha and r_c; the others
    come from the potential's registry entry.
    """
    if kernel == "powerlaw":
        return kappa * (d - r) ** (ALPHA + 1) / (ALPHA + 1), d, [ALPHA]
    if kernel == "lj":
        lj = 4 * kappa * ((d / r) ** 12 - (d / r) ** 6)
        return lj - lj.subs(r, RC * d), RC * d, [RC]
    return to_sympy(potential.energy), to_sympy(potential.cutoff), []


def pair_spec(kernel, potential=None) -> KernelSpec:
    """The ``pair`` kernel of ``kernel`` (a built-in kernel name or ``"user"`` with ``potential``)."""
    energy, cutoff, params = generic_energy(kernel, potential)
    xp = Pos(XI)
    rr = cutoff.subs(UNITS) - xp
    outs = []
    for name, e in (("phi", energy), ("dphi", sp.diff(energy, r)), ("ddphi", sp.diff(energy, r, 2)),
                    ("dddphi", sp.diff(energy, r, 3))):
        # no expand ((r_c - xi)^-13 stays a power); powsimp turns x^(alpha+1)/x into x^alpha (no 0/0)
        # Piecewise, not a product with Theta: xi^(-1/2) * 0 would be NaN at contact loss
        outs.append((name, sp.Piecewise((sp.powsimp(e.subs(UNITS).subs(r, rr), force=True), XI > 0), (0, True))))
    if kernel == "user":  # |x|, sign, Heaviside: derivatives with a DiracDelta no kernel can evaluate
        rough = sorted({type(a).__name__ for _, e in outs for a in e.atoms(sp.DiracDelta, sp.Heaviside, sp.sign, sp.Abs)})
        if rough:
            from yieldphonon.errors import ParameterError

            raise ParameterError("energy", f"the energy of {potential.name} is not smooth where it acts: its "
                                           f"derivatives in r contain {', '.join(rough)} (from abs(), sqrt(x**2) or a "
                                           "step); write it as a smooth expression for r < r_c")
    plines = "".join(f"\n{p} : float\n    Runtime parameter of the potential." for p in params)
    doc = f"""phi(r) and its first three derivatives at the gap xi = r_c - r (zero where xi <= 0).

Parameters
----------
xi : float or ndarray
    Gap r_c - r, units d (the overlap d - r of a contact).{plines}

Returns
-------
phi, dphi, ddphi, dddphi : float or ndarray
    Units kappa d^(alpha+1), kappa d^alpha, kappa d^(alpha-1), kappa d^(alpha-2) for a
    power-law contact (dddphi diverges at contact loss for alpha < 2).
"""
    return KernelSpec("pair", [XI, *params], outs, doc=doc)


def stiffness_spec(pair: KernelSpec) -> KernelSpec:
    """``pair_stiffness``: dphi and ddphi of a ``pair`` spec alone (what the stiffness blocks K need; NumPy only)."""
    doc = """dphi/dr and d2phi/dr2 at the gap xi = r_c - r (zero where xi <= 0): the outputs of ``pair`` that the
stiffness blocks K need, without phi and dddphi.

Returns
-------
dphi, ddphi : float or ndarray
"""
    return KernelSpec("pair_stiffness", pair.args, pair.outputs[1:3], doc=doc, mpmath=False)


def _stable_pair(tr, det, disc_root):
    """(lo, hi) roots of x^2 - tr x + det = 0 without cancellation, disc_root = sqrt(tr^2 - 4 det) >= 0.

    q = (tr + sign(tr) root) / 2 is the root of the larger magnitude (no
    cancellation), det / q the other: for tr >= 0 these are (tr + root)/2 and
    2 det / (tr + root), the stable forms of eqmain:eigenvalue; an indefinite or
    negative matrix (tr < 0) is handled by the same two lines.
    """
    q = (tr + CopySign(disc_root, tr)) / 2
    other = SafeDiv(det, q)
    return Minimum(q, other), Maximum(q, other)


def _vec2(L, w):
    """Branch-safe unit eigenvector of symmetric 2x2 ``L`` for eigenvalue ``w`` (eqmain:eigenvector)."""
    tr = L[0, 0] + L[1, 1]
    root = sp.sqrt(dynmat.discriminant(L))
    v1, v2 = dynmat.eigenvector(L, w)
    n1, n2 = v1.dot(v1), v2.dot(v2)
    sgn = sp.Piecewise((-1, v1.dot(v2) < 0), (1, True))
    degenerate = root <= sp.Float(1e-13) * sp.Abs(tr)
    return [sp.Piecewise((default, degenerate), (v1[i] / sp.sqrt(n1), (n1 >= n2) & (n1 > 0)),
                         (sgn * v2[i] / sp.sqrt(n2), n2 > 0), (default, True)) for i, default in enumerate((1, 0))]


def eig2x2_specs():
    """Eigen-pairs of a symmetric 2x2 matrix in the stable forms."""
    L = sp.Matrix([[Lxx, Lxy], [Lxy, Lyy]])
    tr, det = dynmat.trace_det(L)
    root = sp.sqrt(dynmat.discriminant(L))
    w_minus, w_plus = _stable_pair(tr, det, root)
    # U_-: the paper's (-Lxy, Lxx - w) or the parallel (Lyy - w, -Lxy), whichever is larger (sign
    # aligned); a multiple of the identity (to rounding) gives U_- = (1, 0). U_+ is U_- turned by 90
    # degrees, so the pair is orthonormal everywhere.
    wsym = sp.Symbol("wm", real=True)
    um = _vec2(L, wsym)
    doc_in = """
Parameters
----------
Lxx, Lxy, Lyy : float or ndarray
    Entries of a symmetric 2x2 matrix (e.g. Lambda(k)); arrays broadcast.
"""
    return [
        KernelSpec("omega2_pm", [Lxx, Lxy, Lyy], [("omega2_minus", w_minus), ("omega2_plus", w_plus)],
                   doc="Stable eigenvalues 2 det/(tr + sqrt(disc)) and (tr + sqrt(disc))/2 (eqmain:eigenvalue).\n"
                   "For tr < 0 the roles swap so that neither cancels.\n"
                   + doc_in + "\nReturns\n-------\nomega2_minus, omega2_plus : float or ndarray\n"),
        KernelSpec("eigvec_pm", [Lxx, Lxy, Lyy],
                   [("Umx", um[0]), ("Umy", um[1]), ("Upx", -um[1]), ("Upy", um[0])], stages=[[(wsym, w_minus)]],
                   doc="Unit eigenvectors (eqmain:eigenvector) with the degenerate branch.\n" + doc_in
                   + "\nReturns\n-------\nUmx, Umy, Upx, Upy : float or ndarray\n"),
    ]


def _sym3():
    xx, yy, zz, xy, yz, xz = A3
    return sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def _det3(M):
    return (M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] ** 2) - M[0, 1] * (M[0, 1] * M[2, 2] - M[1, 2] * M[0, 2])
            + M[0, 2] * (M[0, 1] * M[1, 2] - M[1, 1] * M[0, 2]))


def _nullvec(M):
    """Unit vector of the largest cross product of two rows of ``M`` (its null vector), else (1, 0, 0)."""
    rows = [M.row(i) for i in range(3)]
    cands = [rows[0].cross(rows[1]), rows[0].cross(rows[2]), rows[1].cross(rows[2])]
    norms = [c.dot(c) for c in cands]
    out = []
    for i in range(3):
        out.append(sp.Piecewise(
            (cands[0][i] / sp.sqrt(norms[0]), (norms[0] >= norms[1]) & (norms[0] >= norms[2]) & (norms[0] > 0)),
            (cands[1][i] / sp.sqrt(norms[1]), (norms[1] >= norms[2]) & (norms[1] > 0)),
            (cands[2][i] / sp.sqrt(norms[2]), norms[2] > 0),
            ((1 if i == 0 else 0), True)))
    return out


_T = sp.symbols("t1 t2 t3", real=True)  # closed-form eigenvalues (stage 1)
_ISO = sp.Symbol("iso", real=True)  # the isolated eigenvalue (stage 2)
_V = sp.symbols("vx vy vz", real=True)  # its unit eigenvector (stage 3)
_RAW = sp.symbols("rx ry rz", real=True)  # a vector perpendicular to it (stage 4)
_P = sp.symbols("px py pz", real=True)  # ... normalised (stage 5)
_M2 = sp.symbols("Mpp Mpq Mqq", real=True)  # A restricted to the complement (stage 6)
_LH = sp.symbols("lo hi", real=True)  # its eigenvalues (stage 7)


def _eig3_stages():
    """Stages of the 3x3 solver and the symbolic eigenvalues/vectors they lead to.

    How it works: the trigonometric closed form (stage 1) gives each eigenvalue
    to a few ulps of the largest, except that two *close* eigenvalues lose
    accuracy through acos near +-1. So only the isolated one (the end of the
    spectrum with the larger gap) is taken from it (stage 2); its eigenvector is
    a cross product of rows of A - lambda I (stage 3), A is restricted to the
    plane perpendicular to it (stages 4-6), and the remaining pair comes from
    the stable 2x2 formula. All three then carry errors of a few ulps of the
    largest, like LAPACK's.
    """
    A = _sym3()
    xx, yy, zz, xy, yz, xz = A3
    q = (xx + yy + zz) / 3
    Bm = A - q * sp.eye(3)
    p = sp.sqrt((Bm[0, 0] ** 2 + Bm[1, 1] ** 2 + Bm[2, 2] ** 2 + 2 * (xy**2 + yz**2 + xz**2)) / 6)
    rr = Clip(SafeDiv(_det3(Bm), 2 * p**3))
    phi = sp.acos(rr) / 3
    t3 = q + 2 * p * sp.cos(phi)
    t1 = q + 2 * p * sp.cos(phi + 2 * sp.pi / 3)
    t2 = 3 * q - t1 - t3
    top = (_T[2] - _T[1]) >= (_T[1] - _T[0])
    iso = sp.Piecewise((_T[2], top), (_T[0], True))
    v = _nullvec(A - _ISO * sp.eye(3))
    # the axis least aligned with v, crossed with v, gives a well-conditioned perpendicular
    ax, ay, az = (sp.Abs(c) for c in _V)
    ex = (ax <= ay) & (ax <= az)
    ey = (ay <= az)
    cx = [0, _V[2], -_V[1]]  # v x e_x
    cy = [-_V[2], 0, _V[0]]  # v x e_y
    cz = [_V[1], -_V[0], 0]  # v x e_z
    raw = [sp.Piecewise((cx[i], ex), (cy[i], ey), (cz[i], True)) for i in range(3)]
    nraw = sp.sqrt(sum(c**2 for c in _RAW))
    pvec = [sp.Piecewise((c / nraw, nraw > 0), ((0, 1, 0)[i], True)) for i, c in enumerate(_RAW)]
    Pv = sp.Matrix(_P)
    Vv = sp.Matrix(_V)
    Qv = Vv.cross(Pv)
    M = sp.Matrix([[(Pv.T * A * Pv)[0], (Pv.T * A * Qv)[0]], [(Qv.T * A * Pv)[0], (Qv.T * A * Qv)[0]]])
    stages = [list(zip(_T, (t1, t2, t3))), [(_ISO, iso)], list(zip(_V, v)), list(zip(_RAW, raw)), list(zip(_P, pvec)),
              list(zip(_M2, (M[0, 0], M[0, 1], M[1, 1])))]
    M2 = sp.Matrix([[_M2[0], _M2[1]], [_M2[1], _M2[2]]])
    tr2, det2 = dynmat.trace_det(M2)
    stages.append(list(zip(_LH, _stable_pair(tr2, det2, sp.sqrt(dynmat.discriminant(M2))))))
    lo, hi = _LH
    vals = [sp.Piecewise((lo, top), (_ISO, True)), sp.Piecewise((hi, top), (lo, True)),
            sp.Piecewise((_ISO, top), (hi, True))]
    return stages, vals, top, (lo, hi), M2, Pv, Qv, Vv


def eig3x3_specs():
    """Eigenvalues (ascending) and unit eigenvectors of a symmetric 3x3 matrix."""
    stages, vals, top, (lo, hi), M2, Pv, Qv, Vv = _eig3_stages()
    doc_in = """
Parameters
----------
Axx, Ayy, Azz, Axy, Ayz, Axz : float or ndarray
    Entries of a symmetric 3x3 matrix (e.g. Lambda(k)); arrays broadcast.
"""
    ulo = _vec2(M2, lo)
    uhi = [-ulo[1], ulo[0]]
    wlo = [ulo[0] * Pv[i] + ulo[1] * Qv[i] for i in range(3)]
    whi = [uhi[0] * Pv[i] + uhi[1] * Qv[i] for i in range(3)]
    vecs = []
    for j in range(3):  # columns ordered as the eigenvalues
        for i in range(3):
            choice = {0: (wlo[i], Vv[i]), 1: (whi[i], wlo[i]), 2: (Vv[i], whi[i])}[j]
            vecs.append((f"v{j + 1}{'xyz'[i]}", sp.Piecewise((choice[0], top), (choice[1], True))))
    how = _eig3_stages.__doc__.split("How it works:")[1].strip().replace("\n    ", "\n")
    t1 = stages[0][0][1]
    return [
        KernelSpec("lmin3_screen", list(A3), [("l1", t1)], mpmath=False,
                   doc="The smallest eigenvalue of a symmetric 3x3 matrix from the trigonometric form alone (stage 1).\n\n"
                   "For screening many matrices (a direction grid, a zone grid): its absolute error is a few ulps of\n"
                   "the largest eigenvalue, except where the two lowest nearly coincide, where acos near -1 costs\n"
                   "about sqrt(eps) of the spread of the spectrum. Decisions use ``eigvals3``/``eigh3``.\n"
                   + doc_in + "\nReturns\n-------\nl1 : float or ndarray\n"),
        KernelSpec("eigvals3", list(A3), [("l1", vals[0]), ("l2", vals[1]), ("l3", vals[2])], stages=stages,
                   doc="Eigenvalues l1 <= l2 <= l3 of a symmetric 3x3 matrix.\n\nHow it works: " + how + "\n"
                   + doc_in + "\nReturns\n-------\nl1, l2, l3 : float or ndarray\n"),
        KernelSpec("eigh3", list(A3), [("l1", vals[0]), ("l2", vals[1]), ("l3", vals[2])] + vecs, stages=stages,
                   doc="Eigenvalues l1 <= l2 <= l3 and unit eigenvectors (v1x, v1y, v1z for l1, ...).\n"
                   + doc_in + "\nReturns\n-------\nl1, l2, l3, v1x, v1y, v1z, v2x, ..., v3z : float or ndarray\n"),
    ]


def vdos_law_specs():
    """D(omega) ~ C omega^p at the yield point (:mod:`yieldphonon.symbolic.vdos_law`): C in 2D and 3D."""
    from yieldphonon.symbolic.vdos_law import law_symbols, vdos_law

    out = []
    for d in (2, 3):
        C, p = vdos_law(d)
        kap, B, V, _ = law_symbols(d)
        names = ", ".join(str(k) for k in kap)
        Cn = C.replace(sp.gamma, lambda x: sp.Float(sp.gamma(x).evalf(30), 30))  # Gamma(1/4) etc. as constants
        out.append(KernelSpec(f"prefactor_{d}d", [*kap, B, V], [("C", Cn)], mpmath=True, doc=f"""C of D(omega) ~ C omega^({p}) at gamma_c in {d}D (eqmain:analytical_vdos in 2D).

C = {sp.sstr(C)}

Parameters
----------
{names} : float
    Principal curvatures of Omega_2(u) on the unit sphere at u_c (d_theta^2 Omega_2 in 2D).
B : float
    Omega_4(u_c).
V : float
    Volume (2D: area times depth) per particle.

Returns
-------
C : float
"""))
    return out
