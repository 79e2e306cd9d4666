"""Voronoi cells from the Delaunay triangulation: circumcentres, areas and perimeters.

The Voronoi vertex ``h_t`` of triangle ``t`` with corners ``r_0, r_1, r_2`` (counter-
clockwise, images included) is its circumcentre. With ``b = r_1 - r_0``, ``c = r_2 - r_0``
and ``D = 2 (b_x c_y - b_y c_x)`` (four times the triangle's area, > 0):

    h_t - r_0 = u = ( (c_y |b|^2 - b_y |c|^2) / D,  (b_x |c|^2 - c_x |b|^2) / D ).

The kernels keep ``rel[t, k] = h_t - r_k`` (the Voronoi vertex seen from each corner), so
nothing downstream needs a position or an image shift.

The Delaunay half-edge ``(t, k)`` runs from corner ``k + 1`` (point ``p``) to corner
``k + 2`` (point ``q``) of ``t``; the triangle before ``t`` around ``p`` (clockwise) is its
neighbour ``t' = neighbors[t, k]``, in which ``p`` is corner ``mirror[t, k] + 2``. So the
half-edge gives cell ``p`` the polygon edge ``h_t' -> h_t`` (counter-clockwise around
``p``), the Voronoi edge between the cells ``p`` and ``q``, and

    A_p = sum 1/2 (a x b),   P_p = sum |b - a|,   a = h_t' - r_p,  b = h_t - r_p

over the half-edges that start at ``p``. Units: lengths in sqrt(<A0>).
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def nxt(k):
    """The corner after ``k`` (0, 1, 2) counter-clockwise (cheaper than ``% 3``)."""
    return k + 1 if k < 2 else 0


@nb.njit(cache=True, inline="always")
def prv(k):
    """The corner before ``k``."""
    return k - 1 if k > 0 else 2


@nb.njit(cache=True, inline="always")
def triangle_circumcentre(points, box, mesh, t, rel):
    """Write ``rel[t, k] = h_t - r_k`` for the three corners of ``t``; returns ``D``
    (four times the signed area: not > 0 means an inverted or flat triangle)."""
    corners, shifts = mesh.corners, mesh.shifts
    i0, i1, i2 = corners[t, 0], corners[t, 1], corners[t, 2]
    x0, y0 = points[i0, 0], points[i0, 1]
    bx = points[i1, 0] + shifts[t, 1, 0] * box[0] - x0
    by = points[i1, 1] + shifts[t, 1, 1] * box[1] - y0
    cx = points[i2, 0] + shifts[t, 2, 0] * box[0] - x0
    cy = points[i2, 1] + shifts[t, 2, 1] * box[1] - y0
    d = 2.0 * (bx * cy - by * cx)
    b2 = bx * bx + by * by
    c2 = cx * cx + cy * cy
    ux = (cy * b2 - by * c2) / d
    uy = (bx * c2 - cx * b2) / d
    rel[t, 0, 0] = ux
    rel[t, 0, 1] = uy
    rel[t, 1, 0] = ux - bx
    rel[t, 1, 1] = uy - by
    rel[t, 2, 0] = ux - cx
    rel[t, 2, 1] = uy - cy
    return d


@nb.njit(cache=True)
def circumcentres(points, box, mesh, rel):
    """Fill ``rel`` (T, 3, 2) for every triangle; returns the first triangle that is not
    counter-clockwise (the triangulation is no longer valid), else -1."""
    bad = -1
    for t in range(mesh.corners.shape[0]):
        d = triangle_circumcentre(points, box, mesh, t, rel)
        if not d > 0.0 and bad < 0:
            bad = t
    return bad


@nb.njit(cache=True)
def areas_perimeters(mesh, rel, area, perim):
    """Overwrite ``area`` and ``perim`` (N,) with each Voronoi cell's area and perimeter."""
    corners, nbr, mir = mesh.corners, mesh.neighbors, mesh.mirror
    area[:] = 0.0
    perim[:] = 0.0
    for t in range(corners.shape[0]):
        for k in range(3):
            k1 = nxt(k)
            p = corners[t, k1]
            t2 = nbr[t, k]
            j = prv(mir[t, k])
            ax, ay = rel[t2, j, 0], rel[t2, j, 1]
            bx, by = rel[t, k1, 0], rel[t, k1, 1]
            area[p] += 0.5 * (ax * by - ay * bx)
            perim[p] += np.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
