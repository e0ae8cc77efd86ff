r"""The phonopy bridge: a :class:`phonopy.Phonopy` of the sheared crystal with the exact force constants.

The dynamical matrix over the bond pairs +-R of a model (eqmain:eigenvalue_equation, m = 1),

    Lambda(k) = sum_pairs 4 sin^2(k.R / 2) K_R = Phi(0) + sum_{R != 0} Phi(R) e^{i k.R},

is the lattice Fourier sum of the force constants of a Bravais crystal (one atom per primitive cell)

    Phi(R) = -K_R  (R != 0, both signs),     Phi(0) = sum_{+-R} K_R = 2 sum_pairs K_R  (acoustic sum rule).

phonopy's D(q) = sum_j Phi(0, j) exp(2 pi i q.x_j) / m runs over the atoms j of its supercell, x_j the
shortest image of atom j in primitive coordinates, q reduced: k.R = 2 pi q.n for R = n P (rows of P: the
lab-frame primitive vectors at gamma), q = P k / (2 pi) (:func:`reduced_q`). Phi is even in R (the sign of
the exponent does not matter); D(q) = Lambda(k) entry by entry to 2e-15 (tests).

Units: lengths in d (phonopy reads angstrom), mass 1 (AMU), force constants in the units of
``yieldphonon.omega2`` (eV/angstrom^2). phonopy's frequency is f = factor sign(e) sqrt(|e|) for the
eigenvalues e of D; with ``unit_conversion_factor`` = :data:`FACTOR` = 1, e = omega^2 and

    sign(f) f^2 = yieldphonon.omega2(model, k, gamma)      (f is the angular frequency omega: no 2 pi),

f < 0 an unstable mode (:func:`yieldphonon.numeric.spectrum.frequency`). phonopy labels f "THz"; its
thermal properties (THz and eV assumed) mean nothing here.

2D models are a slab: primitive cell (s_1, 0), (s_2, 0), (0, 0, c), c = max(:data:`SLAB_HEIGHT`, 4 max |R|),
every out-of-plane force constant zero. Of phonopy's three branches the two in-plane ones equal
``yp.omega2`` (k = (k_x, k_y, 0)); the out-of-plane one (polarisation z) is exactly 0 at every q (sorted,
it is the lowest, or between the two past yield). In the tetrahedron DOS it is a delta at 0 that only a
frequency sample exactly at 0 sees (the DOS integrates to 2); a smearing DOS shows it with weight 1.

How it works
------------
1. The strain (:func:`~yieldphonon.numeric.strain.resolve_strain`), the blocks K_R of the interacting
   bonds (K_R != 0) at it.
2. The supercell S (rows: supercell vectors in primitive coordinates; phonopy's ``supercell_matrix`` is
   S^T), its size checked before anything is allocated. Default: the smallest N I whose Wigner-Seitz cell
   holds every interacting +-R strictly inside (by :data:`MARGIN`): each R alone on its atom.
3. ``Phonopy(unitcell, S^T, primitive_matrix="P", is_symmetry=False)``: "P" keeps the sheared cell ("auto"
   would standardise it); no symmetry, since at small shear spglib finds that of the unsheared cell
   within its tolerance (point group 1; time reversal omega(q) = omega(-q) stays exact).
4. Each supercell atom's lattice vector modulo S (exact integers), Phi(0, j) = -sum of K_R over the R on
   atom j, Phi(0, 0) by the sum rule; compact force constants, shape (1, n_atoms, 3, 3).
5. D(q) = Lambda(k) at every k iff phonopy's shortest images of each atom holding interacting R are
   exactly those R, of equal K (it weights m equidistant images by 1/m: R and -R on one atom, 2R a
   superlattice vector, is such a pair), and no R is on the origin; else ParameterError naming
   ``supercell`` (a folded supercell is exact only at its commensurate k-points).
"""

from __future__ import annotations

import itertools

import numpy as np

from yieldphonon.errors import ParameterError, check_finite, check_int, check_real

__all__ = ["FACTOR", "MARGIN", "MAX_ATOMS", "SLAB_HEIGHT", "default_supercell", "reduced_q", "to_phonopy"]

FACTOR = 1.0
"""phonopy's ``unit_conversion_factor``: its frequencies f satisfy sign(f) f^2 = omega^2 exactly."""
MAX_ATOMS = 50_000
"""Largest supercell (atoms = |det S|) built (compact force constants: 72 bytes per atom; the yaml ~100)."""
MARGIN = 1e-3
"""Default supercell: each interacting bond is shorter than its other images by this much (units d)."""
SLAB_HEIGHT = 10.0
"""2D models: least height c of the slab's third lattice vector (units d)."""
SYMPREC = 1e-5
"""phonopy's tolerance (its default): images of equal length within it count as equivalent."""


# ----------------------------------------------------------------------------- strain and bonds
def _strain(model, gamma, dgamma):
    from yieldphonon.model.model import check_model
    from yieldphonon.numeric.strain import resolve_strain

    model = check_model(model)
    gamma = None if gamma is None else check_real("gamma", gamma)
    dgamma = None if dgamma is None else check_real("dgamma", dgamma)
    return model, resolve_strain(model, gamma, dgamma)


def _bonds(model, gamma):
    """(n (nb, d) int, R (nb, d), K (nb, d, d)) of the interacting bond pairs (K_R != 0) at ``gamma``."""
    from yieldphonon.numeric.dynmat import state
    from yieldphonon.numeric.geometry import bond_arrays

    st = state(bond_arrays(model), float(gamma))
    on = np.any(st.K != 0, axis=(1, 2))
    return np.asarray(model.bonds.n, dtype=np.int64)[on], st.R[on], st.K[on]


# ----------------------------------------------------------------------------- the supercell
def _pad3(S) -> np.ndarray:
    S3 = np.eye(3, dtype=np.int64)
    S3[:len(S), :len(S)] = S
    return S3


def _adjugate(S3) -> tuple[int, np.ndarray]:
    """(det S, det(S) S^{-1}) of an integer 3 x 3 matrix, exactly (int64: |entries| <= MAX_ATOMS)."""
    A = np.array([np.cross(S3[1], S3[2]), np.cross(S3[2], S3[0]), np.cross(S3[0], S3[1])]).T
    return int(S3[0] @ A[:, 0]), A


def _parse_supercell(supercell, dim) -> np.ndarray:
    """S (dim, dim) int64 with det S > 0 and at most :data:`MAX_ATOMS` atoms, checked before allocating."""
    name, top = "supercell", MAX_ATOMS
    forms = f"must be an int, {dim} ints or a {dim} x {dim} integer matrix (2D models: the in-plane supercell)"
    if isinstance(supercell, (str, bytes)):
        raise ParameterError(name, f"{forms}, got {supercell!r}")
    try:
        arr = np.asarray(supercell, dtype=object)
    except (TypeError, ValueError):
        raise ParameterError(name, forms) from None
    if arr.ndim == 0:
        S = np.eye(dim, dtype=np.int64) * check_int(name, supercell, minimum=1, maximum=top)
    elif arr.shape == (dim,):
        S = np.diag([check_int(name, x, minimum=1, maximum=top) for x in arr]).astype(np.int64)
    elif arr.shape == (dim, dim):
        S = np.array([[check_int(name, x, minimum=-top, maximum=top) for x in row] for row in arr], dtype=np.int64)
    else:
        raise ParameterError(name, f"{forms}, got shape {arr.shape}")
    det = _adjugate(_pad3(S))[0]
    if det == 0:
        raise ParameterError(name, f"is singular (det = 0): {S.tolist()}")
    if abs(det) > MAX_ATOMS:
        raise ParameterError(name, f"{abs(det)} atoms exceeds the limit {MAX_ATOMS} (force constants are exact "
                                   "for the smallest supercell that holds the bond set: see default_supercell)")
    if det < 0:  # the same superlattice, right-handed (phonopy wants det > 0)
        S[0] = -S[0]
    return S


def _fits(P, S, R) -> bool:
    """Whether every bond R (m, d) (and -R) is shorter than all its other images R + L, L in the lattice of
    S P, by :data:`MARGIN` (strictly inside the supercell's Wigner-Seitz cell)."""
    if len(R) == 0:
        return True
    H = S @ P
    r = np.linalg.norm(R, axis=1)
    reach = 2 * r.max() + MARGIN
    bound = np.floor(reach * np.linalg.norm(np.linalg.inv(H), axis=0)).astype(int)  # |c_i| <= |L| |H^-1 e_i|
    if np.prod(2 * bound + 1) > 10**6:
        return False
    c = np.array(list(itertools.product(*[range(-b, b + 1) for b in bound])), dtype=float)
    L = c @ H
    L2 = np.einsum("li,li->l", L, L)
    L = L[(L2 > 0) & (L2 < reach**2)]
    if len(L) == 0:
        return True
    gain = np.einsum("li,li->l", L, L)[None, :] - 2 * np.abs(R @ L.T)  # |R -+ L|^2 - |R|^2, the worse sign
    return bool(np.all(gain > 2 * r[:, None] * MARGIN + MARGIN**2))


def default_supercell(model, gamma=None, *, dgamma=None) -> np.ndarray:
    """The smallest S = N I (N >= 2) whose Wigner-Seitz cell holds every interacting bond at the strain.

    Parameters
    ----------
    model : Model
    gamma, dgamma : float, optional
        The strain (exactly one; as :func:`to_phonopy`).

    Returns
    -------
    ndarray of int, shape (dim, dim)
        Rows: supercell vectors in primitive coordinates (2D: in-plane).
    """
    model, strain = _strain(model, gamma, dgamma)
    return _default(model, strain.gamma, _bonds(model, strain.gamma)[1])


def _default(model, gamma, R) -> np.ndarray:
    P = model.primitive_vectors(gamma)
    d = model.dim
    for N in range(2, round(MAX_ATOMS ** (1 / d)) + 1):
        S = N * np.eye(d, dtype=np.int64)
        if _fits(P, S, R):
            return S
    raise ParameterError("supercell", f"no N^{d} supercell of at most {MAX_ATOMS} atoms holds the bond set "
                                      f"(longest interacting bond {np.linalg.norm(R, axis=1).max():.6g} d)")


# ----------------------------------------------------------------------------- phonopy
def _embed(model, gamma, n, K):
    """(P3 (3, 3) primitive cell, n3 (m, 3), K3 (m, 3, 3)): 3D as is, 2D as a slab."""
    P = model.primitive_vectors(gamma)
    if model.dim == 3:
        return P, n, K
    r = np.linalg.norm(np.asarray(n, dtype=float) @ P, axis=1)
    P3 = np.diag([0.0, 0.0, max(SLAB_HEIGHT, 4.0 * r.max(initial=0.0))])
    P3[:2, :2] = P
    K3 = np.zeros((len(K), 3, 3))
    K3[:, :2, :2] = K
    return P3, np.pad(n, ((0, 0), (0, 1))), K3


def _images(svecs, multi, j) -> np.ndarray:
    """phonopy's shortest images (m, 3) of supercell atom j from atom 0 (primitive coordinates)."""
    if multi.ndim == 3:  # dense: svecs (total, 3), multi (n_super, n_prim, [count, address])
        m, a = multi[j, 0]
        return svecs[a:a + m]
    return svecs[j, 0, :multi[j, 0]]  # sparse: (n_super, n_prim, 27, 3)


def _phonopy(model, gamma, S, strict=True):
    """The Phonopy of ``model`` at ``gamma`` on the supercell S (dim, dim) with folded force constants."""
    from phonopy import Phonopy
    from phonopy.structure.atoms import PhonopyAtoms

    n, _, K = _bonds(model, gamma)
    P3, n3, K3 = _embed(model, gamma, n, K)
    S3 = _pad3(S)
    unit = PhonopyAtoms(symbols=["H"], cell=P3, scaled_positions=[[0.0, 0.0, 0.0]], masses=[1.0])
    ph = Phonopy(unit, supercell_matrix=S3.T, primitive_matrix="P", is_symmetry=False, symprec=SYMPREC)
    ph.unit_conversion_factor = FACTOR

    # each supercell atom's lattice vector, and its class modulo S (exact: det S^-1 is integral)
    x = np.asarray(ph.supercell.scaled_positions) @ S3
    sites = np.rint(x).astype(np.int64)
    if np.abs(x - sites).max() > 1e-6:
        raise RuntimeError("phonopy's supercell atoms are not on the lattice (internal error)")
    det, adj = _adjugate(S3)
    atoms = {tuple((m @ adj) % det): j for j, m in enumerate(sites)}
    if len(atoms) != len(sites):
        raise RuntimeError("phonopy's supercell has two atoms on one site (internal error)")

    fc = np.zeros((1, len(sites), 3, 3))
    origin = atoms[(0, 0, 0)]
    fc[0, origin] = 2 * K3.sum(axis=0)
    classes = {}  # atom -> the interacting lattice vectors on it and their blocks
    for b in range(len(n3)):
        for s in (1, -1):
            j = atoms[tuple((s * n3[b] @ adj) % det)]
            fc[0, j] -= K3[b]
            classes.setdefault(j, []).append((s * n3[b], b))
    ph.force_constants = fc
    if strict:
        _check_images(ph, S, classes, origin, K3, model.dim)
    return ph


def _check_images(ph, S, classes, origin, K3, dim):
    """ParameterError unless phonopy's D(k) is Lambda(k) at every k (module notes, step 5)."""
    svecs, multi = ph.primitive.get_smallest_vectors()
    for j, members in classes.items():
        vecs = [tuple(int(x) for x in v) for v, _ in members]
        img = _images(svecs, multi, j)
        on_lattice = np.abs(img - np.rint(img)).max() <= 1e-8
        same = on_lattice and sorted(vecs) == sorted(tuple(int(x) for x in v) for v in np.rint(img))
        equal = all(np.array_equal(K3[b], K3[members[0][1]]) for _, b in members)
        if j == origin or not (same and equal):
            what = ("folds onto the origin" if j == origin else
                    "shares its supercell atom with another bond of a different K_R" if same else
                    f"is not phonopy's image of its supercell atom ({len(img)} image(s) found)")
            raise ParameterError("supercell", f"{S.tolist()} is too small for the bond set: the bond at "
                                              f"n = {list(vecs[0][:dim])} {what}, so phonopy's D(k) would equal "
                                              "Lambda(k) only at the supercell's commensurate k; give a larger "
                                              "supercell, or None for default_supercell")


def _resolve(model, gamma, dgamma, supercell):
    model, strain = _strain(model, gamma, dgamma)
    if supercell is None:
        S = _default(model, strain.gamma, _bonds(model, strain.gamma)[1])
    else:
        S = _parse_supercell(supercell, model.dim)
    return model, strain, S


def to_phonopy(model, gamma=None, *, dgamma=None, supercell=None):
    """A :class:`phonopy.Phonopy` of the sheared crystal with its exact analytic force constants.

    phonopy's dynamical matrix equals Lambda(k) (eqmain:eigenvalue_equation) at every wave vector, so that
    its frequencies f at q = :func:`reduced_q` (phonon, k) satisfy sign(f) f^2 = ``yp.omega2(model, k, gamma)``
    (module notes: conventions, units, the 2D slab).

    Parameters
    ----------
    model : Model
        Any Bravais model, 2D (embedded as a slab) or 3D.
    gamma : float, optional
        The signed strain.
    dgamma : float, optional
        Delta_gamma > 0 below the continuum yield strain: gamma = gamma_c - s Delta_gamma
        (:func:`~yieldphonon.numeric.strain.resolve_strain`). Exactly one of ``gamma`` and ``dgamma``.
    supercell : int, sequence of dim ints or integer (dim, dim) matrix, optional
        S, rows: supercell vectors in primitive coordinates (2D: in-plane; the slab adds one cell along z).
        Default :func:`default_supercell`. Refused (ParameterError) if phonopy's D(k) would not be Lambda(k)
        at every k (module notes, step 5) or if larger than :data:`MAX_ATOMS` atoms.

    Returns
    -------
    phonopy.Phonopy
        One atom of mass 1 in the primitive cell (rows ``phonon.primitive.cell``: the lab-frame primitive
        vectors at gamma, units d; 2D: plus (0, 0, c)); compact force constants, shape (1, n_atoms, 3, 3);
        ``unit_conversion_factor`` = :data:`FACTOR`; no symmetry (point group 1).

    Examples
    --------
    ::

        ph = to_phonopy(yp.Model("fcc", "hertz", h=0.05), dgamma=1e-6)
        ph.run_mesh([16, 16, 16], is_gamma_center=True); ph.run_total_dos()   # D(omega), omega = f
        ph.auto_band_structure()                                         # seekpath's path
    """
    model, strain, S = _resolve(model, gamma, dgamma, supercell)
    return _phonopy(model, strain.gamma, S)


def reduced_q(phonon, k) -> np.ndarray:
    """phonopy's reduced q-points of Cartesian wave vectors ``k``.

    Parameters
    ----------
    phonon : phonopy.Phonopy
        From :func:`to_phonopy` (or :func:`~yieldphonon.interop.phonopy_files.read_phonopy`).
    k : array_like, shape (..., 2) or (..., 3)
        Lab-frame wave vectors, units 1/d, 2 pi included (2D: in-plane, k_z = 0).

    Returns
    -------
    ndarray, shape (..., 3)
        q = P k / (2 pi), P the rows of ``phonon.primitive.cell``: k.R = 2 pi q.n for R = n P.
    """
    check_finite("k", k)
    k = np.asarray(k, dtype=float)
    if k.ndim == 0 or k.shape[-1] not in (2, 3):
        raise ParameterError("k", f"must have a last axis of length 2 or 3 (the wave vector), got shape {k.shape}")
    if k.shape[-1] == 2:
        k = np.concatenate([k, np.zeros(k.shape[:-1] + (1,))], axis=-1)
    return k @ np.asarray(phonon.primitive.cell).T / (2 * np.pi)
