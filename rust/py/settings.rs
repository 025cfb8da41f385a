//! `armplan.PlannerSettings` and its stages: the core's structs (rust/plan/settings.rs) as
//! frozen pyclasses. Defaults and checks are the core's; this file only converts. Every class
//! takes keywords, has `replace(**changes)`, `==`, a repr and pickles (by keywords).
//! `PlannerSettings` also takes and shows the flat names of the common settings
//! (`PlannerSettings(clearance_m=0.01)` is `validation.clearance_m`).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyTuple};

use super::errors::{invalid, CoreErr, PyCoreResult};
use crate::error::CoreResult;
use crate::plan::{
    FallbackStage, JiaStage, PlannerSettings, PostureStage, SearchStage, SmoothingStage,
    ValidationStage,
};

/// A value of one setting, read from Python with an error naming the field.
trait Setting: Sized {
    fn read(field: &str, v: &Bound<'_, PyAny>) -> PyCoreResult<Self>;
}

impl Setting for f64 {
    fn read(field: &str, v: &Bound<'_, PyAny>) -> PyCoreResult<Self> {
        if v.is_instance_of::<PyBool>() {
            return Err(invalid(
                field,
                v.to_string(),
                "must be a number, not a bool",
            ));
        }
        v.extract::<f64>()
            .map_err(|_| invalid(field, v.to_string(), "must be a number"))
    }
}

impl Setting for bool {
    fn read(field: &str, v: &Bound<'_, PyAny>) -> PyCoreResult<Self> {
        v.extract::<bool>()
            .map_err(|_| invalid(field, v.to_string(), "must be a bool"))
    }
}

macro_rules! int_setting {
    ($t:ty) => {
        impl Setting for $t {
            fn read(field: &str, v: &Bound<'_, PyAny>) -> PyCoreResult<Self> {
                if v.is_instance_of::<PyBool>() {
                    return Err(invalid(
                        field,
                        v.to_string(),
                        "must be a non-negative int, not a bool",
                    ));
                }
                v.extract::<$t>()
                    .map_err(|_| invalid(field, v.to_string(), "must be a non-negative int"))
            }
        }
    };
}
int_setting!(u64);
int_setting!(usize);
int_setting!(u32);

/// A value as Python writes it (`True`, `0.05`, `3`).
trait PyRepr {
    fn py_repr(&self) -> String;
}
impl PyRepr for f64 {
    fn py_repr(&self) -> String {
        format!("{self:?}")
    }
}
impl PyRepr for bool {
    fn py_repr(&self) -> String {
        if *self { "True" } else { "False" }.to_string()
    }
}
impl PyRepr for u64 {
    fn py_repr(&self) -> String {
        self.to_string()
    }
}
impl PyRepr for u32 {
    fn py_repr(&self) -> String {
        self.to_string()
    }
}

/// The keyword arguments as (name, value) pairs.
fn pairs<'py>(
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyCoreResult<Vec<(String, Bound<'py, PyAny>)>> {
    let Some(kw) = kwargs else {
        return Ok(Vec::new());
    };
    kw.iter()
        .map(|(k, v)| {
            Ok((
                k.extract::<String>()
                    .map_err(|_| invalid("keyword", k.to_string(), "must be a str"))?,
                v,
            ))
        })
        .collect()
}

/// `functools.partial(cls, **fields)`: pickles as the class and its keywords.
fn reduce_by_keywords<'py>(
    slf: &Bound<'py, PyAny>,
    fields: &Bound<'py, PyDict>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let py = slf.py();
    let partial = py.import("functools")?.getattr("partial")?;
    let ctor = partial.call((slf.get_type(),), Some(fields))?;
    Ok((ctor, PyTuple::empty(py)))
}

trait Checked {
    fn check(&self) -> CoreResult<()>;
}
impl Checked for SearchStage {
    fn check(&self) -> CoreResult<()> {
        self.validate()
    }
}
impl Checked for PostureStage {
    fn check(&self) -> CoreResult<()> {
        self.validate()
    }
}
impl Checked for FallbackStage {
    fn check(&self) -> CoreResult<()> {
        Ok(())
    }
}
impl Checked for ValidationStage {
    fn check(&self) -> CoreResult<()> {
        self.validate()
    }
}
impl Checked for SmoothingStage {
    fn check(&self) -> CoreResult<()> {
        self.validate()
    }
}
impl Checked for JiaStage {
    fn check(&self) -> CoreResult<()> {
        self.validate()
    }
}

/// One stage's pyclass: keyword constructor over `Default`, getters, replace, repr, pickle.
macro_rules! stage_class {
    ($py_ty:ident, $name:literal, $core:ty, $prefix:literal, [$($field:ident: $t:ty),* $(,)?]) => {
        #[doc = concat!("The `", $prefix, "` stage's settings (see the core's `", stringify!($core), "`).")]
        #[pyclass(frozen, eq, module = "armplan._core", name = $name)]
        #[derive(Clone, PartialEq)]
        pub(crate) struct $py_ty(pub(crate) $core);

        impl $py_ty {
            fn with(mut inner: $core, kwargs: Option<&Bound<'_, PyDict>>) -> PyCoreResult<Self> {
                for (key, v) in pairs(kwargs)? {
                    match key.as_str() {
                        $(stringify!($field) => {
                            inner.$field = <$t>::read(concat!($prefix, ".", stringify!($field)), &v)?;
                        })*
                        other => return Err(invalid($name, other, "has no such setting")),
                    }
                }
                inner.check()?;
                Ok(Self(inner))
            }

            fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                $(d.set_item(stringify!($field), self.0.$field)?;)*
                Ok(d)
            }
        }

        #[pymethods]
        impl $py_ty {
            #[new]
            #[pyo3(signature = (**kwargs))]
            fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyCoreResult<Self> {
                Self::with(<$core>::default(), kwargs)
            }

            /// A copy with `changes` applied (checked like the constructor).
            #[pyo3(signature = (**changes))]
            fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyCoreResult<Self> {
                Self::with(self.0, changes)
            }

            $(#[getter] fn $field(&self) -> $t { self.0.$field })*

            fn __repr__(&self) -> String {
                let parts: Vec<String> = vec![$(format!("{}={}", stringify!($field), self.0.$field.py_repr())),*];
                format!("{}({})", $name, parts.join(", "))
            }

            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
                let fields = slf.get().fields(slf.py())?;
                reduce_by_keywords(slf.as_any(), &fields)
            }
        }
    };
}

stage_class!(PySearchStage, "SearchStage", SearchStage, "search", [step_m: f64, goal_tolerance_m: f64]);
stage_class!(PyPostureStage, "PostureStage", PostureStage, "posture", [
    enabled: bool, k_r: f64, d0_m: f64, max_delta_alpha_rad: f64, max_delta_beta_rad: f64,
    max_delta_gamma_rad: f64, ik_step_m: f64, on_hulls: bool,
]);
stage_class!(PyFallbackStage, "FallbackStage", FallbackStage, "fallback", [enabled: bool, seed: u64]);
stage_class!(PyValidationStage, "ValidationStage", ValidationStage, "validation", [
    clearance_m: f64, joint_step_rad: f64, tool_step_m: f64,
]);
stage_class!(PySmoothingStage, "SmoothingStage", SmoothingStage, "smoothing", [enabled: bool, sample_step_rad: f64, corner_blend_tries: u32]);
stage_class!(PyJiaStage, "JiaStage", JiaStage, "jia", [step_rad: f64]);

/// Settings of `armplan.plan`, nested by stage (SI units). Flat keywords of the common
/// settings are accepted and shown too: `PlannerSettings(clearance_m=0.01, use_fallback=False)`.
#[pyclass(frozen, eq, module = "armplan._core", name = "PlannerSettings")]
#[derive(Clone, PartialEq)]
pub(crate) struct PyPlannerSettings(pub(crate) PlannerSettings);

/// Sets one keyword (a stage object, a budget field or a flat alias) on `s`.
fn set_keyword(s: &mut PlannerSettings, key: &str, v: &Bound<'_, PyAny>) -> PyCoreResult<()> {
    let stage = |name: &str| invalid(name, v.to_string(), "has the wrong type for this stage");
    match key {
        "time_limit_secs" => s.time_limit_secs = f64::read(key, v)?,
        "max_nodes" => s.max_nodes = usize::read(key, v)?,
        "search" => s.search = v.cast::<PySearchStage>().map_err(|_| stage(key))?.get().0,
        "posture" => s.posture = v.cast::<PyPostureStage>().map_err(|_| stage(key))?.get().0,
        "fallback" => s.fallback = v.cast::<PyFallbackStage>().map_err(|_| stage(key))?.get().0,
        "validation" => {
            s.validation = v
                .cast::<PyValidationStage>()
                .map_err(|_| stage(key))?
                .get()
                .0
        }
        "smoothing" => {
            s.smoothing = v
                .cast::<PySmoothingStage>()
                .map_err(|_| stage(key))?
                .get()
                .0
        }
        "jia" => s.jia = v.cast::<PyJiaStage>().map_err(|_| stage(key))?.get().0,
        // Flat aliases (the names of the settings before they were nested).
        "step_m" => s.search.step_m = f64::read(key, v)?,
        "goal_tolerance_m" => s.search.goal_tolerance_m = f64::read(key, v)?,
        "clearance_m" => s.validation.clearance_m = f64::read(key, v)?,
        "validation_joint_step_rad" => s.validation.joint_step_rad = f64::read(key, v)?,
        "validation_tool_step_m" => s.validation.tool_step_m = f64::read(key, v)?,
        "k_r" => s.posture.k_r = f64::read(key, v)?,
        "d0_m" => s.posture.d0_m = f64::read(key, v)?,
        "max_delta_alpha" => s.posture.max_delta_alpha_rad = f64::read(key, v)?,
        "max_delta_beta" => s.posture.max_delta_beta_rad = f64::read(key, v)?,
        "max_delta_gamma" => s.posture.max_delta_gamma_rad = f64::read(key, v)?,
        "ik_step_m" => s.posture.ik_step_m = f64::read(key, v)?,
        "use_posture_adjustment" => s.posture.enabled = bool::read(key, v)?,
        "use_fallback" => s.fallback.enabled = bool::read(key, v)?,
        "seed" => s.fallback.seed = u64::read(key, v)?,
        "smoothing_enabled" => s.smoothing.enabled = bool::read(key, v)?,
        "trajectory_step_rad" => s.smoothing.sample_step_rad = f64::read(key, v)?,
        "jia_step_rad" => s.jia.step_rad = f64::read(key, v)?,
        other => return Err(invalid("PlannerSettings", other, "has no such setting")),
    }
    Ok(())
}

impl PyPlannerSettings {
    fn with(mut inner: PlannerSettings, kwargs: Option<&Bound<'_, PyDict>>) -> PyCoreResult<Self> {
        for (key, v) in pairs(kwargs)? {
            // `smoothing=True/False` is the flat switch; `smoothing=SmoothingStage(...)` the stage.
            if key == "smoothing" && v.is_instance_of::<PyBool>() {
                set_keyword(&mut inner, "smoothing_enabled", &v)?;
            } else {
                set_keyword(&mut inner, &key, &v)?;
            }
        }
        inner.validate().map_err(CoreErr)?;
        Ok(Self(inner))
    }
}

#[pymethods]
impl PyPlannerSettings {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyCoreResult<Self> {
        Self::with(PlannerSettings::default(), kwargs)
    }

    /// A copy with `changes` applied (stage objects, budget fields or flat names).
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyCoreResult<Self> {
        Self::with(self.0, changes)
    }

    #[getter]
    fn time_limit_secs(&self) -> f64 {
        self.0.time_limit_secs
    }
    #[getter]
    fn max_nodes(&self) -> usize {
        self.0.max_nodes
    }
    #[getter]
    fn search(&self) -> PySearchStage {
        PySearchStage(self.0.search)
    }
    #[getter]
    fn posture(&self) -> PyPostureStage {
        PyPostureStage(self.0.posture)
    }
    #[getter]
    fn fallback(&self) -> PyFallbackStage {
        PyFallbackStage(self.0.fallback)
    }
    #[getter]
    fn validation(&self) -> PyValidationStage {
        PyValidationStage(self.0.validation)
    }
    #[getter]
    fn smoothing(&self) -> PySmoothingStage {
        PySmoothingStage(self.0.smoothing)
    }
    #[getter]
    fn jia(&self) -> PyJiaStage {
        PyJiaStage(self.0.jia)
    }
    // Flat names of the common settings (read-only views of the stages).
    #[getter]
    fn step_m(&self) -> f64 {
        self.0.search.step_m
    }
    #[getter]
    fn goal_tolerance_m(&self) -> f64 {
        self.0.search.goal_tolerance_m
    }
    #[getter]
    fn clearance_m(&self) -> f64 {
        self.0.validation.clearance_m
    }
    #[getter]
    fn validation_joint_step_rad(&self) -> f64 {
        self.0.validation.joint_step_rad
    }
    #[getter]
    fn validation_tool_step_m(&self) -> f64 {
        self.0.validation.tool_step_m
    }
    #[getter]
    fn use_fallback(&self) -> bool {
        self.0.fallback.enabled
    }
    #[getter]
    fn use_posture_adjustment(&self) -> bool {
        self.0.posture.enabled
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.0.fallback.seed
    }
    #[getter]
    fn trajectory_step_rad(&self) -> f64 {
        self.0.smoothing.sample_step_rad
    }

    fn __repr__(&self) -> String {
        let s = &self.0;
        format!(
            "PlannerSettings(time_limit_secs={}, max_nodes={}, search={}, posture={}, \
             fallback={}, validation={}, smoothing={}, jia={})",
            s.time_limit_secs.py_repr(),
            s.max_nodes,
            PySearchStage(s.search).__repr__(),
            PyPostureStage(s.posture).__repr__(),
            PyFallbackStage(s.fallback).__repr__(),
            PyValidationStage(s.validation).__repr__(),
            PySmoothingStage(s.smoothing).__repr__(),
            PyJiaStage(s.jia).__repr__(),
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = slf.get().0;
        let d = PyDict::new(py);
        d.set_item("time_limit_secs", s.time_limit_secs)?;
        d.set_item("max_nodes", s.max_nodes)?;
        d.set_item("search", PySearchStage(s.search))?;
        d.set_item("posture", PyPostureStage(s.posture))?;
        d.set_item("fallback", PyFallbackStage(s.fallback))?;
        d.set_item("validation", PyValidationStage(s.validation))?;
        d.set_item("smoothing", PySmoothingStage(s.smoothing))?;
        d.set_item("jia", PyJiaStage(s.jia))?;
        reduce_by_keywords(slf.as_any(), &d)
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySearchStage>()?;
    m.add_class::<PyPostureStage>()?;
    m.add_class::<PyFallbackStage>()?;
    m.add_class::<PyValidationStage>()?;
    m.add_class::<PySmoothingStage>()?;
    m.add_class::<PyJiaStage>()?;
    m.add_class::<PyPlannerSettings>()?;
    Ok(())
}
