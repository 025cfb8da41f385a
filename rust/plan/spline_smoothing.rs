//! Smoothing of a validated joint path (§4.1.3): shortcut, then an interpolating cubic spline,
//! sampled, validated and repaired locally where it fails; plus the piecewise-linear
//! densification used when smoothing is off.
//!
//! The shortcut ([`farthest_screened_shortcut`]) keeps input waypoints whose chords passed a
//! coarse screening only: the spline through them is what gets validated, and a chord is
//! validated at full resolution only when a repair is about to build on it (a split knot on
//! it, or the chord itself as a linear stretch); one that fails gives way to the input path
//! between its ends, re-shortcut at full resolution. Most plans never need a repair, so most
//! chords are never checked twice.
//!
//! # What is guaranteed
//!
//! The returned curve is a chain of *stretches*: spline stretches (a C² interpolating cubic
//! spline through the knots, C¹ where it meets a linear stretch or a frozen part) and linear
//! stretches (the
//! input polyline itself, used only on spans whose repair failed). When a spline stretch
//! fails, the spans of it that validated before the failure, up to the one before the failing
//! span's neighbour, are *frozen*: kept as the pieces that were validated, while the rest of
//! the stretch is repaired and fitted anew, clamped to their end slope; so a repair
//! re-validates the curve from near where it failed, not the whole stretch. Where two straight spans
//! meet at an angle (a *velocity corner*: the robot would have to stop), the corner is
//! rounded by a parabolic blend ([`ParabolicBlend`]: tangent to both spans, so the curve is C¹
//! there) from a point `s` before the corner to one `s` after it, `s` the largest of
//! ½, ¼, … (`corner_blend_tries` halvings) of the shorter span whose blend validates; a corner
//! where none does is kept and counted (`velocity_corners`). Its samples are what the robot
//! is given, and they are validated with [`Validator::path`] at the validator's own
//! resolution (`joint_step_rad`, `tool_step_m`): every sample, and the straight joint motion
//! between consecutive samples (on a linear stretch, the samples between blends lie on the
//! validated chords, so their motions are parts of validated motions). Beyond that, on each
//! spline stretch and each blend:
//!
//! - between consecutive samples the curve leaves its chord by at most `dev_j ≤
//!   chord_tolerance_rad` on joint `j` (the interpolation-error bound `max|q''_j|·δ²/8` of a
//!   C² function on a sub-interval of length `δ`; `q''` of a cubic is linear, so its maximum is
//!   at the piece's ends);
//! - the samples are validated with each capsule's clearance raised by its own margin
//!   `Σ_j dev_j · reach_cj` ([`ArmWorld::motion_bound`](crate::arm::ArmWorld::motion_bound)),
//!   and each checked self pair's by what the deviation can move its two bodies relative to
//!   each other ([`Validator::pair_motion_bound`]: the joints from the inner body's frame on,
//!   each at the smaller of the two bodies' reaches about it)
//!   ([`Validator::path_with_margins`]): no capsule of the
//!   continuous curve is farther than its margin from the same capsule on the validated
//!   chord, nor a pair's bodies nearer by more than the pair's, so the *continuous spline*
//!   keeps `clearance_m` (and the self clearance) wherever its chords do. A blend's `q''` is
//!   constant, so its bound `|q''_j|·δ²/8` is exact; its samples are validated the same way,
//!   on their own (the blend from its first sample to its last).
//!
//! Consecutive samples differ by at most `sample_step_rad` per joint (by the bound `max|q'_j|·δ`
//! on each sub-interval). Joint limits are checked at the samples; between them the curve can
//! pass a limit by at most `dev_j`.

// Joint-indexed arrays read more plainly with an index `j` than with zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::corner_blend::{is_corner, ParabolicBlend};
use super::farthest_shortcut::{farthest_screened_shortcut, farthest_visible_shortcut};
use crate::arm::{ClearanceMargins, PathReport, Validator};
use crate::budget::{Budget, BudgetStop};
use crate::error::{check_positive, CoreError, CoreResult};
use crate::kinematics::{check_joint_vector, JointVector, DOF};

/// How the spline's parameter advances from knot to knot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplineParameter {
    /// Proportional to the joint-space distance between knots.
    ChordLength,
    /// Proportional to the square root of that distance (no cusps or self-loops; overshoots
    /// less at sharp corners).
    Centripetal,
}

/// Settings of [`smooth_path`] (plain data; defaults documented per field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingSettings {
    /// Largest change of any joint between consecutive samples (rad). Default 0.05.
    pub sample_step_rad: f64,
    /// Largest deviation of a spline stretch from the chord between two consecutive samples,
    /// per joint (rad). Default 0.001.
    pub chord_tolerance_rad: f64,
    /// Parameterisation of the spline. Default centripetal.
    pub parameter: SplineParameter,
    /// Shortcut to the farthest screened waypoint before fitting
    /// ([`farthest_screened_shortcut`]). Default true.
    pub shortcut: bool,
    /// Extra clearance (m) a shortcut must keep, so the spline has room. Default 0.003.
    pub shortcut_margin_m: f64,
    /// Times a failing span is split (knots added at its chord midpoints) before it is made
    /// linear. Default 3.
    pub max_refinements: u32,
    /// Repair rounds before every still-failing spline stretch is made linear. Default 200.
    pub max_rounds: usize,
    /// Tries to round each velocity corner of a linear stretch with a parabolic blend, the
    /// blend halved in size after each failed try (0: corners are kept). Default 10 (the first
    /// try cuts half the shorter span from each side, the last 1/1024).
    pub corner_blend_tries: u32,
}

impl Default for SmoothingSettings {
    fn default() -> Self {
        Self {
            sample_step_rad: 0.05,
            chord_tolerance_rad: 0.001,
            parameter: SplineParameter::Centripetal,
            shortcut: true,
            shortcut_margin_m: 0.003,
            max_refinements: 3,
            max_rounds: 200,
            corner_blend_tries: 10,
        }
    }
}

impl SmoothingSettings {
    /// Checks every field, naming the culprit.
    pub fn validate(&self) -> CoreResult<()> {
        check_positive("sample_step_rad", self.sample_step_rad)?;
        check_positive("chord_tolerance_rad", self.chord_tolerance_rad)?;
        if !(self.shortcut_margin_m.is_finite() && self.shortcut_margin_m >= 0.0) {
            return Err(CoreError::invalid(
                "shortcut_margin_m",
                self.shortcut_margin_m,
                "must be finite and >= 0",
            ));
        }
        if self.max_rounds == 0 {
            return Err(CoreError::invalid(
                "max_rounds",
                self.max_rounds,
                "must be >= 1",
            ));
        }
        Ok(())
    }
}

/// The smoothed, validated curve.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothedPath {
    /// Samples (rad), first and last equal to the input's ends; every knot but a blended
    /// corner is a sample.
    pub samples: Vec<JointVector>,
    /// The curve parameter of each sample, normalised to `[0, 1]`.
    pub s: Vec<f64>,
    /// The validation of the samples (combined over stretches; see the module doc). When
    /// `valid` is false the input polyline itself failed where `first_bad_segment` says.
    pub report: PathReport,
    /// Waypoints left after the shortcut.
    pub shortcut_waypoints: usize,
    /// Knots of the final curve (shortcut waypoints plus those added by repairs).
    pub knots: usize,
    /// Repairs made: spans split or made linear.
    pub repaired_spans: usize,
    /// Spans of the final curve that are straight (the input polyline there, but for the
    /// corner blends), 0 when the whole curve is a spline.
    pub linear_spans: usize,
    /// Velocity corners of the final curve: knots where two straight spans meet at an angle
    /// and no blend validated (the robot must stop there). 0: the curve is C¹ throughout.
    pub velocity_corners: usize,
    /// Corners of straight stretches rounded by a parabolic blend.
    pub blended_corners: usize,
    /// The largest chord deviation bound over the spline stretches and blends, per joint
    /// (rad).
    pub max_chord_deviation_rad: JointVector,
    /// The largest clearance margin added on a spline stretch or a blend (m).
    pub margin_m: f64,
    /// Validation rounds run.
    pub rounds: usize,
}

impl SmoothedPath {
    /// True when some stretch of the curve is the piecewise-linear path.
    #[must_use]
    pub fn has_linear_stretch(&self) -> bool {
        self.linear_spans > 0
    }

    /// True when the robot must stop somewhere inside the curve (see `velocity_corners`).
    #[must_use]
    pub fn has_velocity_corner(&self) -> bool {
        self.velocity_corners > 0
    }
}

/// Shortcuts, fits, samples, validates and locally repairs `waypoints` (see the module doc).
///
/// `waypoints` are expected to be a validated path for `validator` (every straight motion
/// between them valid); where they are not, the result's report says so. Errors only for
/// invalid input (no waypoints, a non-finite entry, a bad setting).
pub fn smooth_path(
    waypoints: &[JointVector],
    settings: &SmoothingSettings,
    validator: &mut Validator<'_>,
) -> CoreResult<SmoothedPath> {
    smooth_path_within(waypoints, settings, validator, &Budget::unlimited())
        .map(|out| out.unwrap_or_else(|stop| unreachable!("an unlimited budget stopped: {stop:?}")))
}

/// [`smooth_path`] within `budget`: its clock and cancel flag are read before every
/// validation round and before the corners are blended, so a plan's time limit also bounds
/// its smoothing (by one round's validation); `Err(stop)` when the budget ran out first.
pub fn smooth_path_within(
    waypoints: &[JointVector],
    settings: &SmoothingSettings,
    validator: &mut Validator<'_>,
    budget: &Budget,
) -> CoreResult<Result<SmoothedPath, BudgetStop>> {
    settings.validate()?;
    check_waypoints(waypoints)?;
    let input = dedup(waypoints);
    let base = validator.settings;
    let chord_clearance_m = base.clearance_m + settings.shortcut_margin_m;
    let kept: Vec<usize> = if settings.shortcut {
        validator.settings.clearance_m = chord_clearance_m;
        let kept = farthest_screened_shortcut(validator, &input);
        validator.settings = base;
        kept
    } else {
        (0..input.len()).collect()
    };
    let shortcut_waypoints = kept.len();
    let mut curve = Curve::new(&input, &kept, settings.parameter);
    let mut repaired_spans = 0;
    let mut rounds = 0;
    let report = 'rounds: loop {
        let mut combined = Combined::default();
        for run in curve.runs() {
            if run.frozen {
                for f in curve.frozen[run.first..run.last].iter().flatten() {
                    combined.add_clearance(f.min_clearance_m);
                }
                continue;
            }
            if let Some(v) = &curve.validated[run.first] {
                combined.add(&v.report);
                continue;
            }
            if let Some(stop) = budget.out_of_time() {
                return Ok(Err(stop));
            }
            rounds += 1;
            let (r, dev, margin) = validate_run(&curve, &run, settings, validator);
            if r.valid {
                curve.set_validated(&run, r.clone(), dev, margin);
                combined.add(&r);
                continue;
            }
            if run.linear {
                // The input polyline itself is invalid here: nothing to repair.
                break 'rounds combined.failed(r, &curve, &run, settings);
            }
            let span = r.first_bad_segment.map_or(run.first, |k| {
                curve.sample_run(&run, settings).span_of(k, &run)
            });
            repaired_spans += 1;
            // What validated before the failure stays: the repair below touches spans
            // `span - 1 ..= span + 1` only, and the next round validates from there on.
            let run = if margin.is_finite() && span >= run.first + 2 {
                curve.freeze(&run, span - 1, dev, margin, r.min_clearance_m);
                Run {
                    first: span - 1,
                    ..run
                }
            } else {
                run
            };
            // A repair builds on the chords it touches: each must be a valid motion first.
            let touched = if rounds >= settings.max_rounds {
                run.first..run.last
            } else {
                span.saturating_sub(1).max(run.first)..(span + 2).min(run.last)
            };
            validator.settings.clearance_m = chord_clearance_m;
            let restored = curve.check_chords(touched, &input, validator);
            validator.settings = base;
            if restored {
                continue 'rounds;
            }
            if rounds >= settings.max_rounds {
                for i in run.first..run.last {
                    curve.make_linear(i);
                }
            } else if curve.depth[span] < settings.max_refinements {
                curve.refine_around(span, &run, settings.max_refinements);
            } else {
                curve.make_linear(span);
            }
            continue 'rounds;
        }
        break combined.finish();
    };
    let mut blends: Vec<Option<BlendedCorner>> = vec![None; curve.knots.len()];
    let mut report = report;
    if let Some(stop) = budget.out_of_time() {
        return Ok(Err(stop));
    }
    let velocity_corners = if report.valid {
        let (corners, blended) = blend_corners(&curve, settings, validator, &mut blends);
        for b in blends.iter().flatten() {
            report.min_clearance_m = report.min_clearance_m.min(b.report.min_clearance_m);
            report.states_checked += b.report.states_checked;
        }
        corners - blended
    } else {
        curve.corners().len()
    };
    let (samples, s) = curve.sample_all(settings, &blends);
    let mut max_dev: JointVector = [0.0; DOF];
    let mut margin_m: f64 = 0.0;
    let bounds = curve
        .validated
        .iter()
        .flatten()
        .map(|v| (v.dev, v.margin_m))
        .chain(curve.frozen.iter().flatten().map(|f| (f.dev, f.margin_m)));
    for (dev, margin) in bounds.chain(blends.iter().flatten().map(|b| (b.dev, b.margin_m))) {
        for j in 0..DOF {
            max_dev[j] = max_dev[j].max(dev[j]);
        }
        margin_m = margin_m.max(margin);
    }
    Ok(Ok(SmoothedPath {
        samples,
        s,
        report,
        shortcut_waypoints,
        knots: curve.knots.len(),
        repaired_spans,
        linear_spans: curve.linear.iter().filter(|&&l| l).count(),
        velocity_corners,
        blended_corners: blends.iter().flatten().count(),
        max_chord_deviation_rad: max_dev,
        margin_m,
        rounds,
    }))
}

/// The piecewise-linear path through `waypoints` sampled at ≤ `max_step_rad` per joint, with
/// its chord-length parameter normalised to `[0, 1]` (uniform when the path has no length).
pub fn densify_linear(
    waypoints: &[JointVector],
    max_step_rad: f64,
) -> CoreResult<(Vec<JointVector>, Vec<f64>)> {
    check_positive("max_step_rad", max_step_rad)?;
    check_waypoints(waypoints)?;
    let n = waypoints.len();
    let mut cum = Vec::with_capacity(n);
    cum.push(0.0);
    for w in waypoints.windows(2) {
        let last = cum.last().copied().unwrap_or(0.0);
        cum.push(last + norm(&sub(&w[1], &w[0])));
    }
    let total = cum.last().copied().unwrap_or(0.0);
    #[allow(clippy::cast_precision_loss)]
    let param = |i: usize| {
        if total > 0.0 {
            cum[i] / total
        } else if n > 1 {
            i as f64 / (n - 1) as f64
        } else {
            0.0
        }
    };
    let mut out = vec![waypoints[0]];
    let mut s = vec![param(0)];
    for (i, w) in waypoints.windows(2).enumerate() {
        let k = steps_for(max_abs(&sub(&w[1], &w[0])), max_step_rad);
        let (s0, s1) = (param(i), param(i + 1));
        for m in 1..=k {
            #[allow(clippy::cast_precision_loss)]
            let t = m as f64 / k as f64;
            out.push(if m == k { w[1] } else { lerp(&w[0], &w[1], t) });
            s.push(s0 + t * (s1 - s0));
        }
    }
    Ok((out, s))
}

fn check_waypoints(waypoints: &[JointVector]) -> CoreResult<()> {
    if waypoints.is_empty() {
        return Err(CoreError::invalid(
            "waypoints",
            waypoints.len(),
            "need at least one waypoint",
        ));
    }
    for (i, w) in waypoints.iter().enumerate() {
        check_joint_vector(&format!("waypoints[{i}]"), w)?;
    }
    Ok(())
}

/// Waypoints without consecutive repeats (zero-length spans have no parameter).
fn dedup(waypoints: &[JointVector]) -> Vec<JointVector> {
    let mut out: Vec<JointVector> = Vec::with_capacity(waypoints.len());
    for w in waypoints {
        if out.last().is_none_or(|p| max_abs(&sub(w, p)) > 1e-12) {
            out.push(*w);
        }
    }
    out
}

/// Sub-intervals needed so `extent / n ≤ step`, at least 1 (capped: a huge count means a
/// degenerate curve, which the caller treats as too fine to sample).
fn steps_for(extent: f64, step: f64) -> usize {
    let n = (extent / step).ceil();
    if n.is_finite() && n >= 1.0 {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = n.min(MAX_SUBDIVISIONS as f64) as usize;
        n
    } else {
        1
    }
}

/// Sub-intervals per spline piece beyond which the piece is made linear instead.
const MAX_SUBDIVISIONS: usize = 100_000;

fn sub(a: &JointVector, b: &JointVector) -> JointVector {
    std::array::from_fn(|j| a[j] - b[j])
}
fn norm(a: &JointVector) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}
fn max_abs(a: &JointVector) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}
fn lerp(a: &JointVector, b: &JointVector, t: f64) -> JointVector {
    std::array::from_fn(|j| a[j] + t * (b[j] - a[j]))
}

/// One cubic piece per joint on `[0, h]`: `q(t) = y + b t + c t² + d t³`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub(crate) h: f64,
    y: JointVector,
    b: JointVector,
    c: JointVector,
    d: JointVector,
    /// Second derivatives at the two ends.
    m0: JointVector,
    m1: JointVector,
}

impl Piece {
    /// The cubic through `y0`, `y1` with end second derivatives `m0`, `m1`.
    pub(crate) fn new(
        y0: &JointVector,
        y1: &JointVector,
        h: f64,
        m0: JointVector,
        m1: JointVector,
    ) -> Self {
        Self {
            h,
            y: *y0,
            b: std::array::from_fn(|j| (y1[j] - y0[j]) / h - h * (2.0 * m0[j] + m1[j]) / 6.0),
            c: std::array::from_fn(|j| 0.5 * m0[j]),
            d: std::array::from_fn(|j| (m1[j] - m0[j]) / (6.0 * h)),
            m0,
            m1,
        }
    }

    pub(crate) fn eval(&self, t: f64) -> JointVector {
        std::array::from_fn(|j| self.y[j] + t * (self.b[j] + t * (self.c[j] + t * self.d[j])))
    }

    /// `q'(t)`.
    pub(crate) fn d1(&self, t: f64) -> JointVector {
        std::array::from_fn(|j| self.b[j] + t * (2.0 * self.c[j] + 3.0 * t * self.d[j]))
    }

    /// `q''(t)`.
    pub(crate) fn d2(&self, t: f64) -> JointVector {
        std::array::from_fn(|j| 2.0 * self.c[j] + 6.0 * t * self.d[j])
    }

    /// `max_j max_t |q_j(t) − chord_j(t)|`: how far the piece leaves the straight line between
    /// its ends. The difference is a cubic vanishing at both ends, so its extremes are where
    /// its derivative (a quadratic) vanishes, found in closed form.
    pub(crate) fn chord_deviation(&self) -> f64 {
        let mut worst = 0.0_f64;
        for j in 0..DOF {
            let end = self.eval(self.h)[j];
            let b = self.b[j] - (end - self.y[j]) / self.h;
            let diff = |t: f64| (t * (b + t * (self.c[j] + t * self.d[j]))).abs();
            // roots of b + 2c t + 3d t² = 0
            let (qa, qb, qc) = (3.0 * self.d[j], 2.0 * self.c[j], b);
            let mut roots = [f64::NAN; 2];
            if qa.abs() > 1e-300 {
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 {
                    let r = disc.sqrt();
                    roots = [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)];
                }
            } else if qb.abs() > 1e-300 {
                roots[0] = -qc / qb;
            }
            for t in roots {
                if t > 0.0 && t < self.h {
                    worst = worst.max(diff(t));
                }
            }
        }
        worst
    }

    /// `max |q'_j|` over the piece (q' is a quadratic: ends and vertex).
    fn max_speed(&self, j: usize) -> f64 {
        let v = |t: f64| (self.b[j] + t * (2.0 * self.c[j] + 3.0 * t * self.d[j])).abs();
        let mut m = v(0.0).max(v(self.h));
        if self.d[j] != 0.0 {
            let t = -self.c[j] / (3.0 * self.d[j]);
            if t > 0.0 && t < self.h {
                m = m.max(v(t));
            }
        }
        m
    }

    /// `max |q''_j|` over the piece (q'' is linear).
    fn max_accel(&self, j: usize) -> f64 {
        self.m0[j].abs().max(self.m1[j].abs())
    }

    /// Sub-intervals so each moves ≤ `step` per joint and leaves its chord by ≤ `tol`; with
    /// the resulting per-joint deviation bound. `None` when that takes too many.
    fn subdivision(&self, step: f64, tol: f64) -> Option<(usize, JointVector)> {
        let mut n = 1usize;
        for j in 0..DOF {
            n = n.max(steps_for(self.max_speed(j) * self.h, step));
            n = n.max(steps_for(
                self.h * (self.max_accel(j) / (8.0 * tol)).sqrt(),
                1.0,
            ));
        }
        if n >= MAX_SUBDIVISIONS {
            return None;
        }
        #[allow(clippy::cast_precision_loss)]
        let delta = self.h / n as f64;
        Some((
            n,
            std::array::from_fn(|j| self.max_accel(j) * delta * delta / 8.0),
        ))
    }
}

/// Second derivatives at the knots of a cubic spline through `y` with spacings `h`: natural
/// (zero second derivative) at an end whose slope is `None`, clamped to the slope otherwise.
/// The tridiagonal system is diagonally dominant; solved by the Thomas algorithm.
pub(crate) fn spline_second_derivatives(
    y: &[JointVector],
    h: &[f64],
    start_slope: Option<JointVector>,
    end_slope: Option<JointVector>,
) -> Vec<JointVector> {
    let m = h.len();
    let n = m + 1;
    let d: Vec<JointVector> = (0..m)
        .map(|i| std::array::from_fn(|j| (y[i + 1][j] - y[i][j]) / h[i]))
        .collect();
    // Rows: a_k M_{k-1} + b_k M_k + c_k M_{k+1} = r_k.
    let mut cp = vec![0.0; n];
    let mut rp = vec![[0.0; DOF]; n];
    let row = |k: usize| -> (f64, f64, f64, JointVector) {
        if k == 0 {
            match start_slope {
                None => (0.0, 1.0, 0.0, [0.0; DOF]),
                Some(s) => (
                    0.0,
                    2.0 * h[0],
                    h[0],
                    std::array::from_fn(|j| 6.0 * (d[0][j] - s[j])),
                ),
            }
        } else if k == m {
            match end_slope {
                None => (0.0, 1.0, 0.0, [0.0; DOF]),
                Some(s) => (
                    h[m - 1],
                    2.0 * h[m - 1],
                    0.0,
                    std::array::from_fn(|j| 6.0 * (s[j] - d[m - 1][j])),
                ),
            }
        } else {
            (
                h[k - 1],
                2.0 * (h[k - 1] + h[k]),
                h[k],
                std::array::from_fn(|j| 6.0 * (d[k][j] - d[k - 1][j])),
            )
        }
    };
    for k in 0..n {
        let (a, b, c, r) = row(k);
        let (cprev, rprev) = if k == 0 {
            (0.0, [0.0; DOF])
        } else {
            (cp[k - 1], rp[k - 1])
        };
        let denom = b - a * cprev;
        cp[k] = c / denom;
        rp[k] = std::array::from_fn(|j| (r[j] - a * rprev[j]) / denom);
    }
    let mut out = rp;
    for k in (0..n - 1).rev() {
        let next = out[k + 1];
        for j in 0..DOF {
            out[k][j] -= cp[k] * next[j];
        }
    }
    out
}

/// A maximal stretch of spans of one kind: `first..last` are span indices (knots
/// `first..=last`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    first: usize,
    last: usize,
    linear: bool,
    /// Spline spans whose pieces are fixed: validated already ([`Curve::freeze`]).
    frozen: bool,
}

/// What a validated run keeps: its report and the bounds it was validated with.
#[derive(Debug, Clone, PartialEq)]
struct Validated {
    report: PathReport,
    dev: JointVector,
    margin_m: f64,
}

/// The knots, per-span kind and repair depth, and the validation cache per span.
#[derive(Debug, Clone)]
struct Curve {
    knots: Vec<JointVector>,
    /// Parameter length of each span.
    h: Vec<f64>,
    linear: Vec<bool>,
    depth: Vec<u32>,
    /// Set on the first span of a run once that run validated; cleared when the run changes.
    validated: Vec<Option<Validated>>,
    /// Per span: its chord is known to be a valid motion (an input motion, a piece of one, or
    /// a shortcut validated at full resolution), so repairs may build on it.
    chord_valid: Vec<bool>,
    /// Per knot: its index in the input path (`None` for a knot added by a split).
    source: Vec<Option<usize>>,
    /// Per span: its cubic piece once validated as part of a run that failed further on
    /// ([`Curve::freeze`]); later repairs leave it as it is.
    frozen: Vec<Option<Frozen>>,
    parameter: SplineParameter,
}

/// A validated spline span kept as it is: its piece and what its validation measured.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Frozen {
    piece: Piece,
    /// The deviation bound and largest margin of the run it was validated in.
    dev: JointVector,
    margin_m: f64,
    /// The smallest distance that validation measured (up to where the run failed: a lower
    /// bound of the span's own).
    min_clearance_m: f64,
}

/// A run's samples (its first knot included), the per-joint chord deviation bound, the span of
/// each sample segment, and the first spline piece too curved to sample at the tolerance
/// (sampled as its chord; the bound is then infinite).
struct RunSamples {
    points: Vec<JointVector>,
    dev: JointVector,
    span_of: Vec<usize>,
    too_fine: Option<usize>,
}

impl RunSamples {
    /// The span holding sample segment `k` (the run's last span for a state past the end).
    fn span_of(&self, k: usize, run: &Run) -> usize {
        self.too_fine
            .or_else(|| self.span_of.get(k).copied())
            .unwrap_or(run.last.saturating_sub(1))
    }
}

impl Curve {
    /// The curve through `input[k]` for `k` in `kept` (increasing); a span whose ends are
    /// consecutive input waypoints has a valid chord.
    fn new(input: &[JointVector], kept: &[usize], parameter: SplineParameter) -> Self {
        let spans = kept.len().saturating_sub(1);
        let mut c = Self {
            h: Vec::with_capacity(spans),
            linear: vec![false; spans],
            depth: vec![0; spans],
            validated: vec![None; spans.max(1)],
            chord_valid: kept.windows(2).map(|w| w[1] == w[0] + 1).collect(),
            source: kept.iter().map(|&k| Some(k)).collect(),
            frozen: vec![None; spans],
            knots: kept.iter().map(|&k| input[k]).collect(),
            parameter,
        };
        c.h = (0..spans).map(|i| c.span_h(i)).collect();
        c
    }

    fn span_h(&self, i: usize) -> f64 {
        let l = norm(&sub(&self.knots[i + 1], &self.knots[i]));
        match self.parameter {
            SplineParameter::ChordLength => l,
            SplineParameter::Centripetal => l.sqrt(),
        }
    }

    fn spans(&self) -> usize {
        self.h.len()
    }

    fn runs(&self) -> Vec<Run> {
        let mut out = Vec::new();
        let mut first = 0;
        for i in 1..=self.spans() {
            if i == self.spans()
                || self.linear[i] != self.linear[first]
                || self.frozen[i].is_some() != self.frozen[first].is_some()
            {
                out.push(Run {
                    first,
                    last: i,
                    linear: self.linear[first],
                    frozen: self.frozen[first].is_some(),
                });
                first = i;
            }
        }
        if out.is_empty() {
            // A single knot: one empty run.
            out.push(Run {
                first: 0,
                last: 0,
                linear: true,
                frozen: false,
            });
        }
        out
    }

    fn set_validated(&mut self, run: &Run, report: PathReport, dev: JointVector, margin_m: f64) {
        self.validated[run.first] = Some(Validated {
            report,
            dev,
            margin_m,
        });
    }

    /// Forgets the validation of every span of the run around `span` (its spline changes).
    fn invalidate_run_of(&mut self, span: usize) {
        let run = self
            .runs()
            .into_iter()
            .find(|r| r.first <= span && span < r.last.max(r.first + 1));
        if let Some(r) = run {
            for i in r.first..r.last.max(r.first + 1) {
                self.validated[i] = None;
            }
        }
    }

    /// Splits span `i` at its chord midpoint (a point of the validated polyline).
    fn split(&mut self, i: usize) {
        let mid = lerp(&self.knots[i], &self.knots[i + 1], 0.5);
        let depth = self.depth[i] + 1;
        self.knots.insert(i + 1, mid);
        self.linear.insert(i + 1, false);
        self.depth[i] = depth;
        self.depth.insert(i + 1, depth);
        self.validated.insert(i + 1, None);
        self.chord_valid.insert(i + 1, self.chord_valid[i]);
        self.source.insert(i + 1, None);
        self.frozen.insert(i + 1, None);
        self.h[i] = self.span_h(i);
        let h1 = self.span_h(i + 1);
        self.h.insert(i + 1, h1);
    }

    /// Splits the failing span and its spline neighbours in the run, deepest first so indices
    /// stay right.
    fn refine_around(&mut self, span: usize, run: &Run, max_depth: u32) {
        self.invalidate_run_of(span);
        let lo = span.saturating_sub(1).max(run.first);
        let hi = (span + 1).min(run.last - 1);
        for i in (lo..=hi).rev() {
            if i == span || self.depth[i] < max_depth {
                self.split(i);
            }
        }
    }

    /// Validates the chords of `spans` not yet known valid; a chord that fails is replaced by
    /// the input path between its ends re-shortcut at full resolution (valid motions). True
    /// when the knots changed.
    fn check_chords(
        &mut self,
        spans: std::ops::Range<usize>,
        input: &[JointVector],
        validator: &mut Validator<'_>,
    ) -> bool {
        let mut restored = false;
        for i in spans.rev() {
            if self.chord_valid[i] {
                continue;
            }
            if validator.motion_valid(&self.knots[i], &self.knots[i + 1]) {
                self.chord_valid[i] = true;
                continue;
            }
            // Unchecked chords come only from the shortcut, whose knots are input waypoints.
            let (Some(a), Some(b)) = (self.source[i], self.source[i + 1]) else {
                continue;
            };
            self.invalidate_run_of(i);
            let kept: Vec<usize> = farthest_visible_shortcut(validator, &input[a..=b])
                .into_iter()
                .map(|k| a + k)
                .filter(|&k| k != a && k != b)
                .collect();
            let between = kept.len();
            let at = i + 1..i + 1;
            self.knots
                .splice(at.clone(), kept.iter().map(|&k| input[k]));
            self.source
                .splice(at.clone(), kept.iter().map(|&k| Some(k)));
            self.linear
                .splice(at.clone(), std::iter::repeat_n(false, between));
            self.validated
                .splice(at.clone(), std::iter::repeat_n(None, between));
            self.frozen
                .splice(at.clone(), std::iter::repeat_n(None, between));
            self.chord_valid[i] = true;
            self.chord_valid
                .splice(at.clone(), std::iter::repeat_n(true, between));
            self.depth[i] = 0;
            self.depth
                .splice(at.clone(), std::iter::repeat_n(0, between));
            self.h[i] = self.span_h(i);
            let hs: Vec<f64> = (i + 1..=i + between).map(|k| self.span_h(k)).collect();
            self.h.splice(at, hs);
            restored = true;
        }
        restored
    }

    /// Makes span `i` straight; its run splits and the runs beside it get new end slopes.
    fn make_linear(&mut self, i: usize) {
        self.invalidate_run_of(i);
        self.linear[i] = true;
        for k in [i.wrapping_sub(1), i + 1] {
            if k < self.spans() {
                // A frozen piece keeps its own slope: it must give way to meet the line.
                self.frozen[k] = None;
                self.invalidate_run_of(k);
            }
        }
        self.invalidate_run_of(i);
    }

    /// Keeps spans `run.first..upto` of spline run `run` as they are: their samples were
    /// validated (the run failed later on), and a repair further on no longer moves them;
    /// the rest of the run is fitted anew, clamped to their end slope (C¹ there).
    fn freeze(
        &mut self,
        run: &Run,
        upto: usize,
        dev: JointVector,
        margin_m: f64,
        min_clearance_m: f64,
    ) {
        let pieces = self.pieces(run);
        for i in run.first..upto {
            self.frozen[i] = Some(Frozen {
                piece: pieces[i - run.first],
                dev,
                margin_m,
                min_clearance_m,
            });
            self.validated[i] = None;
        }
    }

    /// The slope (per unit parameter) of linear span `i`.
    fn linear_slope(&self, i: usize) -> JointVector {
        let d = sub(&self.knots[i + 1], &self.knots[i]);
        std::array::from_fn(|j| d[j] / self.h[i])
    }

    /// The cubic pieces of a spline run (clamped to a linear neighbour's slope, natural at a
    /// path end).
    fn pieces(&self, run: &Run) -> Vec<Piece> {
        if run.frozen {
            return self.frozen[run.first..run.last]
                .iter()
                .flatten()
                .map(|f| f.piece)
                .collect();
        }
        let y = &self.knots[run.first..=run.last];
        let h = &self.h[run.first..run.last];
        let start = (run.first > 0).then(|| match &self.frozen[run.first - 1] {
            Some(f) => f.piece.d1(f.piece.h),
            None => self.linear_slope(run.first - 1),
        });
        let end = (run.last < self.spans()).then(|| match &self.frozen[run.last] {
            Some(f) => f.piece.d1(0.0),
            None => self.linear_slope(run.last),
        });
        let m = spline_second_derivatives(y, h, start, end);
        (0..h.len())
            .map(|i| Piece::new(&y[i], &y[i + 1], h[i], m[i], m[i + 1]))
            .collect()
    }

    /// The samples of a run (see [`RunSamples`]).
    fn sample_run(&self, run: &Run, settings: &SmoothingSettings) -> RunSamples {
        let mut out = RunSamples {
            points: vec![self.knots[run.first]],
            dev: [0.0; DOF],
            span_of: Vec::new(),
            too_fine: None,
        };
        let push_linear = |out: &mut RunSamples, i: usize| {
            let (a, b) = (self.knots[i], self.knots[i + 1]);
            let n = steps_for(max_abs(&sub(&b, &a)), settings.sample_step_rad);
            for k in 1..=n {
                #[allow(clippy::cast_precision_loss)]
                out.points.push(if k == n {
                    b
                } else {
                    lerp(&a, &b, k as f64 / n as f64)
                });
                out.span_of.push(i);
            }
        };
        if run.linear {
            for i in run.first..run.last {
                push_linear(&mut out, i);
            }
            return out;
        }
        for (p, piece) in self.pieces(run).iter().enumerate() {
            let i = run.first + p;
            match piece.subdivision(settings.sample_step_rad, settings.chord_tolerance_rad) {
                Some((n, d)) => {
                    for j in 0..DOF {
                        out.dev[j] = out.dev[j].max(d[j]);
                    }
                    for k in 1..=n {
                        #[allow(clippy::cast_precision_loss)]
                        let t = piece.h * k as f64 / n as f64;
                        out.points.push(if k == n {
                            self.knots[i + 1]
                        } else {
                            piece.eval(t)
                        });
                        out.span_of.push(i);
                    }
                }
                None => {
                    out.dev = [f64::INFINITY; DOF];
                    out.too_fine = out.too_fine.or(Some(i));
                    push_linear(&mut out, i);
                }
            }
        }
        out
    }

    /// Every sample of the curve with its normalised parameter; a corner with a blend is
    /// sampled along the blend.
    fn sample_all(
        &self,
        settings: &SmoothingSettings,
        blends: &[Option<BlendedCorner>],
    ) -> (Vec<JointVector>, Vec<f64>) {
        let total: f64 = self.h.iter().sum();
        let mut u0 = vec![0.0; self.spans() + 1];
        for i in 0..self.spans() {
            u0[i + 1] = u0[i] + self.h[i];
        }
        let mut samples = vec![self.knots[0]];
        let mut s = vec![0.0];
        let norm_u = |u: f64| if total > 0.0 { u / total } else { 0.0 };
        for run in self.runs() {
            if run.linear {
                for (q, u) in self.linear_run_points(&run, settings, blends, &u0) {
                    samples.push(q);
                    s.push(norm_u(u));
                }
                continue;
            }
            let rs = self.sample_run(&run, settings);
            // Samples are uniform in the parameter within each span.
            let mut k = 0;
            while k < rs.span_of.len() {
                let i = rs.span_of[k];
                let count = rs.span_of[k..].iter().take_while(|&&x| x == i).count();
                for m in 1..=count {
                    #[allow(clippy::cast_precision_loss)]
                    let u = u0[i] + self.h[i] * m as f64 / count as f64;
                    s.push(norm_u(u));
                }
                k += count;
            }
            samples.extend_from_slice(&rs.points[1..]);
        }
        if total > 0.0 {
            if let Some(last) = s.last_mut() {
                *last = 1.0;
            }
        }
        (samples, s)
    }

    /// A linear run's samples after its first knot, with their (unnormalised) parameter: each
    /// span's chord from the end of the blend at its first knot (or the knot) to the start of
    /// the blend at its last knot (or the knot), then that blend. Without blends these are
    /// exactly [`Curve::sample_run`]'s.
    fn linear_run_points(
        &self,
        run: &Run,
        settings: &SmoothingSettings,
        blends: &[Option<BlendedCorner>],
        u0: &[f64],
    ) -> Vec<(JointVector, f64)> {
        let blend = |k: usize| blends.get(k).and_then(Option::as_ref);
        let mut out = Vec::new();
        for i in run.first..run.last {
            let (k0, k1) = (self.knots[i], self.knots[i + 1]);
            let length = norm(&sub(&k1, &k0));
            let frac = |q: &JointVector, from: &JointVector| {
                if length > 0.0 {
                    norm(&sub(q, from)) / length
                } else {
                    0.0
                }
            };
            let (a, fa) = blend(i).map_or((k0, 0.0), |b| (b.blend.b, frac(&b.blend.b, &k0)));
            let (b, fb) =
                blend(i + 1).map_or((k1, 1.0), |b| (b.blend.a, 1.0 - frac(&b.blend.a, &k1)));
            if a != b {
                let n = steps_for(max_abs(&sub(&b, &a)), settings.sample_step_rad);
                for k in 1..=n {
                    #[allow(clippy::cast_precision_loss)]
                    let t = k as f64 / n as f64;
                    let q = if k == n { b } else { lerp(&a, &b, t) };
                    out.push((q, u0[i] + self.h[i] * (fa + t * (fb - fa))));
                }
            }
            if let Some(bc) = blend(i + 1) {
                // The blend runs from `fb` on this span to its end's fraction on the next.
                let next_len = norm(&sub(&self.knots[i + 2], &k1));
                let fc = if next_len > 0.0 {
                    norm(&sub(&bc.blend.b, &k1)) / next_len
                } else {
                    0.0
                };
                let (ua, ub) = (u0[i] + self.h[i] * fb, u0[i + 1] + self.h[i + 1] * fc);
                let points = bc.blend.samples(bc.n);
                for (m, q) in points.iter().enumerate().skip(1) {
                    #[allow(clippy::cast_precision_loss)]
                    let t = m as f64 / bc.n as f64;
                    out.push((*q, ua + t * (ub - ua)));
                }
            }
        }
        out
    }

    /// Interior knots of the linear runs where the path changes direction.
    fn corners(&self) -> Vec<usize> {
        (1..self.spans())
            .filter(|&k| {
                self.linear[k - 1]
                    && self.linear[k]
                    && is_corner(&self.knots[k - 1], &self.knots[k], &self.knots[k + 1])
            })
            .collect()
    }

    /// Samples before the first one of the run starting at span `first`.
    fn samples_before(&self, first: usize, settings: &SmoothingSettings) -> usize {
        self.runs()
            .iter()
            .filter(|r| r.last <= first && r.last > r.first)
            .map(|r| self.sample_run(r, settings).span_of.len())
            .sum()
    }
}

/// Validates one run's samples: linear runs as they are, spline runs with the clearances
/// raised by the margin their chord deviation allows (module doc). Returns the report, the
/// deviation bound and the margin.
fn validate_run(
    curve: &Curve,
    run: &Run,
    settings: &SmoothingSettings,
    validator: &mut Validator<'_>,
) -> (PathReport, JointVector, f64) {
    let rs = curve.sample_run(run, settings);
    let margins = if run.linear {
        ClearanceMargins::default()
    } else {
        deviation_margins(&rs.dev, validator)
    };
    let margin_m = largest(&margins);
    if !margin_m.is_finite() {
        // A piece too curved to sample at the tolerance: fail it so it is repaired.
        let report = PathReport {
            valid: false,
            first_bad_segment: Some(0),
            min_clearance_m: f64::NAN,
            states_checked: 0,
            fault: None,
        };
        return (report, rs.dev, margin_m);
    }
    let (report, _) = validator.path_with_margins(&rs.points, margins);
    (report, rs.dev, margin_m)
}

/// The clearance margins a chord deviation of `dev` per joint needs (module doc): per capsule
/// how far it can move it, per self pair how far it can move the two bodies relative to each
/// other.
fn deviation_margins(dev: &JointVector, validator: &Validator<'_>) -> ClearanceMargins {
    let zero = [0.0; DOF];
    ClearanceMargins {
        obstacle_m: (0..validator.world.n_capsules())
            .map(|c| validator.world.motion_bound(c, &zero, dev))
            .collect(),
        self_m: (0..validator.world.self_pairs.len())
            .map(|k| validator.pair_motion_bound(k, &zero, dev))
            .collect(),
    }
}

/// The largest margin of any capsule or pair (infinite for an unbounded deviation).
fn largest(margins: &ClearanceMargins) -> f64 {
    margins
        .obstacle_m
        .iter()
        .chain(&margins.self_m)
        .fold(
            0.0,
            |m, &x| if x.is_nan() { f64::INFINITY } else { m.max(x) },
        )
}

/// A corner blend that validated, with its sample count and the bounds it was validated with.
#[derive(Debug, Clone, PartialEq)]
struct BlendedCorner {
    blend: ParabolicBlend,
    n: usize,
    report: PathReport,
    dev: JointVector,
    margin_m: f64,
}

/// Rounds each velocity corner of the (validated) curve's linear runs with the largest
/// parabolic blend that validates (halving it up to `corner_blend_tries` times); the blend is
/// sampled and validated as a spline stretch is (module doc). Fills `blends` per knot and
/// returns the corners found and those blended.
fn blend_corners(
    curve: &Curve,
    settings: &SmoothingSettings,
    validator: &mut Validator<'_>,
    blends: &mut [Option<BlendedCorner>],
) -> (usize, usize) {
    let corners = curve.corners();
    let mut blended = 0;
    for &k in &corners {
        let mut f = 0.5;
        for _ in 0..settings.corner_blend_tries {
            let tried = ParabolicBlend::at_corner(
                &curve.knots[k - 1],
                &curve.knots[k],
                &curve.knots[k + 1],
                f,
            );
            f *= 0.5;
            let Some(blend) = tried else { break };
            let (n, dev) =
                blend.subdivision(settings.sample_step_rad, settings.chord_tolerance_rad);
            let margins = deviation_margins(&dev, validator);
            let margin_m = largest(&margins);
            if !margin_m.is_finite() {
                continue;
            }
            let (report, _) = validator.path_with_margins(&blend.samples(n), margins);
            if report.valid {
                blends[k] = Some(BlendedCorner {
                    blend,
                    n,
                    report,
                    dev,
                    margin_m,
                });
                blended += 1;
                break;
            }
        }
    }
    (corners.len(), blended)
}

/// The combined report over runs.
#[derive(Debug, Default)]
struct Combined {
    min_clearance_m: Option<f64>,
    states_checked: usize,
}

impl Combined {
    fn add(&mut self, r: &PathReport) {
        self.add_clearance(r.min_clearance_m);
        self.states_checked += r.states_checked;
    }

    fn add_clearance(&mut self, m: f64) {
        if m.is_finite() {
            self.min_clearance_m = Some(self.min_clearance_m.map_or(m, |x| x.min(m)));
        }
    }

    fn finish(self) -> PathReport {
        PathReport {
            valid: true,
            first_bad_segment: None,
            min_clearance_m: self.min_clearance_m.unwrap_or(f64::INFINITY),
            states_checked: self.states_checked,
            fault: None,
        }
    }

    /// The report of a run that failed on the input polyline, its segment index translated to
    /// the whole curve's samples.
    fn failed(
        self,
        r: PathReport,
        curve: &Curve,
        run: &Run,
        settings: &SmoothingSettings,
    ) -> PathReport {
        let before = curve.samples_before(run.first, settings);
        PathReport {
            valid: false,
            first_bad_segment: r.first_bad_segment.map(|k| before + k),
            min_clearance_m: self.min_clearance_m.unwrap_or(r.min_clearance_m),
            states_checked: self.states_checked,
            fault: r.fault,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{ArmWorld, ValidationSettings};
    use crate::kinematics::RobotModel;
    use crate::plan::tests::{case_q, case_scene, planned_case};
    use crate::plan::PlannerSettings;
    use crate::rng::SplitMix64;

    fn random_knots(seed: u64, n: usize) -> Vec<JointVector> {
        let mut rng = SplitMix64::new(seed);
        let mut q = [0.0; DOF];
        (0..n)
            .map(|_| {
                for x in &mut q {
                    *x += 0.6 * (rng.next_f64() - 0.5);
                }
                q
            })
            .collect()
    }

    fn curve_through(knots: &[JointVector], parameter: SplineParameter) -> Curve {
        let all: Vec<usize> = (0..knots.len()).collect();
        Curve::new(knots, &all, parameter)
    }

    /// The whole curve evaluated at parameter `u` (for oracles: piece lookup only).
    fn eval_at(curve: &Curve, pieces: &[Piece], u: f64) -> JointVector {
        let mut u0 = 0.0;
        for (i, p) in pieces.iter().enumerate() {
            if u <= u0 + curve.h[i] || i + 1 == pieces.len() {
                return p.eval(u - u0);
            }
            u0 += curve.h[i];
        }
        curve.knots[0]
    }

    #[test]
    fn spline_interpolates_and_is_c2() {
        for (seed, parameter) in [
            (1, SplineParameter::Centripetal),
            (2, SplineParameter::ChordLength),
        ] {
            let curve = curve_through(&random_knots(seed, 12), parameter);
            let run = curve.runs()[0];
            assert_eq!((run.first, run.last, run.linear), (0, 11, false));
            let pieces = curve.pieces(&run);
            for (i, p) in pieces.iter().enumerate() {
                for j in 0..DOF {
                    assert_eq!(p.eval(0.0)[j], curve.knots[i][j]);
                    assert!((p.eval(p.h)[j] - curve.knots[i + 1][j]).abs() < 1e-12);
                }
            }
            // Finite differences either side of every interior knot agree to within what a
            // continuous q'' can change over the stencil (|q'''| ≤ 6|d| on the two pieces).
            let mut u = 0.0;
            for i in 0..pieces.len() - 1 {
                u += curve.h[i];
                let e = 1e-4 * curve.h[i].min(curve.h[i + 1]);
                let f = |x: f64| eval_at(&curve, &pieces, x);
                let d2 = |x: f64| -> JointVector {
                    let (a, b, c) = (f(x - e), f(x), f(x + e));
                    std::array::from_fn(|j| (a[j] - 2.0 * b[j] + c[j]) / (e * e))
                };
                let d1 = |x: f64| -> JointVector {
                    let (a, c) = (f(x - e), f(x + e));
                    std::array::from_fn(|j| (c[j] - a[j]) / (2.0 * e))
                };
                let (l2, r2) = (d2(u - 2.0 * e), d2(u + 2.0 * e));
                let (l1, r1) = (d1(u - 2.0 * e), d1(u + 2.0 * e));
                for j in 0..DOF {
                    let jerk = 6.0 * pieces[i].d[j].abs().max(pieces[i + 1].d[j].abs());
                    assert!(
                        (l2[j] - r2[j]).abs() <= 5.0 * e * jerk + 1e-4,
                        "q'' jumps at knot {} joint {j}: {} vs {}",
                        i + 1,
                        l2[j],
                        r2[j]
                    );
                    let acc = pieces[i].max_accel(j).max(pieces[i + 1].max_accel(j));
                    assert!((l1[j] - r1[j]).abs() <= 5.0 * e * acc + 1e-6);
                }
            }
            // Natural ends.
            assert!(pieces[0].m0.iter().all(|&m| m == 0.0));
            assert!(pieces[pieces.len() - 1].m1.iter().all(|&m| m == 0.0));
        }
    }

    #[test]
    fn spline_meets_a_linear_span_with_its_slope() {
        let mut curve = curve_through(&random_knots(3, 8), SplineParameter::Centripetal);
        curve.make_linear(3);
        let runs = curve.runs();
        assert_eq!(runs.len(), 3);
        let before = curve.pieces(&runs[0]);
        let after = curve.pieces(&runs[2]);
        let slope = curve.linear_slope(3);
        let end = before[before.len() - 1];
        for j in 0..DOF {
            assert!((end.d1(end.h)[j] - slope[j]).abs() < 1e-9);
            assert!((after[0].d1(0.0)[j] - slope[j]).abs() < 1e-9);
        }
    }

    /// Freezing the front of a run keeps its samples bit for bit through a repair behind it
    /// (a split, then a span made linear next to the frozen part), and the refitted rest meets
    /// it with its slope (C¹).
    #[test]
    fn frozen_spans_keep_their_samples_and_meet_the_rest_with_their_slope() {
        let settings = SmoothingSettings::default();
        let mut curve = curve_through(&random_knots(5, 10), SplineParameter::Centripetal);
        let run = curve.runs()[0];
        let before = curve.sample_run(&run, &settings);
        curve.freeze(&run, 4, before.dev, 0.001, 0.1);
        let runs = curve.runs();
        assert_eq!(runs.len(), 2);
        assert!(runs[0].frozen && !runs[1].frozen);
        assert_eq!((runs[0].last, runs[1].first), (4, 4));
        let frozen_points = |c: &Curve| c.sample_run(&c.runs()[0], &settings).points;
        let kept = frozen_points(&curve);
        assert_eq!(kept[..], before.points[..kept.len()]);
        let meets_with_slope = |c: &Curve| {
            let runs = c.runs();
            let end = *c.pieces(&runs[0]).last().unwrap();
            let start = c.pieces(&runs[1])[0];
            (0..DOF).all(|j| (end.d1(end.h)[j] - start.d1(0.0)[j]).abs() < 1e-9)
        };
        assert!(meets_with_slope(&curve));
        // The rest changes (a split), the frozen part does not.
        curve.split(5);
        assert_eq!(frozen_points(&curve), kept);
        assert!(meets_with_slope(&curve));
        assert_ne!(curve.pieces(&curve.runs()[1])[0], curve.pieces(&run)[4]);
        // A line next to it: the frozen span beside it gives way (refitted to meet the line).
        curve.make_linear(4);
        assert!(curve.frozen[3].is_none() && curve.frozen[2].is_some());
        let runs = curve.runs();
        assert_eq!(runs.len(), 4);
        let last = *curve.pieces(&runs[1]).last().unwrap();
        let slope = curve.linear_slope(4);
        assert!((0..DOF).all(|j| (last.d1(last.h)[j] - slope[j]).abs() < 1e-9));
    }

    /// Steps and chord deviations of the samples, measured by evaluating the spline densely
    /// between samples (not with the bound code).
    #[test]
    fn samples_respect_step_and_deviation_bound() {
        for seed in 0..20 {
            let settings = SmoothingSettings {
                sample_step_rad: 0.05,
                chord_tolerance_rad: 0.001,
                ..SmoothingSettings::default()
            };
            let curve = curve_through(&random_knots(seed, 10), SplineParameter::Centripetal);
            let run = curve.runs()[0];
            let rs = curve.sample_run(&run, &settings);
            for w in rs.points.windows(2) {
                assert!(max_abs(&sub(&w[1], &w[0])) <= settings.sample_step_rad + 1e-12);
            }
            assert!(rs.dev.iter().all(|&d| d <= settings.chord_tolerance_rad));
            let pieces = curve.pieces(&run);
            let mut worst = [0.0f64; DOF];
            let mut k = 0;
            while k < rs.span_of.len() {
                let i = rs.span_of[k];
                let n = rs.span_of[k..].iter().take_while(|&&x| x == i).count();
                for m in 0..n {
                    let (a, b) = (rs.points[k + m], rs.points[k + m + 1]);
                    for f in 1..64 {
                        let frac = f64::from(f) / 64.0;
                        #[allow(clippy::cast_precision_loss)]
                        let t = pieces[i].h * (m as f64 + frac) / n as f64;
                        let q = pieces[i].eval(t);
                        let chord = lerp(&a, &b, frac);
                        for j in 0..DOF {
                            worst[j] = worst[j].max((q[j] - chord[j]).abs());
                        }
                    }
                }
                k += n;
            }
            for j in 0..DOF {
                assert!(
                    worst[j] <= rs.dev[j] + 1e-12,
                    "joint {j}: {} > {}",
                    worst[j],
                    rs.dev[j]
                );
            }
        }
    }

    #[test]
    fn densify_linear_steps_and_parameter() {
        let w = [
            [0.0; DOF],
            [0.12, 0.0, 0.0, 0.0, 0.0, -0.3],
            [0.12, 0.01, 0.0, 0.0, 0.0, -0.3],
        ];
        let (q, s) = densify_linear(&w, 0.05).unwrap();
        assert_eq!(q.first(), Some(&w[0]));
        assert_eq!(q.last(), Some(&w[2]));
        assert_eq!(q.len(), s.len());
        assert_eq!(q.len(), 1 + 6 + 1);
        for p in q.windows(2) {
            assert!(max_abs(&sub(&p[1], &p[0])) <= 0.05 + 1e-12);
        }
        assert!(s.windows(2).all(|p| p[1] > p[0]));
        assert_eq!((s[0], s[s.len() - 1]), (0.0, 1.0));
        let (q1, s1) = densify_linear(&w[..1], 0.05).unwrap();
        assert_eq!((q1.len(), s1), (1, vec![0.0]));
        assert!(densify_linear(&w, 0.0).is_err());
        assert!(densify_linear(&[], 0.05).is_err());
    }

    fn planned(case: u8) -> (crate::geometry::Scene, Vec<JointVector>, f64) {
        let s = PlannerSettings::default();
        let (scene, q_path) = planned_case(case, &s);
        (scene, q_path, s.validation.clearance_m)
    }

    /// The paper cases (the tool passes between two boxes): smoothed, validated, every knot
    /// and sample within bounds; re-checked by exact state checks on the samples' chords at
    /// 0.001 rad.
    #[test]
    fn paper_cases_come_out_smoothed_and_validated() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let (scene, q_path, clearance_m) = planned(case);
            let vs = ValidationSettings {
                clearance_m,
                ..ValidationSettings::default()
            };
            let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
            let settings = SmoothingSettings::default();
            let out = smooth_path(&q_path, &settings, &mut v).unwrap();
            println!(
                "case {case}: {} waypoints -> {} after shortcut, {} knots, {} samples, repaired {}, linear {}, rounds {}, dev {:?}, margin {:.4} m, clearance {:.4} m",
                q_path.len(), out.shortcut_waypoints, out.knots, out.samples.len(), out.repaired_spans,
                out.linear_spans, out.rounds, out.max_chord_deviation_rad, out.margin_m, out.report.min_clearance_m
            );
            assert!(out.report.valid, "{:?}", out.report);
            assert_well_formed(&out, &q_path, &settings);
            assert!(out.linear_spans * 5 <= out.knots, "mostly smoothed");
            let mut exact = Validator::new(ArmWorld::new(&robot, &scene), vs).exact();
            let (dense, _) = densify_linear(&out.samples, 0.001).unwrap();
            assert!(dense.iter().all(|q| exact.state_valid(q)));
        }
    }

    /// `out` joins `q_path`'s ends, its parameter rises, its samples are at most the sample
    /// step apart and its chord deviation within the tolerance.
    fn assert_well_formed(
        out: &SmoothedPath,
        q_path: &[JointVector],
        settings: &SmoothingSettings,
    ) {
        assert_eq!(out.samples.first(), q_path.first());
        assert_eq!(out.samples.last(), q_path.last());
        assert_eq!(out.samples.len(), out.s.len());
        assert!(out.s.windows(2).all(|p| p[1] >= p[0]));
        for w in out.samples.windows(2) {
            assert!(max_abs(&sub(&w[1], &w[0])) <= settings.sample_step_rad + 1e-12);
        }
        assert!(out
            .max_chord_deviation_rad
            .iter()
            .all(|&d| d <= settings.chord_tolerance_rad));
    }

    /// Paper case `case` planned, with validation settings whose clearance is raised until
    /// its polyline grazes it (0.2 mm of slack left): `(scene, q_path, settings)`.
    fn grazing(
        robot: &RobotModel,
        case: u8,
    ) -> (crate::geometry::Scene, Vec<JointVector>, ValidationSettings) {
        let (scene, q_path, clearance_m) = planned(case);
        let mut probe = Validator::new(
            ArmWorld::new(robot, &scene),
            ValidationSettings {
                clearance_m,
                ..ValidationSettings::default()
            },
        )
        .exact();
        let graze = probe.path(&q_path).min_clearance_m - 2e-4;
        assert!(graze > clearance_m);
        let vs = ValidationSettings {
            clearance_m: graze,
            ..ValidationSettings::default()
        };
        (scene, q_path, vs)
    }

    /// A tight gap: the clearance is raised until the planner's polyline grazes it (slack
    /// 0.2 mm), so the spline through its waypoints must be repaired where it bulges. The
    /// repair stays local: valid, and most spans still spline.
    #[test]
    fn grazing_polyline_is_repaired_locally() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let (scene, q_path, vs) = grazing(&robot, case);
            let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
            assert!(v.path(&q_path).valid);
            for parameter in [SplineParameter::Centripetal, SplineParameter::ChordLength] {
                let settings = SmoothingSettings {
                    shortcut: false,
                    parameter,
                    ..SmoothingSettings::default()
                };
                let out = smooth_path(&q_path, &settings, &mut v).unwrap();
                println!(
                    "grazing case {case} {parameter:?}: {} knots, repaired {}, linear {}, rounds {}, margin {:.4}",
                    out.knots, out.repaired_spans, out.linear_spans, out.rounds, out.margin_m
                );
                assert!(out.report.valid, "{:?}", out.report);
                assert!(out.repaired_spans > 0);
                assert!(out.linear_spans * 3 < out.knots, "mostly smoothed");
                let mut exact = Validator::new(ArmWorld::new(&robot, &scene), vs).exact();
                let (dense, _) = densify_linear(&out.samples, 0.001).unwrap();
                assert!(dense.iter().all(|q| exact.state_valid(q)));
            }
        }
    }

    /// The samples where the chords before and after turn by more than `angle_rad` (an oracle
    /// on the samples alone: a spline sampled coarsely where it bends turns there too).
    fn sharp_turns(samples: &[JointVector], angle_rad: f64) -> Vec<JointVector> {
        samples
            .windows(3)
            .filter(|w| {
                let (d0, d1) = (sub(&w[1], &w[0]), sub(&w[2], &w[1]));
                let dot: f64 = (0..DOF).map(|j| d0[j] * d1[j]).sum();
                (dot / (norm(&d0) * norm(&d1))).clamp(-1.0, 1.0).acos() > angle_rad
            })
            .map(|w| w[1])
            .collect()
    }

    /// Where a repair goes linear at once (no refinements, the grazing polyline of the test
    /// above) it leaves velocity corners; the blends round every one: no corner left, the
    /// samples turn sharply only where the curve with corners did too (its spline stretches)
    /// and at fewer places, every sample and motion valid (re-checked by exact state checks at
    /// 0.001 rad), steps and deviations within the settings, and the curve no longer.
    #[test]
    fn corners_of_a_linear_repair_are_blended() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let (scene, q_path, vs) = grazing(&robot, case);
            let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
            let linear_at_once = SmoothingSettings {
                shortcut: false,
                max_refinements: 0,
                corner_blend_tries: 0,
                ..SmoothingSettings::default()
            };
            let kept = smooth_path(&q_path, &linear_at_once, &mut v).unwrap();
            let settings = SmoothingSettings {
                corner_blend_tries: 10,
                ..linear_at_once
            };
            let out = smooth_path(&q_path, &settings, &mut v).unwrap();
            let length =
                |q: &[JointVector]| -> f64 { q.windows(2).map(|w| norm(&sub(&w[1], &w[0]))).sum() };
            println!(
                "case {case}: corners {} -> {} (blended {}), sharp turns {} -> {}, length {:.4} -> {:.4} rad, margin {:.5} m",
                kept.velocity_corners, out.velocity_corners, out.blended_corners,
                sharp_turns(&kept.samples, 0.12).len(), sharp_turns(&out.samples, 0.12).len(),
                length(&kept.samples), length(&out.samples), out.margin_m
            );
            assert!(kept.report.valid && kept.velocity_corners > 0);
            assert!(out.report.valid, "{:?}", out.report);
            assert_eq!(out.velocity_corners, 0);
            assert_eq!(out.blended_corners, kept.velocity_corners);
            assert_eq!(out.linear_spans, kept.linear_spans);
            let (before, after) = (
                sharp_turns(&kept.samples, 0.12),
                sharp_turns(&out.samples, 0.12),
            );
            assert!(after.iter().all(|q| before.contains(q)));
            assert!(after.len() < before.len());
            assert!(length(&out.samples) <= length(&kept.samples) + 1e-9);
            assert_well_formed(&out, &q_path, &settings);
            let mut exact = Validator::new(ArmWorld::new(&robot, &scene), vs).exact();
            let (dense, _) = densify_linear(&out.samples, 0.001).unwrap();
            assert!(dense.iter().all(|q| exact.state_valid(q)));
        }
    }

    /// A chord the shortcut kept without the full check is validated before a repair builds
    /// on it; one that fails (here: start to goal straight through the boxes) gives way to the
    /// input path between its ends, re-shortcut at full resolution.
    #[test]
    fn an_invalid_chord_is_replaced_by_the_input_waypoints() {
        let robot = RobotModel::aubo_i10();
        let (scene, q_path, clearance_m) = planned(1);
        let vs = ValidationSettings {
            clearance_m,
            ..ValidationSettings::default()
        };
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
        let last = q_path.len() - 1;
        assert!(!v.motion_valid(&q_path[0], &q_path[last]));
        let mut curve = Curve::new(&q_path, &[0, last], SplineParameter::Centripetal);
        assert_eq!(curve.chord_valid, vec![false]);
        assert!(curve.check_chords(0..1, &q_path, &mut v));
        let kept = farthest_visible_shortcut(&mut v, &q_path);
        let expected: Vec<JointVector> = kept.iter().map(|&k| q_path[k]).collect();
        assert_eq!(curve.knots, expected);
        assert!(expected.len() > 2);
        assert_eq!(curve.h.len(), expected.len() - 1);
        assert!(curve.chord_valid.iter().all(|&c| c));
        assert!(curve.source.iter().zip(&kept).all(|(s, &k)| *s == Some(k)));
        assert!(
            Validator::new(ArmWorld::new(&robot, &scene), vs)
                .path(&curve.knots)
                .valid
        );
        let spans = curve.spans();
        assert!(
            !curve.check_chords(0..spans, &q_path, &mut v),
            "nothing left to check"
        );
        // A valid chord is only marked: consecutive waypoints of the validated path are one.
        assert!(v.motion_valid(&q_path[0], &q_path[1]));
        let mut two = Curve::new(&q_path, &[0, 1], SplineParameter::Centripetal);
        assert!(!two.check_chords(0..1, &q_path, &mut v));
        assert_eq!(two.knots, vec![q_path[0], q_path[1]]);
        assert_eq!(two.chord_valid, vec![true]);
    }

    #[test]
    fn same_input_same_output() {
        let robot = RobotModel::aubo_i10();
        let (scene, q_path, clearance_m) = planned(1);
        let vs = ValidationSettings {
            clearance_m,
            ..ValidationSettings::default()
        };
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
        let a = smooth_path(&q_path, &SmoothingSettings::default(), &mut v).unwrap();
        let b = smooth_path(&q_path, &SmoothingSettings::default(), &mut v).unwrap();
        assert_eq!(a, b);
    }

    /// A polyline through an obstacle cannot be smoothed into a valid curve: the report says
    /// where, and nothing panics.
    #[test]
    fn an_invalid_polyline_is_reported() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let (qs, qg) = case_q(1);
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let mid = lerp(&qs, &qg, 0.5);
        let settings = SmoothingSettings {
            shortcut: false,
            ..SmoothingSettings::default()
        };
        let out = smooth_path(&[qs, mid, qg], &settings, &mut v).unwrap();
        assert!(!out.report.valid);
        assert!(out
            .report
            .first_bad_segment
            .is_some_and(|k| k + 1 < out.samples.len()));
        assert!(out.has_linear_stretch());
    }

    #[test]
    fn bad_input_is_an_error_naming_the_field() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let s = SmoothingSettings::default();
        let field = |r: CoreResult<SmoothedPath>| match r {
            Err(CoreError::InvalidInput { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(field(smooth_path(&[], &s, &mut v)), "waypoints");
        let mut q = [0.0; DOF];
        q[2] = f64::NAN;
        assert_eq!(
            field(smooth_path(&[[0.0; DOF], q], &s, &mut v)),
            "waypoints[1]"
        );
        let bad = SmoothingSettings {
            sample_step_rad: 0.0,
            ..s
        };
        assert_eq!(
            field(smooth_path(&[[0.0; DOF]], &bad, &mut v)),
            "sample_step_rad"
        );
        let bad = SmoothingSettings {
            chord_tolerance_rad: f64::NAN,
            ..s
        };
        assert_eq!(
            field(smooth_path(&[[0.0; DOF]], &bad, &mut v)),
            "chord_tolerance_rad"
        );
    }

    #[test]
    fn a_single_state_and_a_single_motion() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let (qs, _) = case_q(1);
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let s = SmoothingSettings::default();
        let one = smooth_path(&[qs, qs], &s, &mut v).unwrap();
        assert!(one.report.valid);
        assert_eq!((one.samples, one.s), (vec![qs], vec![0.0]));
        let mut q1 = qs;
        q1[0] += 0.2;
        let two = smooth_path(&[qs, q1], &s, &mut v).unwrap();
        assert!(two.report.valid);
        assert_eq!(two.samples.len(), 5);
        assert_eq!(two.linear_spans, 0);
    }
}
