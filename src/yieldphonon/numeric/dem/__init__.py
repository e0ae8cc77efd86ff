"""DEM validation of σ_xy(γ) and γc (issue 5; Fig. 2b; End Matter "DEM simulation").

Two engines behind :func:`run_dem`, both returning a
:class:`~yieldphonon.numeric.dem.common.DemResult`:

``"aqs"``
    Athermal quasistatic shear: affine strain steps plus SciPy energy
    minimisation with saddle escape (:mod:`.aqs`). Embedded, seconds per run;
    any pair potential of the numeric core (``--potential``).
``"lammps"``
    The paper's protocol in LAMMPS: Hertz + Tsuji damping, ``fix deform`` at
    constant rate (:mod:`.lammps`). Hertz only. Needs
    ``pip install 'yieldphonon[dem]'``.

The command line ``yieldphonon dem`` is :mod:`.cli`.

Units d = m = κ = 1; stress ``σ_xy = −P_xy`` (positive under positive shear; the
paper's eqmain:stress read literally has the opposite sign).

Importing this package imports neither LAMMPS nor SymPy.
"""

from __future__ import annotations

from yieldphonon.errors import ParameterError, check_finite, check_h, check_int, check_positive
from yieldphonon.numeric.dem.common import DemResult

__all__ = ["run_dem", "DemResult", "ENGINES"]

ENGINES = ("aqs", "lammps")


def _as_option(name, fn, *args):
    """Call ``fn(*args)``, re-raising its ParameterError under the option ``name``."""
    try:
        return fn(*args)
    except ParameterError as exc:
        if exc.name == name:
            raise
        text = str(exc)
        prefix = f"{exc.name}: "
        raise ParameterError(name, text[len(prefix) :] if text.startswith(prefix) else text) from None


def run_dem(engine, h, N, gamma_start=None, gamma_end=None, rate=None, progress=False, seed=0, potential="hertz"):
    """Shear the ``N × N`` crystal and return its stress–strain curve.

    Parameters
    ----------
    engine : {"aqs", "lammps"}
    h : float or None
        Overlap parameter; ``0 < h < 1`` for contact potentials, None for the
        potential's default spacing (WCA); validated as in
        :func:`yieldphonon.numeric._checks.resolve`.
    N : int
        Particles along each lattice direction (``N_x = N_y = N``), ≥ 3.
    gamma_start : float, optional
        Initial strain (default 0); the affinely sheared perfect crystal, exact
        below yield.
    gamma_end : float, optional
        Final strain; default 1.25 × the finite-size γc
        (:func:`~yieldphonon.numeric.dem.aqs.default_gamma_end`).
    rate : float, optional
        Shear rate γ̇ of the LAMMPS engine (default 1e-8, the paper's); must be
        None for ``"aqs"``, which is rate-free.
    progress : bool
        tqdm progress bar on stderr (optional dependency ``tqdm``).
    seed : int
        Seed of the ``1e-8 d`` random initial displacements.
    potential : str
        Pair potential (:func:`yieldphonon.numeric.kernels.load`); the LAMMPS
        engine accepts only ``"hertz"``.

    Returns
    -------
    DemResult
        ``gamma``, ``sigma_xy``, ``energy``, ``contacts`` (shape (n,)),
        ``gamma_drop`` (last strain before the first stress drop),
        ``sigma_before_drop``, ``steps``, ``seconds``, ``engine``.

    Raises
    ------
    ParameterError
        Bad ``engine``/``potential``/``h``/``N``/strains/rate (named by the
        command-line option), or ``"lammps"`` without LAMMPS installed (named
        ``--engine``, with the install command).
    """
    if engine not in ENGINES:
        raise ParameterError("--engine", f"must be one of {', '.join(ENGINES)}, got {engine!r}")
    if engine == "lammps":
        from yieldphonon.numeric.dem.lammps import check_potential

        check_potential(potential)
        check_h(h, name="--h")
    else:
        from yieldphonon.numeric._checks import resolve
        from yieldphonon.numeric.kernels import load

        _as_option("--potential", load, potential)
        h = float(_as_option("--h", resolve, potential, h)[1])
    N = check_int("--N", N, minimum=3)
    if gamma_start is not None:
        gamma_start = float(check_finite("--gamma-start", gamma_start))
    if gamma_end is not None:
        gamma_end = float(check_finite("--gamma-end", gamma_end))
        if gamma_end <= (0.0 if gamma_start is None else gamma_start):
            raise ParameterError("--gamma-end", f"must be > --gamma-start, got {gamma_end!r}")
    if rate is not None:
        rate = float(check_positive("--rate", rate))
    if engine == "aqs":
        if rate is not None:
            raise ParameterError("--rate", "only for --engine lammps (AQS is rate-free)")
        from yieldphonon.numeric.dem.aqs import run_aqs

        return run_aqs(h, N, gamma_start, gamma_end, seed=seed, progress=progress, potential=potential)
    from yieldphonon.numeric.dem.lammps import load_lammps, run_lammps

    load_lammps()  # raises the one-line install hint if missing
    kwargs = {} if rate is None else {"rate": rate}
    return run_lammps(h, N, gamma_start, gamma_end, seed=seed, progress=progress, **kwargs)
