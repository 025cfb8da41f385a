//! A self pair's hull distance tabulated over the joints that move its two bodies relative
//! to each other, for the pairs that only one or two joints move (a UR's base and upper arm:
//! the shoulder pan and lift; the forearm and wrist 2: wrists 1 and 2).
//!
//! Such a pair's distance is a function of those joints alone, and it changes by at most
//! `Σ_i pair_reach_i |Δq_i|` ([`ArmWorld::pair_motion_bound`]), so the distance at a grid
//! cell's centre less that bound over the offset to `q` bounds it below at `q`. There are
//! two grids, coarse cells asked first and fine ones only where those do not decide. A cell
//! is measured once, the first time a state in it asks (one hull query, as the validator
//! would have made), and kept with the robot for every later plan: the RRT's trees and the
//! smoothing come back to the same cells again and again, and the pair memory keeps only
//! the last few states. The value of a cell is a function of the cell alone (measured at
//! its centre, the other joints at fixed values), so which plan or thread measured it first
//! changes no result. On the realistic benchmark the UR5 + Robotiq's base–upper-arm pair,
//! 11–15 mm apart wherever the RRT went and beyond the reach of its spheres, was a sixth of
//! the planning time.

use std::f64::consts::TAU;
use std::sync::OnceLock;

use crate::kinematics::{JointVector, RobotModel, DOF};

/// Largest bound lost per joint at a fine cell's edge (m): the cells are `2 CELL_SLACK_M /
/// reach_i` wide. Realistic benchmark (rq4, rrt_connect, 35 plans, first round / later
/// rounds in one process, one level): 1 mm 0.43 / 0.30 s, 2 mm 0.39 / 0.29 s, 4 mm
/// 0.38-0.40 / 0.29-0.32 s; finer cells are measured more often, coarser ones decide less.
pub const CELL_SLACK_M: f64 = 0.002;

/// The coarse cells' slack (m), asked first by a caller that needs only a yes or no (the
/// sphere screen): a pair well clear (the UR5's base and upper arm at 11-15 mm) is decided by
/// a ninth as many cells. Instructions of the 35 plans (callgrind), first round / later
/// rounds: one 2 mm level 3.09 / 2.17 G; 6 mm then 2 mm 2.86 / 2.17 G (validator too) and
/// 2.93 / 2.17 G (screen only); 8 mm then 2 mm 2.85 G; 4 mm then 1.5 mm 2.93 G.
pub const COARSE_CELL_SLACK_M: f64 = 0.006;

/// Most cells per joint (a joint the pair's bodies barely reach from gets no finer cells).
const MAX_CELLS_PER_JOINT: usize = 1024;

/// Hull distances are measured exactly up to this far (m); farther, a lower bound.
const MEASURED_UP_TO_M: f64 = 0.1;

/// One joint of a map: its domain (a full turn for a joint whose limits span one or more,
/// since a revolute joint repeats every 2π) cut into `cells` cells.
#[derive(Debug, Clone)]
struct Axis {
    joint: usize,
    reach_m_per_rad: f64,
    lo: f64,
    width: f64,
    cells: usize,
    periodic: bool,
}

impl Axis {
    /// The cell of `x`, `x`'s offset from the cell's centre, and the centre (within the
    /// domain, so that every state of a cell measures it at the same joint value); `None`
    /// outside a bounded domain.
    fn cell(&self, x: f64) -> Option<(usize, f64, f64)> {
        let t = if self.periodic {
            (x - self.lo).rem_euclid(TAU)
        } else {
            x - self.lo
        };
        if !(0.0..=self.width * self.cells as f64).contains(&t) {
            return None;
        }
        let i = ((t / self.width) as usize).min(self.cells - 1);
        let centre = self.width * (i as f64 + 0.5);
        Some((i, t - centre, self.lo + centre))
    }
}

/// The cells of one resolution: each joint's axis and the hull distance (m) at each cell's
/// centre, row-major over the axes, measured on demand.
#[derive(Debug, Clone)]
struct Grid {
    axes: Vec<Axis>,
    cells: Vec<OnceLock<f64>>,
}

impl Grid {
    /// Cells `2 slack_m / reach_i` wide over the pair's joints (`pair_reach[i] > 0`).
    fn new(limits: &[(f64, f64); DOF], pair_reach: &[f64; DOF], slack_m: f64) -> Self {
        let axes: Vec<Axis> = (0..DOF)
            .filter(|&i| pair_reach[i] > 0.0)
            .map(|i| {
                let (lo, hi) = limits[i];
                let periodic = hi - lo >= TAU;
                let span = if periodic { TAU } else { hi - lo };
                let wanted = 2.0 * slack_m / pair_reach[i];
                let cells = ((span / wanted).ceil() as usize).clamp(1, MAX_CELLS_PER_JOINT);
                Axis {
                    joint: i,
                    reach_m_per_rad: pair_reach[i],
                    lo,
                    width: span / cells as f64,
                    cells,
                    periodic,
                }
            })
            .collect();
        let n: usize = axes.iter().map(|a| a.cells).product();
        Self {
            axes,
            cells: (0..n).map(|_| OnceLock::new()).collect(),
        }
    }
}

/// The map of one self pair.
#[derive(Debug, Clone)]
pub struct PairDistanceMap {
    /// Collision-link (capsule) indices of the pair.
    pub pair: (usize, usize),
    /// The joints the map does not read, at a value within their limits.
    base_q: JointVector,
    /// Coarse cells first (few to measure); the fine ones where those do not decide.
    levels: [Grid; 2],
}

impl PairDistanceMap {
    /// The map of `pair` whose per-joint distance rates are `pair_reach`, when one or two
    /// joints move it and the robot has hulls.
    #[must_use]
    pub fn new(robot: &RobotModel, pair: (usize, usize), pair_reach: &[f64; DOF]) -> Option<Self> {
        robot.collision.as_ref()?;
        let moving = pair_reach.iter().filter(|&&r| r > 0.0).count();
        if moving == 0 || moving > 2 {
            return None;
        }
        let limits = robot.chain.position_limits();
        Some(Self {
            pair,
            base_q: std::array::from_fn(|i| 0.0_f64.clamp(limits[i].0, limits[i].1)),
            levels: [
                Grid::new(&limits, pair_reach, COARSE_CELL_SLACK_M),
                Grid::new(&limits, pair_reach, CELL_SLACK_M),
            ],
        })
    }

    /// A lower bound (m) on the pair's hull distance at `q` (−∞ outside the map), measuring
    /// `q`'s cell first if no state asked for it before: the coarse cell's, and where that is
    /// below `wanted_m` (what the caller needs to decide the pair) the better of it and the
    /// fine cell's.
    #[must_use]
    pub fn lower_bound(&self, robot: &RobotModel, q: &JointVector, wanted_m: f64) -> f64 {
        let coarse = self.level_bound(robot, 0, q);
        if coarse >= wanted_m || coarse == f64::NEG_INFINITY {
            return coarse;
        }
        coarse.max(self.level_bound(robot, 1, q))
    }

    /// The bound of level `l`'s cell of `q`.
    fn level_bound(&self, robot: &RobotModel, l: usize, q: &JointVector) -> f64 {
        let grid = &self.levels[l];
        let mut index = 0usize;
        let mut offset_motion = 0.0;
        let mut centre_q = self.base_q;
        for a in &grid.axes {
            let Some((i, offset, centre)) = a.cell(q[a.joint]) else {
                return f64::NEG_INFINITY;
            };
            index = index * a.cells + i;
            offset_motion += a.reach_m_per_rad * offset.abs();
            centre_q[a.joint] = centre;
        }
        let d = *grid.cells[index].get_or_init(|| self.measure(robot, &centre_q));
        d - offset_motion
    }

    /// Cells measured so far.
    #[must_use]
    pub fn measured_cells(&self) -> usize {
        (self.levels.iter())
            .map(|g| g.cells.iter().filter(|c| c.get().is_some()).count())
            .sum()
    }

    /// The hull distance at `q` (only the map's joints matter).
    fn measure(&self, robot: &RobotModel, q: &JointVector) -> f64 {
        let Some(cm) = robot.collision.as_ref() else {
            return f64::NEG_INFINITY;
        };
        let poses = cm.link_poses(&robot.chain, q);
        cm.pair_distance(&poses, self.pair.0, self.pair.1, MEASURED_UP_TO_M)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::ArmWorld;
    use crate::geometry::Scene;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn ur5_robotiq() -> RobotModel {
        let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
        let loaded = crate::robot::load_urdf(&urdf, &crate::robot::UrdfOptions::default())
            .expect("the shipped UR5 + Robotiq");
        RobotModel::from_description(loaded, None, None).expect("a robot")
    }

    /// The maps' bounds never exceed the hull distance, at random states over the whole
    /// joint range (beyond a full turn too) and at states near a few, where the cells are
    /// measured once and asked again; they are within twice the cell slack of it where the
    /// distance is below the measured range; base–upper-arm and forearm–wrist-2 have maps.
    #[test]
    fn the_bound_holds_and_is_tight() {
        let robot = ur5_robotiq();
        let scene = Scene::new(Vec::new(), 0.0).unwrap();
        let world = ArmWorld::new(&robot, &scene);
        let cm = robot.collision.as_ref().unwrap();
        let links = robot.chain.links();
        let name = |c: usize| links[robot.capsules[c].link].name.as_str();
        let maps: Vec<PairDistanceMap> = (0..world.self_pairs.len())
            .filter_map(|k| PairDistanceMap::new(&robot, world.self_pairs[k], &world.pair_reach[k]))
            .collect();
        let names: Vec<(&str, &str)> = maps
            .iter()
            .map(|m| (name(m.pair.0), name(m.pair.1)))
            .collect();
        assert!(
            names.contains(&("base_link", "upper_arm_link")),
            "{names:?}"
        );
        assert!(
            names.contains(&("forearm_link", "wrist_2_link")),
            "{names:?}"
        );
        let lim = robot.chain.position_limits();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut tight = 0;
        for s in 0..4000 {
            let q: JointVector = if s % 2 == 0 {
                std::array::from_fn(|i| rng.gen_range(lim[i].0..=lim[i].1))
            } else {
                std::array::from_fn(|_| rng.gen_range(-0.3..0.3))
            };
            let poses = cm.link_poses(&robot.chain, &q);
            for m in &maps {
                let d = cm.pair_distance(&poses, m.pair.0, m.pair.1, MEASURED_UP_TO_M);
                let b = m.lower_bound(&robot, &q, f64::INFINITY);
                assert!(b <= d + 1e-9, "{:?} at {q:?}: bound {b} > {d}", m.pair);
                if d < MEASURED_UP_TO_M - 0.01 {
                    let fine = &m.levels[1].axes;
                    let slack: f64 = fine.iter().map(|a| a.reach_m_per_rad * a.width).sum();
                    assert!(d - b <= slack + 1e-9, "{:?} at {q:?}: {b} vs {d}", m.pair);
                    tight += 1;
                }
            }
        }
        assert!(tight > 1000, "{tight}");
        // A caller content with the coarse cells never has fine ones measured.
        let coarse_only = PairDistanceMap::new(&robot, maps[0].pair, &{
            let k = world
                .self_pairs
                .iter()
                .position(|p| *p == maps[0].pair)
                .unwrap();
            world.pair_reach[k]
        })
        .unwrap();
        for _ in 0..200 {
            let q: JointVector = std::array::from_fn(|i| rng.gen_range(lim[i].0..=lim[i].1));
            let _ = coarse_only.lower_bound(&robot, &q, f64::NEG_INFINITY);
        }
        assert!(coarse_only.levels[1]
            .cells
            .iter()
            .all(|c| c.get().is_none()));
        assert!(coarse_only.measured_cells() > 0);
        // The near states shared cells.
        let fine_measured = |m: &PairDistanceMap| {
            m.levels[1]
                .cells
                .iter()
                .filter(|c| c.get().is_some())
                .count()
        };
        assert!(maps.iter().all(|m| fine_measured(m) < 4000));
    }

    /// A bounded joint's map gives nothing outside its limits; a full turn repeats.
    #[test]
    fn cells_of_a_full_turn_repeat() {
        let a = Axis {
            joint: 0,
            reach_m_per_rad: 0.1,
            lo: -TAU,
            width: TAU / 8.0,
            cells: 8,
            periodic: true,
        };
        let (i, off, c) = a.cell(0.1).unwrap();
        let (j, off2, c2) = a.cell(0.1 + TAU).unwrap();
        assert_eq!((i, c), (j, c2));
        assert!((off - off2).abs() < 1e-12);
        let b = Axis {
            periodic: false,
            lo: -1.0,
            width: 0.25,
            cells: 8,
            ..a
        };
        assert!(b.cell(-1.01).is_none() && b.cell(1.01).is_none());
        assert_eq!(b.cell(0.99).unwrap().0, 7);
        assert_eq!(b.cell(-1.0).unwrap().0, 0);
    }
}
