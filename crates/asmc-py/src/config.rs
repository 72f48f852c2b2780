//! The controllers' configurations as Python objects: `paper()` defaults,
//! every field readable and writable by its dotted key
//! (`config["tracking.kv"] = 4.0`), to and from a plain nested dict, and
//! validated on every change (a `ValueError` names the bad field).

use asmc_core::admittance::AdmittanceConfig as CoreAdmittanceConfig;
use asmc_core::asmc::{Config as CoreConfig, NormalRows, Posture};
use asmc_core::gains::GainMode;
use nalgebra::SVector;
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::dof::{DOFS, by_count, by_dof, each, supported};

by_dof!(
    /// An ASMC config for any supported joint count (that of `posture.q0`).
    #[derive(Clone, Copy)]
    pub enum AnyAsmcConfig = CoreConfig
);
by_dof!(
    /// An admittance config for any supported joint count.
    #[derive(Clone, Copy)]
    pub enum AnyAdmittanceConfig = CoreAdmittanceConfig
);

fn float(v: &Bound<'_, PyAny>, key: &str) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| PyValueError::new_err(format!("{key}: expected a number")))
}

fn floats<const L: usize>(v: &Bound<'_, PyAny>, key: &str) -> PyResult<[f64; L]> {
    let list: Vec<f64> = v
        .extract()
        .map_err(|_| PyValueError::new_err(format!("{key}: expected a sequence of {L} numbers")))?;
    list.try_into().map_err(|l: Vec<f64>| {
        PyValueError::new_err(format!("{key}: expected {L} numbers, got {}", l.len()))
    })
}

/// `L` numbers or Nones (`None` for a row without a bound).
fn optional_floats<const L: usize>(v: &Bound<'_, PyAny>, key: &str) -> PyResult<[Option<f64>; L]> {
    let list: Vec<Option<f64>> = v.extract().map_err(|_| {
        PyValueError::new_err(format!("{key}: expected a sequence of {L} numbers or None"))
    })?;
    list.try_into().map_err(|l: Vec<Option<f64>>| {
        PyValueError::new_err(format!(
            "{key}: expected {L} numbers or None, got {}",
            l.len()
        ))
    })
}

/// `None` for Python's None, else a number.
fn optional_float(v: &Bound<'_, PyAny>, key: &str) -> PyResult<Option<f64>> {
    if v.is_none() {
        Ok(None)
    } else {
        float(v, key).map(Some)
    }
}

fn count(v: &Bound<'_, PyAny>, key: &str) -> PyResult<u32> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyValueError::new_err(format!(
            "{key}: expected a whole number of ticks, not a bool"
        )));
    }
    v.extract::<u32>()
        .map_err(|_| PyValueError::new_err(format!("{key}: expected a whole number of ticks ≥ 0")))
}

fn boolean(v: &Bound<'_, PyAny>, key: &str) -> PyResult<bool> {
    v.extract::<bool>()
        .map_err(|_| PyValueError::new_err(format!("{key}: expected a bool")))
}

/// Nested dicts → `(dotted key, value)` pairs; lists stay values.
fn flatten<'py>(
    prefix: &str,
    d: &Bound<'py, PyDict>,
    out: &mut Vec<(String, Bound<'py, PyAny>)>,
) -> PyResult<()> {
    for (k, v) in d.iter() {
        let k: String = k
            .extract()
            .map_err(|_| PyValueError::new_err("config keys must be strings"))?;
        let key = if prefix.is_empty() {
            k
        } else {
            format!("{prefix}.{k}")
        };
        match v.cast::<PyDict>() {
            Ok(sub) => flatten(&key, sub, out)?,
            Err(_) => out.push((key, v)),
        }
    }
    Ok(())
}

/// The value at a dotted key of a nested dict.
fn lookup<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    let mut cur: Bound<'py, PyAny> = d.clone().into_any();
    for part in key.split('.') {
        let dict = cur
            .cast::<PyDict>()
            .map_err(|_| PyKeyError::new_err(key.to_owned()))?
            .clone();
        cur = dict
            .get_item(part)?
            .ok_or_else(|| PyKeyError::new_err(key.to_owned()))?;
    }
    Ok(cur)
}

fn posture_dict<'py, const N: usize>(
    py: Python<'py>,
    p: &Posture<N>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kv", p.kv)?;
    d.set_item("kp", p.kp)?;
    d.set_item("q0", p.q0.as_slice().to_vec())?;
    Ok(d)
}

fn safety_dict<'py>(py: Python<'py>, s: &asmc_core::asmc::Safety) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("max_normal_force", s.max_normal_force)?;
    d.set_item("max_lateral_force", s.max_lateral_force)?;
    d.set_item("max_torque", s.max_torque)?;
    d.set_item("max_pull", s.max_pull)?;
    d.set_item("min_singular_value", s.min_singular_value)?;
    d.set_item("frozen_ticks", s.frozen_ticks)?;
    d.set_item("max_active_work", s.max_active_work)?;
    d.set_item("max_active_work_torque", s.max_active_work_torque)?;
    d.set_item("work_time", s.work_time)?;
    d.set_item("joint_limit_margin", s.joint_limit_margin)?;
    Ok(d)
}

/// A new home posture `q0` (one angle per joint, rad) with the gains of `p`.
fn resized<const M: usize, const K: usize>(p: &Posture<K>, q0: &[f64]) -> Posture<M> {
    Posture {
        q0: SVector::from_column_slice(q0),
        ..p.resized()
    }
}

/// `posture.q0` from Python: one finite angle per joint, as many as a
/// supported joint count.
fn home(v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let key = "posture.q0";
    let q0: Vec<f64> = v.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{key}: expected a sequence of {DOFS} numbers (rad, one per joint)"
        ))
    })?;
    if !supported(q0.len()) {
        return Err(PyValueError::new_err(format!(
            "{key}: expected {DOFS} numbers (rad, one per joint), got {}",
            q0.len()
        )));
    }
    Ok(q0)
}

/// `c` with the home posture `q0`, for as many joints as `q0` has (one
/// `home` accepted).
macro_rules! with_home {
    ($c:expr, $any:ident, $q0:expr) => {{
        let q0: &[f64] = $q0;
        each!($c, $any, c => {
            let posture = c.posture;
            by_count!(
                q0.len(),
                $any::from(c.with_posture(resized::<N, _>(&posture, q0))),
                unreachable_count(q0.len(), $any::from(c))
            )
        })
    }};
}

/// The value for a joint count `home` has already refused (unchanged).
fn unreachable_count<T>(_count: usize, unchanged: T) -> T {
    unchanged
}

/// Sets a `posture.*` (but `q0`) or `safety.*` key; `false` if `key` is neither.
fn set_shared<const N: usize>(
    posture: &mut Posture<N>,
    safety: &mut asmc_core::asmc::Safety,
    key: &str,
    v: &Bound<'_, PyAny>,
) -> PyResult<bool> {
    match key {
        "posture.kv" => posture.kv = float(v, key)?,
        "posture.kp" => posture.kp = float(v, key)?,
        "safety.max_normal_force" => safety.max_normal_force = float(v, key)?,
        "safety.max_lateral_force" => safety.max_lateral_force = float(v, key)?,
        "safety.max_torque" => safety.max_torque = float(v, key)?,
        "safety.max_pull" => safety.max_pull = float(v, key)?,
        "safety.min_singular_value" => safety.min_singular_value = float(v, key)?,
        "safety.frozen_ticks" => safety.frozen_ticks = count(v, key)?,
        "safety.max_active_work" => safety.max_active_work = optional_float(v, key)?,
        "safety.max_active_work_torque" => {
            safety.max_active_work_torque = optional_float(v, key)?;
        }
        "safety.work_time" => safety.work_time = float(v, key)?,
        "safety.joint_limit_margin" => safety.joint_limit_margin = optional_float(v, key)?,
        _ => return Ok(false),
    }
    Ok(true)
}

fn gain_mode_dict<'py>(py: Python<'py>, m: &GainMode) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match m {
        GainMode::Fixed => d.set_item("mode", "fixed")?,
        GainMode::Adaptive { mu, window } => {
            d.set_item("mode", "adaptive")?;
            d.set_item("mu", mu)?;
            d.set_item("window", window)?;
        }
    }
    Ok(d)
}

fn gain_modes(v: &Bound<'_, PyAny>, key: &str) -> PyResult<[GainMode; 5]> {
    let list = v
        .cast::<PyList>()
        .map_err(|_| PyValueError::new_err(format!("{key}: expected a list of 5 dicts")))?;
    if list.len() != 5 {
        return Err(PyValueError::new_err(format!(
            "{key}: expected 5 entries, got {}",
            list.len()
        )));
    }
    let mut out = [GainMode::Fixed; 5];
    for (i, item) in list.iter().enumerate() {
        let d = item
            .cast::<PyDict>()
            .map_err(|_| PyValueError::new_err(format!("{key}[{i}]: expected a dict")))?;
        let mode: String = d
            .get_item("mode")?
            .ok_or_else(|| PyValueError::new_err(format!("{key}[{i}]: missing 'mode'")))?
            .extract()?;
        out[i] = match mode.as_str() {
            "fixed" => GainMode::Fixed,
            "adaptive" => GainMode::Adaptive {
                mu: match d.get_item("mu")? {
                    Some(v) => float(&v, &format!("{key}[{i}].mu"))?,
                    None => 0.02,
                },
                window: match d.get_item("window")? {
                    Some(v) => v.extract().map_err(|_| {
                        PyValueError::new_err(format!("{key}[{i}].window: expected an int"))
                    })?,
                    None => 1,
                },
            },
            other => {
                return Err(PyValueError::new_err(format!(
                    "{key}[{i}].mode: 'fixed' or 'adaptive', not {other:?}"
                )));
            }
        };
        for k in d.keys() {
            let k: String = k.extract()?;
            if !["mode", "mu", "window"].contains(&k.as_str()) {
                return Err(PyValueError::new_err(format!(
                    "{key}[{i}]: unknown key {k:?}"
                )));
            }
        }
    }
    Ok(out)
}

/// Configuration of ``Asmc``: every field of the Rust ``asmc_core::asmc::Config``
/// by its dotted key (``config["tracking.kv"] = 4.0``), SI units (m, rad,
/// s, N, N·m), checked when set (a ``ValueError`` names the field).
/// ``AsmcConfig.sawyer()`` is the default, ``AsmcConfig.paper()`` §6.1 as
/// printed; ``to_dict()`` lists every key with its value, and the list
/// below (``asmc.config_keys``, also docs/config-keys.md) gives each key's
/// unit, meaning, equation and defaults. The presets hold
/// the Sawyer's 7-joint home posture: for another arm set
/// ``config["posture.q0"]`` to its home, one angle per joint (rad), which
/// also sets the joint count ``dof`` the config is for.
#[pyclass(module = "asmc._core")]
#[derive(Clone)]
pub struct AsmcConfig {
    pub(crate) inner: AnyAsmcConfig,
}

fn asmc_dict<'py, const N: usize>(
    py: Python<'py>,
    c: &CoreConfig<N>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ts", c.ts)?;
    let t = PyDict::new(py);
    t.set_item("fz_ref", c.targets.fz_ref)?;
    t.set_item("fx_max", c.targets.fx_max)?;
    t.set_item("fy_max", c.targets.fy_max)?;
    t.set_item("k", c.targets.k.to_vec())?;
    d.set_item("targets", t)?;
    d.set_item("u_plus", c.u_plus)?;
    d.set_item("weights", c.weights.to_vec())?;
    d.set_item("max_weights", c.max_weights.to_vec())?;
    let modes = PyList::empty(py);
    for m in &c.gain_modes {
        modes.append(gain_mode_dict(py, m)?)?;
    }
    d.set_item("gain_modes", modes)?;
    let tr = PyDict::new(py);
    tr.set_item("kv", c.tracking.kv)?;
    tr.set_item("kp", c.tracking.kp)?;
    tr.set_item("u_plus", c.tracking.u_plus)?;
    tr.set_item(
        "normal_rows",
        match c.tracking.normal_rows {
            NormalRows::ZeroError => "zero_error",
            NormalRows::Masked => "masked",
        },
    )?;
    tr.set_item("max_position_error", c.tracking.max_position_error)?;
    tr.set_item("max_angle_error", c.tracking.max_angle_error)?;
    d.set_item("tracking", tr)?;
    d.set_item("posture", posture_dict(py, &c.posture)?)?;
    d.set_item("tolerance", c.tolerance)?;
    d.set_item("rate_filter_hz", c.rate_filter_hz)?;
    d.set_item("jacobian_error", c.jacobian_error)?;
    d.set_item("reaching_floor", c.reaching_floor)?;
    d.set_item("reaching_stiffness", c.reaching_stiffness)?;
    d.set_item("reaching_time", c.reaching_time)?;
    let a = PyDict::new(py);
    a.set_item("enabled", c.approach.enabled)?;
    a.set_item("speed", c.approach.speed)?;
    a.set_item("switch_force", c.approach.switch_force)?;
    a.set_item("gain", c.approach.gain)?;
    a.set_item("lost_force", c.approach.lost_force)?;
    a.set_item("lost_ticks", c.approach.lost_ticks)?;
    d.set_item("approach", a)?;
    d.set_item("safety", safety_dict(py, &c.safety)?)?;
    Ok(d)
}

impl AsmcConfig {
    fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        each!(&self.inner, AnyAsmcConfig, c => asmc_dict(py, c))
    }

    fn validate(c: &AnyAsmcConfig) -> PyResult<()> {
        each!(c, AnyAsmcConfig, c => c.validate().map_err(|e| PyValueError::new_err(e.to_string())))
    }

    fn set_any(c: &mut AnyAsmcConfig, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        if key == "posture.q0" {
            *c = with_home!(*c, AnyAsmcConfig, &home(v)?);
            return Ok(());
        }
        each!(c, AnyAsmcConfig, c => Self::set(c, key, v))
    }

    fn set<const N: usize>(c: &mut CoreConfig<N>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        if set_shared(&mut c.posture, &mut c.safety, key, v)? {
            return Ok(());
        }
        match key {
            "ts" => c.ts = float(v, key)?,
            "targets.fz_ref" => c.targets.fz_ref = float(v, key)?,
            "targets.fx_max" => c.targets.fx_max = float(v, key)?,
            "targets.fy_max" => c.targets.fy_max = float(v, key)?,
            "targets.k" => c.targets.k = floats::<5>(v, key)?,
            "u_plus" => c.u_plus = float(v, key)?,
            "weights" => c.weights = floats::<5>(v, key)?,
            "max_weights" => c.max_weights = optional_floats::<5>(v, key)?,
            "gain_modes" => c.gain_modes = gain_modes(v, key)?,
            "tracking.kv" => c.tracking.kv = float(v, key)?,
            "tracking.kp" => c.tracking.kp = float(v, key)?,
            "tracking.u_plus" => c.tracking.u_plus = float(v, key)?,
            "tracking.normal_rows" => {
                let s: String = v
                    .extract()
                    .map_err(|_| PyValueError::new_err(format!("{key}: expected a string")))?;
                c.tracking.normal_rows = match s.as_str() {
                    "zero_error" => NormalRows::ZeroError,
                    "masked" => NormalRows::Masked,
                    other => {
                        return Err(PyValueError::new_err(format!(
                            "{key}: 'zero_error' or 'masked', not {other:?}"
                        )));
                    }
                }
            }
            "tracking.max_position_error" => c.tracking.max_position_error = float(v, key)?,
            "tracking.max_angle_error" => c.tracking.max_angle_error = float(v, key)?,
            "tolerance" => c.tolerance = float(v, key)?,
            "rate_filter_hz" => c.rate_filter_hz = optional_float(v, key)?,
            "jacobian_error" => c.jacobian_error = float(v, key)?,
            "reaching_floor" => c.reaching_floor = optional_float(v, key)?,
            "reaching_stiffness" => c.reaching_stiffness = float(v, key)?,
            "reaching_time" => c.reaching_time = float(v, key)?,
            "approach.enabled" => c.approach.enabled = boolean(v, key)?,
            "approach.speed" => c.approach.speed = float(v, key)?,
            "approach.switch_force" => c.approach.switch_force = float(v, key)?,
            "approach.gain" => c.approach.gain = float(v, key)?,
            "approach.lost_force" => c.approach.lost_force = float(v, key)?,
            "approach.lost_ticks" => c.approach.lost_ticks = count(v, key)?,
            _ => return Err(PyValueError::new_err(format!("unknown config key {key:?}"))),
        }
        Ok(())
    }
}

/// Configuration of ``Admittance`` (the Rust
/// ``asmc_core::admittance::AdmittanceConfig``) by dotted key, SI units,
/// torques in N·m, checked when set. ``AdmittanceConfig.paper()`` is §7.1;
/// ``to_dict()`` lists every key with its value and the list below
/// (``asmc.config_keys``) describes each. As for
/// ``AsmcConfig``, ``config["posture.q0"]`` (rad, one per joint) sets the
/// joint count ``dof``; the preset is the Sawyer's (7).
#[pyclass(module = "asmc._core")]
#[derive(Clone)]
pub struct AdmittanceConfig {
    pub(crate) inner: AnyAdmittanceConfig,
}

fn admittance_dict<'py, const N: usize>(
    py: Python<'py>,
    c: &CoreAdmittanceConfig<N>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ts", c.ts)?;
    d.set_item("fz_ref", c.fz_ref)?;
    d.set_item("md", c.md.to_vec())?;
    d.set_item("cd", c.cd.to_vec())?;
    d.set_item("kd", c.kd.to_vec())?;
    d.set_item("ignore_lateral_forces", c.ignore_lateral_forces)?;
    d.set_item("posture", posture_dict(py, &c.posture)?)?;
    d.set_item("tolerance", c.tolerance)?;
    d.set_item("jacobian_error", c.jacobian_error)?;
    d.set_item("safety", safety_dict(py, &c.safety)?)?;
    d.set_item("lateral_limits", c.lateral_limits.to_vec())?;
    Ok(d)
}

impl AdmittanceConfig {
    fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        each!(&self.inner, AnyAdmittanceConfig, c => admittance_dict(py, c))
    }

    fn validate(c: &AnyAdmittanceConfig) -> PyResult<()> {
        each!(c, AnyAdmittanceConfig, c => c.validate().map_err(|e| PyValueError::new_err(e.to_string())))
    }

    fn set_any(c: &mut AnyAdmittanceConfig, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        if key == "posture.q0" {
            *c = with_home!(*c, AnyAdmittanceConfig, &home(v)?);
            return Ok(());
        }
        each!(c, AnyAdmittanceConfig, c => Self::set(c, key, v))
    }

    fn set<const N: usize>(
        c: &mut CoreAdmittanceConfig<N>,
        key: &str,
        v: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        if set_shared(&mut c.posture, &mut c.safety, key, v)? {
            return Ok(());
        }
        match key {
            "ts" => c.ts = float(v, key)?,
            "fz_ref" => c.fz_ref = float(v, key)?,
            "md" => c.md = floats::<6>(v, key)?,
            "cd" => c.cd = floats::<6>(v, key)?,
            "kd" => c.kd = floats::<6>(v, key)?,
            "ignore_lateral_forces" => c.ignore_lateral_forces = boolean(v, key)?,
            "tolerance" => c.tolerance = float(v, key)?,
            "jacobian_error" => c.jacobian_error = float(v, key)?,
            "lateral_limits" => c.lateral_limits = floats::<2>(v, key)?,
            _ => return Err(PyValueError::new_err(format!("unknown config key {key:?}"))),
        }
        Ok(())
    }
}

/// The Python methods both configs share: `from_dict` (defaults, then the
/// dict's entries), `to_dict`, `config[key]` and validated `config[key] = v`,
/// plus the given constructors.
macro_rules! config_methods {
    ($name:ident, $defaults:expr, { $($extra:tt)* }) => {
        #[pymethods]
        impl $name {
            /// The defaults with the entries of a (nested) dict applied;
            /// unknown keys and bad values raise ValueError naming them.
            #[staticmethod]
            fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
                let mut c = $defaults.into();
                let mut items = Vec::new();
                flatten("", d, &mut items)?;
                // q0 first: it sets the joint count the other keys apply to.
                items.sort_by_key(|(k, _)| k != "posture.q0");
                for (k, v) in &items {
                    Self::set_any(&mut c, k, v)?;
                }
                Self::validate(&c)?;
                Ok(Self { inner: c })
            }

            /// Every field as a nested dict of plain Python values.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                self.dict(py)
            }

            /// The field at a dotted key (`"tracking.kv"`).
            fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
                lookup(&self.dict(py)?, key)
            }

            /// Set the field at a dotted key; the config is validated and
            /// left unchanged if the new value is bad.
            fn __setitem__(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
                let mut c = self.inner;
                Self::set_any(&mut c, key, value)?;
                Self::validate(&c)?;
                self.inner = c;
                Ok(())
            }

            /// Joint count n the config is for: the length of ``posture.q0``.
            #[getter]
            fn dof(&self) -> usize {
                self.inner.dof()
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                Ok(format!("{}({})", stringify!($name), self.dict(py)?.repr()?))
            }

            $($extra)*
        }
    };
}

config_methods!(AsmcConfig, CoreConfig::sawyer(), {
    /// §6.1 as printed (orientation weights 16: unstable in simulation;
    /// the paper's inequality law, no reaching floor).
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreConfig::paper().into(),
        }
    }

    /// §6.1 with orientation weights 0.3, the reaching floor at margin 1.5
    /// (``reaching_floor``), which keeps |Fx|, |Fy| within their limits
    /// over obstacles, and W̄z bounded at 1.0 (``max_weights``: a 10 N
    /// chattering band on the 8600 N/m plate); the default. Set
    /// ``reaching_floor = None`` and ``max_weights = [None] * 5`` for the
    /// paper's laws (21)–(22) alone.
    #[staticmethod]
    fn sawyer() -> Self {
        Self {
            inner: CoreConfig::sawyer().into(),
        }
    }
});

config_methods!(AdmittanceConfig, CoreAdmittanceConfig::paper(), {
    /// §7.1.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreAdmittanceConfig::paper().into(),
        }
    }
});
