//! Python bindings of `asmc-core`: the extension module `asmc._core`.
//!
//! Bindings only — conversions, argument checks and errors. Every number
//! that crosses is float64; arrays are checked for shape and finiteness and
//! a bad one raises `ValueError` naming the argument. Controller faults
//! raise `asmc.ControlFault`; nothing here panics on user input.

mod arrays;
mod config;
mod recorder;

use asmc_core::admittance::Admittance as CoreAdmittance;
use asmc_core::asmc::{
    Asmc as CoreAsmc, Diagnostics as CoreDiagnostics, Fault, Input, Phase, Reference,
};
use asmc_core::hierarchy::pseudo_inverse as core_pinv;
use asmc_core::{Chain as CoreChain, Kinematics as CoreKinematics};
use nalgebra::{SMatrix, SVector, Vector6};
use numpy::{PyArray1, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

use arrays::{matrix_out, vector, vector_out};

/// Joints of the chains the bindings handle.
pub(crate) const N: usize = 7;

create_exception!(
    _core,
    AsmcError,
    PyException,
    "Base class of asmc's errors."
);
create_exception!(
    _core,
    ControlFault,
    AsmcError,
    "A controller tick produced no command; the caller must stop the arm."
);
create_exception!(
    _core,
    ChainError,
    AsmcError,
    "A kinematic chain could not be built from the URDF."
);

fn fault(f: Fault) -> PyErr {
    ControlFault::new_err(f.to_string())
}

/// `(position, rotation)` as numpy arrays.
type PoseArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// `(qdd, diagnostics)` of a tick.
type Tick<'py> = (Bound<'py, PyArray1<f64>>, Diagnostics);

/// Runs one controller tick on converted arguments.
fn tick<'py>(
    py: Python<'py>,
    input: Input<N>,
    step: impl FnOnce(&Input<N>) -> Result<asmc_core::asmc::Output<N>, Fault>,
) -> PyResult<Tick<'py>> {
    let out = step(&input).map_err(fault)?;
    Ok((
        vector_out(py, &out.qdd),
        Diagnostics {
            inner: out.diagnostics,
        },
    ))
}

/// A serial chain of 7 joints between two links of a URDF.
#[pyclass(module = "asmc._core", frozen)]
#[derive(Clone)]
pub struct Chain {
    inner: CoreChain<N>,
}

#[pymethods]
impl Chain {
    /// The chain from link `base` to link `tip` of the URDF file at `path`.
    #[staticmethod]
    fn from_urdf(path: &str, base: &str, tip: &str) -> PyResult<Self> {
        CoreChain::from_urdf_file(path, base, tip)
            .map(|inner| Self { inner })
            .map_err(|e| ChainError::new_err(e.to_string()))
    }

    /// The chain from link `base` to link `tip` of a URDF document.
    #[staticmethod]
    fn from_urdf_string(urdf: &str, base: &str, tip: &str) -> PyResult<Self> {
        CoreChain::from_urdf_str(urdf, base, tip)
            .map(|inner| Self { inner })
            .map_err(|e| ChainError::new_err(e.to_string()))
    }

    /// Number of moving joints.
    #[getter]
    fn dof(&self) -> usize {
        N
    }

    /// Names of the moving joints, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .joints()
            .iter()
            .map(|j| j.name.as_str().to_owned())
            .collect()
    }

    /// The base link (frame of every base-frame quantity).
    #[getter]
    fn base_link(&self) -> String {
        self.inner.base_link().as_str().to_owned()
    }

    /// The tip link (the tool frame).
    #[getter]
    fn tip_link(&self) -> String {
        self.inner.tip_link().as_str().to_owned()
    }

    /// Lower position limits, rad.
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.lower_limits())
    }

    /// Upper position limits, rad.
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.upper_limits())
    }

    /// Velocity limits, rad/s.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.velocity_limits())
    }

    /// Effort limits, N·m.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.effort_limits())
    }

    /// Tool position (3,) and rotation base ← tool (3, 3) at `q`.
    fn pose<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<PoseArrays<'py>> {
        let q = vector::<N>(q, "q")?;
        let p = self
            .inner
            .pose(&q)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok((
            vector_out(py, &p.position),
            matrix_out(py, p.rotation.matrix()),
        ))
    }

    /// Pose, Jacobians and J̇q̇ at `q` and `qd` (zeros if omitted).
    #[pyo3(signature = (q, qd = None))]
    fn kinematics(
        &self,
        q: &Bound<'_, PyAny>,
        qd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Kinematics> {
        let q = vector::<N>(q, "q")?;
        let qd = match qd {
            Some(v) => vector::<N>(v, "qd")?,
            None => SVector::zeros(),
        };
        self.inner
            .kinematics(&q, &qd)
            .map(|inner| Kinematics { inner })
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Chain({} -> {}, {N} joints)",
            self.inner.base_link(),
            self.inner.tip_link()
        )
    }
}

/// Kinematics of one state (see the Rust docs of `asmc_core::Kinematics`).
#[pyclass(module = "asmc._core", frozen)]
pub struct Kinematics {
    inner: CoreKinematics<N>,
}

#[pymethods]
impl Kinematics {
    /// Tool position, m, base frame (3,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.pose.position)
    }

    /// Rotation base ← tool (3, 3).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, self.inner.pose.rotation.matrix())
    }

    /// `[α β γ]` with R = Rx(α) Ry(β) Rz(γ), rad.
    #[getter]
    fn rpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.rpy)
    }

    /// The paper's `p = [x y z α β γ]`.
    #[getter]
    fn pose_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.pose_vector())
    }

    /// Base-frame geometric Jacobian (6, 7), rows `[v; ω]`.
    #[getter]
    fn jacobian_base<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, &self.inner.jacobian_base)
    }

    /// Tool-frame geometric Jacobian `Jn` (6, 7).
    #[getter]
    fn jacobian_tool<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, &self.inner.jacobian_tool)
    }

    /// `J̇₀ q̇` (6,).
    #[getter]
    fn jdot_qdot_base<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.jdot_qdot_base)
    }

    /// `J̇n q̇` (6,).
    #[getter]
    fn jdot_qdot_tool<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.jdot_qdot_tool)
    }

    /// Analytic Jacobian `J = L R Jn` (6, 7); ValueError at cos β ≈ 0.
    fn analytic_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.inner
            .analytic_jacobian()
            .map(|j| matrix_out(py, &j))
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

/// Moore–Penrose pseudoinverse of `a` (shape (m, 7) or (7, m), m ≤ 8) with
/// singular values ≤ `tolerance` (absolute) dropped; returns `(a_pinv, rank)`.
#[pyfunction]
#[pyo3(signature = (a, tolerance = 1e-9))] // asmc_core::hierarchy::DEFAULT_TOLERANCE
fn pseudo_inverse<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    tolerance: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, usize)> {
    let (rows, cols, data) = arrays::matrix_any(a, "a")?;
    let transposed = cols != N && rows == N;
    let (m, raw) = if transposed {
        (cols, arrays::transpose(rows, cols, &data))
    } else {
        (rows, data)
    };
    if (if transposed { rows } else { cols }) != N || m == 0 || m > 8 {
        return Err(PyValueError::new_err(format!(
            "a: expected shape (m, 7) or (7, m) with 1 <= m <= 8, got ({rows}, {cols})"
        )));
    }
    macro_rules! dispatch {
        ($($m:literal)*) => {
            match m {
                $($m => {
                    let am = SMatrix::<f64, $m, N>::from_row_slice(&raw);
                    let p = core_pinv(&am, tolerance).map_err(|e| PyValueError::new_err(e.to_string()))?;
                    let out = if transposed { matrix_out(py, &p.matrix.transpose()) } else { matrix_out(py, &p.matrix) };
                    Ok((out, p.rank))
                })*
                _ => unreachable_rows(m),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8)
}

fn unreachable_rows<T>(m: usize) -> PyResult<T> {
    Err(PyValueError::new_err(format!(
        "a: {m} rows are not supported"
    )))
}

/// The task-priority hierarchy (7)–(8) over 7 joints: `tasks` is a list of
/// `(A, b)` or `(A, b, active)` from the highest priority down, `A` of shape
/// (m, 7) with m ≤ 8, `b` of shape (m,), `active` m booleans (inactive rows
/// count as zero rows). Returns `(qdd, ranks)`.
#[pyfunction]
#[pyo3(signature = (tasks, tolerance = 1e-9))] // asmc_core::hierarchy::DEFAULT_TOLERANCE
fn solve_hierarchy<'py>(
    py: Python<'py>,
    tasks: Vec<Bound<'py, PyAny>>,
    tolerance: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Vec<usize>)> {
    let mut h = asmc_core::Hierarchy::<N>::new(tolerance)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mut ranks = Vec::with_capacity(tasks.len());
    for (level, task) in tasks.iter().enumerate() {
        let name = format!("tasks[{level}]");
        let parts: Vec<Bound<'py, PyAny>> = task.extract().map_err(|_| {
            PyValueError::new_err(format!("{name}: expected a tuple (A, b) or (A, b, active)"))
        })?;
        if parts.len() != 2 && parts.len() != 3 {
            return Err(PyValueError::new_err(format!(
                "{name}: expected 2 or 3 items, got {}",
                parts.len()
            )));
        }
        let (rows, cols, data) = arrays::matrix_any(&parts[0], &format!("{name}.A"))?;
        if cols != N || rows == 0 || rows > 8 {
            return Err(PyValueError::new_err(format!(
                "{name}.A: expected shape (m, 7), 1 <= m <= 8, got ({rows}, {cols})"
            )));
        }
        let mask = match parts.get(2) {
            Some(active) => {
                let active: Vec<bool> = active.extract().map_err(|_| {
                    PyValueError::new_err(format!("{name}.active: expected {rows} booleans"))
                })?;
                if active.len() != rows {
                    return Err(PyValueError::new_err(format!(
                        "{name}.active: expected {rows} booleans, got {}",
                        active.len()
                    )));
                }
                asmc_core::RowMask::from_bools(&active)
            }
            None => asmc_core::RowMask::ALL,
        };
        macro_rules! level {
            ($($m:literal)*) => {
                match rows {
                    $($m => {
                        let a = SMatrix::<f64, $m, N>::from_row_slice(&data);
                        let b = vector::<$m>(&parts[1], &format!("{name}.b"))?;
                        h.add_task(&a, &b, mask).map_err(|e| PyValueError::new_err(e.to_string()))?.rank
                    })*
                    _ => return unreachable_rows(rows),
                }
            };
        }
        ranks.push(level!(1 2 3 4 5 6 7 8));
    }
    Ok((vector_out(py, &h.solution()), ranks))
}

/// `Jn + je S ∘ |Jn|`, eq. (45), for a (6, 7) Jacobian.
#[pyfunction]
fn with_jacobian_error<'py>(
    py: Python<'py>,
    jn: &Bound<'py, PyAny>,
    je: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let jn = arrays::matrix::<6, N>(jn, "jn")?;
    if !je.is_finite() {
        return Err(PyValueError::new_err(format!(
            "je: must be finite, not {je}"
        )));
    }
    Ok(matrix_out(
        py,
        &asmc_core::jacobian_error::with_jacobian_error(&jn, je),
    ))
}

/// What a controller tick computed besides `q̈c` (arrays built on access).
#[pyclass(module = "asmc._core", frozen)]
pub struct Diagnostics {
    inner: CoreDiagnostics<N>,
}

#[pymethods]
impl Diagnostics {
    /// `"approach"` or `"contact"`.
    #[getter]
    fn phase(&self) -> &'static str {
        match self.inner.phase {
            Phase::Approach => "approach",
            Phase::Contact => "contact",
        }
    }
    /// σ of the level-1 rows (z, α, β, x, y), N and N·m.
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.sigma)
    }
    /// φ = σ + K σ̇ of the level-1 rows.
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.phi)
    }
    /// Which level-1 rows were in use (5 booleans).
    #[getter]
    fn active(&self) -> Vec<bool> {
        (0..5).map(|i| self.inner.active.contains(i)).collect()
    }
    /// Weights W̄ after this tick.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.weights)
    }
    /// Effective switching gains W̄ u⁺.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.gains)
    }
    /// Chattering band per unit stiffness, Ts u⁺ W̄ (eq. 20).
    #[getter]
    fn band_per_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.band_per_stiffness)
    }
    /// Rank of the level-1 rows.
    #[getter]
    fn rank_level1(&self) -> usize {
        self.inner.rank_level1
    }
    /// Level-1 residual (5,).
    #[getter]
    fn residual_level1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.residual_level1)
    }
    /// Level-2 residual (6,).
    #[getter]
    fn residual_level2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.residual_level2)
    }
    /// Level-3 residual (7,).
    #[getter]
    fn residual_level3<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.residual_level3)
    }
    /// Each level's term of q̈c (3, 7).
    #[getter]
    fn contributions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let c = &self.inner.contributions;
        matrix_out(
            py,
            &SMatrix::<f64, 3, N>::from_rows(&[
                c[0].transpose(),
                c[1].transpose(),
                c[2].transpose(),
            ]),
        )
    }
    /// Measured pose p (6,).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.pose)
    }
    /// Pose error fed to level 2 (6,).
    #[getter]
    fn pose_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.pose_error)
    }
}

fn input(
    q: &Bound<'_, PyAny>,
    qd: &Bound<'_, PyAny>,
    wrench: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    reference_velocity: Option<&Bound<'_, PyAny>>,
    reference_acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<Input<N>> {
    let q = vector::<N>(q, "q")?;
    let qd = vector::<N>(qd, "qd")?;
    let wrench = vector::<6>(wrench, "wrench")?;
    let pose: Vector6<f64> = vector::<6>(reference, "reference")?;
    let reference = match (reference_velocity, reference_acceleration) {
        (None, None) => Reference::Pose(pose),
        (Some(v), Some(a)) => Reference::Trajectory {
            pose,
            velocity: vector::<6>(v, "reference_velocity")?,
            acceleration: vector::<6>(a, "reference_acceleration")?,
        },
        _ => {
            return Err(PyValueError::new_err(
                "reference_velocity and reference_acceleration: give both or neither",
            ));
        }
    };
    Ok(Input {
        q,
        qd,
        wrench,
        reference,
    })
}

/// A controller class: construction from a chain and a config, `step`,
/// `reset`, and any extra methods.
macro_rules! controller_class {
    ($(#[$doc:meta])* $name:ident, $core:ty, $config:ty, { $($extra:tt)* }) => {
        $(#[$doc])*
        #[pyclass(module = "asmc._core")]
        pub struct $name {
            inner: $core,
        }

        #[pymethods]
        impl $name {
            #[new]
            fn new(chain: &Chain, config: &$config) -> PyResult<Self> {
                <$core>::new(chain.inner.clone(), config.inner)
                    .map(|inner| Self { inner })
                    .map_err(|e| PyValueError::new_err(e.to_string()))
            }

            /// One tick: returns `(qdd, diagnostics)`; raises ControlFault
            /// (stop the arm) or ValueError (bad argument).
            #[pyo3(signature = (q, qd, wrench, reference, reference_velocity = None, reference_acceleration = None))]
            #[allow(clippy::too_many_arguments)] // the Python signature
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                q: &Bound<'py, PyAny>,
                qd: &Bound<'py, PyAny>,
                wrench: &Bound<'py, PyAny>,
                reference: &Bound<'py, PyAny>,
                reference_velocity: Option<&Bound<'py, PyAny>>,
                reference_acceleration: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Tick<'py>> {
                let input = input(q, qd, wrench, reference, reference_velocity, reference_acceleration)?;
                tick(py, input, |i| self.inner.step(i))
            }

            /// Start over (histories; the ASMC also resets weights and phase).
            fn reset(&mut self) {
                self.inner.reset();
            }

            $($extra)*
        }
    };
}

controller_class!(
    /// The ASMC controller (paper §3–4) for a 7-joint chain.
    Asmc, CoreAsmc<N>, config::AsmcConfig, {
        /// `"approach"` or `"contact"`.
        #[getter]
        fn phase(&self) -> &'static str {
            match self.inner.phase() {
                Phase::Approach => "approach",
                Phase::Contact => "contact",
            }
        }

        /// A copy of the configuration.
        #[getter]
        fn config(&self) -> config::AsmcConfig {
            config::AsmcConfig { inner: *self.inner.config() }
        }
    }
);

controller_class!(
    /// The admittance baseline (paper §5) for a 7-joint chain.
    Admittance, CoreAdmittance<N>, config::AdmittanceConfig, {}
);

/// The extension module `asmc._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AsmcError", py.get_type::<AsmcError>())?;
    m.add("ControlFault", py.get_type::<ControlFault>())?;
    m.add("ChainError", py.get_type::<ChainError>())?;
    m.add_class::<Chain>()?;
    m.add_class::<Kinematics>()?;
    m.add_class::<Diagnostics>()?;
    m.add_class::<Asmc>()?;
    m.add_class::<Admittance>()?;
    m.add_class::<config::AsmcConfig>()?;
    m.add_class::<config::AdmittanceConfig>()?;
    m.add_class::<recorder::Recorder>()?;
    m.add_function(wrap_pyfunction!(pseudo_inverse, m)?)?;
    m.add_function(wrap_pyfunction!(with_jacobian_error, m)?)?;
    m.add_function(wrap_pyfunction!(solve_hierarchy, m)?)?;
    Ok(())
}
