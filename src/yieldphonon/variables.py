r"""The one definition of the units of every quantity the package writes.

Every array written (:class:`yieldphonon.outputs.Variable`) names its *kind*, a physical dimension
M^x L^y T^z from :data:`KINDS`; its units are computed here, once, when it is written:

``units``
    CF/udunits text: ``"1"`` (the reduced system below makes every quantity a pure number), ``"rad"`` or
    ``"degree"`` for angles;
``reduced_units``
    the unit of the reduced system d = m = kappa = 1 that the number counts, as a monomial
    kappa^a d^b m^c (``"sqrt(kappa/m) d^(1/4)"`` for a frequency of the Hertz crystal).

With the force kappa (d - r)^alpha of a power-law contact, kappa has the dimension M L^(1 - alpha) T^-2
(an energy, alpha = -1, for the potentials whose energy kappa sets: WCA, Lennard-Jones, user ones without
an exponent), so a quantity M^x L^y T^z is kappa^a d^b m^c with

    a = -z/2,   c = x + z/2,   b = y + (z/2)(1 - alpha):

omega = sqrt(kappa/m) d^((alpha - 1)/2), omega^2 = kappa d^(alpha - 1)/m, a 2D stress kappa d^(alpha - 1),
a 3D one kappa d^(alpha - 2), an energy kappa d^(alpha + 1).
"""

from __future__ import annotations

from fractions import Fraction

__all__ = ["KINDS", "cf_units", "reduced_units", "check_kind"]

KINDS: dict[str, tuple[int, int, int] | None] = {
    "1": (0, 0, 0),  # a pure number (strain, ratio, unit vector, exponent)
    "count": (0, 0, 0),
    "rad": (0, 0, 0),
    "degree": (0, 0, 0),
    "length": (0, 1, 0),
    "wavenumber": (0, -1, 0),  # k, 2 pi included
    "frequency": (0, 0, -1),  # omega
    "frequency^2": (0, 0, -2),  # omega^2, eigenvalues of Lambda(k)
    "inverse_frequency": (0, 0, 1),  # D(omega)
    "velocity": (0, 1, -1),  # omega / k
    "Omega2": (0, 2, -2),  # omega^2 / k^2: Lambda_2, Omega_2, its strain derivative
    "Omega4": (0, 4, -2),  # omega^2 / k^4: Omega_4
    "energy": (1, 2, -2),
    "stress": None,  # force per area in d dimensions: M L^(2 - d) T^-2 (needs the dimension)
}
"""Kind -> (x, y, z) of its dimension M^x L^y T^z."""


def check_kind(kind) -> str:
    """``kind`` if it is one of :data:`KINDS`, else ValueError (a writer must name a kind, not free text)."""
    if not isinstance(kind, str) or kind not in KINDS:
        raise ValueError(f"unknown kind of quantity {kind!r}; one of {', '.join(KINDS)} (yieldphonon.variables)")
    return kind


def cf_units(kind) -> str:
    """CF/udunits text of a kind: ``"rad"``, ``"degree"``, else ``"1"`` (a number of the reduced system)."""
    check_kind(kind)
    return kind if kind in ("rad", "degree") else "1"


def _power(name, p):
    if p == 0:
        return ""
    if p == 1:
        return name
    return f"{name}^{p}" if p.denominator == 1 and p > 0 else f"{name}^({p})"


def reduced_units(kind, alpha=None, dim=None) -> str:
    """The unit of the reduced system d = m = kappa = 1 that a number of ``kind`` counts.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    alpha : Fraction, str or None
        The force exponent of a power-law contact (``"3/2"`` for Hertz); None: kappa is an energy (alpha = -1).
    dim : int, optional
        The dimension of the crystal (for a stress).

    Examples
    --------
    >>> reduced_units("frequency", "3/2"), reduced_units("inverse_frequency", "3/2"), reduced_units("stress", "3/2", 3)
    ('sqrt(kappa/m) d^(1/4)', 'sqrt(m/kappa) d^(-1/4)', 'kappa d^(-1/2)')
    >>> reduced_units("frequency"), reduced_units("wavenumber"), reduced_units("count")
    ('sqrt(kappa/m) d^(-1)', 'd^(-1)', 'modes')
    """
    check_kind(kind)
    if kind in ("count", "rad", "degree"):
        return {"count": "modes", "rad": "rad", "degree": "degree"}[kind]
    if kind == "stress":
        if dim not in (2, 3):
            raise ValueError("a stress needs the dimension of the crystal (2 or 3)")
        x, y, z = 1, 2 - dim, -2
    else:
        dims = KINDS[kind]
        assert dims is not None  # only a stress has none, handled above
        x, y, z = dims
    al = Fraction(-1) if alpha is None else Fraction(alpha)
    a = Fraction(-z, 2)
    c = x + Fraction(z, 2)
    b = y + Fraction(z, 2) * (1 - al)
    if a == -c and a.denominator == 2:  # sqrt(kappa/m) or sqrt(m/kappa)
        head = "sqrt(kappa/m)" if a > 0 else "sqrt(m/kappa)"
        if abs(a) != Fraction(1, 2):
            head = _power(head, abs(a) * 2)
    elif a == -c:
        head = _power("kappa/m", a) if a > 0 else _power("m/kappa", -a)
    else:
        head = " ".join(t for t in (_power("kappa", a), _power("m", c)) if t)
    text = " ".join(t for t in (head, _power("d", b)) if t)
    return text or "1"
