r"""Maps: many models through one criterion on dask.distributed, into an xarray Dataset written to zarr.

``yp.sweep(model, quantity="stability", *, client=None, store=None, resume=True, progress=None,
netcdf=None, scheduler=None, workers=None, **axes)`` is :func:`yieldphonon.sweep.run.sweep` (this
package is callable: ``yp.sweep`` is the package, calling it calls that function). It takes a
base model and axes (model parameters with lists of values) and
computes one quantity at every point of their grid, each point a pure task on a
dask.distributed worker; the results go to an :class:`xarray.Dataset` (dims = the axes)
and, with ``store=``, incrementally to a zarr store that a rerun resumes::

    import yieldphonon as yp
    m = yp.Model("fcc", "hertz", h=0.05)
    ds = yp.sweep(m, orientation=["x=[1-10],y=[111]", "x=[11-2],y=[111]"], sense=["positive", "negative"])
    ds.gamma_c.sel(orientation="x=[11-2],y=[111]", sense="negative")     # -0.155931531003

    from yieldphonon.sweep import triangle_normals                        # the shear systems of fcc
    ds = yp.sweep(m, normal=triangle_normals(150), shear_angle=range(0, 360, 5), store="fcc.zarr")

Modules: :mod:`.axes` (the axes, checked before any work), :mod:`.systems` (shear planes
and directions, the stereographic triangle), :mod:`.points` (one task), :mod:`.schedule`
(the cluster and the batches), :mod:`.store` (memory and zarr), :mod:`.variables` (units
and long names, once), :mod:`.summary` (the weakest point, for the CLI).

On a cluster
------------
Any ``distributed.Client`` can be passed as ``client=`` (or its scheduler's address as
``scheduler=``, ``yieldphonon sweep --scheduler tcp://HOST:8786``). Every worker needs
yieldphonon installed (and the same user-potential files, if any). With dask-jobqueue
(``pip install dask-jobqueue``, not a dependency) on SLURM::

    from dask_jobqueue import SLURMCluster
    from distributed import Client
    cluster = SLURMCluster(cores=1, processes=1, memory="2GB", walltime="02:00:00",
                           queue="normal", account="myproject")
    cluster.scale(jobs=64)            # or cluster.adapt(maximum_jobs=64)
    client = Client(cluster)
    ds = yp.sweep(m, client=client, normal=triangle_normals(150), shear_angle=range(0, 360, 5),
                  store="fcc.zarr")

``PBSCluster(cores=1, processes=1, memory="2GB", resource_spec="select=1:ncpus=1:mem=2GB",
walltime="02:00:00")`` likewise. For the command line, start the scheduler in the batch
system (``dask scheduler --scheduler-file sched.json`` in one job, ``dask worker
--scheduler-file sched.json --nthreads 1`` in the others) and pass ``--scheduler sched.json``
(a ``.json`` scheduler file) or the address it prints. One thread per worker: the criteria
are NumPy-bound and hold the GIL between kernels.
"""

from __future__ import annotations

import sys
import types

from yieldphonon.sweep.run import sweep
from yieldphonon.sweep.store import load
from yieldphonon.sweep.summary import summarize
from yieldphonon.sweep.systems import shear_direction, stereographic, triangle_normals

__all__ = ["sweep", "load", "summarize", "triangle_normals", "shear_direction", "stereographic"]


class _CallablePackage(types.ModuleType):
    """``yieldphonon.sweep(...)`` calls :func:`sweep`: the package and the function share the name ``yp.sweep``
    (importing the subpackage sets the attribute of the parent package to the package itself)."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
_package = sys.modules[__name__]
