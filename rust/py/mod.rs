//! The only PyO3 code: the `armplan._core` extension module. Bindings convert arrays, release
//! the GIL around real work and call the core; they hold no logic of their own.

mod batch;
mod convert;
mod errors;
mod geometry;
mod interrupt;
mod kinematics;
mod plan;
mod robot_description;
mod rotations;
mod search;
mod settings;
mod shapes;
mod timing;
mod validate;

use pyo3::prelude::*;

/// The compiled core of armplan. Users import `armplan`, never this module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    geometry::register(m)?;
    shapes::register(m)?;
    search::register(m)?;
    interrupt::register(m)?;
    kinematics::register(m)?;
    settings::register(m)?;
    plan::register(m)?;
    batch::register(m)?;
    validate::register(m)?;
    timing::register(m)?;
    robot_description::register(m)?;
    rotations::register(m)?;
    Ok(())
}
