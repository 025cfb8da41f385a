//! The local path optimisation of §2.3 (Fig. 4): from each kept node connect to the farthest
//! later node the segment to which is free, dropping the nodes between. Shared by both
//! searches (the grid A* applies it only when asked, so the baseline stays the paper's).

use crate::geometry::Scene;
use crate::math::Point3;

/// Line-of-sight shortcut of `points`: keeps the first point, then repeatedly jumps to the
/// farthest later point visible from the current one (a free segment, exact test against the
/// inflated obstacles). The endpoints are kept; a path whose consecutive segments are free
/// stays free. Fewer than three points are returned as they are.
#[must_use]
pub fn shortcut_path(scene: &Scene, points: &[Point3]) -> Vec<Point3> {
    shortcut_counting(scene, points).0
}

/// [`shortcut_path`] plus the number of segment tests it made.
pub(crate) fn shortcut_counting(scene: &Scene, points: &[Point3]) -> (Vec<Point3>, usize) {
    shortcut_by(points, |a, b| scene.segment_collides(a, b))
}

/// [`shortcut_counting`] with the segment test given (`collides(a, b)` true when blocked).
pub(crate) fn shortcut_by(
    points: &[Point3],
    mut collides: impl FnMut(&Point3, &Point3) -> bool,
) -> (Vec<Point3>, usize) {
    let n = points.len();
    if n < 3 {
        return (points.to_vec(), 0);
    }
    let mut checks = 0;
    let mut out = vec![points[0]];
    let mut i = 0;
    while i < n - 1 {
        // Farthest first; i + 1 is always taken (the input's own segment) without a test.
        let mut next = i + 1;
        for j in (i + 2..n).rev() {
            checks += 1;
            if !collides(&points[i], &points[j]) {
                next = j;
                break;
            }
        }
        out.push(points[next]);
        i = next;
    }
    (out, checks)
}

/// Euclidean length of a polyline.
#[must_use]
pub fn path_length(points: &[Point3]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Interior points where the polyline changes direction (by more than ~1e-6 rad); repeated
/// points are ignored.
#[must_use]
pub fn count_turns(points: &[Point3]) -> usize {
    let mut dirs = points
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.norm() > 1e-12)
        .map(|d| d.normalize());
    let Some(mut prev) = dirs.next() else {
        return 0;
    };
    let mut turns = 0;
    for d in dirs {
        if prev.cross(&d).norm() > 1e-6 || prev.dot(&d) < 0.0 {
            turns += 1;
        }
        prev = d;
    }
    turns
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ConvexPolyhedron;
    use crate::math::{Rotation3, Vector3};

    fn wall() -> Scene {
        let b = ConvexPolyhedron::from_box(
            &Point3::new(0.0, 0.0, 0.0),
            &Vector3::new(1.0, 1.0, 4.0),
            &Rotation3::identity(),
        )
        .unwrap();
        Scene::new(vec![b], 0.0).unwrap()
    }

    #[test]
    fn drops_nodes_that_can_be_seen_past() {
        let s = wall();
        // Around the wall in small steps; the corners must stay, the rest goes.
        let pts: Vec<Point3> = (0..=10)
            .map(|k| Point3::new(-2.0 + 0.4 * k as f64, 0.0, 3.0))
            .chain([Point3::new(2.0, 0.0, 0.0)])
            .collect();
        let out = shortcut_path(&s, &pts);
        assert_eq!(out.first(), pts.first());
        assert_eq!(out.last(), pts.last());
        assert!(out.len() < pts.len());
        for w in out.windows(2) {
            assert!(!s.segment_collides(&w[0], &w[1]));
        }
        assert!(path_length(&out) <= path_length(&pts) + 1e-12);
    }

    #[test]
    fn turns_and_length() {
        let p = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(2.0, 1.0, 0.0),
        ];
        assert_eq!(count_turns(&p), 1);
        assert!((path_length(&p) - 3.0).abs() < 1e-12);
        assert_eq!(count_turns(&p[..1]), 0);
    }
}
