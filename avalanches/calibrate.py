"""``avalanches calibrate``: fit the model's mapping to a measured h_stop law, print it with its
uncertainties and write it as a material file (JSON) for ``theory --material`` and
``simulate --material``. Examples::

    avalanches calibrate --law fp2003-glass                      # a published law
    avalanches calibrate --theta1 20.9 --theta2 32.76 --L 1.65 --d 0.5mm --out beads.json
    avalanches calibrate --law fp2003-glass --eta-at 25 3       # eta from Fr = beta h/h_stop

The fit (theory.calibration.fit_hstop) gives phi0, phi1 and the length unit ell (in grain
diameters), least squares of log h_stop over h_stop / d = 1 .. 20; a law the model cannot
follow within the laws' scatter is fitted all the same, with a warning. ``--eta-at THETA H``
adds Eq. 9's eta, fitted to the law's flow rule at (THETA deg, h = H h_stop).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from numerics.support import atomic_write_text

__all__ = ["user_law", "summary", "main", "add_parser"]


def user_law(args: argparse.Namespace):
    """The h_stop law given on the command line (Forterre & Pouliquen's form).

    Args:
        args: the parsed arguments (``--theta1``, ``--theta2``, ``--L``, ``--d``, ``--form``,
            ``--flow-beta``).

    Returns:
        A :class:`theory.experiments.Law` with the id "user".
    """
    from theory import calibration as C
    from theory import experiments as E

    d = C.parse_length(args.d)
    return E.Law("user", "command line", "user material", d, args.form,
                 math.tan(math.radians(args.theta1)), math.tan(math.radians(args.theta2)),
                 args.L * d, args.flow_beta, "given by the user")


def summary(cal, law) -> dict:
    """The printed summary of a calibration: the fitted mapping with its standard errors.

    Args:
        cal: the calibration (:func:`theory.calibration.fit_hstop`'s result).
        law: the law it was fitted to.

    Returns:
        A JSON-ready dict: the law, phi0, phi1, ell, the angles of delta = 1/2 and 1, beta,
        eta, each with its standard error, and the residuals.
    """
    m, se = cal.material, cal.stderr
    return {"law": law.id, "form": law.form, "d_m": law.d,
            "phi0": m.phi0, "phi0_se": se["phi0"], "phi1": m.phi1, "phi1_se": se["phi1"],
            "ell_d": m.ell, "ell_d_se": se["ell"], "length_unit_mm": m.length_unit * 1e3,
            "theta_delta_half_deg": m.theta_half, "theta_delta_half_se": se["theta_half"],
            "theta_delta_one_deg": m.theta_one, "theta_delta_one_se": se["theta_one"],
            "beta": m.beta, "beta_se": se["beta"], "eta_m2_s": m.eta,
            "residual_rms": cal.rms, "residual_max": cal.max_abs,
            "residuals": {f"{math.exp(y):.3g}": r
                          for y, r in zip(cal.log_law, cal.residuals, strict=True)}}


def main(args: argparse.Namespace) -> int:
    """Run ``avalanches calibrate``: fit, warn, write the material file, print the summary.

    Args:
        args: the parsed arguments of :func:`add_parser`'s subcommand.

    Returns:
        The exit status: 0 on success, 2 for a bad law or arguments.
    """
    from theory import calibration as C
    from theory import experiments as E

    try:
        if args.law:
            law = E.law(args.law)
        elif None in (args.theta1, args.theta2, args.L, args.d):
            raise ValueError("give --law ID or all of --theta1 --theta2 --L --d "
                             f"(published laws: {', '.join(sorted(E.laws()))})")
        else:
            law = user_law(args)
        cal = C.fit_hstop(law)
        mat = cal.material
        if args.eta_at:
            mat = C.fit_eta(mat, law, args.eta_at[0], args.eta_at[1])
    except ValueError as exc:
        print(f"avalanches calibrate: {exc}", file=sys.stderr)
        return 2
    if cal.max_abs > C.LAW_SCATTER:
        print(f"avalanches calibrate: warning: the model does not follow {law.id} within its "
              f"scatter {C.LAW_SCATTER:g}: largest |log residual| {cal.max_abs:.3f} (a factor "
              f"{math.exp(cal.max_abs):.2f} in h_stop); see the report's hstop-shape",
              file=sys.stderr)
    out = Path(args.out)
    atomic_write_text(out, json.dumps(mat.to_json(), indent=2))
    print(json.dumps({**summary(cal, law), "eta_m2_s": mat.eta, "out": str(out)}, indent=2))
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``calibrate`` on the ``avalanches`` command's subparsers.

    Args:
        sub: the subparsers of the ``avalanches`` parser.
    """
    p = sub.add_parser("calibrate", help="fit the model to a measured h_stop law (material "
                       "file)", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--law", help="a published law: fp2003-glass, pf2002-glass, "
                   "p1999-glass-exp-0.5mm, p1999-glass-exp-1.15mm")
    p.add_argument("--theta1", type=float, help="your law: h_stop diverges here (deg)")
    p.add_argument("--theta2", type=float, help="your law: h_stop reaches zero here (deg)")
    p.add_argument("--L", type=float, help="your law's length L in grain diameters")
    p.add_argument("--d", help="grain diameter with its unit, e.g. 0.5mm")
    p.add_argument("--form", choices=("rational", "exponential"), default="rational",
                   help="your law's form (rational: tan = tan1 + (tan2 - tan1)/(1 + h/L))")
    p.add_argument("--flow-beta", type=float, default=0.136,
                   help="your flow rule's beta in Fr = beta h / h_stop (default 0.136)")
    p.add_argument("--eta-at", type=float, nargs=2, metavar=("THETA", "H_OVER_HSTOP"),
                   help="fit eta so that the model's Fr matches the flow rule there")
    p.add_argument("--out", default="material.json", help="material file (default "
                   "material.json)")
    p.set_defaults(fn=main)
