//! The hierarchy's building blocks for Python: the pseudoinverse, the
//! task-priority solver (7)–(8) and the Jacobian error of eq. (45), over 6
//! or 7 joints (the column count of the task matrices).

use asmc_core::hierarchy::pseudo_inverse as core_pinv;
use asmc_core::{Hierarchy, RowMask};
use nalgebra::SMatrix;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{matrix, matrix_any, matrix_out, transpose, vector, vector_out};
use crate::dof::{DOFS, by_count, supported};

/// Rows a task matrix may have.
const MAX_ROWS: usize = 8;

/// `$body` with the constant `M` set to the row count `$m` (1 to 8).
macro_rules! rows {
    ($m:expr, $body:expr) => {
        match $m {
            1 => {
                const M: usize = 1;
                $body
            }
            2 => {
                const M: usize = 2;
                $body
            }
            3 => {
                const M: usize = 3;
                $body
            }
            4 => {
                const M: usize = 4;
                $body
            }
            5 => {
                const M: usize = 5;
                $body
            }
            6 => {
                const M: usize = 6;
                $body
            }
            7 => {
                const M: usize = 7;
                $body
            }
            8 => {
                const M: usize = 8;
                $body
            }
            m => Err(PyValueError::new_err(format!(
                "{m} rows are not supported (1 to {MAX_ROWS})"
            ))),
        }
    };
}

fn value_error(e: impl ToString) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Moore–Penrose pseudoinverse of ``a``, shape (m, n) with n = 6 or 7
/// joints and 1 ≤ m ≤ 8 (or its transpose), with singular values ≤
/// ``tolerance`` (absolute; default 1e-9, the hierarchy's) dropped. Returns
/// ``(a_pinv, rank)``, ``a_pinv`` of the transposed shape.
#[pyfunction]
#[pyo3(signature = (a, tolerance = 1e-9))] // asmc_core::hierarchy::DEFAULT_TOLERANCE
pub fn pseudo_inverse<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    tolerance: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, usize)> {
    let (rows, cols, data) = matrix_any(a, "a")?;
    // (m, n) if the columns can be joints, else (n, m); where both can
    // (e.g. (7, 6)) either reading gives the same result, pinv(Aᵀ) = pinv(A)ᵀ.
    let transposed = !supported(cols) && supported(rows);
    let (m, n, raw) = if transposed {
        (cols, rows, transpose(rows, cols, &data))
    } else {
        (rows, cols, data)
    };
    let bad = || {
        PyValueError::new_err(format!(
            "a: expected shape (m, n) or (n, m) with n = {DOFS} joints and 1 <= m <= {MAX_ROWS}, got ({rows}, {cols})"
        ))
    };
    if m == 0 || m > MAX_ROWS {
        return Err(bad());
    }
    by_count!(
        n,
        rows!(m, {
            let am = SMatrix::<f64, M, N>::from_row_slice(&raw);
            let p = core_pinv(&am, tolerance).map_err(value_error)?;
            let out = if transposed {
                matrix_out(py, &p.matrix.transpose())
            } else {
                matrix_out(py, &p.matrix)
            };
            Ok((out, p.rank))
        }),
        Err(bad())
    )
}

/// The task-priority hierarchy (7)–(8): ``tasks`` is a list of ``(A, b)``
/// or ``(A, b, active)`` from the highest priority down, ``A`` of shape
/// (m, n) with n = 6 or 7 joints (the same for every task) and m ≤ 8,
/// ``b`` of shape (m,), ``active`` m booleans (inactive rows count as zero
/// rows); ``tolerance`` as in ``pseudo_inverse``. Returns ``(qdd, ranks)``:
/// the solution (n,) and each level's rank.
#[pyfunction]
#[pyo3(signature = (tasks, tolerance = 1e-9))] // asmc_core::hierarchy::DEFAULT_TOLERANCE
pub fn solve_hierarchy<'py>(
    py: Python<'py>,
    tasks: Vec<Bound<'py, PyAny>>,
    tolerance: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Vec<usize>)> {
    let mut parsed = Vec::with_capacity(tasks.len());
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
        let (rows, cols, data) = matrix_any(&parts[0], &format!("{name}.A"))?;
        let n = parsed.first().map_or(cols, |(_, c, _, _, _)| *c);
        if cols != n || !supported(cols) || rows == 0 || rows > MAX_ROWS {
            return Err(PyValueError::new_err(format!(
                "{name}.A: expected shape (m, n), n = {} joints, 1 <= m <= {MAX_ROWS}, got ({rows}, {cols})",
                if level == 0 {
                    DOFS.to_owned()
                } else {
                    n.to_string()
                }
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
                RowMask::from_bools(&active)
            }
            None => RowMask::ALL,
        };
        parsed.push((rows, cols, data, parts[1].clone(), mask));
    }
    let n = parsed.first().map_or(7, |(_, c, _, _, _)| *c);
    by_count!(
        n,
        {
            let mut h = Hierarchy::<N>::new(tolerance).map_err(value_error)?;
            let mut ranks = Vec::with_capacity(parsed.len());
            for (level, (rows, _, data, b, mask)) in parsed.iter().enumerate() {
                let rank: PyResult<usize> = rows!(*rows, {
                    let a = SMatrix::<f64, M, N>::from_row_slice(data);
                    let b = vector::<M>(b, &format!("tasks[{level}].b"))?;
                    Ok(h.add_task(&a, &b, *mask).map_err(value_error)?.rank)
                });
                ranks.push(rank?);
            }
            Ok((vector_out(py, &h.solution()), ranks))
        },
        Err(PyValueError::new_err(format!(
            "tasks: the joint count {n} is not {DOFS}"
        )))
    )
}

/// ``Jn + je S ∘ |Jn|``, eq. (45): the tool Jacobian ``jn`` (6, n), n = 6
/// or 7, with a relative error ``je`` (dimensionless, finite) in the fixed
/// sign pattern S, as the §7.4 experiment gives the controller.
#[pyfunction]
pub fn with_jacobian_error<'py>(
    py: Python<'py>,
    jn: &Bound<'py, PyAny>,
    je: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if !je.is_finite() {
        return Err(PyValueError::new_err(format!(
            "je: must be finite, not {je}"
        )));
    }
    let (_, cols, _) = matrix_any(jn, "jn")?;
    by_count!(
        cols,
        {
            let jn = matrix::<6, N>(jn, "jn")?;
            Ok(matrix_out(
                py,
                &asmc_core::jacobian_error::with_jacobian_error(&jn, je),
            ))
        },
        Err(PyValueError::new_err(format!(
            "jn: expected shape (6, n) with n = {DOFS} joints, got {cols} columns"
        )))
    )
}
