//! armplan: collision-free motion planning for 6-DOF robotic arms.
//!
//! The method is that of Tang, Zhou and Xu (Robotica 2023): obstacles are inflated convex
//! polyhedra, the end-effector path comes from an improved A* that jumps to key nodes on the
//! edges of an obstacle's front faces, and the arm's links are kept clear by an artificial
//! potential field acting on the tool orientation only.
//!
//! This crate is the numeric core. It has no Python in it: the PyO3 bindings live in
//! [`py`] behind the `python` feature, so `cargo test` and criterion build the core alone.
#![forbid(unsafe_code)]

pub mod arm;
pub mod budget;
pub mod cancel;
pub mod error;
pub mod geometry;
pub mod kinematics;
pub mod math;
pub mod plan;
pub mod rng;
pub mod robot;
pub mod search;

#[cfg(feature = "python")]
mod py;

pub use error::{CoreError, CoreResult};

/// The extension's allocator (see Cargo.toml: small per-state buffers are the plan's hot
/// allocations).
#[cfg(feature = "python")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
