//! `asmc.Chain` and `asmc.Kinematics`: a serial chain of 6 or 7 joints read
//! from a URDF, and its kinematics at one state (eqs. 1–4).

use asmc_core::{Chain as CoreChain, ChainError as CoreChainError, Kinematics as CoreKinematics};
use nalgebra::SVector;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::ChainError;
use crate::arrays::{matrix_out, vector, vector_out};
use crate::dof::{DOFS, by_count, by_dof, each};

by_dof!(
    /// A chain of any supported joint count.
    #[derive(Clone)]
    pub enum AnyChain = CoreChain
);

by_dof!(
    /// Kinematics of a chain of any supported joint count.
    pub enum AnyKinematics = CoreKinematics
);

/// `(position, rotation)` as numpy arrays.
type PoseArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

fn chain_error(e: CoreChainError) -> PyErr {
    ChainError::new_err(e.to_string())
}

/// The chain with as many joints as the path from `base` to `tip` has
/// moving joints: `$build`, an expression of `N`, is built once at a probe
/// count (its error tells the path's count), then at that count.
macro_rules! load {
    ($base:expr, $tip:expr, $build:expr) => {{
        let found = {
            const N: usize = 1; // a probe: no arm has one joint
            match $build {
                Ok(_) => N,
                Err(CoreChainError::JointCount { found, .. }) => found,
                Err(e) => return Err(chain_error(e)),
            }
        };
        by_count!(
            found,
            $build.map(AnyChain::from).map_err(chain_error),
            Err(ChainError::new_err(format!(
                "the path from {:?} to {:?} has {found} moving joints; asmc's Python chains have {DOFS}",
                $base, $tip
            )))
        )
    }};
}

/// A serial chain of 6 or 7 joints (its `dof`) between two links of a URDF:
/// the joint count is that of the moving joints on the path.
///
/// Frames: every base-frame quantity is in the frame of `base_link`; the
/// tool frame is that of `tip_link`, its z axis out of the tool (into the
/// surface when pressing). Units: m, rad, s. Raises ``ChainError`` on a
/// URDF it cannot use (a missing link, a branch, a floating joint, a joint
/// count other than 6 or 7).
#[pyclass(module = "asmc._core", frozen)]
#[derive(Clone)]
pub struct Chain {
    pub(crate) inner: AnyChain,
}

#[pymethods]
impl Chain {
    /// The chain from link ``base`` to link ``tip`` of the URDF file at
    /// ``path`` (joint origins, axes and limits as the URDF gives them).
    #[staticmethod]
    fn from_urdf(path: &str, base: &str, tip: &str) -> PyResult<Self> {
        load!(base, tip, CoreChain::<N>::from_urdf_file(path, base, tip))
            .map(|inner| Self { inner })
    }

    /// The chain from link ``base`` to link ``tip`` of a URDF document
    /// given as a string.
    #[staticmethod]
    fn from_urdf_string(urdf: &str, base: &str, tip: &str) -> PyResult<Self> {
        load!(base, tip, CoreChain::<N>::from_urdf_str(urdf, base, tip)).map(|inner| Self { inner })
    }

    /// Number of moving joints, n (6 or 7): the length of every joint
    /// vector this chain takes or gives.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Names of the moving joints, base to tip (n strings).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        each!(&self.inner, AnyChain, c => c.joints().iter().map(|j| j.name.as_str().to_owned()).collect())
    }

    /// The base link: the frame of every base-frame quantity.
    #[getter]
    fn base_link(&self) -> String {
        each!(&self.inner, AnyChain, c => c.base_link().as_str().to_owned())
    }

    /// The tip link: the tool frame, z out of the tool.
    #[getter]
    fn tip_link(&self) -> String {
        each!(&self.inner, AnyChain, c => c.tip_link().as_str().to_owned())
    }

    /// Lower position limits from the URDF, rad, shape (n,).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyChain, c => vector_out(py, &c.lower_limits()))
    }

    /// Upper position limits from the URDF, rad, shape (n,).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyChain, c => vector_out(py, &c.upper_limits()))
    }

    /// Velocity limits from the URDF, rad/s, shape (n,).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyChain, c => vector_out(py, &c.velocity_limits()))
    }

    /// Effort limits from the URDF, N·m, shape (n,).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyChain, c => vector_out(py, &c.effort_limits()))
    }

    /// Tool position (3,), m, in the base frame, and rotation base ← tool
    /// (3, 3) (its columns are the tool axes in the base frame) at joint
    /// positions ``q`` (n,), rad: the forward kinematics of eq. (1).
    fn pose<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<PoseArrays<'py>> {
        each!(&self.inner, AnyChain, c => {
            let q = vector::<N>(q, "q")?;
            let p = c.pose(&q).map_err(|e| PyValueError::new_err(e.to_string()))?;
            Ok((vector_out(py, &p.position), matrix_out(py, p.rotation.matrix())))
        })
    }

    /// Pose, Jacobians and J̇q̇ (eqs. 1–4) at joint positions ``q`` (n,),
    /// rad, and velocities ``qd`` (n,), rad/s (zeros if omitted).
    #[pyo3(signature = (q, qd = None))]
    fn kinematics(
        &self,
        q: &Bound<'_, PyAny>,
        qd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Kinematics> {
        each!(&self.inner, AnyChain, c => {
            let q = vector::<N>(q, "q")?;
            let qd = match qd {
                Some(v) => vector::<N>(v, "qd")?,
                None => SVector::zeros(),
            };
            c.kinematics(&q, &qd)
                .map(|k| Kinematics { inner: k.into() })
                .map_err(|e| PyValueError::new_err(e.to_string()))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Chain({} -> {}, {} joints)",
            self.base_link(),
            self.tip_link(),
            self.dof()
        )
    }
}

/// Kinematics of a chain at one state (``Chain.kinematics``), n its joint
/// count. Twists and Jacobian rows are ``[v; ω]``: linear velocity of the
/// tool frame's origin (m/s), then angular velocity (rad/s).
#[pyclass(module = "asmc._core", frozen)]
pub struct Kinematics {
    inner: AnyKinematics,
}

#[pymethods]
impl Kinematics {
    /// Tool position, m, in the base frame, shape (3,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyKinematics, k => vector_out(py, &k.pose.position))
    }

    /// Rotation base ← tool, shape (3, 3): its columns are the tool axes in
    /// the base frame.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyKinematics, k => matrix_out(py, k.pose.rotation.matrix()))
    }

    /// Tool orientation ``[α β γ]``, rad, shape (3,), with
    /// R = Rx(α) Ry(β) Rz(γ) (the paper's angles, eq. 4; not URDF's
    /// ``rpy`` order).
    #[getter]
    fn rpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyKinematics, k => vector_out(py, &k.rpy))
    }

    /// The paper's pose ``p = [x y z α β γ]``, m and rad, shape (6,): the
    /// form of a controller's ``reference``.
    #[getter]
    fn pose_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyKinematics, k => vector_out(py, &k.pose_vector()))
    }

    /// Geometric Jacobian J₀ in base axes, shape (6, n), rows ``[v; ω]``:
    /// m/s and rad/s per rad/s of joint rate.
    #[getter]
    fn jacobian_base<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyKinematics, k => matrix_out(py, &k.jacobian_base))
    }

    /// Geometric Jacobian Jn in tool axes, shape (6, n), rows ``[v; ω]``:
    /// m/s and rad/s per rad/s of joint rate (eq. 4).
    #[getter]
    fn jacobian_tool<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyKinematics, k => matrix_out(py, &k.jacobian_tool))
    }

    /// J̇₀ q̇ in base axes, m/s² and rad/s², shape (6,): the twist
    /// acceleration at q̈ = 0.
    #[getter]
    fn jdot_qdot_base<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyKinematics, k => vector_out(py, &k.jdot_qdot_base))
    }

    /// J̇n q̇ in tool axes, m/s² and rad/s², shape (6,) (the J̇ q̇ of eq. 3
    /// in tool axes).
    #[getter]
    fn jdot_qdot_tool<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyKinematics, k => vector_out(py, &k.jdot_qdot_tool))
    }

    /// Analytic Jacobian J = L R Jn (eq. 4), shape (6, n): maps q̇ (rad/s)
    /// to ṗ (m/s, rad/s).
    /// Raises ValueError where cos β ≈ 0 (the angles' singularity).
    fn analytic_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        each!(&self.inner, AnyKinematics, k => k
            .analytic_jacobian()
            .map(|j| matrix_out(py, &j))
            .map_err(|e| PyValueError::new_err(e.to_string())))
    }
}
