"""Benchmarks: our code and a named anchor timed side by side in one run.

    python scripts/bench.py [--repeat N] [--scale F] [case ...]

Run it in a test environment (``.venv/bpy-5.0/bin/python scripts/bench.py``):
the anchors are numpy, scipy and, where the bpy module is present, the
mathutils loop a Blender user would otherwise write.  Each case runs the two
sides alternately, ``--repeat`` rounds (a slow anchor stops after
ANCHOR_SECONDS), and prints the best time of each, their ratio (anchor time /
our time: above 1 means we are faster) and the largest difference between the results,
so a fast wrong answer cannot pass unnoticed.  ``--scale`` shrinks or grows
every problem size.  Timings are never asserted in tests; they live here.

    python scripts/bench.py --scaling [PNG]

times the headline case of each capability (HEADLINES) at sizes over three
decades, prints the exponent of a power law fitted to each curve (time ~
size^k) and draws them all, ours beside the anchor, in one log-log plot
(default docs/scaling.png; needs matplotlib, pinned in the 5.0 environment).
"""

import argparse
import functools
import json
import sys
import time
import typing
from pathlib import Path

import numpy as np

CHECKOUT = Path(__file__).resolve().parent.parent
DEFAULT_SCALING_PLOT = CHECKOUT / "docs" / "scaling.png"
sys.path.insert(0, str(CHECKOUT))

from animtools import curves, maths  # noqa: E402

from animtools.maths import quaternions

CASES = {}
ANCHOR_SECONDS = 3.0


def case(name, anchor):
    """Register ``function(size_scale) -> (ours, theirs, compare)`` under ``name``."""

    def register(function):
        CASES[name] = (anchor, function)
        return function

    return register


def mathutils_or_none():
    """mathutils, which in the bpy module arrives with ``import bpy``."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import blender_session

    blender_session.isolate_user_resources()
    try:
        import bpy  # noqa: F401
        import mathutils
    except ImportError:
        return None
    return mathutils


def random_transforms(count, rng):
    """Object-like 4x4 matrices: rotation times scale, plus a translation."""
    from scipy.spatial.transform import Rotation

    m = np.zeros((count, 4, 4))
    m[:, :3, :3] = Rotation.random(count, random_state=rng.integers(2**31)).as_matrix() * rng.uniform(0.5, 2.0, (count, 1, 3))
    m[:, :3, 3] = rng.normal(size=(count, 3))
    m[:, 3, 3] = 1.0
    return m


def largest_difference(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


@case("inverse of 4x4 matrices", "numpy.linalg.inv")
def bench_inverse(scale):
    m = random_transforms(int(1_000_000 * scale), np.random.default_rng(1))
    return (lambda: maths.inverse(m)), (lambda: np.linalg.inv(m)), largest_difference


@case("determinant of 4x4 matrices", "numpy.linalg.det")
def bench_determinant(scale):
    m = random_transforms(int(1_000_000 * scale), np.random.default_rng(2))
    return (lambda: maths.determinant(m)), (lambda: np.linalg.det(m)), largest_difference


@case("quaternion to matrix", "scipy Rotation.as_matrix")
def bench_quaternion_to_matrix(scale):
    from scipy.spatial.transform import Rotation

    q = quaternions.normalize(np.random.default_rng(3).normal(size=(int(1_000_000 * scale), 4)))
    xyzw = np.roll(q, -1, axis=-1)
    return (lambda: quaternions.to_matrix(q)), (lambda: Rotation.from_quat(xyzw).as_matrix()), largest_difference


@case("matrix to quaternion", "scipy Rotation.from_matrix")
def bench_matrix_to_quaternion(scale):
    from scipy.spatial.transform import Rotation

    m = Rotation.random(int(1_000_000 * scale), random_state=4).as_matrix()

    def compare(ours, theirs):
        return largest_difference(quaternions.canonical(ours), quaternions.canonical(np.roll(theirs, 1, axis=-1)))

    return (lambda: quaternions.from_matrix(m)), (lambda: Rotation.from_matrix(m).as_quat()), compare


@case("rotate vectors by quaternions", "scipy Rotation.from_quat + apply")
def bench_rotate(scale):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(5)
    count = int(1_000_000 * scale)
    q = rng.normal(size=(count, 4))
    xyzw = np.roll(q, -1, axis=-1)
    v = rng.normal(size=(count, 3))
    # Both sides start from raw (unnormalised) quaternions.
    return (lambda: quaternions.rotate_vectors(q, v)), (lambda: Rotation.from_quat(xyzw).apply(v)), largest_difference


@case("slerp between two keys", "scipy Slerp")
def bench_slerp(scale):
    from scipy.spatial.transform import Rotation, Slerp

    rng = np.random.default_rng(6)
    keys = quaternions.normalize(rng.normal(size=(2, 4)))
    t = rng.uniform(size=int(1_000_000 * scale))
    spline = Slerp([0.0, 1.0], Rotation.from_quat(np.roll(keys, -1, axis=-1)))

    def compare(ours, theirs):
        return largest_difference(quaternions.canonical(ours), quaternions.canonical(np.roll(theirs, 1, axis=-1)))

    return (lambda: quaternions.slerp(keys[0], keys[1], t)), (lambda: spline(t).as_quat()), compare


@case("closest points between lines", "mathutils.geometry.intersect_line_line loop")
def bench_closest_points(scale):
    mathutils = mathutils_or_none()
    if mathutils is None:
        return None
    rng = np.random.default_rng(7)
    count = int(200_000 * scale)
    a, v, b, w = (rng.normal(size=(count, 3)) for _ in range(4))

    def theirs():
        intersect = mathutils.geometry.intersect_line_line
        Vector = mathutils.Vector
        return np.array([
            (lambda p1, p2: (p2 - p1).length)(*intersect(Vector(p), Vector(p + d), Vector(q), Vector(q + e)))
            for p, d, q, e in zip(a.tolist(), v, b.tolist(), w)
        ])

    def ours():
        return maths.closest_points_between_lines(a, v, b, w).distance

    # The distance is well conditioned even for nearly parallel lines, whose
    # closest points mathutils (float32) places far from ours.
    return ours, theirs, largest_difference


def extension_module(name):
    """A module of the enabled extension (bpy module only), or None without bpy."""
    import importlib

    if mathutils_or_none() is None:
        return None
    import blender_session

    return importlib.import_module(f"{blender_session.enable_extension()}.{name}")


def tcb_keys(count, seed):
    rng = np.random.default_rng(seed)
    times = np.arange(count, dtype=np.float64) * 4.0
    values = np.cumsum(rng.normal(size=count))
    parameters = rng.uniform(-1, 1, (3, count))
    parameters[:, [0, -1]] = 0.0  # end keys take no TCB in either library
    return times, values, parameters


@case("TCB curve, 1000 keys, 1M samples", "splines 0.3.3 KochanekBartels")
def bench_tcb_evaluation(scale):
    try:
        import splines as splines_package
    except ImportError:
        return None
    times, values, parameters = tcb_keys(1000, 8)
    samples = np.linspace(times[0], times[-1], int(1_000_000 * scale))

    def ours():
        return curves.kochanek_bartels(times, values, *parameters).evaluate(samples)

    def theirs():
        curve = splines_package.KochanekBartels(values, times, tcb=parameters.T[1:-1], endconditions="natural")
        return curve.evaluate(samples)

    return ours, theirs, largest_difference


@case("quaternion TCB, 100 keys, 100k samples", "splines 0.3.3 quaternion KochanekBartels")
def bench_quaternion_tcb(scale):
    try:
        import splines.quaternion as package
    except ImportError:
        return None
    rng = np.random.default_rng(10)
    count = 100
    keys = quaternions.normalize(rng.normal(size=(count, 4)))
    for i in range(1, count):
        keys[i] = quaternions.hemisphere_of(keys[i], keys[i - 1])
    times = np.arange(count, dtype=np.float64)
    parameters = rng.uniform(-1, 1, (count, 3))
    parameters[[0, -1]] = 0.0
    # Compare away from the ends, whose end conditions differ between the two.
    samples = np.linspace(1.0, count - 2.0, int(100_000 * scale))

    def ours():
        return curves.QuaternionTCB(times, keys, *parameters.T, rule="unadjusted").evaluate(samples)

    def theirs():
        curve = package.KochanekBartels([package.UnitQuaternion.from_unit_xyzw(np.roll(k, -1)) for k in keys],
                                        times, tcb=parameters[1:-1], endconditions="natural")
        return np.array([q.wxyz for q in curve.evaluate(samples)])

    def compare(a, b):
        return largest_difference(quaternions.canonical(a), quaternions.canonical(b))

    return ours, theirs, compare


@functools.lru_cache(maxsize=None)
def hull_clouds():
    """The random clouds the hull benchmarks use: uniform in a cube and on a sphere."""
    rng = np.random.default_rng(11)
    sphere = rng.normal(size=(100_000, 3))
    sphere /= np.linalg.norm(sphere, axis=1, keepdims=True)
    return {"cube": rng.uniform(-1, 1, (1_000_000, 3)), "sphere": sphere}


def compare_vertex_sets(ours, theirs):
    """0 when the hulls have exactly the same vertices (by input index), else the count that differ."""
    return float(len(set(ours.vertex_indices.tolist()) ^ set(theirs.tolist())))


def hull_case(cloud):
    def setup(scale):
        from scipy.spatial import ConvexHull as Qhull

        from animtools import bounds

        cloud_points = hull_clouds()[cloud]
        points = cloud_points[: int(len(cloud_points) * scale)]
        return (lambda: bounds.convex_hull(points)), (lambda: Qhull(points).vertices), compare_vertex_sets
    return setup


case("convex hull, 1e6 points in a cube", "scipy Qhull (vertex-set diff)")(hull_case("cube"))
case("convex hull, 1e5 points on a sphere", "scipy Qhull (vertex-set diff)")(hull_case("sphere"))


def scan_stand_in(count=50_000, seed=0):
    """A bunny-like scan (the Stanford bunny is not bundled): a closed surface of ``count`` points.

    Fibonacci-sphere directions pushed out by smooth bumps and dents (a sum
    of 24 plane waves over the direction) and 0.2 % scanner noise, scaled
    to a bunny's size, moved off the origin and rounded to float32 like a
    PLY file's coordinates.
    """
    i = np.arange(count) + 0.5
    z = 1 - 2 * i / count
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5 ** 0.5) * i
    directions = np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
    rng = np.random.default_rng(seed)
    waves = rng.normal(size=(24, 3))
    waves *= (rng.uniform(1.0, 5.0, 24) / np.linalg.norm(waves, axis=1))[:, None]
    phases = rng.uniform(0, 2 * np.pi, 24)
    weights = rng.normal(size=24) / np.sqrt(24) * 0.25
    radius = 1.0 + np.sin(directions @ waves.T + phases) @ weights + 0.002 * rng.normal(size=count)
    points = directions * radius[:, None] * np.array([0.08, 0.075, 0.065]) + np.array([-0.02, 0.11, 0.0])
    return points.astype(np.float32).astype(np.float64)


def low_poly_head(segments=26, rings=15):
    """A game-style head mesh in numpy: a UV sphere with bumps and a dent, subdivided once, float32.

    26 x 15 gives 1,406 vertices of which Qhull keeps 176 (Suzanne keeps 66
    of 507): most vertices lie inside the hull or on its flat parts.
    """
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    grid = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    radius = 1.0 + 0.3 * np.sin(3 * p) * np.sin(2 * t) - 0.2 * np.exp(-((p - 1.0) ** 2 + (t - 1.2) ** 2) * 8)
    body = grid * radius[..., None]
    around = np.roll(body, -1, axis=1)
    below = body[1:]
    points = [body.reshape(-1, 3), ((body + around) / 2).reshape(-1, 3), ((body[:-1] + below) / 2).reshape(-1, 3),
              ((body[:-1] + around[:-1] + below + np.roll(below, -1, axis=1)) / 4).reshape(-1, 3),
              [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]]
    return np.vstack(points).astype(np.float32).astype(np.float64)


def qhull_against(points, compare=compare_vertex_sets):
    """convex_hull beside scipy's Qhull on ``points``, compared by vertex indices."""
    from scipy.spatial import ConvexHull as Qhull

    from animtools import bounds

    return (lambda: bounds.convex_hull(points)), (lambda: Qhull(points).vertices), compare


@case("convex hull, 50k-point scan stand-in", "scipy Qhull (vertex-set diff)")
def bench_hull_scan(scale):
    return qhull_against(scan_stand_in(int(50_000 * scale)))


@case("convex hull, 1.4k-vertex low-poly head", "scipy Qhull (vertex-set diff)")
def bench_hull_head(scale):
    return qhull_against(low_poly_head(max(int(26 * scale ** 0.5), 6), max(int(15 * scale ** 0.5), 4)))


@case("convex hull, Suzanne subdivided once", "scipy Qhull (vertex-set diff)")
def bench_hull_suzanne(scale):
    if mathutils_or_none() is None:
        return None
    return qhull_against(suzanne(subdivisions=1))


@case("convex hull, 5k nearly coplanar points", "scipy Qhull (vertex-set diff)")
def bench_hull_nearly_coplanar(scale):
    rng = np.random.default_rng(2)
    count = int(5_000 * scale)
    # A unit square 1e-6 thick, turned and moved off the origin.
    flat = np.column_stack([rng.uniform(-1, 1, (count, 2)), 1e-6 * rng.uniform(-1, 1, count)])
    turn, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return qhull_against(flat @ turn.T + np.array([0.3, -2.0, 1.0]))


@case("convex hull, 50k points, 5 copies each", "scipy Qhull (vertex-coordinate diff)")
def bench_hull_duplicated(scale):
    rng = np.random.default_rng(3)
    count = max(int(10_000 * scale), 8)
    distinct = rng.normal(size=(count, 3))
    distinct /= np.linalg.norm(distinct, axis=1)[:, None]
    distinct[: count // 2] *= rng.random((count // 2, 1)) ** (1 / 3)   # half a ball, half its sphere
    points = np.repeat(distinct, 5, axis=0)[rng.permutation(5 * count)]

    def compare(ours, theirs):
        # Qhull keeps any copy of a point; ours is the first: compare coordinates.
        return float(len(set(map(tuple, points[ours.vertex_indices])) ^ set(map(tuple, points[theirs]))))

    return qhull_against(points, compare)


@case("convex hull, 8k-vertex mesh", "target Qhull's time + 5 ms")
def bench_hull_mesh_target(scale):
    from scipy.spatial import ConvexHull as Qhull

    from animtools import bounds

    points = low_poly_head(max(int(60 * scale ** 0.5), 6), max(int(35 * scale ** 0.5), 4))
    qhull_seconds, _ = best_time(lambda: Qhull(points), 5)
    return (lambda: bounds.convex_hull(points)), qhull_seconds + 0.005, None


@case("gift_wrap_hull refuses 20k hull points", "target 3 s (refused, naming convex_hull)")
def bench_gift_wrap_refusal(scale):
    from animtools import bounds
    from animtools.errors import InvalidInputError

    points = np.random.default_rng(20).normal(size=(int(20_000 * scale), 3))
    points /= np.linalg.norm(points, axis=1)[:, None]

    def ours():
        try:
            bounds.gift_wrap_hull(points)
        except InvalidInputError as exc:
            return np.array([float("convex_hull" in str(exc))])
        return np.array([0.0])

    return ours, 3.0, None


@case("convex hull, 1e6 cube points vs bmesh", "bmesh.ops.convex_hull (hull vertex count diff)")
def bench_hull_bmesh(scale):
    if mathutils_or_none() is None:
        return None
    import bmesh

    from animtools import bounds

    points = hull_clouds()["cube"][: int(1_000_000 * scale)]

    def theirs():
        shape = bmesh.new()
        try:
            for point in points:
                shape.verts.new(point)
            result = bmesh.ops.convex_hull(shape, input=shape.verts)
            return np.array([len([v for v in result["geom"] if isinstance(v, bmesh.types.BMVert)])])
        finally:
            shape.free()

    return (lambda: np.array([len(bounds.convex_hull(points).vertices)])), theirs, largest_difference


@case("exact bounding sphere, 1e6 points", "MiniballCpp (Gaertner's Miniball, radius rel. diff)")
def bench_minimal_sphere(scale):
    try:
        import miniball
    except ImportError:
        return None
    from animtools import bounds

    points = np.random.default_rng(12).normal(size=(int(1_000_000 * scale), 3))

    def compare(ours, theirs):
        return abs(float(ours.radius) - np.sqrt(theirs.squared_radius())) / np.sqrt(theirs.squared_radius())

    return (lambda: bounds.minimal_sphere(points)), (lambda: miniball.Miniball(points)), compare


def suzanne(subdivisions=0):
    """Blender's monkey head (bpy module only), optionally subdivided, as points."""
    import bmesh

    shape = bmesh.new()
    try:
        bmesh.ops.create_monkey(shape)
        for _ in range(subdivisions):
            bmesh.ops.subdivide_edges(shape, edges=shape.edges[:], cuts=1, use_grid_fill=True)
        return np.array([tuple(v.co) for v in shape.verts])
    finally:
        shape.free()


@case("oriented box, Suzanne subdivided x3", "axis-aligned box (volume ratio OBB/AABB)")
def bench_oriented_box(scale):
    if mathutils_or_none() is None:
        return None
    from animtools import bounds

    points = suzanne(subdivisions=3)

    def compare(ours, theirs):
        return float(ours.volume) / float(theirs.volume)

    return (lambda: bounds.oriented_box(points)), (lambda: bounds.aabb(points)), compare


@case("Ritter sphere on Suzanne and a doubled cube", "exact sphere (radius ratio Ritter/exact)")
def bench_ritter_ratio(scale):
    if mathutils_or_none() is None:
        return None
    from animtools import bounds

    head = suzanne()
    cube = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    doubled = np.concatenate([cube, cube])

    def compare(ours, theirs):
        return max(float(a.radius) / float(b.radius) for a, b in zip(ours, theirs))

    return ((lambda: [bounds.ritter_sphere(p) for p in (head, doubled)]),
            (lambda: [bounds.minimal_sphere(p) for p in (head, doubled)]), compare)


def fresh_fcurve(name):
    import bpy

    ob = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(ob)
    compat = extension_module("operators.compat")
    return ob, compat.ensure_fcurve(ob, "location", 0)


def bulk_key_writer(count):
    keyframes = extension_module("operators._keyframes")
    frames = np.arange(count, dtype=np.float64)
    values = np.sin(frames * 0.01)

    def write():
        _, fcurve = fresh_fcurve("Bulk keys")
        keyframes.write_keys(fcurve, frames, values)
        return np.array([len(fcurve.keyframe_points)])

    return write, values


@case("write 10k keys to an F-curve", "keyframe_insert loop")
def bench_key_writing(scale):
    if extension_module("operators._keyframes") is None:
        return None
    count = int(10_000 * scale)
    ours, values = bulk_key_writer(count)

    def theirs():
        ob, fcurve = fresh_fcurve("Inserted keys")
        for frame in range(count):
            ob.location[0] = values[frame]
            ob.keyframe_insert("location", index=0, frame=frame)
        return np.array([len(fcurve.keyframe_points)])

    return ours, theirs, largest_difference


@case("write 100k keys to an F-curve", "target 0.1 s")
def bench_key_writing_target(scale):
    if extension_module("operators._keyframes") is None:
        return None
    ours, _ = bulk_key_writer(int(100_000 * scale))
    return ours, 0.1, None


@case("Blender plays our TCB F-curve", "core float64 curve (accuracy only)")
def bench_blender_evaluation(scale):
    keyframes = extension_module("operators._keyframes")
    if keyframes is None:
        return None
    times, values, parameters = tcb_keys(200, 9)
    samples = np.linspace(times[0], times[-1], int(20_000 * scale))
    exact = curves.kochanek_bartels(times, values, *parameters)
    import bpy

    def ours():
        ob, fcurve = fresh_fcurve("TCB check")
        keyframes.write_keys(fcurve, times, values, interpolation='BEZIER')
        bpy.context.view_layer.objects.active = ob
        bpy.ops.animtools.tcb_interpolate(object=ob.name, tension=0.0)
        record = ob.animation_data.action.animtools_tcb[0]
        tcb_data = extension_module("operators.curves.tcb_data")
        settings = tcb_data.key_settings(record)
        for name, per_key in zip(("tension", "continuity", "bias"), parameters):
            settings.values[name][:] = per_key[settings.indices]
        tcb_data.store(record, settings, tcb_data.inserted_frames(record))
        bpy.ops.animtools.tcb_refresh()
        return np.array([fcurve.evaluate(x) for x in samples])

    return ours, (lambda: exact.evaluate(samples)), largest_difference


def tcb_fcurve(name, count, seed):
    times, values, _ = tcb_keys(count, seed)
    ob, fcurve = fresh_fcurve(name)
    extension_module("operators._keyframes").write_keys(fcurve, times, values, interpolation='BEZIER')
    return ob, fcurve


@case("tcb_interpolate on 100k keys", "target 0.5 s")
def bench_tcb_interpolate_target(scale):
    if extension_module("operators.curves.tcb_solve") is None:
        return None
    import bpy

    count = int(100_000 * scale)

    def ours():
        ob, fcurve = tcb_fcurve("TCB bulk", count, 10)
        bpy.ops.animtools.tcb_interpolate(object=ob.name, tension=0.3, continuity=-0.2, bias=0.1)
        return np.array([len(fcurve.keyframe_points)])

    return ours, 0.5, None


@case("re-solve after moving one key of 1000 (handler)", "target 0.016 s (one frame at 60 Hz)")
def bench_tcb_live_edit(scale):
    if extension_module("operators.curves.tcb_solve") is None:
        return None
    import bpy

    count = int(1_000 * scale)
    ob, fcurve = tcb_fcurve("TCB live", count, 11)
    bpy.ops.animtools.tcb_interpolate(object=ob.name, tension=0.3, continuity=-0.2, bias=0.1)
    bpy.context.view_layer.update()
    middle = count // 2

    def ours():
        key = fcurve.keyframe_points[middle]  # a solve rewrites the keys: look the key up again
        x, y = key.co
        key.co = (x, y + 0.25)
        bpy.context.view_layer.update()  # depsgraph_update_post notices the edit and solves the curve again
        key = fcurve.keyframe_points[middle]
        return np.array([fcurve.evaluate(key.co[0]) - key.co[1]])  # ~0 once solved

    return ours, 0.016, None


def rotation_object(name, count, seed):
    """An empty whose XYZ Euler rotation is keyed at ``count`` frames, as Blender keys a turning object."""
    import bpy

    rng = np.random.default_rng(seed)
    frames = np.cumsum(rng.uniform(4.0, 10.0, count)).astype(np.float32).astype(np.float64)
    angles = np.cumsum(rng.normal(0.0, np.radians(20.0), (count, 3)), axis=0)
    ob = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(ob)
    ob.rotation_mode = 'XYZ'
    compat, keyframes = extension_module("operators.compat"), extension_module("operators._keyframes")
    fcurves = []
    for index in range(3):
        fcurve = compat.ensure_fcurve(ob, "rotation_euler", index)
        keyframes.write_keys(fcurve, frames, angles[:, index], interpolation='BEZIER')
        fcurves.append(fcurve)
    return ob, fcurves, frames, angles


def played_rotations(fcurves, samples):
    values = np.column_stack([[fcurve.evaluate(x) for x in samples] for fcurve in fcurves])
    return curves.channel_rotations(values, "xyz")


@case("TCB rotation, 100 keys: solve + write", "bake the exact curve on every frame (largest angle, degrees)")
def bench_tcb_rotation(scale):
    if extension_module("operators.curves.rotations") is None:
        return None
    import bpy

    count = max(int(100 * scale), 4)
    keyframes = extension_module("operators._keyframes")
    ob, fcurves, frames, angles = rotation_object("TCB rotation", count, 21)
    exact = curves.fit_rotation_keys(frames, angles, "xyz", tension=0.2).exact
    samples = np.linspace(frames[0], frames[-1], 20 * count)

    def ours():
        bpy.ops.animtools.tcb_interpolate(object=ob.name, tension=0.2)
        return np.degrees(quaternions.angle_between(played_rotations(fcurves, samples), exact(samples)))

    baked = bpy.data.objects.new("Baked rotation", None)
    bpy.context.scene.collection.objects.link(baked)
    compat = extension_module("operators.compat")
    baked_curves = [compat.ensure_fcurve(baked, "rotation_euler", index) for index in range(3)]
    every_frame = np.arange(np.ceil(frames[0]), np.floor(frames[-1]) + 1.0)

    def theirs():
        q = exact(every_frame)
        values = np.empty((len(q), 3))
        values[0] = curves.rotation_channels(q[0], "xyz", angles[0])
        for index in range(1, len(q)):
            values[index] = curves.rotation_channels(q[index], "xyz", values[index - 1])
        for index, fcurve in enumerate(baked_curves):
            keyframes.write_keys(fcurve, every_frame, values[:, index], interpolation='BEZIER')
        inside = samples[(samples >= every_frame[0]) & (samples <= every_frame[-1])]
        return np.degrees(quaternions.angle_between(played_rotations(baked_curves, inside), exact(inside)))

    def compare(ours_error, baked_error):
        keys = len(fcurves[0].keyframe_points)
        return (f"ours {ours_error.max():.4f} deg with {keys / count:.2f} keys per key; per-frame bake "
                f"{baked_error.max():.4f} deg with {len(every_frame) / count:.1f}")

    return ours, theirs, compare


@case("TCB rotation operator on 1000 keys", "the same values as 3 scalar TCB curves (keys per user key)")
def bench_tcb_rotation_1000(scale):
    if extension_module("operators.curves.rotations") is None:
        return None
    import bpy

    count = max(int(1_000 * scale), 4)
    compat, keyframes = extension_module("operators.compat"), extension_module("operators._keyframes")

    def ours():
        ob, fcurves, *_ = rotation_object("TCB rotation 1000", count, 22)
        bpy.ops.animtools.tcb_interpolate(object=ob.name, tension=0.2)
        return np.array([len(fcurves[0].keyframe_points) / count])

    def theirs():
        # What TCB did to a rotation before: each channel on its own (here as location, which stays scalar).
        _, _, frames, angles = rotation_object("TCB scalar source", count, 22)
        ob = bpy.data.objects.new("TCB scalar 1000", None)
        bpy.context.scene.collection.objects.link(ob)
        for index in range(3):
            keyframes.write_keys(compat.ensure_fcurve(ob, "location", index), frames, angles[:, index], 'BEZIER')
        bpy.ops.animtools.tcb_interpolate(object=ob.name, tension=0.2)
        return np.array([1.0])

    return ours, theirs, lambda ours_keys, _: f"{ours_keys[0]:.2f} keys per user key"


@functools.lru_cache(maxsize=None)
def noise_points(count):
    return np.random.default_rng(13).uniform(-10, 10, (count, 3))


def noise_range(ours, theirs):
    """The fields differ: report our output's largest |value| (normalised noise stays <= 1)."""
    return float(np.max(np.abs(ours)))


@case("value noise, 1e6 points", "mathutils.noise.noise loop (ours: max |value|)")
def bench_value_noise(scale):
    mathutils = mathutils_or_none()
    if mathutils is None:
        return None
    from animtools import noise

    points = noise_points(int(1_000_000 * scale))
    field = noise.NoiseField()

    def theirs():
        value, Vector = mathutils.noise.noise, mathutils.Vector
        return np.array([value(Vector(p)) for p in points])

    return (lambda: field.noise(points, dtype=np.float32)), theirs, noise_range


def turbulence_against_mathutils(scale, loop):
    """Our 6-octave turbulence beside ``loop(turbulence, Vector, points)``, a mathutils loop."""
    mathutils = mathutils_or_none()
    if mathutils is None:
        return None
    from animtools import noise

    points = noise_points(int(1_000_000 * scale))
    field = noise.NoiseField()
    theirs = loop(mathutils.noise.turbulence, mathutils.Vector, points)
    return (lambda: field.turbulence(points, 1, 64, dtype=np.float32, normalize=True)), theirs, noise_range


@case("turbulence 6 octaves, 1e6 points", "mathutils.noise.turbulence loop (ours: max normalised)")
def bench_turbulence(scale):
    return turbulence_against_mathutils(scale, lambda turbulence, Vector, points: (
        lambda: np.array([turbulence(Vector(p), 6, False) for p in points])))


@case("turbulence vs mathutils on lists", "mathutils.noise.turbulence loop over points.tolist()")
def bench_turbulence_lists(scale):
    """The fastest loop a user would write: plain lists, no Vector per point (tolist is timed)."""
    return turbulence_against_mathutils(scale, lambda turbulence, Vector, points: (
        lambda: np.array([turbulence(p, 6, False) for p in points.tolist()])))


@case("turbulence vs mathutils calls alone", "mathutils.noise.turbulence on prebuilt Vectors (C speed)")
def bench_turbulence_calls(scale):
    """How much of the loop is mathutils' own C: the calls alone, Vectors built outside the timing."""
    def loop(turbulence, Vector, points):
        vectors = [Vector(p) for p in points.tolist()]
        return lambda: np.array([turbulence(v, 6, False) for v in vectors])

    return turbulence_against_mathutils(scale, loop)


@case("turbulence 6 octaves vs FastNoiseLite", "pyfastnoiselite ValueCubic FBm 6 (ours: max normalised)")
def bench_turbulence_fastnoiselite(scale):
    try:
        from pyfastnoiselite.pyfastnoiselite import FastNoiseLite, FractalType, NoiseType
    except ImportError:
        return None
    from animtools import noise

    points = noise_points(int(1_000_000 * scale))
    coordinates = np.ascontiguousarray(points.T, dtype=np.float32)
    field = noise.NoiseField()
    generator = FastNoiseLite(1)
    generator.noise_type = NoiseType.NoiseType_ValueCubic
    generator.fractal_type = FractalType.FractalType_FBm
    generator.fractal_octaves = 6
    generator.frequency = 1.0

    return ((lambda: field.fractal(points, 6, dtype=np.float32, normalize=True)),
            (lambda: generator.gen_from_coords(coordinates)), noise_range)


@case("noise bake, 100k points x 250 frames", "target 2 s (6 octaves, looping; ours: max |value|)")
def bench_noise_bake(scale):
    from animtools import noise

    points = noise_points(int(100_000 * scale))
    field = noise.NoiseField()

    def ours():
        values = field.animate(points, np.arange(250.0), octaves=6, speed=0.02, loop_period=250,
                               dtype=np.float32)
        return values

    return ours, 2.0, None


@case("noise bake operator, 100k verts x 250 frames to PC2", "core noise alone (ratio = noise share)")
def bench_noise_bake_operator(scale):
    if mathutils_or_none() is None:
        return None
    import tempfile

    import bpy

    from animtools import noise
    from animtools.io import read_pc2

    extension_module("operators")
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    side = max(int(316 * scale ** 0.5), 4)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=side, y_subdivisions=side, size=4.0)
    grid = bpy.context.active_object
    count = len(grid.data.vertices)
    folder = Path(tempfile.mkdtemp(prefix="animtools-bench-"))
    options = dict(amplitude=0.1, octaves=6, mode='FRACTAL', speed=0.02, loop_period=250, frame_start=1,
                   frame_end=250, direction='NORMAL')
    points = np.empty(3 * count)
    normals = np.empty(3 * count)
    grid.data.vertices.foreach_get("co", points)
    grid.data.vertices.foreach_get("normal", normals)
    settings = noise.NoiseSettings(amplitude=0.1, octaves=6, mode='fractal', speed=0.02,
                                             loop_period=250.0, frame_start=1.0)

    def ours():
        bpy.ops.animtools.bake_noise_displacement(objects=grid.name, filepath=str(folder / "grid.pc2"), **options)
        return read_pc2(folder / "grid.pc2")[2]

    def theirs():
        frames = np.arange(1.0, 251.0)
        return [points.reshape(-1, 3) + offset for _, offset in noise.displacements(
            settings, points.reshape(-1, 3), frames, "normal", normals.reshape(-1, 3))]

    def compare(cache, positions):
        bpy.context.scene.frame_set(100)
        evaluated = grid.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
        played = np.empty(3 * count, dtype=np.float32)
        evaluated.vertices.foreach_get("co", played)
        exact = np.array_equal(played.reshape(-1, 3), cache[99])
        return f"{count} verts; playback exact: {exact}; cache vs core {largest_difference(cache[99], positions[99]):.1e}"

    return ours, theirs, compare


def book_listing(field):
    """The book's noise listing in C built with gcc -O2 (tests/_noise_book_oracle.py), or None without gcc."""
    tests = str(CHECKOUT / "tests")
    if tests not in sys.path:
        sys.path.insert(0, tests)
    import _noise_book_oracle

    if _noise_book_oracle.missing_reason() is not None:
        return None
    return _noise_book_oracle.load(field)


def turbulence_against_book(scale, threads):
    """Our float64 turbulence (6 octaves, f = 1 .. 32) beside the book's C on the same points.

    ``threads`` None keeps the core's own thread count; the C runs on one.
    """
    from animtools import noise
    from animtools.noise import _noise

    field = noise.NoiseField()
    book = book_listing(field)
    if book is None:
        return None
    points = noise_points(int(100_000 * scale))
    used = _noise._THREADS if threads is None else threads

    def ours():
        saved, _noise._THREADS = _noise._THREADS, used
        try:
            return field.turbulence(points, 1, 64)
        finally:
            _noise._THREADS = saved

    def compare(a, b):
        difference = largest_difference(a, b)
        verdict = "within" if difference <= 1e-12 else "OUTSIDE"
        return f"{difference:.1e} ({verdict} 1e-12; ours on {used} thread{'s' if used > 1 else ''})"

    return ours, (lambda: book.turbulence(points, 1, 64)), compare


@case("turbulence vs the book's C (gcc -O2, 1 thread)", "B.6.2 listing in C, gcc -O2, one thread (max |diff|)")
def bench_turbulence_book(scale):
    return turbulence_against_book(scale, None)


@case("turbulence on 1 thread vs the book's C", "B.6.2 listing in C, gcc -O2, one thread (max |diff|)")
def bench_turbulence_book_one_thread(scale):
    return turbulence_against_book(scale, 1)


def grid_side(scale):
    """Subdivisions of the benchmark grid: 316 (317 x 317 = 100489 vertices) at scale 1."""
    return max(int(316 * scale ** 0.5), 4)


def displaced_grid(scale):
    """A fresh scene with a grid (100k vertices at scale 1) displaced by Blender's own route.

    A Displace modifier along the normals with a Clouds texture of depth 5
    (six octaves), its texture coordinates taken from an empty that moves
    over the 250 frames, so that every frame is new to the depsgraph.
    Returns the grid and its rest positions and normals, before the
    modifier.
    """
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    side = grid_side(scale)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=side, y_subdivisions=side, size=4.0)
    grid = bpy.context.active_object
    rest = np.empty(3 * len(grid.data.vertices))
    normals = np.empty_like(rest)
    grid.data.vertices.foreach_get("co", rest)
    grid.data.vertices.foreach_get("normal", normals)
    clouds = bpy.data.textures.new("Bench clouds", 'CLOUDS')
    clouds.noise_depth = 5
    displace = grid.modifiers.new("Bench displace", 'DISPLACE')
    displace.texture, displace.strength, displace.direction = clouds, 0.1, 'NORMAL'
    drift = bpy.data.objects.new("Bench drift", None)
    bpy.context.scene.collection.objects.link(drift)
    displace.texture_coords, displace.texture_coords_object = 'OBJECT', drift
    for frame, height in ((1, 0.0), (250, 5.0)):
        drift.location = (0.0, 0.0, height)
        drift.keyframe_insert("location", frame=frame)
    return grid, rest.reshape(-1, 3), normals.reshape(-1, 3)


@case("noise bake per frame vs Displace + Clouds", "Displace modifier, Clouds depth 5, depsgraph + foreach_get")
def bench_noise_bake_displace(scale):
    """250 frames of 6-octave noise along the normals of a 100k-vertex grid, both ways.

    Ours: the core's looping 4-D fractal noise, positions rest + offset per
    frame.  Blender's: :func:`displaced_grid`, evaluated per frame through
    the depsgraph and read with foreach_get.  Both keep only frame 100 and
    the largest offset, so neither pays for holding 250 frames.
    """
    if mathutils_or_none() is None:
        return None
    import bpy

    from animtools import noise

    grid, rest, normals = displaced_grid(scale)
    frames = np.arange(1.0, 251.0)
    settings = noise.NoiseSettings(amplitude=0.1, octaves=6, mode="fractal", speed=0.02, loop_period=250.0,
                                   frame_start=1.0)

    def ours():
        positions = rest.astype(np.float32)
        largest, kept = 0.0, None
        for frame, offsets in noise.displacements(settings, rest, frames, "normal", normals):
            moved = positions + offsets
            largest = max(largest, float(np.max(np.abs(offsets))))
            if frame == 100.0:
                kept = moved
        return largest, kept

    def theirs():
        scene = bpy.context.scene
        moved = np.empty(rest.size, dtype=np.float32)
        largest, kept = 0.0, None
        for frame in frames:
            scene.frame_set(int(frame))
            evaluated = grid.evaluated_get(bpy.context.evaluated_depsgraph_get())
            evaluated.data.vertices.foreach_get("co", moved)
            largest = max(largest, float(np.max(np.abs(moved.reshape(-1, 3) - rest))))
            if frame == 100.0:
                kept = moved.reshape(-1, 3).copy()
        return largest, kept

    def compare(a, b):
        return f"{len(rest)} verts x 250 frames; largest offset ours {a[0]:.3f}, Blender {b[0]:.3f}"

    return ours, theirs, compare


class Measured:
    """An anchor timed elsewhere (another process): its seconds and its result."""

    def __init__(self, seconds, result):
        self.seconds, self.result = seconds, result


def run_rtb(task, **arrays):
    """Robotics Toolbox in its own environment (it needs numpy 2); None when it is absent."""
    import subprocess
    import tempfile

    python = Path(__file__).resolve().parent.parent / ".venv" / "rtb" / "bin" / "python"
    if not python.exists():
        return None
    with tempfile.TemporaryDirectory() as folder:
        source, destination = Path(folder) / "in.npz", Path(folder) / "out.npz"
        np.savez(source, **arrays)
        subprocess.run([str(python), str(Path(__file__).with_name("rtb_anchor.py")), task, str(source),
                        str(destination)], check=True)
        with np.load(destination) as data:
            return {key: data[key] for key in data.files}


def puma_targets(count, seed=21):
    """Reachable Puma 560 tool poses from joint values drawn within the limits."""
    from animtools import kinematics

    chain = kinematics.PRESETS["puma560"]
    q = np.random.default_rng(seed).uniform(chain.lower, chain.upper, (count, chain.n))
    return chain, chain.tool_pose(q)


@case("forward kinematics, 10k Puma 560 poses", "roboticstoolbox 1.5.0 fkine (own venv)")
def bench_forward_kinematics(scale):
    from animtools import kinematics

    chain = kinematics.PRESETS["puma560"]
    q = np.random.default_rng(20).uniform(-2, 2, (int(10_000 * scale), chain.n))
    anchor = run_rtb("fkine", robot="puma560", q=q)
    if anchor is None:
        return None
    return (lambda: chain.tool_pose(q)), Measured(float(anchor["seconds"]), anchor["poses"]), largest_difference


def ik_summary(chain, targets):
    def compare(ours, theirs):
        our_success = sum(r.success for r in ours)
        misses = [float(np.max(np.abs(chain.tool_pose(r.q) - t))) for r, t in zip(ours, targets) if r.success]
        return f"ours {our_success}/{len(ours)} (worst {max(misses, default=0):.0e}), theirs {theirs}/{len(ours)}"

    return compare


@case("IK, 100 reachable Puma 560 poses", "roboticstoolbox 1.5.0 ikine_LM (own venv; success counts)")
def bench_inverse_kinematics(scale):
    from animtools import kinematics

    chain, targets = puma_targets(max(int(100 * scale), 2))
    anchor = run_rtb("ikine", robot="puma560", targets=targets)
    if anchor is None:
        return None
    ours = lambda: [kinematics.solve_ik(chain, t) for t in targets]  # noqa: E731
    return ours, Measured(float(anchor["seconds"].sum()), int(anchor["success"].sum())), ik_summary(chain, targets)


@case("IK, 100 Puma 560 poses vs Blender", "Blender IK constraint from the zero pose (success counts)")
def bench_inverse_kinematics_blender(scale):
    if mathutils_or_none() is None:
        return None
    import bpy
    import mathutils

    from animtools import kinematics

    chain, targets = puma_targets(max(int(100 * scale), 2))
    extension_module("operators")
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    bpy.ops.animtools.dh_build_armature(source='PUMA560')
    armature = bpy.context.active_object
    dh = armature.animtools_dh
    goal = bpy.data.objects.new("IK goal", None)
    bpy.context.scene.collection.objects.link(goal)
    solver = armature.pose.bones[dh.tool_bone].constraints.new('IK')
    solver.target, solver.chain_count, solver.use_rotation = goal, chain.n + 1, True
    bones = [armature.pose.bones[row.bone] for row in dh.joints]

    def theirs():
        reached = 0
        for target in targets:
            for bone in bones:
                bone.rotation_euler[2] = 0.0
            # The IK target is the tool bone's frame: bone y along the tool's z.
            goal.matrix_world = mathutils.Matrix((target @ kinematics.TOOL_CORRECTION).tolist())
            bpy.context.view_layer.update()
            pose = np.array(armature.pose.bones[dh.tool_bone].matrix) @ kinematics.TOOL_CORRECTION.T
            error = kinematics.rotation_vector(target[:3, :3] @ pose[:3, :3].T)
            reached += bool(np.linalg.norm(pose[:3, 3] - target[:3, 3]) < 1e-4 and np.linalg.norm(error) < 1e-3)
        return reached

    ours = lambda: [kinematics.solve_ik(chain, t) for t in targets]  # noqa: E731
    return ours, theirs, ik_summary(chain, targets)


def best_time(function, repeat):
    result, best = None, float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def time_against_anchor(ours, theirs, repeat):
    """(our seconds, anchor seconds, our result, anchor result): best of ``repeat``, the two alternating.

    Alternating means a machine whose speed drifts (shared hosts do) slows
    both sides alike.  A slow anchor (a Python loop, Blender's IK) stops
    repeating once it has had ANCHOR_SECONDS; a :class:`Measured` anchor
    was timed elsewhere.
    """
    if isinstance(theirs, Measured):
        our_time, our_result = best_time(ours, repeat)
        return our_time, theirs.seconds, our_result, theirs.result
    our_time = their_time = float("inf")
    spent = 0.0
    for _ in range(repeat):
        seconds, our_result = best_time(ours, 1)
        our_time = min(our_time, seconds)
        if spent < ANCHOR_SECONDS:
            seconds, their_result = best_time(theirs, 1)
            their_time = min(their_time, seconds)
            spent += seconds
    return our_time, their_time, our_result, their_result


class Headline(typing.NamedTuple):
    """A capability's headline case for --scaling, and how big its problem is at a scale."""

    case: str
    anchor: str
    unit: str
    size: typing.Callable[[float], int]
    scales: tuple


def per_scale(count):
    return lambda scale: int(count * scale)


THREE_DECADES = tuple(float(s) for s in np.geomspace(1e-3, 1.0, 7))

HEADLINES = {
    "4x4 inverse": Headline("inverse of 4x4 matrices", "numpy.linalg.inv", "matrices",
                            per_scale(1_000_000), THREE_DECADES),
    "quaternion rotation": Headline("rotate vectors by quaternions", "scipy Rotation", "vectors",
                                    per_scale(1_000_000), THREE_DECADES),
    "TCB curve": Headline("TCB curve, 1000 keys, 1M samples", "splines 0.3.3", "samples",
                          per_scale(1_000_000), THREE_DECADES),
    "convex hull": Headline("convex hull, 1e6 points in a cube", "scipy Qhull", "points",
                            per_scale(1_000_000), THREE_DECADES),
    "bounding sphere": Headline("exact bounding sphere, 1e6 points", "Miniball", "points",
                                per_scale(1_000_000), THREE_DECADES),
    "turbulence (float64)": Headline("turbulence vs the book's C (gcc -O2, 1 thread)", "book's C, gcc -O2",
                                     "points x 6 octaves", per_scale(100_000),
                                     tuple(10 * s for s in THREE_DECADES)),
    "noise bake, 250 frames": Headline("noise bake per frame vs Displace + Clouds", "Displace + Clouds",
                                       "vertices", lambda scale: (grid_side(scale) + 1) ** 2, THREE_DECADES),
    "forward kinematics": Headline("forward kinematics, 10k Puma 560 poses", "Robotics Toolbox", "poses",
                                   per_scale(10_000), THREE_DECADES),
}


def fitted_exponent(sizes, seconds):
    """k of seconds ~ size^k, least squares in log-log."""
    return float(np.polyfit(np.log(sizes), np.log(seconds), 1)[0])


def scaling_curves(repeat):
    """{capability: (sizes, our seconds, anchor seconds, exponents)} of the headline cases, printed as they come."""
    curves = {}
    print(f"{'capability':24} {'sizes':>17}  {'ours k':>6} {'(top)':>6}  {'anchor k':>8} {'(top)':>6}  anchor")
    for capability, headline in HEADLINES.items():
        rows = []
        for scale in headline.scales:
            prepared = CASES[headline.case][1](scale)
            if prepared is None:
                break
            ours, theirs, _ = prepared
            our_time, their_time, _, _ = time_against_anchor(ours, theirs, repeat)
            rows.append((headline.size(scale), our_time, their_time))
        if not rows:
            print(f"{capability:24} skipped: {headline.anchor} is not available here")
            continue
        sizes, ours, theirs = (np.array(column, dtype=float) for column in zip(*rows))
        top = sizes >= sizes.max() / 100.0
        exponents = [fitted_exponent(sizes, ours), fitted_exponent(sizes[top], ours[top]),
                     fitted_exponent(sizes, theirs), fitted_exponent(sizes[top], theirs[top])]
        curves[capability] = (sizes, ours, theirs, exponents)
        span = f"{sizes.min():.0e}..{sizes.max():.0e}"
        print(f"{capability:24} {span:>17}  {exponents[0]:6.2f} {exponents[1]:6.2f}  {exponents[2]:8.2f} "
              f"{exponents[3]:6.2f}  {headline.anchor}", flush=True)
    print("k: exponent of time ~ size^k fitted over all sizes; (top): over the largest two decades")
    return curves


def plot_scaling(curves, png):
    """One log-log panel per capability, ours beside the anchor, into ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = 4
    rows = -(-len(curves) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.7 * rows), squeeze=False)
    for axis, (capability, (sizes, ours, theirs, exponents)) in zip(axes.flat, curves.items()):
        headline = HEADLINES[capability]
        axis.loglog(sizes, ours, "o-", color="tab:blue", label=f"ours  k={exponents[1]:.2f}")
        axis.loglog(sizes, theirs, "s--", color="tab:orange", label=f"{headline.anchor}  k={exponents[3]:.2f}")
        axis.set_title(capability, fontsize=9)
        axis.set_xlabel(headline.unit, fontsize=8)
        axis.tick_params(labelsize=7)
        axis.legend(fontsize=7, loc="upper left")
        axis.grid(True, which="major", alpha=0.3)
    for axis in axes[:, 0]:
        axis.set_ylabel("seconds (best)", fontsize=8)
    for axis in list(axes.flat)[len(curves):]:
        axis.set_visible(False)
    figure.suptitle("Cost against problem size, log-log (k fitted over the largest two decades)", fontsize=10)
    figure.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(png, dpi=72)
    print(f"wrote {png}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="*", help=f"cases to run (default: all): {', '.join(CASES)}")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--scale", type=float, default=1.0)
    parser.add_argument("--json", type=Path, help="also write the figures to this file (scripts/bench --series)")
    parser.add_argument("--scaling", type=Path, nargs="?", const=DEFAULT_SCALING_PLOT, metavar="PNG",
                        help=f"time the headline cases over three decades of size and plot them"
                             f" (default {DEFAULT_SCALING_PLOT.relative_to(CHECKOUT)})")
    options = parser.parse_args()
    unknown = [name for name in options.cases if name not in CASES]
    if unknown:
        parser.error(f"unknown case(s) {unknown}; choose from {list(CASES)}")
    if options.scaling is not None:
        curves = scaling_curves(options.repeat)
        if curves:
            plot_scaling(curves, options.scaling)
        return

    print(f"{'case':40} {'ours s':>9} {'anchor s':>9} {'ratio':>7}  {'max diff':>9}  anchor")
    figures = {}
    for name in options.cases or CASES:
        anchor, setup = CASES[name]
        prepared = setup(options.scale)
        if prepared is None:
            print(f"{name:40} skipped: {anchor} is not available here")
            continue
        ours, theirs, compare = prepared
        if isinstance(theirs, float):
            # A target time rather than a competitor: the ratio says how far inside it we are.
            our_time, our_result = best_time(ours, options.repeat)
            their_time, difference = theirs, "-"
        else:
            our_time, their_time, our_result, their_result = time_against_anchor(ours, theirs, options.repeat)
            difference = compare(our_result, their_result)
            difference = difference if isinstance(difference, str) else f"{difference:9.2e}"
        ratio = "-" if "accuracy only" in anchor else f"{their_time / our_time:7.2f}"
        print(f"{name:40} {our_time:9.4f} {their_time:9.4f} {ratio:>7}  {difference:>9}  {anchor}", flush=True)
        figures[name] = {"ours": our_time, "anchor": their_time, "ratio": ratio.strip(), "difference": difference.strip()}
    if options.json is not None:
        import bpy

        figures["_versions"] = {"blender": bpy.app.version_string, "python": sys.version.split()[0],
                                "numpy": np.__version__}
        options.json.write_text(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
