"""Numba kernels of the depth-resolved model (:mod:`numerics.depth.simulator` states the
equations and the discretisation). Arrays: rho[i, j], i the x cell (cell centres, dx), j the
sigma node (0 = bed, rho = 1; nz = surface); h[i]. Every kernel works on the extended arrays
of :func:`extend` (2 ghost cells each side in x, one ghost node above the surface), so the
stencils read no boundary logic.
"""

from __future__ import annotations

import numba as nb
import numpy as np

G = 2  # ghost cells per side in x (the MUSCL face depth reads i-2 .. i+1)
FRAME_CODES = {"layer": 0, "bed": 1, "material": 2}


@nb.njit(cache=True, inline="always")
def _minmod(a: float, b: float) -> float:
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@nb.njit(cache=True, inline="always")
def _remainder(r: float, delta: float) -> float:
    """f(rho, delta) - f'(1)(rho - 1) of Eq. (4), f = rho (1 - rho)(rho - delta): quadratic in
    u = 1 - rho, -(2 - delta) u^2 + u^3 (what the static split leaves explicit)."""
    u = 1.0 - r
    return -(2.0 - delta) * u * u + u * u * u


@nb.njit(cache=True)
def extend(rho, h, rhoe, he, dx, ds, h_in, periodic, normal):
    """Fill rhoe (nx + 2G, nz + 2) and he (nx + 2G): interior, x ghosts (periodic, or the
    static layer rho = 1, h = h_in upstream and zero gradient downstream), and the ghost node
    above the surface from the surface condition: rho_sigma = 0 ("flat"), or the conormal
    derivative zero, (1 + h_x^2)/h rho_sigma = h_x rho_x ("normal", rho_n = 0 on the tilted
    surface), each by a centred difference (order 2)."""
    nx, nzp = rho.shape
    nz = nzp - 1
    for i in range(nx):
        he[i + G] = h[i]
        for j in range(nzp):
            rhoe[i + G, j] = rho[i, j]
    for g in range(G):
        if periodic:
            he[g] = h[nx - G + g]
            he[nx + G + g] = h[g]
            for j in range(nzp):
                rhoe[g, j] = rho[nx - G + g, j]
                rhoe[nx + G + g, j] = rho[g, j]
        else:
            he[g] = h_in
            he[nx + G + g] = h[nx - 1]
            for j in range(nzp):
                rhoe[g, j] = 1.0
                rhoe[nx + G + g, j] = rho[nx - 1, j]
    ne = nx + 2 * G
    for i in range(ne):
        rhoe[i, nz + 1] = rhoe[i, nz - 1]
    if normal:
        for i in range(1, ne - 1):
            hx = (he[i + 1] - he[i - 1]) / (2.0 * dx)
            rx = (rhoe[i + 1, nz] - rhoe[i - 1, nz]) / (2.0 * dx)
            rhoe[i, nz + 1] += 2.0 * ds * he[i] * hx * rx / (1.0 + hx * hx)


@nb.njit(cache=True)
def face_fluxes(rhoe, he, wflux, alpha, muscl, m, F):
    """m (extended cells) = int w_J (1 - rho); F[k] the flux through the face between
    extended cells k and k + 1, J = alpha h_L^3 (m_k + m_k+1)/2 with h_L the upwind (J >= 0)
    MUSCL-minmod face depth, as the A-h model's Eq. (13) flux (numerics.avalanche)."""
    ne, nzp2 = rhoe.shape
    nz = nzp2 - 2
    for i in range(ne):
        s = 0.0
        for j in range(nz + 1):
            s += wflux[j] * (1.0 - rhoe[i, j])
        m[i] = s
    for k in range(1, ne - 1):
        hl = he[k]
        if muscl:
            hl += 0.5 * _minmod(he[k] - he[k - 1], he[k + 1] - he[k])
        F[k] = alpha * hl * hl * hl * 0.5 * (m[k] + m[k + 1])


@nb.njit(cache=True)
def _column_velocity(rhoe, i, hh, alpha, wvel, ds, u, Q):
    """u_j = alpha h^2 int_0^sigma_j w_v (1 - rho) (Eq. 9) and Q_j = h int_0^sigma_j u at
    extended cell i (cumulative trapezoid)."""
    nzp = u.shape[0]
    for j in range(nzp):
        s = 0.0
        for k in range(j + 1):
            s += wvel[j, k] * (1.0 - rhoe[i, k])
        u[j] = alpha * hh * hh * s
    Q[0] = 0.0
    for j in range(1, nzp):
        Q[j] = Q[j - 1] + 0.5 * ds * (u[j - 1] + u[j]) * hh


@nb.njit(cache=True)
def explicit_rhs(rhoe, he, F, dx, ds, alpha, beta, delta0, frame, wvel, out_rho, out_h):
    """The explicit part: out_h = -dJ/dx (Eq. 10 with h_t = -J_x); out_rho = rho_xx - 2 a sigma
    rho_x,sigma + sigma (2 a^2 - h_xx/h) rho_sigma + the surface ghost's non-flat part + the
    reaction remainder (+ the frame's transport), a = h_x/h, delta = delta0 - beta h_x."""
    nx = out_h.shape[0]
    nz = out_rho.shape[1] - 1
    idx2 = 1.0 / (dx * dx)
    ids2 = 1.0 / (ds * ds)
    nzp = nz + 1
    u = np.empty(nzp)
    Q = np.empty(nzp)
    um = np.empty(nzp)
    Qm = np.empty(nzp)
    up = np.empty(nzp)
    Qp = np.empty(nzp)
    for i in range(nx):
        I = i + G
        hh = he[I]
        hx = (he[I + 1] - he[I - 1]) / (2.0 * dx)
        hxx = (he[I + 1] - 2.0 * hh + he[I - 1]) * idx2
        a = hx / hh
        delta = delta0 - beta * hx
        ht = -(F[I] - F[I - 1]) / dx
        out_h[i] = ht
        if frame == 2:
            _column_velocity(rhoe, I, hh, alpha, wvel, ds, u, Q)
            _column_velocity(rhoe, I - 1, he[I - 1], alpha, wvel, ds, um, Qm)
            _column_velocity(rhoe, I + 1, he[I + 1], alpha, wvel, ds, up, Qp)
        out_rho[i, 0] = 0.0
        for j in range(1, nzp):
            s = j * ds
            r = rhoe[I, j]
            rxx = (rhoe[I + 1, j] - 2.0 * r + rhoe[I - 1, j]) * idx2
            rxs = (rhoe[I + 1, j + 1] - rhoe[I + 1, j - 1] - rhoe[I - 1, j + 1]
                   + rhoe[I - 1, j - 1]) / (4.0 * dx * ds)
            rs = (rhoe[I, j + 1] - rhoe[I, j - 1]) / (2.0 * ds)
            e = rxx - 2.0 * a * s * rxs + s * (2.0 * a * a - hxx / hh) * rs \
                + _remainder(r, delta)
            if j == nz:  # the implicit part takes the flat ghost rho_nz+1 = rho_nz-1
                c2 = 1.0 / (hh * hh) + a * a * s * s
                e += c2 * (rhoe[I, nz + 1] - rhoe[I, nz - 1]) * ids2
            if frame == 1:  # rho fixed above the bed: d_t|sigma = d_t|zeta + sigma h_t/h d_s
                e += s * ht / hh * rs
            elif frame == 2:  # advected: - u rho_x|sigma - omega rho_sigma (u >= 0: upwind)
                rx = (3.0 * r - 4.0 * rhoe[I - 1, j] + rhoe[I - 2, j]) / (2.0 * dx)
                om = (s * (Qp[nz] - Qm[nz]) - (Qp[j] - Qm[j])) / (2.0 * dx * hh)
                e -= u[j] * rx + om * rs
            out_rho[i, j] = e


@nb.njit(cache=True)
def implicit_apply(rho, hcol, hx, ds, beta, delta0, out):
    """out = T rho, T rho_j = c2 (rho_j+1 - 2 rho_j + rho_j-1)/ds^2 + (delta - 1)(rho_j - 1),
    c2 = 1/h^2 + (h_x/h)^2 sigma^2, rho_0 = 1, flat ghost rho_nz+1 = rho_nz-1."""
    nx, nzp = rho.shape
    nz = nzp - 1
    ids2 = 1.0 / (ds * ds)
    for i in range(nx):
        hh = hcol[i]
        a = hx[i] / hh
        dm1 = delta0 - beta * hx[i] - 1.0
        out[i, 0] = 0.0
        for j in range(1, nzp):
            s = j * ds
            c2 = 1.0 / (hh * hh) + a * a * s * s
            above = rho[i, j + 1] if j < nz else rho[i, nz - 1]
            out[i, j] = c2 * (above - 2.0 * rho[i, j] + rho[i, j - 1]) * ids2 \
                + dm1 * (rho[i, j] - 1.0)


@nb.njit(cache=True)
def implicit_solve(b, hcol, hx, ds, beta, delta0, gdt, out, work_c, work_d):
    """Solve (I - gdt T) rho = b per column (Thomas; T of :func:`implicit_apply`, affine: its
    constant part moves to the right-hand side); out[:, 0] = 1. Diagonally dominant while
    gdt (delta - 1) < 1 (checked by the caller's step limit)."""
    nx, nzp = b.shape
    nz = nzp - 1
    ids2 = 1.0 / (ds * ds)
    for i in range(nx):
        hh = hcol[i]
        a = hx[i] / hh
        dm1 = delta0 - beta * hx[i] - 1.0
        # forward sweep over j = 1 .. nz: sub l_j, diag d_j, sup u_j
        for j in range(1, nzp):
            s = j * ds
            k = gdt * (1.0 / (hh * hh) + a * a * s * s) * ids2
            diag = 1.0 + 2.0 * k - gdt * dm1
            rhs = b[i, j] - gdt * dm1
            if j == 1:
                rhs += k  # rho_0 = 1
                lower = 0.0
            else:
                lower = -2.0 * k if j == nz else -k
            upper = -k if j < nz else 0.0
            if j > 1:
                denom = diag - lower * work_c[j - 1]
                work_c[j] = upper / denom
                work_d[j] = (rhs - lower * work_d[j - 1]) / denom
            else:
                work_c[j] = upper / diag
                work_d[j] = rhs / diag
        out[i, nz] = work_d[nz]
        for j in range(nz - 1, 0, -1):
            out[i, j] = work_d[j] - work_c[j] * out[i, j + 1]
        out[i, 0] = 1.0


@nb.njit(cache=True)
def slopes(h, dx, h_in, periodic, hx):
    """h_x at the cells, centred, with the ghost depths of :func:`extend`."""
    nx = h.shape[0]
    for i in range(nx):
        if periodic:
            hm = h[(i - 1) % nx]
            hp = h[(i + 1) % nx]
        else:
            hm = h[i - 1] if i > 0 else h_in
            hp = h[i + 1] if i < nx - 1 else h[nx - 1]
        hx[i] = (hp - hm) / (2.0 * dx)


@nb.njit(cache=True)
def advect_speed(he, m, alpha):
    """max over cells of dJ/dh = 3 alpha h^2 m (the characteristic speed of Eq. 13)."""
    c = 0.0
    for i in range(G, he.shape[0] - G):
        v = 3.0 * alpha * he[i] * he[i] * abs(m[i])
        if v > c:
            c = v
    return c
