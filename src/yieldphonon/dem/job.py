"""The job of a LAMMPS run: JSON-ready data that :func:`yieldphonon.dem.md.drive` runs on every rank.

A job is made once by :func:`make_job` (from arguments :func:`yieldphonon.dem.run.run_dem` has
validated) and travels as plain JSON to the MPI worker; :func:`job_key` names its physics (what a
restart must agree on, :mod:`yieldphonon.dem.restart`); :func:`model_spec` and
:func:`model_from_spec` carry the model as exact data.
"""

from __future__ import annotations

import hashlib
import json
import math
import os

__all__ = ["make_job", "job_key", "physics", "model_spec", "model_from_spec", "model_sense", "md_steps", "JOB_VERSION"]

JOB_VERSION = 1
_PHYSICS = ("version", "model", "basis", "gamma_start", "gamma_end", "rate", "dt", "restitution", "noise", "seed",
            "sample_every", "affine_velocity", "stop_after_drop")


def model_spec(model) -> dict:
    """A JSON-ready spec that rebuilds ``model`` (:func:`model_from_spec`); simple shear only.

    Exact data only: the orientation's label parses back to the same matrix, the
    spacing is passed as it was given (a decimal string stays one), a custom
    lattice by its exact vectors and name; ``model_from_spec(model_spec(m)) == m``.
    """
    from yieldphonon.model import LATTICES

    if hasattr(model, "n_sites"):  # a BasisModel: built-in basis lattices by name
        from yieldphonon.errors import ParameterError
        from yieldphonon.model.basis import BASIS_LATTICES

        if BASIS_LATTICES.get(model.lattice.name) != model.lattice:
            raise ParameterError("engine", "the lammps engine takes the built-in basis lattices "
                                           f"({', '.join(BASIS_LATTICES)}); {model.lattice.name}: use engine='aqs'")
        ori = model.orientation.label
        return {"basis_lattice": model.lattice.name, "potential": model.potential.name,
                **model.spacing_source.spec(), "orientation": None if ori == "default" else ori,
                "sense": model.loading.sense_name, "gamma_max": model.gamma_max}
    lat = model.lattice
    lattice = lat.name if LATTICES.get(lat.name) == lat else {"name": lat.name,
                                                               "vectors": [[x.text for x in r] for r in lat.vectors]}
    ori = model.orientation.label
    spacing = model.spacing_source.spec()
    return {"lattice": lattice, "potential": model.potential.name, **spacing,
            "orientation": None if ori == "default" else ori, "sense": model.loading.sense_name,
            "gamma_max": model.gamma_max}


def model_from_spec(spec):
    """The Model of :func:`model_spec` (data only: names, numbers, exact texts)."""
    from yieldphonon.model import Lattice, Model

    if "basis_lattice" in spec:
        from yieldphonon.model.basis_model import BasisModel

        sp = {k: spec[k] for k in ("h", "spacing") if k in spec}
        return BasisModel(spec["basis_lattice"], spec["potential"], **sp, orientation=spec["orientation"],
                          sense=spec["sense"], gamma_max=spec["gamma_max"])
    lat = spec["lattice"]
    if isinstance(lat, dict):
        lat = Lattice.custom(lat["vectors"], name=lat["name"])
    spacing = {k: spec[k] for k in ("h", "spacing") if k in spec}
    return Model(lat, spec["potential"], **spacing, orientation=spec["orientation"], sense=spec["sense"],
                 gamma_max=spec["gamma_max"])


def md_steps(gamma_start, gamma_end, rate, dt) -> int:
    """MD steps of the strain window: ``ceil(|gamma_end - gamma_start| / (rate dt))``."""
    return max(1, int(math.ceil(abs(gamma_end - gamma_start) / (rate * dt) - 1e-6)))


def make_job(model, cell, *, gamma_start, gamma_end, rate, dt=0.1, restitution=0.5, noise=1e-8, seed=0,
             sample_dgamma=1e-6, stop_after_drop=None, affine_velocity=True, restart_dir=None, restart_every=300.0,
             resume=False) -> dict:
    """The JSON-ready job :func:`drive` runs (arguments validated by :func:`yieldphonon.dem.run.run_dem`)."""
    every = max(1, int(round(sample_dgamma / (rate * dt))))
    return {"version": JOB_VERSION, "model": model_spec(model), "basis": cell.basis.tolist(),
            "gamma_start": float(gamma_start), "gamma_end": float(gamma_end), "rate": float(rate), "dt": float(dt),
            "restitution": float(restitution), "noise": float(noise), "seed": int(seed), "sample_every": every,
            "affine_velocity": bool(affine_velocity),
            "stop_after_drop": None if stop_after_drop is None else float(stop_after_drop),
            "restart_dir": None if restart_dir is None else os.path.abspath(os.fspath(restart_dir)),
            "restart_every": float(restart_every), "resume": bool(resume)}


def physics(job) -> dict:
    """The part of ``job`` a restart must agree on (not ranks, paths or timing)."""
    return {k: job[k] for k in _PHYSICS}


def job_key(job) -> str:
    """sha256 of the job's physics (what a restart must agree on; not ranks, paths or timing)."""
    text = json.dumps(physics(job), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def model_sense(job) -> int:
    """The loading sense (+1 or -1) of ``job``'s model."""
    return -1 if job["model"]["sense"] == "negative" else 1
