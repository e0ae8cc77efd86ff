r"""phonopy's files of the bridge: ``phonopy_params.yaml`` written with the exact force constants of
:func:`~yieldphonon.interop.phonopy_bridge.to_phonopy`, and read back safely (plain-data YAML only).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from yieldphonon.errors import ParameterError
from yieldphonon.interop.phonopy_bridge import SYMPREC, _phonopy, _resolve

__all__ = ["write_phonopy", "read_phonopy", "FILENAME", "MAX_READ_BYTES"]

FILENAME = "phonopy_params.yaml"


def _text(value) -> str:
    """A value for phonopy's ``configuration`` block (written as "..." without escaping quotes)."""
    return " ".join(str(value).replace('"', "'").replace("\\", "/").split())


def write_phonopy(model, gamma=None, *, dgamma=None, supercell=None, out_dir, filename=FILENAME) -> Path:
    """Write ``phonopy_params.yaml`` of :func:`to_phonopy`: phonopy's own writer, with force constants.

    ``Phonopy.to_phonopy_yaml`` (what ``Phonopy.save`` writes) with the model and the strain in its
    ``configuration`` block, written to a temporary name and renamed. For phonopy's tools::

        phonopy-load phonopy_params.yaml --factor 1 --nosym --band auto        # bands (seekpath)
        phonopy-load phonopy_params.yaml --factor 1 --nosym --mesh 16 16 16 --dos

    phonopy takes the frequency factor from its calculator, not from the file (``phonopy.load`` gives
    15.633302 omega, its VASP factor, unless ``unit_conversion_factor = 1`` is set); ``--nosym``: no
    symmetry of the unsheared cell at small strain. In Python: :func:`read_phonopy`. The file holds 15
    decimals per entry (force constants to 5e-16 absolute).

    Parameters
    ----------
    model, gamma, dgamma, supercell
        As :func:`to_phonopy`.
    out_dir : str or os.PathLike
        Directory (created if missing).
    filename : str
        File name inside ``out_dir``.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from yieldphonon import __version__
    from yieldphonon._io import atomic_write, check_writable

    if not isinstance(filename, str) or not filename or os.path.basename(filename) != filename:
        raise ParameterError("filename", f"must be a plain file name (no directory), got {filename!r}")
    out = Path(check_writable(out_dir, "out_dir", directory=True))
    model, strain, S = _resolve(model, gamma, dgamma, supercell)
    ph = _phonopy(model, strain.gamma, S)
    config = {"generator": f"yieldphonon {__version__}", "model": _text(model.label),
              "gamma": repr(strain.gamma), "dgamma": repr(strain.dgamma), "gamma_c": repr(strain.gamma_c),
              "supercell": _text(S.tolist()), "dimension": str(model.dim),
              "units": "lengths d, mass m = 1, frequencies omega = sqrt(omega^2) (factor 1, no 2 pi)",
              "load": "phonopy-load --factor 1 --nosym (Python: yieldphonon.interop.read_phonopy)"}
    yaml = ph.to_phonopy_yaml(configuration=config, settings={"force_constants": True})
    path = out / filename
    atomic_write(path, str(yaml))
    return path


MAX_READ_BYTES = 1 << 28
"""Largest file :func:`read_phonopy` reads (256 MiB)."""


def read_phonopy(path):
    """``phonopy.load`` of a file of :func:`write_phonopy`, with its frequency factor and no symmetry.

    The file is read once and parsed by ``yaml.safe_load`` first: a document with any tag beyond plain data
    (from which phonopy's own, unsafe loader would construct Python objects) is refused; phonopy then parses
    the same bytes.

    Parameters
    ----------
    path : str or os.PathLike
        A plain (uncompressed) ``phonopy_params.yaml``.

    Returns
    -------
    phonopy.Phonopy
        As :func:`to_phonopy` returned it (``unit_conversion_factor`` from the file's
        ``frequency_unit_conversion_factor``, :data:`FACTOR` for the files written here).
    """
    import importlib
    import io

    import phonopy

    yaml = importlib.import_module("yaml")  # PyYAML, phonopy's dependency (no stubs needed for mypy)

    try:
        path = os.fspath(path)
    except TypeError:
        raise ParameterError("path", f"must be a path, got {type(path).__name__}") from None
    if not os.path.isfile(path) or os.path.getsize(path) > MAX_READ_BYTES:
        raise ParameterError("path", f"no such file, or larger than {MAX_READ_BYTES} bytes: {path!r}")
    with open(path, "rb") as fh:
        raw = fh.read(MAX_READ_BYTES + 1)
    try:
        data = yaml.safe_load(raw)
    except yaml.YAMLError as exc:
        raise ParameterError("path", f"is not a plain-data yaml file ({type(exc).__name__}): {path!r}") from None
    if not isinstance(data, dict) or not isinstance(data.get("phonopy"), dict) or "unit_cell" not in data:
        raise ParameterError("path", f"is not a phonopy_params.yaml (no phonopy / unit_cell block): {path!r}")
    factor = data["phonopy"].get("frequency_unit_conversion_factor")
    try:
        ph = phonopy.load(io.BytesIO(raw), is_nac=False, is_symmetry=False, produce_fc=False, symprec=SYMPREC)
    except (KeyError, IndexError, TypeError, ValueError, RuntimeError) as exc:
        raise ParameterError("path", f"phonopy cannot load it ({type(exc).__name__}: {exc}): {path!r}") from None
    if factor is not None:
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not (0 < factor < math.inf):
            raise ParameterError("path", f"frequency_unit_conversion_factor must be a number > 0, got {factor!r}")
        ph.unit_conversion_factor = float(factor)
    return ph
