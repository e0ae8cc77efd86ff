"""DEM validation of the stress-strain curve and the yield strain (Fig. 2b; End Matter "DEM simulation").

Any model (:class:`yieldphonon.model.Model`, 2D or 3D) is sheared in a
periodic box of its crystal (:mod:`.cell`) by one of two engines behind
:func:`run_dem`, which returns a :class:`DemResult`:

``"aqs"``
    Athermal quasistatic shear: affine strain steps plus SciPy energy
    minimisation with a push along the unstable mode (:mod:`.aqs`, pair sums
    in :mod:`.pairs`). Embedded; any potential, orientation and loading. Its
    drop is the Hessian gamma_c of the same crystal.
``"lammps"``
    The paper's protocol in LAMMPS: granular Hertz with Tsuji damping
    (eqmain:eom_dem; :mod:`.contact`), ``fix deform`` at constant rate
    (:mod:`.md`, :mod:`.lammps`), on one in-process rank or P ranks through
    the mpich wheel's ``mpiexec`` (:mod:`.mpi`, :mod:`.worker`), with
    restarts and resume. Hertz and simple shear only. Needs
    ``pip install 'yieldphonon[dem]'``.

A crystal with a basis (:class:`yieldphonon.model.basis_model.BasisModel`:
hcp, binary crystals) runs in a :class:`~yieldphonon.dem.basis_cell.BasisCell`
(n_sites particles per primitive cell, per-species radius, mass and pair law;
hcp's orthohexagonal cell) from the relaxed crystal, with both engines (LAMMPS:
one atom type per site); its drop is the relaxed path's supercell Hessian
gamma_c (:func:`~yieldphonon.dem.basis_cell.supercell_yield`).

Units d = m = kappa = 1; ``sigma_xy = -P_xy`` (positive under positive shear;
the paper's eqmain:stress read literally has the opposite sign). Importing
this package imports neither LAMMPS, SymPy, matplotlib nor tqdm.
"""

from __future__ import annotations

from yieldphonon._lazy import lazy

__all__ = ["run_dem", "DemResult", "DemInterrupted", "Cell", "build_cell", "ENGINES", "read_curve"]

_EXPORTS = {"run_dem": "run", "ENGINES": "run", "DemResult": "result", "DemInterrupted": "result",
            "read_curve": "result", "Cell": "cell", "build_cell": "boxes"}


__getattr__, __dir__ = lazy("yieldphonon.dem", _EXPORTS, globals())
