"""Command-line interface: ``drillstring COMMAND``.  User mistakes give one line and exit code 2."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .errors import ParameterError


def _modes(args) -> int:
    from .fe import fe_system
    from .geometry import paper_string
    from .modal import exact_frequencies, fe_frequencies
    from .paper import tables

    g = paper_string(args.pipe_elements, args.collar_elements)
    n = args.n_modes
    fe = fe_frequencies(fe_system(g, mass=args.mass), n)
    ex = exact_frequencies(g, n)
    paper = tables()["table2_torsional_natural_frequencies"]["omega_rad_s"]
    rows = []
    for i in range(n):
        p = paper[i] if i < len(paper) else None
        rows.append({"mode": i + 1, "fe_rad_s": float(fe[i]), "exact_rad_s": float(ex[i]),
                     "fe_vs_exact_pct": float((fe[i] / ex[i] - 1) * 100), "paper_rad_s": p,
                     "exact_vs_paper_pct": None if p is None else float((ex[i] / p - 1) * 100),
                     "fe_hz": float(fe[i] / (2 * np.pi)), "exact_hz": float(ex[i] / (2 * np.pi))})
    if args.json:
        print(json.dumps({"pipe_elements": args.pipe_elements, "collar_elements": args.collar_elements,
                          "mass": args.mass, "modes": rows}, indent=1))
        return 0
    print(f"Torsional natural frequencies, top clamped, bit free: FE {args.pipe_elements}+{args.collar_elements} "
          f"elements ({args.mass} mass), exact continuous shaft, paper Table 2 (3-D beam model)")
    print(f"{'mode':>4} {'FE rad/s':>10} {'exact rad/s':>12} {'FE-exact %':>10} {'paper rad/s':>11} {'exact-paper %':>13}")
    for r in rows:
        p = "" if r["paper_rad_s"] is None else f"{r['paper_rad_s']:11.2f} {r['exact_vs_paper_pct']:13.2f}"
        print(f"{r['mode']:>4} {r['fe_rad_s']:10.4f} {r['exact_rad_s']:12.4f} {r['fe_vs_exact_pct']:10.3f} {p}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="drillstring", description="Torsional stick-slip of drill strings: models, FMUs, studies.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    m = sub.add_parser("modes", help="natural frequencies: FE vs exact vs the paper's Table 2")
    m.add_argument("--pipe-elements", type=int, default=64, help="elements in the drill pipe (default 64)")
    m.add_argument("--collar-elements", type=int, default=32, help="elements in the collars (default 32)")
    m.add_argument("--mass", choices=("consistent", "lumped", "mixed"), default="consistent", help="FE mass matrix")
    m.add_argument("--n-modes", type=int, default=10, help="number of modes (default 10)")
    m.add_argument("--json", action="store_true", help="print JSON")
    m.set_defaults(func=_modes)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ParameterError as e:
        print(f"drillstring {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
