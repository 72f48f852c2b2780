//! The simple plant of the controller tests: a chain (the Sawyer's, or any
//! other) as a double integrator (`q̈ = q̈c`, semi-implicit Euler at the control period) with
//! its tool on a linear spring surface, and optionally a spring wall.

use asmc_core::asmc::{Fault, Input, Output, Phase};
use asmc_core::{Chain, Kinematics};
use nalgebra::{SVector, Vector3, Vector6};

/// Normal stiffness of the surface, N/m (the prototype measured 8.6 kN/m).
pub const SURFACE_STIFFNESS: f64 = 8600.0;
/// Tilt stiffness of the surface, N·m/rad (27 N·m/rad measured at 15 N).
pub const TILT_STIFFNESS: f64 = 27.0;

/// The wrench of a plane surface (upward normal, at `height` in the base
/// frame) on the tool, in tool axes: normal force `stiffness · depth`, a
/// torque turning the tool axis back to the normal, no friction.
pub fn surface_wrench<const N: usize>(
    k: &Kinematics<N>,
    height: f64,
    stiffness: f64,
    k_rot: f64,
) -> Vector6<f64> {
    let r = k.pose.rotation.matrix();
    let depth = height - k.pose.position.z;
    if depth <= 0.0 {
        return Vector6::zeros();
    }
    let force = Vector3::new(0.0, 0.0, stiffness * depth);
    let z_t = r.column(2).into_owned();
    let torque = z_t.cross(&Vector3::new(0.0, 0.0, -1.0)) * k_rot;
    let (f, t) = (r.transpose() * force, r.transpose() * torque);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// A reference as a function of time and the initial pose.
pub type ReferenceFn = Box<dyn Fn(f64, &Vector6<f64>) -> Vector6<f64>>;

/// A time-varying scene.
pub struct Scene {
    /// Surface height relative to the tool at the start, m (> 0: the tool
    /// starts pressed in).
    pub height_offset: f64,
    /// Normal stiffness over time, N/m.
    pub stiffness: Box<dyn Fn(f64) -> f64>,
    /// A wall at `x = x₀ + offset` (base frame, m) pushing towards −x, with
    /// its stiffness (N/m).
    pub wall: Option<(f64, f64)>,
    /// The reference over time.
    pub reference: ReferenceFn,
}

impl Scene {
    /// The tool `height_offset` into the surface, reference held.
    pub fn resting(height_offset: f64) -> Self {
        Self {
            height_offset,
            stiffness: Box::new(|_| SURFACE_STIFFNESS),
            wall: None,
            reference: Box::new(|_, p0| *p0),
        }
    }
}

/// What a run recorded, one entry per tick.
#[derive(Default)]
pub struct Trace {
    pub t: Vec<f64>,
    pub wrench: Vec<Vector6<f64>>,
    pub x_error: Vec<f64>,
    pub weights: Vec<SVector<f64, 5>>,
    pub phases: Vec<Phase>,
}

impl Trace {
    /// Index of the first tick at or after `t`.
    pub fn at(&self, t: f64) -> usize {
        self.t.iter().position(|&x| x >= t).unwrap_or(self.t.len())
    }
}

/// Runs `step` (a controller's tick) on the plant from `q0` at rest.
pub fn simulate<const N: usize>(
    chain: &Chain<N>,
    q0: SVector<f64, N>,
    ts: f64,
    seconds: f64,
    scene: &Scene,
    mut step: impl FnMut(&Input<N>) -> Result<Output<N>, Fault>,
) -> Trace {
    let (mut q, mut qd) = (q0, SVector::<f64, N>::zeros());
    let k0 = chain.kinematics(&q, &qd).expect("kinematics");
    let p0 = k0.pose_vector();
    let height = k0.pose.position.z + scene.height_offset;
    let x0 = k0.pose.position.x;
    let mut tr = Trace::default();
    for i in 0..(seconds / ts).round() as usize {
        let t = i as f64 * ts;
        let k = chain.kinematics(&q, &qd).expect("kinematics");
        let mut w = surface_wrench(&k, height, (scene.stiffness)(t), TILT_STIFFNESS);
        if let Some((offset, k_wall)) = scene.wall {
            let depth = k.pose.position.x - (x0 + offset);
            if depth > 0.0 {
                let f =
                    k.pose.rotation.matrix().transpose() * Vector3::new(-k_wall * depth, 0.0, 0.0);
                for a in 0..3 {
                    w[a] += f[a];
                }
            }
        }
        let r = (scene.reference)(t, &p0);
        let o = step(&Input::new(q, qd, w, r)).unwrap_or_else(|e| panic!("t = {t:.2} s: {e}"));
        qd += o.qdd * ts;
        q += qd * ts;
        tr.t.push(t);
        tr.wrench.push(w);
        tr.x_error.push(r[0] - k.pose.position.x);
        tr.weights.push(o.diagnostics.weights);
        tr.phases.push(o.diagnostics.phase);
    }
    tr
}

pub fn mean(x: impl IntoIterator<Item = f64>) -> f64 {
    let (s, n) = x
        .into_iter()
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    s / n as f64
}
