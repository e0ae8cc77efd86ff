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

Crystals with a basis (:class:`~yieldphonon.model.BasisModel`): ``reference="continuum"`` is the relaxed
long-wave strain (strong ellipticity of the relaxed Lambda_2, eqmain:lambda_0 on the relaxed crystal;
:func:`~yieldphonon.numeric.basis.criteria.basis_stability`), ``"lattice"`` the periodic N x N (x N) crystal's
(every branch at the commensurate k, the zone-centre optical modes included: that crystal's first instability by
construction). A Delta_gamma from the continuum strain is resolved only where the relaxed long-wave criterion is
the first to fail (``BasisStability.first``, as :func:`~yieldphonon.numeric.basis.nearyield.basis_near_yield`
needs it): where another criterion (the zone-centre optical shuffle, finite-k, Born) fails first,
gamma_c - s Delta_gamma could be past yield, so it is refused, naming that criterion (give gamma). Warnings
past yield for ``gamma=`` use the first dynamical instability of the relaxed crystal
(``BasisStability.instability``; with ``reference="lattice"`` the periodic crystal's yield).

Error bound of the basis strains (an assumption, documented: the basis criteria carry no error bound of their
own). Both roots are solved by :func:`~yieldphonon.numeric.roots.bracketed_root` to 4 eps relative in gamma,
as the Bravais lattice root, so ``reference="lattice"`` takes 4 eps (the bisection bracket of the optical
instability where the periodic crystal yields there). For the long-wave root the function E(gamma) = min_u
lambda_min(Lambda_2) is evaluated on relaxed states converged to their rounding floor; its evaluation error is
taken as at most 16 n_b eps lambda_max (n_b bonds, lambda_max the largest eigenvalue of the relaxed
Lambda_2(u_c) at gamma_c: the rounding of a bond sum, the Bravais treatment) and enters gamma_c divided by
|d_gamma Omega_2| (the relaxed crystal's, :func:`~yieldphonon.numeric.basis.nearyield.basis_near_yield`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from yieldphonon.errors import ParameterError, check_finite
from yieldphonon.model import is_basis_model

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
    model : Model or BasisModel
        A crystal with a basis takes its relaxed long-wave strain as the continuum gamma_c (see the module).
    gamma : float, optional
    dgamma : float, optional
        Delta_gamma > 0 below yield (past yield: give gamma).
    reference : {"continuum", "lattice"}
    cells : int, tuple or matrix
        The periodic crystal for ``reference="lattice"`` (a crystal with a basis: N or dim counts).
    names : (str, str)
        Public names of the two parameters (CLI flags), for errors.
    zero_ok : bool
        Accept Delta_gamma = 0: gamma_c itself (for methods that hold there, e.g. the adaptive VDOS).

    Raises
    ------
    ParameterError
        Naming the Delta_gamma parameter: it exceeds |gamma_c|, or (a crystal with a basis) the reference strain
        is not the relaxed crystal's first instability (the criterion that fails first and its strain are named).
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
        if is_basis_model(model):  # at rest or against the sense nothing on the path is passed: no criteria needed
            gc, past, what = _basis_reference(model, reference, cells) if s * g > 0 else (None, None, None)
            if past is not None and s * (g - past) > 0:
                warnings.append(f"{gname} = {g:.6g} is past the first instability of the relaxed crystal ({what} at "
                                f"gamma = {past:.6g}): unstable modes (omega^2 < 0) are present and counted as such")
        else:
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
    gc = _basis_gamma_c(model, reference, cells, names) if is_basis_model(model) else _gamma_c(model, reference, cells)
    if dg > abs(gc):
        raise ParameterError(dname, f"must be at most |gamma_c| = {abs(gc):.6g} (it is measured from the yield "
                                    f"strain towards gamma = 0), got {dgamma!r}")
    g = gc - s * dg
    model.check_gamma(g, dname)
    realised = s * (gc - g)
    rel = _basis_error(model, reference, cells) if is_basis_model(model) else _gamma_c_error(model, reference, cells)
    err = EPS * abs(g) + (rel * abs(gc))
    if dg > 0.5 * abs(gc):
        warnings.append(f"{dname} = {dg:.3g} is far from yield (more than half of |gamma_c| = {abs(gc):.3g}): "
                        "near-yield laws do not apply")
    if err >= 0.1 * realised:
        warnings.append(f"{dname} = {dg:.3g} is within 10 times the error of the float64 strain ({err:.2g}, gamma_c's "
                        f"bound and the rounding of gamma): the distance from yield is known to "
                        f"{min(100.0, 100 * err / max(realised, 1e-300)):.3g} % only (a larger {dname}, or the mpmath "
                        "path where the computation has one)")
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


def _basis_stability(model, reference, cells):
    """The basis criteria, with the periodic crystal of ``cells`` (N or dim counts) for ``reference="lattice"``."""
    from yieldphonon.numeric.basis.criteria import basis_stability

    if reference == "continuum":
        return basis_stability(model)
    if cells is None:
        raise ParameterError("reference", "'lattice' needs the crystal's cells")
    if np.ndim(cells) > 1:
        raise ParameterError("cells", "a crystal with a basis takes N or dim counts for the periodic crystal of "
                                      "reference 'lattice', not a supercell matrix")
    return basis_stability(model, N=cells)


def _basis_reference(model, reference, cells):
    """(gamma_c of the reference or None where it is not the first instability, the strain of the first
    instability or None, its name) of a crystal with a basis."""
    r = _basis_stability(model, reference, cells)
    if reference == "lattice":
        g = r.lattice.gamma
        return (g, g, "the periodic crystal's yield") if g else (None, None, None)
    gc = r.long_wave.gamma if r.first == "long-wave" else None
    return gc, r.gamma_c, r.instability


def _basis_gamma_c(model, reference, cells, names):
    """The reference strain of a Delta_gamma for a crystal with a basis; a ParameterError naming the Delta_gamma
    where it is not the first instability of the relaxed crystal (never a strain past yield)."""
    from yieldphonon.errors import NoYieldError

    gname, dname = names
    r = _basis_stability(model, reference, cells)
    if reference == "lattice":
        lat = r.lattice
        if not lat.gamma:
            why = "is unstable at rest" if lat.gamma == 0 else "does not yield on the relaxed path"
            raise NoYieldError(dname, f"the periodic {' x '.join(map(str, lat.cells))} crystal of {model.label} "
                                      f"{why}: no yield strain to measure from; give {gname}")
        return float(lat.gamma)
    lw = r.long_wave.gamma
    if r.first is None:
        why = "is unstable at rest" if not r.stable_at_rest else "has no instability on its relaxed path"
        raise NoYieldError(dname, f"{model.label} {why}: no yield strain to measure from; give {gname}")
    if r.first != "long-wave":
        lwt = "never fails on the relaxed path" if lw is None else f"fails at gamma = {lw:.12g}"
        raise ParameterError(dname, f"is measured from the relaxed long-wave strain, but {r.first} fails first for "
                                    f"{model.label} (at gamma = {r.gamma_first:.12g}; long-wave {lwt}): the "
                                    f"strain measured from it could be past yield; give {gname} instead")
    return float(lw)


def _basis_error(model, reference, cells):
    """Relative error bound of the basis reference strain (see the module: an assumption)."""
    r = _basis_stability(model, reference, cells)
    if reference == "lattice":
        br = r.optical.bracket
        if r.lattice.optical and br is not None:
            return max(4 * EPS, abs(br[1] - br[0]) / abs(r.lattice.gamma))
        return 4 * EPS
    from yieldphonon.numeric.basis.dynmat import lam2_relaxed
    from yieldphonon.numeric.basis.nearyield import basis_near_yield
    from yieldphonon.numeric.basis.relax import relaxed_state

    ny = basis_near_yield(model, r)
    gc = float(r.long_wave.gamma)
    lmax = float(np.linalg.eigvalsh(lam2_relaxed(relaxed_state(model, gc), ny.u_c))[-1])
    e = 4 * EPS + 16 * len(model.bonds) * EPS * lmax / max(abs(ny.dgamma_Omega2) * abs(gc), 1e-300)
    return e if math.isfinite(e) else 1.0


def strain_axis(strains, asked=None) -> dict:
    """The ``strain`` axis of a result computed at ``strains`` (list of :class:`Strain`) as output variables:
    gamma, Delta_gamma as ``asked`` (default the realised ones) and as realised
    (:func:`yieldphonon.outputs.strain_variables`)."""
    from yieldphonon.outputs import strain_variables

    realised = [s.dgamma for s in strains]
    return strain_variables([s.gamma for s in strains], realised if asked is None else asked, realised)
