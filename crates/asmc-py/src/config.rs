//! The controllers' configurations as Python objects: `paper()` defaults,
//! every field readable and writable by its dotted key
//! (`config["tracking.kv"] = 4.0`), to and from a plain nested dict, and
//! validated on every change (a `ValueError` names the bad field).
//!
//! Every key is written once, in the core's structs: their serde form
//! (feature `serde` of `asmc-core`) is the dict, read and written through
//! pythonize, so a new field needs no code here. A config's joint count is
//! the length of its `posture.q0`.

use asmc_core::admittance::AdmittanceConfig as CoreAdmittanceConfig;
use asmc_core::asmc::Config as CoreConfig;
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::dof::{DOFS, by_count, by_dof, each};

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

/// A core config as a nested dict of plain Python values (its serde form,
/// fixed-length arrays as lists).
fn to_dict<'py, T: Serialize>(py: Python<'py>, c: &T) -> PyResult<Bound<'py, PyDict>> {
    let d = pythonize::pythonize(py, c).map_err(|e| PyValueError::new_err(e.to_string()))?;
    lists(&d)?
        .cast_into::<PyDict>()
        .map_err(|_| PyValueError::new_err("a config is not a dict"))
}

/// `v` with every tuple in it (serde's fixed-length arrays) a list.
fn lists<'py>(v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(d) = v.cast::<PyDict>() {
        for (k, item) in d.iter() {
            d.set_item(k, lists(&item)?)?;
        }
        Ok(v.clone())
    } else if let Ok(t) = v.cast::<PyTuple>() {
        let items = t.iter().map(|x| lists(&x)).collect::<PyResult<Vec<_>>>()?;
        Ok(PyList::new(v.py(), items)?.into_any())
    } else if let Ok(l) = v.cast::<PyList>() {
        for (i, item) in l.iter().enumerate() {
            l.set_item(i, lists(&item)?)?;
        }
        Ok(v.clone())
    } else {
        Ok(v.clone())
    }
}

/// A core config from its dict; an error names the field's dotted path.
fn from_dict<T: DeserializeOwned>(d: &Bound<'_, PyDict>) -> PyResult<T> {
    let any = d.as_any();
    let mut de = pythonize::Depythonizer::from_object(any);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        PyValueError::new_err(format!("{path}: {}", e.into_inner()))
    })
}

/// The joint count a config dict is for: the length of its `posture.q0`.
fn joint_count(d: &Bound<'_, PyDict>) -> PyResult<usize> {
    let key = "posture.q0";
    let q0 = lookup(d, key)?;
    let n = q0.len().map_err(|_| {
        PyValueError::new_err(format!(
            "{key}: expected a sequence of {DOFS} numbers (rad, one per joint)"
        ))
    })?;
    if !crate::dof::supported(n) {
        return Err(PyValueError::new_err(format!(
            "{key}: expected {DOFS} numbers (rad, one per joint), got {n}"
        )));
    }
    Ok(n)
}

/// `d` with the value at the dotted `key` set to `v`; the key must exist
/// (a config has no optional keys), and a bool goes only where a bool was.
fn set_key(d: &Bound<'_, PyDict>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    let (parent, last) = match key.rsplit_once('.') {
        Some((parent, last)) => (lookup(d, parent)?, last),
        None => (d.clone().into_any(), key),
    };
    let unknown = || PyValueError::new_err(format!("unknown config key {key:?}"));
    let table = parent.cast::<PyDict>().map_err(|_| unknown())?;
    let current = table.get_item(last)?.ok_or_else(unknown)?;
    if current.is_instance_of::<PyDict>() {
        return Err(PyValueError::new_err(format!(
            "{key}: is a table of keys; set them one by one (e.g. {key}.{})",
            current
                .cast::<PyDict>()
                .ok()
                .and_then(|t| t.keys().get_item(0).ok())
                .map_or_else(String::new, |k| k.to_string())
        )));
    }
    if v.is_instance_of::<PyBool>() && !current.is_instance_of::<PyBool>() {
        return Err(PyValueError::new_err(format!(
            "{key}: expected {}, not a bool",
            if current.is_none() {
                "a number or None"
            } else {
                "a number"
            }
        )));
    }
    table.set_item(last, v)
}

/// Every key of the dicts in `given` (at any depth, through lists) is in
/// `read` (what the config made of it), else the unknown key's error.
fn known(path: &str, given: &Bound<'_, PyAny>, read: &Bound<'_, PyAny>) -> PyResult<()> {
    if let (Ok(g), Ok(r)) = (given.cast::<PyDict>(), read.cast::<PyDict>()) {
        for (k, v) in g.iter() {
            let key = if path.is_empty() {
                k.to_string()
            } else {
                format!("{path}.{k}")
            };
            match r.get_item(&k)? {
                Some(back) => known(&key, &v, &back)?,
                None => return Err(PyValueError::new_err(format!("unknown config key {key:?}"))),
            }
        }
    } else if let (Ok(g), Ok(r)) = (given.cast::<PyList>(), read.cast::<PyList>()) {
        for (i, (v, back)) in g.iter().zip(r.iter()).enumerate() {
            known(&format!("{path}[{i}]"), &v, &back)?;
        }
    }
    Ok(())
}

/// The dict operations of a config enum over the joint counts.
macro_rules! any_config {
    ($any:ident, $core:ident) => {
        impl $any {
            fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                each!(self, $any, c => to_dict(py, c))
            }

            /// A validated config from a complete dict, of the joint count of
            /// its `posture.q0`.
            fn from_full_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
                let n = joint_count(d)?;
                let c: Self = by_count!(
                    n,
                    from_dict::<$core<N>>(d).map(Self::from)?,
                    return Err(PyValueError::new_err(format!("posture.q0: {n} joints are not {DOFS}")))
                );
                each!(&c, $any, k => k.validate().map_err(|e| PyValueError::new_err(e.to_string())))?;
                // serde passes over keys it has no field for in some places
                // (a unit variant's table): every key given must come back.
                known("", d.as_any(), c.dict(d.py())?.as_any())?;
                Ok(c)
            }
        }
    };
}

any_config!(AnyAsmcConfig, CoreConfig);
any_config!(AnyAdmittanceConfig, CoreAdmittanceConfig);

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

/// The Python methods both configs share: `from_dict` (defaults, then the
/// dict's entries), `to_dict`, `config[key]` and validated `config[key] = v`,
/// plus the given constructors.
macro_rules! config_methods {
    ($name:ident, $any:ident, $defaults:expr, { $($extra:tt)* }) => {
        #[pymethods]
        impl $name {
            /// The defaults with the entries of a (nested) dict applied;
            /// unknown keys and bad values raise ValueError naming them.
            #[staticmethod]
            fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<Self> {
                let inner: $any = $defaults.into();
                let full = inner.dict(py)?;
                let mut items = Vec::new();
                flatten("", d, &mut items)?;
                for (k, v) in &items {
                    set_key(&full, k, v)?;
                }
                Ok(Self { inner: $any::from_full_dict(&full)? })
            }

            /// Every field as a nested dict of plain Python values.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                self.inner.dict(py)
            }

            /// The field at a dotted key (`"tracking.kv"`).
            fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
                lookup(&self.inner.dict(py)?, key)
            }

            /// Set the field at a dotted key; the config is validated and
            /// left unchanged if the new value is bad.
            fn __setitem__(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
                let full = self.inner.dict(py)?;
                set_key(&full, key, value)?;
                self.inner = $any::from_full_dict(&full)?;
                Ok(())
            }

            /// Pickles as its dict (for process pools and Ray).
            fn __reduce__<'py>(
                &self,
                py: Python<'py>,
            ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
                let from_dict = py.get_type::<Self>().getattr("from_dict")?;
                Ok((from_dict, (self.inner.dict(py)?,)))
            }

            /// Joint count n the config is for: the length of ``posture.q0``.
            #[getter]
            fn dof(&self) -> usize {
                self.inner.dof()
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                Ok(format!("{}({})", stringify!($name), self.inner.dict(py)?.repr()?))
            }

            $($extra)*
        }
    };
}

config_methods!(AsmcConfig, AnyAsmcConfig, CoreConfig::sawyer(), {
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
    /// over obstacles, the equality rows' weights leaking back toward their
    /// initial values (``gain_modes[i].leak`` = 0.04/s: law (21) settles on
    /// a loop with latency and noise) and W̄z bounded at 1.0
    /// (``max_weights``, a safety net); the default. Set
    /// ``reaching_floor = None``, ``gain_modes[0..3].leak = 0`` and
    /// ``max_weights = [None] * 5`` for the paper's laws (21)–(22) alone.
    #[staticmethod]
    fn sawyer() -> Self {
        Self {
            inner: CoreConfig::sawyer().into(),
        }
    }

    /// §6.1 as printed in the units of the authors' robot code: the
    /// printed weights with level 1's rows of A₁ multiplied by
    /// ``level1_scale`` = [2, 15, 15, 4, 4] (z, α, β, x, y), so W̄α = 16
    /// acts as 16/15 does in eq. (34)'s units; otherwise ``paper()``.
    #[staticmethod]
    fn authors() -> Self {
        Self {
            inner: CoreConfig::authors().into(),
        }
    }

    /// A preset by name, one of ``AsmcConfig.PRESETS`` (ValueError for
    /// another).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        CoreConfig::preset(name)
            .map(|c| Self { inner: c.into() })
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "preset: the ASMC has {}, not {name:?}",
                    asmc_core::asmc::PRESETS.join(", ")
                ))
            })
    }

    /// The presets' names, the default first.
    #[classattr]
    #[allow(non_snake_case)]
    fn PRESETS() -> Vec<&'static str> {
        asmc_core::asmc::PRESETS.to_vec()
    }
});

config_methods!(
    AdmittanceConfig,
    AnyAdmittanceConfig,
    CoreAdmittanceConfig::paper(),
    {
        /// §7.1.
        #[staticmethod]
        fn paper() -> Self {
            Self {
                inner: CoreAdmittanceConfig::paper().into(),
            }
        }
    }
);
