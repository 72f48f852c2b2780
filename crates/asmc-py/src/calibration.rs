//! `asmc.Calibration`: the core's tool calibration from static poses
//! (`asmc_core::calibration`).

use asmc_core::calibration::Calibration as CoreCalibration;
use asmc_core::wrench::STANDARD_GRAVITY;
use nalgebra::Vector3;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{vector, vector_out, vector_unchecked};
use crate::controller::fault;
use crate::wrench::rotation;

/// The calibration of a wrist sensor's tool from static poses out of
/// contact: ``add(raw, base_from_sensor)`` once per pose (the sensor's raw
/// reading (6,), N and N·m, sensor axes — best a mean over the pose's
/// stillness — and the sensor's orientation ⁰Rₛ (3, 3)), then ``solve()``
/// for the tool's mass, centre of mass and the sensor's bias by linear least
/// squares (f = m u + b_f, τ = c × m u + b_τ, u gravity in sensor axes).
/// ``gravity`` (3,) m/s², base frame (default [0, 0, −9.80665]). Raises
/// ValueError on a bad argument and ControlFault on a NaN reading.
#[pyclass(module = "asmc._core")]
pub struct Calibration {
    inner: CoreCalibration,
}

#[pymethods]
impl Calibration {
    #[new]
    #[pyo3(signature = (gravity = None))]
    fn new(gravity: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let g = match gravity {
            Some(g) => vector::<3>(g, "gravity")?,
            None => Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        };
        Ok(Self {
            inner: CoreCalibration::new(g),
        })
    }

    /// One static pose: the raw reading ``raw`` (6,) with the sensor at
    /// ``base_from_sensor`` (3, 3).
    fn add(&mut self, raw: &Bound<'_, PyAny>, base_from_sensor: &Bound<'_, PyAny>) -> PyResult<()> {
        let raw = vector_unchecked::<6>(raw, "raw")?;
        let r = rotation(base_from_sensor, "base_from_sensor")?;
        self.inner.add(&raw, &r).map_err(fault)
    }

    /// Poses added so far.
    #[getter]
    fn poses(&self) -> u32 {
        self.inner.poses()
    }

    /// The estimate, a dict: ``mass`` (kg), ``com`` (3,) m in the sensor
    /// frame, ``bias`` (6,) N and N·m in sensor axes (for
    /// ``WrenchPipeline``), ``residual_force`` (N) and ``residual_torque``
    /// (N·m), the RMS misfits, ``excitation`` (0–1, how well the poses
    /// excite every parameter), ``weakest`` (the parameter least seen) and
    /// ``poses``. Warns (UserWarning) when the poses barely excite a
    /// parameter; ValueError with fewer than 2 poses or poses that cannot
    /// separate the parameters (e.g. turns about the vertical only).
    fn solve<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let est = self
            .inner
            .solve()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if let Some(w) = est.warning() {
            let msg = std::ffi::CString::new(w.to_string()).unwrap_or_default();
            PyErr::warn(py, &py.get_type::<PyUserWarning>(), &msg, 1)?;
        }
        let out = PyDict::new(py);
        out.set_item("mass", est.load.mass)?;
        out.set_item("com", vector_out(py, &est.load.com))?;
        out.set_item("bias", vector_out(py, &est.bias))?;
        out.set_item("residual_force", est.residual_force)?;
        out.set_item("residual_torque", est.residual_torque)?;
        out.set_item("excitation", est.excitation)?;
        out.set_item("weakest", est.weakest)?;
        out.set_item("poses", est.poses)?;
        Ok(out)
    }
}
