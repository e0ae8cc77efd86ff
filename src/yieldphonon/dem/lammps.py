r"""LAMMPS for the paper's DEM protocol (eqmain:eom_dem): loading the library, the setup commands, two probes.

Needs the optional extra ``pip install 'yieldphonon[dem]'`` (the PyPI
``lammps[mpi]`` wheel, LAMMPS 22 Jul 2025 update 4, with the GRANULAR
package). Its shared library links ``libmpi.so.12`` of the ``mpich`` wheel in
the environment's ``lib/``; :func:`load_lammps` preloads that file with
``RTLD_GLOBAL`` so that nobody sets ``LD_LIBRARY_PATH``. One in-process
instance is an MPI singleton (one rank); several ranks run the same script
under the wheel's ``mpiexec`` (:mod:`yieldphonon.dem.mpi`). This is the only
module (with :mod:`.md`, which it serves) that imports ``lammps``.

Setup (d = m = kappa = 1; :mod:`yieldphonon.dem.contact`)
--------------------------------------------------------
Built once, as lists of command strings (``setup_lines``, ``region_lines``,
``granular_lines``, ``velocity_lines``, ``shear_lines``; ``box_commands`` and
``granular_commands`` join them for ``commands_string``), which the written
input deck (:mod:`yieldphonon.dem.deck`) and the near-drop replay
(:mod:`yieldphonon.dem.neardrop`) use as they are:
``units lj``, ``atom_style sphere``, ``dimension 2`` or 3, periodic
``region prism`` box of the cell (:meth:`~yieldphonon.dem.cell.Cell.lammps_box`,
2D: z in [-0.5, 0.5] with ``fix enforce2d``; 3D: no enforce2d),
``atom_modify map array sort 0 0.0`` (no reordering: the crystal keeps its
creation order, which also makes restarts reproduce a run bit for bit),
``comm_modify vel yes`` (the damping needs ghost velocities), diameter 1 and
per-atom mass set to 1 explicitly (the default density gives another mass),
``pair_style granular`` with ``hertz k_n e damping tsuji tangential
linear_nohistory 0 0`` (frictionless), ``neighbor 0.3 bin``, ``neigh_modify
every 1 delay 0 check yes``.

Facts relied on (and measured by the probes and the tests)
----------------------------------------------------------
* :func:`probe_contact_law`: ``F / delta^{3/2} = 1`` with ``k_n = 2`` in 2D
  and in 3D (LAMMPS's R_eff = d/4 in both), per-atom mass 1, potential energy
  0 (granular styles report none: energy and contacts come from positions),
  and ``eta / eta_paper``, 1 on the pinned version, sqrt 2 on newer ones.
* :func:`probe_tilt_pairing`: the tilt printed at step n has already been
  advanced by ``fix deform``'s end-of-step update, while the virial of step n
  was computed in the box of step n - 1: each stress sample belongs to the
  previous step's strain. With ``remap v`` the positions are not mapped
  affinely when the box changes (the streaming velocity carries them), so the
  positions after step n are the ones that virial saw.
* LAMMPS normalises the 2D pressure by the area ``L_x L_y`` and the 3D one
  by the volume: ``sigma_xy = -pxy``.
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys

import numpy as np

from yieldphonon.dem.contact import KN, RESTITUTION, tsuji_eta
from yieldphonon.errors import ParameterError

__all__ = ["load_lammps", "new_instance", "box_commands", "quoted", "granular_commands", "create_atoms", "gather", "snapshot",
           "restore", "setup_lines", "region_lines", "z_range", "granular_lines", "velocity_lines", "shear_lines",
           "probe_contact_law", "probe_tilt_pairing", "check_potential", "PINNED_VERSION", "INSTALL_HINT"]

PINNED_VERSION = 20250722
"""``lammps.version()`` of the wheel the ``dem`` extra pins (22 Jul 2025, update 4)."""
INSTALL_HINT = "LAMMPS is not installed: pip install 'yieldphonon[dem]'"

_MPI_HANDLE = None


def check_potential(model, name="engine") -> None:
    """ParameterError unless the model's potential is Hertz (LAMMPS's ``pair_style granular hertz``).

    Other potentials (and their models) run with ``engine="aqs"``.
    """
    pot = model.potential
    if pot.name != "hertz":
        raise ParameterError(name, f"the lammps engine is Hertz-only (pair_style granular hertz), the model's "
                                   f"potential is {pot.name!r}: use engine='aqs', which runs any potential")


def quoted(path, name="restart_dir") -> str:
    """``path`` as one LAMMPS argument: triple-quoted, so spaces, ``$``, ``#`` and quotes are taken literally.

    Raises ParameterError (``name``) for a path LAMMPS cannot take at all (a newline, or three double quotes).
    """
    p = os.fspath(path)
    if '"""' in p or not p.isprintable():
        raise ParameterError(name, f"LAMMPS cannot take this path (a newline, a control character or three double "
                                   f"quotes in it): {p!r}")
    return f'"""{p}"""'


def find_libmpi():
    """Path of the mpich wheel's ``libmpi.so.12`` (None if absent)."""
    cands = [os.path.join(sys.prefix, "lib", "libmpi.so.12")]
    try:
        from importlib import metadata

        for f in metadata.files("mpich") or ():
            if os.path.basename(str(f)) == "libmpi.so.12":
                cands.append(str(f.locate()))
    except Exception:  # noqa: BLE001 - no mpich distribution: try the glob
        pass
    cands += glob.glob(os.path.join(sys.prefix, "lib*", "**", "libmpi.so.12"), recursive=True)
    for c in cands:
        if os.path.exists(c):
            return os.path.realpath(c)
    return None


def load_lammps():
    """Import ``lammps`` after preloading ``libmpi.so.12`` (ParameterError ``engine`` with the install hint)."""
    global _MPI_HANDLE
    if _MPI_HANDLE is None:
        path = find_libmpi()
        try:
            _MPI_HANDLE = ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL) if path else False
        except OSError:
            _MPI_HANDLE = False
    try:
        import lammps  # noqa: PLC0415 - optional extra
    except ImportError:
        raise ParameterError("engine", INSTALL_HINT) from None
    return lammps


def new_instance():
    """A LAMMPS instance on MPI_COMM_WORLD with log and screen output off."""
    lammps = load_lammps()
    try:
        return lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    except OSError as exc:
        raise ParameterError("engine", f"{INSTALL_HINT} (loading it failed: {exc})") from None


def setup_lines(dim: int) -> list:
    """The commands before the box exists: units, dimension, atom style, boundaries, atom map, ghost velocities."""
    return ["units lj", f"dimension {dim}", "atom_style sphere", "boundary p p p", "atom_modify map array sort 0 0.0",
            "comm_modify vel yes"]


def region_lines(box: dict, dim: int, ntypes: int = 1) -> list:
    """``region prism`` and ``create_box`` of the LAMMPS box ``box`` (:meth:`Cell.lammps_box`; 2D: z in [-0.5, 0.5])."""
    zlo, zhi = z_range(box, dim)
    region = (f"region box prism 0 {box['lx']:.17g} 0 {box['ly']:.17g} {zlo:.17g} {zhi:.17g} {box['xy']:.17g} "
              f"{box['xz']:.17g} {box['yz']:.17g} units box")
    return [region, f"create_box {int(ntypes)} box"]


def z_range(box: dict, dim: int) -> tuple:
    """(zlo, zhi) of the box: (-0.5, 0.5) in 2D (unit depth), (0, lz) in 3D."""
    return (-0.5, 0.5) if dim == 2 else (0.0, box["lz"])


def box_commands(box: dict, dim: int, ntypes: int = 1) -> str:
    """Commands up to ``create_box`` for the LAMMPS box ``box`` (:meth:`Cell.lammps_box`) with ``ntypes`` atom types."""
    return "\n" + "\n".join(setup_lines(dim) + region_lines(box, dim, ntypes)) + "\n"


def granular_lines(kn: float = KN, e: float = RESTITUTION, types=None) -> list:
    """Particle properties, the granular pair style (eqmain:eom_dem) and the neighbour settings, one command each.

    ``types`` (crystals with a basis, :meth:`~yieldphonon.dem.basis_cell.BasisCell.lammps_types`): one
    ``(diameter, mass)`` per atom type (units d, m); each pair of types i <= j gets its own Hertz stiffness
    ``k_n sqrt(d / (4 R_eff))``, R_eff = R_i R_j / (R_i + R_j), so that ``F = kappa delta^{3/2}`` for every pair,
    as the model's potential shifted to the pair's contact diameter (Tsuji's m_eff = m_i m_j / (m_i + m_j) is
    LAMMPS's). None: one type of diameter 1 and mass 1.
    """
    tail = ["neighbor 0.3 bin", "neigh_modify every 1 delay 0 check yes"]
    if types is None:
        return ["set type 1 diameter 1.0", "set type 1 mass 1.0", "pair_style granular",
                f"pair_coeff * * hertz {kn:.17g} {e:.17g} damping tsuji tangential linear_nohistory 0.0 0.0", *tail]
    out = []
    for t, (dia, mass) in enumerate(types, start=1):
        out += [f"set type {t} diameter {float(dia):.17g}", f"set type {t} mass {float(mass):.17g}"]
    out.append("pair_style granular")
    for i, (di, _) in enumerate(types, start=1):
        for j, (dj, _) in enumerate(types, start=1):
            if j >= i:
                reff = 0.5 * di * 0.5 * dj / (0.5 * di + 0.5 * dj)
                kij = kn * (0.25 / reff) ** 0.5
                out.append(f"pair_coeff {i} {j} hertz {kij:.17g} {e:.17g} damping tsuji tangential linear_nohistory "
                           "0.0 0.0")
    return out + tail


def granular_commands(kn: float = KN, e: float = RESTITUTION, types=None) -> str:
    """:func:`granular_lines` as one string for ``commands_string``."""
    return "\n" + "\n".join(granular_lines(kn, e, types)) + "\n"


def velocity_lines(vx_rate: float, ybar: float) -> list:
    """The affine streaming velocity ``v_x = vx_rate (y - ybar)`` (vx_rate = sense gamma_dot), set on all atoms."""
    return [f"variable yp_vx atom {vx_rate:.17g}*(y-{ybar:.17g})", "velocity all set v_yp_vx 0.0 0.0 units box",
            "variable yp_vx delete"]


def shear_lines(dim: int, box: dict, rate: float, dt: float, sense: int) -> list:
    """Integrator, ``fix deform`` at ``sense rate`` (remap v, no flip), the time step and the thermo output.

    ``box`` is the box the run starts from (its ``ly`` and ``yz`` give the tilt velocities).
    """
    V = sense * rate * box["ly"]
    deform = f"xy vel {V:.17g}" + (f" xz vel {sense * rate * box['yz']:.17g}" if box["yz"] else "")
    return (["fix 1 all nve/sphere"] + (["fix 2 all enforce2d"] if dim == 2 else [])
            + [f"fix 3 all deform 1 {deform} remap v flip no", f"timestep {dt:.17g}",
               "thermo_style custom step pxy xy", "thermo 0"])


def create_atoms(lmp, pos, types=None) -> None:
    """Create one atom per row of ``pos`` (n, 2 or 3) with IDs 1..n on every rank (collective).

    ``types``: the atom type of each (n,), default all 1.
    """
    n, dim = pos.shape
    x = np.zeros((n, 3))
    x[:, :dim] = pos
    kinds = [1] * n if types is None else [int(t) for t in types]
    made = lmp.create_atoms(n, list(range(1, n + 1)), kinds, x.ravel().tolist())
    total = int(lmp.get_natoms())
    if total != n:
        raise RuntimeError(f"LAMMPS created {total} of {n} atoms (create_atoms returned {made})")


def gather(lmp, name="x", dim=3) -> np.ndarray:
    """A per-atom double vector of all atoms ordered by ID, shape (n, dim) (collective)."""
    n = int(lmp.get_natoms())
    data = lmp.gather_atoms(name, 1, 3)
    return np.ctypeslib.as_array(data).reshape(n, 3)[:, :dim].copy()


def snapshot(lmp) -> dict:
    """The exact dynamical state by atom ID: ``x``, ``v``, ``omega`` (n, 3) float and ``image`` (n, 3) int (collective)."""
    n = int(lmp.get_natoms())
    out = {k: np.ctypeslib.as_array(lmp.gather_atoms(k, 1, 3)).reshape(n, 3).copy() for k in ("x", "v", "omega")}
    out["image"] = np.ctypeslib.as_array(lmp.gather_atoms("image", 0, 3)).reshape(n, 3).astype(np.int32)
    return out


def restore(lmp, snap) -> None:
    """Set x, v, omega and the image flags of every atom from :func:`snapshot` (collective).

    ``write_restart`` and ``read_restart`` map positions through LAMMPS's
    fractional (lamda) coordinates, which changes them in the last bit; putting
    the snapshot back makes a run that wrote a restart, and a run resumed from
    it, continue bit for bit like one that did neither.
    """
    for k in ("x", "v", "omega"):
        lmp.scatter_atoms(k, 1, 3, np.ctypeslib.as_ctypes(np.ascontiguousarray(snap[k], dtype=np.float64).ravel()))
    lmp.scatter_atoms("image", 0, 3, np.ctypeslib.as_ctypes(np.ascontiguousarray(snap["image"], dtype=np.int32).ravel()))


def probe_contact_law(dim=2, delta=0.05, vn=1e-3, e=RESTITUTION, kn=KN) -> dict:
    """Measure LAMMPS's normal force and damping on two particles (``run 0``), in 2D or 3D.

    Two unit spheres overlap by ``delta`` along x; at rest the force is the
    Hertz force, with an approaching normal velocity ``vn`` the extra force is
    ``eta vn``. Collective on every rank of MPI_COMM_WORLD.

    Returns
    -------
    dict
        ``F_over_delta32`` (1 for k_n = 2), ``eta`` (measured), ``eta_paper``
        (:func:`~yieldphonon.dem.contact.tsuji_eta`), ``eta_ratio``, ``mass``,
        ``pe`` (0 for granular styles), ``version``, ``dim``.
    """
    lmp = new_instance()
    try:
        box = {"lx": 10.0, "ly": 10.0, "lz": 10.0, "xy": 0.0, "xz": 0.0, "yz": 0.0}
        lmp.commands_string(box_commands(box, dim))
        z = 0.0 if dim == 2 else 2.0
        create_atoms(lmp, np.array([[2.0, 2.0, z], [3.0 - delta, 2.0, z]])[:, :dim])
        fixes = "fix 1 all nve/sphere\n" + ("fix 2 all enforce2d\n" if dim == 2 else "")
        lmp.commands_string(granular_commands(kn, e) + fixes + "timestep 0.1\nthermo_style custom step pe pxy\nrun 0\n")
        f = gather(lmp, "f")
        lmp.command("variable m1 equal mass[1]")
        mass = float(lmp.extract_variable("m1"))
        pe = float(lmp.get_thermo("pe"))
        fel = -f[0, 0]
        lmp.command(f"set atom 2 vx {-vn:.17g}")
        lmp.command("run 0")
        f2 = gather(lmp, "f")
        eta = (-f2[0, 0] - fel) / vn
        version = int(lmp.version())
    finally:
        lmp.close()
    eta_p = float(tsuji_eta(e, delta))
    return {"F_over_delta32": fel / delta**1.5, "eta": eta, "eta_paper": eta_p, "eta_ratio": eta / eta_p,
            "mass": mass, "pe": pe, "version": version, "dim": dim}


def probe_tilt_pairing(cell, gamma=0.05, rate=1e-4, dt=0.1) -> dict:
    """Which box does the stress of a ``fix deform`` step belong to? (2D or 3D, one MD step).

    The affinely sheared crystal of ``cell`` with its streaming velocity,
    ``damping velocity`` with coefficient 0 (a purely elastic virial), one step
    at a large rate; LAMMPS's ``-pxy`` is compared with the pair-sum stress
    (:class:`~yieldphonon.dem.pairs.PairSystem`) of the same positions in the
    printed box and in the box one step earlier.

    Returns
    -------
    dict
        ``sigma_lammps``, ``sigma_prev_box``, ``sigma_printed_box``, ``tilt_steps``
        (the printed tilt advance in units of gamma_dot dt l_y: 1).
    """
    from yieldphonon.dem.pairs import PairSystem

    model = cell.model
    box = cell.lammps_box(gamma)
    pos = cell.positions(gamma)
    lammps = load_lammps()
    lmp = new_instance()
    try:
        lmp.commands_string(box_commands(box, cell.dim))
        create_atoms(lmp, pos)
        lmp.commands_string(granular_commands(KN, 0.0).replace("damping tsuji", "damping velocity"))
        ybar = float(pos[:, 1].mean())
        lmp.commands_string(f"variable vx atom {rate:.17g}*(y-{ybar:.17g})\nvelocity all set v_vx 0.0 0.0 units box\n")
        V = rate * box["ly"]
        deform = f"xy vel {V:.17g}" + (f" xz vel {rate * box['yz']:.17g}" if box["yz"] else "")
        lmp.commands_string(
            "fix 1 all nve/sphere\n" + ("fix 2 all enforce2d\n" if cell.dim == 2 else "")
            + f"fix 3 all deform 1 {deform} remap v flip no\ntimestep {dt:.17g}\n"
            + "compute pv all pressure NULL virial\nthermo_style custom step xy c_pv[4]\nthermo 0\nrun 1\n")
        xy = float(lmp.get_thermo("xy"))
        pxy = float(lmp.numpy.extract_compute("pv", lammps.LMP_STYLE_GLOBAL, lammps.LMP_TYPE_VECTOR)[3])
        p = gather(lmp, "x", cell.dim)
    finally:
        lmp.close()
    step = rate * dt * box["ly"]
    g_print = (xy - cell.lammps_box(0.0)["xy"]) / box["ly"]
    H_print, H_prev = cell.box(g_print), cell.box(g_print - rate * dt)
    return {"sigma_lammps": -pxy, "sigma_prev_box": float(PairSystem(model, H_prev).stress(p)[0, 1]),
            "sigma_printed_box": float(PairSystem(model, H_print).stress(p)[0, 1]), "tilt_steps": (xy - box["xy"]) / step}
