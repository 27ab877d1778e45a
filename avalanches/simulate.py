"""``avalanches simulate``: run the A-h avalanche model (Eqs. 12-13) and store snapshots.

Examples::

    avalanches simulate A                      # point A of the paper (Fig. 3)
    avalanches simulate B --nx 600 --ny 300    # point B (Fig. 4), on a coarser grid
    avalanches simulate custom --alpha 0.1 --beta 0.25 --delta0 1.15 --h0 3.5 --t-end 100 \\
        --save-at 50 100 --out run.npz --checkpoint run.ckpt.npz
    avalanches simulate A --slope-length 1     # delta's slope taken over a length 1
    avalanches simulate --material beads.json --theta 24 --h 3mm --alpha 0.05 --t-end 200

With ``--material`` (a file of ``avalanches calibrate``) the run is set up in physical units
and the summary gives lengths in mm, times in s and the front speed in m/s beside the model
units. The output is ``.npz`` (no pickle): t, A, h at the save times and a JSON record of the
parameters, grid, code version, warnings and run statistics (``numerics.avalanche.io``).
With ``--checkpoint`` the run is resumable: the same command after a kill continues from the
last checkpoint and ends with bitwise the same fields.

Parameters are checked before the run (:class:`ParameterError`, exit status 2, says what is
wrong): the model's range (numerics.avalanche.AvalancheParams), the bistable band
h_s(delta0) < h0 < h_c(delta0) of Eqs. 7-8 (an error when a triangular or uphill avalanche
is asked for, else a warning), and whether the grid resolves the amplitude front.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from numerics.avalanche.params import POINTS, AvalancheParams, bistable_band, front_length
from numerics.avalanche.schemes import DEFAULT_SCHEME, SCHEMES

__all__ = ["PRESETS", "GRID_DEFAULTS", "RESOLVE_ERROR", "RESOLVE_WARN", "FRONT_A_TOL",
           "FRAME_MAX_NX", "ParameterError", "make_params", "check_parameters", "add_parser",
           "build_parser", "material_preset", "resolve_run", "field_stats", "run",
           "front_summary", "physical_summary", "frames_path", "main"]

#: the paper's points (their values from numerics.avalanche.params.POINTS) with the save times
#: and the avalanche type of the paper's Figs. 3 and 4
PRESETS: dict[str, dict[str, Any]] = {
    "A": {**POINTS["A"], "save_at": (50.0, 200.0, 250.0), "expect": "triangular"},
    "B": {**POINTS["B"], "save_at": (40.0, 100.0, 180.0), "expect": "uphill"},
}
GRID_DEFAULTS = {"Lx": 400.0, "Ly": 200.0, "nx": 1200, "ny": 600}
RESOLVE_ERROR, RESOLVE_WARN = 0.5, 3.0  # points per front length ell: error / warning below


class ParameterError(ValueError):
    """Parameters that cannot give the requested simulation; the message says why."""


# --------------------------------------------------------------------------- checks


def make_params(p: dict) -> AvalancheParams:
    """``AvalancheParams`` from the checked values (its own defaults for the trigger).

    Its range rules (:mod:`numerics.avalanche.params`) are the command's; the bistable band
    is checked by :func:`check_parameters` instead.

    Args:
        p: the parameters: alpha, beta, delta0, h0, Lx, Ly, nx, ny, slope_length.

    Returns:
        The :class:`numerics.avalanche.params.AvalancheParams`.

    Raises:
        ParameterError: for values outside the model's range.
    """
    try:
        return AvalancheParams(**p, check_band=False)  # the band is checked here, by --expect
    except ValueError as exc:
        raise ParameterError(str(exc)) from exc


def _check_bistable(p: dict, expect: str) -> list[str]:
    d, h0 = p["delta0"], p["h0"]
    h_s, h_c = bistable_band(d)
    msg = None
    if h0 <= h_s:
        msg = (f"h0 = {h0} <= h_s({d}) = {h_s:.4g}: no flowing state exists (Eq. 8), "
               "a triggered avalanche dies out")
    elif h0 >= h_c:
        msg = (f"h0 = {h0} >= h_c({d}) = {h_c:.4g}: the static layer is linearly unstable "
               "(Eq. 7), the whole layer flows instead of a localized avalanche")
    if msg is None:
        return []
    if expect in ("triangular", "uphill"):
        raise ParameterError(f"{msg}; a {expect} avalanche needs h_s < h0 < h_c")
    return [msg]


def _check_resolution(p: dict) -> list[str]:
    dx = max(p["Lx"] / p["nx"], p["Ly"] / p["ny"])
    ell = front_length(p["delta0"], p["h0"])
    pts = ell / dx
    if pts < RESOLVE_ERROR:
        raise ParameterError(f"grid spacing {dx:.3g} cannot resolve the front (length "
                             f"ell = {ell:.3g}, {pts:.2f} points); use nx >= "
                             f"{math.ceil(p['Lx'] * RESOLVE_WARN / ell)}")
    if pts < RESOLVE_WARN:
        return [f"grid spacing {dx:.3g} resolves the front length ell = {ell:.3g} with only "
                f"{pts:.2f} points (< {RESOLVE_WARN}); expect discretization error"]
    return []


def check_parameters(p: dict, expect: str = "any") -> list[str]:
    """Check a run's parameters: raise for impossible ones, warn for doubtful ones.

    The model's range (:func:`make_params`); the bistable band h_s(delta0) < h0 <
    h_c(delta0) (Eq. 8 existence limit, Eq. 7 neutral curve); the resolution of the
    amplitude front, whose length ell is :func:`numerics.avalanche.params.front_length`:
    fewer than ``RESOLVE_ERROR`` cells per ell is an error, fewer than
    ``RESOLVE_WARN`` a warning.

    Args:
        p: the parameters (as :func:`make_params` takes them).
        expect: the avalanche type asked for: "triangular" or "uphill" make a layer outside
            the band an error, "any" a warning.

    Returns:
        The warnings, as text.

    Raises:
        ParameterError: for impossible parameters.
    """
    make_params(p)  # the model's range: AvalancheParams' rules
    return _check_bistable(p, expect) + _check_resolution(p)


# --------------------------------------------------------------------------- parsing


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``simulate`` on the ``avalanches`` command's subparsers.

    Args:
        subparsers: the subparsers of the ``avalanches`` parser.

    Returns:
        The ``simulate`` parser.
    """
    sp = subparsers.add_parser("simulate", help="run the A-h avalanche model, write snapshots",
                               description=__doc__,
                               formatter_class=argparse.RawDescriptionHelpFormatter)
    values = "; ".join(f"{name}: " + ", ".join(f"{k}={v:g}" for k, v in POINTS[name].items())
                       for name in PRESETS)
    sp.add_argument("point", choices=[*PRESETS, "custom"], nargs="?", default=None,
                    help=f"parameter point of the paper ({values}) or custom (none with "
                         "--material)")
    sp.add_argument("--material", default=None, metavar="FILE",
                    help="a material file (avalanches calibrate): set up in physical units")
    sp.add_argument("--theta", type=float, default=None, help="with --material: inclination "
                    "(deg)")
    sp.add_argument("--h", default=None, help="with --material: layer depth with its unit, "
                    "e.g. 3mm or 6d (grain diameters)")
    sp.add_argument("--tau", type=float, default=None, metavar="SECONDS",
                    help="with --material: the time unit (no steady law measures it; or give "
                         "--alpha, tau then follows)")
    for k in ("alpha", "beta", "delta0", "h0"):
        sp.add_argument(f"--{k}", type=float, default=None, help="overrides the point's value")
    sp.add_argument("--nx", type=int, default=GRID_DEFAULTS["nx"])
    sp.add_argument("--ny", type=int, default=GRID_DEFAULTS["ny"])
    sp.add_argument("--Lx", type=float, default=GRID_DEFAULTS["Lx"])
    sp.add_argument("--Ly", type=float, default=GRID_DEFAULTS["Ly"])
    sp.add_argument("--t-end", type=float, default=None, help="default: last save time")
    sp.add_argument("--save-at", type=float, nargs="+", default=None, metavar="T")
    sp.add_argument("--out", default=None, help="snapshot file (default avalanche_<point>.npz)")
    sp.add_argument("--checkpoint", default=None, metavar="PATH",
                    help="checkpoint file; rerun the same command to resume")
    sp.add_argument("--checkpoint-every", type=float, default=60.0, metavar="SECONDS")
    sp.add_argument("--checkpoint-every-steps", type=int, default=None, metavar="N")
    sp.add_argument("--keep-checkpoint", action="store_true",
                    help="keep the checkpoint file after a successful run")
    sp.add_argument("--expect", choices=["triangular", "uphill", "any"], default=None,
                    help="avalanche type asked for (A: triangular, B: uphill, custom: any)")
    sp.add_argument("--slope-length", type=float, default=0.0, metavar="ELL",
                    help="take delta's slope h_x over the length ELL (default 0: the paper's "
                         "local slope; a fixed ELL gives the front a limit under refinement)")
    sp.add_argument("--scheme", choices=SCHEMES, default=DEFAULT_SCHEME,
                    help="time stepper (docs/howto/ah-simulator.md: the schemes and their orders)")
    sp.add_argument("--frames-every", type=float, default=None, metavar="DT",
                    help="also store movie frames every DT (OUT.frames.npz; avalanches movie)")
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    sp.set_defaults(fn=main)
    return sp


def build_parser() -> argparse.ArgumentParser:
    """A stand-alone ``avalanches``-like parser holding only ``simulate`` (for tests).

    Returns:
        The parser.
    """
    p = argparse.ArgumentParser(prog="avalanches")
    add_parser(p.add_subparsers(dest="command", required=True))
    return p


def material_preset(args: argparse.Namespace) -> dict:
    """The model parameters of ``--material`` at ``--theta``, ``--h`` (and ``--alpha``).

    delta0 = delta(theta), h0 = h / ell, beta = 1/(phi1 - phi0), alpha from Eq. 13 with the
    material's eta and time unit tau (``--tau``), or ``--alpha`` with tau then implied.

    Args:
        args: the parsed arguments.

    Returns:
        The run parameters of :meth:`theory.calibration.Material.run_parameters`, with the
        material's name and ``theta_deg``.

    Raises:
        ParameterError: without ``--theta`` or ``--h``, or for a bad material file.
    """
    from theory.calibration import Material, parse_length

    if args.theta is None or args.h is None:
        raise ParameterError("--material needs --theta DEG and --h DEPTH (e.g. 3mm)")
    try:
        m = Material.load(args.material)
        if args.tau is not None:
            m = m.with_(tau=args.tau)
        return {**m.run_parameters(args.theta, parse_length(args.h, m.d), args.alpha),
                "material": m.name, "theta_deg": args.theta}
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


def resolve_run(args: argparse.Namespace) -> tuple[dict, list[float], float, str]:
    """The run the command line asks for, from its options and the presets.

    Args:
        args: the parsed arguments (``args.point`` becomes "material" under ``--material``).

    Returns:
        ``(parameters, save times, t_end, expected type)``.

    Raises:
        ParameterError: for a missing or inconsistent option.
    """
    if args.material:
        if args.point not in (None, "material"):
            raise ParameterError("--material sets up its own run: give no point (A, B, custom)")
        preset = material_preset(args)
        args.point = "material"
    elif args.point is None:
        raise ParameterError("give a point (A, B or custom) or --material FILE")
    else:
        preset = PRESETS.get(args.point, {})
    p: dict[str, Any] = {}
    for k in ("alpha", "beta", "delta0", "h0"):
        v = getattr(args, k)
        if v is None and k not in preset:
            raise ParameterError(f"custom run: --{k} is required")
        p[k] = float(v if v is not None else preset[k])
    p.update(Lx=float(args.Lx), Ly=float(args.Ly), nx=int(args.nx), ny=int(args.ny),
             slope_length=float(args.slope_length))
    save = list(args.save_at) if args.save_at else list(preset.get("save_at", ()))
    t_end = args.t_end if args.t_end is not None else (max(save) if save else None)
    if t_end is None:
        raise ParameterError("custom run: give --t-end and/or --save-at")
    if not args.save_at and args.t_end is not None:  # a shortened preset run
        save = [t for t in save if t < t_end]
    if args.point == "material" and not args.save_at:  # two frames: a front speed
        save = [t_end / 2]
    if not save or (not args.save_at and save[-1] < t_end):
        save = [*save, t_end]
    save = sorted(save)
    if save[0] < 0 or save[-1] > t_end or t_end <= 0:
        raise ParameterError(f"save times {save} must lie in [0, t_end = {t_end}], t_end > 0")
    expect = args.expect or preset.get("expect", "any")
    return p, save, float(t_end), expect


# --------------------------------------------------------------------------- running


def field_stats(sim: Any, state0: Any, state: Any, outflow: float = 0.0) -> dict:
    """The mass of h and the field ranges of a finished run.

    The mass is conserved by Eq. 13 up to what left through the boundary, so
    ``mass_h_balance_rel`` = (M(t) + outflow - M(0)) / M(0) is round-off for a sound scheme.

    Args:
        sim: the simulator (its ``mass``).
        state0: the initial state.
        state: the final state.
        outflow: the mass that left through the outflow boundary.

    Returns:
        A dict: the initial and final mass, their relative change, the balance, h_min,
        h_max and A_max.
    """
    m0, m1 = sim.mass(state0), sim.mass(state)
    return {"mass_h_initial": m0, "mass_h_final": m1, "mass_h_rel_change": (m1 - m0) / m0,
            "mass_h_balance_rel": (m1 + outflow - m0) / m0,
            "h_min": float(np.min(state.h)), "h_max": float(np.max(state.h)),
            "A_max": float(np.max(state.A))}


def run(args: argparse.Namespace) -> dict:
    """Check, simulate and write the run the arguments ask for.

    The run is ``Simulator.run``, with a CheckpointTracker under ``--checkpoint`` and a
    frames tracker under ``--frames-every``.

    Args:
        args: the parsed arguments of the ``simulate`` subcommand.

    Returns:
        The summary :func:`main` prints: the output file, the save times, the run statistics,
        the front (:func:`front_summary`) and, as asked, the physical units and the frames.

    Raises:
        ParameterError: for bad parameters.
    """
    from numerics.avalanche import io as aio
    from verification.version import code_version

    p, save, t_end, expect = resolve_run(args)
    warns = check_parameters(p, expect)
    for w in warns:
        print(f"avalanches simulate: warning: {w}", file=sys.stderr)
    from numerics.avalanche.simulator import Simulator, initial_state  # compiles the kernels

    params = make_params(p)
    sim, state0 = Simulator(params, args.scheme), initial_state(params)
    meta = aio.run_metadata(params, code_version(), point=args.point, expect=expect,
                            t_end=t_end, save_at=save, warnings=warns, scheme=args.scheme)
    trackers = []
    frames = _frames_tracker(params, t_end, args.frames_every)
    if frames is not None:
        trackers.append(frames)
    if args.checkpoint:
        every_steps = args.checkpoint_every_steps
        trackers.append(aio.CheckpointTracker(  # a final (complete) one only if it is kept
            args.checkpoint, every_steps=every_steps,
            every_seconds=None if every_steps else args.checkpoint_every, meta=meta,
            at_end=args.keep_checkpoint))
    res = sim.run(state0, t_end, save, trackers=trackers,
                  progress=False if args.no_progress else None)
    stats = {**res.stats(), **field_stats(sim, state0, res.final, res.outflow)}
    if args.checkpoint:
        stats["checkpoints_written"] = trackers[-1].written
    out = Path(args.out or f"avalanche_{args.point}.npz")
    aio.save_snapshots(out, aio.Snapshots(res.t, res.A, res.h, {**meta, "stats": stats}))
    summary = {"out": str(out), "t": res.t.tolist(), **stats,
               "front": front_summary(params, res.t, res.A)}
    if args.material:
        summary["physical"] = physical_summary(material_preset(args), summary)
    if frames is not None:
        fpath = frames_path(out)
        k = frames.coarsen
        grid = {"Lx": params.Lx, "Ly": params.Ly, "nx": params.nx // k, "ny": params.ny // k}
        aio.save_snapshots(fpath, aio.Snapshots(frames.t, frames.A, frames.h, {
            **meta, "grid": {**grid, "dx": params.dx * k, "dy": params.dy * k},
            "frames": {"every": args.frames_every, "coarsen": k, "dtype": "float32",
                       "of": str(out)}}))
        summary["frames"] = {"out": str(fpath), "n": len(frames.t), "coarsen": k}
    if args.checkpoint and not args.keep_checkpoint:
        Path(args.checkpoint).unlink(missing_ok=True)
    return summary


def front_summary(params: Any, t: np.ndarray, A: np.ndarray) -> dict:
    """The downhill edge of A > :data:`FRONT_A_TOL` at each save time and its speed.

    Args:
        params: the run's parameters (its domain and grid).
        t: the save times.
        A: the amplitude at each save time.

    Returns:
        A dict: ``lower_edge`` per time (None where no cell is active), ``speed`` between
        the last two times with an edge (None without two) and ``a_tol``.
    """
    from numerics.avalanche.diagnostics import FieldGrid, avalanche_extent

    grid = FieldGrid.cell_centred(params.Lx, params.Ly, params.nx, params.ny)
    lower = [avalanche_extent(a, grid, FRONT_A_TOL).lower for a in A]
    ok = [(ti, x) for ti, x in zip(t, lower, strict=True) if math.isfinite(x)]
    speed = ((ok[-1][1] - ok[-2][1]) / (ok[-1][0] - ok[-2][0])
             if len(ok) >= 2 and ok[-1][0] > ok[-2][0] else None)
    return {"lower_edge": [None if not math.isfinite(x) else float(x) for x in lower],
            "speed": speed, "a_tol": FRONT_A_TOL}


def physical_summary(mp: dict, summary: dict) -> dict:
    """The run in physical units: lengths in mm, times in s, the front speed in m/s.

    Args:
        mp: :func:`material_preset`'s parameters (length and time units).
        summary: the run's summary in model units.

    Returns:
        A dict of the material, theta, the units, h0, the times, the front's edges and
        speed, h_min and h_max in physical units.
    """
    ell, tau = mp["length_unit_m"], mp["tau_s"]
    v = summary["front"]["speed"]
    return {"material": mp["material"], "theta_deg": mp["theta_deg"],
            "length_unit_mm": ell * 1e3, "time_unit_s": tau, "h0_mm": mp["h0"] * ell * 1e3,
            "t_s": [t * tau for t in summary["t"]],
            "lower_edge_mm": [None if x is None else x * ell * 1e3
                              for x in summary["front"]["lower_edge"]],
            "front_speed_m_s": None if v is None else v * ell / tau,
            "h_min_mm": summary["h_min"] * ell * 1e3, "h_max_mm": summary["h_max"] * ell * 1e3}


#: the level of A that marks the front, the project's active-set level
#: (verification.studies.runs.A_TOL)
FRONT_A_TOL = 0.02
#: movie frames keep at most this many cells across (block means of k x k cells)
FRAME_MAX_NX = 400


def frames_path(out: Path) -> Path:
    """The frames file that goes with the snapshot file ``out``.

    Args:
        out: the snapshot file, e.g. ``A.npz``.

    Returns:
        Its frames file, e.g. ``A.frames.npz``.
    """
    return out.with_name(out.stem + ".frames.npz")


def _frames_tracker(params: Any, t_end: float, every: float | None):
    """A SnapshotTracker of float32 frames at 0, every, 2 every, ... <= t_end, coarsened by the
    smallest common divisor k of nx and ny with nx / k <= FRAME_MAX_NX (None: no frames)."""
    if every is None:
        return None
    if not (every > 0 and math.isfinite(every)):
        raise ParameterError(f"--frames-every {every}: must be a positive time")
    n = int(math.floor(t_end / every + 1e-9))
    if n > 2000:
        raise ParameterError(f"--frames-every {every}: {n} frames to t = {t_end:g}; at most "
                             "2000 (a larger interval)")
    from numerics.avalanche.trackers import SnapshotTracker

    g = math.gcd(params.nx, params.ny)
    k = next((d for d in range(1, g + 1) if g % d == 0 and params.nx // d <= FRAME_MAX_NX), g)
    times = [round(i * every, 12) for i in range(n + 1)]
    return SnapshotTracker(times, name="frames", coarsen=k, dtype=np.float32)


def main(args: argparse.Namespace | list[str] | None = None) -> int:
    """Entry point of ``avalanches simulate``: run and print the summary as JSON.

    Args:
        args: the parsed arguments, or the command line after ``simulate`` as a list
            (None: the process's).

    Returns:
        The exit status: 0 on success, 2 for bad parameters, 3 when the run failed.
    """
    if not isinstance(args, argparse.Namespace):
        args = build_parser().parse_args(["simulate", *(args or sys.argv[1:])])
    try:
        summary = run(args)
    except ParameterError as exc:
        print(f"avalanches simulate: {exc}", file=sys.stderr)
        return 2
    except (ArithmeticError, RuntimeError) as exc:
        hint = f" (resume from {args.checkpoint})" if args.checkpoint else ""
        print(f"avalanches simulate: run failed: {exc}{hint}", file=sys.stderr)
        return 3
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
