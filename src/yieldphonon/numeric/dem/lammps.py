"""The paper's DEM protocol in LAMMPS (End Matter "DEM simulation", eqmain:eom_dem).

Needs the optional extra ``pip install 'yieldphonon[dem]'`` (the PyPI ``lammps[mpi]``
wheel, LAMMPS 22 Jul 2025 update 4, which ships the GRANULAR package). Its shared
library links ``libmpi.so.12`` from the ``mpich`` wheel in the environment's
``lib/``; :func:`load_lammps` preloads that file with ``RTLD_GLOBAL`` so that users
never set ``LD_LIBRARY_PATH``.

Protocol (d = m = κ = 1)
------------------------
``atom_style sphere``, 2D, triclinic periodic box spanned by ``N_x s_1`` and
``N_y s_2`` (:func:`~yieldphonon.numeric.dem.common.lattice_box`), diameter 1 and
per-atom mass set to 1 explicitly (the 2D default density gives another mass);
``pair_style granular`` with

* ``hertz k_n e`` normal model, ``k_n = 2κ``: LAMMPS's Hertz force is
  ``k_n a δ`` with contact radius ``a = √(R_eff δ)``, ``R_eff = d/4``, so
  ``F = κ δ^{3/2}``;
* ``damping tsuji`` with restitution ``e = 0.5``: ``η = α(e) √(m_eff F/δ)`` with
  ``m_eff = m/2``, i.e. the paper's ``η = α √(m κ δ^{1/2}/2)``, ``α(0.5) ≈ 0.34074``.
  The LAMMPS development source multiplies α by √2 ("effective mass convention");
  :func:`probe_contact_law` measures the damping on two particles and
  :func:`run_lammps` compensates by choosing the restitution ``e'`` with
  ``√2 α(e') = α(e)`` if it finds the factor, so the physics is the paper's on
  either version;
* ``tangential linear_nohistory 0 0``: frictionless.

``fix nve/sphere``, ``fix enforce2d``, ``fix deform … xy erate γ̇ remap v flip no``
(default γ̇ = 1e-8), ``timestep 0.1``, uniform random displacements of amplitude
``1e-8 d`` (seeded). A run may start at ``gamma_start`` from the affinely sheared
perfect crystal, which is exact below yield; the particles then get the affine
streaming velocity ``v_x = γ̇ (y − ȳ)`` so that the shear is steady from the first
step (from rest the boundary would launch a shear wave).

Facts this module relies on (checked by the tests)
--------------------------------------------------
* the granular pair style reports zero potential energy: the energy and the
  contact count are computed here from the positions;
* the tilt that thermo prints at step n has already been advanced by
  ``fix deform``'s end-of-step update, while the virial of step n was computed in
  the box of step n − 1: each stress is paired with the previous step's strain;
* LAMMPS's 2D pressure is normalised by the area ``L_x L_y``, so
  ``σ_xy = −pxy`` is the package's convention (positive under positive shear)
  with the paper's ``L_x L_y d`` normalisation, d = 1.
"""

from __future__ import annotations

import ctypes
import glob
import math
import os
import sys
import time

import numpy as np

from yieldphonon.errors import ParameterError, check_finite, check_h, check_int, check_positive
from yieldphonon.numeric.dem.common import (
    Box,
    DemResult,
    contact_count,
    lattice_box,
    lattice_positions,
    pair_energy,
    pair_sigma_xy,
    tsuji_alpha,
    tsuji_eta,
)

__all__ = [
    "load_lammps",
    "new_instance",
    "probe_contact_law",
    "probe_tilt_pairing",
    "run_lammps",
    "check_potential",
    "PINNED_VERSION",
]

PINNED_VERSION = 20250722
"""``lammps.version()`` of the wheel the extra pins (22 Jul 2025, update 4)."""

INSTALL_HINT = "LAMMPS is not installed: pip install 'yieldphonon[dem]'"

_MPI_HANDLE = None


def check_potential(potential) -> None:
    """Raise a ParameterError named ``--potential`` unless ``potential`` is Hertz.

    The engine's contact law is LAMMPS's ``pair_style granular`` ``hertz`` model;
    other potentials run with the AQS engine.
    """
    if potential != "hertz":
        raise ParameterError(
            "--potential", f"the lammps engine is Hertz-only (pair_style granular hertz), got {potential!r}; use --engine aqs"
        )


def _find_libmpi():
    cands = [os.path.join(sys.prefix, "lib", "libmpi.so.12")]
    try:  # wherever the mpich wheel put it
        from importlib import metadata

        for f in metadata.files("mpich") or ():
            if os.path.basename(str(f)) == "libmpi.so.12":
                cands.append(str(f.locate()))
    except Exception:  # noqa: BLE001 - no mpich distribution: try the glob below
        pass
    cands += glob.glob(os.path.join(sys.prefix, "lib*", "**", "libmpi.so.12"), recursive=True)
    for c in cands:
        if os.path.exists(c):
            return os.path.realpath(c)
    return None


def load_lammps():
    """Import the ``lammps`` module after preloading the mpich wheel's ``libmpi.so.12``.

    Returns
    -------
    module
        The ``lammps`` Python module.

    Raises
    ------
    ParameterError
        Named ``--engine``, with the install hint, if LAMMPS cannot be loaded.
    """
    global _MPI_HANDLE
    if _MPI_HANDLE is None:
        path = _find_libmpi()
        if path is not None:
            try:
                _MPI_HANDLE = ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
            except OSError:
                _MPI_HANDLE = False
    try:
        import lammps  # noqa: PLC0415 - optional extra
    except ImportError:
        raise ParameterError("--engine", INSTALL_HINT) from None
    return lammps


def new_instance():
    """A LAMMPS instance with log and screen output off.

    Raises
    ------
    ParameterError
        If the library cannot be loaded (e.g. ``libmpi.so.12`` missing).
    """
    lammps = load_lammps()
    try:
        return lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    except OSError as exc:
        raise ParameterError("--engine", f"{INSTALL_HINT} (loading it failed: {exc})") from None


def _setup_commands(box: Box) -> str:
    return f"""
units lj
dimension 2
atom_style sphere
boundary p p p
atom_modify map array
comm_modify vel yes
region box prism 0 {box.lx:.17g} 0 {box.ly:.17g} -0.5 0.5 {box.xy:.17g} 0 0 units box
create_box 1 box
"""


def _granular_commands(kn: float, e: float) -> str:
    return f"""
set type 1 diameter 1.0
set type 1 mass 1.0
pair_style granular
pair_coeff * * hertz {kn:.17g} {e:.17g} damping tsuji tangential linear_nohistory 0.0 0.0
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
"""


def probe_contact_law(delta: float = 0.05, vn: float = 1e-3, e: float = 0.5, kn: float = 2.0) -> dict:
    """Measure LAMMPS's normal force and damping on two particles (``run 0``).

    Two unit spheres overlap by ``delta`` along x; with zero velocities the force
    is the Hertz force, with an approaching normal velocity ``vn`` the extra force
    is ``η vn``.

    Returns
    -------
    dict
        ``F_over_delta32`` (1 for ``k_n = 2κ``), ``eta`` (measured), ``eta_paper``
        (:func:`~yieldphonon.numeric.dem.common.tsuji_eta`), ``eta_ratio``,
        ``mass`` (per-atom), ``pe`` (the pair style's potential energy, which is
        0 for granular styles) and ``version``.
    """
    lmp = new_instance()
    try:
        lmp.commands_string(
            _setup_commands(Box(10.0, 10.0, 0.0))
            + "create_atoms 1 single 2.0 2.0 0.0 units box\n"
            + f"create_atoms 1 single {3.0 - delta:.17g} 2.0 0.0 units box\n"
            + _granular_commands(kn, e)
            + "fix 1 all nve/sphere\nfix 2 all enforce2d\ntimestep 0.1\n"
            + "thermo_style custom step pe pxy\nrun 0\n"
        )
        f = np.array(lmp.numpy.extract_atom("f")[:2, :2])
        mass = float(lmp.numpy.extract_atom("rmass")[0])
        pe = float(lmp.get_thermo("pe"))
        fel = -f[0, 0]
        v = lmp.numpy.extract_atom("v")
        v[1, 0] = -vn  # approach
        lmp.command("run 0")
        f2 = np.array(lmp.numpy.extract_atom("f")[:2, :2])
        eta = (-f2[0, 0] - fel) / vn
        version = int(lmp.version())
    finally:
        lmp.close()
    eta_p = float(tsuji_eta(e, delta))
    return {
        "F_over_delta32": fel / delta**1.5,
        "eta": eta,
        "eta_paper": eta_p,
        "eta_ratio": eta / eta_p,
        "mass": mass,
        "pe": pe,
        "version": version,
    }


def probe_tilt_pairing(h: float = 0.05, N: int = 6, gamma: float = 0.05, rate: float = 1e-4, dt: float = 0.1) -> dict:
    """Which box does the stress of a ``fix deform`` step belong to?

    One MD step of the affinely sheared lattice (affine streaming velocity,
    ``damping velocity`` with coefficient 0, so the virial is purely elastic) at a large rate; LAMMPS's
    virial ``σ_xy = −pxy`` is compared with :func:`~yieldphonon.numeric.dem.common.pair_sigma_xy`
    of the same positions in the printed box and in the box one step earlier.

    Returns
    -------
    dict
        ``sigma_lammps``, ``sigma_prev_box``, ``sigma_printed_box`` and
        ``tilt_steps`` (printed tilt advance in units of ``γ̇ dt L_y``, 1 after one
        step).
    """
    lammps = load_lammps()
    box = lattice_box(h, N, N, gamma)
    pos = lattice_positions(h, N, N, gamma)
    lmp = new_instance()
    try:
        cmds = _setup_commands(box)
        cmds += "".join(f"create_atoms 1 single {float(x):.17g} {float(y):.17g} 0.0 units box\n" for x, y in pos)
        cmds += _granular_commands(2.0, 0.0).replace("damping tsuji", "damping velocity")
        lmp.commands_string(cmds)
        x = lmp.numpy.extract_atom("x")
        v = lmp.numpy.extract_atom("v")
        v[: N * N, 0] = rate * (x[: N * N, 1] - x[: N * N, 1].mean())
        lmp.commands_string(
            f"""
fix 1 all nve/sphere
fix 2 all enforce2d
fix 3 all deform 1 xy erate {rate:.17g} remap v flip no
timestep {dt:.17g}
compute pv all pressure NULL virial
thermo_style custom step xy c_pv[4]
run 1
"""
        )
        xy = float(lmp.get_thermo("xy"))
        pv = lmp.numpy.extract_compute("pv", lammps.LMP_STYLE_GLOBAL, lammps.LMP_TYPE_VECTOR)
        pxy = float(pv[3])
        p = np.array(lmp.numpy.extract_atom("x")[: N * N, :2])
    finally:
        lmp.close()
    step = rate * dt * box.ly
    return {
        "sigma_lammps": -pxy,
        "sigma_prev_box": pair_sigma_xy(p, Box(box.lx, box.ly, xy - step)),
        "sigma_printed_box": pair_sigma_xy(p, Box(box.lx, box.ly, xy)),
        "tilt_steps": (xy - box.xy) / step,
    }


def _restitution_for(e: float, factor: float) -> float:
    """Restitution ``e'`` with ``factor · α(e') = α(e)`` (α decreasing on [0, 1])."""
    if abs(factor - 1.0) < 1e-9:
        return e
    from scipy.optimize import brentq

    target = tsuji_alpha(e) / factor
    return float(brentq(lambda x: tsuji_alpha(x) - target, 0.0, 1.0, xtol=1e-15))


def run_lammps(
    h: float = 0.05,
    N: int = 6,
    gamma_start: float | None = None,
    gamma_end: float | None = None,
    *,
    Ny: int | None = None,
    rate: float = 1e-8,
    dt: float = 0.1,
    e: float = 0.5,
    noise: float = 1e-8,
    sample_dgamma: float = 1e-6,
    stop_after_drop: float | None = None,
    affine_velocity: bool = True,
    seed: int = 0,
    progress: bool = False,
    potential: str = "hertz",
) -> DemResult:
    """Shear the crystal in LAMMPS at constant rate (engine ``"lammps"``).

    Parameters
    ----------
    h : float
        Overlap parameter; spacing ``a = (1 − h) d``.
    N : int
        ``N_x`` (and ``N_y`` unless given).
    gamma_start : float, optional
        Initial strain (default 0): the affinely sheared perfect crystal.
    gamma_end : float, optional
        Final strain; default
        :func:`~yieldphonon.numeric.dem.aqs.default_gamma_end`.
    Ny : int, optional
    rate : float
        Shear rate γ̇ (``fix deform … erate``), per unit time (d = m = κ = 1).
    dt : float
        Time step.
    e : float
        Restitution coefficient of the Tsuji damping.
    noise : float
        Amplitude (in d) of the uniform random initial displacements.
    sample_dgamma : float
        Strain between samples (rounded to whole time steps, at least 1).
    stop_after_drop : float, optional
        Stop this much strain after the first detected stress drop (default: run
        to ``gamma_end``). Detection as :meth:`DemResult.drop`.
    affine_velocity : bool
        Start with the streaming velocity ``v_x = γ̇ (y − ȳ)`` (module docstring).
    seed : int
        Seed of the random displacements.
    progress : bool
        tqdm bar on stderr.
    potential : str
        Must be ``"hertz"`` (:func:`check_potential`).

    Returns
    -------
    DemResult
        ``gamma`` is the strain each stress belongs to (previous step's tilt),
        ``sigma_xy = −pxy`` including LAMMPS's kinetic part, ``energy`` and
        ``contacts`` from the positions; ``steps`` counts MD steps; ``meta`` holds
        the LAMMPS version, the measured contact-law probe and the restitution
        actually passed to LAMMPS.
    """
    check_potential(potential)
    check_h(h)
    Nx = check_int("N", N, minimum=3)
    Ny = Nx if Ny is None else check_int("Ny", Ny, minimum=3)
    g0 = 0.0 if gamma_start is None else float(check_finite("gamma_start", gamma_start))
    if gamma_end is None:
        from yieldphonon.numeric.dem.aqs import default_gamma_end

        g1 = default_gamma_end(h, Nx, Ny)
    else:
        g1 = float(check_finite("gamma_end", gamma_end))
    if not g1 > g0:
        raise ParameterError("gamma_end", f"must be > gamma_start = {g0:g}, got {g1!r}")
    check_positive("rate", rate)
    check_positive("dt", dt)
    check_positive("sample_dgamma", sample_dgamma)

    t_start = time.perf_counter()
    probe = probe_contact_law(e=e)
    if abs(probe["F_over_delta32"] - 1.0) > 1e-8:
        raise RuntimeError(f"LAMMPS hertz model: F/delta^1.5 = {probe['F_over_delta32']!r}, expected 1")
    ratio = probe["eta_ratio"]
    if abs(ratio - 1.0) < 1e-6:
        factor = 1.0
    elif abs(ratio - math.sqrt(2.0)) < 1e-6:
        factor = math.sqrt(2.0)
    else:
        raise RuntimeError(f"LAMMPS tsuji damping is {ratio!r} times the paper's eta; unknown version")
    e_used = _restitution_for(e, factor)

    box = lattice_box(h, Nx, Ny, g0)
    rng = np.random.default_rng(seed)
    pos = lattice_positions(h, Nx, Ny, g0) + rng.uniform(-noise, noise, size=(Nx * Ny, 2))
    n_atoms = Nx * Ny
    every = max(1, int(round(sample_dgamma / (rate * dt))))
    total = max(1, int(math.ceil((g1 - g0) / (rate * dt) - 1e-6)))
    xy0 = box.xy - g0 * box.ly  # tilt of the unsheared lattice box

    lmp = new_instance()
    gam, sig, ene, con = [], [], [], []
    bar = None
    steps = 0
    try:
        cmds = _setup_commands(box)
        cmds += "".join(f"create_atoms 1 single {float(x):.17g} {float(y):.17g} 0.0 units box\n" for x, y in pos)
        cmds += _granular_commands(2.0, e_used)
        lmp.commands_string(cmds)
        if lmp.extract_global("natoms") != n_atoms:
            raise RuntimeError("LAMMPS lost atoms while creating the lattice")
        if affine_velocity:
            x = lmp.numpy.extract_atom("x")
            v = lmp.numpy.extract_atom("v")
            v[:n_atoms, 0] = rate * (x[:n_atoms, 1] - x[:n_atoms, 1].mean())
            v[:n_atoms, 1] = 0.0
        lmp.commands_string(
            f"""
fix 1 all nve/sphere
fix 2 all enforce2d
fix 3 all deform 1 xy erate {rate:.17g} remap v flip no
timestep {dt:.17g}
thermo_style custom step pxy xy
thermo {every}
run 0 start 0 stop {total}
"""
        )

        def sample(step_gamma_shift):
            pxy = float(lmp.get_thermo("pxy"))
            xy = float(lmp.get_thermo("xy"))
            g = (xy - xy0) / box.ly - step_gamma_shift
            b = Box(box.lx, box.ly, xy0 + g * box.ly)
            p = np.array(lmp.numpy.extract_atom("x")[:n_atoms, :2])
            gam.append(g)
            sig.append(-pxy)
            ene.append(pair_energy(p, b))
            con.append(contact_count(p, b))

        sample(0.0)  # run 0: no deform update yet
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=total, desc="lammps", unit="step", leave=False, unit_scale=True)
        drop_at = None
        smax = abs(sig[0])
        while steps < total:
            k = min(every, total - steps)
            # start/stop keep fix deform's time origin at step 0 across the chunks
            # (with "pre no" and without them its ramp restarts every chunk)
            lmp.command(f"run {k} start 0 stop {total} pre no post no")
            steps += k
            sample(rate * dt)
            if bar is not None:
                bar.update(k)
            smax = max(smax, abs(sig[-1]))
            if drop_at is None and sig[-1] < sig[-2] - 0.05 * smax:
                drop_at = gam[-2]
            if stop_after_drop is not None and drop_at is not None and gam[-1] >= drop_at + stop_after_drop:
                break
    finally:
        if bar is not None:
            bar.close()
        lmp.close()

    return DemResult(
        gamma=np.array(gam),
        sigma_xy=np.array(sig),
        energy=np.array(ene),
        contacts=np.array(con),
        engine="lammps",
        steps=steps,
        seconds=time.perf_counter() - t_start,
        meta={
            "potential": "hertz",
            "h": h,
            "Nx": Nx,
            "Ny": Ny,
            "gamma_start": g0,
            "gamma_end": g1,
            "rate": rate,
            "dt": dt,
            "restitution": e,
            "restitution_passed": e_used,
            "tsuji_factor": factor,
            "noise": noise,
            "seed": seed,
            "sample_every": every,
            "lammps_version": probe["version"],
            "probe": probe,
        },
    )
