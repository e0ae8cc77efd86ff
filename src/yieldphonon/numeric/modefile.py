r"""Files for other codes: phonopy's band.yaml of a band path, extended XYZ of an eigenmode (ASE, OVITO).

:func:`write_band_yaml`
    One strain of a :class:`~yieldphonon.numeric.bandpath.BandPath` in phonopy's band.yaml layout, read by
    ``phonopy-bandplot`` and by any YAML reader. Frequencies are the signed omega_j of Lambda(k)
    (eqmain:eigenvalue_equation).
:func:`write_extxyz`
    An :class:`~yieldphonon.numeric.eigenmode.Eigenmode` as extended XYZ: the periodic supercell
    (``Lattice=``), the positions and a per-atom ``displacement`` 3-vector U cos(k . R_p), read by
    ``ase.io.read``; a crystal with a basis: the relaxed positions, one chemical symbol per species and the field
    of :mod:`~yieldphonon.numeric.eigenmode`. The mode's k, polarisation, omega^2, strain and branch go into the comment line.

Conventions (as the interop bridges, :mod:`yieldphonon.interop`): lengths in d, every particle ``H`` (a crystal
with a basis: species j is element j + 1); a 2D
crystal is a slab in the xy plane, third cell vector (0, 0, c) with c = max(:data:`SLAB_HEIGHT`, 2 r_c),
z = 0 for every position and displacement, ``pbc = (True, True, False)``. k is in 1/d with 2 pi included,
lab frame; omega in sqrt(kappa d^(alpha-1)/m). Every file is written atomically
(:func:`~yieldphonon._io.deliver`).
"""

from __future__ import annotations

import math
import os
import re

import numpy as np

from yieldphonon.errors import ParameterError, check_int

__all__ = ["write_band_yaml", "write_extxyz", "check_cells", "SLAB_HEIGHT", "MAX_ATOMS"]

MAX_ATOMS = 10**6
"""Largest supercell written as extended XYZ (about 100 bytes a particle), checked before anything is built."""
SLAB_HEIGHT = 10.0
"""2D crystals in band.yaml: the third cell vector (0, 0, c), c = max(SLAB_HEIGHT, 2 r_c) (as the interop bridges)."""
_UNPRINTABLE = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x84\x86-\x9f\ud800-\udfff\ufffe\uffff]")


def _yfloat(x) -> str:
    """A float that YAML 1.1 (PyYAML) reads back as the same float: ``1.0e-05``, not ``1e-05`` (a string)."""
    x = float(x)
    if not math.isfinite(x):
        return ".nan" if math.isnan(x) else (".inf" if x > 0 else "-.inf")
    s = repr(x)
    mant, e, exp = s.partition("e")
    return s if "." in mant else f"{mant}.0{e}{exp}"


def _ystr(s) -> str:
    import json

    return _UNPRINTABLE.sub(lambda m: f"\\u{ord(m.group()):04x}", json.dumps(str(s), ensure_ascii=False))


def _yflow(v) -> str:
    """A flow-style YAML value of JSON-like data (every string double-quoted, floats as :func:`_yfloat`)."""
    if v is None or isinstance(v, bool):
        return {None: "null", True: "true", False: "false"}[v]
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return _yfloat(v)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_ystr(k)}: {_yflow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_yflow(x) for x in v) + "]"
    return _ystr(v)


def _cell3(model, gamma):
    """The primitive cell (3, 3) and its reciprocal (3, 3, phonopy's: rows b_i / 2 pi); 2D as a slab."""
    P = model.primitive_vectors(gamma)
    if model.dim == 2:
        c = max(SLAB_HEIGHT, 2.0 * model.potential.cutoff_value)
        P = np.block([[P, np.zeros((2, 1))], [np.zeros((1, 2)), np.array([[c]])]])
    return P, np.linalg.inv(P).T


def write_band_yaml(band_path, path, *, strain=None, parameters=None, name="path") -> list:
    """Write one strain of a :class:`BandPath` as phonopy's ``band.yaml`` (``phonopy-bandplot`` reads it).

    The layout and conventions are phonopy's: ``nqpoint``, ``npath``, ``segment_nqpoint``, ``labels``
    (one pair per segment, TeX: ``$\\Gamma$``), ``reciprocal_lattice`` (rows b_i / 2 pi, as phonopy),
    ``natom``, ``lattice`` (the sheared primitive cell, rows, units d) and ``phonon``: per point its
    ``q-position`` (reduced, 3 numbers; 2D with q_z = 0, a slab of height c), ``distance`` (along the
    sheared path, 1/d *without* 2 pi as phonopy: ``distance_strained / (2 pi)``) and each branch's
    ``frequency``, the signed angular frequency omega_j in sqrt(kappa d^(alpha-1)/m) (what phonopy gives with
    the bridge's unit_conversion_factor 1; negative = unstable, as phonopy's imaginary modes). A leading
    ``yieldphonon`` mapping carries the provenance, the strain and the units (phonopy ignores it).

    Parameters
    ----------
    band_path : BandPath
    path : str or path-like
        The file (written atomically).
    strain : int, optional
        Which strain (index); required when there are several.

    Returns
    -------
    list of str
        The path written.
    """
    from yieldphonon._io import deliver
    from yieldphonon.numeric.bandpath import BandPath, tex_label
    from yieldphonon.outputs import json_safe, provenance

    if not isinstance(band_path, BandPath):
        raise ParameterError("band_path", f"must be a BandPath, got {type(band_path).__name__}")
    n = len(band_path.strains)
    if strain is None and n > 1:
        raise ParameterError("strain", f"band.yaml holds one band structure: give strain= (0 to {n - 1})")
    s = 0 if strain is None else check_int("strain", strain, minimum=0, maximum=n - 1)
    model, st = band_path.model, band_path.strains[s]
    P, R = _cell3(model, st.gamma)
    q = band_path.q if model.dim == 3 else np.column_stack([band_path.q, np.zeros(len(band_path.q))])
    dist = band_path.distance_strained[s] / (2 * np.pi)
    w = band_path.omega[s]
    prov = provenance(model, {**(parameters or {}), "strain": st.describe(), "source": band_path.source,
                              "segments": [list(x) for x in band_path.segments]})
    head = {"provenance": json_safe(prov), "gamma": st.gamma, "dgamma": st.dgamma,
            "units": "frequency: signed angular frequency omega, sqrt(kappa d^(alpha-1)/m); lengths in d; "
                     "distance and reciprocal_lattice without 2 pi (phonopy's convention)"}
    lines = ["# yieldphonon bands in phonopy's band.yaml layout (phonopy-bandplot reads it)",
             f"yieldphonon: {_yflow(head)}", f"nqpoint: {len(q)}", f"npath: {len(band_path.segments)}",
             "segment_nqpoint:", *[f"- {m}" for m in band_path.segment_nqpoint], "labels:",
             *[f"- [ {_ystr(tex_label(a))}, {_ystr(tex_label(b))} ]" for a, b in band_path.segments],
             "reciprocal_lattice:",
             *[f"- [ {', '.join(map(_yfloat, r))} ] # {ax}" for r, ax in zip(R, ("a*", "b*", "c*"))],
             f"natom: {getattr(model, 'n_sites', 1)}", "lattice:", *[f"- [ {', '.join(map(_yfloat, r))} ] # {ax}" for r, ax in zip(P, "abc")],
             "", "phonon:"]
    for j in range(len(q)):
        lines += [f"- q-position: [ {', '.join(map(_yfloat, q[j]))} ]", f"  distance: {_yfloat(dist[j])}",
                  "  band:"]
        for b, x in enumerate(w[j]):
            lines += [f"  - # {b + 1}", f"    frequency: {_yfloat(x)}"]
        lines.append("")
    text = "\n".join(lines) + "\n"

    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

    return deliver(os.fspath(path), [("", write)], name)


# ----------------------------------------------------------------------------- extended XYZ
def check_cells(model, cells, name="cells") -> np.ndarray:
    """The supercell matrix S (dim, dim) of ``cells`` (an int, dim ints or a matrix; rows in primitive
    coordinates) if it has at most :data:`MAX_ATOMS` particles (n_sites per cell for a crystal with a basis), else
    ParameterError: nothing is allocated first."""
    from yieldphonon.numeric.lattice import parse_cells

    S = parse_cells(cells, model.dim, name)
    total = abs(round(float(np.linalg.det(S.astype(float))))) * int(getattr(model, "n_sites", 1))
    if total > MAX_ATOMS:
        raise ParameterError(name, f"{total:.3g} particles; a mode file holds at most {MAX_ATOMS:.0e}")
    return S


def _embed(model, cell, vectors):
    """(3x3 cell, (n, 3) vectors...) of a 2D crystal as a slab; 3D unchanged."""
    if model.dim == 3:
        return cell, vectors
    c = max(SLAB_HEIGHT, 2.0 * model.potential.cutoff_value)
    cell = np.block([[cell, np.zeros((2, 1))], [np.zeros((1, 2)), np.array([[c]])]])
    return cell, [np.column_stack([v, np.zeros(len(v))]) if np.ndim(v) == 2 else np.append(v, 0.0) for v in vectors]


_SYMBOLS = ("H", "He", "Li", "Be", "B", "C", "N", "O", "F", "Ne", "Na", "Mg", "Al", "Si", "P", "S", "Cl", "Ar")


def _symbol(species) -> str:
    """The chemical symbol of species j of a crystal with a basis: element j + 1 (H, He, ...; as the ASE bridge)."""
    if not 0 <= species < len(_SYMBOLS):
        raise ParameterError("model", f"species {species}: a mode file names at most {len(_SYMBOLS)} species")
    return _SYMBOLS[species]


def _quoted(text) -> str:
    """A string value of the comment line: double-quoted, no quote, backslash or control character."""
    return '"' + re.sub(r'["\\\x00-\x1f\x7f]', "'", str(text)) + '"'


def write_extxyz(eigenmode_result, path, *, model, cells, name="path") -> list:
    """Write an eigenmode as extended XYZ with its periodic cell and a per-atom ``displacement``.

    Parameters
    ----------
    eigenmode_result : Eigenmode
        From :func:`~yieldphonon.numeric.eigenmode.eigenmode` (positions (n, dim), displacement (n, dim)).
    path : str or path-like
    model : Model
        The model the mode was computed for (its primitive vectors at the mode's gamma make the cell).
    cells : int, sequence of int or matrix
        The supercell the mode was built on (an :class:`Eigenmode` does not record it); its site count and
        the positions' lattice coordinates are checked against the mode.

    Returns
    -------
    list of str
        The path written.

    Notes
    -----
    The comment line: ``Lattice`` (rows S s_i(gamma), units d), ``Properties=species:S:1:pos:R:3:
    displacement:R:3``, ``pbc``, and ``gamma``, ``omega2``, ``branch``, ``k`` (3 numbers, 1/d with 2 pi),
    ``polarisation``, ``cells`` (S flattened), ``model`` (its label), ``generator``, ``units``. ASE reads
    them into ``atoms.info`` and the displacements into ``atoms.arrays["displacement"]``.

    A crystal with a basis (the mode of a :class:`~yieldphonon.model.BasisModel`): every particle at its relaxed
    position, species j as element j + 1 (H, He, ...; as the ASE bridge), two more columns ``site:I:1`` and
    ``masses:R:1`` (ASE: ``atoms.arrays["site"]``, ``atoms.get_masses()``), and in the comment line ``sites``,
    ``amplitude`` and the eigenvector ``site_polarisation_re`` / ``_im`` (n_sites x 3 numbers, site-major);
    ``polarisation`` is the displacement of particle 0.
    """
    from yieldphonon import __version__
    from yieldphonon._io import deliver
    from yieldphonon.model.basis_model import BasisModel
    from yieldphonon.model.model import check_model

    model = model if isinstance(model, BasisModel) else check_model(model)
    mode = eigenmode_result
    need = ("positions", "displacement", "k", "polarisation", "omega2", "gamma", "branch")
    if not all(hasattr(mode, a) for a in need):
        raise ParameterError("eigenmode_result", f"must be an Eigenmode, got {type(mode).__name__}")
    S = check_cells(model, cells)
    ns = int(getattr(model, "n_sites", 1))
    basis = getattr(mode, "site_polarisation", None) is not None
    if basis != hasattr(model, "n_sites"):
        raise ParameterError("model", f"the mode is {'' if basis else 'not '}of a crystal with a basis, "
                                      f"{model.label} is {'not ' if basis else ''}one")
    pos, disp = np.asarray(mode.positions, dtype=float), np.asarray(mode.displacement, dtype=float)
    n = abs(round(float(np.linalg.det(S.astype(float))))) * ns
    if pos.shape != (n, model.dim) or disp.shape != pos.shape:
        raise ParameterError("cells", f"the mode has positions of shape {pos.shape}; cells {S.tolist()} of this "
                                      f"{model.dim}D model have {n} {'particles' if basis else 'sites'}")
    P = model.primitive_vectors(mode.gamma)
    lat = pos
    if basis:  # the lattice points of the cells: minus the relaxed sites of the cell at the origin
        from yieldphonon.numeric.basis.relax import relaxed_state

        site = np.asarray(mode.site, dtype=np.int64)
        lat = pos - model.site_positions(mode.gamma, relaxed_state(model, mode.gamma).s)[site]
    frac = np.linalg.solve(P.T, lat.T).T
    if not np.allclose(frac, np.round(frac), rtol=0, atol=1e-6):
        raise ParameterError("model", f"the mode's positions are not the lattice sites of {model.label} at "
                                      f"gamma = {mode.gamma!r}")
    pol = np.asarray(mode.polarisation, float)
    cell, (pos3, disp3, k3, u3) = _embed(model, S @ P, [pos, disp, np.asarray(mode.k, float), pol])
    pbc = "T T T" if model.dim == 3 else "T T F"

    def nums(v):
        return '"' + " ".join(repr(float(x)) for x in np.ravel(v)) + '"'

    props = "species:S:1:pos:R:3:displacement:R:3"
    extra = []
    if basis:
        props += ":site:I:1:masses:R:1"
        e = np.asarray(mode.site_polarisation)
        _, (e_re, e_im) = _embed(model, S @ P, [e.real, e.imag])
        extra = [f"sites={ns}", f"amplitude={float(mode.amplitude)!r}", f"site_polarisation_re={nums(e_re)}",
                 f"site_polarisation_im={nums(e_im)}"]
    info = [f"Lattice={nums(cell)}", f"Properties={props}", f'pbc="{pbc}"',
            f"gamma={float(mode.gamma)!r}", f"omega2={float(mode.omega2)!r}", f"branch={int(mode.branch)}",
            f"k={nums(k3)}", f"polarisation={nums(u3)}", *extra,
            f'cells="{" ".join(str(int(x)) for x in S.ravel())}"',
            f"model={_quoted(model.label)}", f"generator={_quoted('yieldphonon ' + __version__)}",
            f"units={_quoted('lengths in d; k in 1/d with 2 pi; omega2 in kappa d^(alpha-1)/m')}"]

    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(f"{n}\n{' '.join(info)}\n")
            if not basis:
                np.savetxt(fh, np.hstack([pos3, disp3]), fmt="H" + " %.17g" * 6)
                return
            symbols = [_symbol(int(x)) for x in np.asarray(mode.species)]
            masses = np.asarray(mode.masses, dtype=float)[site]
            fh.writelines(sym + "".join(f" {x:.17g}" for x in (*p3, *u3_)) + f" {int(s_)} {m_:.17g}\n"
                          for sym, p3, u3_, s_, m_ in zip(symbols, pos3, disp3, site, masses))

    return deliver(os.fspath(path), [("", write)], name)
