r"""The LAMMPS-engine run as files: ``data.lmp`` and ``in.shear`` for a plain ``lmp`` (``dem --write-input DIR``).

:func:`protocol` turns a job (:func:`yieldphonon.dem.job.make_job`) into the
commands of a fresh run, in the order the engine sends them (:mod:`.md`), from
the command builders of :mod:`yieldphonon.dem.lammps` (``setup_lines``,
``region_lines``, ``granular_lines``, ``velocity_lines``, ``shear_lines``) that
the engine calls too: one list, used by :meth:`Protocol.deck` for the written
deck and by :mod:`.neardrop` for a replay through the Python module.
:func:`write_deck` validates like :func:`~yieldphonon.dem.run.run_dem`
(the same limits and messages) and writes, without running:

``DIR/data.lmp``
    The start configuration: the affinely sheared crystal at gamma_start plus
    the seeded displacements (the exact floats the engine creates, to 17
    digits), ``atom_style sphere`` (id type diameter density x y z), the
    periodic box with its tilt (``xy xz yz``). A crystal with a basis
    (:class:`~yieldphonon.dem.basis_cell.BasisCell`) has one atom type per site,
    each with its species' diameter and the density of its mass.
``DIR/in.shear``
    The engine's commands with ``read_data data.lmp`` in place of its
    ``region`` / ``create_box`` / library ``create_atoms``, then the sampling:
    ``run 0`` and one ``run k`` per sample interval (the engine's chunks; a
    ``label`` / ``jump SELF`` loop), each followed by one row of
    ``DIR/curve.csv``.

Run it inside DIR: ``lmp -in in.shear`` or ``mpiexec -n P lmp -in in.shear``
(the file names are relative, so the directory can be moved; ``jump SELF``
needs ``-in``, not ``lmp < in.shear``).

``curve.csv`` has the columns of the package's ``--out`` CSV
(:data:`~yieldphonon.dem.result.CSV_COLUMNS`), ``read_curve`` reads it:
``gamma`` = (xy - xy_0) / l_y minus one step's strain (the stress of a step
belongs to the previous step's tilt; the first row has no shift), exactly the
engine's expression; ``sigma_xy = -pxy``; ``contacts`` from ``compute
contact/atom`` (pairs closer than d); ``step``. ``energy`` is ``nan``: granular
pair styles report no energy, the package computes it from the positions.
The deck's own lines (two computes, ``thermo_style`` with their sum, the
``print``s) only read the state. On one rank the deck's curve equals the
package's bit for bit (tests/dem/test_lammps_deck.py); on other rank counts it
differs by rounding, amplified after the instability.

Not in the deck: restarts, ``stop_after_drop`` (refused here: the deck runs to
gamma_end) and the two-particle probe; the Tsuji restitution passed
(``restitution_passed``) is the probe's, for the LAMMPS version that wrote the
deck, which the header names.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re

import numpy as np

from yieldphonon.dem.basis_cell import BasisCell
from yieldphonon.dem.boxes import build_cell
from yieldphonon.dem.cell import Cell
from yieldphonon.dem.contact import KN
from yieldphonon.errors import ParameterError, check_finite, check_int

__all__ = ["CURVE_FILE", "DATA_FILE", "INPUT_FILE", "Deck", "Protocol", "plan", "protocol", "restitution_passed",
           "write_deck"]

DATA_FILE = "data.lmp"
INPUT_FILE = "in.shear"
CURVE_FILE = "curve.csv"
DENSITY = 6.0 / math.pi
"""read_data's density for mass 1 at diameter 1 (this LAMMPS takes 4 pi r^3 / 3 in 2D too; ``set mass`` follows)."""


def restitution_passed(dim, e):
    """(restitution to pass, LAMMPS version): the two-particle probe's compensation, as :func:`.md.drive` does."""
    from yieldphonon.dem.contact import restitution_for, version_factor
    from yieldphonon.dem.lammps import probe_contact_law

    probe = probe_contact_law(dim, e=e)
    if abs(probe["F_over_delta32"] - 1.0) > 1e-8:
        raise RuntimeError(f"LAMMPS hertz model: F/delta^1.5 = {probe['F_over_delta32']!r}, expected 1")
    return restitution_for(e, version_factor(probe["eta_ratio"])), int(probe["version"])


@dataclasses.dataclass(frozen=True, eq=False)
class Protocol:
    """The commands of a fresh LAMMPS run of ``job``, in the engine's order.

    Attributes
    ----------
    job : dict
    cell : Cell
    restitution_passed : float
        The Tsuji restitution given to LAMMPS (the paper's e, compensated for the version).
    lammps_version : int
    positions : ndarray, shape (n, dim)
        Start positions, atom IDs 1..n in row order (units d).
    setup, region, physics : list of str
        Before the box; ``region`` + ``create_box`` (the engine's, replaced by ``read_data`` in the deck); after
        the atoms (particles, pair style, neighbours, streaming velocity, fixes, time step, thermo).
    total, every : int
        MD steps of the run; steps per sample (the engine's ``run`` chunks: ``every``, ..., the remainder).
    xy0, ly, shift : float
        gamma of a sample = (xy - xy0) / ly - shift (shift 0 for the ``run 0`` sample).
    """

    job: dict
    cell: Cell
    restitution_passed: float
    lammps_version: int
    positions: np.ndarray
    setup: list
    region: list
    physics: list
    total: int
    every: int
    xy0: float
    ly: float
    shift: float

    @property
    def chunks(self) -> tuple:
        """(number of full chunks of ``every`` steps, the remaining steps)."""
        return divmod(self.total, self.every)

    def gamma_expr(self, first=False) -> str:
        """The LAMMPS expression of a sample's strain, the engine's ``(xy - xy0) / ly - shift`` operation for operation."""
        g = f"(xy-({self.xy0:.17g}))/({self.ly:.17g})"
        return g if first else f"{g}-({self.shift:.17g})"

    def sample_line(self, first=False) -> str:
        """The ``print`` of one row of ``curve.csv`` (the package's CSV columns)."""
        row = (f"$({self.gamma_expr(first)}:%.17g),$(-pxy:%.17g),nan,$(c_yp_contacts/2:%.0f),$(step:%.0f)")
        return f'print "{row}" append {CURVE_FILE} screen no'

    def data(self) -> str:
        """The text of ``data.lmp``: atoms (id type diameter density x y z) and the box with its tilt."""
        from yieldphonon.dem.lammps import z_range

        box, dim = self.cell.lammps_box(self.job["gamma_start"]), self.cell.dim
        zlo, zhi = z_range(box, dim)
        x = np.zeros((len(self.positions), 3))
        x[:, :dim] = self.positions
        title = (f"LAMMPS data file: yieldphonon dem --write-input, the start of the run at gamma = "
                 f"{self.job['gamma_start']:.17g} (atom_style sphere)")
        cell = self.cell
        types = cell.lammps_types() if isinstance(cell, BasisCell) else None
        lines = [title, "", f"{len(x)} atoms", f"{1 if types is None else len(types)} atom types", "",
                 f"0 {box['lx']:.17g} xlo xhi", f"0 {box['ly']:.17g} ylo yhi", f"{zlo:.17g} {zhi:.17g} zlo zhi",
                 f"{box['xy']:.17g} {box['xz']:.17g} {box['yz']:.17g} xy xz yz", "", "Atoms # sphere", ""]
        if not isinstance(cell, BasisCell) or types is None:
            lines += [f"{i} 1 1 {DENSITY:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for i, p in enumerate(x, start=1)]
        else:  # a crystal with a basis: type p + 1 for site p, its diameter, density = mass / (4 pi r^3 / 3)
            site = cell.site_index
            for i, p in enumerate(x, start=1):
                dia, mass = types[site[i - 1]]
                rho = mass / (math.pi * dia**3 / 6.0)
                lines.append(f"{i} {site[i - 1] + 1} {dia:.17g} {rho:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
        return "\n".join(lines) + "\n"

    def output_lines(self) -> list:
        """The deck's own lines before ``run 0``: the contact count and the header of ``curve.csv`` (read-only)."""
        from yieldphonon.dem.result import CSV_COLUMNS

        return ["compute yp_contact all contact/atom", "compute yp_contacts all reduce sum c_yp_contact",
                "thermo_style custom step pxy xy c_yp_contacts", "thermo 0",
                f'print "{",".join(CSV_COLUMNS)}" file {CURVE_FILE} screen no']

    def run_lines(self) -> list:
        """``run 0`` and the chunks, each followed by its sample row."""
        full, rest = self.chunks
        out = ["run 0", self.sample_line(first=True)]
        if full:
            out += [f"variable yp_chunk loop {full}", "label yp_chunks", f"run {self.every}", self.sample_line(),
                    "next yp_chunk", "jump SELF yp_chunks"]
        if rest:
            out += [f"run {rest}", self.sample_line()]
        return out

    def deck(self, header=()) -> str:
        """The text of ``in.shear`` (``header``: comment lines, made safe here)."""
        def comment(text):  # printable ASCII of a harmless set only: no '&' continuation, no quotes, no '$'
            return "# " + re.sub(r"[^A-Za-z0-9 .,:;=+\-*/()\[\]<>_|~^]", "?", str(text))

        lines = [comment(t) for t in header]
        lines += ["", *self.setup, f"read_data {DATA_FILE}", *self.physics, "",
                  comment("the samples: one row of curve.csv per chunk (these lines only read the state)"),
                  *self.output_lines(), *self.run_lines()]
        return "\n".join(lines) + "\n"


def protocol(job, restitution=None, lammps_version=None) -> Protocol:
    """The commands of a fresh run of ``job`` (``restitution``: the one to pass; None runs the probe)."""
    from yieldphonon.dem.job import md_steps, model_from_spec
    from yieldphonon.dem.lammps import granular_lines, region_lines, setup_lines, shear_lines, velocity_lines

    model = model_from_spec(job["model"])
    cell = build_cell(model, job["basis"])
    dim, sense, rate, dt, g0 = cell.dim, model.sense, job["rate"], job["dt"], job["gamma_start"]
    if restitution is None:
        restitution, lammps_version = restitution_passed(dim, job["restitution"])
    box, box0 = cell.lammps_box(g0), cell.lammps_box(0.0)
    types = cell.lammps_types() if isinstance(cell, BasisCell) else None  # a crystal with a basis: type per site
    physics = granular_lines(KN, restitution, types)
    if job["affine_velocity"]:
        physics += velocity_lines(sense * rate, float(cell.positions(g0)[:, 1].mean()))
    physics += shear_lines(dim, box, rate, dt, sense)
    return Protocol(job=job, cell=cell, restitution_passed=float(restitution), lammps_version=lammps_version,
                    positions=cell.positions(g0, noise=job["noise"], seed=job["seed"]), setup=setup_lines(dim),
                    region=region_lines(box, dim, 1 if types is None else len(types)), physics=physics, total=md_steps(g0, job["gamma_end"], rate, dt),
                    every=int(job["sample_every"]), xy0=float(box0["xy"]), ly=float(box0["ly"]),
                    shift=sense * rate * dt)


def plan(model, cells=None, gamma_start=None, gamma_end=None, rate=None, seed=0, *, dt=None, noise=1e-8,
         sample_dgamma=1e-6, restitution=0.5, affine_velocity=True, stop_after_drop=None, max_steps=None,
         max_particle_steps=None, max_particles=None):
    """Validate a LAMMPS-engine run as :func:`~yieldphonon.dem.run.run_dem` does; (job, cell, Hessian summary).

    Raises ParameterError (named) for what ``run_dem(model, "lammps", ...)`` refuses, before any work.
    """
    from yieldphonon.dem.job import make_job
    from yieldphonon.dem.lammps import check_potential
    from yieldphonon.dem.run import MAX_PARTICLES, _hessian, _model, check_lammps_box, md_schedule, strain_window

    model = _model(model)
    seed = check_int("seed", seed, minimum=0, maximum=2**63 - 1)
    noise = float(check_finite("noise", noise))
    if not 0 <= noise < 0.1:
        raise ParameterError("noise", f"must be in [0, 0.1) d, got {noise!r}")
    check_potential(model)
    if model.loading.name != "simple-shear":
        raise ParameterError("loading", f"the lammps engine shears by box tilt (simple shear), the model's loading "
                                        f"is {model.loading.name}: use engine='aqs'")
    limit = MAX_PARTICLES["lammps"] if max_particles is None else check_int("max_particles", max_particles, minimum=2)
    cell = build_cell(model, cells, max_particles=limit, limit_note=" (lammps engine)")
    check_lammps_box(cell)
    if isinstance(cell, BasisCell):
        cell.lammps_types()  # a crystal with a basis: refuses restricted contacts
    g0, g1, hess, _ = strain_window(model, cell, gamma_start, gamma_end)
    if hess is None:
        hess = _hessian(model, cell)[0]
    if not isinstance(affine_velocity, bool):
        raise ParameterError("affine_velocity", f"must be True or False, got {affine_velocity!r}")
    if stop_after_drop is not None:
        raise ParameterError("stop_after_drop", "the written deck runs to gamma_end (no drop detection in it)")
    rate, dt, sample_dgamma, restitution, _, _ = md_schedule(
        cell, g0, g1, rate=rate, dt=dt, sample_dgamma=sample_dgamma, restitution=restitution, max_steps=max_steps,
        max_particle_steps=max_particle_steps)
    job = make_job(model, cell, gamma_start=g0, gamma_end=g1, rate=rate, dt=dt, restitution=restitution, noise=noise,
                   seed=seed, sample_dgamma=sample_dgamma, affine_velocity=affine_velocity)
    return job, cell, hess


@dataclasses.dataclass
class Deck:
    """A written deck: where its files are and what they run.

    Attributes
    ----------
    directory, data, input, curve : str
        Absolute paths: DIR, DIR/data.lmp, DIR/in.shear, the DIR/curve.csv the deck writes when run.
    protocol : Protocol
    gamma_c_hessian : dict or None
        ``lattice_yield(model, S).summary()`` of the same periodic crystal.
    ranks : int
        The rank count of the suggested ``mpiexec`` line.
    """

    directory: str
    data: str
    input: str
    curve: str
    protocol: Protocol
    gamma_c_hessian: dict | None = None
    ranks: int = 1

    def commands(self) -> dict:
        """The shell lines that run the deck: ``serial`` and ``mpi`` (both from inside DIR)."""
        return {"serial": f"lmp -in {INPUT_FILE}", "mpi": f"mpiexec -n {max(2, self.ranks)} lmp -in {INPUT_FILE}"}

    def summary(self) -> dict:
        """JSON-ready; keys: directory, data, input, curve, run_in, commands, particles, md_steps, sample_every,
        samples, gamma_start, gamma_end, rate, dt, restitution, restitution_passed, lammps_version, job_key,
        gamma_c_hessian."""
        from yieldphonon.dem.job import job_key

        p, job = self.protocol, self.protocol.job
        full, rest = p.chunks
        gc = (self.gamma_c_hessian or {}).get("gamma_c")
        return {"directory": self.directory, "data": self.data, "input": self.input, "curve": self.curve,
                "run_in": self.directory, "commands": self.commands(), "particles": int(p.cell.particles),
                "md_steps": int(p.total), "sample_every": p.every, "samples": 1 + full + (1 if rest else 0),
                "gamma_start": job["gamma_start"], "gamma_end": job["gamma_end"], "rate": job["rate"],
                "dt": job["dt"], "restitution": job["restitution"], "restitution_passed": p.restitution_passed,
                "lammps_version": p.lammps_version, "job_key": job_key(job), "gamma_c_hessian": gc}

    def text(self) -> str:
        from yieldphonon._io import shown

        s = self.summary()
        return (f"wrote {shown(s['data'])} and {shown(s['input'])} ({s['particles']} particles, {s['md_steps']} MD "
                f"steps, a row of {CURVE_FILE} every {s['sample_every']}); run them inside {shown(s['directory'])}:\n"
                f"  {s['commands']['serial']}\n  {s['commands']['mpi']}")


def write_deck(model, directory, cells=None, gamma_start=None, gamma_end=None, rate=None, seed=0, *, ranks=1,
               name="directory", **protocol_kw) -> Deck:
    """Write ``directory/data.lmp`` and ``directory/in.shear`` of the LAMMPS-engine run; do not run it.

    Parameters
    ----------
    model, cells, gamma_start, gamma_end, rate, seed
        As :func:`~yieldphonon.dem.run.run_dem` with ``engine="lammps"``.
    directory : path
        Created if missing (its parent must exist); the two files are replaced atomically, nothing else is
        touched. Its name never enters the deck (the deck's paths are relative).
    ranks : int
        Only for the suggested ``mpiexec -n`` line.
    name : str
        The parameter named by errors about ``directory``.
    **protocol_kw
        ``dt``, ``noise``, ``sample_dgamma``, ``restitution``, ``affine_velocity``, ``max_steps``,
        ``max_particle_steps``, ``max_particles`` (:func:`plan`).

    Raises
    ------
    ParameterError
        As :func:`plan`; ``name``: ``directory`` is a file or cannot be written; ``engine``: no LAMMPS.
    """
    import yieldphonon
    from yieldphonon._io import atomic_write, check_writable, shown
    from yieldphonon.dem.lammps import load_lammps

    try:
        a_file = os.path.lexists(directory) and not os.path.isdir(directory)
    except (TypeError, ValueError):  # not a path at all: check_writable says so
        a_file = False
    if a_file:
        raise ParameterError(name, f"is a file, not a directory: {shown(directory)}")
    directory = check_writable(directory, name, directory=True)
    job, cell, hess = plan(model, cells, gamma_start, gamma_end, rate, seed, **protocol_kw)
    load_lammps()
    p = protocol(job)
    gc = "none" if hess is None else f"{hess['gamma_c']:.17g}"
    header = [
        (f"yieldphonon {yieldphonon.__version__}: the shear run of its LAMMPS engine (End Matter, DEM simulation), "
         f"the same commands it sends, for LAMMPS version {p.lammps_version}"),
        f"run inside this directory: lmp -in {INPUT_FILE}   or   mpiexec -n 2 lmp -in {INPUT_FILE}",
        (f"reads {DATA_FILE}, writes {CURVE_FILE}: gamma,sigma_xy,energy,contacts,step like dem --out "
         "(energy nan: granular styles report none)"),
        f"model: {model.label}; {cell.particles} particles, box S = {cell.supercell.tolist()}",
        (f"gamma {job['gamma_start']:.17g} to {job['gamma_end']:.17g} at rate {job['rate']:.17g}, dt "
         f"{job['dt']:.17g}, {p.total} steps; seed {job['seed']}, noise {job['noise']:.17g}"),
        (f"Tsuji restitution {job['restitution']:.17g} passed as {p.restitution_passed:.17g} (the alpha "
         "convention of this LAMMPS version)"),
        f"Hessian gamma_c of this crystal: {gc}"]
    paths = [os.path.join(directory, f) for f in (DATA_FILE, INPUT_FILE, CURVE_FILE)]
    try:
        os.makedirs(directory, exist_ok=True)
        atomic_write(paths[0], p.data())
        atomic_write(paths[1], p.deck(header))
    except OSError as exc:
        raise ParameterError(name, f"cannot write the deck: {exc.strerror or exc}") from None
    return Deck(directory=directory, data=paths[0], input=paths[1], curve=paths[2], protocol=p, gamma_c_hessian=hess,
                ranks=int(ranks))
