"""The kernels of one potential, built from the symbolic layer in stable forms.

Units d = m = kappa = 1 throughout (kappa is WCA's epsilon). Every kernel takes
``h``, with spacing a = (1 - h) d; for a potential whose default spacing does
not depend on h (WCA) its default h = 1 - a/d is exported as ``DEFAULT_H``.
Wave vectors include 2 pi.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import sympy as sp

from yieldphonon.codegen.functions import Contact, Pos, SafeDiv
from yieldphonon.codegen.generator import Call, KernelSpec
from yieldphonon.symbolic import contact, dynmat, small_k, stress
from yieldphonon.symbolic.potential import Potential
from yieldphonon.symbolic.symbols import UNITS, gamma, kx, ky, r, theta, xi

h = sp.Symbol("h", real=True)
"""The kernels' h: real, not positive (WCA's default h = 1 - a/d is negative)."""

Lxx, Lxy, Lyy = sp.symbols("Lxx Lxy Lyy", real=True)
S3 = sp.sqrt(3)

_SOURCES = ["symbolic/potential.py", "symbolic/lattice.py", "symbolic/contact.py", "symbolic/dynmat.py",
            "symbolic/stress.py", "symbolic/small_k.py", "symbolic/symbols.py",
            "codegen/kernels.py", "codegen/generator.py", "codegen/printer.py", "codegen/functions.py"]


def source_hash(potential: Potential, extra=()) -> str:
    """sha256 over the potential's definition and the derivation's source files."""
    root = Path(__file__).resolve().parents[1]
    hsh = hashlib.sha256(potential.source_hash().encode())
    for rel in [*_SOURCES, *extra]:
        hsh.update(rel.encode())
        hsh.update((root / rel).read_bytes())
    return hsh.hexdigest()


def uses_overlap(potential: Potential) -> bool:
    """Contact potentials (power laws) are written in the overlap xi = d - r."""
    return potential.exponent is not None


class Bond:
    """Stable pieces of bond q' (1, 2, 3) of the sheared lattice (d = 1).

    Attributes: ``e`` (R / a as a 2-vector), ``w`` = s^2 - 1, ``s`` = |R|/a,
    ``length`` |R|, ``vec`` R, ``nu``, ``dphi``, ``ddphi``, ``switch``,
    ``gap`` (xi = d - R for contacts, r_c - R otherwise).
    """

    def __init__(self, q: int, potential: Potential):
        phi = q * sp.pi / 3
        a = 1 - h
        ex = sp.cos(phi) + gamma * sp.sin(phi)
        ey = sp.sin(phi)
        self.e = sp.Matrix([ex, ey])
        self.w = sp.nsimplify(sp.expand(ex**2 + ey**2 - 1))
        self.s = sp.sqrt(1 + self.w)
        self.length = a * self.s
        self.vec = a * self.e
        self.nu = self.e / self.s
        pot_d = potential.dphi.subs(UNITS)
        pot_dd = potential.ddphi.subs(UNITS)
        rc = potential.cutoff.subs(UNITS)
        if uses_overlap(potential):
            if sp.simplify(rc - 1) != 0:
                raise ValueError("overlap form needs cutoff d")
            # xi = 1 - (1 - h) s = h s - (s - 1), s - 1 = w / (s + 1): no cancellation
            gap = h if self.w == 0 else h * self.s - self.w / (self.s + 1)
            xip = Pos(gap)
            self.dphi = potential.in_overlap(potential.dphi).subs(UNITS).subs(xi, xip)
            self.ddphi = potential.in_overlap(potential.ddphi).subs(UNITS).subs(xi, xip)
        else:
            gap = rc - self.length
            r_eval = rc - Pos(gap)  # min(R, r_c): finite beyond the cutoff
            self.dphi = pot_d.subs(r, r_eval)
            self.ddphi = pot_dd.subs(r, r_eval)
        self.gap = gap
        self.switch = Contact(gap)

    def block(self):
        """K_{0q'} (eqmain:Kpq) with the contact switch."""
        return contact.bond_block_from_derivatives(self.nu, self.length, self.dphi, self.ddphi) * self.switch


def bonds(potential):
    """The three symmetry-independent bonds."""
    return [Bond(q, potential) for q in range(3)]


def _block_symbols():
    """Symbols K{q}{ab} for the outputs of the ``bond_blocks`` kernel, q = 1..3."""
    return [{ab: sp.Symbol(f"K{q + 1}{ab}", real=True) for ab in ("xx", "xy", "yy")} for q in range(3)]


def _call_blocks():
    Ks = _block_symbols()
    return Call("bond_blocks", [gamma, h], [K[ab] for K in Ks for ab in ("xx", "xy", "yy")]), Ks


def _lam_stages(potential):
    """Stages computing Lambda(k): bond blocks (a call), phase factors, entries.

    Returns (stages, L) with L the 2x2 matrix of the entry symbols.
    """
    call, Ks = _call_blocks()
    stage_f = []
    for q, b in enumerate(bonds(potential)):
        phase = kx * b.vec[0] + ky * b.vec[1]
        stage_f.append((sp.Symbol(f"f{q + 1}", real=True), 4 * sp.sin(phase / 2) ** 2))  # (2/m)(1 - cos x)
    f = [s for s, _ in stage_f]
    stage_L = [(sym, sum(fq * K[ab] for fq, K in zip(f, Ks))) for sym, ab in ((Lxx, "xx"), (Lxy, "xy"), (Lyy, "yy"))]
    return [call, stage_f, stage_L], sp.Matrix([[Lxx, Lxy], [Lxy, Lyy]])


def _eig_exprs(L):
    """Stable omega_-^2, omega_+^2 and the branch-safe eigenvectors of a symmetric 2x2 L."""
    tr, det = dynmat.trace_det(L)
    root = sp.sqrt(dynmat.discriminant(L))
    big = tr + root
    w_minus = SafeDiv(2 * det, big)  # 0 where big = 0: Lambda = 0, the k = 0 mode
    w_plus = big / 2
    # U_-: the paper's (-Lxy, Lxx - w) or the parallel (Lyy - w, -Lxy), whichever is
    # larger (sign aligned); degenerate Lambda (a multiple of the identity to
    # rounding, e.g. the zone corners at gamma = 0): U_- = (1, 0). U_+ is U_-
    # rotated by 90 degrees, so the pair is orthonormal to rounding everywhere.
    # The branch-free 2 det/(tr + root) is used: at k = 0 it is NaN, every
    # comparison is False and the default branch is taken.
    w = 2 * det / big
    v1, v2 = dynmat.eigenvector(L, w)
    n1 = v1.dot(v1)
    n2 = v2.dot(v2)
    sgn = sp.Piecewise((-1, v1.dot(v2) < 0), (1, True))
    degenerate = root <= sp.Float(1e-13) * sp.Abs(tr)
    um = []
    for i, default in enumerate((1, 0)):
        um.append(
            sp.Piecewise(
                (default, degenerate),
                (v1[i] / sp.sqrt(n1), (n1 >= n2) & (n1 > 0)),
                (sgn * v2[i] / sp.sqrt(n2), n2 > 0),
                (default, True),
            )
        )
    vecs = [um, [-um[1], um[0]]]
    return w_minus, w_plus, vecs


_K_DOC = """
Parameters
----------
kx, ky : float or ndarray
    Wave vector (2 pi included), units 1/d; arrays broadcast.
gamma : float or ndarray
    Shear strain.
h : float or ndarray
    Overlap parameter; spacing a = (1 - h) d.
"""


def kernel_specs(potential: Potential):
    """All kernels of ``potential`` (see the module docstring for units)."""
    B = bonds(potential)
    specs = []
    # pair potential
    pot_e = potential.energy.subs(UNITS)
    rc = potential.cutoff.subs(UNITS)
    gap_r = rc - r
    if uses_overlap(potential):
        fr = [potential.in_overlap(e).subs(UNITS).subs(xi, Pos(gap_r)) for e in (potential.energy, potential.dphi, potential.ddphi)]
    else:
        r_eval = rc - Pos(gap_r)
        fr = [e.subs(UNITS).subs(r, r_eval) for e in (potential.energy, potential.dphi, potential.ddphi)]
    fr = [f * Contact(gap_r) for f in fr]
    del pot_e
    specs.append(KernelSpec(
        "pair", [r], [("phi", fr[0]), ("dphi", fr[1]), ("ddphi", fr[2])],
        doc="""phi(r), phi'(r), phi''(r) of the pair potential (zero beyond the cutoff).

Parameters
----------
r : float or ndarray
    Pair distance, units d.

Returns
-------
phi, dphi, ddphi : float or ndarray
    Units kappa d^{alpha+1}, kappa d^alpha, kappa d^{alpha-1} (power law).
"""))
    specs.append(KernelSpec(
        "gaps", [gamma, h], [(f"gap{q + 1}", b.gap) for q, b in enumerate(B)],
        doc="""Contact gaps of bonds q' = 1, 2, 3: xi = d - R (contacts) or r_c - R.

A bond interacts where its gap is > 0. Computed as h s - (s^2 - 1)/(s + 1)
(s = |R|/a), accurate when the bond nearly opens.

Parameters
----------
gamma, h : float or ndarray

Returns
-------
gap1, gap2, gap3 : float or ndarray
    Units d.
"""))
    blk = []
    for q, b in enumerate(B):
        K = b.block()
        blk += [(f"K{q + 1}xx", K[0, 0]), (f"K{q + 1}xy", K[0, 1]), (f"K{q + 1}yy", K[1, 1])]
    specs.append(KernelSpec(
        "bond_blocks", [gamma, h], blk,
        doc="""Bond blocks K_{0q'} (eqmain:Kpq) of the bonds q' = 1, 2, 3.

Parameters
----------
gamma, h : float or ndarray

Returns
-------
K1xx, K1xy, K1yy, K2xx, ..., K3yy : float or ndarray
    Units kappa d^{alpha-1}; zero for an open bond.
"""))
    lam_stages, L = _lam_stages(potential)
    lam_call = Call("lam", [kx, ky, gamma, h], [Lxx, Lxy, Lyy])
    specs.append(KernelSpec(
        "lam", [kx, ky, gamma, h], [(sym.name, e) for sym, e in lam_stages[2]], stages=lam_stages[:2],
        doc="""Entries of Lambda(k) (eqmain:eigenvalue_equation), 1 - cos x as 2 sin^2(x/2).
""" + _K_DOC + """
Returns
-------
Lxx, Lxy, Lyy : float or ndarray
    Units kappa d^{alpha-1} / m.
"""))
    wm, wp, vecs = _eig_exprs(L)
    specs.append(KernelSpec(
        "omega2", [kx, ky, gamma, h], [("omega2_minus", wm), ("omega2_plus", wp)], stages=[lam_call],
        doc="""omega_-^2 and omega_+^2 (eqmain:eigenvalue) in the stable form.

omega_-^2 = 2 det / (tr + sqrt(disc)), omega_+^2 = (tr + sqrt(disc)) / 2 with
disc = (Lxx - Lyy)^2 + 4 Lxy^2; negative omega_-^2 (past yield) is returned as is.
""" + _K_DOC + """
Returns
-------
omega2_minus, omega2_plus : float or ndarray
    Units kappa d^{alpha-1} / m.
"""))
    specs.append(KernelSpec(
        "eigvec", [kx, ky, gamma, h],
        [("Umx", vecs[0][0]), ("Umy", vecs[0][1]), ("Upx", vecs[1][0]), ("Upy", vecs[1][1])], stages=[lam_call],
        doc="""Unit eigenvectors U_- and U_+ (eqmain:eigenvector, with a degenerate branch).

U_- is the paper's form (-Lxy, Lxx - omega_-^2) where it is the larger of it
and the parallel (Lyy - omega_-^2, -Lxy) (sign aligned); where Lambda is a
multiple of the identity (to rounding) U_- = (1, 0). U_+ = (-U_-y, U_-x), so the
pair is orthonormal everywhere.
""" + _K_DOC + """
Returns
-------
Umx, Umy, Upx, Upy : float or ndarray
"""))
    sig = stress.stress_from_bonds([(b.vec, b.dphi, b.switch) for b in B], area=S3 * (1 - h) ** 2 / 2, depth=1)
    specs.append(KernelSpec(
        "stress", [gamma, h], [("sxx", sig[0, 0]), ("sxy", sig[0, 1]), ("syy", sig[1, 1])],
        doc="""Virial stress sigma_ab (eqmain:stress), sign convention sigma = -P.

sigma_xy > 0 under positive shear (as LAMMPS's -pxy); the paper's formula taken
literally is -sigma. Out-of-plane depth d.

Parameters
----------
gamma, h : float or ndarray

Returns
-------
sxx, sxy, syy : float or ndarray
    Units kappa d^{alpha-2} (kappa / d^{1/2} for Hertz).
"""))
    # small-k expansion in the polar angle theta
    c2, c4 = small_k.cosine_series_coefficients()
    mu_s = sp.Symbol("mu", real=True)
    L2 = sp.zeros(2, 2)
    L4 = sp.zeros(2, 2)
    for b in B:
        mu = small_k.mu(b.vec, theta)
        L2 += c2.subs(mu_s, mu) * b.block()
        L4 += c4.subs(mu_s, mu) * b.block()
    specs.append(KernelSpec(
        "lam2_lam4", [theta, gamma, h],
        [("L2xx", L2[0, 0]), ("L2xy", L2[0, 1]), ("L2yy", L2[1, 1]), ("L4xx", L4[0, 0]), ("L4xy", L4[0, 1]), ("L4yy", L4[1, 1])],
        doc="""Lambda_2 and Lambda_4 with Lambda ~ Lambda_2 k^2 - Lambda_4 k^4 (eqmain:lambda_expansion).

Parameters
----------
theta : float or ndarray
    Polar angle of k, radians.
gamma, h : float or ndarray

Returns
-------
L2xx, L2xy, L2yy, L4xx, L4xy, L4yy : float or ndarray
    Units kappa d^{alpha+1}/m and kappa d^{alpha+3}/m.
"""))
    O2, O4 = small_k.omega2_omega4(L2, L4)
    specs.append(KernelSpec(
        "omega2_omega4", [theta, gamma, h], [("Omega2", O2), ("Omega4", O4)],
        doc="""Omega_2 and Omega_4 (eqmain:Omega2, eqmain:Omega4): omega_-^2 ~ Omega_2 k^2 + Omega_4 k^4.

Parameters
----------
theta : float or ndarray
    Polar angle of k, radians.
gamma, h : float or ndarray

Returns
-------
Omega2, Omega4 : float or ndarray
"""))
    # Fourier and quartic coefficients of det Lambda_2, and their gamma derivatives
    cth, sth = sp.symbols("c s", real=True)
    A = sp.zeros(2, 2)
    Bm = sp.zeros(2, 2)
    C = sp.zeros(2, 2)
    for b in B:
        a0, ac, as_ = small_k._quadratic_form_to_fourier(c2.subs(mu_s, b.vec[0] * cth + b.vec[1] * sth), cth, sth)
        K = b.block()
        A += a0 * K
        Bm += ac * K
        C += as_ * K
    g = sp.symbols("g0:9")
    gen = [sp.Matrix([[g[3 * n], g[3 * n + 1]], [g[3 * n + 1], g[3 * n + 2]]]) for n in range(3)]
    al = small_k.alphas_from_abc(*gen)
    entries = {g[3 * n + i]: M[ij] for n, M in enumerate((A, Bm, C)) for i, ij in enumerate(((0, 0), (0, 1), (1, 1)))}
    names = ("a0", "a2c", "a2s", "a4c", "a4s")
    al_exprs = [getattr(al, n).xreplace(entries) for n in names]
    d_exprs = [sp.diff(e, gamma) for e in al_exprs]
    specs.append(KernelSpec(
        "alphas", [gamma, h], [(n, e) for n, e in zip(names, al_exprs)] + [(f"d{n}", e) for n, e in zip(names, d_exprs)],
        doc="""Fourier coefficients of det Lambda_2 and their gamma derivatives.

det Lambda_2 = a0 + a2c cos 2t + a2s sin 2t + a4c cos 4t + a4s sin 4t (End Matter);
well conditioned for theta near pi/2, unlike the chi = tan(theta) quartics.

Parameters
----------
gamma, h : float or ndarray

Returns
-------
a0, a2c, a2s, a4c, a4s, da0, da2c, da2s, da4c, da4s : float or ndarray
    Units (kappa d^{alpha+1}/m)^2; d* are d/d gamma.
"""))
    sa = sp.symbols("a0 a2c a2s a4c a4s", real=True)
    num1, num2 = small_k.chi_numerators(small_k.Alphas(*sa))
    rep_a = dict(zip(sa, al_exprs))
    rep_d = dict(zip(sa, d_exprs))
    outs = [(f"ap{i}", num1[i].xreplace(rep_a)) for i in range(5)] + [(f"app{i}", num2[i].xreplace(rep_a)) for i in range(5)]
    outs += [(f"dap{i}", num1[i].xreplace(rep_d)) for i in range(5)] + [(f"dapp{i}", num2[i].xreplace(rep_d)) for i in range(5)]
    specs.append(KernelSpec(
        "quartic", [gamma, h], outs,
        doc="""alpha'_i and alpha''_i (eqmain:lambda_expansion, eqmain:lambda_theta_expansion) and d/d gamma.

The numerators are linear in the Fourier coefficients, so their gamma derivatives
are the same combinations of the derivatives of those.

Parameters
----------
gamma, h : float or ndarray

Returns
-------
ap0..ap4, app0..app4, dap0..dap4, dapp0..dapp4 : float or ndarray
    Index = power of chi = tan(theta).
"""))
    return specs


def eig2x2_specs():
    """Potential-independent kernels: eigen-pairs of a symmetric 2x2 matrix."""
    L = sp.Matrix([[Lxx, Lxy], [Lxy, Lyy]])
    wm, wp, vecs = _eig_exprs(L)
    doc_in = """
Parameters
----------
Lxx, Lxy, Lyy : float or ndarray
    Entries of a symmetric 2x2 matrix (e.g. Lambda(k)); arrays broadcast.
"""
    return [
        KernelSpec("omega2_pm", [Lxx, Lxy, Lyy], [("omega2_minus", wm), ("omega2_plus", wp)],
                   doc="Stable eigenvalues 2 det/(tr + sqrt(disc)) and (tr + sqrt(disc))/2 (eqmain:eigenvalue).\n" + doc_in),
        KernelSpec("eigvec_pm", [Lxx, Lxy, Lyy],
                   [("Umx", vecs[0][0]), ("Umy", vecs[0][1]), ("Upx", vecs[1][0]), ("Upy", vecs[1][1])],
                   doc="Unit eigenvectors (eqmain:eigenvector) with the degenerate branch.\n" + doc_in),
    ]
