"""The ``avalanches`` command: the verification report, theory evaluations, simulations,
sweeps, movies, figures and the calibration to a material. The commands, each with its own
--help::

    avalanches verify [--only ID ...] [--report DIR] [--workers N]
    avalanches reproduce [--report DIR] [--workers N]   (verify + figures, one cluster)
    avalanches theory hs --delta D [--digits N]
    avalanches theory hs --material FILE --theta DEG     (h_stop in mm)
    avalanches theory hc --delta D | --material FILE --theta DEG
    avalanches theory front --delta D
    avalanches simulate A | B | custom ... | --material FILE --theta DEG --h 3mm
    avalanches calibrate --law fp2003-glass [--eta-at THETA H] [--out FILE]
    avalanches sweep ... | movie ... | figures [NAME ...]
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_workers", "build_parser", "main", "workers_count"]


def _cmd_verify(args: argparse.Namespace) -> int:
    from figures.work_precision import plot_entries
    from verification.registry import run
    from verification.report import write_report

    def progress(cid: str) -> None:
        print(f"[verify] {cid} ...", file=sys.stderr, flush=True)

    try:
        entries = run(args.only, progress=progress, workers=args.workers)
    except KeyError as exc:
        print(f"avalanches verify: {exc.args[0]}", file=sys.stderr)
        return 2
    js, md = write_report(entries, args.report, plot=plot_entries)
    for e in entries:
        print(f"{e.id:28s} {e.verdict:10s} {e.run_time_s:8.2f} s")
    print(f"wrote {js} and {md}")
    return 0


def _material_point(args: argparse.Namespace, quantity: str) -> dict:
    """h_stop (hs) or h_start (hc) of a material file at --theta, in mm and model units."""
    from theory.calibration import Material

    if args.theta is None:
        raise ValueError("--material needs --theta (degrees)")
    m = Material.load(args.material)
    d = m.delta(args.theta)
    h = m.h_stop(args.theta) if quantity == "hs" else m.h_start(args.theta)
    name = "h_stop" if quantity == "hs" else "h_start"
    return {"quantity": name, "material": m.name, "theta_deg": args.theta, "delta": d,
            f"{name}_mm": h * 1e3, f"{name}_d": h / m.d, "model_units": h / m.length_unit,
            "length_unit_mm": m.length_unit * 1e3}


def _need_delta(args: argparse.Namespace) -> None:
    if args.delta is None:
        raise ValueError("give --delta D, or --material FILE --theta DEG")


def _theory_hs(args: argparse.Namespace) -> dict:
    import mpmath as mp

    import theory

    if args.material:
        return _material_point(args, "hs")
    _need_delta(args)
    if args.digits:
        with mp.workdps(args.digits + 20):  # read the decimal delta at full precision
            delta_in = mp.mpf(args.delta)
    else:
        delta_in = float(args.delta)
    r = theory.existence_limit(delta_in, digits=args.digits)

    def as_out(v):
        return mp.nstr(v, args.digits) if args.digits else float(v)

    return {
        "quantity": "h_s",
        "delta": args.delta if args.digits else float(args.delta),
        "digits": args.digits,
        "h_s": as_out(r.h_s),
        "rho0": as_out(r.rho0),
        "supercritical": bool(r.supercritical),
        "h_c": float(r.h_c),
    }


def _theory_hc(args: argparse.Namespace) -> dict:
    import theory

    if args.material:
        return _material_point(args, "hc")
    _need_delta(args)
    d = float(args.delta)
    return {"quantity": "h_c", "delta": d, "h_c": float(theory.neutral_curve(d))}


def _theory_front(args: argparse.Namespace) -> dict:
    import theory

    d = float(args.delta)
    return {"quantity": "V", "delta": d, "V": float(theory.front_speed(d))}


def _real_text(text: str) -> str:
    """A real-number argument kept as text, so that --digits reads delta exactly (0.5000001
    means that decimal, not its nearest binary float)."""
    try:
        float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a real number: {text!r}") from None
    return text


def _cmd_theory(args: argparse.Namespace) -> int:
    from numerics.support import dumps

    try:
        out = args.theory_fn(args)
    except ValueError as exc:
        print(f"avalanches theory {args.quantity}: {exc}", file=sys.stderr)
        return 2
    print(dumps(out, indent=2))
    return 0


def _cmd_figures(args: argparse.Namespace) -> int:

    from figures import registry as F

    if args.list:
        for name in F.MODULES:
            f = F.get(name)
            print(f"{name:24s} {f.needs:14s} {f.title}")
        return 0
    try:
        made = F.make(args.names, args.report, workers=args.workers)
    except (KeyError, FileNotFoundError) as exc:
        print(f"avalanches figures: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        return 2
    F.link_index(args.report, made)  # each figure under the claims it supports
    for name, paths in made.items():
        print(f"[figures] {name}: {', '.join(str(p) for p in paths)}", file=sys.stderr)
    return 0


def workers_count(text: str) -> int:
    """The argparse type of ``--workers``: a positive integer.

    Args:
        text: the option's value as typed.

    Returns:
        The number of workers.

    Raises:
        argparse.ArgumentTypeError: not a positive integer.
    """
    n = int(text) if text.isdigit() else 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"--workers {text!r}: a positive integer (1: all in "
                                         "this process, one after another)")
    return n


def add_workers(p: argparse.ArgumentParser, what: str) -> None:
    """Add the ``--workers N`` option (default: one per core) to a command's parser.

    Args:
        p: the command's parser.
        what: what the workers run, for the help text (e.g. "claims").
    """
    import os

    p.add_argument("--workers", type=workers_count, default=os.cpu_count() or 1,
                   help=f"run the {what} as tasks on a local dask cluster of this many "
                        "single-thread workers (default: one per core; 1: in this process)")


_RAW = argparse.RawDescriptionHelpFormatter

VERIFY_DOC = """Judge the claims (every one, or --only IDS) and write REPORT/claims.json and
REPORT/index.md: each claim's verdict (confirmed / refined / refuted / open), error,
tolerance, note and falsifiers.

examples:
  avalanches verify                           # every claim, one worker per core
  avalanches verify --only hs-near-half front-speed --workers 1
"""
THEORY_DOC = """Evaluate one analytic result of the paper and print it as JSON: the float path,
or mpmath with --digits; with --material (a file of `avalanches calibrate`) in millimetres.

examples:
  avalanches theory hs --delta 1.2
  avalanches theory hs --delta 0.5000001 --digits 40
  avalanches theory hc --material beads.json --theta 24
  avalanches theory front --delta 0.3
"""
FIGURES_DOC = """Draw figures (every one, or NAME ...) into REPORT/figures/, computing only what
each needs (a theory figure starts no simulator); --list shows them with what they need.

examples:
  avalanches figures --list
  avalanches figures stability-diagram hs-asymptotics
"""


def build_parser() -> argparse.ArgumentParser:
    """The ``avalanches`` parser with every subcommand.

    Returns:
        The parser; each subcommand sets ``fn``, the function that runs it.
    """
    p = argparse.ArgumentParser(prog="avalanches", description=__doc__, formatter_class=_RAW,
                                epilog="`avalanches COMMAND --help` for each command's purpose "
                                       "and examples")
    sub = p.add_subparsers(dest="command", required=True)

    v = sub.add_parser("verify", help="run the claims registry and write report/",
                       description=VERIFY_DOC, formatter_class=_RAW)
    v.add_argument("--only", nargs="+", metavar="ID", help="run only these claim ids")
    v.add_argument("--report", default="report", help="output folder (default: report)")
    add_workers(v, "claims")
    v.set_defaults(fn=_cmd_verify)

    th = sub.add_parser("theory", help="evaluate an analytic result, print JSON",
                        description=THEORY_DOC, formatter_class=_RAW)
    tsub = th.add_subparsers(dest="quantity", required=True)
    hs = tsub.add_parser("hs", help="existence limit h_s(delta) of the flowing state (Eq. 8); "
                         "with --material: h_stop in mm", epilog="example: avalanches theory "
                         "hs --delta 1.2 --digits 30; avalanches theory hs --material "
                         "material.json --theta 24")
    hs.add_argument("--delta", type=_real_text, default=None)
    hs.add_argument("--digits", type=int, default=None,
                    help="evaluate with mpmath to this many significant digits")
    hc = tsub.add_parser("hc", help="neutral curve h_c(delta) (Eq. 7); with --material: "
                         "h_start in mm", epilog="example: avalanches theory hc --delta 1.2")
    hc.add_argument("--delta", type=_real_text, default=None)
    for q in (hs, hc):
        q.add_argument("--material", default=None, metavar="FILE",
                       help="a material file of `avalanches calibrate`")
        q.add_argument("--theta", type=float, default=None, help="inclination (deg)")
    hs.set_defaults(theory_fn=_theory_hs)
    hc.set_defaults(theory_fn=_theory_hc)
    fr = tsub.add_parser("front", help="front speed V(delta)",
                         epilog="example: avalanches theory front --delta 0.3")
    fr.add_argument("--delta", type=_real_text, required=True)
    fr.set_defaults(theory_fn=_theory_front)
    th.set_defaults(fn=_cmd_theory)

    from avalanches.calibrate import add_parser as _add_calibrate
    from avalanches.movie import add_parser as _add_movie
    from avalanches.reproduce import add_parser as _add_reproduce
    from avalanches.simulate import add_parser as _add_simulate
    from avalanches.sweep import add_parser as _add_sweep

    _add_simulate(sub)
    _add_sweep(sub)
    _add_movie(sub)
    _add_reproduce(sub)
    _add_calibrate(sub)
    fig = sub.add_parser("figures", help="regenerate the figures into REPORT/figures/",
                         description=FIGURES_DOC, formatter_class=_RAW)
    fig.add_argument("names", nargs="*", metavar="NAME", help="figures to make (default all)")
    fig.add_argument("--report", default="report", help="report folder (default: report)")
    fig.add_argument("--list", action="store_true", help="list the figures and exit")
    add_workers(fig, "figures")
    fig.set_defaults(fn=_cmd_figures)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``avalanches`` command.

    Args:
        argv: the arguments; None: the process's command line.

    Returns:
        The exit status of the command run: 0 on success, 2 for bad input, 3 for a failed
        simulation (argparse itself exits with 2 for arguments it rejects).
    """
    args = build_parser().parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
