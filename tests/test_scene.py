"""Scene geometry against brute-force oracles: explicit half-space math and dense sampling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

import armplan as ap


def box_frame(center, size, rpy):
    return np.asarray(center, float), np.asarray(size, float) / 2, Rotation.from_euler("xyz", rpy).as_matrix()


def box_sdf(points, center, half, rot):
    """Exact signed distance to a box, in its own frame."""
    local = (points - center) @ rot
    q = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(q, 0), axis=1)
    inside = np.minimum(q.max(axis=1), 0)
    return outside + inside


def random_boxes(rng, n):
    return [
        (rng.uniform(-5, 5, 3), rng.uniform(0.3, 3, 3), rng.uniform(-np.pi, np.pi, 3))
        for _ in range(n)
    ]


def test_contains_points_matches_half_space_oracle_on_thousands_of_rotated_boxes():
    rng = np.random.default_rng(0)
    for trial in range(300):
        c, s, rpy = random_boxes(rng, 1)[0]
        margin = rng.uniform(0, 0.5)
        scene = ap.Scene([ap.Box(center=c, size=s, rpy=rpy)], inflation=margin)
        pts = rng.uniform(-8, 8, (400, 3))
        center, half, rot = box_frame(c, s, rpy)
        local = (pts - center) @ rot
        expected = np.all(np.abs(local) < half + margin, axis=1)
        np.testing.assert_array_equal(scene.contains_points(pts), expected, err_msg=f"trial {trial}")


def test_contains_points_matches_hull_equations_on_random_hulls():
    rng = np.random.default_rng(1)
    for _ in range(200):
        verts = rng.normal(size=(rng.integers(4, 30), 3)) * rng.uniform(0.5, 3)
        hull = ConvexHull(verts)
        scene = ap.Scene([ap.ConvexPolyhedron(vertices=verts)])
        pts = rng.uniform(-4, 4, (300, 3))
        # Qhull's facet equations: n·x + d <= 0 inside. Skip points within 1e-9 of a face.
        vals = pts @ hull.equations[:, :3].T + hull.equations[:, 3]
        clear = np.all(np.abs(vals) > 1e-9, axis=1)
        expected = np.all(vals < 0, axis=1)
        np.testing.assert_array_equal(scene.contains_points(pts)[clear], expected[clear])


def test_point_distance_matches_exact_box_sdf_across_many_obstacles():
    rng = np.random.default_rng(2)
    boxes = random_boxes(rng, 40)
    scene = ap.Scene([ap.Box(center=c, size=s, rpy=r) for c, s, r in boxes])
    pts = rng.uniform(-8, 8, (3000, 3))
    expected = np.min([box_sdf(pts, *box_frame(c, s, r)) for c, s, r in boxes], axis=0)
    np.testing.assert_allclose(scene.distance_to_points(pts), expected, atol=1e-9)


def test_segment_distance_and_collision_match_dense_sampling():
    rng = np.random.default_rng(3)
    boxes = random_boxes(rng, 6)
    scene = ap.Scene([ap.Box(center=c, size=s, rpy=r) for c, s, r in boxes], inflation=0.2)
    frames = [box_frame(c, s, r) for c, s, r in boxes]
    p0 = rng.uniform(-7, 7, (300, 3))
    p1 = p0 + rng.normal(size=(300, 3)) * 3
    t = np.linspace(0, 1, 3001)
    got_d = scene.distance_to_segments(p0, p1)
    got_hit = scene.segments_collide(p0, p1)
    for i in range(len(p0)):
        samples = p0[i] + t[:, None] * (p1[i] - p0[i])
        sdf = np.min([box_sdf(samples, *f) for f in frames], axis=0)
        if sdf.min() > 0:
            assert got_d[i] <= sdf.min() + 1e-7
            assert got_d[i] >= sdf.min() - 5e-3
        else:
            assert got_d[i] <= 1e-7
        inflated_hit = bool(np.any(sdf < 0.2 - 1e-6))
        # The inflated box is the sharp-cornered box grown by 0.2: it contains the rounded
        # offset (sdf < 0.2), so a hit of the rounded offset is always a hit.
        if inflated_hit:
            assert got_hit[i]


def test_inflated_box_is_a_bigger_box():
    scene = ap.Scene([ap.Box(center=[0, 0, 0], size=[2, 2, 2])], inflation=0.5)
    verts, faces = scene.obstacle_mesh(0, inflated=True)
    assert len(faces) == 6
    np.testing.assert_allclose(np.abs(verts), 1.5, atol=1e-12)
    raw, _ = scene.obstacle_mesh(0)
    np.testing.assert_allclose(np.abs(raw), 1.0, atol=1e-12)


def test_cylinder_and_sphere_are_conservative():
    rng = np.random.default_rng(4)
    cyl = ap.Cylinder(center=[1, 2, 3], radius=0.5, height=1.0, rpy=[0.3, -0.2, 1.0])
    sph = ap.Sphere(center=[-1, 0, 0], radius=0.7)
    scene = ap.Scene([cyl, sph])
    # Points of the true solids are inside the polyhedra.
    u = rng.uniform(-1, 1, (2000, 3))
    in_ball = sph.center + 0.7 * u[np.linalg.norm(u, axis=1) <= 1] * 0.999
    assert scene.contains_points(in_ball).all()
    r = 0.5 * np.sqrt(rng.uniform(0, 1, 2000)) * 0.999
    a = rng.uniform(0, 2 * np.pi, 2000)
    z = rng.uniform(-0.5, 0.5, 2000) * 0.999
    local = np.c_[r * np.cos(a), r * np.sin(a), z]
    world = np.asarray(cyl.center) + local @ ap.rotation_from_rpy(cyl.rpy).T
    assert scene.contains_points(world).all()


def test_empty_scene():
    scene = ap.Scene()
    assert len(scene) == 0
    assert scene.bounds() is None
    assert not scene.contains_point([0, 0, 0])
    assert scene.distance_to_points(np.zeros((2, 3))).tolist() == [np.inf, np.inf]
    d, i, _ = scene.nearest_to_segment([0, 0, 0], [1, 1, 1])
    assert d == np.inf and i == -1


def test_thousand_obstacle_scene_agrees_with_brute_force():
    rng = np.random.default_rng(5)
    boxes = [(rng.uniform(0, 100, 3), rng.uniform(0.5, 3, 3), (0, 0, 0)) for _ in range(1000)]
    scene = ap.Scene([ap.Box(center=c, size=s) for c, s, _ in boxes], inflation=0.25)
    pts = rng.uniform(0, 100, (5000, 3))
    expected = np.zeros(len(pts), bool)
    for c, s, _ in boxes:
        expected |= np.all(np.abs(pts - c) < s / 2 + 0.25, axis=1)
    np.testing.assert_array_equal(scene.contains_points(pts), expected)


@settings(max_examples=150, deadline=None)
@given(
    center=st.lists(st.floats(-10, 10), min_size=3, max_size=3),
    size=st.lists(st.floats(0.01, 10), min_size=3, max_size=3),
    rpy=st.lists(st.floats(-4, 4), min_size=3, max_size=3),
    point=st.lists(st.floats(-20, 20), min_size=3, max_size=3),
)
def test_hypothesis_box_point_distance(center, size, rpy, point):
    scene = ap.Scene([ap.Box(center=center, size=size, rpy=rpy)])
    p = np.asarray([point], float)
    expected = box_sdf(p, *box_frame(center, size, rpy))
    np.testing.assert_allclose(scene.distance_to_points(p), expected, atol=1e-7)
    assert scene.contains_points(p)[0] == (expected[0] < -1e-9) or abs(expected[0]) < 1e-9


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: ap.Box(center=[0, 0, 0], size=[1, 0, 1]), r"Box.size"),
        (lambda: ap.Box(center=[0, np.nan, 0], size=[1, 1, 1]), r"Box.center"),
        (lambda: ap.Box(center=[0, 0], size=[1, 1, 1]), r"Box.center must have shape \(3,\)"),
        (lambda: ap.ConvexPolyhedron(vertices=np.zeros((3, 3))), r"at least 4"),
        (lambda: ap.Scene([ap.ConvexPolyhedron(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])]), r"span no volume"),
        (lambda: ap.Scene([ap.ConvexPolyhedron(vertices=[[0, 0, 0]] * 5)]), r"span no volume"),
        (lambda: ap.Cylinder(center=[0, 0, 0], radius=-1, height=1), r"Cylinder.radius"),
        (lambda: ap.Sphere(center=[0, 0, 0], radius=0), r"Sphere.radius"),
        (lambda: ap.Scene([], inflation=-0.1), r"inflation"),
        (lambda: ap.Scene(["box"]), r"obstacles\[0\]"),
    ],
)
def test_bad_obstacles_raise_typed_errors_naming_the_field(make, match):
    with pytest.raises(ap.InvalidInputError, match=match):
        make()


def test_bad_query_arrays():
    scene = ap.Scene([ap.Box(center=[0, 0, 0], size=[1, 1, 1])])
    with pytest.raises(ap.InvalidInputError, match=r"points must have shape \(N, 3\)"):
        scene.contains_points(np.zeros((4, 2)))
    with pytest.raises(ap.InvalidInputError, match=r"p0 must be finite"):
        scene.segment_collides([np.inf, 0, 0], [0, 0, 0])
    with pytest.raises(ap.InvalidInputError, match=r"p1"):
        scene.segments_collide(np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(ap.InvalidInputError, match=r"points must be numeric"):
        scene.distance_to_points([["a", "b", "c"]])


def test_huge_coordinates_do_not_break_queries():
    scene = ap.Scene([ap.Box(center=[1e12, 1e12, 1e12], size=[1e9, 1e9, 1e9])])
    assert scene.contains_point([1e12, 1e12, 1e12])
    assert not scene.contains_point([0, 0, 0])
    assert np.isfinite(scene.distance_to_points(np.zeros((1, 3))))[0]


def test_thin_tilted_plate_is_a_solid():
    """Regression (hypothesis): a 1 cm plate of 7 x 10, tilted, once collapsed to a flat hull."""
    plate = ap.Box(center=[0, 0, 0], size=[7.0, 0.01, 10.0], rpy=[0.0, 1.0, 0.0])
    scene = ap.Scene([plate])
    assert scene.contains_point([0, 0, 0])
    np.testing.assert_allclose(scene.distance_to_points(np.zeros((1, 3))), [-0.005], atol=1e-12)
    corners = ap.Scene([plate])._core.obstacle_vertices(0, False)
    hull = ap.Scene([ap.ConvexPolyhedron(vertices=corners)])
    assert hull.contains_point([0, 0, 0])
