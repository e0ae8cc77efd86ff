"""``yp.sweep``: many models on dask.distributed into one xarray Dataset, written incrementally to zarr."""

from __future__ import annotations

import sys

from yieldphonon._timing import logged
from yieldphonon.errors import ParameterError

__all__ = ["sweep"]


def _bar(progress, total, initial):
    """(callback(done, total), close()) for progress None (a tqdm bar on a terminal), True, False or a callable."""
    if progress is False:
        return None, lambda: None
    if callable(progress) and progress is not True:
        return progress, lambda: None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=total, initial=initial, unit="point", desc="sweep", file=sys.stderr, leave=False,
               disable=None if progress is None else False, smoothing=0.1,
               bar_format="{desc}: {n_fmt}/{total_fmt} points |{bar}| {elapsed}<{remaining} ({rate_fmt})")

    def update(done, _total):
        if done > bar.n:
            bar.update(done - bar.n)

    return update, bar.close


@logged
def sweep(model, quantity="stability", *, client=None, store=None, resume=True, progress=None, netcdf=None,
          scheduler=None, workers=None, **axes):
    """Compute ``quantity`` over a grid of models on dask.distributed; an :class:`xarray.Dataset`.

    Parameters
    ----------
    model : Model or BasisModel
        The base model; every point is ``model.with_(**changes)`` for its values on the axes. A
        crystal with a basis (:class:`~yieldphonon.model.BasisModel` of a built-in basis lattice:
        hcp, square-ab, triangular-ab; a custom one is refused) is computed on its relaxed path:
        ``stability`` is :func:`~yieldphonon.numeric.basis.criteria.basis_stability` (option
        ``cells``, default 6: the periodic N^d crystal's ``gamma_lattice``), ``lattice`` its
        ``.lattice``; ``continuum`` and ``vdos_exponent`` are refused (the relaxed long-wave
        gamma_c and u_c are ``gamma_long_wave`` and ``u_c`` of ``stability``), as are the map form
        and the option ``path``.
    quantity : {"stability", "continuum", "lattice", "vdos_exponent"}
        ``stability``: :func:`yieldphonon.stability`; ``continuum``:
        :func:`yieldphonon.continuum_yield` (option ``rtol``); ``lattice``:
        :func:`yieldphonon.lattice_yield` (option ``cells``, default 6); ``vdos_exponent``:
        the low-omega exponent of :func:`yieldphonon.vdos` at gamma_c - s ``dgamma``
        (options ``cells``, ``dgamma``, ``method``, ``bins``).
    client : distributed.Client, optional
        An existing client (a LocalCluster, a dask-jobqueue cluster, a remote scheduler);
        left open. Default: a LocalCluster with one single-threaded worker process per core
        (``workers`` of them), closed at the end.
    store : path, optional
        A ``.zarr`` directory the results are written to as they arrive (with a ``done``
        mask); a rerun with the same store resumes. A store of another sweep is refused.
    resume : bool
        False: an existing ``store`` is overwritten.
    progress : None, bool or callable
        None: a tqdm bar on stderr when it is a terminal; True: always; False: none; a
        callable gets ``(points done, points in all)`` after each task (an exception it
        raises, a KeyboardInterrupt included, stops the sweep with what is done kept).
    netcdf : path, optional
        Also write the whole dataset as netCDF at the end.
    scheduler : str, optional
        Address (``tcp://HOST:8786``) or scheduler file (``.json``) of a running scheduler.
    workers : int, optional
        Size of the default LocalCluster; 0: no cluster, every point in this process, one after another
        (small sweeps, where a cluster's start costs more than the points).
    **axes
        Sweep axes, in dim order: model parameters with lists (or NumPy ranges) of values
        (``h``, ``spacing``, ``potential``, ``sense``, ``orientation`` (2D degrees; 3D Miller
        text, held as given), ``loading``, ``lattice``, ``gamma_max``), or the 3D map form
        ``normal`` (crystal vectors or Miller text, e.g.
        :func:`~yieldphonon.sweep.triangle_normals`) with ``shear_angle`` (degrees, see
        :mod:`yieldphonon.sweep.systems`); and the quantity's options.

    Returns
    -------
    xarray.Dataset
        Dims: the axes in the order given (+ ``xyz`` for vectors). Variables: those of the
        quantity (:data:`yieldphonon.sweep.variables.QUANTITIES`), each with ``units`` and
        ``long_name``, and ``seconds``, ``error`` ("Type: message" where a point failed, ""
        else) and ``done``. Attrs: ``model`` (the base model's description, JSON text),
        ``version``, ``quantity``, ``options`` and ``sweep_definition`` (JSON text); for a
        crystal with a basis also ``crystal`` (what "relaxed" means; the definition holds
        ``"crystal": "relaxed"``). A basis ``stability`` sweep holds
        :data:`~yieldphonon.sweep.variables.BASIS_QUANTITIES` ``["stability"]``: gamma_c (the
        first dynamical instability of the relaxed crystal), gamma_long_wave (relaxed),
        gamma_long_wave_unrelaxed (affine), gamma_optical, gamma_finite_k, gamma_born,
        gamma_lattice, first, instability, simultaneous, stable_at_rest, u_c, k_soft.

    Raises
    ------
    ParameterError
        Bad axes or options (checked before any work), a store of another sweep.
    KeyboardInterrupt
        Ctrl-C: the points done are in the store (a rerun resumes).

    Examples
    --------
    A local cluster takes a few seconds to start, so this example is not run as a doctest
    (``tests/sweep`` runs the same)::

        import yieldphonon as yp
        ds = yp.sweep(yp.Model("triangular", "hertz", h=0.05), h=[0.02, 0.05], sense=["positive", "negative"])
        ds.gamma_c.sel(h=0.05, sense="positive").item()      # 0.111406732611..., yp.stability's own float
    """
    from yieldphonon.model.model import Model
    from yieldphonon.sweep.axes import AXES, Grid, is_basis
    from yieldphonon.sweep.points import OPTIONS, basis_spec, check_options
    from yieldphonon.sweep.schedule import open_client, run_points, run_serial
    from yieldphonon.sweep.store import Results

    basis = is_basis(model)
    if not (basis or isinstance(model, Model)):
        raise ParameterError("model", f"must be a yieldphonon Model or BasisModel, got {type(model).__name__}")
    if quantity not in OPTIONS:
        raise ParameterError("quantity", f"must be one of {', '.join(OPTIONS)}, got {quantity!r:.80}")
    spec = basis_spec(model) if basis else model.spec()
    options = {k: v for k, v in axes.items() if k not in AXES}
    axes = {k: v for k, v in axes.items() if k in AXES}
    options = check_options(quantity, options, model.dim, basis)
    if netcdf is not None:
        from yieldphonon._io import check_writable

        if not str(netcdf).endswith(".nc"):
            raise ParameterError("netcdf", f"must be a file name ending in .nc, got {netcdf!r:.80}")
        check_writable(netcdf, "netcdf")
    grid = Grid(model, axes)
    n_xyz = model.dim
    if "lattice" in axes:
        if basis:
            from yieldphonon.model.basis import get_basis_lattice

            n_xyz = max(get_basis_lattice(v).dim for v in axes["lattice"])
        else:
            from yieldphonon.model.lattices import get_lattice

            n_xyz = max(get_lattice(v).dim for v in axes["lattice"])
    results = Results(grid, quantity, options, n_xyz, store=store, resume=resume, basis=basis)
    if results.todo():
        update, close = _bar(progress, grid.size, results.n_done)
        try:
            if workers == 0 and client is None and scheduler is None:
                run_serial(results, spec, quantity, options, progress=update)
            else:
                with open_client(client, scheduler, workers) as c:
                    run_points(c, results, spec, quantity, options, progress=update)
        finally:
            close()
    if netcdf is not None:
        results.write_netcdf(netcdf)
    return results.dataset()
