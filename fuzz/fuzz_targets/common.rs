//! Shared decoding of fuzz input into geometry. Raw `f64`s from the fuzzer cover NaN, ±inf,
//! subnormals and 1e308; `small` maps bytes onto a bounded range for structured cases.

use armplan::geometry::ConvexPolyhedron;
use armplan::math::{Point3, Rotation3, Vector3};
use libfuzzer_sys::arbitrary::{self, Arbitrary};

/// A coordinate: mostly bounded (so shapes are valid and the kernels do real work), sometimes
/// raw (hostile: NaN, inf, huge).
#[derive(Debug, Clone, Copy, Arbitrary)]
pub enum Coord {
    Small(i16),
    Raw(f64),
}

impl Coord {
    pub fn get(self) -> f64 {
        match self {
            Coord::Small(v) => f64::from(v) / 1000.0,
            Coord::Raw(v) => v,
        }
    }
}

pub fn point(c: [Coord; 3]) -> Point3 {
    Point3::new(c[0].get(), c[1].get(), c[2].get())
}

/// An oriented box from bounded bytes (always valid geometry unless a size rounds to 0).
#[derive(Debug, Clone, Copy, Arbitrary)]
pub struct BoxSpec {
    pub center: [i8; 3],
    pub size: [u8; 3],
    pub rpy: [i8; 3],
}

impl BoxSpec {
    pub fn build(&self) -> Option<ConvexPolyhedron> {
        let c = Point3::new(
            f64::from(self.center[0]) / 10.0,
            f64::from(self.center[1]) / 10.0,
            f64::from(self.center[2]) / 10.0,
        );
        let s = Vector3::new(
            (f64::from(self.size[0]) + 1.0) / 20.0,
            (f64::from(self.size[1]) + 1.0) / 20.0,
            (f64::from(self.size[2]) + 1.0) / 20.0,
        );
        let r = Rotation3::from_euler_angles(
            f64::from(self.rpy[0]) / 40.0,
            f64::from(self.rpy[1]) / 40.0,
            f64::from(self.rpy[2]) / 40.0,
        );
        ConvexPolyhedron::from_box(&c, &s, &r).ok()
    }
}
