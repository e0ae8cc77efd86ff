"""The one entry point of the DEM engines: :func:`run_dem` (Fig. 2b; End Matter "DEM simulation").

Every argument is checked before any work starts (ParameterError naming the
parameter), including the size of the work: a run whose estimated MD steps
``|gamma_end - gamma_start| / (rate dt)`` exceed ``max_steps``, or whose
particle-steps exceed ``max_particle_steps``, is refused unless the caller
raises the limit; so is a box beyond ``max_particles``.
"""

from __future__ import annotations

import math

from yieldphonon._timing import logged
from yieldphonon.dem.basis_cell import BasisCell
from yieldphonon.dem.boxes import build_cell
from yieldphonon.dem.mpi import max_ranks
from yieldphonon.dem.progress import Monitor
from yieldphonon.dem.result import DemInterrupted, DemResult
from yieldphonon.errors import NoYieldError, ParameterError, check_finite, check_int, check_positive

__all__ = ["run_dem", "ENGINES", "RATE_RANGE", "MAX_MD_STEPS", "MAX_PARTICLE_STEPS", "MAX_AQS_STEPS",
           "MAX_PARTICLES", "MAX_SAMPLES", "DEFAULT_RATE", "DEFAULT_DT", "AUTO_RESTART_WORK"]

ENGINES = ("aqs", "lammps")
RATE_RANGE = (1e-12, 1e-2)
"""Shear rates accepted by the LAMMPS engine (units sqrt(kappa/m) d^{...} = 1 here)."""
DEFAULT_RATE = 1e-8
"""The paper's gamma_dot."""
DEFAULT_DT = 0.1
"""The paper's time step."""
MAX_MD_STEPS = 10**9
"""Default ``max_steps`` of the LAMMPS engine (the paper's 2D protocol needs 1.4e8)."""
MAX_PARTICLE_STEPS = 10**12
"""Default ``max_particle_steps``: MD steps times particles (about a week of one core)."""
MAX_AQS_STEPS = 10**6
"""Default ``max_steps`` of the AQS engine (strain steps)."""
MAX_PARTICLES = {"aqs": 50_000, "lammps": 2_000_000}
"""Default ``max_particles`` per engine."""
MAX_SAMPLES = 10**6
"""Most samples of a LAMMPS curve (the paper's protocol has 1.4e5)."""
AUTO_RESTART_WORK = 3 * 10**9
"""Runs with more particle-steps than this (a few minutes) keep restarts in the cache when restart_dir is None."""


def _model(model):
    from yieldphonon.model import Model
    from yieldphonon.model.basis_model import BasisModel

    if not isinstance(model, (Model, BasisModel)):
        raise ParameterError("model", f"must be a yieldphonon.model.Model or BasisModel, got {type(model).__name__}")
    return model


def _opt_float(name, value, default):
    return default if value is None else float(check_finite(name, value))


def _hessian(model, cell):
    if isinstance(cell, BasisCell):  # a crystal with a basis: the relaxed path's supercell Hessian
        from yieldphonon.dem.basis_cell import supercell_yield

        try:
            return supercell_yield(cell), None
        except NoYieldError as exc:
            return None, str(exc)
    from yieldphonon.numeric.lattice import lattice_yield

    try:
        ly = lattice_yield(model, cell.supercell)
    except NoYieldError as exc:
        return None, str(exc)
    s = ly.summary()
    s["gamma_c"] = float(ly.gamma_c)
    return s, None


def check_lammps_box(cell) -> None:
    """ParameterError unless ``cell`` has a LAMMPS box (first edge along x, second in the xy plane)."""
    if not cell.lammps_compatible:
        given = cell.kind == "given"
        raise ParameterError("cells" if given else "orientation",
                             "LAMMPS needs a box with its first edge along x and its second in the xy plane; "
                             + ("this supercell matrix does not give one" if given else
                                "this orientation has no such lattice box") + ": use engine='aqs'")


def strain_window(model, cell, gamma_start, gamma_end):
    """(g0, g1, hess, why): the strains of a run (gamma_end default 1.25 times the Hessian yield strain of the
    periodic crystal, which ``hess`` then holds; ``why`` a reason it has none), checked against the loading sense."""
    g0 = _opt_float("gamma_start", gamma_start, 0.0)
    model.check_gamma(g0, "gamma_start")
    hess = why = None
    if gamma_end is None:
        hess, why = _hessian(model, cell)
        if hess is None:
            raise ParameterError("gamma_end", f"no default: {why}")
        g1 = 1.25 * hess["gamma_c"]
        if abs(g1) > model.gamma_max:
            g1 = math.copysign(model.gamma_max, g1)
    else:
        g1 = float(check_finite("gamma_end", gamma_end))
        model.check_gamma(g1, "gamma_end")
    if not model.sense * (g1 - g0) > 0:
        raise ParameterError("gamma_end", f"must lie beyond gamma_start = {g0:g} in the loading sense "
                                          f"({model.loading.sense_name}), got {g1!r}")
    return g0, g1, hess, why


def md_schedule(cell, g0, g1, *, rate, dt, sample_dgamma, restitution, max_steps, max_particle_steps):
    """(rate, dt, sample_dgamma, restitution, steps, every) of an MD run, each checked (named ParameterError)."""
    from yieldphonon.dem.job import md_steps

    rate = _opt_float("rate", rate, DEFAULT_RATE)
    if not RATE_RANGE[0] <= rate <= RATE_RANGE[1]:
        raise ParameterError("rate", f"must be in [{RATE_RANGE[0]:g}, {RATE_RANGE[1]:g}], got {rate!r}")
    dt = _opt_float("dt", dt, DEFAULT_DT)
    if not 0 < dt <= 1:
        raise ParameterError("dt", f"must be in (0, 1] (time step, units sqrt(m d^2/kappa)), got {dt!r}")
    sample_dgamma = float(check_positive("sample_dgamma", sample_dgamma))
    restitution = float(check_finite("restitution", restitution))
    if not 0 < restitution <= 1:
        raise ParameterError("restitution", f"must be in (0, 1], got {restitution!r}")
    steps = md_steps(g0, g1, rate, dt)
    cap = MAX_MD_STEPS if max_steps is None else check_int("max_steps", max_steps, minimum=1)
    if steps > cap:
        raise ParameterError("rate", f"the run needs {steps:.3g} MD steps ((gamma_end - gamma_start) / (rate dt)), "
                                     f"more than max_steps = {cap:.3g}: raise the rate or max_steps")
    pcap = check_int("max_particle_steps", MAX_PARTICLE_STEPS if max_particle_steps is None else max_particle_steps,
                     minimum=1)
    if steps * cell.particles > pcap:
        raise ParameterError("rate", f"{steps:.3g} MD steps x {cell.particles} particles exceeds "
                                     f"max_particle_steps = {pcap:.3g} (days of CPU): raise it to insist")
    every = max(1, round(sample_dgamma / (rate * dt)))
    if steps / every > MAX_SAMPLES:
        raise ParameterError("sample_dgamma", f"{steps / every:.3g} samples (at most {MAX_SAMPLES:.0e}; each costs a "
                                              "gather and a pair sum): raise sample_dgamma")
    return rate, dt, sample_dgamma, restitution, steps, every


@logged
def run_dem(model, engine="aqs", cells=None, gamma_start=None, gamma_end=None, rate=None, np=1, resume=False,
            restart_dir=None, out=None, progress=None, seed=0, *, dt=DEFAULT_DT, noise=1e-8, sample_dgamma=1e-6,
            stop_after_drop=None, dgamma=1e-3, gamma_tol=1e-10, restart_every=300.0, restitution=0.5,
            affine_velocity=True, max_steps=None, max_particle_steps=MAX_PARTICLE_STEPS,
            max_particles=None) -> DemResult:
    """Shear the model's periodic crystal and return its stress-strain curve and drop (Fig. 2b).

    Parameters
    ----------
    model : Model or BasisModel
        A BasisModel (a crystal with a basis) runs in a :class:`~yieldphonon.dem.basis_cell.BasisCell`, from the
        relaxed crystal at gamma_start; the lammps engine gives each site its own atom type.
        Crystal, orientation, potential, spacing, loading and sense.
    engine : {"aqs", "lammps"}
        ``"aqs"``: quasistatic minimisation, any model (:mod:`.aqs`);
        ``"lammps"``: the paper's MD protocol, Hertz and simple shear only (:mod:`.md`).
    cells : None, int, tuple of int or integer matrix
        The box (:func:`yieldphonon.dem.boxes.build_cell`; 2D default the paper's 6 x 6).
    gamma_start : float, optional
        Initial strain (default 0): the affinely sheared perfect crystal there.
    gamma_end : float, optional
        Final strain (default 1.25 gamma_c of the same crystal, signed).
    rate : float, optional
        LAMMPS shear rate in [1e-12, 1e-2], None for the paper's 1e-8; must be None for AQS.
    np : int
        MPI ranks of LAMMPS (1: in-process; P > 1: the mpich wheel's mpiexec,
        :mod:`.mpi`); at most ``4 os.cpu_count()``; AQS: 1.
    resume : bool
        Continue from the restart in the restart directory (LAMMPS), which must
        hold one of this run, verified as a whole first
        (:func:`yieldphonon.dem.restart.verify`); a missing, empty, damaged or
        other run's restart is refused (ParameterError ``resume``).
    restart_dir : path, optional
        Where restarts go (LAMMPS): written every ``restart_every`` seconds,
        on interruption and at the end. None: no restarts, except runs over
        :data:`AUTO_RESTART_WORK` particle-steps (or ``resume=True``), which use
        ``<cache>/dem-runs/<job key>``. The run holds the directory for its
        duration (:func:`yieldphonon.dem.restart.claim`): a directory in use by
        another job, or holding a restart while ``resume`` is False, is refused
        (ParameterError ``restart_dir``), never overwritten.
    out : path, optional
        Write the curve there (CSV, atomic), also the partial one on
        interruption. If that write fails after the run, the curve goes to a
        fallback directory and :class:`~yieldphonon._io.OutputError` (with
        ``.result``) says where.
    progress : None, bool, "tty" or callable
        tqdm bar on stderr (True; ``"tty"``: only on a terminal) or ``progress(info)`` per chunk
        (:class:`~yieldphonon.dem.progress.Monitor`).
    seed : int
        Seed of the initial random displacements.
    dt, sample_dgamma, stop_after_drop, restitution, affine_velocity
        LAMMPS protocol: time step (units sqrt(m d^2 / kappa)), strain between
        samples, stop this much strain after the first drop (None: run to
        gamma_end), Tsuji restitution e, start with the streaming velocity.
    noise : float
        Amplitude (units d) of the uniform random initial displacements (both engines).
    dgamma, gamma_tol
        AQS strain step and bisection width.
    restart_every : float
        Seconds between restarts (0: every chunk).
    max_steps, max_particle_steps, max_particles
        Work limits (:data:`MAX_MD_STEPS` or :data:`MAX_AQS_STEPS`,
        :data:`MAX_PARTICLE_STEPS`, :data:`MAX_PARTICLES`).

    Returns
    -------
    DemResult
        With ``gamma_c_hessian``: ``lattice_yield(model, S)`` of the same box (a BasisModel:
        :func:`~yieldphonon.dem.basis_cell.supercell_yield`, the relaxed path's supercell Hessian).

    Raises
    ------
    ParameterError
        Any invalid argument, named; ``engine="lammps"`` without LAMMPS; a
        potential that is not finite where the particles go (``potential``).
    OutputError
        ``out`` could not be written (a ParameterError; the curve was saved elsewhere).
    DemInterrupted
        SIGINT (or a KeyboardInterrupt from ``progress``): the run stopped at a
        chunk boundary; ``.result`` is the curve so far, ``.restart_dir`` where to resume.
    """
    model = _model(model)
    if engine not in ENGINES:
        raise ParameterError("engine", f"must be one of {', '.join(ENGINES)}, got {engine!r}")
    lmp = engine == "lammps"
    np_ = check_int("np", np, minimum=1, maximum=max_ranks())
    seed = check_int("seed", seed, minimum=0, maximum=2**63 - 1)
    if not (progress is None or isinstance(progress, bool) or (isinstance(progress, str) and progress == "tty")
            or callable(progress)):
        raise ParameterError("progress", f"must be None, a bool, 'tty' or a callable, got {type(progress).__name__}")
    if not isinstance(resume, bool):
        raise ParameterError("resume", f"must be True or False, got {resume!r}")
    noise = float(check_finite("noise", noise))
    if not 0 <= noise < 0.1:
        raise ParameterError("noise", f"must be in [0, 0.1) d, got {noise!r}")
    limit = MAX_PARTICLES[engine] if max_particles is None else check_int("max_particles", max_particles, minimum=2)
    if lmp:
        from yieldphonon.dem.lammps import check_potential, load_lammps

        check_potential(model)
        if model.loading.name != "simple-shear":
            raise ParameterError("loading", f"the lammps engine shears by box tilt (simple shear), the model's "
                                            f"loading is {model.loading.name}: use engine='aqs'")
    else:
        if np_ != 1:
            raise ParameterError("np", "the aqs engine runs in-process: np must be 1")
        if rate is not None:
            raise ParameterError("rate", "only for engine='lammps' (AQS is rate-free)")
        if resume or restart_dir is not None:
            raise ParameterError("resume" if resume else "restart_dir", "restarts are for engine='lammps' only")
    cell = build_cell(model, cells, max_particles=limit, limit_note=f" ({engine} engine)")  # sites: built when used
    if lmp:
        check_lammps_box(cell)
        if isinstance(cell, BasisCell):  # a crystal with a basis: no restarts yet (the restart checks are one-species)
            if resume or restart_dir is not None:
                raise ParameterError("resume" if resume else "restart_dir",
                                     "restarts are not yet available for crystals with a basis")
            cell.lammps_types()  # refuses restricted contacts
    from yieldphonon._io import check_writable

    if out is not None:
        check_writable(out, "out")
    if restart_dir is not None:  # before any work; the run claims it once the job (its key) is known
        restart_dir = check_writable(restart_dir, "restart_dir", directory=True)
    g0, g1, hess, why = strain_window(model, cell, gamma_start, gamma_end)
    if not isinstance(affine_velocity, bool):
        raise ParameterError("affine_velocity", f"must be True or False, got {affine_velocity!r}")

    if not lmp:
        dgamma = float(check_positive("dgamma", dgamma))
        if dgamma > 0.1:
            raise ParameterError("dgamma", f"must be in (0, 0.1], got {dgamma!r}")
        gamma_tol = float(check_positive("gamma_tol", gamma_tol))
        if gamma_tol > dgamma:
            raise ParameterError("gamma_tol", f"must be <= dgamma = {dgamma:g}, got {gamma_tol!r}")
        cap = MAX_AQS_STEPS if max_steps is None else check_int("max_steps", max_steps, minimum=1)
        n = math.ceil(abs(g1 - g0) / dgamma)
        if n > cap:
            raise ParameterError("dgamma", f"{n} strain steps exceed max_steps = {cap} (raise max_steps)")
        from yieldphonon.dem.aqs import run_aqs

        if hess is None and why is None:
            hess, why = _hessian(model, cell)
        with Monitor(progress, n, engine="aqs", unit="dγ") as mon:
            res = run_aqs(model, cell, g0, g1, dgamma=dgamma, gamma_tol=gamma_tol, noise=noise, seed=seed, monitor=mon)
        res.gamma_c_hessian = hess
        return _finish(res, out, None)

    rate, dt, sample_dgamma, restitution, steps, every = md_schedule(
        cell, g0, g1, rate=rate, dt=dt, sample_dgamma=sample_dgamma, restitution=restitution, max_steps=max_steps,
        max_particle_steps=max_particle_steps)
    if stop_after_drop is not None:
        stop_after_drop = float(check_positive("stop_after_drop", stop_after_drop))
    restart_every = float(check_finite("restart_every", restart_every))
    if restart_every < 0:
        raise ParameterError("restart_every", f"must be >= 0 seconds, got {restart_every!r}")
    from yieldphonon.dem.job import job_key, make_job

    load_lammps()
    if hess is None and why is None:
        hess, why = _hessian(model, cell)
    job = make_job(model, cell, gamma_start=g0, gamma_end=g1, rate=rate, dt=dt, restitution=restitution, noise=noise,
                   seed=seed, sample_dgamma=sample_dgamma, stop_after_drop=stop_after_drop,
                   affine_velocity=affine_velocity, restart_every=restart_every, resume=resume)
    default_dir = (restart_dir is None and not isinstance(cell, BasisCell)
                   and (resume or steps * cell.particles > AUTO_RESTART_WORK))
    if default_dir:
        from yieldphonon._cache import writable_cache_dir

        base = writable_cache_dir("dem-runs")
        if base is None and resume:
            raise ParameterError("resume", "no restart directory to resume from: the cache is not writable; pass "
                                           "restart_dir (--restart-dir)")
        restart_dir = None if base is None else base / job_key(job)
    held = None
    if restart_dir is not None:
        from yieldphonon.dem.restart import claim

        restart_dir = check_writable(restart_dir, "restart_dir", directory=True)
        job["restart_dir"] = restart_dir
        held, _ = claim(restart_dir, job, resume, model=model, default=default_dir)  # checks the set if resuming
    try:
        with Monitor(progress, steps, engine="lammps", unit="step") as mon:
            if np_ == 1:
                from yieldphonon.dem.md import drive

                raw = drive(job, monitor=mon)
            else:
                from yieldphonon.dem.mpi import run_job

                raw = run_job(job, np_, monitor=mon)
    finally:
        if held is not None:
            held.release()
    res = DemResult(**{k: raw["curve"][k] for k in raw["curve"]}, engine="lammps", steps=raw["steps"],
                    seconds=raw["seconds"], particles=cell.particles, ranks=raw["ranks"], cell=cell.describe(),
                    gamma_c_hessian=hess, model=model.describe(), complete=raw["complete"], sense=int(model.sense),
                    meta={"gamma_start": g0, "gamma_end": g1, "rate": rate, "dt": dt, "restitution": restitution,
                          "noise": noise, "seed": seed, "md_steps_planned": steps, "stop_after_drop": stop_after_drop,
                          "restart_dir": restart_dir, "hessian_error": why, **raw["meta"]})
    return _finish(res, out, restart_dir)


def _finish(res, out, restart_dir):
    """Write ``out`` (a failing write keeps the curve: see :meth:`DemResult.to_csv`), then return or raise."""
    if out is not None:
        from yieldphonon._io import OutputError

        try:
            res.to_csv(out)
        except OutputError as exc:
            if res.complete:
                raise
            res.meta["out_error"] = str(exc)  # interrupted: the interruption is what the caller must see
    if not res.complete:
        raise DemInterrupted(res, restart_dir)
    return res
