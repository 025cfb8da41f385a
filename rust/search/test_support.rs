//! Test fixtures shared by the search tests: the Table I scenes, seeded random box scenes,
//! an exact path checker and a visibility-graph shortest-path reference.

use crate::budget::Budget;
use crate::geometry::{ConvexPolyhedron, Scene};
use crate::math::{Point3, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The budget the searches had by default before they took one: 10 s, a million nodes.
pub fn budget() -> Budget {
    nodes(1_000_000)
}

/// 10 s and `max_nodes` nodes.
pub fn nodes(max_nodes: usize) -> Budget {
    Budget::new(10.0, max_nodes).unwrap()
}

/// A Table I environment: start, goal, boxes as (centre, size).
pub struct PaperEnv {
    pub name: &'static str,
    pub start: [f64; 3],
    pub goal: [f64; 3],
    pub boxes: &'static [([f64; 3], [f64; 3])],
}

const WALL: [f64; 3] = [19.0, 3.0, 11.0];
const SMALL: [f64; 3] = [11.0, 3.0, 9.0];
const BIG: [f64; 3] = [15.0, 3.0, 15.0];

/// Copied from `paper_table1.json` (centres on the start-goal segment; see the file's rule).
pub const TABLE1: [PaperEnv; 4] = [
    PaperEnv {
        name: "env1",
        start: [30.0, 15.0, 34.0],
        goal: [30.0, 35.0, 34.0],
        boxes: &[([30.0, 25.0, 34.0], WALL)],
    },
    PaperEnv {
        name: "env2",
        start: [30.0, 15.0, 34.0],
        goal: [30.0, 42.0, 35.0],
        boxes: &[([30.0, 24.0, 34.25], WALL), ([30.0, 33.0, 34.75], WALL)],
    },
    PaperEnv {
        name: "env3",
        start: [30.0, 15.0, 34.0],
        goal: [28.0, 50.0, 34.0],
        boxes: &[
            ([29.5, 23.75, 34.0], WALL),
            ([29.0, 32.5, 34.0], WALL),
            ([28.5, 41.25, 34.0], SMALL),
        ],
    },
    PaperEnv {
        name: "env4",
        start: [30.0, 15.0, 34.0],
        goal: [31.0, 50.0, 32.0],
        boxes: &[
            ([30.25, 22.0, 33.5], WALL),
            ([30.5, 29.0, 33.25], WALL),
            ([30.5, 36.0, 32.75], SMALL),
            ([30.75, 43.0, 32.5], BIG),
        ],
    },
];

/// The paper's collision margin for Table I.
pub const MARGIN: f64 = 0.5;

/// A point with every coordinate drawn uniformly from `range`.
pub fn random_point(rng: &mut impl Rng, range: std::ops::Range<f64>) -> Point3 {
    Point3::new(
        rng.gen_range(range.clone()),
        rng.gen_range(range.clone()),
        rng.gen_range(range),
    )
}

pub fn aa_box(c: [f64; 3], s: [f64; 3]) -> ConvexPolyhedron {
    ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity()).unwrap()
}

impl PaperEnv {
    pub fn scene(&self) -> Scene {
        Scene::new(
            self.boxes.iter().map(|(c, s)| aa_box(*c, *s)).collect(),
            MARGIN,
        )
        .unwrap()
    }
    pub fn start(&self) -> Point3 {
        Point3::from(self.start)
    }
    pub fn goal(&self) -> Point3 {
        Point3::from(self.goal)
    }
}

/// `n` random axis-aligned boxes in `[0, extent]³` (sizes 1..4), margin 0.5, seeded.
pub fn random_boxes(n: usize, extent: f64, seed: u64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let boxes = (0..n)
        .map(|_| {
            aa_box(
                [
                    rng.gen_range(0.0..extent),
                    rng.gen_range(0.0..extent),
                    rng.gen_range(0.0..extent),
                ],
                [
                    rng.gen_range(1.0..4.0),
                    rng.gen_range(1.0..4.0),
                    rng.gen_range(1.0..4.0),
                ],
            )
        })
        .collect();
    Scene::new(boxes, 0.5).unwrap()
}

/// Panics unless the path starts at `start`, ends at `goal` and every segment is free.
pub fn assert_free_path(scene: &Scene, points: &[Point3], start: &Point3, goal: &Point3) {
    assert!(!points.is_empty());
    assert_eq!(points.first(), Some(start), "path must start at the start");
    assert_eq!(points.last(), Some(goal), "path must end at the goal");
    for p in points {
        assert!(!scene.contains_point(p), "node {p:?} in collision");
    }
    for w in points.windows(2) {
        assert!(
            !scene.segment_collides(&w[0], &w[1]),
            "segment {:?} -> {:?} collides",
            w[0],
            w[1]
        );
    }
}

/// Shortest start-goal path over a visibility graph whose nodes are the inflated obstacles'
/// vertices and `subdiv - 1` points inside each edge, each pushed 1e-6 off the surface.
/// An upper bound on the true shortest path that converges to it as `subdiv` grows.
pub fn visibility_reference(scene: &Scene, start: &Point3, goal: &Point3, subdiv: usize) -> f64 {
    visibility_reference_path(scene, start, goal, subdiv).0
}

/// [`visibility_reference`] with the path.
pub fn visibility_reference_path(
    scene: &Scene,
    start: &Point3,
    goal: &Point3,
    subdiv: usize,
) -> (f64, Vec<Point3>) {
    let mut pts = vec![*start, *goal];
    for o in scene.obstacles() {
        let poly = &o.inflated;
        let c = poly
            .vertices()
            .iter()
            .fold(Vector3::zeros(), |acc, v| acc + v.coords)
            / poly.vertices().len() as f64;
        let push = |p: Point3| -> Point3 {
            // Outward along the sum of the normals of the faces through p.
            let mut n = Vector3::zeros();
            for pl in poly.planes() {
                if pl.signed_distance(&p).abs() < 1e-9 {
                    n += pl.normal;
                }
            }
            if n.norm() < 1e-12 {
                n = p.coords - c;
            }
            p + n.normalize() * 1e-6
        };
        for e in poly.edges() {
            let (a, b) = (
                poly.vertices()[e[0] as usize],
                poly.vertices()[e[1] as usize],
            );
            for k in 0..=subdiv {
                pts.push(push(a + (b - a) * (k as f64 / subdiv as f64)));
            }
        }
    }
    pts.retain(|p| !scene.contains_point(p));
    // Dense Dijkstra with lazy visibility.
    let n = pts.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let Some(u) = (0..n)
            .filter(|&i| !done[i] && dist[i].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        else {
            break;
        };
        if u == 1 {
            let mut path = vec![pts[1]];
            let mut k = 1;
            while prev[k] != usize::MAX {
                k = prev[k];
                path.push(pts[k]);
            }
            path.reverse();
            return (dist[1], path);
        }
        done[u] = true;
        for v in 0..n {
            if done[v] {
                continue;
            }
            let d = dist[u] + (pts[v] - pts[u]).norm();
            if d < dist[v] && !scene.segment_collides(&pts[u], &pts[v]) {
                dist[v] = d;
                prev[v] = u;
            }
        }
    }
    (dist[1], Vec::new())
}

/// Six walls enclosing `c` (a hollow cube of inner half-size `r`).
pub fn enclosure(c: [f64; 3], r: f64) -> Vec<ConvexPolyhedron> {
    let t = 1.0;
    let mut out = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut centre = c;
            centre[axis] += sign * (r + t / 2.0);
            let mut size = [2.0 * (r + t); 3];
            size[axis] = t;
            out.push(aa_box(centre, size));
        }
    }
    out
}

/// A Table III case: its environment's boxes (centre, size), start and goal, as in
/// `paper_table3.json` (the package's copy, read at test time; margin 0.5).
pub struct Table3Case {
    pub name: String,
    pub scene: Scene,
    pub start: Point3,
    pub goal: Point3,
}

/// The four Table III cases from the package's data file.
pub fn table3() -> Vec<Table3Case> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/python/armplan/data/paper_table3.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let margin = doc["collision_margin"].as_f64().unwrap();
    let xyz =
        |v: &serde_json::Value| -> [f64; 3] { std::array::from_fn(|k| v[k].as_f64().unwrap()) };
    let mut out = Vec::new();
    for env in doc["envs"].as_object().unwrap().values() {
        let boxes: Vec<ConvexPolyhedron> = env["boxes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| aa_box(xyz(&b["center"]), xyz(&b["size"])))
            .collect();
        for (name, case) in env["cases"].as_object().unwrap() {
            out.push(Table3Case {
                name: name.clone(),
                scene: Scene::new(boxes.clone(), margin).unwrap(),
                start: Point3::from(xyz(&case["start"])),
                goal: Point3::from(xyz(&case["goal"])),
            });
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}
