"""``yieldphonon yield``: the continuum yield point (with the instability and soft direction) or a crystal's."""

from __future__ import annotations

HELP = """Without --N: the infinite crystal. It is first checked at rest (long-wave and finite-k);
gamma_c is the first strain of the dynamical instabilities, "long-wave" (the continuum
limit, eqmain:lambda_0, with the soft direction u_c and theta_c in 2D), "stiffness-jump"
(the long waves go unstable by a jump where a bond crosses its cutoff: Hooke and other
contacts that do not soften, given in bond) or "finite-k" (a wave vector k != 0 of the
zone goes soft first, given in k_soft). A crystal unstable at rest gets gamma_c null
(exit 0, a note on stderr).

With --N or --cells: the periodic crystal of N x N (x N) primitive cells (or the supercell
given), k = x.b with x = S^-1 m mod 1 (b reciprocal to the deformed primitive vectors),
and its soft wave vectors. At most 1e9 k-points (~an hour); a 4000 x 4000 crystal takes ~10 s.

JSON keys: gamma_c, stable_at_rest, instability, theta_c (2D, radians), soft_direction,
polarisation, relative_error, bond, k_soft, unstable_mode (unstable at rest), warnings, provenance;
finite crystal: gamma_c, theta_c, k_soft, supercell, k_points, k_set, stable_at_rest, warnings.

examples:
  yieldphonon yield --h 0.05 --json
  yieldphonon yield --h 0.05 --N 6
  yieldphonon yield --potential lj:2.5 --json
  yieldphonon yield --lattice fcc --h 0.05 --orientation 'x=[11-2],y=[111]' --sense negative
"""


def register(sub):
    from yieldphonon.cli.args import add_model_args, integer

    p = sub.add_parser("yield", help="yield strain of the continuum or of a periodic crystal", description=HELP)
    add_model_args(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--N", type=integer("--N", 1, 10**9), default=None, help="N cells per primitive direction")
    g.add_argument("--cells", default=None, help="cells per direction, e.g. 6,4 or 4,4,8")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)
    return p


def parse_cells_flag(text, dim):
    """``--cells``: counts or a supercell matrix, ASCII digits only (:func:`yieldphonon.cli.args.cells_flag`)."""
    from yieldphonon.cli.args import cells_flag

    return cells_flag(text, dim)


def run(args):
    import numpy as np

    from yieldphonon.cli.args import emit, flags, model_from_args, say

    model = model_from_args(args, basis=True)
    if hasattr(model, "n_sites"):
        return _run_basis(args, model)
    cells = args.N if args.N is not None else (parse_cells_flag(args.cells, model.dim) if args.cells is not None
                                               else None)
    with flags({"N": "--N" if args.N is not None else "--cells"}):
        if cells is not None:
            from yieldphonon.errors import NoYieldError
            from yieldphonon.numeric.lattice import (PhaseTable, lattice_yield, min_eigenvalue, parse_cells,
                                                   supercell_text)

            S = parse_cells(cells, model.dim)
            if abs(round(np.linalg.det(S))) > 4 * 10**6:
                say(f"scanning {abs(round(np.linalg.det(S))):.3g} wave vectors ...")
            size = supercell_text(S)
            try:
                y = lattice_yield(model, S)
            except NoYieldError as exc:
                if exc.name != "lattice":  # no yield on the path: exit 2 as before
                    raise
                # unstable at rest: reported, exit 0, gamma_c null (as without --N)
                lam = float(min_eigenvalue(model, S, [0.0])[0][0])
                note = (f"the {size} crystal of {model.label} is unstable at rest: min_k lambda_min = {lam:.4g}; "
                        "no yield strain")
                out = {"gamma_c": None, "stable_at_rest": False, "instability": None, "theta_c": None,
                       "k_soft": [], "unstable_mode": {"lambda_min": lam}, **PhaseTable(model.bonds.n, S).describe(),
                       "warnings": [note]}
                emit(args, out, note, model=model, parameters={"cells": S.tolist()})
                return 0
            out = {"gamma_c": y.gamma_c, **y.summary(), "stable_at_rest": True, "warnings": []}
            emit(args, out, y.text(), model=model, parameters={"cells": S.tolist()})
            return 0
        from yieldphonon.numeric.stability import stability

        r = stability(model)
    out = {**r.yield_summary(), "warnings": []}  # the report renders itself (the whole of it: `crystal --json`)
    text = r.yield_text()
    if not r.stable_at_rest or r.gamma_c is None:
        out["warnings"].append(text)
    emit(args, out, text, model=model)
    return 0


def _run_basis(args, model):
    """A crystal with a basis: gamma_c = the first of its relaxed criteria (long-wave, optical-gamma, finite-k;
    Born is reported by `crystal`), the soft mode, and with --N the N x N (x N) crystal's yield."""
    from yieldphonon.cli.args import emit, flags
    from yieldphonon.errors import ParameterError

    if args.cells is not None:
        raise ParameterError("--cells", f"{model.lattice.name} has a basis: give --N (an N x N (x N) crystal)")
    with flags():
        from yieldphonon.numeric.basis.criteria import basis_stability

        r = basis_stability(model, N=args.N if args.N is not None else 6)
    s = r.summary()
    dyn = {k: v for k, v in s["criteria"].items() if k in ("long-wave", "optical-gamma", "finite-k")}
    if args.N is not None:
        out = {"gamma_c": s["lattice"].get("gamma"), "stable_at_rest": s["stable_at_rest"],
               "crystal": "relaxed", "N": args.N, "lattice": s["lattice"], "warnings": []}
        g = out["gamma_c"]
        text = (f"{model.label}: the {args.N}^{model.dim} crystal (relaxed) yields at gamma_c = {g:.12g}"
                if g is not None else f"{model.label}: the {args.N}^{model.dim} crystal does not yield on the path")
    else:
        out = {"gamma_c": s["gamma_c"], "stable_at_rest": s["stable_at_rest"], "instability": s["instability"],
               "crystal": "relaxed", "criteria": dyn, "first_mode": s["first_mode"], "warnings": []}
        text = r.text()
    if not s["stable_at_rest"] or out["gamma_c"] is None:
        out["warnings"].append(text.splitlines()[0])
    emit(args, out, text, model=model, parameters={"N": args.N})
    return 0
