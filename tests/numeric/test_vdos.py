"""VDOS (Fig. 3d): histogram against brute-force eigvalsh, symmetry, normalisation, exponents."""

import math

import numpy as np
import pytest

from reference import kspace
from yieldphonon.errors import ParameterError
from yieldphonon.numeric.kernels import load
from yieldphonon.numeric.vdos import LogBins, histogram_counts, triangle_weights, vdos

H = 0.05


def _brute(Nx, Ny, gamma, h):
    k = kspace.lattice_k(Nx, Ny, gamma, h)[1:]  # k = 0 excluded
    wm, wp = kspace.omega2(k[:, 0], k[:, 1], gamma, h, kspace.pot_hertz())
    return np.concatenate([wm, wp])


@pytest.mark.parametrize("Nx,Ny,gamma", [(12, 12, 0.0), (9, 14, 0.07), (7, 5, 0.03), (16, 10, 0.11)])
def test_histogram_matches_eigvalsh_exactly(Nx, Ny, gamma):
    K = load("hertz").bond_blocks(gamma, H)
    lb = LogBins(math.log(1e-3), math.log(3.0), 37)
    counts, neg, zero = histogram_counts(K, Nx, Ny, lb)
    w2 = _brute(Nx, Ny, gamma, H)
    assert neg == np.count_nonzero(w2 < 0) and zero == 0
    ref, _ = np.histogram(np.sqrt(w2[w2 > 0]), bins=lb.edges)
    np.testing.assert_array_equal(counts[1:-1], ref)
    assert counts.sum() + neg == 2 * (Nx * Ny - 1)


@pytest.mark.parametrize("Nx,Ny", [(10, 10), (11, 11), (8, 13), (1, 6), (2, 3)])
def test_half_zone_equals_full_zone(Nx, Ny):
    K = load("hertz").bond_blocks(0.04, H)
    lb = LogBins(math.log(1e-2), math.log(3.0), 23)
    a = histogram_counts(K, Nx, Ny, lb)
    b = histogram_counts(K, Nx, Ny, lb, half_zone=False)
    np.testing.assert_array_equal(a[0], b[0])


def test_negative_modes_past_yield_counted(rng):
    from yieldphonon.numeric.yielding import gamma_c_lattice

    N = 18
    gc = gamma_c_lattice(H, N, N).gamma_c
    g = gc + 5e-3
    w2 = _brute(N, N, g, H)
    r = vdos(H, gamma=g, Nx=N, bins=40)
    assert r.negative_modes == np.count_nonzero(w2 < 0) > 0
    integral = float(np.sum(r.D * np.diff(r.omega_edges)))
    assert integral == pytest.approx(1 - r.negative_modes / r.modes, abs=1e-12)
    # just below the lattice's own gamma_c: stable
    assert vdos(H, dgamma=1e-6, Nx=N, reference="lattice").negative_modes == 0


def test_integral_is_one_and_modes():
    r = vdos(H, gamma=0.0, Nx=200, bins=80)
    assert r.modes == 2 * (200 * 200 - 1)
    assert np.sum(r.D * np.diff(r.omega_edges)) == pytest.approx(1.0, abs=1e-12)
    assert r.below == 0 and r.above == 0


def test_exponents_far_and_near_yield():
    far = vdos(H, gamma=0.0, Nx=4000)
    near = vdos(H, dgamma=1e-8, Nx=4000)
    assert far.low_omega_exponent == pytest.approx(1.0, abs=0.05)
    assert near.low_omega_exponent == pytest.approx(0.5, abs=0.1)
    assert near.prefactor_ratio == pytest.approx(1.0, abs=0.15)  # eqmain:analytical_vdos
    assert far.seconds < 5


def test_triangle_converges_to_histogram():
    lb = LogBins(math.log(0.2), math.log(1.2), 12)
    K = load("hertz").bond_blocks(0.0, H)
    ref = histogram_counts(K, 1500, 1500, lb)[0][1:-1] / (2 * (1500**2 - 1))
    errs = []
    for N in (24, 48, 96):
        w = triangle_weights(K, N, N, lb)[1:-1]
        errs.append(np.max(np.abs(w - ref)) / ref.max())
    assert errs[2] < errs[1] < errs[0]
    assert errs[2] < 0.02
    w = triangle_weights(K, 30, 30, LogBins(math.log(1e-6), math.log(10.0), 50))
    assert w.sum() == pytest.approx(1.0, abs=1e-12)


def test_numba_backend_matches_numpy():
    pytest.importorskip("numba")
    from yieldphonon.numeric import _vdos_numba

    K = load("hertz").bond_blocks(0.06, H)
    lb = LogBins(math.log(1e-3), math.log(2.5), 50)
    for Nx, Ny in ((40, 40), (17, 23)):
        a = histogram_counts(K, Nx, Ny, lb)
        b = _vdos_numba.histogram_counts(K, Nx, Ny, lb)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]


def test_bad_input():
    with pytest.raises(ParameterError, match="gamma"):
        vdos(H, Nx=10)
    with pytest.raises(ParameterError, match="method"):
        vdos(H, gamma=0.0, Nx=10, method="kde")
    with pytest.raises(ParameterError, match="N"):
        vdos(H, gamma=0.0, Nx=0)


def test_cli_vdos(tmp_path, capsys):
    import json

    from yieldphonon import cli

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    if "vdos" not in sub.choices:
        from yieldphonon.numeric.cli_spectra import add_parsers

        add_parsers(sub, cli._finite_float, cli._int)
    out = tmp_path / "v.npz"
    args = parser.parse_args(["vdos", "--h", "0.05", "--dgamma", "1e-8", "--N", "64", "--json", "--out", str(out)])
    assert args.func(args) == 0
    s = json.loads(capsys.readouterr().out)
    assert set(s) == {"seconds", "modes", "low_omega_exponent", "prefactor_ratio", "negative_modes"}
    z = np.load(out)
    assert set(z.files) == {"omega_edges", "omega", "D"}
    args = parser.parse_args(["vdos", "--h", "1.5", "--gamma", "0", "--N", "8"])
    with pytest.raises(ParameterError, match="--h"):
        args.func(args)
