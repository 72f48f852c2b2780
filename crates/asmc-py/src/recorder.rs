//! `asmc.Recorder`: the MCAP recorder of `asmc-mcap` for Python runs.

use std::collections::BTreeMap;

use asmc_mcap::{BackgroundRecorder, Level, SceneBox, Tick};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

use crate::AsmcError;
use crate::arrays::vector;
use crate::chain::{AnyChain, Chain};
use crate::controller::{AnyDiagnostics, Diagnostics};
use crate::dof::{DOFS, by_count, by_dof, each, each_pair};

by_dof!(
    /// A recorder of ticks of any supported joint count.
    enum AnyRecorder = BackgroundRecorder
);

/// The calls that do not depend on the joint count.
impl AnyRecorder {
    fn create(
        dof: usize,
        path: &str,
        metadata: &BTreeMap<String, String>,
        chain: Option<&AnyChain>,
    ) -> PyResult<Self> {
        if let Some(c) = chain.filter(|c| c.dof() != dof) {
            return Err(PyValueError::new_err(format!(
                "dof: {dof} joints, but the chain has {}",
                c.dof()
            )));
        }
        let r = by_count!(
            dof,
            {
                let chain = match chain {
                    Some(c) => Some(
                        <&asmc_core::Chain<N>>::try_from(c)
                            .map_err(|found| {
                                PyValueError::new_err(format!(
                                    "dof: {dof} joints, but the chain has {found}"
                                ))
                            })?
                            .clone(),
                    ),
                    None => None,
                };
                BackgroundRecorder::<N>::create(path, metadata, chain, QUEUE).map(Self::from)
            },
            return Err(PyValueError::new_err(format!(
                "dof: {DOFS} joints, not {dof}"
            )))
        );
        r.map_err(io)
    }
    fn record_scene(&mut self, time: f64, boxes: Vec<SceneBox>) -> asmc_mcap::Result<()> {
        each!(self, AnyRecorder, r => r.record_scene(time, boxes))
    }
    fn record_targets(
        &mut self,
        time: f64,
        fz_ref: f64,
        fx_max: f64,
        fy_max: f64,
    ) -> asmc_mcap::Result<()> {
        each!(self, AnyRecorder, r => r.record_targets(time, fz_ref, fx_max, fy_max))
    }
    fn record_raw_wrench(
        &mut self,
        time: f64,
        w: &nalgebra::Vector6<f64>,
    ) -> asmc_mcap::Result<()> {
        each!(self, AnyRecorder, r => r.record_raw_wrench(time, w))
    }
    fn log(&mut self, time: f64, level: Level, message: &str) -> asmc_mcap::Result<()> {
        each!(self, AnyRecorder, r => r.log(time, level, message))
    }
    fn flush_interval(&mut self, seconds: f64) -> asmc_mcap::Result<()> {
        each!(self, AnyRecorder, r => r.flush_interval(seconds))
    }
    fn finish(self) -> asmc_mcap::Result<()> {
        each!(self, AnyRecorder, r => r.finish())
    }
}

fn io(e: asmc_mcap::McapError) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// A scene box from Python: `(id, position, rotation, size, rgba)`.
type PyBox<'py> = (
    String,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    [f64; 4],
);

/// Records a run to an MCAP file that Foxglove opens (topics in the Rust
/// docs of `asmc-mcap`); chunks are closed every second of log time, so a
/// killed run still leaves a readable file. Encoding, compression and I/O
/// run on a writer thread (`asmc_mcap::BackgroundRecorder`): a call only
/// copies its data into a queue. Use as a context manager.
#[pyclass(module = "asmc._core")]
pub struct Recorder {
    inner: Option<AnyRecorder>,
}

/// Batches (of `asmc_mcap::BackgroundRecorder` size) the writer may fall
/// behind by before a call waits for it.
const QUEUE: usize = 16;

impl Recorder {
    fn open(&mut self) -> PyResult<&mut AnyRecorder> {
        self.inner
            .as_mut()
            .ok_or_else(|| AsmcError::new_err("the recorder is closed"))
    }
}

#[pymethods]
impl Recorder {
    /// A new file at ``path``; ``metadata`` (str → str) goes into the
    /// ``run`` metadata record; with a ``chain``, every tick also records
    /// ``/tf``. The ticks recorded have ``dof`` joints: the chain's, else 7
    /// (the Sawyer's).
    #[new]
    #[pyo3(signature = (path, metadata = None, chain = None, dof = None))]
    fn new(
        path: &str,
        metadata: Option<BTreeMap<String, String>>,
        chain: Option<&Chain>,
        dof: Option<usize>,
    ) -> PyResult<Self> {
        let chain = chain.map(|c| &c.inner);
        let dof = dof.or(chain.map(AnyChain::dof)).unwrap_or(7);
        let inner = AnyRecorder::create(dof, path, &metadata.unwrap_or_default(), chain)?;
        Ok(Self { inner: Some(inner) })
    }

    /// Joint count n of the ticks it records.
    #[getter]
    fn dof(&self) -> PyResult<usize> {
        self.inner
            .as_ref()
            .map(AnyRecorder::dof)
            .ok_or_else(|| AsmcError::new_err("the recorder is closed"))
    }

    /// Record one tick at ``time`` (s of robot or simulation time, ≥ 0):
    /// what ``diagnostics`` (the second result of that tick's ``step``)
    /// holds — the joint state, wrench and reference the controller read,
    /// its q̈c and what it computed — and the joint velocity command sent,
    /// ``qd_command`` (n,) rad/s (e.g. ``VelocityCommand.update``'s). The
    /// tick crosses into Rust once, in ``step``.
    fn record(
        &mut self,
        time: f64,
        diagnostics: &Diagnostics,
        qd_command: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        if !time.is_finite() || time < 0.0 {
            return Err(PyValueError::new_err(format!(
                "time: must be finite and >= 0, not {time}"
            )));
        }
        let rec = self.open()?;
        each_pair!(rec, AnyRecorder, r, &diagnostics.inner, AnyDiagnostics, t => {
            let qd_command = vector::<N>(qd_command, "qd_command")?;
            let reference = t.input.reference.pose();
            r.record(&Tick {
                time,
                q: &t.input.q,
                qd: &t.input.qd,
                qdd: &t.output.qdd,
                qd_command: &qd_command,
                wrench: &t.input.wrench,
                reference: &reference,
                diagnostics: &t.output.diagnostics,
            })
            .map_err(io)
        }, |recorded, given| Err(PyValueError::new_err(format!(
            "diagnostics: of a {given}-joint controller, but the recorder records {recorded} joints"
        ))))
    }

    /// ``/scene`` at ``time`` (s): boxes as ``(id, position (3,) m,
    /// rotation (3, 3), size (3,) m (full edge lengths), rgba (4 floats in
    /// 0–1))`` in the base frame.
    fn scene(&mut self, time: f64, boxes: Vec<PyBox<'_>>) -> PyResult<()> {
        let mut list = Vec::with_capacity(boxes.len());
        for (id, position, rotation, size, color) in &boxes {
            let rotation = crate::arrays::matrix::<3, 3>(rotation, "rotation")?;
            list.push(SceneBox {
                id: id.clone(),
                position: vector::<3>(position, "position")?,
                rotation: nalgebra::Rotation3::from_matrix(&rotation),
                size: vector::<3>(size, "size")?,
                color: *color,
            });
        }
        self.open()?.record_scene(time, list).map_err(io)
    }

    /// ``/asmc/targets`` at ``time`` (s): ``Fz,ref`` and the lateral limits
    /// (N) the run holds the wrench to (also ``fx_min = −fx_max``,
    /// ``fy_min = −fy_max``), for plots beside ``/wrench``.
    fn targets(&mut self, time: f64, fz_ref: f64, fx_max: f64, fy_max: f64) -> PyResult<()> {
        self.open()?
            .record_targets(time, fz_ref, fx_max, fy_max)
            .map_err(io)
    }

    /// ``/ft_sensor/raw`` at ``time`` (s): a raw wrench reading (6,), N and
    /// N·m, in the sensor's convention.
    fn raw_wrench(&mut self, time: f64, wrench: &Bound<'_, PyAny>) -> PyResult<()> {
        let w = vector::<6>(wrench, "wrench")?;
        self.open()?.record_raw_wrench(time, &w).map_err(io)
    }

    /// ``/ft_sensor/raw`` for several readings at once: row ``i`` of
    /// ``wrenches`` (k, 6) at ``time + i dt`` (s), e.g. every physics step
    /// of one tick.
    fn raw_wrenches(&mut self, time: f64, dt: f64, wrenches: &Bound<'_, PyAny>) -> PyResult<()> {
        if !(time.is_finite() && dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "time and dt: finite, dt > 0, not {time} and {dt}"
            )));
        }
        let (rows, cols, data) = crate::arrays::matrix_any(wrenches, "wrenches")?;
        if cols != 6 {
            return Err(PyValueError::new_err(format!(
                "wrenches: expected shape (k, 6), got ({rows}, {cols})"
            )));
        }
        let rec = self.open()?;
        for (i, w) in data.chunks_exact(6).enumerate() {
            rec.record_raw_wrench(time + i as f64 * dt, &nalgebra::Vector6::from_row_slice(w))
                .map_err(io)?;
        }
        Ok(())
    }

    /// A ``/log`` message at ``time`` (s); ``level`` is "debug", "info",
    /// "warning" or "error".
    fn log(&mut self, time: f64, level: &str, message: &str) -> PyResult<()> {
        let level = match level {
            "debug" => Level::Debug,
            "info" => Level::Info,
            "warning" => Level::Warning,
            "error" => Level::Error,
            other => {
                return Err(PyValueError::new_err(format!(
                    "level: debug, info, warning or error, not {other:?}"
                )));
            }
        };
        self.open()?.log(time, level, message).map_err(io)
    }

    /// Close a chunk at least every ``seconds`` of log time (default 1 s):
    /// what a killed run can lose.
    fn set_flush_interval(&mut self, seconds: f64) -> PyResult<()> {
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(PyValueError::new_err(format!(
                "seconds: must be finite and > 0, not {seconds}"
            )));
        }
        self.open()?.flush_interval(seconds).map_err(io)
    }

    /// Write the summary and close the file (again: no-op).
    fn close(&mut self) -> PyResult<()> {
        match self.inner.take() {
            Some(r) => r.finish().map_err(io),
            None => Ok(()),
        }
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.close()?;
        Ok(false)
    }
}
