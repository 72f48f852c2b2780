//! Status codes, the last error's message, and the guard every entry point
//! runs in (no panic crosses the boundary).

use std::cell::RefCell;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What every fallible function returns. `ASMC_STATUS_OK` is 0; on any other code
/// [`asmc_last_error`] says what and which argument.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AsmcStatus {
    /// Done.
    Ok = 0,
    /// A pointer argument that must not be null was null.
    NullArgument = 1,
    /// An array of the wrong length (a joint count that is not the
    /// handle's, or a key's value of another length).
    WrongSize = 2,
    /// A configuration key that does not exist.
    UnknownKey = 3,
    /// A value out of its range, of the wrong kind, or a config that does
    /// not validate; the message names the field.
    BadValue = 4,
    /// A NaN or infinite number where a finite one is needed.
    NotFinite = 5,
    /// A URDF that cannot be read, or links that are not in it.
    Urdf = 6,
    /// Not now: a restart while ramping down, a tare in contact.
    Refused = 7,
    /// A joint count the library is not built for (6 and 7 are).
    Unsupported = 8,
    /// A bug: a panic inside the library, caught at the boundary.
    Panic = 9,
}

/// An error: its code and message.
pub(crate) struct Error(pub AsmcStatus, pub String);

impl Error {
    pub(crate) fn new(code: AsmcStatus, message: impl Into<String>) -> Self {
        Self(code, message.into())
    }
}

/// `Result` of the entry points' bodies.
pub(crate) type Result<T> = core::result::Result<T, Error>;

thread_local! {
    static LAST: RefCell<CString> = RefCell::new(CString::default());
}

fn remember(message: &str) {
    // An interior NUL cannot end a C string early: drop it.
    let text = CString::new(message.replace('\0', "")).unwrap_or_default();
    LAST.with(|last| *last.borrow_mut() = text);
}

/// Runs an entry point's body: its error (or a panic) becomes the code and
/// the thread's last message. Only an error allocates (the message).
pub(crate) fn guard(body: impl FnOnce() -> Result<()>) -> AsmcStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => AsmcStatus::Ok,
        Ok(Err(Error(code, message))) => {
            remember(&message);
            code
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            remember(&format!(
                "a panic inside asmc (a bug; please report it): {what}"
            ));
            AsmcStatus::Panic
        }
    }
}

/// The message of the last call on this thread that did not return
/// `ASMC_STATUS_OK` (an empty string if none did): what went wrong, naming the
/// argument or the config key. Owned by the library; valid until the next
/// failing call on the same thread.
#[unsafe(no_mangle)]
pub extern "C" fn asmc_last_error() -> *const c_char {
    LAST.with(|last| last.borrow().as_ptr())
}
