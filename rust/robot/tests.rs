//! Tests of the model on the UR5 + Robotiq description (shipped in the Python package) and
//! on bad robot files written here.

use std::path::{Path, PathBuf};

use super::*;
use crate::error::CoreError;
use crate::geometry::{ConvexPolyhedron, Scene};
use crate::math::{Point3, Rotation3, Vector3};

fn ur5_robotiq_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf")
}

fn load(options: &UrdfOptions) -> LoadedRobot {
    load_urdf(&ur5_robotiq_urdf(), options).unwrap()
}

#[test]
fn ur5_robotiq_loads_with_no_argument_gripper_on_the_last_joint() {
    let r = load(&UrdfOptions::default());
    let names: Vec<&str> = r.chain.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names.first(), Some(&"base_link"));
    assert_eq!(names.last(), Some(&"tool0"));
    assert_eq!(r.root_link, "offset_link");
    // The pedestal is folded into world_from_base: 0.9144 m up.
    assert!((r.chain.world_from_base().translation.z - 0.9144).abs() < 1e-12);
    let links = r.collision.links();
    for g in [
        "robotiq_85_base_link",
        "robotiq_85_left_finger_tip_link",
        "fts_robotside",
        "ee_link",
    ] {
        let l = links.iter().find(|l| l.name == g).unwrap();
        assert_eq!(l.frame, 6, "{g}");
    }
    assert_eq!(links.len(), 7 + 1 + 1 + 9);
    assert!(matches!(r.collision.acm_source(), AcmSource::Srdf(_)));
}

#[test]
fn srdf_pairs_are_not_checked_and_others_are() {
    let r = load(&UrdfOptions::default());
    let pairs = r.collision.collision_pairs();
    let has = |a: &str, b: &str| {
        pairs
            .iter()
            .any(|(x, y)| (x == a && y == b) || (x == b && y == a))
    };
    // Disabled in the SRDF ("Adjacent").
    assert!(!has("base_link", "shoulder_link"));
    assert!(!has("upper_arm_link", "forearm_link"));
    // A real risk the old "3 frames apart" rule never checked, and the gripper vs the arm.
    assert!(has("robotiq_85_left_finger_tip_link", "upper_arm_link"));
    assert!(has("robotiq_85_base_link", "base_link"));
}

#[test]
fn every_shape_is_inside_its_link_bounds() {
    let r = load(&UrdfOptions::default());
    for l in r.collision.links() {
        for (link_from_shape, s) in &l.shapes {
            let (pts, rho) = s.bounding_points();
            for p in pts {
                let w = link_from_shape * p;
                assert!((w - l.bounding_sphere.center).norm() + rho <= l.bounding_sphere.radius);
                let seg = |a: &Point3, b: &Point3, x: &Point3| {
                    let ab = b - a;
                    let t = if ab.norm_squared() > 0.0 {
                        ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    (x - (a + ab * t)).norm()
                };
                assert!(seg(&l.capsule.p0, &l.capsule.p1, &w) + rho <= l.capsule.radius + 1e-12);
            }
        }
    }
}

fn box_scene(center: Point3, size: Vector3) -> Scene {
    let b = ConvexPolyhedron::from_box(&center, &size, &Rotation3::identity()).unwrap();
    Scene::new(vec![b], 0.0).unwrap()
}

#[test]
fn a_box_around_the_gripper_is_a_contact_named_by_the_gripper_link() {
    let r = load(&UrdfOptions::default());
    let q = [0.0, -1.2, 1.0, -1.4, -1.57, 0.0];
    let poses = r.collision.link_poses(&r.chain, &q);
    let links = r.collision.links();
    let i = links
        .iter()
        .position(|l| l.name == "robotiq_85_left_finger_tip_link")
        .unwrap();
    let tip = poses[i] * links[i].bounding_sphere.center;
    let scene = box_scene(tip, Vector3::new(0.02, 0.02, 0.02));
    let hit = r.collision.contact(&r.chain, &q, &scene).unwrap();
    assert!(hit.gap.distance_m < 0.0);
    assert!(links[hit.link].name.starts_with("robotiq_85"));
    // The same box 30 cm away is no contact, and its clearance is about right.
    let far = box_scene(
        tip + Vector3::new(0.0, 0.0, 0.5),
        Vector3::new(0.02, 0.02, 0.02),
    );
    let c = r.collision.state_clearance(&r.chain, &q, &far, 1.0);
    assert!(c.min_distance_m() > 0.0);
    assert!(r.collision.contact(&r.chain, &q, &far).is_none());
}

#[test]
fn computed_matrix_disables_adjacent_and_rigid_pairs_and_keeps_risky_ones() {
    let r = load(&UrdfOptions {
        srdf: SrdfChoice::Compute,
        acm_samples: 300,
        ..UrdfOptions::default()
    });
    let allowed = r.collision.allowed_pairs();
    let reason = |a: &str, b: &str| {
        allowed
            .iter()
            .find(|p| (p.links.0 == a && p.links.1 == b) || (p.links.0 == b && p.links.1 == a))
            .map(|p| p.reason.clone())
    };
    assert_eq!(
        reason("base_link", "shoulder_link").as_deref(),
        Some("Adjacent")
    );
    assert_eq!(
        reason("robotiq_85_base_link", "robotiq_85_left_finger_link").as_deref(),
        Some("Rigid")
    );
    assert!(reason("forearm_link", "robotiq_85_base_link").is_none());
    assert!(matches!(
        r.collision.acm_source(),
        AcmSource::Sampled { samples: 300, .. }
    ));
    // Deterministic: the same matrix again.
    let again = load(&UrdfOptions {
        srdf: SrdfChoice::Compute,
        acm_samples: 300,
        ..UrdfOptions::default()
    });
    assert_eq!(again.collision.allowed_pairs(), allowed);
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armplan_robot_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped URDF with its mesh paths pointing into `dir` (meshes copied or broken there).
fn urdf_in(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let src = std::fs::read_to_string(ur5_robotiq_urdf()).unwrap();
    let data = ur5_robotiq_urdf().parent().unwrap().to_path_buf();
    let xml = src
        .replace(
            "package://meshes/",
            &format!("file://{}/meshes/", data.display()),
        )
        .replace("\"meshes/", &format!("\"file://{}/meshes/", data.display()));
    let p = dir.join("robot.urdf");
    std::fs::write(&p, edit(xml)).unwrap();
    p
}

fn robot_file_error(e: &CoreError) -> (&str, &str) {
    match e {
        CoreError::RobotFile {
            file,
            element,
            reason,
        } => {
            let _ = reason;
            (file.as_str(), element.as_str())
        }
        other => panic!("expected a RobotFile error, got {other:?}"),
    }
}

#[test]
fn missing_mesh_names_the_urdf_and_the_link() {
    let d = temp_dir("missing");
    let p = urdf_in(&d, |x| {
        x.replace("collision/forearm.stl", "collision/nope.stl")
    });
    let e = load_urdf(&p, &UrdfOptions::default()).unwrap_err();
    let (file, element) = robot_file_error(&e);
    assert!(file.ends_with("nope.stl"), "{e}");
    assert!(element.contains("forearm_link"), "{e}");
}

#[test]
fn truncated_and_degenerate_stl_are_typed_errors() {
    let d = temp_dir("truncated");
    let bytes = std::fs::read(
        ur5_robotiq_urdf()
            .parent()
            .unwrap()
            .join("meshes/ur5/collision/wrist1.stl"),
    )
    .unwrap();
    std::fs::write(d.join("cut.stl"), &bytes[..bytes.len() / 2]).unwrap();
    let e = load_mesh(&d.join("cut.stl"), [1.0; 3], "link 'x' collision[0]").unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    // A flat STL (one triangle): no volume.
    let flat = "solid f\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid f\n";
    std::fs::write(d.join("flat.stl"), flat).unwrap();
    let p = urdf_in(&d, |x| {
        x.replace(
            &format!(
                "file://{}/meshes/ur5/collision/wrist2.stl",
                ur5_robotiq_urdf().parent().unwrap().display()
            ),
            &d.join("flat.stl").display().to_string(),
        )
    });
    let e = load_urdf(&p, &UrdfOptions::default()).unwrap_err();
    let (file, element) = robot_file_error(&e);
    assert!(
        file.ends_with("flat.stl") && element.contains("wrist_2_link"),
        "{e}"
    );
}

#[test]
fn srdf_naming_an_unknown_link_is_a_typed_error() {
    let d = temp_dir("srdf");
    let p = urdf_in(&d, |x| x);
    let srdf = d.join("robot.srdf");
    std::fs::write(
        &srdf,
        "<robot name='r'><disable_collisions link1='base_link' link2='no_such_link' reason='Never'/></robot>",
    )
    .unwrap();
    let e = load_urdf(&p, &UrdfOptions::default()).unwrap_err();
    let (file, element) = robot_file_error(&e);
    assert!(
        file.ends_with("robot.srdf") && element.contains("disable_collisions[0]"),
        "{e}"
    );
    assert!(e.to_string().contains("no_such_link"));
}

#[test]
fn a_chain_that_is_not_6r_is_a_robot_model_error_naming_the_joints() {
    let d = temp_dir("not6r");
    let p = urdf_in(&d, |x| {
        x.replacen(
            "name=\"wrist_3_joint\" type=\"revolute\"",
            "name=\"wrist_3_joint\" type=\"fixed\"",
            1,
        )
    });
    let e = load_urdf(&p, &UrdfOptions::default()).unwrap_err();
    assert!(matches!(e, CoreError::RobotModel { .. }), "{e}");
    assert!(e.to_string().contains("wrist_2_joint"), "{e}");
}

#[test]
fn vhacd_on_request_gives_several_parts_inside_the_hull_bound() {
    let d = temp_dir("vhacd");
    let mesh = ur5_robotiq_urdf()
        .parent()
        .unwrap()
        .join("meshes/ur5/collision/forearm.stl");
    let _ = d;
    let hull = load_urdf(&ur5_robotiq_urdf(), &UrdfOptions::default()).unwrap();
    let fore = hull
        .collision
        .links()
        .iter()
        .find(|l| l.name == "forearm_link")
        .unwrap()
        .clone();
    let tm = load_mesh(&mesh, [1.0; 3], "forearm").unwrap();
    assert!(tm.triangles.len() > 100);
    let parts = parry3d_f64::transformation::vhacd::VHACD::decompose(
        &parry3d_f64::transformation::vhacd::VHACDParameters {
            resolution: 32,
            max_convex_hulls: 8,
            ..Default::default()
        },
        &tm.vertices,
        &tm.triangles,
        true,
    )
    .compute_exact_convex_hulls(&tm.vertices, &tm.triangles);
    assert!(parts.len() > 1);
    for (pts, _) in parts {
        for p in pts {
            assert!((p - fore.bounding_sphere.center).norm() <= fore.bounding_sphere.radius + 1e-9);
        }
    }
}

/// A binary STL of a UV sphere (radius 0.1 m) with `2 n²` triangles.
fn sphere_stl(path: &Path, n: usize) {
    let p = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        let ph = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
        [
            (0.1 * th.sin() * ph.cos()) as f32,
            (0.1 * th.sin() * ph.sin()) as f32,
            (0.1 * th.cos()) as f32,
        ]
    };
    let mut bytes = vec![0u8; 80];
    bytes.extend(u32::try_from(2 * n * n).unwrap().to_le_bytes());
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            for t in [[a, b, c], [a, c, d]] {
                bytes.extend([0u8; 12]);
                for v in t {
                    for x in v {
                        bytes.extend(x.to_le_bytes());
                    }
                }
                bytes.extend([0u8; 2]);
            }
        }
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn a_large_mesh_loads_to_a_hull_containing_every_vertex() {
    // 2·300² = 180 000 triangles: the load path of the 10⁶ bench, at test size.
    let d = temp_dir("large");
    let path = d.join("sphere.stl");
    sphere_stl(&path, 300);
    let mesh = load_mesh(&path, [2.0, 2.0, 2.0], "big").unwrap();
    assert_eq!(mesh.triangles.len(), 180_000);
    let hull = solid_hull(&mesh.vertices, "big").unwrap();
    let shape = LinkShape::new(
        ShapeSpec::Hull {
            points: hull.points().iter().map(|p| [p.x, p.y, p.z]).collect(),
        },
        "big",
    )
    .unwrap();
    // Scaled by 2: radius 0.2 m. Every vertex is extreme, far beyond the exact-hull limit, so
    // the hull is the grid cover's: it contains the sphere's vertices and is at most one cell
    // diagonal (√3 · diagonal / 256 of the bounding box) larger.
    let cell_diagonal = 3f64.sqrt() * (0.4 * 3f64.sqrt()) / 256.0;
    let radius = shape.radius_about_origin();
    assert!(
        radius >= 0.2 - 1e-6 && radius <= 0.2 + cell_diagonal,
        "{radius}"
    );
    let inside = |v: &Point3| {
        hull.faces().iter().all(|f| {
            let n = f.normal.into_inner();
            let p0 = hull.points()
                [hull.vertices_adj_to_face()[f.first_vertex_or_edge as usize] as usize];
            n.dot(&(v - p0)) <= 1e-9
        })
    };
    assert!(
        mesh.vertices.iter().all(inside),
        "a vertex is outside the hull"
    );
    assert!(
        hull.points().len() < mesh.vertices.len() / 10,
        "{}",
        hull.points().len()
    );
}

/// Every collision shape of the UR5 + Robotiq is covered by its link's spheres (dense random
/// points of each hull, its vertices included), within the overshoot target; counts printed.
#[test]
fn ur5_robotiq_spheres_cover_every_hull() {
    use crate::kinematics::RobotModel;
    use rand::{Rng, SeedableRng};
    let robot = RobotModel::from_description(load(&UrdfOptions::default()), None, None).unwrap();
    let m = robot.sphere_model();
    let cm = robot.collision.as_ref().unwrap();
    let links = robot.chain.links();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut report = Vec::new();
    for (b, cl) in cm.links().iter().enumerate() {
        let spheres = m.local_spheres(b);
        let w0 = links[robot.capsules[b].link].frame_from_link.inverse() * cl.frame_from_link;
        for (link_from_shape, shape) in &cl.shapes {
            let (pts, rounding) = shape.bounding_points();
            assert_eq!(rounding, 0.0, "{}: the meshes are hulls", cl.name);
            let pts: Vec<Point3> = pts.iter().map(|p| w0 * link_from_shape * p).collect();
            let samples = pts.iter().copied().chain((0..20_000).map(|_| {
                // Mostly near the boundary: few points dominate the mix.
                let w: Vec<f64> = pts.iter().map(|_| rng.gen::<f64>().powi(12)).collect();
                let t: f64 = w.iter().sum();
                Point3::from(
                    pts.iter()
                        .zip(&w)
                        .fold(Vector3::zeros(), |a, (p, wi)| a + p.coords * (wi / t)),
                )
            }));
            for p in samples.collect::<Vec<_>>() {
                assert!(
                    spheres.iter().any(|s| (p - s.center).norm() <= s.radius),
                    "{}: {p} not covered",
                    cl.name
                );
            }
        }
        let settings = SphereCoverSettings::default();
        let at_cap = m.sphere_count(b) + 1 >= settings.max_spheres_per_shape * cl.shapes.len();
        assert!(
            m.overshoot_m(b) <= settings.max_overshoot_m || at_cap,
            "{}: {} spheres for {} shapes, overshoot {}",
            cl.name,
            m.sphere_count(b),
            cl.shapes.len(),
            m.overshoot_m(b)
        );
        report.push(format!(
            "{} {} ({:.1} mm)",
            cl.name,
            m.sphere_count(b),
            1e3 * m.overshoot_m(b)
        ));
    }
    println!("{} spheres: {}", m.total_spheres(), report.join(", "));
}

#[test]
fn an_attached_box_is_checked_against_obstacles_and_other_links_but_not_its_holders() {
    use crate::kinematics::RobotModel;
    let bare = RobotModel::from_description(load(&UrdfOptions::default()), None, None).unwrap();
    // Made before attaching: the held robot must not inherit it.
    let _ = bare.sphere_model();
    // A 30 cm rod along tool0's z, from the fingertips (z ≈ 0.19 m) outwards.
    let rod = LinkShape::new(
        ShapeSpec::Box {
            half_extents: [0.01, 0.01, 0.15],
        },
        "rod",
    )
    .unwrap();
    let tool_from_rod = crate::math::Isometry3::translation(0.0, 0.0, 0.35);
    let touch = vec!["robotiq_85_left_finger_tip_link".to_string()];
    let held = bare
        .with_attached("tool0", "rod", vec![(tool_from_rod, rod.clone())], &touch)
        .unwrap();
    let (m0, m1) = (
        bare.collision.as_ref().unwrap(),
        held.collision.as_ref().unwrap(),
    );
    assert_eq!(m1.links().len(), m0.links().len() + 1);
    assert_eq!(held.capsules.len(), m1.links().len());
    let pairs = m1.collision_pairs();
    let has = |a: &str, b: &str| {
        pairs
            .iter()
            .any(|(x, y)| x == a && y == b || x == b && y == a)
    };
    assert!(has("rod", "upper_arm_link"));
    assert!(!has("rod", "robotiq_85_left_finger_tip_link")); // a touch link
    assert!(!has("rod", "robotiq_85_base_link")); // on the same rigid body

    // An obstacle at the rod's far end: contact for the robot holding it, not for the bare one.
    let q = [0.0, -1.2, 1.0, -1.4, -1.57, 0.0];
    let tip = held.chain.fk(&q) * Point3::new(0.0, 0.0, 0.48);
    let scene = box_scene(tip, Vector3::new(0.02, 0.02, 0.02));
    assert!(m0.contact(&bare.chain, &q, &scene).is_none());
    let hit = m1.contact(&held.chain, &q, &scene).unwrap();
    assert_eq!(m1.links()[hit.link].name, "rod");
    // The held robot's sphere layer covers the rod too (made for it, not copied from `bare`).
    let rod_body = m1.links().iter().position(|l| l.name == "rod").unwrap();
    assert!(held.sphere_model().sphere_count(rod_body) > 0);
    // Bad input names the field.
    let err = |r: crate::error::CoreResult<RobotModel>| match r {
        Err(CoreError::InvalidInput { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let shapes = || vec![(tool_from_rod, rod.clone())];
    assert_eq!(
        err(bare.with_attached("nope", "rod", shapes(), &[])),
        "link"
    );
    assert_eq!(
        err(bare.with_attached("tool0", "rod", shapes(), &["x".into()])),
        "touch_links[0]"
    );
    assert_eq!(
        err(bare.with_attached("tool0", "ee_link", shapes(), &[])),
        "name"
    );
    assert_eq!(
        err(bare.with_attached("tool0", "rod", Vec::new(), &[])),
        "shapes"
    );
}

/// Distance from `p` to the box of half-extents `h` at `world_from_box` (0 inside).
fn point_box_distance(p: &Point3, world_from_box: &crate::math::Isometry3, h: &Vector3) -> f64 {
    let l = world_from_box.inverse_transform_point(p);
    (l.coords.abs() - h).sup(&Vector3::zeros()).norm()
}

/// Crossings of the ray `x + t·dir` (t > 0) with the triangles (Möller–Trumbore): odd inside
/// a closed mesh. Shares no code with the winding-number test it checks.
fn ray_crossings(spec: &MeshSpec, x: &Point3, dir: &Vector3) -> usize {
    let v = |i: u32| Point3::from(spec.vertices[i as usize]);
    spec.triangles
        .iter()
        .filter(|t| {
            let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
            let (e1, e2) = (b - a, c - a);
            let pv = dir.cross(&e2);
            let det = e1.dot(&pv);
            if det.abs() < 1e-14 {
                return false;
            }
            let s = x - a;
            let u = s.dot(&pv) / det;
            let qv = s.cross(&e1);
            let w = dir.dot(&qv) / det;
            let t = e2.dot(&qv) / det;
            u >= 0.0 && w >= 0.0 && u + w <= 1.0 && t > 0.0
        })
        .count()
}

/// Points on every triangle at most `step_m` apart (world frame).
fn surface_samples(
    spec: &MeshSpec,
    world_from_mesh: &crate::math::Isometry3,
    step_m: f64,
) -> Vec<Point3> {
    let mut out = Vec::new();
    for t in &spec.triangles {
        let [a, b, c] = t.map(|i| world_from_mesh * Point3::from(spec.vertices[i as usize]));
        let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
        let n = (longest / step_m).ceil().max(1.0) as usize;
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, w) = (i as f64 / n as f64, j as f64 / n as f64);
                out.push(a + (b - a) * u + (c - a) * w);
            }
        }
    }
    out
}

/// The mesh layer against dense sampling of the same mesh: for random boxes about the
/// UR5's forearm, its distance is never above the sampled surface distance (and within the
/// sampling step of it), and it reports contact exactly when the box reaches the sampled
/// surface or the box's centre is inside the mesh by ray parity.
#[test]
fn mesh_layer_agrees_with_dense_sampling_and_ray_parity() {
    use rand::{Rng, SeedableRng};
    let r = load(&UrdfOptions::default());
    let cm = &r.collision;
    let li = cm
        .links()
        .iter()
        .position(|l| l.name == "forearm_link")
        .unwrap();
    assert!(cm.has_mesh(li));
    let q = [0.3, -1.2, 1.0, -1.4, -1.57, 0.2];
    let poses = cm.link_poses(&r.chain, &q);
    let m = &cm.links()[li].meshes[0];
    let world_from_mesh = poses[li] * m.link_from_mesh;
    let step = 0.002;
    let samples = surface_samples(m.mesh.spec(), &world_from_mesh, step);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let (mut apart, mut touching, mut inside, mut shortcuts) = (0, 0, 0, 0);
    for _ in 0..300 {
        // About a random vertex of the mesh: boxes outside, straddling and inside it.
        let spec = m.mesh.spec();
        let vertex =
            world_from_mesh * Point3::from(spec.vertices[rng.gen_range(0..spec.vertices.len())]);
        let offset = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ) * 0.05;
        let c = vertex + offset;
        let h = Vector3::new(
            rng.gen_range(0.002..0.03),
            rng.gen_range(0.002..0.03),
            rng.gen_range(0.002..0.03),
        );
        let rot = Rotation3::from_euler_angles(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
        );
        let world_from_box = crate::math::Isometry3::from_parts(c.coords.into(), rot.into());
        let obs = ConvexPolyhedron::from_box(&c, &(h * 2.0), &rot).unwrap();
        let d = cm.mesh_obstacle_distance(&poses, li, &obs, f64::NEG_INFINITY, None);
        // The shortcut leaves the hull bound only where the mesh is nearer than asked.
        let hull = cm.link_obstacle_distance(&poses, li, &obs, 1.0);
        let exact = cm.mesh_obstacle_distance(&poses, li, &obs, hull, None);
        let needed = rng.gen_range(0.0..0.03);
        let short = cm.mesh_obstacle_distance(&poses, li, &obs, hull, Some(needed));
        assert!(
            short == exact || (short == hull && exact < needed),
            "{short} {exact} {hull}"
        );
        shortcuts += usize::from(short != exact);
        let sampled = samples
            .iter()
            .map(|p| point_box_distance(p, &world_from_box, &h))
            .fold(f64::INFINITY, f64::min);
        let local = world_from_mesh.inverse_transform_point(&c);
        let dir = Vector3::new(0.5377, 0.8323, -0.1337).normalize();
        let centre_inside = ray_crossings(m.mesh.spec(), &local, &dir) % 2 == 1;
        if d == f64::NEG_INFINITY {
            touching += 1;
            // Contact: the box reaches the surface (to within the sampling) or is inside.
            assert!(
                sampled <= step || centre_inside,
                "contact claimed at {sampled}"
            );
            inside += usize::from(centre_inside && sampled > step);
        } else {
            apart += 1;
            assert!(!centre_inside, "box centre inside but apart by {d}");
            assert!(d <= sampled + 1e-9, "mesh {d} above sampled {sampled}");
            assert!(d >= sampled - step, "mesh {d} far below sampled {sampled}");
        }
    }
    assert!(
        apart > 20 && touching > 20 && inside > 3 && shortcuts > 3,
        "{apart} {touching} {inside} {shortcuts}"
    );
}

/// Which shipped collision meshes are closed (the mesh layer measures those; the others
/// keep their hull's verdict).
#[test]
fn ur5_meshes_are_closed_and_some_gripper_meshes_are_not() {
    let r = load(&UrdfOptions::default());
    let closed = |name: &str| {
        r.collision
            .links()
            .iter()
            .find(|l| l.name == name)
            .is_some_and(|l| !l.meshes.is_empty())
    };
    for l in [
        "base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
    ] {
        assert!(closed(l), "{l}");
    }
    // The FT-300's and the 2F-85 base's STLs have open edges.
    assert!(!closed("robotiq_85_base_link"));
    // A model clone shares the meshes, and one that went through serde equals it.
    let copy = r.collision.clone();
    assert_eq!(copy, r.collision);
    let bytes = postcard::to_stdvec(&r.collision).unwrap();
    let back: CollisionModel = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(back, r.collision);
}

/// VHACD parts come from one mesh: the link's mesh stands for all of them.
#[test]
fn vhacd_parts_share_their_source_mesh() {
    let r = load(&UrdfOptions {
        decomposition: Decomposition::Vhacd {
            resolution: 32,
            max_hulls: 8,
        },
        ..UrdfOptions::default()
    });
    let l = r
        .collision
        .links()
        .iter()
        .find(|l| l.name == "upper_arm_link")
        .unwrap();
    assert_eq!(l.meshes.len(), 1);
    assert_eq!(l.meshes[0].shapes, (0..l.shapes.len()).collect::<Vec<_>>());
    assert!(l.shapes.len() > 1);
    assert_eq!(l.shapes_without_mesh().count(), 0);
}
