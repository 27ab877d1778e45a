"""Eqs. (3)-(4): uniform phases and their linear stability."""

import math

import pytest
import sympy as sp

from theory import phases
from theory.symbols import D, a, delta, phi, phi0, phi1


def test_fixed_points():
    assert set(phases.fixed_points()) == {0, 1, delta}


def test_rates_from_linearisation():
    d = phases.phase_stability_derivation()
    assert sp.simplify(d.rate_fluid + delta) == 0
    assert sp.simplify(d.rate_solid - (delta - 1)) == 0
    assert sp.simplify(d.rate_middle - delta * (1 - delta)) == 0
    assert sp.simplify(d.rate_fluid_eq3 + a * delta) == 0
    assert sp.simplify(d.rate_solid_eq3 - a * (delta - 1)) == 0


def test_dispersion_only_stabilises():
    k = phases.k
    s = phases.dispersion_relation(1, general=True)
    assert sp.simplify(sp.diff(s, k, 2) + 2 * D) == 0  # -D k^2: max at k = 0


def test_stability_conditions():
    d = phases.phase_stability_derivation()
    assert d.fluid_stable == sp.Lt(0, delta)
    assert d.solid_stable == sp.Lt(delta, 1)
    assert d.fluid_stable_phi == sp.Gt(phi, phi0)
    assert d.solid_stable_phi == sp.Lt(phi, phi1)


def test_eq3_reduces_to_eq4():
    assert phases.phase_stability_derivation().eq4_residual == 0


def test_marginal_points_nonlinearly_unstable():
    d = phases.phase_stability_derivation()
    u = sp.Symbol("u", real=True)
    for expr in (d.solid_marginal_ut, d.fluid_marginal_ut):
        assert sp.simplify(expr - u**2 * (1 - u)) == 0


def test_delta_of_phi():
    assert phases.delta_of_phi().subs({phi: phi1}) == 1
    assert phases.delta_of_phi().subs({phi: phi0}) == 0


@pytest.mark.parametrize(
    "d, fluid, solid",
    [(-0.2, False, True), (0.0, False, True), (0.4, True, True), (1.0, True, False),
     (1.3, True, False)],
)
def test_phase_state(d, fluid, solid):
    st = phases.phase_state(d)
    assert st.fluid_stable is fluid and st.solid_stable is solid
    assert st.bistable is (fluid and solid)
    assert math.isclose(st.rate_fluid, -d, abs_tol=0) and math.isclose(st.rate_solid, d - 1)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_phase_state_rejects_bad_delta(bad):
    with pytest.raises(ValueError, match="delta"):
        phases.phase_state(bad)
