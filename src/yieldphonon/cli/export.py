"""``yieldphonon export``: the sheared crystal in another tool's format (phonopy)."""

from __future__ import annotations

HELP = """Write the sheared crystal for another tool. phonopy: phonopy_params.yaml in --out DIR with the
exact analytic force constants of the bond set (phonopy's D(k) = Lambda(k) to 2e-15; no finite
differences), the sheared primitive cell kept as it is (primitive_matrix P, no symmetrisation), units
d, m = 1 and frequencies omega itself (factor 1, no 2 pi). 2D models are a slab (out-of-plane force
constants zero: a flat branch at 0). Then phonopy's band, mesh, DOS, group-velocity and animation
tools work on it:

  phonopy-load DIR/phonopy_params.yaml --factor 1 --nosym --band auto
  phonopy-load DIR/phonopy_params.yaml --factor 1 --nosym --mesh 16 16 16 --dos

(--factor 1: phonopy takes its frequency factor from its calculator, not from the file.) Needs the
interop extra: pip install 'yieldphonon[interop]'.

JSON keys: what, path, gamma, dgamma, gamma_c, supercell, atoms, load, provenance.

examples:
  yieldphonon export phonopy --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]' --dgamma 1e-4 --out fcc_near
  yieldphonon export phonopy --h 0.05 --gamma 0 --supercell 4 --out tri
"""


def _supercell(text):
    """--supercell: 1 to 3 comma-separated integers in [1, 1000]."""
    import argparse

    from yieldphonon.cli.args import integer

    parts = text.split(",")
    if not 1 <= len(parts) <= 3:
        raise argparse.ArgumentTypeError(f"--supercell takes 1 to 3 comma-separated integers, got {text!r}")
    one = integer("--supercell", 1, 1000)
    return [one(t) for t in parts]


def register(sub):
    from yieldphonon.cli.args import add_model_args, add_strain_args

    p = sub.add_parser("export", help="the sheared crystal for phonopy", description=HELP)
    p.add_argument("what", choices=("phonopy",))
    add_model_args(p)
    add_strain_args(p)
    p.add_argument("--supercell", type=_supercell, default=None,
                   help="N (N x N (x N)) or one N per direction, e.g. 4 or 4,4,2 (default: the smallest that holds "
                        "every interacting bond on its own atom)")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for phonopy_params.yaml (created)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)
    return p


def run(args):
    import numpy as np

    from yieldphonon.cli.args import emit, flags, model_from_args
    from yieldphonon.errors import ParameterError

    try:
        from yieldphonon.interop import write_phonopy
        from yieldphonon.interop.phonopy_bridge import default_supercell
    except ImportError as exc:
        raise ParameterError("export", f"needs the interop extra ({exc.name} is missing): "
                                       "pip install 'yieldphonon[interop]'") from None
    model = model_from_args(args)
    sc = args.supercell
    if sc is not None and len(sc) not in (1, model.dim):
        raise ParameterError("--supercell", f"takes 1 or {model.dim} numbers for a {model.dim}D model, got {sc}")
    sc = None if sc is None else (sc[0] if len(sc) == 1 else np.diag(sc))
    names = {"gamma": "--gamma", "dgamma": "--dgamma", "supercell": "--supercell", "out_dir": "--out"}
    with flags(names):
        path = write_phonopy(model, args.gamma, dgamma=args.dgamma, supercell=sc, out_dir=args.out)
        S = default_supercell(model, args.gamma, dgamma=args.dgamma) if sc is None else np.asarray(
            sc if np.ndim(sc) == 2 else sc * np.eye(model.dim, dtype=int))
    import yaml  # phonopy's dependency

    conf = yaml.safe_load(path.read_text()).get("phonopy", {}).get("configuration", {})
    atoms = int(round(abs(np.linalg.det(S))))
    load = f"phonopy-load {path} --factor 1 --nosym --band auto"
    summary = {"what": "phonopy", "path": str(path), "gamma": float(conf.get("gamma")),
               "dgamma": None if conf.get("dgamma") in (None, "None") else float(conf["dgamma"]),
               "gamma_c": None if conf.get("gamma_c") in (None, "None") else float(conf["gamma_c"]),
               "supercell": np.asarray(S).astype(int).tolist(), "atoms": atoms, "load": load}
    text = (f"wrote {path}: {model.label} at gamma = {summary['gamma']:.12g}, supercell "
            f"{summary['supercell']} ({atoms} atoms), exact force constants\n  then: {load}")
    emit(args, summary, text, model=model, parameters={"gamma": args.gamma, "dgamma": args.dgamma,
                                                       "supercell": summary["supercell"]})
    return 0
