"""The A-h equations (Eqs. 12-13) written for py-pde: the benchmark peer of the simulator.

:func:`make_pde` is a ``pde.PDEBase`` subclass discretised exactly like scheme "euler" of
:class:`numerics.avalanche.simulator.Simulator`: the same cell-centred grid, py-pde's 5-point
Laplacian and central gradient (h_x in delta) with ghost cells set by py-pde's boundary
conditions (y periodic; in x periodic, or the static layer upstream by a ``virtual_point``
and zero gradient downstream), the conservative first-order upwind flux difference of h, and
py-pde's explicit Euler stepper with a fixed step (:func:`stable_dt`). Its compiled
right-hand side is built from py-pde's own operators and jitted by py-pde's numba backend;
``evolution_rate`` is the numpy reference of the same right-hand side. :class:`PyPdeRunner`
holds the compiled stepper for timing and comparison.

py-pde is imported lazily (it is in the ``test`` extra): importing this module does not need
it. py-pde stores fields as ``data[x, y]``, ours are ``[y, x]``: the data are transposes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from numerics.avalanche.params import AvalancheParams, State, eq12_coefficients

__all__ = ["STABILITY_FRACTION", "PyPdeRunner", "from_pypde", "make_grid", "make_pde",
           "stable_dt", "to_pypde"]


def _bcs(p: AvalancheParams) -> tuple[Any, Any]:
    """py-pde boundary conditions of A and h (ghost cells as numerics.avalanche.kernels)."""
    if p.bc == "periodic":
        return "periodic", "periodic"
    bc_a = {"x-": {"virtual_point": "0"}, "x+": {"derivative": 0}, "y": "periodic"}
    bc_h = {"x-": {"virtual_point": repr(float(p.h0))}, "x+": {"derivative": 0},
            "y": "periodic"}
    return bc_a, bc_h


def make_pde(p: AvalancheParams):
    """The py-pde PDE object of Eqs. 12-13 for the parameters and grid of ``p``.

    Args:
        p: the parameters and grid.

    Returns:
        A ``pde.PDEBase`` instance with the discrete operators of scheme "euler".
    """
    import pde

    co = eq12_coefficients()
    kappa, b_slope, b_root, cubic = co.kappa, co.b_slope, co.b_root, co.cubic

    class AvalanchePDE(pde.PDEBase):
        """Eqs. 12-13 with the discrete operators of scheme "euler" (module docstring)."""

        check_implementation = False

        def __init__(self) -> None:
            super().__init__()
            self.params = p
            self.bc_a, self.bc_h = _bcs(p)

        def evolution_rate(self, state, t: float = 0):  # numpy reference
            a_f, h_f = state
            grid = a_f.grid
            lap = a_f.laplace(bc=self.bc_a).data
            hx = h_f.gradient(bc=self.bc_h).data[0]
            a_g = _with_x_ghosts(a_f, self.bc_a)
            h_g = _with_x_ghosts(h_f, self.bc_h)
            a, h = a_f.data, h_f.data
            delta = p.delta0 - p.beta * hx
            lam = delta - 1.0 - kappa / (h * h)
            b = b_slope * (b_root - delta)
            flux = p.alpha * h_g[:-1] ** 3 * (0.5 * (a_g[:-1] + a_g[1:]))  # faces -1/2..nx-1/2
            rate = state.copy()
            rate[0].data[:] = lam * a + (lap + b * a * a - cubic * a * a * a)
            rate[1].data[:] = -(flux[1:] - flux[:-1]) / grid.discretization[0]
            return rate

        def make_evolution_rate(self, state, backend) -> Callable:
            import numba as nb

            grid = state.grid
            nx, ny = grid.shape
            dx = float(grid.discretization[0])
            alpha, beta, delta0 = float(p.alpha), float(p.beta), float(p.delta0)
            # py-pde's operators on arrays with ghost cells, set by py-pde's BC setters
            lap_op = backend.make_operator_no_bc(grid, "laplace")
            grad_op = backend.make_operator_no_bc(grid, "gradient")
            set_a = backend.make_full_data_setter(bcs=grid.get_boundary_conditions(self.bc_a))
            set_h = backend.make_full_data_setter(bcs=grid.get_boundary_conditions(self.bc_h))
            full_shape = (nx + 2, ny + 2)

            def pde_rhs(state_data, t=0.0):
                a, h = state_data[0], state_data[1]
                a_g = np.empty(full_shape)
                h_g = np.empty(full_shape)
                set_a(a_g, a)
                set_h(h_g, h)
                lap = np.empty((nx, ny))
                lap_op(a_g, lap)
                grad = np.empty((2, nx, ny))
                grad_op(h_g, grad)
                hx = grad[0]
                out = np.empty_like(state_data)
                for i in nb.prange(nx):
                    for j in range(ny):
                        ac, hc = a[i, j], h[i, j]
                        delta = delta0 - beta * hx[i, j]
                        lam = delta - 1.0 - kappa / (hc * hc)
                        b = b_slope * (b_root - delta)
                        out[0, i, j] = lam * ac + (lap[i, j] + b * ac * ac
                                                   - cubic * ac * ac * ac)
                        hl, hr = h_g[i, j + 1], hc
                        jl = alpha * hl * hl * hl * (0.5 * (a_g[i, j + 1] + ac))
                        jr = alpha * hr * hr * hr * (0.5 * (ac + a_g[i + 2, j + 1]))
                        out[1, i, j] = -(jr - jl) / dx
                return out

            # parallel over x as py-pde's own operators: only on large grids
            parallel = nx * ny >= backend._config_parameter("multithreading_threshold")
            return backend.compile_function(pde_rhs, parallel=parallel)

    return AvalanchePDE()


def _with_x_ghosts(field, bc) -> np.ndarray:
    """field.data[x, y] with one ghost cell on both x ends (numpy, for evolution_rate)."""
    full = np.empty(tuple(n + 2 for n in field.grid.shape))
    full[1:-1, 1:-1] = field.data
    field.grid.get_boundary_conditions(bc).set_ghost_cells(full)
    return full[:, 1:-1]


def make_grid(p: AvalancheParams):
    """py-pde CartesianGrid of ``p`` (x downhill, periodic in y; in x as ``p.bc``).

    Args:
        p: the parameters and grid.

    Returns:
        The ``pde.CartesianGrid``.
    """
    import pde

    return pde.CartesianGrid([[0.0, p.Lx], [0.0, p.Ly]], [p.nx, p.ny],
                             periodic=[p.bc == "periodic", True])


def to_pypde(p: AvalancheParams, state: State):
    """A py-pde FieldCollection (A, h) of ``state`` (transposed to ``data[x, y]``).

    Args:
        p: the parameters and grid.
        state: the state.

    Returns:
        The ``pde.FieldCollection``.
    """
    import pde

    grid = make_grid(p)
    return pde.FieldCollection([pde.ScalarField(grid, state.A.T.copy(), label="A"),
                                pde.ScalarField(grid, state.h.T.copy(), label="h")])


def from_pypde(fields, t: float) -> State:
    """Our State of a py-pde FieldCollection (A, h).

    Args:
        fields: the ``pde.FieldCollection``.
        t: the time.

    Returns:
        The :class:`~numerics.avalanche.params.State` (C-ordered ``[y, x]`` copies).
    """
    return State(float(t), np.ascontiguousarray(fields[0].data.T),
                 np.ascontiguousarray(fields[1].data.T))


#: the peer's step as a fraction of forward Euler's diffusive limit 1 / (2/dx^2 + 2/dy^2) -- the
#: margin 2 % of 2 (4/dx^2 + 4/dy^2) covers reaction rates ``|lambda + 2 b A - 3 c A^2|`` up to
#: 0.04 (2/dx^2 + 2/dy^2) (2.9 at dx = 1/3; ~1.3 at A ~ 1.2, h ~ 3)
STABILITY_FRACTION = 0.98


def stable_dt(p: AvalancheParams, t_span: float | None = None) -> float:
    """The peer's fixed step at its own stability limit.

    Forward Euler is stable for ``dt (4/dx^2 + 4/dy^2 + r) <= 2`` (the 5-point Laplacian's
    most negative eigenvalue, r the reaction's rate), hence
    ``dt = STABILITY_FRACTION / (2/dx^2 + 2/dy^2)``.

    Args:
        p: the parameters and grid.
        t_span: if given, the step is shortened to ``t_span / n`` for the smallest whole
            number n of steps, so that the steps land on ``t_span``.

    Returns:
        The step.
    """
    dt = STABILITY_FRACTION / (2.0 / p.dx**2 + 2.0 / p.dy**2)
    if t_span is None:
        return dt
    return t_span / math.ceil(t_span / dt - 1e-12)


@dataclass
class PyPdeRunner:
    """py-pde's compiled fixed-step explicit Euler stepper for ``params``, built once.

    Attributes:
        params: the parameters and grid.
        dt: the fixed step.
        fields: the py-pde FieldCollection (A, h), advanced in place.
        stepper: py-pde's compiled stepper.
        setup_seconds: py-pde's one-off cost (building the PDE, compiling the stepper and
            the first step, which numba compiles lazily), excluded from per-step timings.
        t: the time of ``fields``.
    """

    params: AvalancheParams
    dt: float
    fields: Any
    stepper: Callable[..., float]
    setup_seconds: float
    t: float

    @classmethod
    def build(cls, params: AvalancheParams, state: State, dt: float) -> PyPdeRunner:
        """Compile py-pde's stepper for ``state``'s grid.

        One step is run to finish compiling, then ``state`` is restored.

        Args:
            params: the parameters and grid.
            state: the state the runner starts at.
            dt: the fixed step.

        Returns:
            The runner.
        """
        import pde

        t0 = time.perf_counter()
        fields = to_pypde(params, state)
        solver = pde.EulerSolver(make_pde(params), backend="numba", adaptive=False)
        stepper = solver.make_stepper(fields, dt=dt)
        stepper(fields, state.t, state.t + dt)  # numba compiles on the first call
        fields.data[:] = to_pypde(params, state).data
        return cls(params, dt, fields, stepper, time.perf_counter() - t0, state.t)

    def advance(self, n: int = 1) -> None:
        """Advance ``n`` fixed steps of length ``dt`` in place (py-pde's own loop, no copies).

        Args:
            n: the number of steps.
        """
        self.stepper(self.fields, self.t, self.t + n * self.dt)
        self.t += n * self.dt

    def steps(self, n: int) -> State:
        """Advance ``n`` fixed steps of length ``dt``.

        Args:
            n: the number of steps.

        Returns:
            The state after them (a copy).
        """
        self.advance(n)
        return from_pypde(self.fields, self.t)
