"""The derivation notebooks compute the numbers they print, and `make notebooks` renders them.

Every notebook is run once (three as scripts in this process, `front_and_phases.py` through the
rendering path of `make notebooks`, nbclient and a kernel) and the numbers it computes are
compared with values obtained here independently of `theory` and `numerics`:
- closed forms typed in from the paper (h_c, Eq. 7; the front speed; Eq. 12's coefficients);
- a quadrature of Eq. (8) written in this file (`_h_of_rho0`, with the factor rho - rho_0 of
  G(rho) - G(rho_0) divided out by hand, so the integrand is smooth) and its minimum over rho_0;
- hand derivations: the fold of a quadratic-cubic reaction, the Mohr circle of the chute
  stresses, the tangent of the surface angle, finite differences of the quadrature.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import math
import re
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy import integrate, optimize

from theory.symbols import delta as DELTA  # the symbol only: expressions are typed here
from theory.symbols import h as H

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"

# agreement of two quadratures of Eq. (8) (both ~1e-14 relative, minimum located to 1e-10 in
# rho_0, so h to ~1e-20): 1e-10 leaves four orders for the minimiser and round-off
QUAD_RTOL = 1e-10
# h_s = h_c for delta >= 2 (the infimum at rho_0 -> 1): a minimiser that stops at
# a = 1 - rho_0 leaves h_c + h_2 a^2 (h_1 = 0 at delta = 2), so a <= 1e-4 is within 1e-8
SUPERCRITICAL_RTOL = 1e-8
# a printed "%.6f" number: half a unit of its last digit, plus round-off
PRINTED_6F = 5.1e-7
# Richardson-extrapolated finite differences of the quadrature (step 1e-3, error O(step^2))
FD_RTOL = 1e-5

SQRT2 = math.sqrt(2.0)


# ----------------------------------------------------------------- independent quantities

def _hc(d: float) -> float:
    """Neutral curve, Eq. (7): h_c = pi / (2 sqrt(delta - 1)), infinite for delta <= 1."""
    return math.pi / (2 * math.sqrt(d - 1)) if d > 1 else math.inf


def _Q(r: float, r0: float, d: float) -> float:
    """(G(r) - G(r0)) / (r - r0) for G = r^4/2 - 2 (1 + delta) r^3/3 + delta r^2 = -2 V."""
    return ((r**3 + r**2 * r0 + r * r0**2 + r0**3) / 2
            - 2 * (1 + d) * (r**2 + r * r0 + r0**2) / 3 + d * (r + r0))


def _h_of_rho0(r0: float, d: float) -> float:
    """Eq. (8), h = int_{rho_0}^1 d rho / sqrt(G(rho) - G(rho_0)), with rho = rho_0 + a t^2,
    a = 1 - rho_0: h = int_0^1 2 sqrt(a) / sqrt(Q(rho_0 + a t^2, rho_0)) dt (smooth)."""
    a = 1 - r0
    val, _ = integrate.quad(lambda t: 2 * math.sqrt(a) / math.sqrt(_Q(r0 + a * t * t, r0, d)),
                            0, 1, epsabs=0, epsrel=1e-13, limit=200)
    return val


def _rho1(d: float) -> float:
    """Upper end of the admissible rho_0 for 1/2 < delta < 1: G(rho_1) = G(1), rho_1 < 1."""
    return optimize.brentq(lambda r: _Q(r, 1.0, d), 0.0, 1 - 1e-6, xtol=1e-15)


def _hs(d: float) -> tuple[float, float]:
    """(h_s, rho_0*) = min over rho_0 of `_h_of_rho0` (bounded Brent), for 1/2 < delta < 2."""
    hi = _rho1(d) if d < 1 else 1.0
    res = optimize.minimize_scalar(lambda r: _h_of_rho0(r, d), bounds=(1e-6, hi - 1e-6),
                                   method="bounded", options={"xatol": 1e-10})
    return float(res.fun), float(res.x)


def _fold(d: float) -> tuple[float, float, float]:
    """Fold of A_t = lambda A + b A^2 - c A^3 (Eq. 12, uniform): the roots of
    lambda + b A - c A^2 = 0 merge at A = b/(2c), lambda = -b^2/(4c); with
    lambda = delta - 1 - pi^2/(4 h^2) that is the depth h_sn. Returns (lambda_sn, A_sn, h_sn)."""
    b, c = 8 * (2 - d) / (3 * math.pi), 0.75
    lam = -b * b / (4 * c)
    return lam, b / (2 * c), math.pi / (2 * math.sqrt(d - 1 - lam))


def _two_term_near_half(eps: float) -> float:
    """The paper's h_s = -sqrt(2) log(delta - 1/2) + const, const = sqrt(2) log 12, with the
    next term -(2 sqrt 6 / 3) sqrt(eps)."""
    return -SQRT2 * math.log(eps) + SQRT2 * math.log(12) - 2 * math.sqrt(6) / 3 * math.sqrt(eps)


def _mohr_yield_ratio(K: float, T: float) -> float:
    """max over planes of |shear| / normal for sigma_zz = s, sigma_xx = K s, sigma_xz = T s:
    Mohr circle of centre (1 + K)/2 and radius sqrt(((K - 1)/2)^2 + T^2); the tangent from
    the origin makes tan(angle) = R / sqrt(c^2 - R^2)."""
    c, R = (1 + K) / 2, math.hypot((K - 1) / 2, T)
    return R / math.sqrt(c * c - R * R)


# ------------------------------------------------------------------ running the notebooks

def _run_script(name: str) -> tuple[dict, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        ns = runpy.run_path(str(NOTEBOOKS / name), run_name="__main__")
    return ns, out.getvalue()


@pytest.fixture(scope="module")
def neutral():
    return _run_script("neutral_curve_and_hs.py")


@pytest.fixture(scope="module")
def asym():
    return _run_script("asymptotics.py")


@pytest.fixture(scope="module")
def amplitude():
    return _run_script("amplitude_equation.py")


def _load_render():
    spec = importlib.util.spec_from_file_location("notebooks_render", NOTEBOOKS / "render.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """front_and_phases.py plus two tiny notebooks, rendered by `make notebooks`' code path."""
    render = _load_render()
    src = tmp_path_factory.mktemp("src")
    (src / "tiny.py").write_text("# %%\nimport sys\nprint(sys.executable)\n")
    (src / "broken.py").write_text("# %%\nprint('before')\n\n# %%\nraise ValueError('boom')\n")
    out = tmp_path_factory.mktemp("out")
    (out / "broken.ipynb").write_text("previous")  # a failed run must leave this untouched
    logs: list[str] = []
    results = render.render([src / "tiny.py", src / "broken.py", NOTEBOOKS / "front_and_phases.py"],
                            out, log=logs.append)
    return render, out, {p.name: e for p, e in results.items()}, logs


def _stream_text(nb) -> str:
    return "".join(o["text"] for c in nb.cells if c.cell_type == "code"
                   for o in c.outputs if o["output_type"] == "stream")


def _num(text: str, label: str) -> float:
    m = re.search(re.escape(label) + r"\s*([-+]?(?:inf|\d+\.?\d*(?:[eE][-+]?\d+)?))", text)
    assert m, f"{label!r} not in the notebook's output"
    return float(m.group(1))


TESTED = {"neutral_curve_and_hs.py", "asymptotics.py", "amplitude_equation.py",
          "front_and_phases.py"}


def test_every_notebook_is_tested_here():
    render = _load_render()
    assert {p.name for p in render.notebook_sources()} == TESTED


# ------------------------------------------------------------ neutral_curve_and_hs.py

def test_neutral_curve_values(neutral):
    ns, _ = neutral
    for d, hc in ns["h_c"].items():
        assert hc == pytest.approx(_hc(d), rel=1e-14) if d > 1 else hc == math.inf


def test_first_integral_is_minus_twice_the_potential(neutral):
    ns, _ = neutral
    r, d = sp.symbols("r d")
    G_hand = r**4 / 2 - 2 * (1 + d) * r**3 / 3 + d * r**2  # -2 int_0^r f, f = r(1-r)(r-d)
    G_nb = ns["first_integral_G"]().subs({ns["rho"]: r, DELTA: d})
    assert sp.expand(G_nb - G_hand) == 0


def test_h_of_rho0_quadrature_and_shooting_against_independent_quadrature(neutral):
    ns, _ = neutral
    for d, ((lo, hi), r, hq, hs) in ns["profiles"].items():
        assert lo == 0.0
        assert hi == pytest.approx(_rho1(d) if d < 1 else 1.0, abs=1e-12)
        ours = np.array([_h_of_rho0(float(x), d) for x in r])
        np.testing.assert_allclose(hq, ours, rtol=QUAD_RTOL)
        np.testing.assert_allclose(hs, ours, rtol=1e-9)  # DOP853 shooting: rtol ~1e-12


def test_existence_limit_table(neutral):
    ns, _ = neutral
    for d, (f, m) in ns["existence"].items():
        # float and 25-digit paths agree to the float path's accuracy
        assert float(f.h_s) == pytest.approx(float(m.h_s), rel=1e-13)
        if d < 2:
            hs, r0 = _hs(d)
            assert float(f.h_s) == pytest.approx(hs, rel=QUAD_RTOL)
            assert float(f.rho0) == pytest.approx(r0, abs=1e-6)
            assert not f.supercritical
            assert float(f.h_s) < _hc(d)
        else:  # every rho_0 gives h > h_c: the infimum h_c, approached as rho_0 -> 1
            assert all(_h_of_rho0(x, d) > _hc(d) for x in (0.1, 0.5, 0.9, 0.99, 0.999))
            assert float(f.h_s) == pytest.approx(_hc(d), rel=SUPERCRITICAL_RTOL)
            assert float(m.h_s) == pytest.approx(_hc(d), rel=SUPERCRITICAL_RTOL)
            assert f.supercritical
    assert float(ns["existence"][1.2][0].h_s) == pytest.approx(2.6415233886789, abs=1e-12)


def test_bistable_branches(neutral):
    ns, _ = neutral
    d, h = ns["d"], ns["h"]
    hs, r_star = _hs(d)
    assert hs < h < _hc(d)
    (r_f, mu_f), (r_t, mu_t) = ns["branches"]["flowing"], ns["branches"]["threshold"]
    assert r_f < r_star < r_t
    for r in (r_f, r_t):  # both are layers of depth h
        assert _h_of_rho0(r, d) == pytest.approx(h, rel=1e-9)
    assert mu_f < 0 < mu_t  # flowing state stable, threshold state unstable
    # the static layer rho = 1: u_zz + (delta - 1) u with u(-h) = 0, u_z(0) = 0
    assert ns["mu_static"] == pytest.approx(d - 1 - math.pi**2 / (4 * h * h), rel=1e-8)


# --------------------------------------------------------------------- asymptotics.py

def test_small_amplitude_coefficients(asym):
    ns, _ = asym
    dl = DELTA
    assert sp.simplify(ns["h0"] - sp.pi / (2 * sp.sqrt(dl - 1))) == 0
    assert ns["asymptotics"].supercritical_delta() == 2
    for d in (1.5, 2.5):  # h(1 - a) = h_c + h_1 a + h_2 a^2 + ..., by finite differences
        hc = _hc(d)
        D = lambda a, d=d, hc=hc: (_h_of_rho0(1 - a, d) - hc) / a  # noqa: E731
        h1 = float(ns["h1"].subs(dl, d))
        assert h1 == pytest.approx(2 * D(5e-4) - D(1e-3), rel=FD_RTOL)
        E = lambda a, d=d, hc=hc, h1=h1: (_h_of_rho0(1 - a, d) - hc - h1 * a) / a**2  # noqa: E731
        assert float(ns["h2"].subs(dl, d)) == pytest.approx(2 * E(5e-4) - E(1e-3), rel=1e-4)
        assert (h1 > 0) == (d > 2)


def test_gap_near_two(asym):
    ns, _ = asym
    C = 16 / (27 * math.pi)
    assert ns["C"] == pytest.approx(C, rel=1e-15)
    g = ns["gap_ratio"]
    for s in (0.3, 0.1):
        assert g[s] == pytest.approx((_hc(2 - s) - _hs(2 - s)[0]) / s**2, rel=1e-8)
    # ratio(s) = C + C_1 s + O(s^2): Richardson from the two smallest s
    extrapolated = (3 * g[0.01] - g[0.03]) / 2
    assert extrapolated == pytest.approx(C, abs=5e-4)
    assert g[0.3] > g[0.1] > g[0.03] > g[0.01] > C


def test_near_half_constant_and_table(asym):
    ns, _ = asym
    D = ns["D"]
    assert float(D["constant"]) == pytest.approx(SQRT2 * math.log(12), rel=1e-15)
    assert float(D["constant"]) == pytest.approx(3.5142, abs=1e-4)
    eps_sym = next(s for s in D["h_s"].free_symbols if s.name == "epsilon")
    assert float(D["h_s"].subs(eps_sym, 1e-3)) == pytest.approx(_two_term_near_half(1e-3),
                                                                 rel=1e-13)
    errors = []
    for k, (eps, exact, one, two) in sorted(ns["near_half"].items()):
        e = float(eps)
        assert e == pytest.approx(10.0**-k, rel=1e-15)
        err = float(exact) - _two_term_near_half(e)
        assert abs(err) < e  # the next term is O(eps)
        assert two == pytest.approx(_two_term_near_half(e), abs=1e-12 * abs(two))
        assert float(exact) - one == pytest.approx(-2 * math.sqrt(6) / 3 * math.sqrt(e),
                                                   abs=e)
        errors.append(abs(err))
    assert all(b < a / 50 for a, b in zip(errors, errors[1:], strict=False))
    # the exact h_s at delta = 1/2 + 1e-2 against this file's quadrature
    assert float(ns["near_half"][2][1]) == pytest.approx(_hs(0.51)[0], rel=QUAD_RTOL)
    assert float(ns["near_half"][2][1]) == pytest.approx(9.8550832588672, abs=1e-12)


# -------------------------------------------------------------- amplitude_equation.py

def test_amplitude_equation_coefficients(amplitude):
    ns, _ = amplitude
    co, dl = ns["co"], DELTA
    printed = {"lambda_": dl - 1 - sp.pi**2 / (4 * H**2),  # Eq. (12) as printed
               "quadratic": 8 * (2 - dl) / (3 * sp.pi), "cubic": sp.Rational(3, 4)}
    for name, expr in printed.items():
        assert sp.simplify(getattr(co, name) - expr) == 0, name
    hv = 1.7
    for n, val in ns["gp"].mode_integrals.items():
        num, _ = integrate.quad(lambda z, n=n: math.cos(math.pi * z / (2 * hv))**n, -hv, 0)
        assert float(val.subs(H, hv)) == pytest.approx(num, rel=1e-12)


def test_amplitude_fold(amplitude):
    ns, _ = amplitude
    fd, dl = ns["fd"], DELTA
    for d in (0.8, 1.2, 1.9):
        lam, A, hsn = _fold(d)
        assert float(fd.lambda_sn.subs(dl, d)) == pytest.approx(lam, rel=1e-14)
        assert float(fd.A_sn.subs(dl, d)) == pytest.approx(A, rel=1e-14)
        assert float(fd.h_sn.subs(dl, d)) == pytest.approx(hsn, rel=1e-14)
    # delta_*: no fold where delta - 1 - lambda_sn <= 0, i.e. 1 - u + 64 u^2/(27 pi^2) <= 0,
    # u = 2 - delta; the fold exists above the larger root in delta
    q = 64 / (27 * math.pi**2)
    delta_star = 2 - (1 - math.sqrt(1 - 4 * q)) / (2 * q)
    assert float(fd.delta_star) == pytest.approx(delta_star, rel=1e-14)
    d = 2 - 1e-3
    assert float(fd.gap_coefficient) == pytest.approx((_hc(d) - _fold(d)[2]) / 1e-6, rel=2e-3)
    assert float(fd.gap_coefficient) == pytest.approx(16 / (27 * math.pi), rel=1e-15)
    assert ns["h_sn_half"] == pytest.approx(_fold(0.5)[2], rel=1e-14)
    for dd, f in ns["fold_supercritical"].items():
        assert f.supercritical and f.h == pytest.approx(_hc(dd), rel=1e-14)


def test_fold_against_exact_existence_limit(amplitude):
    ns, _ = amplitude
    cmp_ = ns["cmp_"]
    ours_hs = {float(d): _hs(float(d))[0] for d in cmp_.delta}
    for d, hsn, hs, rel in zip(cmp_.delta, cmp_.h_sn, cmp_.h_s, cmp_.rel_error, strict=True):
        assert hsn == pytest.approx(_fold(float(d))[2], rel=1e-13)
        assert hs == pytest.approx(ours_hs[float(d)], rel=QUAD_RTOL)
        assert rel == pytest.approx((hsn - hs) / hs, rel=1e-12)
    small = [abs(_fold(d)[2] - h) / h < 0.01 for d, h in ours_hs.items()]
    first = min(d for i, d in enumerate(ours_hs) if all(small[i:]))
    assert ns["delta_1pct"] == first


def test_flux_coefficient_against_the_double_integral(amplitude):
    ns, _ = amplitude
    A, hv = 0.5, 3.0
    # Eq. (10) as printed, by nested quadrature, with g sin(varphi)/eta = 1 and
    # rho - 1 = -A cos(pi z / 2h): J = int_-h^0 dz int_-h^z (-z') (rho(z') - 1) dz'
    J, _ = integrate.dblquad(lambda zp, z: zp * A * math.cos(math.pi * zp / (2 * hv)),
                             -hv, 0, lambda z: -hv, lambda z: z, epsabs=1e-13, epsrel=1e-13)
    assert ns["J_quadrature"] == pytest.approx(J, rel=1e-10)
    assert ns["J_closed"] == pytest.approx(J, rel=1e-10)
    alpha = float(ns["fl"].alpha.subs({ns["g"]: 1, ns["eta"]: 1, ns["varphi"]: sp.pi / 2}))
    assert alpha == pytest.approx(-J / (A * hv**3), rel=1e-10)
    assert ns["cont"].residual == 0


def test_slope_coupling_ratios(amplitude):
    ns, _ = amplitude
    # beta(K) (phi_1 - phi_0) = K - tan^2(varphi); the geometric reading: 1/cos^2 = 1 + tan^2
    for deg, (bed, geometric) in ns["beta_ratio"].items():
        t2 = math.tan(math.radians(deg)) ** 2
        assert bed == pytest.approx(1 - t2, rel=1e-12)
        assert geometric == pytest.approx(1 + t2, rel=1e-12)
    vp = sp.Symbol("varphi")
    K_paper = ns["sc"].K_paper.subs(ns["varphi"], vp)
    assert sp.simplify(K_paper - 1 / sp.cos(vp) ** 2) == 0


# ---------------------------------------- front_and_phases.py, through `make notebooks`

def test_render_uses_this_python_and_writes_atomically(rendered):
    render, out, errors, logs = rendered
    import nbformat

    assert errors["tiny.py"] is None
    nb = nbformat.read(out / "tiny.ipynb", as_version=4)
    assert _stream_text(nb).strip() == sys.executable
    assert nb.metadata["kernelspec"]["name"] == "python3"
    assert "jupytext" not in nb.metadata
    # the failing notebook is reported and leaves the previous file as it was
    assert "boom" in str(errors["broken.py"])
    assert (out / "broken.ipynb").read_text() == "previous"
    assert any("FAILED broken.py" in line for line in logs)
    assert sorted(p.name for p in out.iterdir()) == ["broken.ipynb", "front_and_phases.ipynb",
                                                     "tiny.ipynb"]  # no temporary file left


def test_front_and_phases_rendered_outputs(rendered):
    import nbformat

    _, out, errors, _ = rendered
    assert errors["front_and_phases.py"] is None
    nb = nbformat.read(out / "front_and_phases.ipynb", as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.execution_count for c in code)
    assert not [o for c in code for o in c.outputs if o["output_type"] == "error"]
    assert any(c.cell_type == "markdown" for c in nb.cells)
    text = _stream_text(nb)

    assert "all limits hold: True" in text
    assert "fixed points    = (0, 1, delta)" in text
    for d in (-0.3, 0.3, 0.7, 1.4):  # rho = 0 stable iff delta > 0, rho = 1 iff delta < 1
        m = re.search(rf"delta = +{d}: fluid stable (\w+) +solid stable (\w+) +bistable (\w+)",
                      text)
        assert m and m.groups() == (str(d > 0), str(d < 1), str(0 < d < 1)), d
    for d in (0.1, 0.5, 0.9):  # exact front: V = (1 - 2 delta)/sqrt(2)
        assert _num(text, f"delta = {d}: V =") == pytest.approx((1 - 2 * d) / SQRT2,
                                                                abs=PRINTED_6F)
    assert "Maxwell point delta = 1/2" in text
    assert "pushed/pulled at delta = -1/2" in text
    for d in (-1.0, -0.3, 1.3, 2.0):
        m = re.search(rf"delta = +{d}: (\w+) +speed ([-+.\d]+), (\w+) invaded", text)
        assert m, d
        # into the unstable phase: the exact front (kappa = 1/sqrt 2) while it decays faster
        # than the linear leading edge k* = sqrt(|f'|), else the linear speed 2 k*
        into_fluid = d < 0
        k_star = math.sqrt(-d if into_fluid else d - 1)
        pushed = k_star < 1 / SQRT2
        speed = (1 - 2 * d) / SQRT2 if pushed else 2 * k_star * (1 if into_fluid else -1)
        assert m.group(1) == ("pushed" if pushed else "pulled")
        assert float(m.group(2)) == pytest.approx(speed, abs=5.1e-6)
        assert m.group(3) == ("fluid" if into_fluid else "solid")

    T = math.tan(math.radians(25.0))
    found = re.findall(r"varphi = 25 deg, K = ([\d.]+): phi = ([\d.]+)", text)
    assert [float(k) for k, _ in found] == pytest.approx([1.0, 2 * T * T + 1, 2.0], abs=5.1e-5)
    for (k, phi), K in zip(found, (1.0, 2 * T * T + 1, 2.0), strict=True):
        assert float(phi) == pytest.approx(_mohr_yield_ratio(K, T), abs=PRINTED_6F), k
    assert _mohr_yield_ratio(2 * T * T + 1, T) == pytest.approx(T, rel=1e-14)  # bed plane

    roots = ", ".join("pi/2" if n == 0 else f"{2 * n + 1}*pi/2" for n in range(8))
    assert f"roots k h in (0, 8 pi): ({roots})" in text
    assert _num(text, "h_c > 1 only for delta < 1 + pi**2/4 =") == pytest.approx(
        1 + math.pi**2 / 4, rel=1e-15)
    for d in (0.8, 1.2, 2.0, 5.0):
        v = _num(text, f"delta = {d}: h_c =")
        assert v == math.inf if d <= 1 else v == pytest.approx(_hc(d), abs=PRINTED_6F)
    assert "expression check: True" in text


def test_amplitude_notebook_layer_flux_identity(amplitude):
    """The layer-coordinate flux of the depth-resolved model: Eq. (11)'s mode gives J =
    alpha h^3 A, and the velocity kernel integrates to the flux kernel."""
    ns, _ = amplitude
    assert ns["lf"].ansatz_identity == 1 and ns["lf"].flux_from_velocity == 0
