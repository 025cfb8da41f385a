//! The allowed-collision matrix: link pairs never checked for self-collision.
//!
//! From an SRDF (`<disable_collisions link1= link2= reason=/>`), or computed as MoveIt's
//! setup assistant does: adjacent links (joined by a joint, looking through links without
//! geometry), rigidly joined links (same joint frame: they never move relative to each
//! other), and pairs in collision in every one, or in none, of [`DEFAULT_ACM_SAMPLES`]
//! seeded random states within the joint limits.

use std::collections::HashSet;
use std::path::Path;

use quick_xml::events::Event;

use super::collision_model::{AllowedPair, CollisionLink};
use super::mesh_file::file_err;
use super::signed_distance_convex_convex::{signed_distance, Posed};
use crate::error::CoreResult;
use crate::kinematics::{JointVector, SerialChain, DOF};
use crate::math::Isometry3;

/// Random states the computed matrix samples (MoveIt's setup assistant offers 10 000 by
/// default; pairs never in contact in all of them are disabled).
pub const DEFAULT_ACM_SAMPLES: usize = 10_000;

/// Seed of the computed matrix's samples: the matrix is the same on every run.
pub const ACM_SEED: u64 = 0x5eed_acc0;

/// The `disable_collisions` pairs of an SRDF, checked against `known_links` (every link of
/// the URDF). An unknown link, a malformed file or a missing attribute is a
/// [`crate::CoreError::RobotFile`] naming the file and element.
pub fn srdf_disabled_pairs(
    srdf_xml: &str,
    srdf_path: &Path,
    known_links: &HashSet<String>,
) -> CoreResult<Vec<AllowedPair>> {
    let mut reader = quick_xml::Reader::from_str(srdf_xml);
    let mut out = Vec::new();
    let mut index = 0usize;
    loop {
        let ev = reader.read_event().map_err(|e| {
            file_err(
                srdf_path,
                format!("byte {}", reader.buffer_position()),
                format!("malformed SRDF: {e}"),
            )
        })?;
        match ev {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"disable_collisions" => {
                let element = format!("disable_collisions[{index}]");
                index += 1;
                let mut link1 = None;
                let mut link2 = None;
                let mut reason = String::from("SRDF");
                for attr in e.attributes() {
                    let attr = attr.map_err(|err| {
                        file_err(srdf_path, &element, format!("malformed attribute: {err}"))
                    })?;
                    let value = attr
                        .unescape_value()
                        .map_err(|err| {
                            file_err(srdf_path, &element, format!("malformed attribute: {err}"))
                        })?
                        .into_owned();
                    match attr.key.as_ref() {
                        b"link1" => link1 = Some(value),
                        b"link2" => link2 = Some(value),
                        b"reason" => reason = format!("SRDF: {value}"),
                        _ => {}
                    }
                }
                let (Some(a), Some(b)) = (link1, link2) else {
                    return Err(file_err(
                        srdf_path,
                        element,
                        "needs both link1 and link2 attributes",
                    ));
                };
                for name in [&a, &b] {
                    if !known_links.contains(name) {
                        return Err(file_err(
                            srdf_path,
                            format!("{element} (link1='{a}' link2='{b}')"),
                            format!("names link '{name}', which the URDF does not have"),
                        ));
                    }
                }
                out.push(AllowedPair {
                    links: (a, b),
                    reason,
                });
            }
            _ => {}
        }
    }
    Ok(out)
}

/// A small deterministic generator (SplitMix64): the computed matrix needs reproducible,
/// not cryptographic, samples.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Do two links touch (signed distance ≤ 0) at these poses? Bounding spheres first.
pub(crate) fn links_touch(
    a: &CollisionLink,
    pa: &Isometry3,
    b: &CollisionLink,
    pb: &Isometry3,
) -> bool {
    let ca = pa * a.bounding_sphere.center;
    let cb = pb * b.bounding_sphere.center;
    if (ca - cb).norm() > a.bounding_sphere.radius + b.bounding_sphere.radius {
        return false;
    }
    a.shapes.iter().any(|(fa, sa)| {
        let x = Posed::link_shape(&(pa * fa), sa);
        b.shapes.iter().any(|(fb, sb)| {
            let y = Posed::link_shape(&(pb * fb), sb);
            signed_distance(&x, &y, 0.0).is_some_and(|g| g.distance_m <= 0.0)
        })
    })
}

/// The computed matrix for `links` on `chain`: `adjacent` (name pairs joined by a joint,
/// through geometry-less links), rigid pairs, and pairs always or never touching in
/// `samples` random states drawn with `seed`.
#[must_use]
pub fn sampled_allowed_pairs(
    links: &[CollisionLink],
    adjacent: &[(String, String)],
    chain: &SerialChain,
    samples: usize,
    seed: u64,
) -> Vec<AllowedPair> {
    let n = links.len();
    let mut out = Vec::new();
    let mut undecided = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&links[i].name, &links[j].name);
            let is_adjacent = adjacent
                .iter()
                .any(|(x, y)| (x == a && y == b) || (x == b && y == a));
            let reason = if is_adjacent {
                "Adjacent"
            } else if links[i].frame == links[j].frame {
                "Rigid"
            } else {
                undecided.push((i, j));
                continue;
            };
            out.push(AllowedPair {
                links: (a.clone(), b.clone()),
                reason: reason.into(),
            });
        }
    }
    if samples == 0 {
        // No evidence: every non-adjacent, non-rigid pair stays checked.
        return out;
    }
    let limits = chain.position_limits();
    let mut rng = SplitMix64(seed);
    let mut touching = vec![0usize; undecided.len()];
    let frames_f = |rng: &mut SplitMix64| -> Vec<Isometry3> {
        let q: JointVector = std::array::from_fn(|k| {
            let (lo, hi) = limits[k];
            let (lo, hi) = if lo.is_finite() && hi.is_finite() {
                (lo, hi)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            lo + (hi - lo) * rng.next_unit()
        });
        let f = chain.joint_frames(&q);
        links
            .iter()
            .map(|l| f[l.frame.min(DOF)] * l.frame_from_link)
            .collect()
    };
    for _ in 0..samples {
        let poses = frames_f(&mut rng);
        for (k, &(i, j)) in undecided.iter().enumerate() {
            if links_touch(&links[i], &poses[i], &links[j], &poses[j]) {
                touching[k] += 1;
            }
        }
    }
    for (k, &(i, j)) in undecided.iter().enumerate() {
        let reason = if touching[k] == 0 {
            "Never"
        } else if touching[k] == samples {
            "Always"
        } else {
            continue;
        };
        out.push(AllowedPair {
            links: (links[i].name.clone(), links[j].name.clone()),
            reason: reason.into(),
        });
    }
    out
}
