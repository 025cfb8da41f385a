//! A parabolic blend that rounds a velocity corner of a joint polyline: where two straight
//! spans meet at an angle, the robot would have to stop; the blend replaces the stretch from
//! `a` (distance `s` before the corner on the incoming span) to `b` (distance `s` after it on
//! the outgoing one) by the quadratic Bézier `a, corner, b`, tangent to both spans (G¹, no
//! velocity corner). It leaves the corner by at most `s·|u_out − u_in|/4` per joint (`u` the
//! spans' unit directions), so shrinking `s` brings it as close to the polyline as needed.
//!
//! What certifies it is the same as for the spline (see [`super::spline_smoothing`]): `q''` is
//! constant, so on a sub-interval of parameter length `δ` the blend leaves the chord between
//! its samples by exactly `|q''_j|·δ²/8` ([`ParabolicBlend::subdivision`]).

// Joint-indexed arrays read more plainly with an index `j` than with zipped iterators.
#![allow(clippy::needless_range_loop)]

use crate::kinematics::{JointVector, DOF};

/// The quadratic Bézier `q(t) = (1−t)²a + 2t(1−t)c + t²b`, `t ∈ [0, 1]`, `c` the corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ParabolicBlend {
    pub(crate) a: JointVector,
    pub(crate) corner: JointVector,
    pub(crate) b: JointVector,
}

/// Largest change of direction (rad, joint space) between consecutive sample chords of a
/// blend, and between a span and the blend's first or last chord: the samples themselves show
/// no corner where the blend has none.
pub(crate) const MAX_TURN_RAD: f64 = 0.1;

/// Directions closer than this (max-norm of the difference of unit vectors) make no corner:
/// a span split at its chord midpoint meets its other half in a straight line.
const STRAIGHT: f64 = 1e-9;

impl ParabolicBlend {
    /// The blend at `corner` between the spans from `prev` and to `next`, cutting a fraction
    /// `f ∈ (0, 1/2]` of the shorter span from each side. `None` where there is no corner (the
    /// spans are collinear, or one has no length) or the path nearly reverses (turns by more
    /// than about 174°: a blend there is all but a stop, and needs very many samples).
    pub(crate) fn at_corner(
        prev: &JointVector,
        corner: &JointVector,
        next: &JointVector,
        f: f64,
    ) -> Option<Self> {
        let (u_in, l_in, u_out, l_out) = directions(prev, corner, next)?;
        let reverse = (0..DOF).map(|j| (u_out[j] + u_in[j]).powi(2)).sum::<f64>();
        if !is_corner(prev, corner, next) || reverse < 0.1 * 0.1 {
            return None;
        }
        let s = f.clamp(0.0, 0.5) * l_in.min(l_out);
        Some(Self {
            a: std::array::from_fn(|j| corner[j] - s * u_in[j]),
            corner: *corner,
            b: std::array::from_fn(|j| corner[j] + s * u_out[j]),
        })
    }

    pub(crate) fn eval(&self, t: f64) -> JointVector {
        let (w0, w1, w2) = ((1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t);
        std::array::from_fn(|j| w0 * self.a[j] + w1 * self.corner[j] + w2 * self.b[j])
    }

    /// `|q''_j|`, the same everywhere on the blend.
    fn accel(&self, j: usize) -> f64 {
        2.0 * (self.a[j] - 2.0 * self.corner[j] + self.b[j]).abs()
    }

    /// `max |q'_j|` over the blend (`q'` is linear in `t`: its ends).
    fn max_speed(&self, j: usize) -> f64 {
        2.0 * (self.corner[j] - self.a[j])
            .abs()
            .max((self.b[j] - self.corner[j]).abs())
    }

    /// Sub-intervals `n` so consecutive samples differ by ≤ `step` per joint, the blend
    /// leaves each chord by ≤ `tol`, and the chords turn by ≤ [`MAX_TURN_RAD`]; with the
    /// per-joint deviation bound `|q''_j|/(8n²)`.
    ///
    /// The turn: a chord of a parabola is parallel to its tangent `q' ∝ (1−t)u_in + t·u_out` at
    /// the chord's middle, whose direction turns at a rate ≤ `|u_out − u_in| / min|q'/2s|` =
    /// `2|a − 2c + b| / |b − a|` per unit `t`; consecutive chords are `1/n` apart in `t` (the
    /// spans and the end chords `1/2n`).
    pub(crate) fn subdivision(&self, step: f64, tol: f64) -> (usize, JointVector) {
        let span = dist(&self.a, &self.b);
        let bend = (0..DOF)
            .map(|j| (self.a[j] - 2.0 * self.corner[j] + self.b[j]).powi(2))
            .sum::<f64>()
            .sqrt();
        let mut n = if span > 0.0 {
            ceil_count(2.0 * bend / (span * MAX_TURN_RAD))
        } else {
            1
        };
        for j in 0..DOF {
            n = n.max(ceil_count(self.max_speed(j) / step));
            n = n.max(ceil_count((self.accel(j) / (8.0 * tol)).sqrt()));
        }
        #[allow(clippy::cast_precision_loss)]
        let nf = n as f64;
        (n, std::array::from_fn(|j| self.accel(j) / (8.0 * nf * nf)))
    }

    /// The `n + 1` samples at `t = m/n`, the ends exactly `a` and `b`.
    pub(crate) fn samples(&self, n: usize) -> Vec<JointVector> {
        (0..=n)
            .map(|m| match m {
                0 => self.a,
                _ if m == n => self.b,
                #[allow(clippy::cast_precision_loss)]
                _ => self.eval(m as f64 / n as f64),
            })
            .collect()
    }
}

/// True when the straight spans `prev → corner → next` change direction at `corner` (a
/// velocity corner: the robot must stop there unless it is blended).
pub(crate) fn is_corner(prev: &JointVector, corner: &JointVector, next: &JointVector) -> bool {
    directions(prev, corner, next).is_some_and(|(u_in, _, u_out, _)| {
        (0..DOF).fold(0.0f64, |m, j| m.max((u_out[j] - u_in[j]).abs())) > STRAIGHT
    })
}

/// Unit directions and lengths of the two spans; `None` when one has no length.
fn directions(
    prev: &JointVector,
    corner: &JointVector,
    next: &JointVector,
) -> Option<(JointVector, f64, JointVector, f64)> {
    let (l_in, l_out) = (dist(prev, corner), dist(corner, next));
    if !(l_in > 0.0 && l_out > 0.0) {
        return None;
    }
    Some((
        std::array::from_fn(|j| (corner[j] - prev[j]) / l_in),
        l_in,
        std::array::from_fn(|j| (next[j] - corner[j]) / l_out),
        l_out,
    ))
}

fn dist(a: &JointVector, b: &JointVector) -> f64 {
    (0..DOF).map(|j| (b[j] - a[j]).powi(2)).sum::<f64>().sqrt()
}

/// `ceil(x)` as a count, at least 1 (a non-finite or huge `x` is capped: the blend's inputs
/// are a validated polyline's, so this only guards against degenerate arithmetic).
fn ceil_count(x: f64) -> usize {
    let c = x.ceil();
    if c.is_finite() && c >= 1.0 {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = c.min(1e6) as usize;
        n
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn joint_vector() -> impl Strategy<Value = JointVector> {
        proptest::array::uniform6(-1.5f64..1.5)
    }

    proptest! {
        /// The deviation bound against dense evaluation between samples, the sample step, the
        /// tangents along the two spans, and the distance from the corner shrinking with `f`.
        #[test]
        fn deviation_bound_holds_between_samples(
            p in joint_vector(),
            c in joint_vector(),
            n in joint_vector(),
            f in 0.001f64..0.5,
            step in 0.005f64..0.1,
            tol in 1e-4f64..1e-2,
        ) {
            let Some(bl) = ParabolicBlend::at_corner(&p, &c, &n, f) else {
                return Ok(());
            };
            let (k, dev) = bl.subdivision(step, tol);
            let samples = bl.samples(k);
            prop_assert_eq!(samples.len(), k + 1);
            prop_assert!(dev.iter().all(|&d| d <= tol * (1.0 + 1e-12)));
            // Turns between the spans and the sample chords, in order.
            let mut dirs = vec![std::array::from_fn::<f64, DOF, _>(|j| c[j] - p[j])];
            dirs.extend(samples.windows(2).map(|w| std::array::from_fn(|j| w[1][j] - w[0][j])));
            dirs.push(std::array::from_fn(|j| n[j] - c[j]));
            for d in dirs.windows(2) {
                let dot: f64 = (0..DOF).map(|j| d[0][j] * d[1][j]).sum();
                let (n0, n1) = (dist(&[0.0; DOF], &d[0]), dist(&[0.0; DOF], &d[1]));
                let angle = (dot / (n0 * n1)).clamp(-1.0, 1.0).acos();
                prop_assert!(angle <= MAX_TURN_RAD * (1.0 + 1e-6) + 1e-9, "turn {}", angle);
            }
            let mut worst = [0.0f64; DOF];
            for (m, w) in samples.windows(2).enumerate() {
                for j in 0..DOF {
                    prop_assert!((w[1][j] - w[0][j]).abs() <= step * (1.0 + 1e-9));
                }
                for e in 1..32 {
                    let frac = f64::from(e) / 32.0;
                    #[allow(clippy::cast_precision_loss)]
                    let q = bl.eval((m as f64 + frac) / k as f64);
                    for j in 0..DOF {
                        let chord = w[0][j] + frac * (w[1][j] - w[0][j]);
                        worst[j] = worst[j].max((q[j] - chord).abs());
                    }
                }
            }
            for j in 0..DOF {
                prop_assert!(worst[j] <= dev[j] * (1.0 + 1e-9) + 1e-15,
                    "joint {}: {} > {}", j, worst[j], dev[j]);
            }
            // Ends on the spans, tangent to them.
            let (l_in, l_out) = (dist(&p, &c), dist(&c, &n));
            let s = f * l_in.min(l_out);
            let e = 1e-6;
            let (t0, t1) = (bl.eval(e), bl.eval(1.0 - e));
            for j in 0..DOF {
                let u_in = (c[j] - p[j]) / l_in;
                let u_out = (n[j] - c[j]) / l_out;
                prop_assert!((bl.a[j] - (c[j] - s * u_in)).abs() < 1e-12);
                prop_assert!((bl.b[j] - (c[j] + s * u_out)).abs() < 1e-12);
                prop_assert!(((t0[j] - bl.a[j]) / e - 2.0 * s * u_in).abs() < 1e-5);
                prop_assert!(((bl.b[j] - t1[j]) / e - 2.0 * s * u_out).abs() < 1e-5);
                // Distance from the corner: at most s·|u_out − u_in|/4 at the middle.
                let mid = bl.eval(0.5);
                prop_assert!(((mid[j] - c[j]) - s * (u_out - u_in) / 4.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn no_blend_where_there_is_no_corner() {
        let p = [0.0; DOF];
        let c = [0.1, 0.2, 0.0, 0.0, 0.0, 0.3];
        let n: JointVector = std::array::from_fn(|j| 2.0 * c[j]);
        assert!(
            ParabolicBlend::at_corner(&p, &c, &n, 0.5).is_none(),
            "straight"
        );
        assert!(
            ParabolicBlend::at_corner(&p, &c, &p, 0.5).is_none(),
            "reversal"
        );
        assert!(is_corner(&p, &c, &p) && !is_corner(&p, &c, &n));
        assert!(
            ParabolicBlend::at_corner(&c, &c, &n, 0.5).is_none(),
            "no length"
        );
        let mut bent = n;
        bent[1] += 0.05;
        assert!(ParabolicBlend::at_corner(&p, &c, &bent, 0.5).is_some());
    }
}
