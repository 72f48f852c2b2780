//! The joint counts the bindings handle, and the dispatch from a Python
//! object's joint count (known at run time) to the core's `N` (a compile-time
//! constant): each Python class holds an enum with one variant per count.
//!
//! Adding a count is a variant in [`by_dof!`] and an arm in [`each!`].

/// The joint counts a Python chain may have, for error messages.
pub const DOFS: &str = "6 or 7";

/// `enum $name { J6($ty<6>), J7($ty<7>) }` with `From` for each variant.
macro_rules! by_dof {
    ($(#[$m:meta])* $vis:vis enum $name:ident = $ty:ident) => {
        $(#[$m])*
        // The variants differ by one joint's worth of data; boxing them
        // would put a pointer chase in every tick.
        #[allow(clippy::large_enum_variant)]
        $vis enum $name {
            J6($ty<6>),
            J7($ty<7>),
        }
        impl $name {
            /// The joint count.
            #[allow(dead_code)]
            pub fn dof(&self) -> usize {
                match self {
                    Self::J6(_) => 6,
                    Self::J7(_) => 7,
                }
            }
        }
        impl From<$ty<6>> for $name {
            fn from(v: $ty<6>) -> Self {
                Self::J6(v)
            }
        }
        impl From<$ty<7>> for $name {
            fn from(v: $ty<7>) -> Self {
                Self::J7(v)
            }
        }
    };
}

/// `$body` with `$v` bound to the value inside the enum `$e` of type
/// `$name` and the constant `N` set to its joint count.
macro_rules! each {
    ($e:expr, $name:ident, $v:pat => $body:expr) => {
        match $e {
            $name::J6($v) => {
                #[allow(dead_code)]
                const N: usize = 6;
                $body
            }
            $name::J7($v) => {
                #[allow(dead_code)]
                const N: usize = 7;
                $body
            }
        }
    };
}

/// `$body` for two enums of the same joint count (`N` set to it), else
/// `$mismatch` with the two counts.
macro_rules! each_pair {
    ($a:expr, $an:ident, $va:pat, $b:expr, $bn:ident, $vb:pat => $body:expr, |$na:ident, $nb:ident| $mismatch:expr) => {
        match ($a, $b) {
            ($an::J6($va), $bn::J6($vb)) => {
                #[allow(dead_code)]
                const N: usize = 6;
                $body
            }
            ($an::J7($va), $bn::J7($vb)) => {
                #[allow(dead_code)]
                const N: usize = 7;
                $body
            }
            (a, b) => {
                let ($na, $nb) = (a.dof(), b.dof());
                $mismatch
            }
        }
    };
}

pub(crate) use {by_dof, each, each_pair};
