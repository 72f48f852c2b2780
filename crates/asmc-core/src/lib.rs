//! # asmc-core
//!
//! Adaptive sliding-mode force control (ASMC) of a redundant arm pressing a
//! tool on a surface, after the paper "hybrid position/force control of
//! robots for surface contact conditioning": level 1 holds the contact force
//! and tool orientation with sliding-mode constraints, level 2 tracks a path,
//! level 3 keeps a home posture, resolved by a task-priority hierarchy. A
//! classical admittance controller is the baseline.
//!
//! This crate is the allocation-free core for Rust robot drivers and for the
//! Python package `asmc`. It is `no_std` without its default `std` feature
//! (which adds URDF loading).
//!
//! Modules are named after the paper's concepts; equation numbers in the docs
//! are the paper's.
//!
//! - [`kinematics`]: [`Chain`], tool pose, Jacobians, `J̇ q̇` (eqs. 1–4).
//! - [`hierarchy`]: the task-priority solver [`Hierarchy`] and the
//!   pseudoinverse (eqs. 6–8).
//! - [`asmc`]: the ASMC controller [`asmc::Asmc`] (§3–4).
//! - [`admittance`]: the admittance baseline [`admittance::Admittance`]
//!   (§5, eqs. 39–44).
//! - [`constraints`]: level 1, the contact constraints and their rows
//!   (eqs. 18–19, 27–34).
//! - [`gains`]: adaptive switching gains (eqs. 21–22).
//! - [`jacobian_error`]: the Jacobian error of the robustness experiment
//!   (eq. 45).
//! - [`Controller`]: the tick contract both controllers implement, with
//!   its types in [`tick`] ([`tick::Input`], [`tick::Output`],
//!   [`tick::Diagnostics`]).
//! - [`safety`]: the input checks both controllers run, [`safety::Fault`]
//!   lists what stops a tick, [`safety::Safety`] sets the limits
//!   (`docs/safety.md`).
//! - [`command`]: the joint velocity command of a velocity-controlled arm,
//!   [`command::VelocityCommand`] (§4.6.1), with its limits and the ramp to
//!   rest on a stop.
//! - [`posture`]: level 3, the home posture both controllers keep (38).
//! - [`wrench`]: from a force/torque sensor's raw reading (sensor frame,
//!   tool weight and bias in it) to the wrench the controllers read,
//!   [`wrench::WrenchPipeline`].
//!
//! # Conventions
//!
//! These hold for the whole crate.
//!
//! **Units.** SI throughout: m, rad, s, N, N·m.
//!
//! **Frames.**
//! - *Base frame*: the frame of the chain's base link
//!   ([`Chain::base_link`]), e.g. `right_arm_base_link` of the Sawyer.
//! - *Tool frame* (`n` in the paper): the frame of the chain's tip link
//!   ([`Chain::tip_link`]), e.g. `tool_tip` of `urdf/sawyer.urdf`, at the
//!   centre of the tool's contact face with **z pointing out of the tool**
//!   (into the surface when pressing).
//! - `⁰Rₙ` is the rotation base ← tool: its columns are the tool axes in the
//!   base frame.
//!
//! **Orientation.** The pose vector is `p = [x y z α β γ]` with
//! `⁰Rₙ = Rx(α) Ry(β) Rz(γ)` (fixed by `M(α, β)` of eq. (4)); see
//! [`kinematics::rpy_from_rotation`]. URDF `rpy` attributes use the other
//! order, `Rz Ry Rx`, and are read as such. Angle errors are wrapped into
//! `(−π, π]` ([`kinematics::wrap_angle`]).
//!
//! **Twists and Jacobians.** `[v; ω]`: linear velocity of the tool frame's
//! origin, then angular velocity. `J₀` has both in base axes, `Jn` both in
//! tool axes, `J = L R Jn` maps `q̇` to `ṗ` ([`Kinematics`]).
//!
//! **Wrench.** `F = [Fx Fy Fz Fα Fβ Fγ]` is the wrench that the
//! **environment exerts on the tool**, in tool axes, referred to the tool
//! frame's origin (forces in N, then torques about tool x, y, z in N·m) — the
//! usual reading of a wrist F/T sensor once moved to the tool tip. Pressing
//! the tool into a surface along its z axis therefore gives `Fz < 0`: the
//! paper's `Fz,ref = −15 N` means pressing with 15 N. Contact stiffness is
//! restoring under this convention (`∂F/∂x = −Ks`), which fixes the sign of
//! the level-1 rows (see the sign note of the paper's eq. (34)).

#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]

#[cfg(feature = "std")]
extern crate std;

pub mod admittance;
pub mod asmc;
pub mod calibration;
pub mod command;
pub mod constraints;
mod controller;
pub mod driver;
mod error;
mod finite;
pub mod gains;
pub mod hierarchy;
pub mod jacobian_error;
pub mod kinematics;
mod name;
pub mod posture;
pub mod safety;
pub mod tick;
pub mod wrench;

pub use controller::Controller;
pub use error::{ChainError, ConfigError, KinematicsError};
pub use hierarchy::{Hierarchy, HierarchyError, RowMask};
pub use kinematics::{Chain, Kinematics, Pose};
pub use name::Name;

/// The crate README's example, compiled as a doctest so that it cannot rot.
#[cfg(all(doctest, feature = "std"))]
#[doc = include_str!("../README.md")]
struct ReadmeExample;
