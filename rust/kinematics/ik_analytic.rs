//! Closed-form inverse kinematics for UR-type arms (UR3/5/10/e, AUBO-i, ...).
//!
//! The family: standard DH `T_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)` with
//! α = [π/2, 0, 0, π/2, −π/2, 0] and a1 = a4 = a5 = d2 = d3 = 0, i.e. J1 ⟂ J2 intersecting,
//! J2 ∥ J3 ∥ J4, J4 ⟂ J5 intersecting, J5 ⟂ J6 intersecting. [`UrFamily::detect`] recovers
//! the parameters, the `q → θ` map `θ_i = s_i·q_i + o_i` and the fixed base and flange
//! corrections from the chain's own geometry (no robot names), and then checks the fit by FK.
//!
//! Solution (Hawkins 2013; Andersen 2018): θ1 from the wrist centre (2), θ5 from the flange
//! height over the J1-J2 plane (2), θ6 from the orientation, θ3 from the planar 3R sub-chain
//! (2), then θ2 and θ4: at most 8 branches.
//!
//! Singular poses, documented behaviour (never NaN):
//! - wrist (sin θ5 ≈ 0): only θ4 ± θ6 is fixed; θ6 is taken from `q_near` (q6 = 0 without
//!   it) when the elbow can then reach, else the nearest θ6 for which it can; the two θ5
//!   branches merge and are deduplicated;
//! - shoulder (wrist centre on the J1 axis, possible only when d4 = 0): θ1 from `q_near`;
//!   with d4 ≠ 0, a wrist centre inside the cylinder of radius |d4| has no solution;
//! - elbow (arm stretched or folded, cos θ3 = ±1): the two θ3 branches merge and are
//!   deduplicated; |cos θ3| − 1 ≤ 1e-9 is clamped as rounding noise; up to 1e-6 it is
//!   clamped and the branch kept only if it still reproduces the pose to 1e-8 (needed when
//!   the wrist is also within ~1e-8 rad of singular: there the J4 origin is only known to
//!   ~1e-8 m); beyond, the branch is out of reach. Near a stretched elbow the joints are
//!   only known to ~sqrt(noise), ~1e-5 rad in that double corner.

use nalgebra::{Matrix3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use super::serial_chain::{JointVector, SerialChain, DOF};
use crate::math::{Isometry3, Point3, Rotation3, Vector3};

/// Geometric tolerance of the family test (m and rad).
const GEOM_TOL: f64 = 1e-9;
/// Largest FK mismatch accepted between the fitted DH model and the chain (m and rad).
const FIT_TOL: f64 = 1e-9;
/// Below this |sin θ5| the wrist is treated as singular.
const WRIST_SINGULAR: f64 = 1e-10;
/// Acos arguments this far beyond ±1 are clamped (numerical noise); further is out of reach.
const CLAMP_SLACK: f64 = 1e-9;
/// The same for the elbow, wider: near the wrist singularity the direction of J5 (and so the
/// J4 origin) is ill-conditioned, and an arm that is also stretched would lose its real
/// branch to noise of ~1e-8 in cos θ3. A pose at most ~0.3 µm beyond reach is clamped.
const ELBOW_CLAMP_SLACK: f64 = 1e-6;
/// A branch clamped by more than [`CLAMP_SLACK`] is kept when it reproduces the pose to this
/// (m + rad); otherwise the pose is really out of reach for it.
const VERIFY_TOL: f64 = 1e-8;

/// UR-style standard DH lengths (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DhParams {
    pub d1: f64,
    pub a2: f64,
    pub a3: f64,
    pub d4: f64,
    pub d5: f64,
    pub d6: f64,
}

/// A chain recognised as a UR-type arm: its DH table and how it maps onto the URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UrFamily {
    /// DH lengths.
    pub dh: DhParams,
    /// `s_i` in `θ_i = s_i·q_i + o_i` (±1: the URDF axis is z_{i−1} or its opposite).
    pub sign: [f64; DOF],
    /// `o_i` in `θ_i = s_i·q_i + o_i` (rad).
    pub offset: [f64; DOF],
    /// The DH base frame in the chain's base-link frame.
    pub base_from_dh0: Isometry3,
    /// The flange in the DH frame 6.
    pub dh6_from_flange: Isometry3,
    /// Inverse of `base_from_dh0`, kept for the solver.
    dh0_from_base: Isometry3,
    /// Inverse of `dh6_from_flange`, kept for the solver.
    flange_from_dh6: Isometry3,
}

#[inline]
pub(crate) fn wrap(x: f64) -> f64 {
    // to [−π, π); floor instead of rem_euclid (fmod) keeps this a few cycles.
    if (-PI..PI).contains(&x) {
        return x;
    }
    let y = x - TAU * ((x + PI) / TAU).floor();
    if y >= PI {
        y - TAU
    } else {
        y
    }
}

/// Angle from `a` to `b` about `axis` (all unit, `a`, `b` ⟂ `axis`).
fn angle_about(a: &Vector3, b: &Vector3, axis: &Vector3) -> f64 {
    a.cross(b).dot(axis).atan2(a.dot(b))
}

/// Parameters `(t, s)` of the closest points `p1 + t·u1`, `p2 + s·u2` of two non-parallel
/// lines (unit directions), and their distance.
fn closest_points(p1: &Point3, u1: &Vector3, p2: &Point3, u2: &Vector3) -> Option<(Point3, f64)> {
    let w = p1 - p2;
    let b = u1.dot(u2);
    let denom = 1.0 - b * b;
    if denom < 1e-12 {
        return None;
    }
    let d = u1.dot(&w);
    let e = u2.dot(&w);
    let t = (b * e - d) / denom;
    let s = (e - b * d) / denom;
    let c1 = p1 + u1 * t;
    let c2 = p2 + u2 * s;
    Some((c1, (c1 - c2).norm()))
}

/// Intersection of two perpendicular axes, or `None` when they are not perpendicular or miss.
fn perpendicular_intersection(
    p1: &Point3,
    u1: &Vector3,
    p2: &Point3,
    u2: &Vector3,
) -> Option<Point3> {
    if u1.dot(u2).abs() > GEOM_TOL {
        return None;
    }
    let (c, dist) = closest_points(p1, u1, p2, u2)?;
    (dist <= GEOM_TOL).then_some(c)
}

fn foot_on_line(p: &Point3, line_p: &Point3, u: &Vector3) -> Point3 {
    line_p + u * (p - line_p).dot(u)
}

fn frame(origin: &Point3, x: &Vector3, z: &Vector3) -> Isometry3 {
    let y = z.cross(x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[*x, y, *z]));
    Isometry3::from_parts(
        origin.coords.into(),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

fn dh_link(theta: f64, d: f64, a: f64, alpha: f64) -> Isometry3 {
    let (s, c) = theta.sin_cos();
    Isometry3::from_parts(
        Vector3::new(a * c, a * s, d).into(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
    )
}

/// Pose distance: translation norm plus rotation angle.
fn pose_error(a: &Isometry3, b: &Isometry3) -> f64 {
    (a.translation.vector - b.translation.vector).norm() + a.rotation.angle_to(&b.rotation)
}

impl UrFamily {
    /// Recognises a UR-type chain and fits its DH model; `None` when the geometry is not of
    /// that family (the chain then uses numeric IK).
    #[must_use]
    pub fn detect(chain: &SerialChain) -> Option<Self> {
        let joints = chain.joints();
        // Joint axis lines at q = 0 in the base frame.
        let mut f = Isometry3::identity();
        let mut p = [Point3::origin(); DOF];
        let mut u = [Vector3::zeros(); DOF];
        for i in 0..DOF {
            f *= joints[i].origin;
            p[i] = Point3::from(f.translation.vector);
            u[i] = f.rotation * joints[i].axis.into_inner();
        }
        let flange0 = f * chain.joint6_from_flange();

        // z0 on J1; DH base origin = foot of the base origin on J1.
        let o0 = foot_on_line(&Point3::origin(), &p[0], &u[0]);
        let o1 = perpendicular_intersection(&p[0], &u[0], &p[1], &u[1])?;
        let mut z0 = u[0];
        let mut d1 = (o1 - o0).dot(&z0);
        if d1 < -GEOM_TOL || (d1.abs() <= GEOM_TOL && z0.z < 0.0) {
            z0 = -z0;
            d1 = -d1;
        }
        // J2 ∥ J3 ∥ J4.
        if u[1].cross(&u[2]).norm() > GEOM_TOL || u[1].cross(&u[3]).norm() > GEOM_TOL {
            return None;
        }
        let o2 = foot_on_line(&o1, &p[2], &u[2]);
        let o3 = foot_on_line(&o2, &p[3], &u[3]);
        let a2 = -(o2 - o1).norm();
        let a3 = -(o3 - o2).norm();
        if a2.abs() < 1e-6 || a3.abs() < 1e-6 {
            return None;
        }
        let x2 = (o2 - o1) / a2;
        let x3 = (o3 - o2) / a3;
        let o4 = perpendicular_intersection(&p[3], &u[3], &p[4], &u[4])?;
        let mut z1 = u[1];
        let mut d4 = (o4 - o3).dot(&z1);
        if d4 < 0.0 {
            z1 = -z1;
            d4 = -d4;
        }
        let o5 = perpendicular_intersection(&p[4], &u[4], &p[5], &u[5])?;
        let mut z4 = u[4];
        let mut d5 = (o5 - o4).dot(&z4);
        if d5 < 0.0 {
            z4 = -z4;
            d5 = -d5;
        }
        let pf = Point3::from(flange0.translation.vector);
        let mut z5 = u[5];
        let mut d6 = (pf - o5).dot(&z5);
        if d6 < 0.0 {
            z5 = -z5;
            d6 = -d6;
        }
        if d6 < 1e-6 {
            return None; // θ5 comes from d6: a zero d6 is another family
        }
        let z = [z0, z1, z1, z1, z4, z5];
        let x1 = z0.cross(&z1);
        let x4 = z1.cross(&z4);
        let x5 = z5.cross(&z4);
        // x6: the flange x axis projected onto the plane ⟂ z5 (its y axis if x is along z5).
        let fx = flange0.rotation * Vector3::x();
        let fy = flange0.rotation * Vector3::y();
        let mut x6 = fx - z5 * fx.dot(&z5);
        if x6.norm() < 1e-6 {
            x6 = fy - z5 * fy.dot(&z5);
        }
        let x6 = x6.normalize();
        // x0 = x1 at q = 0, so that o1 = 0 and the base correction carries the rest.
        let x0 = x1;
        let x = [x0, x1, x2, x3, x4, x5, x6];
        let mut sign = [1.0; DOF];
        let mut offset = [0.0; DOF];
        for i in 0..DOF {
            sign[i] = if u[i].dot(&z[i]) > 0.0 { 1.0 } else { -1.0 };
            offset[i] = angle_about(&x[i], &x[i + 1], &z[i]);
        }
        let base_from_dh0 = frame(&o0, &x0, &z0);
        let o6 = o5 + z5 * d6;
        let dh6_at_zero = frame(&o6, &x6, &z5);
        let dh6_from_flange = dh6_at_zero.inverse() * flange0;
        let fam = UrFamily {
            dh: DhParams {
                d1,
                a2,
                a3,
                d4,
                d5,
                d6,
            },
            sign,
            offset,
            base_from_dh0,
            dh6_from_flange,
            dh0_from_base: base_from_dh0.inverse(),
            flange_from_dh6: dh6_from_flange.inverse(),
        };
        // Check the fit on a few fixed configurations.
        let probes: [JointVector; 5] = [
            [0.0; DOF],
            [0.3, -0.7, 1.1, -0.4, 0.9, -1.3],
            [-2.1, 1.4, -0.6, 2.5, -1.7, 0.2],
            [1.0, 2.0, 3.0, -1.0, -2.0, -3.0],
            [-0.5, 0.25, -2.75, 1.5, 0.05, 2.9],
        ];
        for q in &probes {
            if pose_error(&fam.fk_base(q), &chain.fk_base(q)) > FIT_TOL {
                return None;
            }
        }
        Some(fam)
    }

    /// θ6 at a wrist singularity. Only θ4 + θ6 is fixed by the orientation, but θ6 still
    /// moves the J4 origin on a circle of radius d5, so the planar 3R sub-chain may reach it
    /// for some θ6 and not others (at AUBO's home, straight up, for exactly one). Keeps
    /// `th6_pref` when the elbow can reach, else the θ6 nearest it that brings the squared
    /// reach `f(θ6) = |p14|²` (a sinusoid in θ6) onto the reachable band.
    fn singular_theta6(&self, th6_pref: f64, f: impl Fn(f64) -> f64) -> f64 {
        let (a2, a3) = (self.dh.a2.abs(), self.dh.a3.abs());
        let (lo, hi) = ((a2 - a3) * (a2 - a3), (a2 + a3) * (a2 + a3));
        let f_pref = f(th6_pref);
        if f_pref >= lo && f_pref <= hi {
            return th6_pref;
        }
        let (f0, f90, f180) = (f(0.0), f(FRAC_PI_2), f(PI));
        let mean = 0.5 * (f0 + f180);
        let (b, d) = (0.5 * (f0 - f180), f90 - mean);
        let amp = b.hypot(d);
        if amp < 1e-15 {
            return th6_pref;
        }
        let phase = d.atan2(b);
        let target = if f_pref > hi { hi } else { lo };
        let delta = ((target - mean) / amp).clamp(-1.0, 1.0).acos();
        let (c1, c2) = (phase + delta, phase - delta);
        if wrap(c1 - th6_pref).abs() <= wrap(c2 - th6_pref).abs() {
            th6_pref + wrap(c1 - th6_pref)
        } else {
            th6_pref + wrap(c2 - th6_pref)
        }
    }

    /// DH angles of a joint vector.
    #[must_use]
    #[inline]
    pub fn theta_from_q(&self, q: &JointVector) -> [f64; DOF] {
        std::array::from_fn(|i| self.sign[i] * q[i] + self.offset[i])
    }

    /// Joint vector of DH angles, each wrapped to [−π, π).
    #[must_use]
    #[inline]
    pub fn q_from_theta(&self, theta: &[f64; DOF]) -> JointVector {
        std::array::from_fn(|i| self.joint_from_theta(i, theta[i]))
    }

    /// Joint `i` of DH angle `theta`, wrapped to [−π, π).
    #[must_use]
    #[inline]
    fn joint_from_theta(&self, i: usize, theta: f64) -> f64 {
        wrap(self.sign[i] * (theta - self.offset[i]))
    }

    /// `dh0_from_dh6` for DH angles `theta`.
    #[must_use]
    pub fn dh_fk(&self, theta: &[f64; DOF]) -> Isometry3 {
        let DhParams {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
        } = self.dh;
        dh_link(theta[0], d1, 0.0, FRAC_PI_2)
            * dh_link(theta[1], 0.0, a2, 0.0)
            * dh_link(theta[2], 0.0, a3, 0.0)
            * dh_link(theta[3], d4, 0.0, FRAC_PI_2)
            * dh_link(theta[4], d5, 0.0, -FRAC_PI_2)
            * dh_link(theta[5], d6, 0.0, 0.0)
    }

    /// `base_from_flange` through the DH model (equals the chain's FK for a detected family).
    #[must_use]
    pub fn fk_base(&self, q: &JointVector) -> Isometry3 {
        self.base_from_dh0 * self.dh_fk(&self.theta_from_q(q)) * self.dh6_from_flange
    }

    /// The principal solutions (each joint wrapped to [−π, π), no limit filtering, at most 8,
    /// deduplicated) for `base_from_flange`. See the module doc for singular poses.
    #[must_use]
    pub fn solve(
        &self,
        base_from_flange: &Isometry3,
        q_near: Option<&JointVector>,
    ) -> Vec<JointVector> {
        let (sols, n) = self.solve_fixed(base_from_flange, q_near);
        sols[..n].to_vec()
    }

    /// Allocation-free [`UrFamily::solve`]: the first `n` entries of the array are the
    /// solutions.
    #[must_use]
    pub fn solve_fixed(
        &self,
        base_from_flange: &Isometry3,
        q_near: Option<&JointVector>,
    ) -> ([JointVector; 8], usize) {
        let mut all = AllBranches {
            out: [[0.0; DOF]; 8],
            n: 0,
        };
        self.solve_visit(base_from_flange, q_near, &mut all);
        (all.out, all.n)
    }

    /// The solver proper: hands `visit` each joint of a branch as soon as the branch fixes it
    /// (θ1, then θ5 and θ6, then θ3), so a visitor that only wants the branch nearest some
    /// configuration prunes the others before their dearer joints are solved.
    pub(crate) fn solve_visit(
        &self,
        base_from_flange: &Isometry3,
        q_near: Option<&JointVector>,
        visit: &mut impl BranchVisitor,
    ) {
        let t = self.dh0_from_base * base_from_flange * self.flange_from_dh6;
        let r = t.rotation.to_rotation_matrix().into_inner();
        let p = t.translation.vector;
        let DhParams {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
        } = self.dh;
        let theta_near = q_near.map(|qn| self.theta_from_q(qn));

        // θ1: wrist centre p5 = p − d6·z6 lies on the plane at distance d4 from J1.
        // Each candidate is (θ1, sin θ1, cos θ1), the sine and cosine found algebraically.
        let p5 = p - r.column(2) * d6;
        let rho = p5.x.hypot(p5.y);
        let mut theta1s = [(0.0, 0.0, 1.0); 2];
        let n1;
        if rho < 1e-12 {
            if d4.abs() > 1e-12 {
                return; // inside the |d4| cylinder
            }
            let th1 = theta_near.map_or(0.0, |t| t[0]);
            let (s1, c1) = th1.sin_cos();
            theta1s[0] = (th1, s1, c1);
            n1 = 1;
        } else {
            let ratio = d4 / rho;
            if ratio.abs() > 1.0 + CLAMP_SLACK {
                return;
            }
            let psi = p5.y.atan2(p5.x);
            let (c_psi, s_psi) = (p5.x / rho, p5.y / rho);
            let mut c_phi = ratio.clamp(-1.0, 1.0);
            let mut s_phi = (1.0 - c_phi * c_phi).max(0.0).sqrt();
            // On the |d4| cylinder (e.g. AUBO's home, arm straight up) the two θ1 merge, and
            // rounding noise of 1e-16 in ρ becomes ~1e-8 in φ (square root); it would also tip
            // the wrist off its singularity and scatter θ4/θ6. Below 1e-7 (ρ − |d4| ≲ 5e-15·ρ)
            // snap to the merged branch.
            if s_phi < 1e-7 {
                s_phi = 0.0;
                c_phi = c_phi.signum();
            }
            let phi = s_phi.atan2(c_phi);
            // θ1 = ψ ± φ + π/2: sin θ1 = cos(ψ ± φ), cos θ1 = −sin(ψ ± φ).
            theta1s = [
                (
                    psi + phi + FRAC_PI_2,
                    c_psi * c_phi - s_psi * s_phi,
                    -(s_psi * c_phi + c_psi * s_phi),
                ),
                (
                    psi - phi + FRAC_PI_2,
                    c_psi * c_phi + s_psi * s_phi,
                    -(s_psi * c_phi - c_psi * s_phi),
                ),
            ];
            n1 = if s_phi == 0.0 { 1 } else { 2 };
        }

        for &(th1, s1, c1) in &theta1s[..n1] {
            if !visit.joint(0, self.joint_from_theta(0, th1)) {
                continue;
            }
            // θ5 from w = R06ᵀ·z1 = (s5·c6, −s5·s6, c5); w_z equals the position form
            // (p·z1 − d4)/d6 once θ1 holds, but |s5| = |(w_x, w_y)| has no cancellation near
            // the wrist singularity, unlike sqrt(1 − c5²).
            let wx = r[(0, 0)] * s1 - r[(1, 0)] * c1;
            let wy = r[(0, 1)] * s1 - r[(1, 1)] * c1;
            let c5 = r[(0, 2)] * s1 - r[(1, 2)] * c1;
            let s5_abs = wx.hypot(wy);
            let wrist_singular = s5_abs < WRIST_SINGULAR;
            let n5 = if wrist_singular { 1 } else { 2 };
            let th5_abs = s5_abs.atan2(c5);
            // θ6 for s5 > 0; the s5 < 0 branch is θ6 + π ((wx, wy) = s5·(c6, −s6)).
            // (c5, s5) normalised without a sin/cos round trip.
            let n5_norm = s5_abs.hypot(c5);
            let r01t = Matrix3::new(c1, s1, 0.0, 0.0, 0.0, 1.0, s1, -c1, 0.0);
            // T14 = T01⁻¹ · T06 · (T45·T56)⁻¹ for unit (s5, c5), (s6, c6).
            let t14 = |s5: f64, c5: f64, s6: f64, c6: f64| -> (Matrix3<f64>, Vector3) {
                let r45 = Matrix3::new(c5, 0.0, -s5, s5, 0.0, c5, 0.0, -1.0, 0.0);
                let r56 = Matrix3::new(c6, -s6, 0.0, s6, c6, 0.0, 0.0, 0.0, 1.0);
                let r46 = r45 * r56;
                let p46 = Vector3::new(-s5 * d6, c5 * d6, d5);
                let r06_46t = r * r46.transpose();
                let p04 = p - r06_46t * p46;
                (r01t * r06_46t, r01t * (p04 - Vector3::new(0.0, 0.0, d1)))
            };
            let (th6_pos, s6_pos, c6_pos) = if wrist_singular {
                let th6 = self.singular_theta6(
                    theta_near.map_or(self.offset[5], |t| t[5]),
                    |th6: f64| {
                        let (s6, c6) = th6.sin_cos();
                        let (_, p14) = t14(0.0, c5 / n5_norm, s6, c6);
                        p14.x * p14.x + p14.y * p14.y
                    },
                );
                let (s6, c6) = th6.sin_cos();
                (th6, s6, c6)
            } else {
                ((-wy).atan2(wx), -wy / s5_abs, wx / s5_abs)
            };
            for k5 in 0..n5 {
                let (th5, s5, th6, s6, c6) = if k5 == 0 {
                    (th5_abs, s5_abs, th6_pos, s6_pos, c6_pos)
                } else {
                    (-th5_abs, -s5_abs, th6_pos + PI, -s6_pos, -c6_pos)
                };
                if !(visit.joint(4, self.joint_from_theta(4, th5))
                    && visit.joint(5, self.joint_from_theta(5, th6)))
                {
                    continue;
                }
                let (r14, p14) = t14(s5 / n5_norm, c5 / n5_norm, s6, c6);
                let (x, y) = (p14.x, p14.y);
                let c3 = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                if c3.abs() > 1.0 + ELBOW_CLAMP_SLACK {
                    continue;
                }
                // Clamped beyond plain rounding noise: keep the branch only if it still
                // reproduces the pose (checked below, rare so the FK costs nothing on average).
                let verify = c3.abs() > 1.0 + CLAMP_SLACK;
                let c3 = c3.clamp(-1.0, 1.0);
                let s3_abs = (1.0 - c3 * c3).max(0.0).sqrt();
                let n3 = if s3_abs < 1e-12 { 1 } else { 2 };
                let th234 = r14[(1, 0)].atan2(r14[(0, 0)]);
                let psi14 = y.atan2(x);
                let th3_abs = s3_abs.atan2(c3);
                let beta = (a3 * s3_abs).atan2(a2 + a3 * c3);
                for k3 in 0..n3 {
                    // θ3 → −θ3 flips the sign of β = atan2(a3·s3, a2 + a3·c3).
                    let (th3, th2) = if k3 == 0 {
                        (th3_abs, psi14 - beta)
                    } else {
                        (-th3_abs, psi14 + beta)
                    };
                    if !visit.joint(2, self.joint_from_theta(2, th3)) {
                        continue;
                    }
                    let th4 = th234 - th2 - th3;
                    let theta = [th1, th2, th3, th4, th5, th6];
                    if verify && pose_error(&self.dh_fk(&theta), &t) > VERIFY_TOL {
                        continue;
                    }
                    let q = self.q_from_theta(&theta);
                    if q.iter().all(|v| v.is_finite()) {
                        visit.solution(q);
                    }
                }
            }
        }
    }
}

/// What [`UrFamily::solve_visit`] hands each branch to.
pub(crate) trait BranchVisitor {
    /// Joint `i` of the branch being solved is `q_i` (wrapped to [−π, π)); false drops the
    /// branch (and the branches below it) unsolved.
    fn joint(&mut self, i: usize, q_i: f64) -> bool;
    /// A complete solution (joints wrapped to [−π, π), finite), in the solver's order.
    fn solution(&mut self, q: JointVector);
}

/// Every branch, deduplicated modulo 2π: [`UrFamily::solve_fixed`].
struct AllBranches {
    out: [JointVector; 8],
    n: usize,
}

impl BranchVisitor for AllBranches {
    fn joint(&mut self, _i: usize, _q_i: f64) -> bool {
        true
    }

    fn solution(&mut self, q: JointVector) {
        if self.n < 8 && !self.out[..self.n].iter().any(|o| same_wrapped(o, &q)) {
            self.out[self.n] = q;
            self.n += 1;
        }
    }
}

/// Equal modulo 2π (both wrapped to [−π, π), so the difference is near 0 or near ±2π).
pub(crate) fn same_wrapped(a: &JointVector, b: &JointVector) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).abs();
        d < 1e-9 || (d - TAU).abs() < 1e-9
    })
}
