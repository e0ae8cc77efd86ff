r"""The one strain resolver: gamma itself, or Delta_gamma below a yield strain.

Every computation at a strain takes ``gamma=`` (the signed strain of
F = I + gamma G) or ``dgamma=`` (Delta_gamma > 0, the distance below yield
along the loading path: gamma = gamma_c - s Delta_gamma, s the loading sense),
measured from the continuum gamma_c (``reference="continuum"``, as in the
paper's Fig. 3) or from the periodic crystal's own (``reference="lattice"``).

In float64, gamma = gamma_c - s Delta_gamma is rounded: the realised
Delta_gamma (exact by Sterbenz's lemma for Delta_gamma <= |gamma_c|/2) is
returned, and ``abs_error`` bounds |gamma - (exact gamma_c - s Delta_gamma)|
(the rounding plus the error bound of gamma_c itself). Results outside the
regime where they mean something carry a ``warnings`` entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from yieldphonon.errors import ParameterError, check_finite

__all__ = ["Strain", "resolve_strain", "strain_axis"]

EPS = 2.0**-52


@dataclass(frozen=True)
class Strain:
    """A resolved strain.

    Attributes
    ----------
    gamma : float
        The strain used (signed).
    dgamma : float or None
        The realised Delta_gamma = s (gamma_c - gamma) when a reference was used.
    gamma_c : float or None
        The reference yield strain.
    reference : str or None
    abs_error : float
        Bound on |gamma - the exact strain asked for|.
    warnings : list of str
    """

    gamma: float
    dgamma: float | None
    gamma_c: float | None
    reference: str | None
    abs_error: float
    warnings: list = field(default_factory=list)

    def describe(self) -> dict:
        return {"gamma": self.gamma, "dgamma": self.dgamma, "gamma_c": self.gamma_c, "reference": self.reference}


def resolve_strain(model, gamma=None, dgamma=None, reference="continuum", cells=None, *,
                   names=("gamma", "dgamma"), zero_ok=False) -> Strain:
    """Resolve exactly one of ``gamma`` and ``dgamma`` into a :class:`Strain`.

    Parameters
    ----------
    model : Model
    gamma : float, optional
    dgamma : float, optional
        Delta_gamma > 0 below yield (past yield: give gamma).
    reference : {"continuum", "lattice"}
    cells : int, tuple or matrix
        The periodic crystal for ``reference="lattice"``.
    names : (str, str)
        Public names of the two parameters (CLI flags), for errors.
    zero_ok : bool
        Accept Delta_gamma = 0: gamma_c itself (for methods that hold there, e.g. the adaptive VDOS).
    """
    gname, dname = names
    if (gamma is None) == (dgamma is None):
        raise ParameterError(gname, f"give exactly one of {gname} and {dname}")
    if reference not in ("continuum", "lattice"):
        raise ParameterError("reference", f"must be 'continuum' or 'lattice', got {reference!r}")
    warnings = []
    s = model.sense
    if gamma is not None:
        check_finite(gname, gamma)
        g = float(gamma)
        model.check_gamma(g, gname)
        gc = _gamma_c(model, reference, cells, quiet=True)
        if gc is not None and s * (g - gc) > 0:
            warnings.append(f"{gname} = {g:.6g} is past the yield strain {gc:.6g}: unstable modes (omega^2 < 0) "
                            "are present and counted as such")
        if s * g < 0:
            warnings.append(f"{gname} = {g:.6g} is against the loading sense ({model.loading.sense_name})")
        return Strain(g, None if gc is None else s * (gc - g), gc, reference if gc is not None else None,
                      EPS * abs(g), warnings)
    check_finite(dname, dgamma)
    dg = float(dgamma)
    if not (dg > 0 or (zero_ok and dg == 0)):
        raise ParameterError(dname, f"must be > {'= ' if zero_ok else ''}0 (the distance below yield; past yield give "
                                    f"{gname}), got {dgamma!r}")
    gc = _gamma_c(model, reference, cells)
    if dg > abs(gc):
        raise ParameterError(dname, f"must be at most |gamma_c| = {abs(gc):.6g} (it is measured from the yield "
                                    f"strain towards gamma = 0), got {dgamma!r}")
    g = gc - s * dg
    model.check_gamma(g, dname)
    realised = s * (gc - g)
    err = EPS * abs(g) + (_gamma_c_error(model, reference, cells) * abs(gc))
    if dg > 0.5 * abs(gc):
        warnings.append(f"{dname} = {dg:.3g} is far from yield (more than half of |gamma_c| = {abs(gc):.3g}): "
                        "near-yield laws do not apply")
    return Strain(g, realised, gc, reference, err, warnings)


def _gamma_c(model, reference, cells, quiet=False):
    from yieldphonon.errors import NoYieldError

    try:
        if reference == "continuum":
            from yieldphonon.numeric.yielding import continuum_yield

            return continuum_yield(model).gamma_c
        if cells is None:
            raise ParameterError("reference", "'lattice' needs the crystal's cells")
        from yieldphonon.numeric.lattice import lattice_yield

        return lattice_yield(model, cells).gamma_c
    except NoYieldError:
        if quiet:
            return None
        raise


def _gamma_c_error(model, reference, cells):
    if reference != "continuum":
        return 4 * EPS
    from yieldphonon.numeric.yielding import continuum_yield

    e = continuum_yield(model).error
    return e if math.isfinite(e) else 1.0


def strain_axis(strains, asked=None) -> dict:
    """The ``strain`` axis of a result computed at ``strains`` (list of :class:`Strain`) as output variables:
    gamma, Delta_gamma as ``asked`` (default the realised ones) and as realised
    (:func:`yieldphonon.outputs.strain_variables`)."""
    from yieldphonon.outputs import strain_variables

    realised = [s.dgamma for s in strains]
    return strain_variables([s.gamma for s in strains], realised if asked is None else asked, realised)
