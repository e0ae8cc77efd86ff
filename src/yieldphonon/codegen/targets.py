"""What ``yieldphonon codegen`` writes, and the staleness check.

Built-in targets (committed under ``yieldphonon/numeric/_generated``):

- ``pair_<kernel>.py`` (NumPy) and ``pair_<kernel>_mp.py`` (mpmath, the
  reference path) for hertz, hooke, wca, powerlaw (alpha a parameter) and lj
  (r_c a parameter);
- ``eig2x2.py``, ``eig3x3.py`` and their mpmath twins: stable eigen-pairs of
  symmetric 2x2 and 3x3 matrices;
- ``vdos_law.py``: the prefactor C of D(omega) ~ C omega^{d-3/2} at the
  yield point in 2D and 3D (:mod:`yieldphonon.symbolic.vdos_law`);
- ``series_hertz.py``: the exact h-series of the paper's yield point (exact
  strings and floats), so numeric code needs no SymPy;
- ``series3d_fcc.py``: the exact 3D h-series (order 1) of fcc Hertz in the README's four cases
  (:mod:`yieldphonon.symbolic.series3d`), for the reports.

:func:`check` regenerates every target in memory and compares the text with
the committed file, so *any* change that alters a generated module (a
constant, a generator rewrite, another SymPy version) fails it.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from yieldphonon._header import header
from yieldphonon._io import atomic_write
from yieldphonon.codegen.generator import Generator
from yieldphonon.codegen.kernels import eig2x2_specs, eig3x3_specs, pair_spec, stiffness_spec
from yieldphonon.model.kernels import BUILTIN_KERNELS, GENERATOR_VERSION
from yieldphonon.model.potentials import BUILTIN, get_potential

GENERATED = Path(__file__).resolve().parents[1] / "numeric" / "_generated"
SERIES_POTENTIALS = {"hertz": 2}
_KERNEL_POTENTIAL = {"hertz": "hertz", "hooke": "hooke", "wca": "wca", "powerlaw": None, "lj": None}


def _pair_constants(kernel):
    pot = BUILTIN.get(_KERNEL_POTENTIAL[kernel] or "")
    return {"KERNEL": kernel, "PARAMS": {"powerlaw": ("alpha",), "lj": ("rc",)}.get(kernel, ()),
            "DEFINITION": pot.definition() if pot is not None else f"generic {kernel}"}


def pair_modules(kernel, potential=None, key=None):
    """[(filename, text)] of the NumPy and mpmath pair modules of ``kernel``."""
    pot = potential if potential is not None else BUILTIN.get(_KERNEL_POTENTIAL.get(kernel) or "")
    spec = pair_spec(kernel, pot)
    name = kernel if potential is None else potential.name
    consts = _pair_constants(kernel) if potential is None else {"KERNEL": "user", "PARAMS": (),
                                                                 "DEFINITION": potential.definition()}
    key = key or f"builtin-pair-{kernel}"
    base = f"pair_{kernel}" if potential is None else key
    out = []
    for backend, suffix in (("numpy", ""), ("mpmath", "_mp")):
        title = f"Pair kernel of the {name!r} potential ({backend}); units d = kappa = 1."
        text = Generator(backend).module_source([spec, stiffness_spec(spec)], title=title, key=key + suffix, kind="pair",
                                                constants=consts)
        out.append((f"{base}{suffix}.py", text))
    return out


def eig_modules():
    """[(filename, text)] of the eigen-solver modules and their mpmath twins."""
    out = []
    for base, specs, title in (("eig2x2", eig2x2_specs(), "Stable eigen-pairs of a symmetric 2x2 matrix."),
                               ("eig3x3", eig3x3_specs(), "Eigen-pairs of a symmetric 3x3 matrix (closed form).")):
        for backend, suffix in (("numpy", ""), ("mpmath", "_mp")):
            out.append((f"{base}{suffix}.py", Generator(backend).module_source(
                specs, title=f"{title} ({backend})", key=f"builtin-{base}{suffix}", kind="eigen")))
    return out


def vdos_law_module():
    """(filename, text) of the generated VDOS-law prefactors (NumPy only)."""
    from yieldphonon.codegen.kernels import vdos_law_specs
    from yieldphonon.symbolic.vdos_law import vdos_law

    consts = {"EXPONENT_2D": float(vdos_law(2)[1]), "EXPONENT_3D": float(vdos_law(3)[1])}
    text = Generator("numpy").module_source(vdos_law_specs(), title="Low-frequency VDOS law at the yield point.",
                                            key="builtin-vdos-law", kind="asymptotics", constants=consts)
    return ("vdos_law.py", text)


def series_module(name: str, order: int):
    """The h-series as data: SERIES[name] = [(p, q, exact coefficient, float), ...] for terms c h^(p/q)."""
    from yieldphonon.symbolic.cache import cached_yield_series, derivation_key
    from yieldphonon.symbolic.report import tidy

    from yieldphonon.symbolic.yielding import SERIES_NAMES

    ys = cached_yield_series(name, order)
    data = {}
    for key in SERIES_NAMES:  # a fixed order, whether derived now or read from the cache
        terms = ys.series[key]
        rows = []
        for t in terms:
            c = tidy(t.coefficient)
            pw = sp.Rational(t.power)
            rows.append((int(pw.p), int(pw.q), sp.sstr(c), float(sp.N(c, 20))))
        data[key] = rows
    body = (
        f'"""Exact h-series at the continuum yield point of {name!r} (order {order}); m = d = kappa = 1.\n\n'
        "SERIES[name] = [(p, q, exact coefficient (SymPy syntax), float), ...] for terms c h^(p/q).\n"
        '"""\n\n'
        f"POTENTIAL = {name!r}\n"
        f"ORDER = {order}\n"
        f"SERIES = {{\n" + "".join(f"    {k!r}: {v!r},\n" for k, v in data.items()) + "}\n"
    )
    key = f"series-{name}-{order}-{derivation_key(get_potential(name), order)[:16]}"
    return (f"series_{name}.py", header("series", GENERATOR_VERSION, sp.__version__, key, body) + body)


def series3d_module(order: int = 1):
    """The 3D h-series of fcc Hertz as data: SERIES3D[case][name] = [(p, q, exact coefficient, float), ...]."""
    from yieldphonon.model import Model
    from yieldphonon.numeric.series import SERIES3D_CASES
    from yieldphonon.symbolic.cache import cached_yield_series, derivation_key
    from yieldphonon.symbolic.report import tidy
    from yieldphonon.symbolic.series3d_derived import SERIES3D_NAMES
    from yieldphonon.symbolic.potential import sym

    data, keys = {}, []
    for label, (ori, sense) in SERIES3D_CASES.items():
        model = Model("fcc", "hertz", h=0.01, orientation=ori, sense=sense)
        ys = cached_yield_series("hertz", order, model=model)
        data[label] = {name: [(int(sp.Rational(t.power).p), int(sp.Rational(t.power).q), sp.sstr(tidy(t.coefficient)),
                               float(sp.N(tidy(t.coefficient), 20))) for t in ys.series[name]]
                       for name in SERIES3D_NAMES}
        keys.append(derivation_key(sym("hertz"), order, model))
    body = (
        f'"""Exact 3D h-series at the continuum yield point of fcc Hertz (order {order}); m = d = kappa = 1.\n\n'
        "SERIES3D[case][name] = [(p, q, exact coefficient (SymPy syntax), float), ...] for terms c h^(p/q);\n"
        "cases: orientation and loading sense (yieldphonon.numeric.series.SERIES3D_CASES).\n"
        '"""\n\n'
        f"ORDER = {order}\n"
        "SERIES3D = {\n" + "".join(
            f"    {label!r}: {{\n" + "".join(f"        {k!r}: {v!r},\n" for k, v in rows.items()) + "    },\n"
            for label, rows in data.items()) + "}\n"
    )
    import hashlib

    key = f"series3d-fcc-{order}-{hashlib.sha256('|'.join(keys).encode()).hexdigest()[:16]}"
    return ("series3d_fcc.py", header("series", GENERATOR_VERSION, sp.__version__, key, body) + body)


def all_targets():
    """[(filename, text)] of every built-in target (runs the derivations; the series from the cache)."""
    out = []
    for kernel in BUILTIN_KERNELS:
        out += pair_modules(kernel)
    out += eig_modules()
    out.append(vdos_law_module())
    for name, order in SERIES_POTENTIALS.items():
        out.append(series_module(name, order))
    out.append(series3d_module())
    out.append(("__init__.py", '"""Generated kernels (see yieldphonon.codegen). Do not edit."""\n'))
    return out


def check(directory: Path = GENERATED):
    """Problems with the committed modules: [] if every one equals its in-memory regeneration."""
    from yieldphonon._header import read

    problems = []
    targets = dict(all_targets())
    directory = Path(directory)
    for fname, text in targets.items():
        path = directory / fname
        if not path.exists():
            problems.append(f"{fname}: missing")
            continue
        have = path.read_text()
        if have == text:
            continue
        _, rec, actual = read(have)
        if rec is not None and rec != actual:
            problems.append(f"{fname}: edited by hand (body hash mismatch)")
        else:
            problems.append(f"{fname}: stale (regeneration differs)")
    for path in sorted(directory.glob("*.py")):
        if path.name not in targets:
            problems.append(f"{path.name}: not a generated target (remove it)")
    return problems


def write_all(directory: Path = GENERATED):
    """Regenerate every built-in module (atomic writes); remove stale generated files; returns the paths."""
    directory = Path(directory)
    targets = all_targets()
    names = {f for f, _ in targets}
    paths = []
    for fname, text in targets:
        path = directory / fname
        if not path.exists() or path.read_text() != text:
            atomic_write(path, text)
        paths.append(path)
    for path in directory.glob("*.py"):
        if path.name not in names:
            path.unlink()
    return paths
