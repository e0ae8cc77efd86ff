"""The VDOS of a crystal with a basis (numeric/basis/vdos.py): a 1-site basis counts exactly the Bravais modes,
a doubled cell counts the same crystal, every mode is accounted for, the range bounds hold, hostile input."""

import json
import math

import numpy as np
import pytest

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.model import BasisLattice, BasisModel
from yieldphonon.numeric.basis.vdos import basis_vdos

H = 0.05


@pytest.mark.parametrize("lattice, gamma, cells", [("triangular", 0.05, 48), ("square", 0.0, (20, 12)),
                                                   ("fcc", 0.03, 10)])
def test_a_one_site_basis_counts_exactly_the_bravais_modes(lattice, gamma, cells):
    kw = {"cells": cells, "bins": 37, "omega_range": (0.02, 3.0)}
    a = yp.vdos(yp.Model(lattice, "hertz", h=H), gamma, backend="numpy", **kw)
    b = basis_vdos(BasisModel(lattice, "hertz", h=H), gamma, **kw)
    assert a.modes == b.modes and a.k_points == b.k_points
    assert np.array_equal(a.counts, b.counts) and (a.below, a.above) == (b.below, b.above)


def test_a_doubled_cell_is_the_same_crystal():
    # the triangular crystal in a 2-site cell (a1, 2 a2) on N x N/2 cells is the Bravais N x N crystal
    dbl = BasisLattice.build([[1, 0], ["1", "sqrt(3)"]], [[0, 0], [0, "1/2"]], name="triangular-x2")
    kw = {"bins": 31, "omega_range": (0.02, 3.0)}
    a = yp.vdos(yp.Model("triangular", "hertz", h=H), 0.04, cells=(32, 32), backend="numpy", **kw)
    b = basis_vdos(BasisModel(dbl, "hertz", h=H), 0.04, cells=(32, 16), **kw)
    assert a.modes == b.modes and np.array_equal(a.counts, b.counts)


@pytest.mark.parametrize("name, gamma", [("hcp", 0.0), ("hcp", -0.05), ("triangular-ab", 0.05), ("square-ab", 0.0)])
def test_every_mode_is_accounted_for_and_the_range_holds(name, gamma):
    m = BasisModel(name, "hertz", h=H)
    r = basis_vdos(m, gamma, cells=12 if m.dim == 3 else 40, bins=50)
    N = 12**3 if m.dim == 3 else 40**2
    assert r.modes == m.n_sites * m.dim * N - m.dim and r.extra["sites"] == m.n_sites
    assert r.negative_modes == 0 and r.below == 0 and r.above == 0  # the default range holds every mode
    total = r.integral + (r.below + r.above + r.zero_modes + r.negative_modes) / r.modes
    assert abs(total - 1) < 1e-12 and r.counts.sum() == r.modes


def test_hcp_is_debye_at_rest_and_the_cli_gives_it():
    r = basis_vdos(BasisModel("hcp", "hertz", h=H), 0.0, cells=32, bins=60)
    assert abs(r.low_omega_exponent - 2) < 0.15  # D ~ omega^2 at low omega in 3D
    from yieldphonon.cli import main

    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["vdos", "--lattice", "hcp", "--h", "0.05", "--gamma", "0", "--N", "8", "--json"])
    assert code == 0 and json.loads(buf.getvalue())["modes"] == 6 * 8**3 - 3


@pytest.mark.parametrize("kw, name", [({"cells": 10**4}, "cells"), ({"cells": (4, 4)}, "cells"), ({"cells": "8"}, "cells"),
                                      ({"cells": 0}, "cells"), ({"bins": 1}, "bins"),
                                      ({"omega_range": (1.0, 0.5)}, "omega_range"), ({"law": (math.nan, 1)}, "law")])
def test_hostile_input(kw, name):
    with pytest.raises(ParameterError) as e:
        basis_vdos(BasisModel("hcp", "hertz", h=H), 0.0, **kw)
    assert e.value.name == name
    with pytest.raises(ParameterError):
        basis_vdos(yp.Model("triangular", "hertz", h=H), 0.0)
    with pytest.raises(ParameterError):
        basis_vdos(BasisModel("hcp", "hertz", h=H), math.nan)
