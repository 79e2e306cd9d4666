"""Keeping the periodic triangulation Delaunay after the centres move: Lawson edge flips.

An edge shared by triangles ``t = (a, b, c)`` and ``t' = (d, c, b)`` is locally Delaunay
when ``d`` lies outside the circumcircle of ``t``: with the corners relative to ``d``,

    incircle = |a|^2 (b x c) + |b|^2 (c x a) + |c|^2 (a x b)  <=  0.

If every edge is locally Delaunay and every triangle is counter-clockwise, the
triangulation is the Delaunay triangulation (Lawson's theorem; on the torus too, since
the covering degree of a counter-clockwise triangulation of the box is one). An edge that
fails is flipped: ``(a, b, c), (d, c, b)`` become ``(a, b, d), (a, d, c)``, and the two new
triangles are tested again, until no edge fails.

A flip is done only when ``incircle > INCIRCLE_TOLERANCE * (|a|^2 + |b|^2 + |c|^2)^2``:
four centres that are cocircular to rounding error are left as they are (their Voronoi
edge has zero length, so the energy does not depend on which diagonal is kept), which
also stops two flips from undoing each other forever.

:func:`repair` returns -1 when the flips cannot repair the triangulation -- a triangle
is inverted (a centre moved across the opposite edge of one of its triangles) and no flip
of its edges makes both new triangles counter-clockwise (:func:`untangle`), a Lawson flip
would make an inverted triangle, or the flips do not end -- and the caller rebuilds it
from scratch.
"""

from __future__ import annotations

import numba as nb

from .geometry import circumcentres, nxt, prv, triangle_circumcentre

INCIRCLE_TOLERANCE = 1e-12
"""Relative size of an in-circle determinant below which an edge is not flipped."""
CLEARLY_OUTSIDE = 1e-6
"""A point farther from the circumcentre than ``(1 + this)`` times the radius (squared)
is outside without the determinant."""
MAX_FLIPS_PER_TRIANGLE = 10
"""A repair that needs more flips than this times the number of triangles is given up."""
UNTANGLE_SWEEPS = 4
"""Sweeps over the triangles in which inverted ones are flipped before giving up."""


@nb.njit(cache=True, inline="always")
def _opposite(points, box, mesh, t, k):
    """Position of the corner of ``t``'s neighbour across edge ``k``, in ``t``'s frame."""
    corners, shifts, nbr, mir = mesh.corners, mesh.shifts, mesh.neighbors, mesh.mirror
    t2 = nbr[t, k]
    m = mir[t, k]
    k1 = nxt(k)
    m2 = prv(m)  # the same point as corner k1 of t
    d = corners[t2, m]
    sx = shifts[t2, m, 0] + shifts[t, k1, 0] - shifts[t2, m2, 0]
    sy = shifts[t2, m, 1] + shifts[t, k1, 1] - shifts[t2, m2, 1]
    return points[d, 0] + sx * box[0], points[d, 1] + sy * box[1], sx, sy


@nb.njit(cache=True, inline="always")
def needs_flip(points, box, mesh, rel, t, k):
    """Whether the neighbour's far corner across edge ``k`` lies inside ``t``'s circle.
    The circumcentre in ``rel`` rules out the clear cases; the determinant decides."""
    corners, shifts = mesh.corners, mesh.shifts
    dx, dy, _, _ = _opposite(points, box, mesh, t, k)
    i, j, m = corners[t, 0], corners[t, 1], corners[t, 2]
    ux, uy = rel[t, 0, 0], rel[t, 0, 1]
    ex = dx - points[i, 0] - ux
    ey = dy - points[i, 1] - uy
    if ex * ex + ey * ey > (1.0 + CLEARLY_OUTSIDE) * (ux * ux + uy * uy):
        return False
    ax = points[i, 0] - dx
    ay = points[i, 1] - dy
    bx = points[j, 0] + shifts[t, 1, 0] * box[0] - dx
    by = points[j, 1] + shifts[t, 1, 1] * box[1] - dy
    cx = points[m, 0] + shifts[t, 2, 0] * box[0] - dx
    cy = points[m, 1] + shifts[t, 2, 1] * box[1] - dy
    a2 = ax * ax + ay * ay
    b2 = bx * bx + by * by
    c2 = cx * cx + cy * cy
    det = a2 * (bx * cy - cx * by) + b2 * (cx * ay - ax * cy) + c2 * (ax * by - bx * ay)
    scale = a2 + b2 + c2
    return det > INCIRCLE_TOLERANCE * scale * scale


@nb.njit(cache=True, inline="always")
def _relink(mesh, outer, outer_corner, t, k):
    """Point the outer triangle's side back at corner ``k`` of ``t``."""
    mesh.neighbors[t, k] = outer
    mesh.mirror[t, k] = outer_corner
    mesh.neighbors[outer, outer_corner] = t
    mesh.mirror[outer, outer_corner] = k


@nb.njit(cache=True)
def flip(points, box, mesh, t, k, rel):
    """Flip the edge opposite corner ``k`` of ``t``; the new triangles keep the ids ``t``
    and its neighbour. Returns False (and changes nothing) when the flip would make a
    triangle that is not counter-clockwise or the neighbourhood is too small."""
    corners, shifts, nbr, mir = mesh.corners, mesh.shifts, mesh.neighbors, mesh.mirror
    t2 = nbr[t, k]
    m = mir[t, k]
    k1, k2 = nxt(k), prv(k)
    m1, m2 = nxt(m), prv(m)
    n_ab, c_ab = nbr[t, k2], mir[t, k2]
    n_ca, c_ca = nbr[t, k1], mir[t, k1]
    n_bd, c_bd = nbr[t2, m1], mir[t2, m1]
    n_dc, c_dc = nbr[t2, m2], mir[t2, m2]
    if t2 == t or n_ab == t2 or n_ca == t2 or n_bd == t or n_dc == t:
        return False
    a, b, c = corners[t, k], corners[t, k1], corners[t, k2]
    d = corners[t2, m]
    _, _, dsx, dsy = _opposite(points, box, mesh, t, k)
    sax, say = shifts[t, k, 0], shifts[t, k, 1]
    sbx, sby = shifts[t, k1, 0] - sax, shifts[t, k1, 1] - say
    scx, scy = shifts[t, k2, 0] - sax, shifts[t, k2, 1] - say
    dsx -= sax
    dsy -= say
    # the new triangles must both be counter-clockwise: (a, b, d) and (a, d, c), with
    # the arithmetic of triangle_circumcentre (a at shift 0, the others relative to it)
    ax, ay = points[a, 0], points[a, 1]
    bx = points[b, 0] + sbx * box[0] - ax
    by = points[b, 1] + sby * box[1] - ay
    cx = points[c, 0] + scx * box[0] - ax
    cy = points[c, 1] + scy * box[1] - ay
    dx = points[d, 0] + dsx * box[0] - ax
    dy = points[d, 1] + dsy * box[1] - ay
    if not (bx * dy - by * dx > 0.0 and dx * cy - dy * cx > 0.0):
        return False
    corners[t, 0], corners[t, 1], corners[t, 2] = a, b, d
    corners[t2, 0], corners[t2, 1], corners[t2, 2] = a, d, c
    shifts[t, 0, 0], shifts[t, 0, 1] = 0, 0
    shifts[t, 1, 0], shifts[t, 1, 1] = sbx, sby
    shifts[t, 2, 0], shifts[t, 2, 1] = dsx, dsy
    shifts[t2, 0, 0], shifts[t2, 0, 1] = 0, 0
    shifts[t2, 1, 0], shifts[t2, 1, 1] = dsx, dsy
    shifts[t2, 2, 0], shifts[t2, 2, 1] = scx, scy
    # t = (a, b, d): opposite a is b-d, opposite b is d-a (t2), opposite d is a-b
    _relink(mesh, n_bd, c_bd, t, 0)
    nbr[t, 1], mir[t, 1] = t2, 2
    _relink(mesh, n_ab, c_ab, t, 2)
    # t2 = (a, d, c): opposite a is d-c, opposite d is c-a, opposite c is a-d (t)
    _relink(mesh, n_dc, c_dc, t2, 0)
    _relink(mesh, n_ca, c_ca, t2, 1)
    nbr[t2, 2], mir[t2, 2] = t, 1
    inc = mesh.incident
    inc[a], inc[b], inc[c], inc[d] = t, t, t2, t
    triangle_circumcentre(points, box, mesh, t, rel)
    triangle_circumcentre(points, box, mesh, t2, rel)
    return True


@nb.njit(cache=True, inline="always")
def _orientation(points, box, mesh, t):
    """Twice the signed area of triangle ``t`` (> 0: counter-clockwise)."""
    corners, shifts = mesh.corners, mesh.shifts
    i0, i1, i2 = corners[t, 0], corners[t, 1], corners[t, 2]
    bx = points[i1, 0] + shifts[t, 1, 0] * box[0] - points[i0, 0]
    by = points[i1, 1] + shifts[t, 1, 1] * box[1] - points[i0, 1]
    cx = points[i2, 0] + shifts[t, 2, 0] * box[0] - points[i0, 0]
    cy = points[i2, 1] + shifts[t, 2, 1] * box[1] - points[i0, 1]
    return bx * cy - by * cx


@nb.njit(cache=True)
def untangle(points, box, mesh, rel, first):
    """Flip an edge of every inverted triangle (from index ``first`` on) whose flip
    leaves both new triangles counter-clockwise -- for a centre that crossed the opposite
    edge into the neighbour, the flip of that edge -- in up to ``UNTANGLE_SWEEPS`` sweeps.
    Returns the number of flips, or -1 when an inverted triangle is left."""
    flips = 0
    for _ in range(UNTANGLE_SWEEPS):
        left = 0
        for t in range(first, mesh.corners.shape[0]):
            if _orientation(points, box, mesh, t) > 0.0:
                continue
            for k in range(3):
                if flip(points, box, mesh, t, k, rel):
                    flips += 1
                    break
            else:
                left += 1
        if left == 0:
            return flips
        first = 0
    return -1


@nb.njit(cache=True)
def repair(points, box, mesh, rel, stack):
    """Recompute the circumcentres and flip edges until the triangulation is Delaunay.
    Returns the number of flips, or -1 when it cannot be repaired by flips (see the module
    docstring); ``rel`` then holds the circumcentres of the repaired triangulation."""
    flips = 0
    bad = circumcentres(points, box, mesh, rel)
    if bad >= 0:
        flips = untangle(points, box, mesh, rel, bad)
        if flips < 0:
            return -1
    nt = mesh.corners.shape[0]
    max_flips = MAX_FLIPS_PER_TRIANGLE * nt
    for t0 in range(nt):
        # edges towards lower triangles were tested from there (or after their last flip)
        for k in range(3):
            if mesh.neighbors[t0, k] > t0 and needs_flip(points, box, mesh, rel, t0, k):
                if not flip(points, box, mesh, t0, k, rel):
                    return -1
                flips += 1
                stack[0] = t0
                stack[1] = mesh.neighbors[t0, 1]
                top = 2
                while top > 0:
                    top -= 1
                    t = stack[top]
                    for j in range(3):
                        if needs_flip(points, box, mesh, rel, t, j):
                            if not flip(points, box, mesh, t, j, rel):
                                return -1
                            flips += 1
                            if flips > max_flips or top + 2 > stack.shape[0]:
                                return -1
                            stack[top] = t
                            stack[top + 1] = mesh.neighbors[t, 1]
                            top += 2
                            break
                break
    return flips
