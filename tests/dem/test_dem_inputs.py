"""run_dem refuses bad input up front, by name; DemResult's outputs; import hygiene.

No test here starts a simulation that the validation should have stopped:
``run_dem`` is expected to raise before any work (the LAMMPS cases raise
before LAMMPS is even loaded).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from yieldphonon.dem import DemResult, read_curve, run_dem
from yieldphonon.dem.result import detect_drop
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model

PAPER = Model("triangular", "hertz", h=0.05)
NEG = PAPER.with_(sense="negative")


@pytest.mark.parametrize("args, kwargs, name", [
    (("triangular",), {}, "model"),
    ((PAPER, "fem"), {}, "engine"),
    ((PAPER,), {"cells": 0}, "cells"),
    ((PAPER,), {"cells": -6}, "cells"),
    ((PAPER,), {"cells": 2.5}, "cells"),
    ((PAPER,), {"cells": "6"}, "cells"),
    ((PAPER,), {"cells": (6, 6, 6)}, "cells"),
    ((PAPER,), {"cells": [[1, 0], [2, 0]]}, "cells"),
    ((PAPER,), {"cells": 10**4}, "cells"),  # 1e8 particles
    ((PAPER,), {"cells": 300}, "cells"),  # 90 000 > max_particles for aqs
    ((PAPER,), {"gamma_start": float("nan")}, "gamma_start"),
    ((PAPER,), {"gamma_start": 0.9}, "gamma_start"),  # beyond the model's strain range
    ((PAPER,), {"gamma_end": 5.0}, "gamma_end"),
    ((PAPER,), {"gamma_start": 0.1, "gamma_end": 0.05}, "gamma_end"),
    ((NEG,), {"gamma_end": 0.1}, "gamma_end"),  # against the loading sense
    ((PAPER,), {"rate": 1e-8}, "rate"),  # AQS is rate-free
    ((PAPER,), {"np": 2}, "np"),
    ((PAPER,), {"resume": True}, "resume"),
    ((PAPER,), {"restart_dir": "/tmp/x"}, "restart_dir"),
    ((PAPER,), {"dgamma": 0.0}, "dgamma"),
    ((PAPER,), {"dgamma": 0.5}, "dgamma"),
    ((PAPER,), {"gamma_tol": 1e-2}, "gamma_tol"),
    ((PAPER,), {"dgamma": 1e-9}, "dgamma"),  # 1.4e8 strain steps > max_steps
    ((PAPER,), {"seed": -1}, "seed"),
    ((PAPER,), {"seed": 1.5}, "seed"),
    ((PAPER,), {"noise": -1e-8}, "noise"),
    ((PAPER,), {"noise": float("inf")}, "noise"),
    ((PAPER,), {"progress": "yes"}, "progress"),
    ((PAPER,), {"resume": "yes"}, "resume"),
    ((PAPER,), {"out": "/nonexistent/dir/x.csv"}, "out"),
    ((PAPER, "lammps"), {"rate": 1e-13}, "rate"),
    ((PAPER, "lammps"), {"rate": 0.1}, "rate"),
    ((PAPER, "lammps"), {"rate": -1e-8}, "rate"),
    ((PAPER, "lammps"), {"rate": float("nan")}, "rate"),
    ((PAPER, "lammps"), {"rate": 1e-12}, "rate"),  # 1.4e11 MD steps > max_steps
    ((PAPER, "lammps"), {"cells": 600, "gamma_end": 0.1}, "rate"),  # 3.6e13 particle-steps > the limit
    ((PAPER, "lammps"), {"np": 0}, "np"),
    ((PAPER, "lammps"), {"np": 10**6}, "np"),
    ((PAPER, "lammps"), {"np": 2.5}, "np"),
    ((PAPER, "lammps"), {"dt": 0.0}, "dt"),
    ((PAPER, "lammps"), {"dt": 5.0}, "dt"),
    ((PAPER, "lammps"), {"restitution": 0.0}, "restitution"),
    ((PAPER, "lammps"), {"restitution": 2.0}, "restitution"),
    ((PAPER, "lammps"), {"sample_dgamma": 0.0}, "sample_dgamma"),
    ((PAPER, "lammps"), {"sample_dgamma": 1e-12}, "sample_dgamma"),  # 1.4e8 samples
    ((PAPER, "lammps"), {"stop_after_drop": -1.0}, "stop_after_drop"),
    ((PAPER, "lammps"), {"restart_every": -5.0}, "restart_every"),
    ((PAPER, "lammps"), {"restart_dir": __file__ + "/sub"}, "restart_dir"),  # below a regular file
    ((PAPER, "lammps"), {"affine_velocity": "no"}, "affine_velocity"),
    ((PAPER, "lammps"), {"max_steps": 0}, "max_steps"),
    ((Model("triangular", "wca"), "lammps"), {}, "engine"),
])
def test_bad_input_is_refused_by_name(args, kwargs, name, monkeypatch):
    import yieldphonon.dem.aqs
    import yieldphonon.dem.md
    import yieldphonon.dem.mpi

    def never(*a, **k):
        raise AssertionError("the run must be refused before it starts")

    for mod, fn in ((yieldphonon.dem.aqs, "run_aqs"), (yieldphonon.dem.md, "drive"), (yieldphonon.dem.mpi, "run_job")):
        monkeypatch.setattr(mod, fn, never)
    with pytest.raises(ParameterError) as exc:
        run_dem(*args, **kwargs)
    assert exc.value.name == name, str(exc.value)
    assert "\n" not in str(exc.value)


def test_limits_can_be_raised_by_the_caller():
    with pytest.raises(ParameterError, match="max_steps"):
        run_dem(PAPER, "lammps", gamma_start=0.1, gamma_end=0.1 + 1e-3, rate=1e-8, max_steps=10**5)
    with pytest.raises(ParameterError, match="max_particles"):
        run_dem(PAPER, cells=20, max_particles=100)


def test_result_summary_is_json_safe_and_csv_has_integer_columns(tmp_path):
    g = np.linspace(0, 1, 11)
    r = DemResult(g, np.sin(g), np.zeros(11), np.arange(11) * 3, np.arange(11) * 1000, "lammps")
    s = r.summary()
    assert s["gamma_drop"] is None and s["drop_minus_gamma_c"] is None and s["gamma_c_hessian"] is None
    json.loads(json.dumps(s, allow_nan=False))
    path = tmp_path / "c.csv"
    r.to_csv(path)
    lines = path.read_text().splitlines()
    assert lines[0] == "gamma,sigma_xy,energy,contacts,step" and lines[2].endswith(",3,1000")
    back = read_curve(path)
    np.testing.assert_array_equal(back["sigma_xy"], r.sigma_xy)
    assert back["contacts"].dtype == np.int64 and back["step"].tolist() == r.step.tolist()
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a DEM curve"):
        read_curve(tmp_path / "bad.csv")


def test_drop_detector_on_synthetic_curves():
    g = np.linspace(0, 1, 11)
    s = g.copy()
    s[7:] -= 0.5
    assert detect_drop(s) == 6
    s_mid = np.ones(11)  # a sample caught mid-event: the fall starts after sample 5
    s_mid[6] = 0.98
    s_mid[7:] = 0.5
    assert detect_drop(s_mid) == 5
    assert detect_drop(np.sin(g)) is None
    assert detect_drop(-s, sense=-1) == 6  # negative loading: |sigma| falls
    r = DemResult(-g, -s, np.zeros(11), np.zeros(11, int), np.arange(11), "aqs", sense=-1)
    assert r.gamma_drop == -g[6] and r.sigma_before_drop == -s[6] and not math.isnan(r.gamma_drop)


def test_importing_dem_imports_neither_lammps_sympy_matplotlib_nor_tqdm():
    mods = ["yieldphonon.dem"] + [f"yieldphonon.dem.{m}" for m in
                                  ("cell", "pairs", "aqs", "contact", "lammps", "job", "md", "mpi", "worker",
                                   "progress", "restart", "result", "run")]
    code = (f"import sys; import {', '.join(mods)}; "
            "bad = [m for m in ('lammps', 'sympy', 'matplotlib', 'tqdm', 'yieldphonon.symbolic', 'yieldphonon.codegen')"
            " if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stdout + res.stderr
