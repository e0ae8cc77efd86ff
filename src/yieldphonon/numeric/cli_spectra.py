"""``yieldphonon vdos`` and ``yieldphonon dispersion map|angle|line|collapse``.

Registered with :func:`add_parsers` on the subparsers of :mod:`yieldphonon.cli`.
Outputs go to a temporary name beside the target, then are renamed.
"""

from __future__ import annotations

import json
import sys

from yieldphonon._io import atomic_output, check_writable
from yieldphonon.errors import ParameterError


def _save_npz(path, **arrays):
    import numpy as np

    check_writable(path)
    with atomic_output(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)


def _floats(name):
    def conv(text):
        import argparse
        import math

        try:
            vals = [float(t) for t in text.split(",") if t.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be comma-separated numbers, got {text!r}") from None
        if not vals or not all(math.isfinite(v) for v in vals):
            raise argparse.ArgumentTypeError(f"{name} must be finite numbers, got {text!r}")
        return vals

    conv.__name__ = name
    return conv


def _progress(total, enabled):
    """A tqdm bar on stderr shown after 1 s (or None)."""
    if not enabled:
        return None, None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=total, file=sys.stderr, delay=1.0, unit="row", leave=False)
    return bar, bar.update


def _cmd_vdos(args):
    from yieldphonon.numeric import vdos as V

    if args.N < 1:
        raise ParameterError("--N", f"must be an integer >= 1, got {args.N}")
    if args.bins < 1:
        raise ParameterError("--bins", f"must be an integer >= 1, got {args.bins}")
    if args.method == "histogram":
        rows = args.N // 2 + 1
    else:
        rows = args.N
    bar, cb = _progress(rows, not args.json)
    try:
        try:
            r = V.vdos(args.h, gamma=args.gamma, dgamma=args.dgamma, Nx=args.N, potential=args.potential,
                       method=args.method, bins=args.bins, reference=args.reference, backend=args.backend, progress=cb)
        except ParameterError as exc:  # name the CLI parameter
            name = {"h": "--h", "gamma": "--gamma", "dgamma": "--dgamma", "N": "--N", "bins": "--bins",
                    "backend": "--backend", "method": "--method"}.get(exc.name, exc.name)
            raise ParameterError(name, str(exc).split(": ", 1)[-1]) from None
    finally:
        if bar is not None:
            bar.close()
    if args.out:
        _save_npz(args.out, omega_edges=r.omega_edges, omega=r.omega, D=r.D)
    s = r.summary()
    if args.json:
        print(json.dumps(s))
    else:
        strain = f"gamma = {r.gamma:.12g}" + (f" (dgamma = {r.dgamma:.3g})" if r.dgamma is not None else "")
        print(f"VDOS {r.Nx} x {r.Ny} lattice ({r.potential}, h = {r.h:g}, {strain}, {r.method}): "
              f"{r.modes} modes in {r.seconds:.3f} s\n"
              f"  low-omega exponent {r.low_omega_exponent:.4f} over omega in [{r.fit_range[0]:.3g}, {r.fit_range[1]:.3g}]\n"
              f"  D / (c h^-7/8 omega^1/2) = {r.prefactor_ratio:.4f} there\n"
              f"  negative modes (omega_-^2 < 0): {r.negative_modes}; zero: {r.zero_modes}; "
              f"below the bins: {r.below:g}; above: {r.above:g}"
              + (f"\n  wrote {args.out}" if args.out else ""))
    return 0


def _strain_kw(args):
    if (args.gamma is None) == (args.dgamma is None):
        raise ParameterError("--gamma", "give exactly one of --gamma and --dgamma")
    return {"gamma": args.gamma} if args.gamma is not None else {"dgamma": args.dgamma}


def _cmd_dispersion(args):
    import numpy as np

    from yieldphonon.numeric import dispersion as Dm

    what = args.what
    if what == "collapse":
        c = Dm.collapse(args.hs, args.dgammas, potential=args.potential)
        arrays = {"h": c.h, "dgamma": c.dgamma, "x": c.x, "y": c.y, "l_c": c.l_c}
        for k, v in c.curves.items():
            arrays[f"y_{k}"] = v
            arrays[f"deviation_{k}"] = c.deviation[k]
        summary = {"h": c.h.tolist(), "dgamma": c.dgamma.tolist(), "l_c": c.l_c.tolist(),
                   "deviation": {k: v.tolist() for k, v in c.deviation.items()}}
        text = "\n".join(
            [f"{'h':>6} {'dgamma':>9} {'l_c':>9} " + " ".join(f"{'dev_' + k:>12}" for k in c.deviation)]
            + [f"{c.h[i]:6.3g} {c.dgamma[i]:9.2e} {c.l_c[i]:9.3g} " + " ".join(f"{c.deviation[k][i]:12.3e}" for k in c.deviation)
               for i in range(len(c.h))])
    else:
        if args.h is None:
            raise ParameterError("--h", "is required")
        kw = _strain_kw(args)
        if what == "map":
            m = Dm.dispersion_map(args.h, n=args.n, potential=args.potential, **kw)
            arrays = {"kx": m.kx, "ky": m.ky, "omega_minus": m.omega_minus, "gamma": m.gamma, "dgamma": m.dgamma, "b": m.b}
        elif what == "angle":
            a = Dm.angular(args.h, k=args.k or (0.01, 0.1, 1.0), potential=args.potential, **kw)
            arrays = {k: np.asarray(v) for k, v in a.items()}
        else:
            kk = None if not args.k else np.asarray(args.k)
            a = Dm.along_theta_c(args.h, k=kk, potential=args.potential, **kw)
            arrays = {k: np.asarray(v) for k, v in a.items()}
        summary = {"shape": {k: list(np.shape(v)) for k, v in arrays.items()}}
        text = f"dispersion {what}: " + ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
    if args.out:
        _save_npz(args.out, **arrays)
        text += f"\nwrote {args.out}"
    print(json.dumps(summary) if args.json else text)
    return 0


def add_parsers(sub, finite_float, integer):
    """Register ``vdos`` and ``dispersion`` on the argparse subparsers ``sub``."""
    v = sub.add_parser("vdos", help="vibrational density of states of an N x N lattice (Fig. 3d)")
    v.add_argument("--h", type=finite_float("--h"), required=True, help="overlap parameter, 0 < h < 1")
    g = v.add_mutually_exclusive_group(required=True)
    g.add_argument("--gamma", type=finite_float("--gamma"), help="shear strain")
    g.add_argument("--dgamma", type=finite_float("--dgamma"), help="gamma_c - gamma (from --reference's gamma_c)")
    v.add_argument("--N", type=integer("--N"), default=4000, help="Nx = Ny = N (default 4000: 32 M modes)")
    v.add_argument("--method", choices=("histogram", "triangle"), default="histogram")
    v.add_argument("--bins", type=integer("--bins"), default=200, help="number of logarithmic bins")
    v.add_argument("--reference", choices=("continuum", "lattice"), default="continuum", help="gamma_c that --dgamma is measured from")
    v.add_argument("--backend", choices=("numpy", "numba"), default="numpy")
    v.add_argument("--potential", default="hertz")
    v.add_argument("--out", default=None, help="write omega_edges, omega, D to this .npz")
    v.add_argument("--json", action="store_true", help="one JSON object: seconds, modes, low_omega_exponent, prefactor_ratio, negative_modes")
    v.set_defaults(func=_cmd_vdos)

    d = sub.add_parser("dispersion", help="continuum dispersion near yield: map, angle, line (Fig. 3a-c), collapse (Fig. 4)")
    d.add_argument("what", choices=("map", "angle", "line", "collapse"))
    d.add_argument("--h", type=finite_float("--h"), default=None, help="overlap parameter (map, angle, line)")
    d.add_argument("--gamma", type=_floats("--gamma"), default=None, help="comma-separated strains")
    d.add_argument("--dgamma", type=_floats("--dgamma"), default=None, help="comma-separated gamma_c - gamma")
    d.add_argument("--k", type=_floats("--k"), default=None, help="wave numbers (angle, line)")
    d.add_argument("--n", type=integer("--n"), default=201, help="points per axis (map)")
    d.add_argument("--hs", type=_floats("--hs"), default=[0.02, 0.05, 0.1], help="h values (collapse)")
    d.add_argument("--dgammas", type=_floats("--dgammas"), default=[1e-6, 1e-7, 1e-8], help="dgamma values (collapse)")
    d.add_argument("--potential", default="hertz")
    d.add_argument("--out", default=None, help="write the arrays to this .npz")
    d.add_argument("--json", action="store_true")
    d.set_defaults(func=_cmd_dispersion)
    return sub
