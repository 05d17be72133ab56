"""Tests of animtools.dh_axes (DH frames from joint axis lines, B.4.4).

Oracles: (1) round trips through existing chains: read a chain's world
joint axes at q = 0 straight from its forward kinematics, rebuild, and
compare joint axis lines and tool poses at random q; (2) a product of
exponentials written here (Rodrigues rotations about, and translations along,
the input lines), which knows nothing about DH, for arbitrary world lines
with parallel, meeting and colinear neighbours forced in; (3) hand-worked
tables (planar arm, meeting axes, parallel and colinear rows, the Puma 560).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animtools.kinematics import frames_from_axes, joint_axes
from animtools.errors import DegenerateGeometryError, InvalidInputError
from animtools.kinematics import PRESETS, DHChain, Joint, planar_arm

SETTINGS = settings(deadline=None, max_examples=60)
ATOL = 1e-9


# --- helpers written independently of the module under test ---------------------------

def axis_lines(chain, q):
    # Joint i turns about frame i's z (modified) or frame i-1's (standard).
    frames = chain.forward(q)
    frames = frames[..., 1:, :, :] if chain.convention == "modified" else frames[..., :-1, :, :]
    return frames[..., :3, 3], frames[..., :3, 2]


def assert_same_lines(points, directions, ref_points, ref_directions, atol=ATOL):
    """Same oriented lines: equal unit directions, and each point on the reference line."""
    np.testing.assert_allclose(directions, ref_directions, rtol=0, atol=atol)
    offset = points - ref_points
    across = offset - np.sum(offset * ref_directions, axis=-1)[..., None] * ref_directions
    assert np.max(np.linalg.norm(across, axis=-1)) < atol


def rotation(axis, angle):
    kx, ky, kz = axis
    k = np.array([[0.0, -kz, ky], [kz, 0.0, -kx], [-ky, kx, 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def poe_lines(points, directions, types, q):
    """Axis lines at q by the product of exponentials of the lines at q = 0."""
    moved = np.eye(4)
    out_p, out_d = [], []
    for p, u, kind, qi in zip(points, directions, types, q):
        out_p.append(moved[:3, :3] @ p + moved[:3, 3])
        out_d.append(moved[:3, :3] @ u)
        screw = np.eye(4)
        if kind == "prismatic":
            screw[:3, 3] = qi * u
        else:
            screw[:3, :3] = rotation(u, qi)
            screw[:3, 3] = p - screw[:3, :3] @ p
        moved = moved @ screw
    return np.array(out_p), np.array(out_d)


def rigid(rng):
    m = np.eye(4)
    m[:3, :3] = rotation(unit(rng.normal(size=3)), rng.uniform(-3, 3))
    m[:3, 3] = rng.uniform(-1, 1, 3)
    return m


def unit(v):
    return v / np.linalg.norm(v)


def random_q(types, rng, count=8):
    q = rng.uniform(-2.5, 2.5, (count, len(types)))
    q[:, [k == "prismatic" for k in types]] *= 0.4
    return q


def modified_frames_check(chain, points, directions):
    """Invariants of the construction itself, at q = 0 (modified rows)."""
    frames = chain.forward(np.zeros(chain.n))
    # Every frame's z-axis lies on its input line, pointing its way.
    assert_same_lines(frames[1:, :3, 3], frames[1:, :3, 2], points, directions)
    # Frame 0 coincides with frame 1; the last frame keeps the previous x.
    np.testing.assert_array_equal([chain.joints[0].a, chain.joints[0].alpha, chain.joints[0].d,
                                   chain.joints[0].theta], 0.0)
    np.testing.assert_allclose(frames[0], frames[1], atol=1e-15)
    if chain.n > 1:
        assert abs(chain.joints[-1].d) < ATOL and abs(chain.joints[-1].theta) < ATOL
        np.testing.assert_allclose(frames[-1, :3, 0], frames[-2, :3, 0], atol=ATOL)
    # x_i points from line i towards line i+1, so link lengths are not negative.
    assert min(j.a for j in chain.joints) >= -ATOL
    # x_i is perpendicular to both z_i and z_{i+1} (step 2).
    x, z = frames[1:, :3, 0], frames[1:, :3, 2]
    assert np.max(np.abs(np.sum(x[:-1] * z[1:], axis=-1)), initial=0.0) < ATOL


# --- round trips through existing chains --------------------------------------------------

lengths = st.one_of(st.just(0.0), st.floats(0.1, 2.0), st.floats(-2.0, -0.1))
twists = st.one_of(st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]),
                   st.floats(0.2, 2.9), st.floats(-2.9, -0.2))
angles = st.floats(-math.pi, math.pi)
rows = st.tuples(lengths, twists, lengths, angles, st.sampled_from(["revolute", "revolute", "prismatic"]))


@given(table=st.lists(rows, min_size=1, max_size=7), convention=st.sampled_from(["modified", "standard"]),
       target=st.sampled_from(["modified", "standard"]), seed=st.integers(0, 2**32 - 1))
@SETTINGS
def test_round_trip_of_random_chains(table, convention, target, seed):
    rng = np.random.default_rng(seed)
    joints = tuple(Joint(a=a, alpha=al, d=d, theta=th, type=kind) for a, al, d, th, kind in table)
    original = DHChain(joints, convention, base=rigid(rng), tool=rigid(rng))
    types = [j.type for j in joints]
    points, directions = axis_lines(original, np.zeros(original.n))
    rebuilt = frames_from_axes(points, directions, types, convention=target,
                               tool_pose=original.tool_pose(np.zeros(original.n)))
    assert rebuilt.convention == target and [j.type for j in rebuilt.joints] == types
    q = random_q(types, rng)
    assert_same_lines(*axis_lines(rebuilt, q), *axis_lines(original, q))
    np.testing.assert_allclose(rebuilt.tool_pose(q), original.tool_pose(q), rtol=0, atol=ATOL)
    modified = rebuilt if target == "modified" else frames_from_axes(points, directions, types)
    modified_frames_check(modified, points, directions)


@pytest.mark.parametrize("convention", ["modified", "standard"])
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_round_trip_of_presets(name, convention):
    rng = np.random.default_rng(sorted(PRESETS).index(name))
    original = PRESETS[name].converted(convention)
    types = [j.type for j in original.joints]
    points, directions = axis_lines(original, np.zeros(original.n))
    rebuilt = frames_from_axes(points, directions, types, convention=convention)
    q = random_q(types, rng)
    assert_same_lines(*axis_lines(rebuilt, q), *axis_lines(original, q))
    # Without tool_pose the tool frame is the last frame, and the last
    # frame of the rebuilt chain sits on the last axis.
    np.testing.assert_array_equal(rebuilt.tool, np.eye(4))
    assert_same_lines(rebuilt.tool_pose(q)[:, :3, 3], rebuilt.tool_pose(q)[:, :3, 2],
                      *(v[:, -1] for v in axis_lines(original, q)))
    if convention == "standard":
        # Standard rows are the modified ones converted, bit for bit.
        assert rebuilt == frames_from_axes(points, directions, types).converted("standard")


def test_joint_axes_reads_the_axis_frames():
    chain = planar_arm((1.0, 2.0, 0.5))
    q = np.array([0.3, -0.4, 1.1])
    points, directions = joint_axes(chain, q)
    # Closed form of the planar arm: joint k sits at the end of link k-1.
    c = np.cumsum(q)
    expected = np.array([[0, 0, 0], [math.cos(c[0]), math.sin(c[0]), 0],
                         [math.cos(c[0]) + 2 * math.cos(c[1]), math.sin(c[0]) + 2 * math.sin(c[1]), 0]])
    np.testing.assert_allclose(points, expected, atol=1e-15)
    np.testing.assert_allclose(directions, np.broadcast_to([0, 0, 1.0], (3, 3)), atol=1e-15)
    puma = PRESETS["puma560"]
    np.testing.assert_allclose(joint_axes(puma)[1], puma.forward(np.zeros(6))[:-1, :3, 2])
    assert joint_axes(puma, np.zeros((2, 6)))[0].shape == (2, 6, 3)


# --- arbitrary world lines against the product of exponentials ------------------------------

RELATIONS = ["random", "parallel", "antiparallel", "intersecting", "colinear"]


def make_lines(relations, rng):
    points = [rng.uniform(-2, 2, 3)]
    directions = [unit(rng.normal(size=3))]
    for relation in relations:
        p, u = points[-1], directions[-1]
        if relation == "random":
            points.append(rng.uniform(-2, 2, 3))
            directions.append(unit(rng.normal(size=3)))
        elif relation in ("parallel", "antiparallel"):
            points.append(rng.uniform(-2, 2, 3))
            directions.append(u if relation == "parallel" else -u)
        elif relation == "intersecting":
            meet = p + rng.uniform(-1, 1) * u
            w = unit(rng.normal(size=3))
            points.append(meet + rng.uniform(-1, 1) * w)
            directions.append(w)
        else:
            points.append(p + rng.uniform(-1, 1) * u)
            directions.append(u * rng.choice([1.0, -1.0]))
    # Directions are scaled to show that only their sense matters.
    scale = rng.uniform(0.2, 5.0, (len(points), 1))
    return np.array(points), np.array(directions) * scale


@given(relations=st.lists(st.sampled_from(RELATIONS), max_size=6), seed=st.integers(0, 2**32 - 1),
       prismatic=st.lists(st.booleans(), min_size=7, max_size=7))
@SETTINGS
def test_world_lines_against_product_of_exponentials(relations, seed, prismatic):
    rng = np.random.default_rng(seed)
    points, directions = make_lines(relations, rng)
    n = len(points)
    types = ["prismatic" if p else "revolute" for p in prismatic[:n]]
    units = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    for convention in ("modified", "standard"):
        chain = frames_from_axes(points, directions, types, convention=convention)
        for q in random_q(types, rng, 4):
            assert_same_lines(*axis_lines(chain, q), *poe_lines(points, units, types, q))
    modified_frames_check(frames_from_axes(points, directions, types), points, units)


# --- hand-worked tables ----------------------------------------------------------------------

def table(chain):
    return np.array([[j.a, j.alpha, j.d, j.theta] for j in chain.joints])


def test_all_parallel_planar_arm():
    # Joints at x = 0, 1, 3, 3.5 on parallel vertical axes (Fig. B.29 with four links).
    points = [[0, 0, 0], [1, 0, 7], [3, 0, -2], [3.5, 0, 1]]
    chain = frames_from_axes(points, [[0, 0, 2.0]] * 4)
    np.testing.assert_allclose(table(chain), [[0, 0, 0, 0], [1, 0, 0, 0], [2, 0, 0, 0], [0.5, 0, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(chain.base, np.eye(4), atol=1e-15)
    planar = planar_arm((1.0, 2.0, 0.5, 0.25))
    q = np.array([0.4, -1.0, 2.0, 0.7])
    # The same arm as the preset (whose tool adds the last link).
    np.testing.assert_allclose(chain.forward(q)[1:], planar.forward(q)[1:], atol=1e-14)
    standard = frames_from_axes(points, [[0, 0, 1.0]] * 4, convention="standard")
    np.testing.assert_allclose([j.a for j in standard.joints], [1, 2, 0.5, 0], atol=1e-15)
    np.testing.assert_allclose([j.alpha for j in standard.joints], 0, atol=1e-15)


def test_intersecting_axes_have_zero_length_and_x_along_the_cross_product():
    rng = np.random.default_rng(3)
    centre = np.array([0.5, -1.0, 2.0])
    directions = np.array([unit(rng.normal(size=3)) for _ in range(4)])
    # Points anywhere on the lines, all through one centre (a spherical wrist).
    points = centre + rng.uniform(-2, 2, (4, 1)) * directions
    chain = frames_from_axes(points, directions)
    np.testing.assert_allclose([j.a for j in chain.joints], 0, atol=1e-12)
    np.testing.assert_allclose([j.d for j in chain.joints], 0, atol=1e-12)
    frames = chain.forward(np.zeros(4))
    np.testing.assert_allclose(frames[:, :3, 3], np.broadcast_to(centre, (5, 3)), atol=1e-12)
    for i in range(3):
        np.testing.assert_allclose(frames[i + 1, :3, 0], unit(np.cross(directions[i], directions[i + 1])), atol=1e-12)
        # alpha is the angle between the axes, positive about z_i x z_{i+1}.
        angle = math.acos(directions[i] @ directions[i + 1])
        assert chain.joints[i + 1].alpha == pytest.approx(angle, abs=1e-12)


def test_parallel_pair_takes_the_perpendicular_with_zero_offset():
    # x-axis, z-axis (meeting at the origin), a parallel z-line at x = 2,
    # and a y-line meeting that one at height 5.
    points = [[0, 0, 0], [0, 0, 0], [2, 0, 4], [2, 0, 5]]
    directions = [[1, 0, 0], [0, 0, 1], [0, 0, 1], [0, 1, 0]]
    chain = frames_from_axes(points, directions)
    half = math.pi / 2
    # Row 2 is the parallel pair's first line: its origin stays where x_1
    # meets it (d = 0); line 3's origin is where the y-line meets it (d = 5).
    np.testing.assert_allclose(table(chain), [[0, 0, 0, 0], [0, half, 0, half], [2, 0, 5, math.pi], [0, half, 0, 0]],
                               atol=1e-15)
    frames = chain.forward(np.zeros(4))
    # x_1 = z_0 x z_1 = -y, x_2 from line 2 to line 3 = +x, x_3 = z_2 x z_3 = -x.
    np.testing.assert_allclose(frames[1:, :3, 0], [[0, -1, 0], [1, 0, 0], [-1, 0, 0], [-1, 0, 0]], atol=1e-15)


def test_colinear_axes_keep_the_previous_x():
    points = [[0, 0, 0], [0, 0, 0], [0, 0, 2], [0, 0, 5]]
    directions = [[1, 0, 0], [0, 0, 1], [0, 0, 3], [0, 0, -1]]
    chain = frames_from_axes(points, directions, ["revolute", "revolute", "prismatic", "revolute"])
    np.testing.assert_allclose(table(chain), [[0, 0, 0, 0], [0, math.pi / 2, 0, 0], [0, 0, 0, 0], [0, math.pi, 0, 0]],
                               atol=1e-15)
    frames = chain.forward(np.zeros(4))
    np.testing.assert_allclose(frames[2:, :3, 0], np.broadcast_to([0, -1, 0], (3, 3)), atol=1e-15)
    # Colinear first lines: some x perpendicular to them, the same for both.
    lone = frames_from_axes([[1, 2, 3], [1, 2, 4]], [[1, 1, 0], [1, 1, 0]])
    x = lone.forward(np.zeros(2))[1:, :3, 0]
    np.testing.assert_allclose(x[0], x[1], atol=1e-15)
    assert abs(x[0] @ unit(np.array([1.0, 1.0, 0.0]))) < 1e-15


def test_one_axis():
    chain = frames_from_axes([[1.0, 2.0, 3.0]], [[0.0, -2.0, 0.0]], "prismatic", names=["slide"])
    assert chain.n == 1 and chain.joints[0].name == "slide" and chain.joints[0].type == "prismatic"
    np.testing.assert_allclose(chain.base[:3, 2], [0, -1, 0])
    np.testing.assert_allclose(chain.base[:3, 3], [1, 2, 3])
    np.testing.assert_allclose(chain.tool_pose([0.5])[:3, 3], [1, 1.5, 3], atol=1e-15)
    assert [j.name for j in frames_from_axes([[0, 0, 0]] * 3, np.eye(3)).joints] == ["joint1", "joint2", "joint3"]


def test_puma560_axes_give_back_its_table():
    puma = PRESETS["puma560"]
    points, directions = axis_lines(puma, np.zeros(6))
    rebuilt = frames_from_axes(points, directions, convention="standard")
    got, published = np.abs(table(rebuilt)), np.abs(table(puma))
    np.testing.assert_allclose(got[:, 0], published[:, 0], atol=1e-12)  # |a|
    np.testing.assert_allclose(got[:, 1], published[:, 1], atol=1e-12)  # |alpha|
    # d_1 is the pedestal: frame 0 coincides with frame 1, so it moves into the base.
    np.testing.assert_allclose(got[1:, 2], published[1:, 2], atol=1e-12)
    assert got[0, 2] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(rebuilt.base[:3, 3], [0, 0, 26.45 * 0.0254], atol=1e-12)
    # Zero-angle offsets up to the sense of an x-axis (0 or pi).
    np.testing.assert_allclose(np.minimum(got[:, 3], math.pi - got[:, 3]), 0, atol=1e-12)


def test_tool_pose_is_kept():
    rng = np.random.default_rng(11)
    points, directions = make_lines(["random", "intersecting", "parallel"], rng)
    tool = rigid(rng)
    for convention in ("modified", "standard"):
        chain = frames_from_axes(points, directions, convention=convention, tool_pose=tool)
        np.testing.assert_allclose(chain.tool_pose(np.zeros(4)), tool, atol=1e-13)


# --- bad input -------------------------------------------------------------------------------

def test_bad_input_raises():
    good_p, good_d = np.zeros((2, 3)), np.eye(3)[:2]
    with pytest.raises(DegenerateGeometryError, match="directions"):
        frames_from_axes(good_p, [[0, 0, 1], [0, 0, 0]])
    bad = [
        ((np.zeros(3), np.eye(3)[0]), {}, "shape"),
        ((np.zeros((2, 2)), good_d), {}, "trailing shape"),
        ((good_p, np.eye(3)), {}, "shape of points"),
        ((np.zeros((0, 3)), np.zeros((0, 3))), {}, "at least one"),
        (([[0, 0, math.nan], [0, 0, 0]], good_d), {}, "NaN"),
        ((good_p, [[0, 0, math.inf], [1, 0, 0]]), {}, "NaN or infinite"),
        ((good_p, good_d), {"types": ["revolute", "spherical"]}, "types"),
        ((good_p, good_d), {"types": "ball"}, "types"),
        ((good_p, good_d), {"types": ["revolute"]}, "one string per axis"),
        ((good_p, good_d), {"names": ["a"]}, "one string per axis"),
        ((good_p, good_d), {"names": ["a", 2]}, "string"),
        ((good_p, good_d), {"convention": "craig"}, "convention"),
        ((good_p, good_d), {"tolerance": 0.0}, "tolerance"),
        ((good_p, good_d), {"tolerance": math.nan}, "tolerance"),
        ((good_p, good_d), {"tool_pose": np.zeros((4, 4))}, "tool_pose"),
    ]
    for args, kwargs, message in bad:
        with pytest.raises(InvalidInputError, match=message):
            frames_from_axes(*args, **kwargs)
    with pytest.raises(InvalidInputError, match="DHChain"):
        joint_axes("chain")
