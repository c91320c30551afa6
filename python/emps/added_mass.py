"""The added mass of a block on the bed of a tank, from potential flow: a reference for the
acceleration of a block set in motion under water, computed independently of the particle method.

A body started impulsively from rest in still water sets the water into the potential flow
∇²φ = 0 with ∂φ/∂n = U·n on the body, ∂φ/∂n = 0 on the walls and the bed, and φ = 0 on the free
surface (its impulsive pressure −ρφ vanishes there). The water's kinetic energy ½ ρ ∫|∇φ|² dA is
½ m_a U², which defines the added mass m_a (per unit width in 2-D; Newman 1977, *Marine
Hydrodynamics*, section 4.13; Brennen 1982, *A review of added mass and fluid inertial forces*,
Naval Civil Engineering Laboratory CR 82.010). The block's acceleration along the bed under a net
force F is then F / (M + m_a).

Solved here by finite volumes on a square grid: each water cell's fluxes through its faces sum to
zero, a face on the body carries the body's normal velocity, a face on the free surface the value
φ = 0 half a cell out; the linear system is symmetric positive definite and solved by conjugate
gradients. With U = 1 m/s the discrete energy φᵀAφ equals φᵀb, so m_a = ρ φᵀb.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def added_mass(
    tank_length: float,
    surface: Callable[[np.ndarray], np.ndarray],
    block: tuple[float, float, float, float],
    density: float = 1000.0,
    cell: float = 1.0e-3,
    tolerance: float = 1.0e-10,
) -> float:
    """Added mass, kg per metre of width, of the rectangle `block` = (x_left, x_right, y_bottom,
    y_top), m, moving along x in a tank of water over the bed y = 0 between walls at x = 0 and
    `tank_length`, under the free surface y = `surface(x)`; `cell` is the grid's spacing, m.
    A block with y_bottom = 0 rests on the bed; its edges are rounded to the grid."""
    nx = round(tank_length / cell)
    x = (np.arange(nx) + 0.5) * cell
    top = surface(x)
    ny = int(np.ceil(top.max() / cell)) + 1
    y = (np.arange(ny) + 0.5) * cell
    xl, xr, yb, yt = (round(v / cell) for v in block)
    solid = np.zeros((nx, ny), bool)
    solid[xl:xr, yb:yt] = True
    water = (y[None, :] < top[:, None]) & ~solid
    air = (y[None, :] >= top[:, None]) & ~solid

    def shifted(a: np.ndarray, di: int, dj: int, fill: bool) -> np.ndarray:
        """a at the neighbour (i + di, j + dj); `fill` beyond the grid."""
        out = np.full_like(a, fill)
        src = a[max(di, 0) : nx + min(di, 0), max(dj, 0) : ny + min(dj, 0)]
        out[max(-di, 0) : nx + min(-di, 0), max(-dj, 0) : ny + min(-dj, 0)] = src
        return out

    steps = ((1, 0), (-1, 0), (0, 1), (0, -1))
    links = [water & shifted(water, di, dj, False) for di, dj in steps]
    diagonal = sum(link.astype(float) for link in links)
    diagonal += 2.0 * sum((water & shifted(air, di, dj, False)).astype(float) for di, dj in steps)
    # The body's faces: a water cell left of it sends ∂φ/∂x = U = 1 out through its right face,
    # one right of it −1 through its left face; top and bottom faces carry U·n = 0.
    rhs = cell * ((water & shifted(solid, 1, 0, False)).astype(float) - (water & shifted(solid, -1, 0, False)).astype(float))
    if not (diagonal[water] > 0).all():
        raise ValueError("a water cell with no neighbour: the grid is too coarse for the block's gaps")

    def apply(phi: np.ndarray) -> np.ndarray:
        out = diagonal * phi
        for (di, dj), link in zip(steps, links):
            out -= np.where(link, shifted(phi, di, dj, False), 0.0)
        return np.where(water, out, 0.0)

    phi = np.zeros((nx, ny))
    r = rhs.copy()
    z = np.where(water, r / np.where(water, diagonal, 1.0), 0.0)
    p = z.copy()
    rz = float((r * z).sum())
    scale = float(np.sqrt((rhs * rhs).sum()))
    for _ in range(20 * (nx + ny)):
        ap = apply(p)
        alpha = rz / float((p * ap).sum())
        phi += alpha * p
        r -= alpha * ap
        if float(np.sqrt((r * r).sum())) < tolerance * scale:
            return density * float((phi * rhs).sum())
        z = np.where(water, r / np.where(water, diagonal, 1.0), 0.0)
        rz, rz_old = float((r * z).sum()), rz
        p = z + (rz / rz_old) * p
    raise RuntimeError("the potential flow's conjugate gradients did not converge")
