//! Controller configurations from the presets, set and read by dotted key
//! (`"targets.fz_ref"`, `"posture.q0"`, `"gain_modes[3].mode"`): the keys
//! are the core's serde form (feature `serde`), the same as Python's
//! `config["targets.fz_ref"]` and the scenario files', written once in the
//! core's structs.

use std::ffi::c_char;

use asmc_core::admittance::AdmittanceConfig;
use asmc_core::asmc::Config;
use nalgebra::SVector;
use serde_json::Value;

use crate::status::{AsmcStatus, Error, Result, guard};
use crate::{boxed, handle, handle_mut, out, slice, slice_mut, text, text_out};

/// Which controller.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AsmcControllerKind {
    /// The adaptive sliding-mode controller (the paper's).
    Asmc = 0,
    /// The classical admittance controller (CAC, the paper's baseline).
    Admittance = 1,
}

/// A configuration of either controller for 6 or 7 joints (opaque).
#[derive(Debug, Clone, Copy)]
pub enum AsmcConfig {
    /// ASMC, 6 joints.
    Asmc6(Config<6>),
    /// ASMC, 7 joints.
    Asmc7(Config<7>),
    /// Admittance, 6 joints.
    Admittance6(AdmittanceConfig<6>),
    /// Admittance, 7 joints.
    Admittance7(AdmittanceConfig<7>),
}

/// `$body` with `$c` the config inside, whatever its kind and joint count.
macro_rules! each_config {
    ($cfg:expr, $c:ident => $body:expr) => {
        match $cfg {
            AsmcConfig::Asmc6($c) => $body,
            AsmcConfig::Asmc7($c) => $body,
            AsmcConfig::Admittance6($c) => $body,
            AsmcConfig::Admittance7($c) => $body,
        }
    };
}

impl AsmcConfig {
    /// A preset (`"paper"`, or for the ASMC any of `asmc_core::asmc::PRESETS`) for `dof` joints:
    /// for 6 joints the same parameters with a home posture of zeros (set
    /// `posture.q0` to the arm's).
    pub(crate) fn preset(kind: AsmcControllerKind, preset: &str, dof: usize) -> Result<Self> {
        let bad = || {
            let names = match kind {
                AsmcControllerKind::Asmc => asmc_core::asmc::PRESETS
                    .map(|p| format!("{p:?}"))
                    .join(", "),
                AsmcControllerKind::Admittance => "\"paper\"".to_owned(),
            };
            Error::new(
                AsmcStatus::BadValue,
                format!("preset: {kind:?} has {names}, not {preset:?}"),
            )
        };
        let asmc = match (kind, preset) {
            (AsmcControllerKind::Asmc, _) => Some(Config::preset(preset).ok_or_else(bad)?),
            (AsmcControllerKind::Admittance, "paper") => None,
            (AsmcControllerKind::Admittance, _) => return Err(bad()),
        };
        Ok(match (asmc, dof) {
            (Some(c), 7) => Self::Asmc7(c),
            (Some(c), 6) => Self::Asmc6(c.with_posture(asmc_core::asmc::Posture {
                q0: SVector::zeros(),
                ..c.posture.resized()
            })),
            (None, 7) => Self::Admittance7(AdmittanceConfig::paper()),
            (None, 6) => {
                let c = AdmittanceConfig::paper();
                Self::Admittance6(c.with_posture(asmc_core::asmc::Posture {
                    q0: SVector::zeros(),
                    ..c.posture.resized()
                }))
            }
            _ => return Err(unsupported(dof)),
        })
    }

    /// The joint count.
    pub fn dof(&self) -> usize {
        match self {
            Self::Asmc6(_) | Self::Admittance6(_) => 6,
            Self::Asmc7(_) | Self::Admittance7(_) => 7,
        }
    }

    fn to_value(self) -> Result<Value> {
        each_config!(self, c => serde_json::to_value(c))
            .map_err(|e| Error::new(AsmcStatus::Panic, format!("a config as a value: {e}")))
    }

    /// The same kind and joint count from `v`, validated.
    fn with_value(&self, key: &str, v: Value) -> Result<Self> {
        let bad = |e: String| Error::new(AsmcStatus::BadValue, format!("{key}: {e}"));
        let next = match self {
            Self::Asmc6(_) => {
                Self::Asmc6(serde_json::from_value(v).map_err(|e| bad(e.to_string()))?)
            }
            Self::Asmc7(_) => {
                Self::Asmc7(serde_json::from_value(v).map_err(|e| bad(e.to_string()))?)
            }
            Self::Admittance6(_) => {
                Self::Admittance6(serde_json::from_value(v).map_err(|e| bad(e.to_string()))?)
            }
            Self::Admittance7(_) => {
                Self::Admittance7(serde_json::from_value(v).map_err(|e| bad(e.to_string()))?)
            }
        };
        each_config!(&next, c => c.validate()).map_err(|e| bad(e.to_string()))?;
        Ok(next)
    }

    /// Set the numbers at `key`: one for a number or a switch (0 or 1),
    /// as many as the list holds for a list; none for an optional number
    /// turns it off.
    pub(crate) fn set(&mut self, key: &str, values: &[f64]) -> Result<()> {
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::new(
                AsmcStatus::NotFinite,
                format!("{key}: value [{i}] is {}", values[i]),
            ));
        }
        let mut v = self.to_value()?;
        let at = lookup(&mut v, key)?;
        *at = match (&*at, values) {
            (Value::Bool(_), [x]) if *x == 0.0 || *x == 1.0 => Value::Bool(*x == 1.0),
            (Value::Bool(_), _) => {
                return Err(Error::new(
                    AsmcStatus::BadValue,
                    format!("{key}: a switch: one value, 0 or 1"),
                ));
            }
            (Value::Number(_) | Value::Null, []) => Value::Null,
            (Value::Number(_) | Value::Null, [x]) => number(*x),
            (Value::Array(items), _) if items.iter().all(|i| i.is_number() || i.is_null()) => {
                if items.len() != values.len() {
                    return Err(Error::new(
                        AsmcStatus::WrongSize,
                        format!("{key}: {} values, not {}", items.len(), values.len()),
                    ));
                }
                Value::Array(values.iter().map(|x| number(*x)).collect())
            }
            (Value::Number(_) | Value::Null, _) => {
                return Err(Error::new(
                    AsmcStatus::WrongSize,
                    format!("{key}: one value, not {}", values.len()),
                ));
            }
            (other, _) => return Err(not_numbers(key, other)),
        };
        *self = self.with_value(key, v)?;
        Ok(())
    }

    /// Set the text at `key` (a choice, such as `"tracking.normal_rows"`
    /// or `"gain_modes[0].mode"`).
    pub(crate) fn set_text(&mut self, key: &str, value: &str) -> Result<()> {
        let mut v = self.to_value()?;
        let at = lookup(&mut v, key)?;
        if !at.is_string() {
            return Err(Error::new(
                AsmcStatus::BadValue,
                format!("{key}: not a text key; set it with asmc_config_set"),
            ));
        }
        *at = Value::String(value.to_owned());
        *self = self.with_value(key, v)?;
        Ok(())
    }

    /// The numbers at `key` (empty for an optional number that is off).
    pub(crate) fn get(&self, key: &str) -> Result<Vec<f64>> {
        let mut v = self.to_value()?;
        match &*lookup(&mut v, key)? {
            Value::Null => Ok(Vec::new()),
            Value::Bool(b) => Ok(vec![f64::from(u8::from(*b))]),
            Value::Number(n) => Ok(vec![n.as_f64().unwrap_or(f64::NAN)]),
            Value::Array(items) if items.iter().all(|i| i.is_number() || i.is_null()) => Ok(items
                .iter()
                .map(|i| i.as_f64().unwrap_or(f64::NAN))
                .collect()),
            other => Err(not_numbers(key, other)),
        }
    }

    /// The text at `key`.
    pub(crate) fn get_text(&self, key: &str) -> Result<String> {
        let mut v = self.to_value()?;
        match &*lookup(&mut v, key)? {
            Value::String(s) => Ok(s.clone()),
            _ => Err(Error::new(
                AsmcStatus::BadValue,
                format!("{key}: not a text key; read it with asmc_config_get"),
            )),
        }
    }
}

/// `x` as a JSON number: a whole number as an integer, so that integer
/// keys (`approach.lost_ticks`, `jacobian_error_signs`) take it (serde
/// reads an integer into an `f64` field too, not a float into a `u32`).
fn number(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 9.0e15 {
        return Value::Number((x as i64).into());
    }
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn not_numbers(key: &str, v: &Value) -> Error {
    let what = match v {
        Value::Object(_) => "a table of keys (name one of them)",
        Value::String(_) => "a text key (asmc_config_set_text)",
        _ => "not numbers",
    };
    Error::new(AsmcStatus::BadValue, format!("{key}: {what}"))
}

pub(crate) fn unsupported(dof: usize) -> Error {
    Error::new(
        AsmcStatus::Unsupported,
        format!("dof: {dof} joints; the library is built for 6 or 7"),
    )
}

/// The value at a dotted key with list indices (`a.b[2].c`).
fn lookup<'a>(v: &'a mut Value, key: &str) -> Result<&'a mut Value> {
    let unknown = || {
        Error::new(
            AsmcStatus::UnknownKey,
            format!("unknown config key {key:?}"),
        )
    };
    let mut at = v;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        at = at.get_mut(name).ok_or_else(unknown)?;
        for index in indices.split_terminator(']') {
            let i: usize = index
                .strip_prefix('[')
                .and_then(|i| i.parse().ok())
                .ok_or_else(unknown)?;
            at = at.get_mut(i).ok_or_else(unknown)?;
        }
    }
    Ok(at)
}

/// A preset configuration (`preset`: `"paper"`, or for the ASMC also
/// `"sawyer"` or `"authors"`) of `kind` for `dof` joints (6 or 7) into `*out`; free it with
/// [`asmc_config_free`].
///
/// # Safety
/// `preset` is a NUL-terminated string; `out` points to writable storage
/// for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_new(
    kind: AsmcControllerKind,
    preset: *const c_char,
    dof: usize,
    out_config: *mut *mut AsmcConfig,
) -> AsmcStatus {
    guard(|| {
        let preset = unsafe { text(preset, "preset") }?;
        let config = AsmcConfig::preset(kind, preset, dof)?;
        unsafe { boxed(out_config, "out_config", config) }
    })
}

/// Set the numbers at `key` (`len` of them at `values`): see the module
/// docs. `ASMC_STATUS_UNKNOWN_KEY`, `_WRONG_SIZE`, `_NOT_FINITE` or
/// `_BAD_VALUE` (the config as it was).
///
/// # Safety
/// `config` is a live handle, `key` a NUL-terminated string, `values`
/// `len` readable numbers (or null with `len` 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_set(
    config: *mut AsmcConfig,
    key: *const c_char,
    values: *const f64,
    len: usize,
) -> AsmcStatus {
    guard(|| {
        let config = unsafe { handle_mut(config, "config") }?;
        let key = unsafe { text(key, "key") }?;
        let values = unsafe { slice(values, len, "values") }?;
        config.set(key, values)
    })
}

/// Set the text at `key` (a choice: `"tracking.normal_rows"`,
/// `"gain_modes[0].mode"`).
///
/// # Safety
/// `config` is a live handle; `key` and `value` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_set_text(
    config: *mut AsmcConfig,
    key: *const c_char,
    value: *const c_char,
) -> AsmcStatus {
    guard(|| {
        let config = unsafe { handle_mut(config, "config") }?;
        let key = unsafe { text(key, "key") }?;
        let value = unsafe { text(value, "value") }?;
        config.set_text(key, value)
    })
}

/// The numbers at `key` into `values` (room for `capacity`), their count
/// into `*len` (also when `capacity` is too small:
/// `ASMC_STATUS_WRONG_SIZE`).
///
/// # Safety
/// `config` is a live handle, `key` a NUL-terminated string, `values`
/// `capacity` writable numbers (or null with `capacity` 0), `len` a
/// writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_get(
    config: *const AsmcConfig,
    key: *const c_char,
    values: *mut f64,
    capacity: usize,
    len: *mut usize,
) -> AsmcStatus {
    guard(|| {
        let config = unsafe { handle(config, "config") }?;
        let key = unsafe { text(key, "key") }?;
        let got = config.get(key)?;
        unsafe { out(len, "len", got.len()) }?;
        if got.len() > capacity {
            return Err(Error::new(
                AsmcStatus::WrongSize,
                format!(
                    "values: {key} has {} values, room for {capacity}",
                    got.len()
                ),
            ));
        }
        let values = unsafe { slice_mut(values, got.len(), "values") }?;
        values.copy_from_slice(&got);
        Ok(())
    })
}

/// The text at `key` into `text` (room for `capacity` bytes, the
/// terminating NUL included), its length without the NUL into `*len`
/// (also when `capacity` is too small: `ASMC_STATUS_WRONG_SIZE`).
///
/// # Safety
/// `config` is a live handle, `key` a NUL-terminated string, `text`
/// `capacity` writable bytes, `len` a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_get_text(
    config: *const AsmcConfig,
    key: *const c_char,
    value: *mut c_char,
    capacity: usize,
    len: *mut usize,
) -> AsmcStatus {
    guard(|| {
        let config = unsafe { handle(config, "config") }?;
        let key = unsafe { text(key, "key") }?;
        let got = config.get_text(key)?;
        unsafe { text_out(value, capacity, len, "value", &got) }
    })
}

/// The joint count of a configuration into `*dof`.
///
/// # Safety
/// `config` is a live handle; `dof` a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_dof(config: *const AsmcConfig, dof: *mut usize) -> AsmcStatus {
    guard(|| {
        let config = unsafe { handle(config, "config") }?;
        unsafe { out(dof, "dof", config.dof()) }
    })
}

/// Free a configuration (null: nothing).
///
/// # Safety
/// `config` came from [`asmc_config_new`] and is not used after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_config_free(config: *mut AsmcConfig) {
    if !config.is_null() {
        drop(unsafe { Box::from_raw(config) });
    }
}
