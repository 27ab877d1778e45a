"""The theory figures of issue #5 (Fig. 2 and the figures beside it): the numbers behind each
figure, not its pixels, and that each make() writes PNG + PDF. Small sample counts throughout;
the A-h sweep behind Fig. 2's inset is replaced by a stand-in (it is ~40 cached runs)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import theory
from figures import registry as F


def _hc_eq7(d: float) -> float:
    """h_c of Eq. (7), written here."""
    return math.pi / (2 * math.sqrt(d - 1)) if d > 1 else math.inf


def _depth_eq8(rho0: float, d: float) -> float:
    """The integral of Eq. (8) from rho_0, computed here independently of theory.

    With u = 1 - rho, u0 = 1 - rho_0 and u = u0 sin(theta) Eq. (8) becomes
    int_0^{pi/2} dtheta / sqrt(G), smooth in theta, G = (P(rho) - P(rho_0))/(u0^2 - u^2):
    near rho = 1 (u small) G = (delta - 1) + a (u^2 + u u0 + u0^2)/(u + u0) - (u^2 + u0^2)/2,
    a = 2 (2 - delta)/3; near the saddle rho = 0 (delta -> 1/2) the same G written in rho,
    e = delta - 1/2, avoids the cancellation:
    G = [e (r + r0 - 2 (r^2 + r r0 + r0^2)/3) + (1 - r - r0)(r (1 - r) + r0 (1 - r0))/2]
        / (2 - r - r0), r = rho_0 + 2 u0 sin^2(pi/4 - theta/2).
    """
    import warnings

    from scipy.integrate import IntegrationWarning, quad

    u0, a, e = 1 - rho0, 2 * (2 - d) / 3, d - 0.5

    def g_near_one(th: float) -> float:
        u = u0 * math.sin(th)
        return (d - 1) + a * (u * u + u * u0 + u0 * u0) / (u + u0) - (u * u + u0 * u0) / 2

    def g_near_zero(th: float) -> float:
        r, r0 = rho0 + 2 * u0 * math.sin(math.pi / 4 - th / 2) ** 2, rho0
        num = (e * (r + r0 - 2 * (r * r + r * r0 + r0 * r0) / 3)
               + (1 - r - r0) * (r * (1 - r) + r0 * (1 - r0)) / 2)
        return num / (2 - r - r0)

    G = g_near_zero if rho0 < 0.5 else g_near_one
    with warnings.catch_warnings():  # the sharp peak near the saddle trips quad's round-off
        warnings.simplefilter("ignore", IntegrationWarning)  # detector; accuracy is tested
        return quad(lambda th: 1 / math.sqrt(G(th)), 0, math.pi / 2, epsabs=0, epsrel=1e-13,
                    limit=500)[0]


def _hs_eq8(d: float) -> float:
    """h_s: the minimum of Eq. (8) over rho_0 (bounded Brent). For delta < 1 a trajectory
    reaches rho = 1 only from rho_0 < rho_*, P(rho_*) = P(1), where F(u)/u^2 = (1 - delta)
    - a u + u^2/2 vanishes; there the minimum is sought in log rho_0 (rho_0 -> 0 as
    delta -> 1/2, and Brent's relative step ~1e-8 would be too coarse in rho_0)."""
    from scipy.optimize import minimize_scalar

    opts = {"xatol": 1e-13}
    if d >= 1:
        r = minimize_scalar(lambda rho0: _depth_eq8(rho0, d), bounds=(0.0, 1.0),
                            method="bounded", options=opts)
        return float(r.fun)
    a = 2 * (2 - d) / 3
    rho_star = 1 - (a - math.sqrt(a * a - 2 * (1 - d)))
    # rho_0 from 1e-10 to just below rho_* (the depth diverges there)
    r = minimize_scalar(lambda t: _depth_eq8(math.exp(t), d), method="bounded",
                        bounds=(math.log(1e-10), math.log(rho_star * (1 - 1e-3))),
                        options=opts)
    return float(r.fun)


def test_independent_eq8_reproduces_known_values():
    """The test's own Eq. (8): its delta -> 2 limit is h_c, and h_s(1.2) = 2.6415233886789...
    (the README's value, from shooting)."""
    assert _depth_eq8(1 - 1e-9, 1.5) == pytest.approx(_hc_eq7(1.5), rel=1e-8)
    assert _depth_eq8(0.3, 0.8) == pytest.approx(_depth_eq8(0.3 + 1e-16, 0.8), rel=1e-14)
    assert _hs_eq8(1.2) == pytest.approx(2.6415233886789, rel=1e-12)


def _written(paths: list[Path], stem: str) -> None:
    assert sorted(p.suffix for p in paths) == [".pdf", ".png"]
    assert all(p.stem == stem and p.parent.name == "figures" for p in paths)
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)


def test_modules_register_and_import_without_numba():
    """Importing the figure modules pulls in no simulator (only numerics.support, for the
    atomic save): each imports what it needs when its data are computed."""
    code = ("import sys\n"
            "import figures.stability_diagram, figures.front_speed, figures.hs_curves, "
            "figures.flow_profiles\n"
            "bad = [m for m in sys.modules if m == 'numba' or m.startswith('verification')\n"
            "       or (m.startswith('numerics.') and not m.startswith('numerics.support'))]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True)
    mine = {"stability-diagram": "A-h runs", "front-speed": "rho simulator",
            "hs-asymptotics": "theory", "hc-minus-hs": "theory",
            "velocity-profiles": "theory", "mean-velocity": "theory", "pouliquen": "theory"}
    from verification.registry import REGISTRY, load_all

    load_all()
    for name, needs in mine.items():
        f = F.get(name)
        assert f.needs == needs and f.claims
        assert all(c in REGISTRY for c in f.claims), (name, f.claims)


# ------------------------------------------------------------------ h_s near 1/2 and near 2


def test_hs_asymptotics_data_and_files(tmp_path):
    from figures import hs_curves as H

    d = H.asymptotics_data(eps_min=1e-6, eps_max=0.5, n=5)
    for e, hs in zip(d["eps"], d["h_s"], strict=True):  # against the test's own Eq. (8)
        assert hs == pytest.approx(_hs_eq8(0.5 + e), rel=1e-11)
    assert d["constant"] == pytest.approx(math.sqrt(2) * math.log(12), rel=1e-15)
    assert d["constant_expr"] == "sqrt(2)*log(12)"  # the derived constant, not a fit
    np.testing.assert_allclose(d["asymptote"], -math.sqrt(2) * np.log(d["eps"])
                               + math.sqrt(2) * math.log(12), rtol=1e-15)
    # the two-term asymptote: the derived next term -(2 sqrt 6/3) sqrt(eps), written here
    # (the figure evaluates it at delta = 1/2 + eps: eps = delta - 1/2 loses ~1e-11 at 1e-6)
    np.testing.assert_allclose(d["asymptote2"], d["asymptote"] - 2 * math.sqrt(6) / 3
                               * np.sqrt(d["eps"]), rtol=1e-11)
    # the asymptote is approached: remainder ~ (2 sqrt 6/3) sqrt(eps) at the smallest eps
    assert abs(d["h_s"][0] - d["asymptote"][0]) == pytest.approx(
        2 * math.sqrt(6) / 3 * math.sqrt(d["eps"][0]), rel=1e-2)
    _written(F.get("hs-asymptotics").make(tmp_path, eps_min=1e-6, eps_max=0.5, n=5),
             "hs-asymptotics")


def test_hc_minus_hs_data_and_files(tmp_path):
    from figures import hs_curves as H

    d = H.gap_data(two_minus_min=1e-3, two_minus_max=0.5, n=4)
    x = d["two_minus_delta"]
    np.testing.assert_allclose(d["h_c"], [_hc_eq7(2 - xi) for xi in x], rtol=1e-14)
    for xi, g in zip(x, d["gap"], strict=True):  # gap ~ 0.19 x^2: absolute 1e-13 of h ~ 1.6
        assert g == pytest.approx(_hc_eq7(2 - xi) - _hs_eq8(2 - xi), rel=1e-5, abs=1e-13)
    assert d["coefficient"] == pytest.approx(16 / (27 * math.pi), rel=1e-15)
    np.testing.assert_allclose(d["prediction"], 16 / (27 * math.pi) * x**2, rtol=1e-15)
    assert d["gap"][0] / x[0] ** 2 == pytest.approx(d["coefficient"], rel=2e-3)
    # delta >= 2: Eq. (8) lies above h_c for every rho_0 < 1 and tends to it as rho_0 -> 1
    for dl, g in zip(d["delta_above"], d["gap_above"], strict=True):
        assert g == pytest.approx(0.0, abs=1e-9)
        depths = [_depth_eq8(1 - u0, dl) - _hc_eq7(dl) for u0 in (1e-6, 1e-3, 0.1, 0.5, 0.9)]
        assert min(depths) >= 0 and depths[0] < 1e-5
    _written(F.get("hc-minus-hs").make(tmp_path, two_minus_max=0.5, n=4), "hc-minus-hs")


# ------------------------------------------------------------------ front speed

SMALL_RUN = {"n": 150, "length": 80.0, "t_end": 30.0}
SMALL_OUT = {"n": 520, "t_end": 20.0}


def test_front_speed_points_come_from_the_simulator(tmp_path):
    from figures import front_speed as FS
    from numerics.rho import scenes as rhoeq
    from theory.front import selected_front_speed

    d = FS.data(deltas_in=(0.3,), deltas_out=(1.3,), run=SMALL_RUN, run_out=SMALL_OUT)
    th = d["theory"]
    np.testing.assert_array_equal(th["V_in"], theory.front_speed(th["delta_in"]))
    (row,) = d["inside"]
    assert row["delta"] == 0.3 and row["scheme"] == "compact" and row["stepper"] == "rk4"
    again = rhoeq.measure_front_speed(0.3, n=row["n"], length=row["length"],
                                      t_end=row["t_end"], scheme="compact", stepper="rk4")
    assert row["V"] == again.V  # the plotted point is the simulator's, at the stated delta
    assert row["V"] == pytest.approx(theory.front_speed(0.3), abs=1e-3)
    (out,) = d["outside"]
    assert out["delta"] == 1.3 and out["regime"] == "pushed"
    assert out["selected"] == pytest.approx(float(selected_front_speed(1.3)))
    assert out["measured"] == pytest.approx(out["selected"], abs=2e-2)
    _written(F.get("front-speed").make(tmp_path, deltas_in=(0.3,), deltas_out=(),
                                       run=SMALL_RUN), "front-speed")


# ------------------------------------------------------------------ Fig. 2


def _fake_sweep(kind: str) -> list[dict]:
    assert kind == "delta"

    def row(d, kind, psi, curv, w=5.0):
        return {"delta0": d, "h0": 3.0, "kind": kind, "psi_travel_deg": psi,
                "psi_travel_curvature_deg": curv, "trigger_width": w, "straight": None}

    return [row(1.22, "triangular", 20.0, -3.0), row(1.20, "triangular", 12.0, 1.0),
            row(1.16, "triangular", 4.0, 8.0, 15.0), row(1.10, "none", None, None),
            row(1.28, "uphill", 30.0, 1.0), row(1.26, "triangular", None, None)]


def test_stability_diagram_data(monkeypatch):
    from figures import stability_diagram as SD
    from verification.studies import specs as av
    from verification.studies import stability as ss

    c = SD.curves(n=7)
    for dl, hs in zip(c["delta_hs"], c["h_s"], strict=True):  # the test's own Eq. (8)
        # for delta >= 2 the minimum lies at the end rho_0 -> 1, which Brent reaches to ~1e-9
        assert hs == pytest.approx(_hs_eq8(dl), rel=1e-11 if dl < 2 else 1e-8)
    for dl, hc in zip(c["delta_hc"], c["h_c"], strict=True):
        assert hc == pytest.approx(_hc_eq7(dl), rel=1e-14)
    assert c["h_s"].max() >= SD.H_RANGE[1] and c["h_c"].max() >= SD.H_RANGE[1]

    pts = SD.sim_points(deltas=(1.2,))
    assert [p["h"] for p in pts] == ss.diagram_depths(1.2)
    hs12, hc12 = _hs_eq8(1.2), _hc_eq7(1.2)  # the regions from the test's own Eqs. (7)-(8)
    for p in pts:
        region = ("static only" if p["h"] < hs12 else "bistable" if p["h"] < hc12
                  else "flow only")
        assert p["predicted"] == region and p["observed"] == region
    assert {p["predicted"] for p in pts} == set(SD.REGIONS)
    mid = next(p for p in pts if p["observed"] == "bistable")
    ref = ss.classify(1.2, mid["h"])  # the plotted point is the simulator's
    assert mid["large_rho0"] == ref.large_rho0 and mid["small_rho0"] == ref.small_rho0

    monkeypatch.setattr(av, "sweep", _fake_sweep)
    ins = SD.inset_data()
    rows = ins["rows"]
    assert [r["delta0"] for r in rows] == [1.16, 1.20, 1.22]  # triangular with psi, sorted
    assert [r["straight"] for r in rows] == [False, True, True]  # 8 > 4/2; |1| < 6; |-3| < 10
    assert [r["psi_deg"] for r in rows] == [4.0, 12.0, 20.0]
    assert ins["alpha"] == 0.15 and ins["beta"] == 0.25


def test_stability_diagram_files(tmp_path, monkeypatch):
    from verification.studies import specs as av

    monkeypatch.setattr(av, "sweep", _fake_sweep)
    f = F.get("stability-diagram")
    assert f.needs == "A-h runs" and "opening-angle" in f.claims
    _written(f.make(tmp_path, deltas=(2.5,), n_curve=12), "fig2-stability-diagram")
    _written(f.make(tmp_path / "no-inset", deltas=(), n_curve=12, inset=False),
             "fig2-stability-diagram")


# ------------------------------------------------------------------ flow


def test_velocity_profiles_data_and_files(tmp_path):
    from figures import flow_profiles as FP
    from theory import flow, stationary

    d = FP.profiles_data(delta=1.2, depths=(None, 4.0), n=33)
    hs = theory.existence_limit(1.2).h_s
    r_s, r4 = d["rows"]
    assert r_s["h"] == hs and r_s["at_h_s"] and r4["h"] == 4.0
    assert hs == pytest.approx(_hs_eq8(1.2), rel=1e-12)  # the test's own Eq. (8)
    for r in (r_s, r4):
        assert r["rho0"] == stationary.stationary_rho0(r["h"], 1.2)
        assert r["profile_h"] == pytest.approx(r["h"], rel=1e-10)
        np.testing.assert_array_equal(r["rho"], stationary.profile(r["rho0"], 1.2)
                                      .rho_at(r["z"]))
        np.testing.assert_array_equal(r["v"], flow.velocity_profile(
            r["z"], r["rho"], 1.0, method="chebyshev", convention="downhill"))
        assert r["rho"][0] == pytest.approx(1.0, abs=1e-12)
        assert r["v"][0] == pytest.approx(0.0, abs=1e-12)  # no slip
        assert np.all(np.diff(r["v"]) >= 0)  # downhill speed grows toward the surface
    # vbar = J/h of the plotted profile against the flowing branch's own interpolant
    assert r4["vbar"] == pytest.approx(theory.mean_velocity(4.0, 1.2), rel=1e-7)
    _written(F.get("velocity-profiles").make(tmp_path, depths=(None, 4.0), n=33),
             "velocity-profiles")


def test_mean_velocity_data_and_files(tmp_path):
    from figures import flow_profiles as FP
    from theory import flow_scalings as fs

    d = FP.mean_velocity_data(delta=1.2, h_max=20.0, n=8, deep_from=10.0)
    fold = theory.fold_scaling(1.2)
    np.testing.assert_array_equal(d["vbar"], theory.mean_velocity(d["h"], 1.2))
    np.testing.assert_allclose(d["fold_law"], fold.vbar_s + fold.coefficient
                               * (d["h"] - fold.h_s) ** 0.5, rtol=1e-14)
    np.testing.assert_array_equal(d["deep"], fs.deep_chute_mean_velocity(d["h_deep"], 1.2))
    assert d["h_deep"].min() >= 10.0
    # the two limits are the limits of the plotted curve
    assert d["fold_law"][0] == pytest.approx(d["vbar"][0], rel=1e-3)
    assert d["deep"][-1] == pytest.approx(d["vbar"][-1], rel=1e-9)
    assert d["exponent_increment"][0] == pytest.approx(0.5, abs=0.02)
    _written(F.get("mean-velocity").make(tmp_path, h_max=20.0, n=8, deep_from=10.0),
             "mean-velocity")


def test_pouliquen_data_and_files(tmp_path, monkeypatch):
    from figures import flow_profiles as FP
    from verification.studies import pouliquen as sc

    monkeypatch.setattr(sc, "BRANCH_DELTAS", (1.2,))  # one branch: the claim's code, fewer curves
    d = FP.pouliquen_data()
    assert d["deltas"] == [1.2]
    hs = theory.existence_limit(1.2).h_s
    hh = d["x"] * hs
    base = np.asarray(theory.mean_velocity(hh, 1.2)) / np.sqrt(hh)
    np.testing.assert_allclose(d["varying"]["curves"][1.2], sc.sin_varphi(1.2) * base,
                               rtol=1e-12)
    np.testing.assert_allclose(d["constant"]["curves"][1.2], base, rtol=1e-12)
    assert d["sin_varphi"][1.2] == sc.sin_varphi(1.2)
    _written(F.get("pouliquen").make(tmp_path), "pouliquen")
