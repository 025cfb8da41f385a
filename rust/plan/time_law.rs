//! Stage 7 (optional): the time-optimal time law along a joint path under joint velocity and
//! acceleration limits, sampled at a fixed period — TOPP-RA (Pham & Pham, "A new approach to
//! time-optimal path parameterization based on reachability analysis", IEEE T-RO 2018) for box
//! limits, on a natural C² cubic spline through the path.
//!
//! The path `q(s)` is parameterised by its chord length `s`. On a grid `s_0 < … < s_N` the state
//! is `x = ṡ²` and the control `u = s̈`, constant on each grid interval, so
//! `x_{k+1} = x_k + 2 Δ_k u_k`. At each grid point (collocation) the limits are
//! `|q'_j| √x ≤ v_j` and `|q'_j u + q''_j x| ≤ a_j`. A backward pass finds the largest `x` from
//! which rest at the end stays reachable (a two-variable linear program per point: the
//! *controllable set* `[0, x̄_k]`; it always holds 0, since `(x, u) = (0, 0)` is feasible); a
//! forward pass from rest takes the largest `u` that keeps the next state controllable. Each
//! interval is then traversed at constant `s̈`.
//!
//! The grid enforces the limits at its points only, so the solve uses limits shrunk by a margin
//! and the samples handed out are checked against the true limits: where one exceeds them the
//! whole motion is slowed by a common time scaling `t → k t` (`q̇` scales by `1/k`, `q̈` by
//! `1/k²`) until every sample is within them, or the call fails — never arrays from different
//! scalings.

use super::spline_smoothing::{spline_second_derivatives, Piece};
use crate::error::{check_positive, CoreError, CoreResult};
use crate::kinematics::{check_joint_vector, JointVector, DOF};

/// Grid points of the solve: twice the path's samples, within these bounds, plus the samples'
/// own parameters (a short, tight stretch between uniform grid points would otherwise be unseen,
/// and the limits it breaks there met by slowing the whole motion down).
const GRID_POINTS_MIN: usize = 1000;
const GRID_POINTS_MAX: usize = 4000;
/// More samples than this are refused rather than allocated (a 3-hour motion at 1 ms).
const MAX_SAMPLES: f64 = 1e7;
/// Each rescaling overshoots by this factor so that it converges rather than creeps.
const RESCALE_OVERSHOOT: f64 = 1e-6;

/// Limits and sampling of a time law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeLawSettings {
    /// `|q̇_j| ≤ velocity_limits[j]` (rad/s, > 0).
    pub velocity_limits: JointVector,
    /// `|q̈_j| ≤ acceleration_limits[j]` (rad/s², > 0).
    pub acceleration_limits: JointVector,
    /// Fraction in `[0, 0.5)` the limits are shrunk by for the grid solve.
    pub margin: f64,
    /// Sampling period (s, > 0).
    pub dt_s: f64,
    /// Rounds of the common time scaling before giving up.
    pub max_rescalings: usize,
}

impl TimeLawSettings {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> CoreResult<()> {
        check_joint_vector("velocity_limits", &self.velocity_limits)?;
        check_joint_vector("acceleration_limits", &self.acceleration_limits)?;
        for (name, limits) in [
            ("velocity_limits", &self.velocity_limits),
            ("acceleration_limits", &self.acceleration_limits),
        ] {
            if limits.iter().any(|v| *v <= 0.0) {
                return Err(CoreError::invalid(name, limits, "every limit must be > 0"));
            }
        }
        if !(0.0..0.5).contains(&self.margin) {
            return Err(CoreError::invalid(
                "margin",
                self.margin,
                "must be in [0, 0.5)",
            ));
        }
        check_positive("dt", self.dt_s)?;
        Ok(())
    }
}

/// A path timed from rest to rest, sampled every `dt_s` (the last step may be shorter).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPath {
    /// Seconds from the start; `times_s[0] == 0`.
    pub times_s: Vec<f64>,
    /// Joint positions (rad) at the times.
    pub q: Vec<JointVector>,
    /// Joint velocities (rad/s); zero at both ends.
    pub qd: Vec<JointVector>,
    /// Joint accelerations (rad/s²).
    pub qdd: Vec<JointVector>,
    /// Exact largest per-joint distance (rad) between the timed spline and the input polyline
    /// at the same path parameter.
    pub path_deviation_rad: f64,
}

/// The time-optimal time law along `path` (M, at least one sample) within the settings' limits.
///
/// # Errors
/// [`CoreError::InvalidInput`] for bad settings or a non-finite path; [`CoreError::Timing`] when
/// the time scaling does not bring the samples within the limits in `max_rescalings` rounds.
pub fn time_optimal(path: &[JointVector], settings: &TimeLawSettings) -> CoreResult<TimedPath> {
    settings.validate()?;
    if path.is_empty() {
        return Err(CoreError::invalid("path", 0, "needs at least one sample"));
    }
    for q in path {
        check_joint_vector("path", q)?;
    }
    let knots = distinct_samples(path);
    if knots.len() == 1 {
        return Ok(TimedPath {
            times_s: vec![0.0],
            q: vec![knots[0]],
            qd: vec![[0.0; DOF]],
            qdd: vec![[0.0; DOF]],
            path_deviation_rad: 0.0,
        });
    }
    let spline = ChordSpline::through(&knots);
    let shrink = 1.0 - settings.margin;
    let vmax: JointVector = std::array::from_fn(|j| settings.velocity_limits[j] * shrink);
    let amax: JointVector = std::array::from_fn(|j| settings.acceleration_limits[j] * shrink);
    let law = SpeedProfile::solve(&spline, &vmax, &amax);
    let mut out = sample_within_limits(&spline, &law, settings)?;
    let last = out.q.len() - 1;
    out.q[0] = knots[0];
    out.q[last] = knots[knots.len() - 1];
    out.path_deviation_rad = spline.max_chord_deviation();
    Ok(out)
}

/// The samples with consecutive repeats dropped: the spline needs a strictly increasing parameter.
fn distinct_samples(path: &[JointVector]) -> Vec<JointVector> {
    let mut out = vec![path[0]];
    for q in &path[1..] {
        let last = out[out.len() - 1];
        if chord(&last, q) > 1e-12 {
            out.push(*q);
        }
    }
    out
}

fn chord(a: &JointVector, b: &JointVector) -> f64 {
    (0..DOF).map(|j| (b[j] - a[j]).powi(2)).sum::<f64>().sqrt()
}

/// A natural cubic spline through the samples, parameterised by chord length.
struct ChordSpline {
    /// Parameter of each sample; `s[0] = 0`.
    s: Vec<f64>,
    pieces: Vec<Piece>,
}

impl ChordSpline {
    fn through(knots: &[JointVector]) -> Self {
        let h: Vec<f64> = knots.windows(2).map(|w| chord(&w[0], &w[1])).collect();
        let mut s = Vec::with_capacity(knots.len());
        s.push(0.0);
        for hi in &h {
            s.push(s[s.len() - 1] + hi);
        }
        let m = spline_second_derivatives(knots, &h, None, None);
        let pieces = (0..h.len())
            .map(|i| Piece::new(&knots[i], &knots[i + 1], h[i], m[i], m[i + 1]))
            .collect();
        Self { s, pieces }
    }

    fn length(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// The piece holding `s` and the local parameter in it.
    fn locate(&self, s: f64) -> (&Piece, f64) {
        let i = self
            .s
            .partition_point(|v| *v <= s)
            .clamp(1, self.pieces.len())
            - 1;
        let piece = &self.pieces[i];
        (piece, (s - self.s[i]).clamp(0.0, piece.h))
    }

    /// `q(s)`, `q'(s)`, `q''(s)`.
    fn at(&self, s: f64) -> (JointVector, JointVector, JointVector) {
        let (piece, t) = self.locate(s);
        (piece.eval(t), piece.d1(t), piece.d2(t))
    }

    fn max_chord_deviation(&self) -> f64 {
        self.pieces
            .iter()
            .map(Piece::chord_deviation)
            .fold(0.0, f64::max)
    }
}

/// The time-optimal `ṡ²` on the grid, from rest to rest.
struct SpeedProfile {
    grid: Vec<f64>,
    /// `x_k = ṡ²` at each grid point.
    x: Vec<f64>,
    /// Time at each grid point (s).
    t: Vec<f64>,
}

impl SpeedProfile {
    fn solve(spline: &ChordSpline, vmax: &JointVector, amax: &JointVector) -> Self {
        let grid = grid_points(spline);
        let n = grid.len();
        let derivatives: Vec<(JointVector, JointVector)> = grid
            .iter()
            .map(|s| {
                let (_, d1, d2) = spline.at(*s);
                (d1, d2)
            })
            .collect();
        let stages: Vec<Stage> = (0..n - 1)
            .map(|k| {
                Stage::new(
                    &derivatives[k],
                    &derivatives[k + 1],
                    vmax,
                    amax,
                    grid[k + 1] - grid[k],
                )
            })
            .collect();
        // Backward: the largest controllable x at each point.
        let mut reachable_max = vec![0.0; n];
        for k in (0..n - 1).rev() {
            reachable_max[k] = stages[k].largest_controllable(reachable_max[k + 1]);
        }
        // Forward from rest: the largest next state that stays controllable — unless from there
        // the one after must be slower, then the state that can be held (see `next_state`).
        let mut x = vec![0.0; n];
        for k in 0..n - 1 {
            let ahead = (k + 2 < n).then(|| (&stages[k + 1], reachable_max[k + 2]));
            x[k + 1] = stages[k].next_state(x[k], reachable_max[k + 1], ahead);
        }
        x[n - 1] = 0.0;
        let mut t = vec![0.0; n];
        for k in 0..n - 1 {
            let speeds = x[k].sqrt() + x[k + 1].sqrt();
            t[k + 1] = t[k] + 2.0 * (grid[k + 1] - grid[k]) / speeds.max(f64::MIN_POSITIVE);
        }
        Self { grid, x, t }
    }

    fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// `(s, ṡ, s̈)` at time `tau` (clamped to the motion).
    fn at(&self, tau: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        let k = self.t.partition_point(|v| *v <= tau).clamp(1, n - 1) - 1;
        let (s0, s1) = (self.grid[k], self.grid[k + 1]);
        let u = (self.x[k + 1] - self.x[k]) / (2.0 * (s1 - s0));
        let v0 = self.x[k].sqrt();
        let local = (tau - self.t[k]).clamp(0.0, self.t[k + 1] - self.t[k]);
        let s = (s0 + v0 * local + 0.5 * u * local * local).clamp(s0, s1);
        (s, (v0 + u * local).max(0.0), u)
    }
}

/// Uniform points over the path plus the samples' own parameters, sorted, without repeats.
fn grid_points(spline: &ChordSpline) -> Vec<f64> {
    let length = spline.length();
    let n = (2 * spline.s.len()).clamp(GRID_POINTS_MIN, GRID_POINTS_MAX);
    #[allow(clippy::cast_precision_loss)]
    let mut grid: Vec<f64> = (0..n)
        .map(|i| length * i as f64 / (n - 1) as f64)
        .chain(spline.s.iter().copied())
        .collect();
    grid.sort_by(f64::total_cmp);
    let tol = 1e-12 * length.max(1.0);
    grid.dedup_by(|b, a| (*b - *a).abs() <= tol);
    let last = grid.len() - 1;
    grid[last] = length;
    grid
}

/// The constraints of one grid interval on `(x, u)` = (`ṡ²` at its start, `s̈` over it), each
/// `α x + β u ≤ γ`, in TOPP-RA's first-order interpolation scheme: the acceleration limits at the
/// interval's start on `(x, u)` and at its end on `(x + 2Δu, u)`, the speed limit at its start,
/// `x ≥ 0` and `x + 2Δu ≥ 0`. (Imposing them at the start only — collocation — lets a sharp
/// bend force a full stop where the arm need only slow down.)
struct Stage {
    rows: Vec<[f64; 3]>,
    two_delta: f64,
    /// The speed limit on `x` at the start.
    x_speed: f64,
}

impl Stage {
    fn new(
        (d1, d2): &(JointVector, JointVector),
        (e1, e2): &(JointVector, JointVector),
        vmax: &JointVector,
        amax: &JointVector,
        delta: f64,
    ) -> Self {
        let two_delta = 2.0 * delta;
        let x_speed = (0..DOF)
            .filter(|&j| d1[j].abs() > 1e-12)
            .map(|j| (vmax[j] / d1[j].abs()).powi(2))
            .fold(f64::INFINITY, f64::min)
            .min(1e12);
        let mut rows = Vec::with_capacity(4 * DOF + 3);
        rows.push([1.0, 0.0, x_speed]);
        rows.push([-1.0, 0.0, 0.0]);
        rows.push([-1.0, -two_delta, 0.0]);
        for j in 0..DOF {
            // q̈_j at the start: d1 u + d2 x; at the end: e1 u + e2 (x + 2Δu)
            for (alpha, beta) in [(d2[j], d1[j]), (e2[j], e1[j] + two_delta * e2[j])] {
                rows.push([alpha, beta, amax[j]]);
                rows.push([-alpha, -beta, amax[j]]);
            }
        }
        Self {
            rows,
            two_delta,
            x_speed,
        }
    }

    /// The largest `x` with some `u` that meets the rows and reaches `x + 2Δu ≤ next_max`: a
    /// linear program in two variables, solved exactly by enumerating the vertices of its
    /// feasible polygon. `(0, 0)` is always feasible, so the answer is at least 0.
    fn largest_controllable(&self, next_max: f64) -> f64 {
        let next = [1.0, self.two_delta, next_max];
        let rows: Vec<&[f64; 3]> = self.rows.iter().chain(std::iter::once(&next)).collect();
        let feasible = |x: f64, u: f64| {
            rows.iter()
                .all(|[a, b, g]| a * x + b * u <= g + 1e-9 * (1.0 + g.abs()))
        };
        let mut best = 0.0_f64;
        for (i, r1) in rows.iter().enumerate() {
            for r2 in &rows[i + 1..] {
                let det = r1[0] * r2[1] - r2[0] * r1[1];
                if det.abs() < 1e-14 {
                    continue;
                }
                let x = (r1[2] * r2[1] - r2[2] * r1[1]) / det;
                if x <= best {
                    continue;
                }
                let u = (r1[0] * r2[2] - r2[0] * r1[2]) / det;
                if feasible(x, u) {
                    best = x;
                }
            }
        }
        best.min(self.x_speed)
    }

    /// The range of `x + 2Δu` over the `u` the rows allow at state `x`, within `[0, next_max]`
    /// (the backward pass makes it non-empty, up to rounding).
    fn reachable(&self, x: f64, next_max: f64) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for [a, b, g] in &self.rows {
            if b.abs() > 1e-12 {
                let bound = (g - a * x) / b; // b u ≤ g − a x
                if *b > 0.0 {
                    hi = hi.min(bound);
                } else {
                    lo = lo.max(bound);
                }
            }
        }
        let top = (x + self.two_delta * hi).clamp(0.0, next_max);
        ((x + self.two_delta * lo).clamp(0.0, top), top)
    }

    /// The forward pass's step from `x`: TOPP-RA's greedy step, the largest reachable next
    /// state `y`, unless a smaller `y` crosses this stage and the next (`ahead`: that stage, its
    /// own next bound and length) faster, the next taken greedily from `y`. Where a joint turns
    /// in a sharp bend (its `q'` near 0, its `q''` not) on a coarse grid, the largest `y` can be
    /// one from which the next stage must stop dead; the greedy step runs into that stop, this
    /// one slows down to the speed the bend allows instead. The two-stage time is minimised by a
    /// golden-section search over the reachable `y`.
    fn next_state(&self, x: f64, next_max: f64, ahead: Option<(&Stage, f64)>) -> f64 {
        let (lo, hi) = self.reachable(x, next_max);
        let Some((stage, after_max)) = ahead else {
            return hi;
        };
        let two_stage_time = |y: f64| {
            let z = stage.reachable(y, after_max).1;
            self.two_delta / (x.sqrt() + y.sqrt()).max(f64::MIN_POSITIVE)
                + stage.two_delta / (y.sqrt() + z.sqrt()).max(f64::MIN_POSITIVE)
        };
        if stage.reachable(hi, after_max).1 >= hi {
            return hi; // leaving at hi or faster: nothing to gain by arriving slower
        }
        let ratio = 0.5 * (5.0_f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, hi);
        let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
        let (mut fc, mut fd) = (two_stage_time(c), two_stage_time(d));
        for _ in 0..48 {
            if fc <= fd {
                (b, d, fd) = (d, c, fc);
                c = b - ratio * (b - a);
                fc = two_stage_time(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + ratio * (b - a);
                fd = two_stage_time(d);
            }
        }
        let best = 0.5 * (a + b);
        if two_stage_time(best) < two_stage_time(hi) {
            best
        } else {
            hi
        }
    }
}

/// The samples every `dt`, time-scaled until every one is within the true limits.
fn sample_within_limits(
    spline: &ChordSpline,
    law: &SpeedProfile,
    settings: &TimeLawSettings,
) -> CoreResult<TimedPath> {
    let (vmax, amax) = (&settings.velocity_limits, &settings.acceleration_limits);
    let duration = law.duration();
    if !(duration.is_finite() && duration / settings.dt_s < MAX_SAMPLES) {
        return Err(CoreError::Timing {
            reason: format!(
                "the time-optimal motion takes {duration} s: over {MAX_SAMPLES:e} samples of {} s",
                settings.dt_s
            ),
        });
    }
    let state = |tau: f64, k: f64| {
        let (s, sd, sdd) = law.at(tau);
        let (q, d1, d2) = spline.at(s);
        let qd: JointVector = std::array::from_fn(|j| d1[j] * sd / k);
        let qdd: JointVector = std::array::from_fn(|j| (d1[j] * sdd + d2[j] * sd * sd) / (k * k));
        (q, qd, qdd)
    };
    let excess = |qd: &JointVector, qdd: &JointVector| {
        (0..DOF)
            .map(|j| (qd[j].abs() / vmax[j]).max((qdd[j].abs() / amax[j]).sqrt()))
            .fold(0.0, f64::max)
    };
    // A first scaling from a grid ten times finer than the output.
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss
    )]
    let fine = ((10.0 * duration / settings.dt_s).ceil() as usize + 1).max(2);
    #[allow(clippy::cast_precision_loss)]
    let mut k = (0..fine)
        .map(|i| {
            let (_, qd, qdd) = state(duration * i as f64 / (fine - 1) as f64, 1.0);
            excess(&qd, &qdd)
        })
        .fold(1.0, f64::max);
    let mut over = f64::INFINITY;
    for _ in 0..settings.max_rescalings {
        let total = duration * k;
        let mut times_s: Vec<f64> = Vec::new();
        #[allow(clippy::cast_precision_loss)]
        loop {
            let t = times_s.len() as f64 * settings.dt_s;
            if t >= total {
                break;
            }
            times_s.push(t);
        }
        let last = times_s[times_s.len() - 1];
        if total - last > 1e-9 * total.max(1.0) {
            times_s.push(total);
        }
        let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
        over = 0.0;
        for t in &times_s {
            let (a, b, c) = state((t / k).min(duration), k);
            over = over.max(excess(&b, &c));
            q.push(a);
            qd.push(b);
            qdd.push(c);
        }
        if over <= 1.0 {
            let n = qd.len();
            qd[0] = [0.0; DOF];
            qd[n - 1] = [0.0; DOF];
            return Ok(TimedPath {
                times_s,
                q,
                qd,
                qdd,
                path_deviation_rad: 0.0,
            });
        }
        k *= over * (1.0 + RESCALE_OVERSHOOT);
    }
    Err(CoreError::Timing {
        reason: format!(
            "time scaling did not bring the samples within the limits in {} rounds (last excess factor {over:.6})",
            settings.max_rescalings
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(v: f64, a: f64, dt: f64) -> TimeLawSettings {
        TimeLawSettings {
            velocity_limits: [v; DOF],
            acceleration_limits: [a; DOF],
            margin: 0.02,
            dt_s: dt,
            max_rescalings: 8,
        }
    }

    fn within_limits(t: &TimedPath, s: &TimeLawSettings) -> bool {
        t.qd.iter().zip(&t.qdd).all(|(qd, qdd)| {
            (0..DOF).all(|j| {
                qd[j].abs() <= s.velocity_limits[j] && qdd[j].abs() <= s.acceleration_limits[j]
            })
        })
    }

    #[test]
    fn one_joint_rest_to_rest_is_near_the_trapezoid_optimum() {
        // Accelerate to v, coast, decelerate: d/v + v/a; reachable only to within the margin.
        let (v, a, d) = (2.0, 8.0, 1.5);
        let path: Vec<JointVector> = (0..200)
            .map(|i| {
                let mut q = [0.0; DOF];
                q[2] = d * f64::from(i) / 199.0;
                q
            })
            .collect();
        let s = settings(v, a, 0.002);
        let t = time_optimal(&path, &s).unwrap();
        let duration = t.times_s[t.times_s.len() - 1];
        let optimum = d / v + v / a;
        assert!(
            duration >= optimum && duration <= optimum * 1.04,
            "{duration} vs {optimum}"
        );
        assert!(within_limits(&t, &s));
        assert!(t.q.iter().all(|q| q[0] == 0.0 && q[5] == 0.0));
        assert_eq!(t.q[0], path[0]);
        assert_eq!(t.q[t.q.len() - 1], path[199]);
        assert!(t.path_deviation_rad < 1e-9, "{}", t.path_deviation_rad);
    }

    #[test]
    fn a_short_move_never_reaches_full_speed_and_takes_the_bang_bang_time() {
        let (v, a, d) = (2.0, 1.0, 0.5); // v²/a = 4 > d: triangle profile, 2√(d/a)
        let path = vec![[0.0; DOF], [d, 0.0, 0.0, 0.0, 0.0, 0.0]];
        let s = settings(v, a, 0.001);
        let t = time_optimal(&path, &s).unwrap();
        let duration = t.times_s[t.times_s.len() - 1];
        let optimum = 2.0 * (d / a).sqrt();
        assert!(
            duration >= optimum && duration <= optimum * 1.04,
            "{duration} vs {optimum}"
        );
        assert!(within_limits(&t, &s));
    }

    #[test]
    fn random_curved_paths_are_within_limits_on_the_samples_and_at_rest_at_the_ends() {
        let mut rng = crate::rng::SplitMix64::new(11);
        for _ in 0..20 {
            let mut q = [0.0; DOF];
            let path: Vec<JointVector> = (0..40)
                .map(|_| {
                    for v in &mut q {
                        *v += 0.2 * (rng.next_f64() - 0.5);
                    }
                    q
                })
                .collect();
            let v = 0.5 + 2.0 * rng.next_f64();
            let a = 2.0 + 20.0 * rng.next_f64();
            let s = settings(v, a, 0.004);
            let t = time_optimal(&path, &s).unwrap();
            assert!(within_limits(&t, &s));
            assert_eq!(t.qd[0], [0.0; DOF]);
            assert_eq!(t.qd[t.qd.len() - 1], [0.0; DOF]);
            assert!(t.times_s.windows(2).all(|w| w[1] > w[0]));
            // It slows down in the bends, never stops in them (collocation did, at sharp ones).
            let spline = ChordSpline::through(&path);
            let shrunk = |l: &JointVector| -> JointVector {
                std::array::from_fn(|j| l[j] * (1.0 - s.margin))
            };
            let law = SpeedProfile::solve(
                &spline,
                &shrunk(&s.velocity_limits),
                &shrunk(&s.acceleration_limits),
            );
            let interior = &law.x[1..law.x.len() - 1];
            assert!(
                interior.iter().all(|x| *x > 0.0),
                "a stop at grid point {:?}",
                interior.iter().position(|x| *x <= 0.0)
            );
            // No joint covers its distance faster than at full speed.
            let travel: f64 = (0..DOF)
                .map(|j| {
                    path.windows(2)
                        .map(|w| (w[1][j] - w[0][j]).abs())
                        .sum::<f64>()
                        / v
                })
                .fold(0.0, f64::max);
            assert!(t.times_s[t.times_s.len() - 1] >= travel);
        }
    }

    #[test]
    fn the_deviation_is_the_sampled_maximum_of_the_spline_off_its_chords() {
        let mut rng = crate::rng::SplitMix64::new(3);
        let mut q = [0.0; DOF];
        let knots: Vec<JointVector> = (0..12)
            .map(|_| {
                for v in &mut q {
                    *v += 0.4 * (rng.next_f64() - 0.5);
                }
                q
            })
            .collect();
        let spline = ChordSpline::through(&knots);
        let exact = spline.max_chord_deviation();
        let mut sampled = 0.0_f64;
        for (i, piece) in spline.pieces.iter().enumerate() {
            for k in 0..=20_000 {
                let t = piece.h * f64::from(k) / 20_000.0;
                let q = piece.eval(t);
                for j in 0..DOF {
                    let chord = knots[i][j] + (knots[i + 1][j] - knots[i][j]) * t / piece.h;
                    sampled = sampled.max((q[j] - chord).abs());
                }
            }
        }
        assert!(
            sampled <= exact + 1e-12 && exact <= sampled * (1.0 + 1e-4),
            "{exact} vs {sampled}"
        );
    }

    #[test]
    fn a_single_configuration_is_one_sample_at_rest() {
        let p = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        let t = time_optimal(&[p, p, p], &settings(1.0, 1.0, 0.01)).unwrap();
        assert_eq!((t.times_s.clone(), t.q.clone()), (vec![0.0], vec![p]));
    }

    #[test]
    fn bad_settings_name_the_field() {
        let path = vec![[0.0; DOF], [1.0; DOF]];
        let mut s = settings(1.0, 1.0, 0.01);
        s.velocity_limits[3] = -1.0;
        let e = time_optimal(&path, &s).unwrap_err().to_string();
        assert!(e.contains("velocity_limits"), "{e}");
        let mut s = settings(1.0, 1.0, 0.0);
        assert!(time_optimal(&path, &s)
            .unwrap_err()
            .to_string()
            .contains("dt"));
        s.dt_s = 0.01;
        s.margin = 0.5;
        assert!(time_optimal(&path, &s)
            .unwrap_err()
            .to_string()
            .contains("margin"));
        let s = settings(1.0, 1.0, 0.01);
        let bad = vec![[0.0; DOF], [f64::NAN; DOF]];
        assert!(time_optimal(&bad, &s)
            .unwrap_err()
            .to_string()
            .contains("path"));
    }

    #[test]
    fn no_rescaling_allowed_is_an_error_not_stale_samples() {
        let path = vec![[0.0; DOF], [1.0, 0.5, 0.0, 0.0, 0.0, 0.0]];
        let mut s = settings(1.0, 1.0, 0.01);
        s.max_rescalings = 0;
        let e = time_optimal(&path, &s).unwrap_err();
        assert!(matches!(e, CoreError::Timing { .. }), "{e}");
    }
}
