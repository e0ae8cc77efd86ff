"""``yieldphonon export phonopy``: the file phonopy itself loads gives the package's spectrum; bad input refused."""

import json

import numpy as np
import pytest

phonopy = pytest.importorskip("phonopy")

import yieldphonon as yp  # noqa: E402
from yieldphonon.cli import main  # noqa: E402


def _load(path):
    ph = phonopy.load(str(path), is_nac=False, is_symmetry=False, produce_fc=False)
    ph.unit_conversion_factor = 1.0  # phonopy takes its factor from its calculator, not the file (see the help)
    return ph


@pytest.mark.parametrize("argv,dim", [(["--lattice", "fcc", "--orientation", "x=[1-10],y=[111]", "--dgamma", "1e-4"], 3),
                                      (["--gamma", "0.05", "--sense", "negative"], 2)])
def test_exported_file_loaded_by_phonopy_gives_omega2(tmp_path, capsys, argv, dim):
    """phonopy.load of the exported file (phonopy's own loader, not the package's reader): every branch at
    random k equals yp.omega2 to 1e-12 of the largest."""
    out = tmp_path / "ph"
    assert main(["export", "phonopy", "--h", "0.05", *argv, "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["path"] == str(out / "phonopy_params.yaml") and s["atoms"] == int(round(abs(np.linalg.det(s["supercell"]))))
    sense = "negative" if "negative" in argv else "positive"
    model = yp.Model("fcc" if dim == 3 else "triangular", "hertz", h=0.05,
                     orientation="x=[1-10],y=[111]" if dim == 3 else None, sense=sense)
    ph = _load(s["path"])
    rng = np.random.default_rng(3)
    k = rng.uniform(-4, 4, (16, dim))
    P = np.asarray(ph.primitive.cell)[:dim, :dim]
    q = np.zeros((16, 3))
    q[:, :dim] = k @ P.T / (2 * np.pi)
    f = np.asarray(ph.run_qpoints(q).frequencies)
    w2 = np.sort(np.sign(f) * f**2, axis=1)
    w2 = w2[:, 1:] if dim == 2 else w2  # the slab's flat out-of-plane branch at 0 (the lowest below yield)
    ref = np.sort(yp.omega2(model, k, s["gamma"]), axis=1)
    assert np.max(np.abs(w2 - ref)) <= 1e-12 * np.max(np.abs(ref))


@pytest.mark.parametrize("argv,flag", [(["--supercell", "0"], "--supercell"), (["--supercell", "1"], "--supercell"),
                                       (["--supercell", "4,4,4"], "--supercell"), (["--supercell", "1e3"], "--supercell"),
                                       (["--gamma", "nan"], "--gamma")])
def test_bad_export_input_is_refused_by_flag(tmp_path, capsys, argv, flag):
    base = ["export", "phonopy", "--h", "0.05", "--out", str(tmp_path / "x")]
    if "--gamma" not in argv:
        base += ["--gamma", "0"]
    try:
        code = main(base + argv)
    except SystemExit as e:  # argparse's own refusals
        code = e.code
    assert code == 2 and flag in capsys.readouterr().err


def test_export_into_a_file_path_is_refused(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["export", "phonopy", "--h", "0.05", "--gamma", "0", "--out", str(f)]) == 2
    assert "--out" in capsys.readouterr().err and f.read_text() == "x"
