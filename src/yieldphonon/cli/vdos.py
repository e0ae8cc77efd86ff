"""``yieldphonon vdos``: the vibrational density of states of a periodic crystal (Fig. 3d; 3D: non-Debye omega^{3/2})."""

from __future__ import annotations

HELP = """D(omega) of the periodic crystal of N x N (x N) primitive cells, every branch at every k != 0,
on logarithmic bins, normalised to 1 when every mode is stable (modes with omega^2 < 0 past
yield are counted in negative_modes, never dropped). Methods: histogram (exact counts),
triangle (2D) or tetrahedron (3D) (linear simplices: smooth D from a coarser grid), adaptive
(--omega W1,W2,...: the cumulative count N(< omega) and D(omega) of the infinite crystal at low
frequencies, by rays from k = 0 and adaptive quadrature over directions, each with an error
estimate; down to omega -> 0, at gamma_c itself with --dgamma 0: the regime of the near-yield law
that a grid cannot reach).

With --dgamma (near yield) the low-omega law D ~ C omega^(d - 3/2) of the model at its own h is
compared (prefactor_ratio; C from the near-yield coefficients, eqmain:analytical_vdos in 2D);
with --gamma no law is compared unless --law is given.

Crystals with a basis (--lattice hcp, square-ab, triangular-ab): the histogram of every branch of
the relaxed crystal; --dgamma is measured from the relaxed long-wave strain where that criterion
fails first (else refused, naming the one that fails first: give --gamma), or with --reference
lattice from the periodic crystal's (--N or --cells, default 6); the law is the relaxed crystal's.

Limits: at most 1e9 cells (time), 1e6 bins; memory is bounded (blocks) whatever N.
Time: 4000 x 4000 (32 M modes) ~0.15 s (2D, histogram); 3D 128^3 ~2 s, 256^3 ~15 s.

JSON keys: model, gamma, dgamma, method, backend, supercell, k_points, modes, negative_modes,
zero_modes, below, above, integral, omega_range, bins, fit_range, low_omega_exponent, law,
prefactor_ratio, seconds, warnings, provenance. --out FILE.npz (+ FILE.npz.json) or FILE.nc:
omega_edges, omega, D, counts (and ratio to the law). --method adaptive: model, gamma, dgamma,
method, cumulative [{omega, N, error, D, D_error, law, ratio}] (law = (2/(2d-1)) C omega^(d-1/2),
ratio = N / law), law_C, law_exponent, correction {exponent, prefactor} (|ratio - 1| ~
prefactor omega^exponent), u_star, directions, seconds, warnings; --out: omega, N, N_error, D,
D_error (law, ratio).

examples:
  yieldphonon vdos --h 0.05 --dgamma 1e-8 --N 4000
  yieldphonon vdos --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]' --gamma 0 --N 64 --method tetrahedron
  yieldphonon vdos --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]' --dgamma 0 --method adaptive \
      --omega 1e-6,1e-5,1e-4,1e-3
"""


def register(sub):
    from yieldphonon.cli.args import add_model_args, add_output_args, add_strain_args, float_list, integer

    p = sub.add_parser("vdos", help="vibrational density of states of a periodic crystal", description=HELP)
    add_model_args(p)
    add_strain_args(p, zero_dgamma=True)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--N", type=integer("--N", 1, 10**9), default=None,
                   help="cells per primitive direction (default 4000 in 2D, 128 in 3D)")
    g.add_argument("--cells", default=None, help="cells per direction, e.g. 4000,2000 or 64,64,128, or a supercell "
                                                 "matrix with rows separated by ';', e.g. '64,0,0;32,64,0;0,0,64'")
    p.add_argument("--method", choices=("histogram", "triangle", "tetrahedron", "adaptive"), default="histogram",
                   help="histogram (any d), triangle (2D), tetrahedron (3D), adaptive (low frequencies, --omega)")
    p.add_argument("--omega", type=float_list("--omega", 0, None, max_len=200), default=None,
                   help="frequencies of --method adaptive, comma-separated (> 0)")
    p.add_argument("--rtol", type=float, default=1e-6, help="relative accuracy of --method adaptive (1e-12..1e-2)")
    p.add_argument("--bins", type=integer("--bins", 2, 10**6), default=200, help="logarithmic bins")
    p.add_argument("--backend", choices=("auto", "numpy", "numba"), default="auto",
                   help="histogram engine (numba: the optional compiled path)")
    p.add_argument("--threads", type=integer("--threads", 1, 256), default=None,
                   help="threads of the NumPy histogram (default: the cores available, at most 4)")
    p.add_argument("--law", choices=("auto", "near-yield", "none"), default="auto",
                   help="compare with D ~ C omega^(d-3/2) (auto: with --dgamma)")
    add_output_args(p, "write omega_edges, omega, D, counts")
    p.set_defaults(func=run)
    return p


def run(args):
    from yieldphonon.cli.args import cells_arg, check_out, flags, model_from_args
    from yieldphonon.cli.progress import bar
    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric.vdos import vdos

    check_out(args, (".npz", ".nc"))
    model = model_from_args(args, basis=True)
    basis = hasattr(model, "n_sites")
    if basis:
        _check_basis(args, model)
    elif args.method == "adaptive" or args.omega is not None:
        return _run_adaptive(args, model)
    if args.dgamma == 0:
        raise ParameterError("--dgamma", "0 (gamma_c itself) needs --method adaptive (a periodic crystal's count at "
                                         "gamma_c: give --gamma)" if not basis else
                             "0 (gamma_c itself) needs --method adaptive, which crystals with a basis do not have "
                             "yet: give --gamma")
    cells = cells_arg(args, model.dim)
    with flags({"cells": "--N" if args.cells is None else "--cells", "N": "--N"}):
        st, law = _strain_and_law(args, model, cells if cells is not None else 6)
        if basis:  # every branch of the relaxed crystal (numeric/basis/vdos.py)
            from yieldphonon.numeric.basis.vdos import basis_vdos

            r = basis_vdos(model, st.gamma, cells=cells, bins=args.bins, law=law)
        else:
            with bar("vdos", quiet=args.quiet or args.json) as progress:
                r = vdos(model, st.gamma, cells=cells, method=args.method, bins=args.bins, backend=args.backend,
                         law=law, progress=progress, threads=args.threads)
    params = {"gamma": st.gamma, "dgamma": st.dgamma, "reference": args.reference, "cells": r.supercell,
              "method": r.method, "backend": r.backend, "bins": args.bins, "law": law}
    return _deliver(args, model, r, r.text(st.dgamma if args.dgamma is not None else None), params, st)


def _strain_and_law(args, model, cells):
    """The resolved --gamma / --dgamma (measured from the crystal of ``cells`` with --reference lattice) and the
    near-yield law (C, p) to compare with (None: none): :func:`~yieldphonon.numeric.asymptotics.near_yield`, or the
    relaxed crystal's :func:`~yieldphonon.numeric.basis.nearyield.basis_near_yield` for a crystal with a basis
    (there only where its long-wave criterion fails first: --law near-yield is refused otherwise, auto compares
    none)."""
    from yieldphonon.numeric.strain import resolve_strain

    st = resolve_strain(model, args.gamma, args.dgamma, args.reference, cells, names=("--gamma", "--dgamma"))
    if not (args.law == "near-yield" or (args.law == "auto" and args.dgamma is not None)):
        return st, None
    if hasattr(model, "n_sites"):
        from yieldphonon.errors import NoYieldError
        from yieldphonon.numeric.basis.nearyield import basis_near_yield

        try:
            ny = basis_near_yield(model)
        except NoYieldError as exc:  # --reference lattice on a crystal whose long-wave criterion is not first
            if args.law == "auto":
                return st, None
            raise exc.renamed("--law") from None
    else:
        from yieldphonon.numeric.asymptotics import near_yield

        ny = near_yield(model)
    return st, (ny.vdos_C, ny.vdos_exponent)


def _run_adaptive(args, model):
    """--method adaptive: N(< omega) and D(omega) at --omega by rays and adaptive quadrature."""
    from yieldphonon.cli.args import flags
    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric.strain import resolve_strain
    from yieldphonon.numeric.vdos import vdos

    if args.method != "adaptive":
        raise ParameterError("--omega", f"is for --method adaptive, not --method {args.method}")
    if args.omega is None:
        raise ParameterError("--omega", "--method adaptive needs the frequencies, e.g. --omega 1e-6,1e-5,1e-4")
    for flag, given in (("--N", args.N), ("--cells", args.cells), ("--threads", args.threads)):
        if given is not None:
            raise ParameterError(flag, "does not apply to --method adaptive (the infinite crystal, no grid)")
    with flags({"omega": "--omega", "rtol": "--rtol"}):
        st = resolve_strain(model, args.gamma, args.dgamma, args.reference, 6, names=("--gamma", "--dgamma"),
                            zero_ok=True)
        law = args.law == "near-yield" or (args.law == "auto" and args.dgamma is not None)
        r = vdos(model, st.gamma, method="adaptive", omega=args.omega, rtol=args.rtol, law=law)
    params = {"gamma": st.gamma, "dgamma": st.dgamma, "reference": args.reference, "method": "adaptive",
              "omega": list(args.omega), "rtol": args.rtol, "law": law}
    return _deliver(args, model, r, r.text(), params, st)


def _check_basis(args, model):
    """A crystal with a basis has the histogram of every branch of the relaxed crystal
    (:func:`~yieldphonon.numeric.basis.vdos.basis_vdos`) only: refuse the other methods' flags."""
    from yieldphonon.errors import ParameterError

    for flag, bad in (("--method", args.method != "histogram"), ("--omega", args.omega is not None),
                      ("--backend", args.backend not in ("auto", "numpy")), ("--threads", args.threads is not None)):
        if bad:
            raise ParameterError(flag, f"a crystal with a basis ({model.lattice.name}) has the histogram of every "
                                       "branch only so far (--method histogram, NumPy)")


def _deliver(args, model, r, text, params, strain=None) -> int:
    """The result's summary (with the resolved strain's Delta_gamma and warnings), --out files, and the output."""
    from yieldphonon.cli.args import emit
    from yieldphonon.outputs import provenance, write_arrays

    s = r.summary()
    if strain is not None:
        s["dgamma"] = strain.dgamma
        s["warnings"] = list(strain.warnings) + list(s.get("warnings", []))
    if args.out:
        for path in write_arrays(args.out, r.variables(), provenance(model, params)):
            text += f"\n  wrote {path}"
    emit(args, s, text, model=model, parameters=params)
    return 0
