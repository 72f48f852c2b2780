//! `DiagnosticsTable`: a run's diagnostics kept tick by tick in buffers
//! of a fixed capacity, read back as columns at the end — one call a tick
//! instead of one array made and copied for each field.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use asmc_core::tick::Phase;

use crate::controller::{AnyDiagnostics, Diagnostics};
use crate::dof::each;

/// The columns and their widths, in the order :meth:`columns` gives them.
const COLUMNS: [(&str, usize); 7] = [
    ("wrench", 6),
    ("pose", 6),
    ("weights", 5),
    ("gains", 5),
    ("sigma", 5),
    ("phi", 5),
    ("active_work", 4),
];

/// A run's :class:`Diagnostics` kept tick by tick, for its traces.
/// ``push(d)`` copies a tick's wrench, pose, weights, gains, σ, φ,
/// active rows, contact phase and active work into buffers made once for
/// ``capacity`` ticks (no allocation a tick); ``columns()`` gives them
/// back as arrays of ``len(table)`` rows. The same values as the
/// ``Diagnostics`` getters, bit for bit.
///
/// >>> import asmc, numpy as np
/// >>> from asmc.sim import arms
/// >>> chain = arms.load("sawyer").chain()
/// >>> cfg = asmc.AsmcConfig.sawyer()
/// >>> cfg["approach.enabled"] = False
/// >>> ctl = asmc.Asmc(chain, cfg)
/// >>> q = np.array(cfg["posture.q0"])
/// >>> p = chain.kinematics(q).pose_vector
/// >>> table = asmc.DiagnosticsTable(100)
/// >>> for k in range(3):
/// ...     qdd, d = ctl.step(q, np.zeros(7), np.array([0.0, 0.0, -14.0 - k, 0.0, 0.0, 0.0]), p)
/// ...     table.push(d)
/// >>> cols = table.columns()
/// >>> len(table), cols["wrench"].shape, cols["active"].shape, bool(cols["contact"].all())
/// (3, (3, 6), (3, 5), True)
#[pyclass(module = "asmc._core")]
pub struct DiagnosticsTable {
    capacity: usize,
    len: usize,
    /// Each of `COLUMNS`' buffers, `capacity × width`, row-major.
    values: [Vec<f64>; COLUMNS.len()],
    active: Vec<bool>,
    contact: Vec<bool>,
}

#[pymethods]
impl DiagnosticsTable {
    #[new]
    fn new(capacity: usize) -> PyResult<Self> {
        if capacity == 0 {
            return Err(PyValueError::new_err(
                "capacity: expected at least one tick, got 0",
            ));
        }
        Ok(Self {
            capacity,
            len: 0,
            values: COLUMNS.map(|(_, width)| Vec::with_capacity(capacity * width)),
            active: Vec::with_capacity(capacity * 5),
            contact: Vec::with_capacity(capacity),
        })
    }

    /// Append one tick's diagnostics (IndexError once ``capacity`` ticks
    /// are in).
    fn push(&mut self, d: PyRef<'_, Diagnostics>) -> PyResult<()> {
        if self.len == self.capacity {
            return Err(PyIndexError::new_err(format!(
                "DiagnosticsTable.push: full ({} ticks, its capacity)",
                self.capacity
            )));
        }
        each!(&d.inner, AnyDiagnostics, t => {
            let g = &t.output.diagnostics;
            let [wrench, pose, weights, gains, sigma, phi, work] = &mut self.values;
            wrench.extend_from_slice(t.input.wrench.as_slice());
            pose.extend_from_slice(g.pose.as_slice());
            weights.extend_from_slice(g.weights.as_slice());
            gains.extend_from_slice(g.gains.as_slice());
            sigma.extend_from_slice(g.sigma.as_slice());
            phi.extend_from_slice(g.phi.as_slice());
            work.extend_from_slice(&g.active_work);
            self.active.extend((0..5).map(|i| g.active.contains(i)));
            self.contact.push(matches!(g.phase, Phase::Contact));
        });
        self.len += 1;
        Ok(())
    }

    fn __len__(&self) -> usize {
        self.len
    }

    /// The ticks pushed so far as arrays (copies), ``len(table)`` rows
    /// each: ``wrench`` (6), ``pose`` (6), ``weights``, ``gains``,
    /// ``sigma``, ``phi`` (5: z α β x y), ``active_work`` (4), ``active``
    /// (5 booleans) and ``contact`` (one boolean a tick: the phase was
    /// ``"contact"``).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for ((name, width), values) in COLUMNS.iter().zip(&self.values) {
            out.set_item(
                name,
                PyArray1::from_slice(py, values).reshape([self.len, *width])?,
            )?;
        }
        out.set_item(
            "active",
            PyArray1::from_slice(py, &self.active).reshape([self.len, 5])?,
        )?;
        out.set_item("contact", PyArray1::from_slice(py, &self.contact))?;
        Ok(out)
    }
}
