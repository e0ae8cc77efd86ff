r"""Dispersion near yielding for any model: maps, angular scans, the soft direction, the collapse (Figs. 3a-c, 4, 5).

Continuum: the lowest branch omega_-(k) (signed: negative = unstable) from the
exact eigenvalues of Lambda(k) at any real k (the N -> infinity limit of the
paper's Figs. 3a-c). Every function takes ``gamma=`` or ``dgamma=`` (a number or
a sequence), resolved by :func:`~yieldphonon.numeric.strain.resolve_strain`;
the realised Delta_gamma is used in every scaled quantity, so the float64
rounding of gamma_c - s Delta_gamma does not bias the collapse.

In 2D the map is the kx-ky plane and the angle is the polar angle theta; in
3D the map is the plane through u_c and the direction of the smallest
principal curvature of Omega_2 at u_c (where the soft valley is widest), and
the angle is measured from u_c in that plane. Units d = m = kappa = 1; k
includes 2 pi.

The collapse (Fig. 4): along u_c, omega_-^2 ~ A Delta_gamma k^2 + B k^4, so
y = omega_- / Delta_gamma against x = k / Delta_gamma^{1/2} falls on
x sqrt(A + B x^2) (:mod:`~yieldphonon.numeric.asymptotics`, A and B exact at the
model's h). For the paper's family the series give the h-scaling
(x h^px, y h^py with px, py from the leading powers: 2 and 11/4 for Hertz,
eqmain:scaled_omega) and two more versions of the curve: the paper's leading
coefficients and two terms of the exact series.

Crystals with a basis (:class:`~yieldphonon.model.BasisModel`): omega_- is the lowest of the n_sites d
branches of the relaxed crystal (:func:`~yieldphonon.numeric.basis.dynmat.omega2` at the relaxed internal
shifts), and u_c, the map plane, theta_c, A and B are those of the relaxed long-wave yield point
(:func:`~yieldphonon.numeric.basis.nearyield.basis_near_yield`: B with the optical-coupling corrections). The
collapse has no h-series (powers (0, 0), the "exact" curve only). D(k) of a basis carries an absolute rounding
error of a few eps |D| on its acoustic branches (the phases between sublattices cancel at small k), so the
collapse needs omega_-^2 >> eps |D|: Delta_gamma of about 1e-6 and above.
"""


from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.errors import NoYieldError, ParameterError, check_finite, check_int
from yieldphonon.model import is_basis_model
from yieldphonon.numeric import series
from yieldphonon.numeric.curves import Angular, SoftLine
from yieldphonon.outputs import Described
from yieldphonon.numeric.asymptotics import near_yield
from yieldphonon.numeric.spectrum import frequency, omega2
from yieldphonon.numeric.strain import resolve_strain, strain_axis
from yieldphonon.numeric.zone import zone_polygon

__all__ = ["DispersionMap", "dispersion_map", "angular", "along_soft_direction", "Collapse", "collapse",
           "map_plane", "strains"]

MAX_MAP = 2001
"""Largest points per axis of a map (4 M wave vectors per strain)."""


def strains(model, gamma=None, dgamma=None, reference="continuum", cells=None,
            names=("gamma", "dgamma")) -> list:  # of Strain
    """A list of :class:`~yieldphonon.numeric.strain.Strain` for scalar-or-sequence ``gamma`` / ``dgamma``."""
    if (gamma is None) == (dgamma is None):
        raise ParameterError(names[0], f"give exactly one of {names[0]} and {names[1]}")
    vals = gamma if gamma is not None else dgamma
    check_finite(names[0] if gamma is not None else names[1], vals)
    seq = np.atleast_1d(np.asarray(vals, dtype=float))
    if seq.size > 100:
        raise ParameterError(names[0] if gamma is not None else names[1], "at most 100 strains per call")
    return [resolve_strain(model, float(v) if gamma is not None else None, float(v) if dgamma is not None else None,
                           reference, cells, names=names) for v in seq]


def map_plane(model) -> np.ndarray:
    """Orthonormal columns (dim, 2) of the map plane (2D: the kx-ky plane; 3D: u_c and the widest valley direction)."""
    if model.dim == 2:
        return np.eye(2)
    ny = _near(model)
    e2 = ny.curvature_directions[:, int(np.argmin(ny.curvatures))]
    return np.stack([ny.u_c, e2], -1)


@dataclass(frozen=True)
class DispersionMap(Described):
    """omega_- on a square grid of a plane of k-space (Fig. 3a).

    Attributes
    ----------
    s1, s2 : ndarray, shape (n,)
        Grid axes along the plane's e_1, e_2 (units 1/d).
    plane : ndarray, shape (dim, 2)
        e_1, e_2 (2D: the kx, ky axes).
    omega_minus : ndarray, shape (n_strain, n, n)
        Signed omega_-, indexed [strain, i2, i1]; nan at k = 0.
    zone : list of ndarray, shape (m, 2)
        The first Brillouin zone's section (exact polygon) per strain.
    strains : list of Strain
    """

    s1: np.ndarray
    s2: np.ndarray
    plane: np.ndarray
    omega_minus: np.ndarray
    zone: list
    strains: list = field(default_factory=list)

    def variables(self, dgammas=None) -> dict:
        """The grid axes s1, s2, the plane (``dim`` x ``two``), omega_- (``strain`` x s2 x s1) and the strains
        (``dgammas``: the Delta_gamma asked for, labels of the strain axis; default the realised ones)."""
        from yieldphonon.outputs import Variable

        return {"s1": Variable(self.s1, ("s1",), "wavenumber", "k along the plane's e_1"),
                "s2": Variable(self.s2, ("s2",), "wavenumber", "k along the plane's e_2"),
                "plane": Variable(self.plane, ("dim", "two"), "1", "orthonormal e_1, e_2 (columns)"),
                "omega_minus": Variable(self.omega_minus, ("strain", "s2", "s1"), "frequency", "signed omega_-"),
                **strain_axis(self.strains, dgammas)}

    def summary(self) -> dict:
        """JSON-ready: the strains, the grid axes, omega_- on the grid and each strain's zone polygon."""
        return {"gamma": [s.gamma for s in self.strains], "s1": self.s1.tolist(), "s2": self.s2.tolist(),
                "omega_minus": self.omega_minus.tolist(), "zone": [z.tolist() for z in self.zone]}

    def text(self, label="") -> str:
        """One line: the grid, the strains and the lowest omega_- of each (the grid itself is in the files)."""
        return (f"map of omega_- ({label}), {len(self.s1)} x {len(self.s2)} points per strain, strains "
                f"{np.round([s.gamma for s in self.strains], 12).tolist()}; min omega_- per strain: "
                f"{[float(np.nanmin(w)) for w in self.omega_minus]} (use --out or --json for the grid)")


@logged
def dispersion_map(model, *, gamma=None, dgamma=None, kmax=None, n=201, reference="continuum",
                   cells=None) -> DispersionMap:
    """omega_-(k) over [-kmax, kmax]^2 in the map plane (Fig. 3a).

    Parameters
    ----------
    kmax : float, optional
        Default 1.25 |b_1| (the first zone and beyond).
    n : int
        Points per axis, 2 ... MAX_MAP.
    """
    n = check_int("n", n, minimum=2, maximum=MAX_MAP)
    sts = strains(model, gamma, dgamma, reference, cells)
    if kmax is None:
        kmax = 1.25 * float(np.linalg.norm(model.reciprocal_vectors(0.0)[0]))
    check_finite("kmax", kmax)
    if not 0 < kmax < 1e6:
        raise ParameterError("kmax", f"must be in (0, 1e6), got {kmax!r}")
    E = map_plane(model)
    ax = np.linspace(-kmax, kmax, n)
    S1, S2 = np.meshgrid(ax, ax, indexing="xy")
    K = S1[..., None] * E[:, 0] + S2[..., None] * E[:, 1]
    out, zones = [], []
    for st in sts:
        w = frequency(_lowest(model, K, st.gamma, st))
        w[(S1 == 0) & (S2 == 0)] = np.nan
        out.append(w)
        zones.append(zone_polygon(model, st.gamma, E))
    return DispersionMap(s1=ax, s2=ax, plane=E, omega_minus=np.array(out), zone=zones, strains=sts)


@logged
def angular(model, *, k=(0.01, 0.1, 1.0), gamma=None, dgamma=None, angles=None, reference="continuum",
            cells=None) -> Angular:
    """omega_- / k against the angle (Fig. 3b): 2D the polar angle theta in (0, pi); 3D the angle from u_c.

    Returns
    -------
    Angular
        ``angle`` (n,) radians; ``k`` (n_k,); ``omega_over_k`` (n_strain, n_k, n);
        ``theta_c`` (2D) or 0 (3D: u_c is angle 0); ``strains`` (also readable by key, ``a["k"]``).
    """
    sts = strains(model, gamma, dgamma, reference, cells)
    kk = np.atleast_1d(np.asarray(check_finite("k", k), dtype=float))
    if np.any(kk <= 0) or kk.size > 1000:
        raise ParameterError("k", "must be > 0 (at most 1000 values)")
    if model.dim == 2:
        ang = np.linspace(0.0, np.pi, 721)[1:-1] if angles is None else np.asarray(angles, dtype=float)
        U = np.stack([np.cos(ang), np.sin(ang)], -1)
        ref = _theta_c(model)
    else:
        ang = np.linspace(-np.pi / 2, np.pi / 2, 361) if angles is None else np.asarray(angles, dtype=float)
        E = map_plane(model)
        U = np.cos(ang)[:, None] * E[:, 0] + np.sin(ang)[:, None] * E[:, 1]
        ref = 0.0
    out = []
    for st in sts:
        K = kk[:, None, None] * U[None, :, :]
        out.append(frequency(_lowest(model, K, st.gamma, st)) / kk[:, None])
    return Angular(angle=ang, k=kk, omega_over_k=np.array(out), theta_c=ref, strains=sts)


@logged
def along_soft_direction(model, *, k=None, gamma=None, dgamma=None, direction=None, reference="continuum", cells=None,
                         precise=False, dps=30) -> SoftLine:
    """omega_- against k along u_c (Fig. 3c).

    Parameters
    ----------
    k : array_like, optional
        Default: 200 values log-spaced from 1e-4 to pi.
    direction : array_like, shape (dim,), optional
        Default u_c.
    precise : bool
        Evaluate with the mpmath path (:func:`~yieldphonon.numeric.precision.omega2_precise`),
        Delta_gamma subtracted in mpmath.

    Returns
    -------
    SoftLine
        ``k`` (n_k,); ``omega_minus`` (n_strain, n_k) signed; ``direction``; ``strains`` (also by key).
    """
    sts = strains(model, gamma, dgamma, reference, cells)
    kk = np.logspace(-4, np.log10(np.pi), 200) if k is None else np.atleast_1d(np.asarray(check_finite("k", k), dtype=float))
    if np.any(kk <= 0) or kk.size > 100_000:
        raise ParameterError("k", "must be > 0 (at most 1e5 values)")
    if precise and is_basis_model(model):
        raise ParameterError("precise", "the mpmath path is for Bravais crystals (a crystal with a basis: float64)")
    u = _near(model).u_c if direction is None else np.asarray(check_finite("direction", direction), dtype=float)
    u = u / np.linalg.norm(u)
    K = kk[:, None] * u[None, :]
    rows = []
    for st, v in zip(sts, np.atleast_1d(dgamma if dgamma is not None else gamma)):
        if precise:
            from yieldphonon.numeric.precision import omega2_precise

            kw = {"dgamma": float(v)} if dgamma is not None and reference == "continuum" else {"gamma": st.gamma}
            w = omega2_precise(model, K, dps=dps, **kw)
            rows.append(frequency(np.array([float(x) for x in w[:, 0]])))
        else:
            rows.append(frequency(_lowest(model, K, st.gamma, st)))
    return SoftLine(k=kk, omega_minus=np.array(rows), direction=u, strains=sts)


@dataclass(frozen=True)
class Collapse(Described):
    """The scaled dispersion along u_c (Fig. 4; Fig. 5 for potentials without an h-series).

    Attributes
    ----------
    h, dgamma : ndarray, shape (n_curves,)
        Each curve's h and realised Delta_gamma.
    x, y : ndarray, shape (n_curves, n_x)
        x = k Delta_gamma^{-1/2} h^px, y = omega_- Delta_gamma^{-1} h^py (px = py = 0 without a series).
    powers : (float, float)
        (px, py).
    l_c : ndarray, shape (n_curves,)
        sqrt(B / (A Delta_gamma)) with A, B exact at each h.
    curves : dict
        ``"exact"`` (A, B at each h), and for the paper's family ``"leading"``
        (the paper's coefficients, eqmain:scaled_omega) and ``"next"`` (two
        terms of the exact series): predicted y, shape (n_curves, n_x).
    deviation, rms : dict
        Max and rms over x of |y / y_pred - 1| per curve.
    k_max : float
        The largest k used (the expansion needs k d << 1).
    warnings : list of str
        Values left out (a crystal with a basis: omega_- below the rounding of D(k)).
    """

    h: np.ndarray
    dgamma: np.ndarray
    x: np.ndarray
    y: np.ndarray
    powers: tuple
    l_c: np.ndarray
    curves: dict
    deviation: dict
    rms: dict
    k_max: float
    warnings: list = field(default_factory=list)

    def variables(self) -> dict:
        """The arrays as :class:`~yieldphonon.outputs.Variable` objects (dimensions, units, long names) for output."""
        from yieldphonon.outputs import Variable

        power = power_text
        px, py = self.powers
        out = {"h": Variable(self.h, ("curve",), "1", "overlap h"),
               "dgamma": Variable(self.dgamma, ("curve",), "1", "Delta_gamma"),
               "x": Variable(self.x, ("curve", "point"), "1", f"k Delta_gamma^(-1/2) h^{power(px)}"),
               "y": Variable(self.y, ("curve", "point"), "1", f"omega_- Delta_gamma^(-1) h^{power(py)}"),
               "l_c": Variable(self.l_c, ("curve",), "length", "sqrt(B / (A Delta_gamma)), A and B exact at h")}
        for how, v in self.curves.items():
            out[f"y_{how}"] = Variable(v, ("curve", "point"), "1", f"predicted y ({how} coefficients)")
        return out

    def summary(self) -> dict:
        """JSON-ready: each curve's h, Delta_gamma and l_c, the powers and the deviation from each prediction."""
        return {"h": self.h.tolist(), "dgamma": self.dgamma.tolist(), "l_c": self.l_c.tolist(),
                "powers": list(self.powers), "deviation": {k: v.tolist() for k, v in self.deviation.items()},
                "k_max": self.k_max}

    def text(self) -> str:
        """A table: h, Delta_gamma, l_c and the max deviation |y / y_pred - 1| from each prediction, per curve."""
        keys = list(self.deviation)
        cols = [self.h.tolist(), self.dgamma.tolist(), self.l_c.tolist()] + [self.deviation[k].tolist() for k in keys]
        names = ["h", "dgamma", "l_c"] + [f"dev_{k}" for k in keys]
        lines = ["  ".join(f"{n:>17}" for n in names)]
        lines += ["  ".join(f"{x: .6e}" for x in row) for row in zip(*cols)]
        return "\n".join(lines)


def power_text(p) -> str:
    """An exponent as exact text: 0.5 -> "1/2", -2.75 -> "-11/4", 2.0 -> "2"."""
    from fractions import Fraction

    f = Fraction(p).limit_denominator(64)
    return str(f.numerator) if f.denominator == 1 else f"{f.numerator}/{f.denominator}"


def collapse(model, hs=None, dgammas=(1e-9, 1e-10, 1e-11), *, x=None, k_max=0.2) -> Collapse:
    """The scaled dispersion along u_c for several h and Delta_gamma, and its deviation from x sqrt(A + B x^2).

    Parameters
    ----------
    model : Model or BasisModel
        The crystal; with ``hs`` one model per h (``model.with_(h=...)``), else the model's own h. A crystal
        with a basis has no h-series: powers (0, 0), the "exact" curve only.
    hs : sequence of float, optional
    dgammas : sequence of float or dict
        Delta_gamma values (from the continuum gamma_c), or {h: [...]} per h.
    x : array_like, optional
        Scaled wave numbers; default 60 values log-spaced in [0.01, 10] (paper's family)
        or [0.1, 1000] (no h-scaling).
    k_max : float
        Wave numbers above ``k_max`` (1/d) are dropped: beyond the small-k regime the
        deviation would measure the zone, not the asymptotics.
    """
    models = [model] if hs is None else [model.with_(h=float(h)) for h in np.atleast_1d(hs)]
    tab = None if is_basis_model(models[0]) else series.for_model(models[0])
    px, py = (float(v) for v in series.collapse_powers(models[0].potential.name)) if tab else (0.0, 0.0)
    xs = (np.logspace(-2, 1, 60) if tab else np.logspace(-1, 3, 60)) if x is None else np.atleast_1d(
        np.asarray(check_finite("x", x), dtype=float))
    rows, warned = [], []
    for m in models:
        h = m.h
        ny = _near(m)
        coef = {"exact": (ny.A, ny.B)}
        if tab:  # the table is the positive sense's; A = -s d_gamma Omega_2 is the same for both senses
            for how, n_terms in (("leading", 1), ("next", 2)):
                coef[how] = (-series.evaluate("dgamma_Omega2", h, m.potential.name, n_terms),
                             series.evaluate("Omega4", h, m.potential.name, n_terms))
        dgs = dgammas.get(h, dgammas.get(float(h))) if isinstance(dgammas, dict) else dgammas
        for st in strains(m, dgamma=dgs):
            dr = st.dgamma
            k = xs * np.sqrt(dr) / h**px
            keep = k <= k_max
            kk = np.where(keep, k, np.nan)
            w = np.full(xs.shape, np.nan)
            if np.any(keep):
                w[keep] = frequency(_lowest(m, kk[keep, None] * ny.u_c[None, :], st.gamma, st))
            warned += st.warnings
            y = w * h**py / dr
            pred = {how: _pred(xs, A, B, h, px, py) for how, (A, B) in coef.items()}
            rows.append((h, dr, y, pred, float(np.nanmax(k[keep])) if np.any(keep) else 0.0,
                         float(np.sqrt(ny.B / (ny.A * dr)))))
    H = np.array([r[0] for r in rows])
    DG = np.array([r[1] for r in rows])
    Y = np.array([r[2] for r in rows])
    keys = rows[0][3].keys()
    curves = {kk: np.array([r[3][kk] for r in rows]) for kk in keys}
    rel = {kk: Y / curves[kk] - 1 for kk in keys}
    return Collapse(h=H, dgamma=DG, x=np.broadcast_to(xs, Y.shape).copy(), y=Y, powers=(px, py),
                    l_c=np.array([r[5] for r in rows]), curves=curves,
                    deviation={kk: np.nanmax(np.abs(v), axis=1) for kk, v in rel.items()},
                    rms={kk: np.sqrt(np.nanmean(v**2, axis=1)) for kk, v in rel.items()},
                    k_max=max(r[4] for r in rows), warnings=warned)


BASIS_ROUNDING = 400.0
"""omega_-^2 of a crystal with a basis is NaN where it is below BASIS_ROUNDING eps omega_max^2 (the rounding of
D(k), about eps omega_max^2 measured on hcp, square-ab and triangular-ab, would exceed 1 % of it)."""


def _lowest(model, K, gamma, st=None) -> np.ndarray:
    """omega_-^2 at wave vectors K (..., dim): the lowest branch (of the relaxed crystal for a basis).

    For a basis, values not resolved above the rounding of D(k) (:data:`BASIS_ROUNDING`) are NaN, and the
    strain ``st`` (a :class:`~yieldphonon.numeric.strain.Strain`) gets a warning saying how many.
    """
    if not is_basis_model(model):
        return omega2(model, K, gamma)[..., 0]
    from yieldphonon.numeric.basis.dynmat import omega2 as basis_omega2

    w = basis_omega2(model, K, gamma)
    low = w[..., 0].copy()
    lost = np.abs(low) < BASIS_ROUNDING * np.finfo(float).eps * np.abs(w[..., -1])
    if np.any(lost):
        low[lost] = np.nan
        if st is not None:
            st.warnings.append(f"{int(lost.sum())} of {lost.size} values of omega_- at gamma = {gamma:.12g} are "
                               f"below the rounding of the dynamical matrix (|omega_-^2| < {BASIS_ROUNDING:g} eps "
                               "omega_max^2, small k): NaN; take larger k or Delta_gamma")
    return low


def _near(model):
    """The near-yield analysis: :func:`near_yield`, or the relaxed crystal's for a basis (NoYieldError if its
    long-wave criterion is not the first to fail)."""
    if is_basis_model(model):
        from yieldphonon.numeric.basis.nearyield import basis_near_yield

        return basis_near_yield(model)
    return near_yield(model)


def _theta_c(model) -> float | None:
    """theta_c of the yield point (2D: the polar angle of u_c in [0, pi)), None without one (for a basis: unless
    the relaxed long-wave criterion fails first)."""
    if is_basis_model(model):
        from yieldphonon.numeric.basis.criteria import basis_stability

        r = basis_stability(model)
        return r.long_wave.theta_c if r.first == "long-wave" else None
    try:
        return near_yield(model).theta_c
    except NoYieldError:
        return None


def _pred(xs, A, B, h, px, py):
    """The curve x sqrt(A + B x^2) in the h-scaled variables.

    With omega^2 = A Dg k^2 + B k^4, k = x Dg^{1/2} h^-px and y = omega h^py / Dg:
    y = x sqrt(A h^(2 py - 2 px) + B h^(2 py - 4 px) x^2).
    """
    return xs * np.sqrt(A * h ** (2 * py - 2 * px) + B * h ** (2 * py - 4 * px) * xs**2)
