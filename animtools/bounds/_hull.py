"""Convex hulls of point sets (Parent, Appendix B.2.10 "Convex hull").

Two methods build the same hull:

* :func:`gift_wrap_hull` is the book's gift wrapping (B.2.10 steps 1-4,
  Figs. B.24 and B.25), extended as the text after step 4 asks: the points
  on each supporting plane form one convex polygon, wrapped in the plane
  the same way.  It is the reference method: O(n h), capped at
  :data:`GIFT_WRAP_WORK_LIMIT` (a few seconds, ~2,000 hull points).
* :func:`convex_hull` is the fast method for real meshes, vectorised with
  numpy.  It hulls the extreme points along 26 directions at once,
  discards the points inside that hull in one pass (and exact copies of
  a point), and inserts the rest with every ridge advancing at once
  (``_ridges``): the farthest point above each face first while the
  others ride along until the grown hull swallows them, then those left
  in a fixed pseudo-random order; the incremental hull of that order, in
  a few dozen numpy passes for a mesh of thousands of points.  When tens of thousands of
  points remain (a dense sphere), or the tolerance makes the incremental
  decisions contradict each other, a quickhull that inserts many
  independent points per pass builds it instead (``_quickhull``), in
  O(n log n) work and a few hundred passes even when every point is a
  vertex.

Both return a :class:`ConvexHull` of true planar polygons: coplanar
triangles are merged (:func:`merge_coplanar`), points on a face or an edge
are not vertices, and every face is strictly convex and listed
counter-clockwise seen from outside.  Planarity is judged with a tolerance
relative to the model's size (its bounding-box diagonal), so a scaled,
rotated or translated copy gives the same combinatorics.

Degenerate input gets a defined result: duplicates are ignored (a vertex
is the first occurrence of its coordinates), a single distinct point gives
``dimension`` 0, collinear points a segment (``dimension`` 1, two vertices,
no faces), coplanar points one flat polygon (``dimension`` 2, volume 0).
Empty input and NaN/inf raise :class:`~animtools.errors.InvalidInputError`.
Points degenerate just above the tolerance (a rotated lattice, float32
coordinates) cannot be resolved by rounding at that tolerance: the result
is checked, rebuilt at ten times the tolerance if it is inconsistent, and
reports the tolerance it used.

The work is split over private modules, each importing only ones before it:
``_grouped`` (run-length helpers), ``_hull_frame`` (argument checks, local
frame, extreme points, starting simplex, triangle planes), ``_hull_result``
(:class:`ConvexHull`, its assembly and consistency check), ``_faces``
(merging coplanar triangles, :func:`merge_coplanar`), ``_planar`` (2-D
hulls), ``_ridges``, ``_quickhull`` and ``_giftwrap`` (the builders); this
module runs them at escalating tolerances.
"""

from collections.abc import Callable

import numpy.typing as npt

from ..errors import DegenerateGeometryError
from ._faces import merge_coplanar
from ._giftwrap import GIFT_WRAP_WORK_LIMIT, _gift_wrap
from ._hull_frame import DEFAULT_TOLERANCE, _checked_points, _local_frame, _relative_tolerance
from ._hull_result import ConvexHull, _assemble, _consistent
from ._quickhull import _quickhull_3d

__all__ = [
    "DEFAULT_TOLERANCE",
    "GIFT_WRAP_WORK_LIMIT",
    "ConvexHull",
    "convex_hull",
    "gift_wrap_hull",
    "merge_coplanar",
]


def convex_hull(points: npt.ArrayLike, tolerance: float | None = None,
                progress: Callable[[int, int], object] | None = None) -> ConvexHull:
    """Convex hull of a point set, vectorised for meshes small and large.

    The fast counterpart of :func:`gift_wrap_hull` (B.2.10), with the same
    result.  The points farther than the tolerance outside the hull of the
    extreme points along 26 directions are found in one pass; only they
    are inserted, by the incremental hull with every ridge advancing at
    once or, when tens of thousands remain, by a quickhull that inserts
    many independent points per pass.  The result is checked (faces
    planar, edges convex); input degenerate just above the tolerance,
    where rounding cannot decide which faces a point sees, is rebuilt with
    the tolerance ten times larger (up to 1e-6), and the tolerance used is
    the result's ``tolerance``.

    Which points a face sees is decided at the finer of ``tolerance`` and
    :data:`DEFAULT_TOLERANCE`, and coplanar faces are then merged at
    ``tolerance`` (Qhull's post-merging): deciding visibility at a
    tolerance as large as a dense mesh's facet sag gives triangles that
    are not convex at all (a 250 x 125 UV sphere at 6.4e-5).  A mesh of
    a few thousand vertices takes a few dozen numpy passes (milliseconds);
    when every point is a hull vertex (a dense UV sphere) time is
    O(n log n), about 20 us per point at 250,000 points, and memory about
    1 kB per point (peak).

    Parameters
    ----------
    points : (n, 3) array_like
        The point cloud, n >= 1; NaN or inf raise InvalidInputError.
        Duplicates are ignored (a vertex is the first occurrence).
    tolerance : float, optional
        Relative to the bounding-box diagonal, in [0, 1); default
        :data:`DEFAULT_TOLERANCE`.  Points within it of the hull's surface
        are not vertices, and faces within it of coplanar are merged.
        Coordinates rounded from float32 (Blender meshes) need about 1e-6.
    progress : callable, optional
        Called every so often as ``progress(done, total)``, ``total`` the
        number of points and ``done`` non-decreasing up to it (it may start
        over if the hull is rebuilt at a larger tolerance); whatever it
        raises stops the work and propagates, and nothing is kept.

    Returns
    -------
    ConvexHull
        Planar, strictly convex faces; ``dimension`` below 3 for a point,
        a segment or a flat polygon.

    Raises
    ------
    InvalidInputError
        If ``points`` is empty, not (n, 3), or not finite, or
        ``tolerance`` is not in [0, 1).
    DegenerateGeometryError
        If no consistent hull exists up to a relative tolerance of 1e-6.

    Examples
    --------
    >>> from animtools import bounds
    >>> rng = np.random.default_rng(0)
    >>> cloud = rng.uniform(-1, 1, (1000, 3))
    >>> hull = bounds.convex_hull(cloud)
    >>> bool(np.all(hull.contains(cloud)))
    True
    >>> corners = bounds.convex_hull([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2], [0.5, 0.5, 0.5]])
    >>> corners.vertex_indices.tolist(), round(corners.volume, 6)
    ([0, 1, 2, 3], 1.333333)
    """
    return _escalating(points, tolerance, _quickhull_3d, progress, fine_build=True)


def gift_wrap_hull(points: npt.ArrayLike, tolerance: float | None = None) -> ConvexHull:
    """Convex hull of a point set by gift wrapping (Parent B.2.10, Fig. B.25).

    Steps 1-3 find a first face through the highest point, step 4 wraps a
    face across each unmatched edge.  As the text after step 4 asks, each
    face is the convex polygon of all points within the tolerance of its
    supporting plane, wrapped in that plane the same way (so the listing's
    failure with more than three coplanar points does not arise).  Coplanar
    input is wrapped in its plane alone ("similarly in two dimensions").
    The reference for :func:`convex_hull`: same vertices, same faces, same
    ``tolerance`` meaning (and the same escalation when the input is
    degenerate just above it).

    Parameters
    ----------
    points : (n, 3) array_like
        The point cloud, n >= 1; NaN or inf raise InvalidInputError.
    tolerance : float, optional
        Relative to the bounding-box diagonal, in [0, 1); default
        :data:`DEFAULT_TOLERANCE`.

    Returns
    -------
    ConvexHull
        The same hull :func:`convex_hull` gives.

    Raises
    ------
    InvalidInputError
        If ``points`` or ``tolerance`` is invalid, or the hull needs more
        than :data:`GIFT_WRAP_WORK_LIMIT` faces times points (O(n h): a few
        seconds, e.g. 2,000 points all on the hull); the message names
        :func:`convex_hull` instead of running for minutes.
    DegenerateGeometryError
        If no consistent hull exists up to a relative tolerance of 1e-6.

    Examples
    --------
    >>> import itertools
    >>> from animtools import bounds
    >>> cube = list(itertools.product((0.0, 1.0), repeat=3))
    >>> hull = bounds.gift_wrap_hull(cube + [[0.5, 0.5, 1.0]])
    >>> len(hull.vertices), sorted(len(face) for face in hull.faces)
    (8, [4, 4, 4, 4, 4, 4])
    >>> flat = bounds.gift_wrap_hull([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 0]])
    >>> flat.dimension, flat.normals[0].tolist(), round(flat.area, 6)
    (2, [0.0, 0.0, 1.0], 1.0)
    """
    return _escalating(points, tolerance, _gift_wrap)


# The largest tolerance (relative) that an escalation may reach.
_ESCALATION_LIMIT = 1e-6


def _escalating(points, tolerance, build, progress=None, fine_build=False):
    """Run ``build(array, frame)`` at the tolerance, or ten times more.

    Points degenerate just above the tolerance (a lattice rotated and
    translated, so it is no longer exactly flat) give faces so thin that
    rounding tilts their planes by more than the tolerance; no hull is then
    consistent at that tolerance.  The result is checked
    (:func:`_consistent`) and rebuilt with the tolerance ten times larger,
    up to 1e-6 of the model's size, before giving up with a
    DegenerateGeometryError.  Clean input passes at the first attempt.  A
    builder returns ``(hull, face groups)`` for this check, or a
    :class:`ConvexHull` that needs none (low-dimensional, or checked by the
    builder itself).  With ``fine_build`` the builder's visibility tolerance
    (``frame.build_eps``) starts at :data:`DEFAULT_TOLERANCE` and, while
    the result is inconsistent, grows a thousandfold at a time up to the
    requested tolerance before that one grows.  ``progress`` is passed on.
    """
    array = _checked_points(points)
    relative = _relative_tolerance(tolerance)
    frame = _local_frame(array, relative)
    if frame is None:
        return _assemble(array, frame, 0, [0], {})
    # A builder that decides visibility on its own tolerance (the
    # quickhull) starts at the rounding level and merges at the requested
    # one; if the fine build is inconsistent (degenerate input), it is
    # coarsened towards the requested tolerance before that is raised.
    if fine_build:
        frame = frame._replace(build_eps=frame.eps * min(1.0, DEFAULT_TOLERANCE / relative))
    while True:
        try:
            hull = build(array, frame) if progress is None else build(array, frame, progress)
            if isinstance(hull, ConvexHull):
                return hull                  # low-dimensional, or already checked
            hull, groups = hull
            if _consistent(hull, groups, frame):
                return hull
            failure = "its faces are not planar and convex within the tolerance"
        except DegenerateGeometryError as exc:
            failure = str(exc)
        if fine_build and frame.build_eps < frame.eps * (1 - 1e-9):
            frame = frame._replace(build_eps=min(frame.eps, frame.build_eps * 1000))
            continue
        relative *= 10
        if relative > max(_ESCALATION_LIMIT, 10 * _relative_tolerance(tolerance)) * (1 + 1e-9):
            raise DegenerateGeometryError(
                f"no consistent convex hull up to a relative tolerance of {relative / 10:g}: {failure}")
        frame = frame._replace(eps=frame.eps * 10, tol_abs=frame.tol_abs * 10,
                               build_eps=frame.eps * 10 if fine_build else None)
