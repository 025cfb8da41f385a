"""MoveIt planning scenes in exactly the YAML form MoveIt, robowflex and MotionBenchMaker write:
operations in message order, planes, meshes, cones, frames, list and mapping poses, the robot
state, the ACM and attached objects; the writer round-trips."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

import armplan as ap
from armplan.io import read_planning_scene, write_planning_scene

#: shared/scenes/moveit/shelf_example.scene.yaml, copied with the tests (written for them).
SHELF = Path(__file__).parent / "data" / "shelf_example.scene.yaml"
UR5_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]


def scene_file(tmp_path: Path, text: str, name: str = "scene.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def planes(ob: ap.model.scene.Obstacle) -> np.ndarray:
    """Face planes in a canonical row order (a hull's face order is the hull algorithm's)."""
    a = ob.half_spaces()
    return a[np.lexsort(np.round(a, 9).T[::-1])]


def names(scene: ap.Scene) -> list[str]:
    return [ob.name for ob in scene.obstacles]


def test_shared_shelf_example_loads_as_moveit_reads_it():
    loaded = read_planning_scene(SHELF)
    scene = loaded.scene
    assert loaded.name == "shelf_example" and loaded.robot_model_name == "ur5_robotiq85"
    assert "stray_box" not in names(scene), "REMOVE deletes the object added before it"
    assert not scene.contains_point([0.5, 0.0, 1.3])
    assert names(scene).count("shelf") == 4 and "pedestal" in names(scene) and "can" in names(scene)
    # The floor plane (0, 0, 1, 0): solid below z = 0, free above.
    assert scene.contains_point([2.0, -3.0, -0.01]) and not scene.contains_point([2.0, -3.0, 0.01])
    # The shelf's bottom board at z 0.9 + 0.15, turned 45° about z around (0, 0.75).
    assert scene.contains_point([0.0, 0.75, 1.05])
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    assert scene.contains_point([0.39 * c, 0.75 + 0.39 * s, 1.2]), "side wall at x = 0.39 in the shelf frame"
    assert loaded.joint_positions["elbow_joint"] == pytest.approx(1.2)
    assert loaded.acm.is_allowed("pedestal", "base_link") and not loaded.acm.is_allowed("base_link", "shoulder_link")
    assert loaded.acm.allowed_pairs() == {("base_link", "pedestal"), ("pedestal", "shoulder_link")}
    ur5 = ap.robots.ur5()
    if list(ur5.joint_names) == UR5_JOINTS:
        np.testing.assert_allclose(loaded.start_q_for(ur5), [0.0, -1.57, 1.2, -1.2, -1.57, 0.0])
    assert len(ap.Scene.from_file(SHELF)) == len(scene)


OPERATIONS = """\
    name: operations
    world:
      collision_objects:
        - id: crate
          header: {frame_id: world}
          pose: {position: {x: 1.0, y: 0.0, z: 0.0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
          primitives: [{type: 1, dimensions: [0.2, 0.2, 0.2]}]
          primitive_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]
          subframe_names: [lid]
          subframe_poses: [{position: [0, 0, 0.1], orientation: [0, 0, 0, 1]}]
        - id: crate
          operation: 2        # APPEND: a second box, 0.5 m above the crate's origin
          header: {frame_id: crate}
          primitives: [{type: box, dimensions: [0.1, 0.1, 0.1]}]
          primitive_poses: [{position: [0, 0, 0.5], orientation: [0, 0, 0, 1]}]
        - id: crate
          operation: 3        # MOVE: the whole object (both shapes) to y = 2
          header: {frame_id: world}
          pose: {position: [1.0, 2.0, 0.0], orientation: [0, 0, 0, 1]}
        - id: ball
          header: {frame_id: crate/lid}     # a subframe of the moved crate
          primitives: [{type: 2, dimensions: [0.05]}]
          primitive_poses: [{position: [0, 0, 0.05], orientation: [0, 0, 0, 1]}]
        - id: ghost
          header: {frame_id: ""}
          primitives: [{type: 1, dimensions: [0.1, 0.1, 0.1]}]
          primitive_poses: [{position: [-1, -1, -1], orientation: [0, 0, 0, 1]}]
        - id: ghost
          operation: 1        # REMOVE
"""


def test_add_append_move_remove_in_message_order(tmp_path):
    scene = read_planning_scene(scene_file(tmp_path, OPERATIONS)).scene
    assert names(scene) == ["crate", "crate", "ball"]
    assert scene.contains_point([1.0, 2.0, 0.0]) and not scene.contains_point([1.0, 0.0, 0.0]), "moved"
    assert scene.contains_point([1.0, 2.0, 0.5]), "the appended box moved with the crate"
    assert scene.contains_point([1.0, 2.0, 0.15]), "the ball sits on the moved crate's lid"
    assert not scene.contains_point([-1, -1, -1]), "removed"


def test_add_replaces_an_object_of_the_same_id_and_remove_all(tmp_path):
    text = """\
        world:
          collision_objects:
            - {id: a, primitives: [{type: 1, dimensions: [1, 1, 1]}], primitive_poses: [{position: [0, 0, 0]}]}
            - {id: a, primitives: [{type: 1, dimensions: [1, 1, 1]}], primitive_poses: [{position: [5, 0, 0]}]}
        """
    scene = read_planning_scene(scene_file(tmp_path, text)).scene
    assert len(scene) == 1 and scene.contains_point([5, 0, 0]) and not scene.contains_point([0, 0, 0])
    text = text.rstrip(" ") + "            - {id: '', operation: 1}\n"
    assert len(read_planning_scene(scene_file(tmp_path, text, "all.yaml")).scene) == 0


def test_frames_fixed_transforms_and_the_robot_base(tmp_path):
    text = """\
        fixed_frame_transforms:
          - header: {frame_id: world}
            child_frame_id: table
            transform: {translation: [0, 0, 0.7], rotation: [0, 0, 0.7071068, 0.7071068]}
        world:
          collision_objects:
            - id: on_table
              header: {frame_id: table}
              primitives: [{type: 1, dimensions: [0.1, 0.1, 0.1]}]
              primitive_poses: [{position: [1.0, 0, 0.05], orientation: [0, 0, 0, 1]}]
            - id: at_base
              header: {frame_id: base_link}
              primitives: [{type: 1, dimensions: [0.1, 0.1, 0.1]}]
              primitive_poses: [{position: [0.5, 0, 0], orientation: [0, 0, 0, 1]}]
        """
    path = scene_file(tmp_path, text)
    # Unplaced, the base is at the world origin (as a Robot's is by default).
    assert read_planning_scene(path).scene.contains_point([0.5, 0, 0])
    with pytest.raises(ap.SceneError, match=r"collision_objects\[1\]\.header\.frame_id.*'base_link'.*world_from_base"):
        read_planning_scene(path, base_frame="base")
    # The UR5 + Robotiq's base: 0.9144 m up the pedestal, turned by 1.57 rad.
    world_from_base = ap.pose_from_xyz_rpy([0, 0, 0.9144], [0, 0, 1.57])
    loaded = read_planning_scene(path, world_from_base=world_from_base)
    scene = loaded.scene
    assert scene.contains_point([0.0, 1.0, 0.75]), "table turned 90° about z: its x axis is the world's y"
    at_base = world_from_base @ [0.5, 0, 0, 1]
    assert scene.contains_point(at_base[:3])
    np.testing.assert_allclose(loaded.frames["table"][:3, 3], [0, 0, 0.7])


def test_planes_are_clipped_half_spaces_and_searches_work_above_a_floor(tmp_path):
    text = """\
        world:
          collision_objects:
            - id: floor
              header: {frame_id: world}
              planes: [{coef: [0, 0, 1, 0]}]
              plane_poses: [{position: [0, 0, -0.1], orientation: [0, 0, 0, 1]}]
            - id: slope          # solid where x + z < 0 in a frame shifted 10 m along x
              planes: [[1, 0, 1, 0]]
              plane_poses: [{position: [10, 0, 0], orientation: [0, 0, 0, 1]}]
        """
    scene = read_planning_scene(scene_file(tmp_path, text)).scene
    assert isinstance(scene.obstacles[0], ap.HalfSpace)
    floor, slope = (ap.Scene([ob]) for ob in scene.obstacles)
    assert floor.contains_point([3, 4, -0.11]) and not floor.contains_point([3, 4, -0.09])
    assert slope.contains_point([9.0, 0, 0.5]) and not slope.contains_point([9.0, 0, 1.5])
    # Bounded: nothing beyond the documented clipping cube is solid.
    assert not floor.contains_point([0, 0, -60.0])
    floor = floor.with_inflation(0.05)
    np.testing.assert_allclose(floor.distance_to_points([[0.3, 0.2, 0.4], [-2, 1, 0.9]]), [0.5, 1.0], atol=1e-12)
    result = ap.search.improved_astar(floor, [0.0, 0.0, 0.2], [1.0, 0.5, 0.3], step=0.05, goal_tolerance=0.05)
    assert result.status.name == "SUCCESS"
    assert np.all(result.points[:, 2] > -0.05), "the path stays above the inflated floor"
    grid = ap.search.grid_astar(floor, [0.0, 0.0, 0.2], [1.0, 0.5, 0.3], step=0.05, goal_tolerance=0.05)
    assert grid.status.name == "SUCCESS"


def test_a_plan_above_a_floor_still_works():
    robot = ap.robots.ur5()
    floor = ap.Scene([ap.HalfSpace(normal=[0, 0, 1], offset=-0.2)])
    start = np.array([0.0, -1.2, 1.2, -1.5, -1.57, 0.0])
    goal = robot.fk(np.array([1.2, -1.2, 1.2, -1.5, -1.57, 0.0]))
    result = ap.plan(robot, floor, start=start, goal=goal)
    assert result, f"{result.status.name}: {result.message}"


L_MESH = """\
    world:
      collision_objects:
        - id: ell
          header: {frame_id: world}
          meshes:
            - vertices: %s
              triangles: %s
          mesh_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]
"""


def l_mesh() -> tuple[list[list[float]], list[dict[str, list[int]]]]:
    """An L-shaped prism (closed, consistently wound): its hull fills the corner at (1.3, ·, 1.3)."""
    outline = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    verts = [[float(x), float(y), float(z)] for y in (0, 1) for x, z in outline]
    n = len(outline)
    tris = []
    for q in ([0, 1, 2, 3], [0, 3, 4, 5]):
        tris += [[q[0], q[2], q[1]], [q[0], q[3], q[2]], [q[0] + n, q[1] + n, q[2] + n], [q[0] + n, q[2] + n, q[3] + n]]
    for i in range(n):
        j = (i + 1) % n
        tris += [[i, j, j + n], [i, j + n, i + n]]
    return verts, [{"vertex_indices": t} for t in tris]


def test_meshes_load_as_hulls_or_decomposed_on_request(tmp_path):
    verts, tris = l_mesh()
    path = scene_file(tmp_path, L_MESH % (verts, tris))
    corner, inside = [1.3, 0.5, 1.3], [0.5, 0.5, 0.5]
    hull = ap.Scene.from_file(path)
    assert len(hull) == 1 and hull.contains_point(corner) and hull.contains_point(inside)
    pieces = ap.Scene.from_file(path, mesh="decompose")
    assert len(pieces) >= 2 and not pieces.contains_point(corner) and pieces.contains_point(inside)
    assert set(names(pieces)) == {"ell"}
    with pytest.raises(ap.SceneError, match="mesh must be"):
        read_planning_scene(path, mesh="voxels")  # type: ignore[arg-type]


def test_cone_tip_up_as_geometric_shapes_defines_it(tmp_path):
    text = """\
        world:
          collision_objects:
            - id: cone
              primitives: [{type: 4, dimensions: [1.0, 0.25]}]     # height, radius
              primitive_poses: [{position: [0, 0, 2], orientation: [1, 0, 0, 0]}]   # turned upside down
        """
    scene = read_planning_scene(scene_file(tmp_path, text)).scene
    assert isinstance(scene.obstacles[0], ap.Cone)
    # Upside down: the base disc is at z = 2.5, the tip at z = 1.5.
    assert scene.contains_point([0.24, 0, 2.49]) and scene.contains_point([0, 0, 1.52])
    assert not scene.contains_point([0.2, 0, 1.55])


def test_robot_state_and_attached_objects(tmp_path):
    text = """\
        robot_state:
          joint_state: {name: [a, b], position: [0.1, 0.2]}
          attached_collision_objects:
            - link_name: tool0
              touch_links: [robotiq_85_left_finger_tip_link]
              weight: 0.3
              object:
                id: part
                header: {frame_id: tool0}
                primitives: [{type: 3, dimensions: [0.1, 0.02]}]
                primitive_poses: [{position: [0, 0, 0.05], orientation: [0, 0, 0, 1]}]
        world: {collision_objects: []}
        """
    path = scene_file(tmp_path, text)
    loaded = read_planning_scene(path)
    (part,) = loaded.attached
    assert (part.link_name, part.id, part.touch_links, part.weight_kg) == ("tool0", "part", ("robotiq_85_left_finger_tip_link",), 0.3)
    assert isinstance(part.obstacles[0], ap.Cylinder) and part.obstacles[0].center == (0.0, 0.0, 0.05)
    assert loaded.joint_positions == {"a": 0.1, "b": 0.2}
    with pytest.raises(ap.SceneError, match="no position for the robot's joints"):
        loaded.start_q_for(ap.robots.ur5())
    # A Scene alone would plan without the attached part: refused, not dropped.
    with pytest.raises(ap.SceneError, match=r"attached_collision_objects.*'part'.*read_planning_scene"):
        ap.Scene.from_file(path)


def test_writer_round_trips(tmp_path):
    verts, tris = l_mesh()
    original = read_planning_scene(scene_file(tmp_path, OPERATIONS))
    extra = ap.Scene([*original.scene.obstacles, ap.Cone(center=[0, 1, 1], radius=0.1, height=0.3, rpy=[0.3, 0, 0], name="cone"),
                      ap.HalfSpace(normal=[0, 0, 1], offset=-0.1, name="floor"),
                      ap.ConvexPolyhedron(vertices=verts, name="hull"),
                      ap.Cylinder(center=[2, 0, 0], radius=0.1, height=0.5, name="")])
    first = ap.io.PlanningSceneFile(scene=extra, name="rt", robot_model_name="ur5", joint_positions={"j": 0.5},
                                    acm=ap.io.AllowedCollisionMatrix(("x", "y"), ((False, True), (True, False))))
    path = tmp_path / "written.yaml"
    write_planning_scene(path, first)
    text = path.read_text()
    assert "position: [" in text and "orientation: [" in text, "poses written as lists"
    again = read_planning_scene(path)
    assert (again.name, again.robot_model_name, again.joint_positions) == ("rt", "ur5", {"j": 0.5})
    assert again.acm.allowed_pairs() == {("x", "y")}
    assert len(again.scene) == len(extra)
    for a, b in zip(extra.obstacles, again.scene.obstacles):
        assert type(a) is type(b)
        np.testing.assert_allclose(planes(a), planes(b), atol=1e-9)
    assert again.scene.digest() == read_planning_scene(path).scene.digest()
    # Writing what was read gives the same shapes again (poses to rounding).
    write_planning_scene(tmp_path / "again.yaml", again)
    third = read_planning_scene(tmp_path / "again.yaml")
    for a, b in zip(again.scene.obstacles, third.scene.obstacles):
        np.testing.assert_allclose(planes(a), planes(b), atol=1e-12)


BAD = [
    ("world: {collision_objects: [{id: a, colour: red}]}", r"collision_objects\[0\]\.colour"),
    ("world: {collision_objects: [{id: a, operation: 7}]}", r"collision_objects\[0\]\.operation.*got 7"),
    ("world: {collision_objects: [{id: a, operation: 3, pose: {position: [0, 0, 0]}}]}", r"MOVE of 'a'.*not in the scene"),
    ("world: {collision_objects: [{id: a, operation: 1}]}", r"REMOVE of 'a'"),
    ("world: {collision_objects: [{id: a, header: {frame_id: nowhere}, primitives: [{type: 1, dimensions: [1, 1, 1]}],"
     " primitive_poses: [{position: [0, 0, 0]}]}]}", r"collision_objects\[0\]\.header\.frame_id.*'nowhere'"),
    ("world: {collision_objects: [{id: a, primitives: [{type: 5, dimensions: [1]}], primitive_poses: [{}]}]}",
     r"primitives\[0\].*unsupported primitive type 5"),
    ("world: {collision_objects: [{id: a, primitives: [{type: 1, dimensions: [1, 1, 1]}], primitive_poses:"
     " [{position: {x: 0, y: 0}}]}]}", r"primitive_poses\[0\]\.position.*keys"),
    ("world: {collision_objects: [{id: a, primitives: [{type: 1, dimensions: [1, 1, 1]}], primitive_poses:"
     " [{position: [0, 0, 0], orientation: [0, 0, 0, 0]}]}]}", r"primitive_poses\[0\].*non-zero quaternion"),
    ("world: {collision_objects: [{id: a, primitives: [{type: 1, dimensions: [1, 0, 1]}], primitive_poses: [{}]}]}",
     r"primitives\[0\].*Box\.size"),
    ("world: {collision_objects: [{id: a, planes: [[0, 0, 0, 1]], plane_poses: [{}]}]}", r"planes\[0\]\.coef.*non-zero"),
    ("world: {collision_objects: [{id: a, planes: [[0, 0, 1, 100]], plane_poses: [{}]}]}", r"planes\[0\].*outside the clipping cube"),
    ("world: {collision_objects: [{id: a, meshes: [{vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles: [[0, 1, 2]]}],"
     " mesh_poses: [{}]}]}", r"meshes\[0\].*vertices"),
    ("world: {collision_objects: [{id: a, meshes: [{vertices: [[0, 0, 0]], triangles: [[0, 1, 2]]}], mesh_poses: [{}]}]}",
     r"meshes\[0\]\.triangles.*\[0, 1\)"),
    ("link_padding: [{link_name: forearm_link, padding: 0.02}]\nworld: {}", r"link_padding\[0\].*forearm_link"),
    ("robot_state: {joint_state: {name: [a], position: [1, 2]}}\nworld: {}", r"joint_state.*1 names but 2 positions"),
    ("allowed_collision_matrix: {entry_names: [a, b], entry_values: [[false]]}\nworld: {}", r"entry_values"),
    ("fixed_frame_transforms: [{header: {frame_id: nowhere}, child_frame_id: x}]\nworld: {}",
     r"fixed_frame_transforms\[0\]\.header\.frame_id.*'nowhere'"),
    ("world: {collision_objects: [{id: a, primitives: [{type: 1, dimensions: [1, .nan, 1]}], primitive_poses: [{}]}]}",
     r"dimensions\[1\]"),
]


@pytest.mark.parametrize("text,pattern", BAD, ids=[b[1][:40] for b in BAD])
def test_what_cannot_be_represented_is_a_scene_error_naming_file_path_and_value(tmp_path, text, pattern):
    path = scene_file(tmp_path, text + "\n", "bad.yaml")
    with pytest.raises(ap.SceneError, match=pattern) as info:
        read_planning_scene(path)
    assert "bad.yaml" in str(info.value)


def test_thin_tilted_plate_hull_stays_a_plate():
    plate = ap.Box(center=[0, 0, 0], size=[7.0, 0.01, 10.0], rpy=[0.0, 1.0, 0.0])
    verts, _ = ap.Scene([plate]).obstacle_mesh(0)
    hull = ap.ConvexPolyhedron(vertices=verts)
    assert len(hull.half_spaces()) == 6
    scene = ap.Scene([hull])
    assert scene.contains_point([0, 0, 0]) and not scene.contains_point([0, 0.006, 0])
    np.testing.assert_allclose(scene.distance_to_points([[0, 1.0, 0]]), [0.995], atol=1e-9)
