"""Fused Numba kernels of the A-h avalanche simulator (Eqs. 12-13); driven by numerics.avalanche.

Grid: cell-centred, array index [j, i] = (y row, x column), spacing dx, dy. Periodic in y. In x
either periodic (``periodic=True``) or inflow-outflow: ghost cells upstream (i < 0) hold the
static layer h = h_in, A = 0; downstream (i >= nx) copy the last cell (zero gradient, free
outflow).

Per cell, with delta = delta0 - beta h_x (central difference) entering both lambda and b:
  lambda = delta - 1 - pi^2 / (4 h^2)           (Eq. 12)
  b      = 8 (2 - delta) / (3 pi),  c = 3/4     (Eq. 12)
  N(A)   = lap A + b A^2 - c A^3                (lap: 5-point, 2nd order)
  J      = alpha h^3 A at faces                 (Eq. 13), h_face from a minmod-limited MUSCL
           reconstruction of the upwind (left) cell, A_face = (A_i + A_{i+1}) / 2.
           J >= 0 (flow is downhill, dJ/dh = 3 alpha h^2 A >= 0), so the left state is upwind.

Time stepping: integrating-factor (Lawson) SSP-RK2 -- see numerics.avalanche for the formulas,
the order and the positivity limits. Each stage is ONE pass over the grid that updates A and h
together (kernel ``stage1`` then ``stage2``); ``rates`` is one read-only pass for the step limit.

Every kernel is ``@njit(parallel=True, fastmath=False, cache=True)`` with ``prange`` over rows.
Per-row outputs (bad-cell flag and position, boundary fluxes) avoid races; the driver reduces
them. Values of A below ``TINY`` are flushed to 0 (no subnormals in the decaying A field).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

TINY = 1e-300  # |A| below this is flushed to zero (subnormal avoidance)
ROUND = 1e-13  # negative A above -ROUND * (local A scale) is round-off: clamped to 0
C_CUBIC = 0.75  # cubic coefficient of Eq. (12)
PI = math.pi

# bad-cell codes written into row_bad
OK, NONFINITE_A, NEGATIVE_A, NONFINITE_H, NONPOSITIVE_H, A_CAP = 0, 1, 2, 3, 4, 5


@njit(inline="always")
def _hx(h, j, i, nx, periodic, h_in):
    """h at column i of row j, with the x ghost cells of the boundary condition."""
    if i < 0:
        return h[j, i + nx] if periodic else h_in
    if i >= nx:
        return h[j, i - nx] if periodic else h[j, nx - 1]
    return h[j, i]


@njit(inline="always")
def _ax(a, j, i, nx, periodic):
    """A at column i of row j, with ghosts: 0 upstream (static layer), copy downstream."""
    if i < 0:
        return a[j, i + nx] if periodic else 0.0
    if i >= nx:
        return a[j, i - nx] if periodic else a[j, nx - 1]
    return a[j, i]


@njit(inline="always")
def _exp(z):
    """e^z; for |z| < 1/64 a degree-7 Taylor polynomial (truncation < 2e-19 relative, i.e.
    round-off), cheaper than libm exp -- dt lambda is that small almost everywhere."""
    if abs(z) < 0.015625:
        return 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z * (
            1.0 / 120.0 + z * (1.0 / 720.0 + z * (1.0 / 5040.0)))))))
    return math.exp(z)


@njit(inline="always")
def _minmod(p, q):
    if p * q <= 0.0:
        return 0.0
    return p if abs(p) < abs(q) else q


@njit(inline="always")
def _face_flux(hm, h0, hp, a0, ap, alpha, muscl):
    """J = alpha h_L^3 A_face at the face between cells (h0, a0) and (hp, ap); hm left of h0."""
    hl = h0 + 0.5 * _minmod(h0 - hm, hp - h0) if muscl else h0
    return alpha * hl * hl * hl * (0.5 * (a0 + ap))


@njit(inline="always")
def _lam_b(hm1, hc, hp1, inv2dx, beta, delta0):
    """lambda(h, delta) and b(delta) of Eq. (12), delta = delta0 - beta h_x (central h_x)."""
    delta = delta0 - beta * (hp1 - hm1) * inv2dx
    lam = delta - 1.0 - (0.25 * PI * PI) / (hc * hc)
    b = (8.0 / (3.0 * PI)) * (2.0 - delta)
    return lam, b


@njit(inline="always")
def _n_of_a(am1, ac, ap1, ad, au, idx2, idy2, b):
    """N(A) = lap A + b A^2 - c A^3 (Eq. 12 without the linear term); 5-point Laplacian."""
    lap = (am1 - 2.0 * ac + ap1) * idx2 + (ad - 2.0 * ac + au) * idy2
    return lap + b * ac * ac - C_CUBIC * ac * ac * ac


@njit(inline="always")
def _check(a_new, h_new, scale, a_cap):
    """Clamp round-off negatives of A, flush subnormals; return (A, code)."""
    if not math.isfinite(a_new):
        return a_new, NONFINITE_A
    if not math.isfinite(h_new):
        return a_new, NONFINITE_H
    if a_new < 0.0:
        if a_new >= -ROUND * scale:
            a_new = 0.0
        else:
            return a_new, NEGATIVE_A
    if a_new < TINY:
        a_new = 0.0
    if h_new <= 0.0:
        return a_new, NONPOSITIVE_H
    if a_new > a_cap:
        return a_new, A_CAP
    return a_new, OK


@njit(inline="always")
def _cell1(a0, h0, j, jm, jp, i, nx, periodic, h_in, dt, rdx, idx2, idy2, inv2dx, alpha, beta,
           delta0, muscl, a_cap, ghost):
    """Stage-1 update of cell (j, i): (A1, h1, J_left, J_right, code)."""
    if ghost:
        hm2 = _hx(h0, j, i - 2, nx, periodic, h_in)
        hm1 = _hx(h0, j, i - 1, nx, periodic, h_in)
        hp1 = _hx(h0, j, i + 1, nx, periodic, h_in)
        am1 = _ax(a0, j, i - 1, nx, periodic)
        ap1 = _ax(a0, j, i + 1, nx, periodic)
    else:
        hm2, hm1, hp1 = h0[j, i - 2], h0[j, i - 1], h0[j, i + 1]
        am1, ap1 = a0[j, i - 1], a0[j, i + 1]
    hc, ac = h0[j, i], a0[j, i]
    lam, b = _lam_b(hm1, hc, hp1, inv2dx, beta, delta0)
    n0 = _n_of_a(am1, ac, ap1, a0[jm, i], a0[jp, i], idx2, idy2, b)
    an = _exp(dt * lam) * (ac + dt * n0)
    f_right = _face_flux(hm1, hc, hp1, ac, ap1, alpha, muscl)
    f_left = _face_flux(hm2, hm1, hc, am1, ac, alpha, muscl)
    hn = hc - rdx * (f_right - f_left)
    an, code = _check(an, hn, ac, a_cap)
    return an, hn, f_left, f_right, code


@njit(inline="always")
def _cell2(a0, h0, a1, h1, j, jm, jp, i, nx, periodic, h_in, dt, rdx, idx2, idy2, inv2dx,
           alpha, beta, delta0, muscl, a_cap, ghost):
    """Stage-2 update of cell (j, i): (A2, h2, J_left, J_right, code)."""
    if ghost:
        gm1 = _hx(h0, j, i - 1, nx, periodic, h_in)
        gp1 = _hx(h0, j, i + 1, nx, periodic, h_in)
        hm2 = _hx(h1, j, i - 2, nx, periodic, h_in)
        hm1 = _hx(h1, j, i - 1, nx, periodic, h_in)
        hp1 = _hx(h1, j, i + 1, nx, periodic, h_in)
        am1 = _ax(a1, j, i - 1, nx, periodic)
        ap1 = _ax(a1, j, i + 1, nx, periodic)
    else:
        gm1, gp1 = h0[j, i - 1], h0[j, i + 1]
        hm2, hm1, hp1 = h1[j, i - 2], h1[j, i - 1], h1[j, i + 1]
        am1, ap1 = a1[j, i - 1], a1[j, i + 1]
    hc, ac = h1[j, i], a1[j, i]
    lam0, _ = _lam_b(gm1, h0[j, i], gp1, inv2dx, beta, delta0)
    lam1, b1 = _lam_b(hm1, hc, hp1, inv2dx, beta, delta0)
    n1 = _n_of_a(am1, ac, ap1, a1[jm, i], a1[jp, i], idx2, idy2, b1)
    e_avg = _exp(0.5 * dt * (lam0 + lam1))
    e_dif = _exp(0.5 * dt * (lam1 - lam0))
    an = 0.5 * e_avg * a0[j, i] + 0.5 * e_dif * (ac + dt * n1)
    f_right = _face_flux(hm1, hc, hp1, ac, ap1, alpha, muscl)
    f_left = _face_flux(hm2, hm1, hc, am1, ac, alpha, muscl)
    hn = 0.5 * h0[j, i] + 0.5 * (hc - rdx * (f_right - f_left))
    an, code = _check(an, hn, max(a0[j, i], ac), a_cap)
    return an, hn, f_left, f_right, code


@njit(inline="always")
def _flag(row_bad, j, i, code):
    if code != OK and row_bad[j, 0] == OK:
        row_bad[j, 0] = code
        row_bad[j, 1] = i


@njit(parallel=True, fastmath=False, cache=True)
def stage1(a0, h0, a1, h1, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl, a_cap,
           row_bad, row_flux):
    """Lawson-Euler stage: A1 = e^{dt lam0} (A0 + dt N(A0)), h1 = h0 - dt/dx (J+ - J-).

    row_bad[j] = (code, column) of the first bad cell of row j; row_flux[j] = (J at x = 0,
    J at x = Lx) of row j (inflow and outflow through the x boundaries). Columns 0, 1,
    nx-2, nx-1 read ghost cells; the interior loop reads the arrays directly.
    """
    ny, nx = a0.shape
    idx2, idy2, inv2dx, rdx = 1.0 / (dx * dx), 1.0 / (dy * dy), 0.5 / dx, dt / dx
    for j in prange(ny):
        row_bad[j, 0] = OK
        row_bad[j, 1] = -1
        jm = j - 1 if j > 0 else ny - 1
        jp = j + 1 if j < ny - 1 else 0
        for i in (0, 1, nx - 2, nx - 1):
            an, hn, fl, fr, code = _cell1(a0, h0, j, jm, jp, i, nx, periodic, h_in, dt, rdx,
                                          idx2, idy2, inv2dx, alpha, beta, delta0, muscl,
                                          a_cap, True)
            a1[j, i] = an
            h1[j, i] = hn
            _flag(row_bad, j, i, code)
            if i == 0:
                row_flux[j, 0] = fl
            if i == nx - 1:
                row_flux[j, 1] = fr
        for i in range(2, nx - 2):
            an, hn, fl, fr, code = _cell1(a0, h0, j, jm, jp, i, nx, periodic, h_in, dt, rdx,
                                          idx2, idy2, inv2dx, alpha, beta, delta0, muscl,
                                          a_cap, False)
            a1[j, i] = an
            h1[j, i] = hn
            _flag(row_bad, j, i, code)


@njit(parallel=True, fastmath=False, cache=True)
def stage2(a0, h0, a1, h1, a2, h2, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl,
           a_cap, row_bad, row_flux):
    """SSP-RK2 corrector with trapezoidal integrating factor (see numerics.avalanche).

    A2 = 1/2 e^{dt (lam0 + lam1)/2} A0 + 1/2 e^{dt (lam1 - lam0)/2} (A1 + dt N(A1)),
    h2 = 1/2 h0 + 1/2 (h1 - dt/dx (J+(h1, A1) - J-(h1, A1))).
    """
    ny, nx = a0.shape
    idx2, idy2, inv2dx, rdx = 1.0 / (dx * dx), 1.0 / (dy * dy), 0.5 / dx, dt / dx
    for j in prange(ny):
        row_bad[j, 0] = OK
        row_bad[j, 1] = -1
        jm = j - 1 if j > 0 else ny - 1
        jp = j + 1 if j < ny - 1 else 0
        for i in (0, 1, nx - 2, nx - 1):
            an, hn, fl, fr, code = _cell2(a0, h0, a1, h1, j, jm, jp, i, nx, periodic, h_in, dt,
                                          rdx, idx2, idy2, inv2dx, alpha, beta, delta0, muscl,
                                          a_cap, True)
            a2[j, i] = an
            h2[j, i] = hn
            _flag(row_bad, j, i, code)
            if i == 0:
                row_flux[j, 0] = fl
            if i == nx - 1:
                row_flux[j, 1] = fr
        for i in range(2, nx - 2):
            an, hn, fl, fr, code = _cell2(a0, h0, a1, h1, j, jm, jp, i, nx, periodic, h_in, dt,
                                          rdx, idx2, idy2, inv2dx, alpha, beta, delta0, muscl,
                                          a_cap, False)
            a2[j, i] = an
            h2[j, i] = hn
            _flag(row_bad, j, i, code)


@njit(parallel=True, fastmath=False, cache=True)
def rates(a, h, dx, dy, beta, delta0, h_in, periodic, alpha, row_out):
    """Per-row step-limit data, one read-only pass.

    row_out[j] = (max reaction-diffusion rate 2/dx^2 + 2/dy^2 + max(0, c A^2 - b A), its
    column, max advection speed 3 alpha h^2 max(A_{i-1}, A_i, A_{i+1}), its column).
    """
    ny, nx = a.shape
    diff = 2.0 / (dx * dx) + 2.0 / (dy * dy)
    inv2dx = 0.5 / dx
    for j in prange(ny):
        rmax, imax_r, smax, imax_s = diff, 0, 0.0, 0
        for i in range(nx):
            ac = a[j, i]
            if ac == 0.0 and _ax(a, j, i - 1, nx, periodic) == 0.0 and (
                    _ax(a, j, i + 1, nx, periodic) == 0.0):
                continue
            _, b = _lam_b(_hx(h, j, i - 1, nx, periodic, h_in), h[j, i],
                          _hx(h, j, i + 1, nx, periodic, h_in), inv2dx, beta, delta0)
            r = diff + max(0.0, C_CUBIC * ac * ac - b * ac)
            if r > rmax:
                rmax, imax_r = r, i
            am = max(ac, max(_ax(a, j, i - 1, nx, periodic), _ax(a, j, i + 1, nx, periodic)))
            s = 3.0 * alpha * h[j, i] * h[j, i] * am
            if s > smax:
                smax, imax_s = s, i
        row_out[j, 0] = rmax
        row_out[j, 1] = imax_r
        row_out[j, 2] = smax
        row_out[j, 3] = imax_s


def empty_row_buffers(ny: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Allocate the per-row buffers (bad flags, boundary fluxes, rate data)."""
    return (np.zeros((ny, 2), dtype=np.int64), np.zeros((ny, 2)), np.zeros((ny, 4)))
