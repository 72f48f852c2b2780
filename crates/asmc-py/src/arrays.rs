//! numpy ↔ nalgebra conversions with the checks the bindings promise: a
//! float64 array of the right shape with finite values, else `ValueError`
//! naming the argument and the expected shape.

use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn describe(obj: &Bound<'_, PyAny>) -> String {
    match obj.cast::<PyUntypedArray>() {
        Ok(a) => format!("an array of dtype {} and shape {:?}", a.dtype(), a.shape()),
        Err(_) => format!(
            "a {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "?".into())
        ),
    }
}

/// A float64 array of shape `(L,)`, its values as they are (NaN and
/// infinities included: for the core's own checks, which name the field
/// in their `ControlFault`).
pub fn vector_unchecked<const L: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<SVector<f64, L>> {
    match exact_vector::<L>(obj) {
        Some(v) => Ok(v),
        None => any_vector::<L>(obj, name),
    }
}

/// The common case read from numpy's array struct: an `ndarray` itself
/// (not a subclass), one-dimensional of length `L`, native float64,
/// C-contiguous and aligned. `None` for anything else, which
/// [`any_vector`] reads or refuses. This skips the numpy API's type check
/// and dtype comparison, most of what an argument cost (`benches/python_step.py`).
#[allow(unsafe_code)] // see SAFETY below
fn exact_vector<const L: usize>(obj: &Bound<'_, PyAny>) -> Option<SVector<f64, L>> {
    // SAFETY: `plain_data`'s pointer holds `L` float64 values; they are
    // copied before any Python code runs.
    plain_data::<L>(obj, 0).map(|data| {
        SVector::<f64, L>::from_column_slice(unsafe { std::slice::from_raw_parts(data, L) })
    })
}

/// The values of a plain float64 array of length `L` (as
/// [`exact_vector`] takes) that is also writable and has no weak
/// reference (a weak reference does not count in the reference count, but
/// could still reach it), to be written in place (`recycle`). The GIL must
/// stay held while the slice lives, and the caller must know no one else
/// holds the array.
#[allow(unsafe_code)] // see SAFETY below
#[allow(clippy::mut_from_ref)] // the caller's contract above
pub fn writable_data<'a, const L: usize>(obj: &'a Bound<'_, PyAny>) -> Option<&'a mut [f64]> {
    let data = plain_data::<L>(obj, numpy::npyffi::NPY_ARRAY_WRITEABLE)?;
    // SAFETY: `plain_data` checked that `obj` is exactly an ndarray, so its
    // struct's `weakreflist` is readable; its pointer holds `L` writable
    // float64 values, and no one else holds the array (the caller's
    // contract), so nothing else reads or writes them while the slice lives.
    unsafe {
        let fields = &(*(obj.as_ptr() as *const numpy::npyffi::PyArrayObject)).fields;
        if !fields.weakreflist.is_null() {
            return None;
        }
        Some(std::slice::from_raw_parts_mut(data, L))
    }
}

/// The data of `obj` if it is exactly an `ndarray`, 1-D of length `L`,
/// native float64, C-contiguous, aligned and with the `extra` flags: a
/// pointer to its `L` values.
fn plain_data<const L: usize>(obj: &Bound<'_, PyAny>, extra: std::ffi::c_int) -> Option<*mut f64> {
    plain_data_of_shape(obj, &[L], extra)
}

/// The data of `obj` if it is exactly an `ndarray` of shape `shape`,
/// native float64, C-contiguous, aligned and with the `extra` flags: a
/// pointer to its values, row-major.
#[allow(unsafe_code)] // reads of numpy's public array struct, see SAFETY below
fn plain_data_of_shape(
    obj: &Bound<'_, PyAny>,
    shape: &[usize],
    extra: std::ffi::c_int,
) -> Option<*mut f64> {
    use numpy::npyffi::{
        NPY_ARRAY_ALIGNED, NPY_ARRAY_C_CONTIGUOUS, NPY_TYPES, PyArray_CheckExact, PyArrayObject,
    };
    let flags = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED | extra;
    let native = if cfg!(target_endian = "little") {
        b'<'
    } else {
        b'>'
    };
    // SAFETY: the GIL is held. The type is compared first, so the pointer
    // is read as a `PyArrayObject` only when the object is exactly an
    // ndarray; its `descr` and `dimensions` are valid for a live array,
    // `dimensions` has `nd` entries (compared with `shape`'s length before
    // they are read), and `data` holds their product of aligned,
    // contiguous float64 values.
    unsafe {
        if PyArray_CheckExact(obj.py(), obj.as_ptr()) == 0 {
            return None;
        }
        let a = &(*(obj.as_ptr() as *const PyArrayObject)).fields;
        let descr = &(*a.descr).fields;
        let byteorder = descr.byteorder as u8;
        if a.nd as usize != shape.len()
            || descr.type_num != NPY_TYPES::NPY_DOUBLE as std::ffi::c_int
            || !(byteorder == b'=' || byteorder == native)
            || a.flags & flags != flags
        {
            return None;
        }
        let dims = std::slice::from_raw_parts(a.dimensions, shape.len());
        if dims
            .iter()
            .zip(shape)
            .any(|(&d, &s)| d != s as numpy::npyffi::npy_intp)
        {
            return None;
        }
        Some(a.data as *mut f64)
    }
}

/// Any float64 array of shape `(L,)` (a subclass, strided, …) through the
/// numpy API's checks, else `ValueError` naming the argument.
#[allow(unsafe_code)] // one read of a contiguous array, see SAFETY below
fn any_vector<const L: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, L>> {
    let bad = || {
        PyValueError::new_err(format!(
            "{name}: expected a float64 array of shape ({L},), got {}",
            describe(obj)
        ))
    };
    let arr = obj.cast::<PyArray1<f64>>().map_err(|_| bad())?;
    if arr.len() != L {
        return Err(bad());
    }
    // A copy, so no borrow is held (numpy's borrow tracking costs more than
    // the copy of a few numbers) and nothing is allocated; a strided array
    // is read element by element.
    let mut out = SVector::<f64, L>::zeros();
    // SAFETY: the GIL is held and no Python code runs until the values are
    // copied, so nothing writes the array while the slice lives.
    match unsafe { arr.as_slice() } {
        Ok(v) => out.copy_from_slice(v),
        Err(_) => {
            for (i, o) in out.iter_mut().enumerate() {
                *o = arr.get_owned([i]).ok_or_else(bad)?;
            }
        }
    }
    Ok(out)
}

/// A float64 array of shape `(L,)` with finite values.
pub fn vector<const L: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, L>> {
    let out = vector_unchecked::<L>(obj, name)?;
    match out.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(PyValueError::new_err(format!(
            "{name}[{i}] is {}: every element must be finite",
            out[i]
        ))),
        None => Ok(out),
    }
}

/// A float64 array of shape `(R, C)` with finite values.
#[allow(unsafe_code)] // one read of a plain array, see SAFETY below
pub fn matrix<const R: usize, const C: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<SMatrix<f64, R, C>> {
    // The common case (a plain C-contiguous array) read from numpy's array
    // struct, without the numpy API's borrow tracking; anything else through it.
    let m = match plain_data_of_shape(obj, &[R, C], 0) {
        // SAFETY: `plain_data_of_shape`'s pointer holds R·C float64 values,
        // row-major; they are copied before any Python code runs.
        Some(data) => SMatrix::from_row_slice(unsafe { std::slice::from_raw_parts(data, R * C) }),
        None => {
            let (rows, cols, data) = matrix_any(obj, name)?;
            if rows != R || cols != C {
                return Err(PyValueError::new_err(format!(
                    "{name}: expected shape ({R}, {C}), got ({rows}, {cols})"
                )));
            }
            SMatrix::from_row_slice(&data)
        }
    };
    // The first non-finite element in row-major order, as `matrix_any` names it.
    for i in 0..R {
        for j in 0..C {
            if !m[(i, j)].is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{name}[{i}, {j}] is {}: every element must be finite",
                    m[(i, j)]
                )));
            }
        }
    }
    Ok(m)
}

/// Any 2-D float64 array with finite values, as `(rows, cols, row-major data)`.
pub fn matrix_any(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize, Vec<f64>)> {
    let bad = || {
        PyValueError::new_err(format!(
            "{name}: expected a 2-D float64 array, got {}",
            describe(obj)
        ))
    };
    let arr = obj.cast::<PyArray2<f64>>().map_err(|_| bad())?;
    let ro = arr.try_readonly().map_err(|_| bad())?;
    let view = ro.as_array();
    let (rows, cols) = view.dim();
    let mut data = Vec::with_capacity(rows * cols);
    for ((i, j), v) in view.indexed_iter() {
        if !v.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{name}[{i}, {j}] is {v}: every element must be finite"
            )));
        }
        data.push(*v);
    }
    Ok((rows, cols, data))
}

/// Row-major `rows × cols` data transposed.
pub fn transpose(rows: usize, cols: usize, data: &[f64]) -> Vec<f64> {
    (0..cols)
        .flat_map(|j| (0..rows).map(move |i| data[i * cols + j]))
        .collect()
}

/// A new float64 array from a vector.
pub fn vector_out<'py, const L: usize>(
    py: Python<'py>,
    v: &SVector<f64, L>,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A new (R, C) float64 array from a matrix.
pub fn matrix_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..R).map(|i| m.row(i).iter().copied().collect()).collect();
    match PyArray2::from_vec2(py, &rows) {
        Ok(a) => a,
        Err(_) => PyArray2::zeros(py, [R, C], false),
    }
}
