//! An arm from its URDF: the serial chain between two links, of 6 or 7
//! moving joints (as many as the path has).

use std::ffi::c_char;

use asmc_core::{Chain, ChainError};
use nalgebra::SVector;

use crate::config::unsupported;
use crate::status::{AsmcStatus, Error, Result, guard};
use crate::{boxed, finite, handle, out, slice_mut, text};

/// A chain of 6 or 7 joints (opaque).
// The variants differ by one joint's worth of data; boxing them would
// put a pointer chase in every tick (the handle is boxed once already).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AsmcChain {
    /// 6 joints.
    J6(Chain<6>),
    /// 7 joints.
    J7(Chain<7>),
}

fn urdf_error(e: ChainError) -> Error {
    Error::new(AsmcStatus::Urdf, e.to_string())
}

impl AsmcChain {
    /// The chain from `base` to `tip` of the URDF `read(N)` builds at the
    /// path's joint count (probed once at 1: its error tells the count).
    fn load<F6, F7>(probe: Result<usize>, six: F6, seven: F7) -> Result<Self>
    where
        F6: FnOnce() -> core::result::Result<Chain<6>, ChainError>,
        F7: FnOnce() -> core::result::Result<Chain<7>, ChainError>,
    {
        match probe? {
            6 => six().map(Self::J6).map_err(urdf_error),
            7 => seven().map(Self::J7).map_err(urdf_error),
            n => Err(unsupported(n)),
        }
    }

    fn count(probe: core::result::Result<Chain<1>, ChainError>) -> Result<usize> {
        match probe {
            Ok(_) => Ok(1),
            Err(ChainError::JointCount { found, .. }) => Ok(found),
            Err(e) => Err(urdf_error(e)),
        }
    }

    /// The joint count.
    pub fn dof(&self) -> usize {
        match self {
            Self::J6(_) => 6,
            Self::J7(_) => 7,
        }
    }

    /// The tool's pose `[x y z roll pitch yaw]` at `q`.
    fn pose(&self, q: &[f64]) -> Result<[f64; 6]> {
        let p = match self {
            Self::J6(c) => c.pose(&SVector::from_column_slice(q)),
            Self::J7(c) => c.pose(&SVector::from_column_slice(q)),
        }
        .map_err(|e| Error::new(AsmcStatus::BadValue, format!("q: {e}")))?;
        Ok(p.to_vector().into())
    }
}

/// The chain from link `base` to link `tip` of the URDF file at `path`
/// into `*out_chain` (`ASMC_STATUS_URDF`: unreadable, or no such links;
/// `ASMC_STATUS_UNSUPPORTED`: a path of other than 6 or 7 moving joints).
///
/// # Safety
/// `path`, `base`, `tip` are NUL-terminated strings; `out_chain` points to
/// writable storage for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_chain_from_urdf_file(
    path: *const c_char,
    base: *const c_char,
    tip: *const c_char,
    out_chain: *mut *mut AsmcChain,
) -> AsmcStatus {
    guard(|| {
        let (path, base, tip) =
            unsafe { (text(path, "path")?, text(base, "base")?, text(tip, "tip")?) };
        let chain = AsmcChain::load(
            AsmcChain::count(Chain::<1>::from_urdf_file(path, base, tip)),
            || Chain::from_urdf_file(path, base, tip),
            || Chain::from_urdf_file(path, base, tip),
        )?;
        unsafe { boxed(out_chain, "out_chain", chain) }
    })
}

/// As [`asmc_chain_from_urdf_file`], from the URDF's text.
///
/// # Safety
/// As [`asmc_chain_from_urdf_file`]; `urdf` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_chain_from_urdf_string(
    urdf: *const c_char,
    base: *const c_char,
    tip: *const c_char,
    out_chain: *mut *mut AsmcChain,
) -> AsmcStatus {
    guard(|| {
        let (urdf, base, tip) =
            unsafe { (text(urdf, "urdf")?, text(base, "base")?, text(tip, "tip")?) };
        let chain = AsmcChain::load(
            AsmcChain::count(Chain::<1>::from_urdf_str(urdf, base, tip)),
            || Chain::from_urdf_str(urdf, base, tip),
            || Chain::from_urdf_str(urdf, base, tip),
        )?;
        unsafe { boxed(out_chain, "out_chain", chain) }
    })
}

/// The chain's joint count into `*dof`.
///
/// # Safety
/// `chain` is a live handle; `dof` a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_chain_dof(chain: *const AsmcChain, dof: *mut usize) -> AsmcStatus {
    guard(|| {
        let chain = unsafe { handle(chain, "chain") }?;
        unsafe { out(dof, "dof", chain.dof()) }
    })
}

/// The tool's pose at the joint angles `q` (`dof` of them, rad) into
/// `pose` (6: `[x y z roll pitch yaw]`, m and rad, base frame).
///
/// # Safety
/// `chain` is a live handle; `q` `dof` readable numbers; `pose` 6
/// writable ones.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_chain_pose(
    chain: *const AsmcChain,
    q: *const f64,
    dof: usize,
    pose: *mut f64,
) -> AsmcStatus {
    guard(|| {
        let chain = unsafe { handle(chain, "chain") }?;
        check_dof(dof, chain.dof(), "q")?;
        let p = chain.pose(unsafe { finite(q, dof, "q") }?)?;
        unsafe { slice_mut(pose, 6, "pose") }?.copy_from_slice(&p);
        Ok(())
    })
}

/// `ASMC_STATUS_WRONG_SIZE` unless `given` is the handle's `dof`.
pub(crate) fn check_dof(given: usize, dof: usize, name: &str) -> Result<()> {
    if given != dof {
        return Err(Error::new(
            AsmcStatus::WrongSize,
            format!("{name}: {given} joints given, the handle has {dof}"),
        ));
    }
    Ok(())
}

/// Free a chain (null: nothing).
///
/// # Safety
/// `chain` came from `asmc_chain_from_urdf_*` and is not used after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_chain_free(chain: *mut AsmcChain) {
    if !chain.is_null() {
        drop(unsafe { Box::from_raw(chain) });
    }
}
