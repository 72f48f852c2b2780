//! `asmc.WrenchPipeline` and `asmc.wrench_from_base`: the core's wrench
//! pipeline (`asmc_core::wrench`), from a sensor's raw reading to the
//! wrench the controllers read.

use asmc_core::tick::Phase;
use asmc_core::wrench::{
    PipelineConfig, Tare as CoreTare, ToolLoad, WrenchPipeline as CorePipeline, from_base,
};
use nalgebra::{Rotation3, Vector3, Vector6};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{matrix, vector, vector_out, vector_unchecked};
use crate::controller::fault;

/// A rotation from Python: a (3, 3) float64 array, orthonormal with
/// determinant +1 (to 1e-6), else ValueError naming `name`.
pub(crate) fn rotation(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Rotation3<f64>> {
    let m = matrix::<3, 3>(obj, name)?;
    let off = (m.transpose() * m - nalgebra::Matrix3::identity()).amax();
    if off > 1e-6 || m.determinant() <= 0.0 {
        return Err(PyValueError::new_err(format!(
            "{name}: not a rotation (RᵀR differs from I by {off:e}, det {:.6})",
            m.determinant()
        )));
    }
    Ok(Rotation3::from_matrix_unchecked(m))
}

/// A reading's arguments: the raw wrench (NaN reaches the core's check)
/// and the tool's orientation.
fn reading(
    raw: &Bound<'_, PyAny>,
    base_from_tool: &Bound<'_, PyAny>,
) -> PyResult<(Vector6<f64>, Rotation3<f64>)> {
    Ok((
        vector_unchecked::<6>(raw, "raw")?,
        rotation(base_from_tool, "base_from_tool")?,
    ))
}

/// The wrench pipeline of a wrist force/torque sensor: each ``update(raw,
/// base_from_tool)`` takes the sensor's raw reading (6,) — the load on its
/// tool side, the tool's weight included, in the sensor's axes about its
/// origin, N and N·m — and the tool's orientation ⁰Rₙ (3, 3), and returns
/// the wrench the controllers read: the environment's wrench on the tool,
/// in tool axes about the tool frame's origin. In this order: the bias is
/// subtracted (sensor axes), the tool's weight at the current orientation
/// (``mass`` kg at ``com``, sensor frame, m; ``gravity`` in the base
/// frame), the result moved to the tool frame with the fixed mount
/// (``mount_rotation`` ᵗRₛ, ``mount_translation`` ᵗpₛ, m), then low-passed
/// at ``cutoff_hz`` (None: no filter) for readings ``ts`` s apart.
/// Raises ValueError naming a bad field, ControlFault on a NaN or
/// infinite reading or pose (the filter keeps its state).
#[pyclass(module = "asmc._core")]
pub struct WrenchPipeline {
    pub(crate) inner: CorePipeline,
}

#[pymethods]
impl WrenchPipeline {
    #[new]
    #[pyo3(signature = (
        mount_rotation = None, mount_translation = None, mass = 0.0, com = None,
        gravity = None, bias = None, cutoff_hz = None, ts = 0.02
    ))]
    #[allow(clippy::too_many_arguments)] // the Python signature
    fn new(
        mount_rotation: Option<&Bound<'_, PyAny>>,
        mount_translation: Option<&Bound<'_, PyAny>>,
        mass: f64,
        com: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        bias: Option<&Bound<'_, PyAny>>,
        cutoff_hz: Option<f64>,
        ts: f64,
    ) -> PyResult<Self> {
        let d = PipelineConfig::default();
        let v3 = |o: Option<&Bound<'_, PyAny>>, name: &str, default: Vector3<f64>| {
            o.map(|o| vector::<3>(o, name))
                .transpose()
                .map(|v| v.unwrap_or(default))
        };
        let config = PipelineConfig {
            mount_rotation: match mount_rotation {
                Some(r) => *rotation(r, "mount_rotation")?.matrix(),
                None => d.mount_rotation,
            },
            mount_translation: v3(mount_translation, "mount_translation", d.mount_translation)?,
            load: ToolLoad {
                mass,
                com: v3(com, "com", Vector3::zeros())?,
            },
            gravity: v3(gravity, "gravity", d.gravity)?,
            bias: bias
                .map(|b| vector::<6>(b, "bias"))
                .transpose()?
                .unwrap_or(d.bias),
            cutoff_hz,
            ts,
        };
        let inner = CorePipeline::new(config).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { inner })
    }

    /// The wrench the controllers read, shape (6,), N and N·m (tool axes,
    /// about the tool frame's origin), from one ``raw`` reading (6,) with
    /// the tool at ``base_from_tool`` (3, 3), filtered.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        raw: &Bound<'py, PyAny>,
        base_from_tool: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (raw, r) = reading(raw, base_from_tool)?;
        let w = self.inner.update(&raw, &r).map_err(fault)?;
        Ok(vector_out(py, &w))
    }

    /// The same wrench, shape (6,), N and N·m, without the filter (and
    /// without touching its state).
    fn compensate<'py>(
        &self,
        py: Python<'py>,
        raw: &Bound<'py, PyAny>,
        base_from_tool: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (raw, r) = reading(raw, base_from_tool)?;
        let w = self.inner.compensate(&raw, &r).map_err(fault)?;
        Ok(vector_out(py, &w))
    }

    /// The tool's weight as the sensor reads it, shape (6,), N and N·m,
    /// sensor axes about its origin, at the tool orientation
    /// ``base_from_tool`` (3, 3).
    fn weight<'py>(
        &self,
        py: Python<'py>,
        base_from_tool: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = rotation(base_from_tool, "base_from_tool")?;
        Ok(vector_out(py, &self.inner.weight(&r)))
    }

    /// The bias, shape (6,), N and N·m, sensor axes; set it to re-tare.
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.config().bias)
    }

    #[setter]
    fn set_bias(&mut self, bias: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner
            .set_bias(&vector::<6>(bias, "bias")?)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Forget the filter's state: the next reading passes unfiltered.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Re-tare: take ``bias`` (6,), N and N·m (from a ``Tare``), as the
    /// sensor's offset, unless the controller's ``phase`` is
    /// ``"contact"``: then ValueError, as the new bias would step the force
    /// error and the command (lift off first).
    fn retare(&mut self, bias: &Bound<'_, PyAny>, phase: &str) -> PyResult<()> {
        let phase = match phase {
            "contact" => Phase::Contact,
            "approach" => Phase::Approach,
            other => {
                return Err(PyValueError::new_err(format!(
                    "phase: expected \"approach\" or \"contact\", got {other:?}"
                )));
            }
        };
        self.inner
            .retare(&vector::<6>(bias, "bias")?, phase)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

/// A bias estimate out of contact: the mean, over ``window`` readings, of
/// the raw reading minus the tool's weight at that reading's orientation
/// (the arm may move while taring). ``add(pipeline, raw, base_from_tool)``
/// returns None until the window is full, then the bias (6,), N and N·m,
/// for ``WrenchPipeline.retare``, and starts again.
#[pyclass(module = "asmc._core")]
pub struct Tare {
    inner: CoreTare,
}

#[pymethods]
impl Tare {
    #[new]
    fn new(window: u32) -> PyResult<Self> {
        let inner = CoreTare::new(window).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { inner })
    }

    /// One reading out of contact; the bias, shape (6,), N and N·m, once
    /// the window is full, else None.
    fn add<'py>(
        &mut self,
        py: Python<'py>,
        pipeline: &WrenchPipeline,
        raw: &Bound<'py, PyAny>,
        base_from_tool: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let (raw, r) = reading(raw, base_from_tool)?;
        let bias = self.inner.add(&pipeline.inner, &raw, &r).map_err(fault)?;
        Ok(bias.map(|b| vector_out(py, &b)))
    }

    /// Readings taken in this window so far.
    #[getter]
    fn count(&self) -> u32 {
        self.inner.count()
    }
}

/// A wrench (6,) given in the base frame about the point ``at`` (3,) —
/// the environment's wrench on the robot — in the controllers' convention:
/// tool axes, about the tool frame's origin ``tool_origin`` (3,), with the
/// tool at ``base_from_tool`` (3, 3).
#[pyfunction]
pub fn wrench_from_base<'py>(
    py: Python<'py>,
    wrench: &Bound<'py, PyAny>,
    at: &Bound<'py, PyAny>,
    base_from_tool: &Bound<'py, PyAny>,
    tool_origin: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = vector::<6>(wrench, "wrench")?;
    let at = vector::<3>(at, "at")?;
    let r = rotation(base_from_tool, "base_from_tool")?;
    let o = vector::<3>(tool_origin, "tool_origin")?;
    Ok(vector_out(py, &from_base(&w, &at, &r, &o)))
}
