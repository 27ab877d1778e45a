"""Numba kernels of the depth-resolved model: Eq. 4 in the layer, the flux of Eqs. 9-10 and
h_t = -J_x, discretised as the docs page "The depth-resolved model" describes.

Arrays: ``rho[i, j]``, i the x cell (cell centres, dx), j the sigma node (0 = bed, rho = 1;
nz = surface); ``h[i]``. Every kernel works on the extended arrays of :func:`extend` (2 ghost
cells each side in x, one ghost node above the surface), so the stencils read no boundary
logic. The kernels write into the output arrays they are given.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["FRAME_CODES", "G", "advect_speed", "column_velocities", "explicit_rhs", "extend",
           "face_fluxes", "implicit_apply", "implicit_solve", "material_speeds", "omega",
           "slopes"]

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
    """Fill the extended arrays: interior, x ghosts and the ghost node above the surface.

    The x ghosts are periodic, or the static layer rho = 1, h = h_in upstream and zero
    gradient downstream. The surface ghost imposes ``rho_sigma = 0`` ("flat", centred, order
    2) or the zero conormal derivative ``(1 + h_x^2)/h rho_sigma = h_x rho_x`` ("normal",
    rho_n = 0 on the tilted surface; rho_x upwind, first order).

    Args:
        rho: rho (nx, nz + 1).
        h: the depth (nx,).
        rhoe: output, the extended rho (nx + 2G, nz + 2).
        he: output, the extended depth (nx + 2G,).
        dx: the x spacing.
        ds: the sigma spacing.
        h_in: the upstream depth (non-periodic).
        periodic: periodic in x.
        normal: the "normal" surface condition (else "flat").
    """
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
        # the ghost carries rho_x into the surface node's equation as a transport term
        # + V rho_x, V = 2 h_x / (h dsigma): differenced upwind (first order), since a centred
        # one at cell Peclet numbers V dx > 2 oscillates where the surface steepens
        for i in range(1, ne - 1):
            hx = (he[i + 1] - he[i - 1]) / (2.0 * dx)
            if hx > 0.0:
                rx = (rhoe[i + 1, nz] - rhoe[i, nz]) / dx
            else:
                rx = (rhoe[i, nz] - rhoe[i - 1, nz]) / dx
            rhoe[i, nz + 1] += 2.0 * ds * he[i] * hx * rx / (1.0 + hx * hx)


@nb.njit(cache=True)
def face_fluxes(rhoe, he, wflux, alpha, muscl, m, F):
    """The flux moments and the face fluxes, as the A-h model's flux of Eq. 13.

    ``m = int w_J (1 - rho)`` at the extended cells; ``F[k]``, the flux through the face
    between extended cells k and k + 1, is ``alpha h_L^3 (m_k + m_{k+1})/2`` with h_L the
    upwind (J >= 0) MUSCL-minmod face depth (as :mod:`numerics.avalanche`).

    Args:
        rhoe: the extended rho.
        he: the extended depth.
        wflux: the flux weights (:class:`numerics.depth.layer.LayerWeights`).
        alpha: the flux coefficient alpha of Eq. 13.
        muscl: reconstruct the face depth (else first-order upwind).
        m: output, the moments (extended cells).
        F: output, the face fluxes.
    """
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
def column_velocities(rhoe, he, alpha, wvel, ds, U, Q):
    """The advected frame's velocity (Eq. 9) and the partial fluxes, at the extended cells.

    ``U[i, j] = alpha h^2 int_0^sigma_j w_v (1 - rho)`` and ``Q[i, j] = h int_0^sigma_j U``
    (cumulative trapezoid); Q gives omega by continuity.

    Args:
        rhoe: the extended rho.
        he: the extended depth.
        alpha: the flux coefficient alpha of Eq. 13.
        wvel: the velocity weights (:class:`numerics.depth.layer.LayerWeights`).
        ds: the sigma spacing.
        U: output, the velocity.
        Q: output, the partial fluxes.
    """
    ne = he.shape[0]
    nzp = U.shape[1]
    for i in range(ne):
        hh = he[i]
        for j in range(nzp):
            s = 0.0
            for k in range(j + 1):
                s += wvel[j, k] * (1.0 - rhoe[i, k])
            U[i, j] = alpha * hh * hh * s
        Q[i, 0] = 0.0
        for j in range(1, nzp):
            Q[i, j] = Q[i, j - 1] + 0.5 * ds * (U[i, j - 1] + U[i, j]) * hh


@nb.njit(cache=True)
def omega(Q, he, dx, ds, i, j):
    """The sigma velocity of the grains, by continuity.

    ``h omega = sigma dQ_1/dx - dQ_sigma/dx``; omega = 0 at the bed and, Q_1 being the
    column's flux, at the surface.

    Args:
        Q: the partial fluxes (:func:`column_velocities`).
        he: the extended depth.
        dx: the x spacing.
        ds: the sigma spacing.
        i: the extended cell.
        j: the sigma node.

    Returns:
        omega.
    """
    nz = Q.shape[1] - 1
    s = j * ds
    return (s * (Q[i + 1, nz] - Q[i - 1, nz]) - (Q[i + 1, j] - Q[i - 1, j])) \
        / (2.0 * dx * he[i])


@nb.njit(cache=True)
def material_speeds(U, Q, he, dx, ds):
    """The advected frame's CFL speeds over the interior cells.

    Args:
        U: the velocity (:func:`column_velocities`).
        Q: the partial fluxes.
        he: the extended depth.
        dx: the x spacing.
        ds: the sigma spacing.

    Returns:
        (``max |u|``, ``max |omega|``).
    """
    umax, wmax = 0.0, 0.0
    for i in range(G, he.shape[0] - G):
        for j in range(U.shape[1]):
            umax = max(umax, abs(U[i, j]))
            wmax = max(wmax, abs(omega(Q, he, dx, ds, i, j)))
    return umax, wmax


@nb.njit(cache=True)
def explicit_rhs(rhoe, he, F, dx, ds, beta, delta0, frame, U, Q, out_rho, out_h):
    """The explicit part of the right-hand side.

    ``out_h = -dJ/dx`` (h_t = -J_x); ``out_rho = rho_xx - 2 a sigma rho_xsigma`` + the
    surface ghost's non-flat part + the reaction remainder (+ the frame's transport), with
    a = h_x/h and delta = delta0 - beta h_x.

    Args:
        rhoe: the extended rho.
        he: the extended depth.
        F: the face fluxes (:func:`face_fluxes`).
        dx: the x spacing.
        ds: the sigma spacing.
        beta: the slope coefficient beta of delta.
        delta0: delta on a flat surface.
        frame: the frame's code (``FRAME_CODES``).
        U: the velocity (advected frame).
        Q: the partial fluxes (advected frame).
        out_rho: output, rho's part (nx, nz + 1).
        out_h: output, h_t (nx,).
    """
    nx = out_h.shape[0]
    nz = out_rho.shape[1] - 1
    idx2 = 1.0 / (dx * dx)
    ids2 = 1.0 / (ds * ds)
    nzp = nz + 1
    for i in range(nx):
        I = i + G
        hh = he[I]
        hx = (he[I + 1] - he[I - 1]) / (2.0 * dx)
        hxx = (he[I + 1] - 2.0 * hh + he[I - 1]) * idx2
        a = hx / hh
        delta = delta0 - beta * hx
        ht = -(F[I] - F[I - 1]) / dx
        out_h[i] = ht
        out_rho[i, 0] = 0.0
        for j in range(1, nzp):
            s = j * ds
            r = rhoe[I, j]
            rxx = (rhoe[I + 1, j] - 2.0 * r + rhoe[I - 1, j]) * idx2
            rxs = (rhoe[I + 1, j + 1] - rhoe[I + 1, j - 1] - rhoe[I - 1, j + 1]
                   + rhoe[I - 1, j - 1]) / (4.0 * dx * ds)
            rs = (rhoe[I, j + 1] - rhoe[I, j - 1]) / (2.0 * ds)
            e = rxx - 2.0 * a * s * rxs + _remainder(r, delta)
            if j == nz:  # the implicit part takes the flat ghost rho_nz+1 = rho_nz-1
                c2 = 1.0 / (hh * hh) + a * a * s * s
                c1 = s * (2.0 * a * a - hxx / hh)
                e += (c2 * ids2 + 0.5 * c1 / ds) * (rhoe[I, nz + 1] - rhoe[I, nz - 1])
            if frame == 1:  # rho fixed above the bed: d_t|sigma = d_t|zeta + sigma h_t/h d_s
                e += s * ht / hh * rs
            elif frame == 2:  # advected: - u rho_x|sigma - omega rho_sigma (u >= 0: upwind)
                rx = (3.0 * r - 4.0 * rhoe[I - 1, j] + rhoe[I - 2, j]) / (2.0 * dx)
                om = omega(Q, he, dx, ds, I, j)
                if om > 0.0:  # upwind in sigma (first order): a centred term is unstable
                    rsu = (r - rhoe[I, j - 1]) / ds
                else:
                    rsu = (rhoe[I, j + 1] - r) / ds
                e -= U[I, j] * rx + om * rsu
            out_rho[i, j] = e


@nb.njit(cache=True, inline="always")
def _column_terms(hh, hx, hxx):
    """The sigma-independent parts of the column's coefficients (:func:`_column_coefficients`):
    (1/h^2, a^2, 2 a^2 - h_xx/h), a = h_x/h, computed once per column."""
    a = hx / hh
    return 1.0 / (hh * hh), a * a, 2.0 * a * a - hxx / hh


@nb.njit(cache=True, inline="always")
def _column_coefficients(inv_h2, a2, q, s):
    """(c2, c1) of the sigma part of the mapped Laplacian at sigma = s: c2 rho_ss + c1 rho_s,
    c2 = 1/h^2 + a^2 s^2, c1 = s (2 a^2 - h_xx/h), from :func:`_column_terms`."""
    return inv_h2 + a2 * s * s, s * q


@nb.njit(cache=True)
def implicit_apply(rho, hcol, hx, hxx, ds, beta, delta0, out):
    """Apply the implicit operator T: the sigma part of the mapped Laplacian and the static
    linearisation of the reaction.

    ``T rho_j = c2 (rho_{j+1} - 2 rho_j + rho_{j-1})/ds^2 + c1 (rho_{j+1} - rho_{j-1})/(2 ds)
    + (delta - 1)(rho_j - 1)``, rho_0 = 1, flat ghost ``rho_{nz+1} = rho_{nz-1}``.

    Args:
        rho: rho (nx, nz + 1).
        hcol: the depth (nx,).
        hx: h_x at the cells.
        hxx: h_xx at the cells.
        ds: the sigma spacing.
        beta: the slope coefficient beta of delta.
        delta0: delta on a flat surface.
        out: output, T rho (may alias rho).
    """
    nx, nzp = rho.shape
    nz = nzp - 1
    ids2 = 1.0 / (ds * ds)
    two_ds = 2.0 * ds
    for i in range(nx):
        dm1 = delta0 - beta * hx[i] - 1.0
        inv_h2, a2, q = _column_terms(hcol[i], hx[i], hxx[i])  # loaded once: out may alias
        out[i, 0] = 0.0
        for j in range(1, nzp):
            c2, c1 = _column_coefficients(inv_h2, a2, q, j * ds)
            above = rho[i, j + 1] if j < nz else rho[i, nz - 1]
            out[i, j] = c2 * (above - 2.0 * rho[i, j] + rho[i, j - 1]) * ids2 \
                + c1 * (above - rho[i, j - 1]) / two_ds + dm1 * (rho[i, j] - 1.0)


@nb.njit(cache=True, inline="always")
def _row(b, i, j, s, inv_h2, a2, q, dm1, gdt, ids2, two_ds):
    """(diag, rhs, lower, upper) of row j of column i of (I - gdt T) rho = b."""
    c2, c1 = _column_coefficients(inv_h2[i], a2[i], q[i], s)
    k2 = gdt * c2 * ids2
    k1 = gdt * c1 / two_ds
    return 1.0 + 2.0 * k2 - gdt * dm1[i], b[i, j] - gdt * dm1[i], -k2 + k1, -k2 - k1


@nb.njit(cache=True)
def implicit_solve(b, hcol, hx, hxx, ds, beta, delta0, gdt, out, work_c, work_d):
    """Solve ``(I - gdt T) rho = b`` per column by the Thomas algorithm.

    T is that of :func:`implicit_apply` (affine: its constant part moves to the right-hand
    side); ``out[:, 0] = 1``. The systems are diagonally dominant while
    ``gdt (delta - 1) < 1`` and ``|c1| dsigma <= 2 c2`` (the caller's step limit checks the
    first). The sweep runs over sigma outside and the columns inside, so that the
    independent recurrences vectorize.

    Args:
        b: the right-hand side (nx, nz + 1).
        hcol: the depth (nx,).
        hx: h_x at the cells.
        hxx: h_xx at the cells.
        ds: the sigma spacing.
        beta: the slope coefficient beta of delta.
        delta0: delta on a flat surface.
        gdt: the implicit stage's gamma dt.
        out: output, the solution.
        work_c: work array (nz + 1, nx).
        work_d: work array (nz + 1, nx).
    """
    nx, nzp = b.shape
    nz = nzp - 1
    ids2 = 1.0 / (ds * ds)
    two_ds = 2.0 * ds
    dm1, inv_h2, a2, q = np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx)
    for i in range(nx):
        dm1[i] = delta0 - beta * hx[i] - 1.0
        inv_h2[i], a2[i], q[i] = _column_terms(hcol[i], hx[i], hxx[i])
    for i in range(nx):  # row 1: rho_0 = 1 moves to the right-hand side
        diag, rhs, lower, upper = _row(b, i, 1, ds, inv_h2, a2, q, dm1, gdt, ids2, two_ds)
        rhs -= lower
        work_c[1, i] = upper / diag
        work_d[1, i] = rhs / diag
    for j in range(2, nzp):  # row j: lower rho_j-1, diag rho_j, upper rho_j+1
        s = j * ds
        for i in range(nx):
            diag, rhs, lower, upper = _row(b, i, j, s, inv_h2, a2, q, dm1, gdt, ids2, two_ds)
            if j == nz:  # flat ghost: rho_nz+1 = rho_nz-1 (j is fixed in this loop)
                lower += upper
                upper = 0.0
            denom = diag - lower * work_c[j - 1, i]
            work_c[j, i] = upper / denom
            work_d[j, i] = (rhs - lower * work_d[j - 1, i]) / denom
    for i in range(nx):
        out[i, nz] = work_d[nz, i]
        out[i, 0] = 1.0
    for j in range(nz - 1, 0, -1):
        for i in range(nx):
            out[i, j] = work_d[j, i] - work_c[j, i] * out[i, j + 1]


@nb.njit(cache=True)
def slopes(h, dx, h_in, periodic, hx, hxx):
    """h_x and h_xx at the cells, centred, with the ghost depths of :func:`extend`.

    Args:
        h: the depth (nx,).
        dx: the x spacing.
        h_in: the upstream depth (non-periodic).
        periodic: periodic in x.
        hx: output, h_x.
        hxx: output, h_xx.
    """
    nx = h.shape[0]
    for i in range(nx):
        if periodic:
            hm = h[(i - 1) % nx]
            hp = h[(i + 1) % nx]
        else:
            hm = h[i - 1] if i > 0 else h_in
            hp = h[i + 1] if i < nx - 1 else h[nx - 1]
        hx[i] = (hp - hm) / (2.0 * dx)
        hxx[i] = (hp - 2.0 * h[i] + hm) / (dx * dx)


@nb.njit(cache=True)
def advect_speed(he, m, alpha):
    """The characteristic speed of Eq. 13, the maximum over cells of dJ/dh = 3 alpha h^2 m.

    Args:
        he: the extended depth.
        m: the flux moments (:func:`face_fluxes`).
        alpha: the flux coefficient alpha of Eq. 13.

    Returns:
        The speed.
    """
    c = 0.0
    for i in range(G, he.shape[0] - G):
        v = 3.0 * alpha * he[i] * he[i] * abs(m[i])
        if v > c:
            c = v
    return c
