//! Python bindings of `asmc-core`: the extension module `asmc._core`.
//!
//! Bindings only — conversions, argument checks and errors. Every number
//! that crosses is float64; arrays are checked for shape and finiteness and
//! a bad one raises `ValueError` naming the argument. Controller faults
//! raise `asmc.ControlFault`; nothing here panics on user input. Chains,
//! configs, controllers and recorders take 6 or 7 joints, chosen at run
//! time (`dof`).

mod arrays;
mod calibration;
mod chain;
mod command;
mod config;
mod controller;
mod dof;
mod driver;
mod hierarchy;
mod recorder;
mod recycle;
mod table;
mod wrench;

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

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

/// The extension module `asmc._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AsmcError", py.get_type::<AsmcError>())?;
    m.add("ControlFault", py.get_type::<ControlFault>())?;
    m.add("ChainError", py.get_type::<ChainError>())?;
    m.add_class::<chain::Chain>()?;
    m.add_class::<chain::Kinematics>()?;
    m.add_class::<controller::Diagnostics>()?;
    m.add_class::<table::DiagnosticsTable>()?;
    m.add_class::<controller::Asmc>()?;
    m.add_class::<controller::Admittance>()?;
    m.add_class::<config::AsmcConfig>()?;
    m.add_class::<config::AdmittanceConfig>()?;
    m.add_class::<recorder::Recorder>()?;
    m.add_class::<command::VelocityCommand>()?;
    m.add_class::<driver::Driver>()?;
    m.add_class::<wrench::WrenchPipeline>()?;
    m.add_class::<wrench::Tare>()?;
    m.add_class::<calibration::Calibration>()?;
    m.add_function(wrap_pyfunction!(wrench::wrench_from_base, m)?)?;
    m.add_function(wrap_pyfunction!(hierarchy::pseudo_inverse, m)?)?;
    m.add_function(wrap_pyfunction!(hierarchy::with_jacobian_error, m)?)?;
    m.add_function(wrap_pyfunction!(hierarchy::solve_hierarchy, m)?)?;
    Ok(())
}
