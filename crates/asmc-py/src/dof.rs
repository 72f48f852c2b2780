//! The joint counts the bindings handle, and the dispatch from a Python
//! object's joint count (known at run time) to the core's `N` (a
//! compile-time constant).
//!
//! [`with_dofs!`] holds the one list of counts; every macro here expands
//! over it, so adding a count is one entry there (and one more
//! instantiation of every controller in the extension).

/// The one list: each joint count with the name of its enum variant,
/// handed to the macro `($callback)`.
macro_rules! with_dofs {
    (($($callback:tt)*) $($args:tt)*) => {
        $($callback)* ! { [6 J6] [7 J7] ; $($args)* }
    };
}

macro_rules! dofs_text {
    ([$n0:literal $v0:ident] $([$n:literal $v:ident])* ;) => {
        concat!(stringify!($n0) $(, " or ", stringify!($n))*)
    };
}

/// The joint counts for messages: "6 or 7".
pub const DOFS: &str = with_dofs!((dofs_text));

/// `enum $name { J6($ty<6>), J7($ty<7>), … }` with `dof()` and `From` for
/// each variant.
macro_rules! by_dof {
    ($($args:tt)*) => {
        $crate::dof::with_dofs! { ($crate::dof::by_dof_impl) $($args)* }
    };
}

macro_rules! by_dof_impl {
    ($([$n:literal $v:ident])* ; $(#[$m:meta])* $vis:vis enum $name:ident = $ty:ident) => {
        $(#[$m])*
        // The variants differ by one joint's worth of data; boxing them
        // would put a pointer chase in every tick.
        #[allow(clippy::large_enum_variant)]
        $vis enum $name {
            $(
                #[doc = concat!("A ", stringify!($n), "-joint one.")]
                $v($ty<$n>),
            )*
        }
        impl $name {
            /// The joint count.
            #[allow(dead_code)]
            pub fn dof(&self) -> usize {
                match self {
                    $(Self::$v(_) => $n,)*
                }
            }
        }
        $(
            impl From<$ty<$n>> for $name {
                fn from(v: $ty<$n>) -> Self {
                    Self::$v(v)
                }
            }
            /// The value inside, if it has this joint count (else the count
            /// it has).
            impl<'a> TryFrom<&'a $name> for &'a $ty<$n> {
                type Error = usize;
                #[allow(unreachable_patterns)]
                fn try_from(v: &'a $name) -> Result<Self, usize> {
                    match v {
                        $name::$v(x) => Ok(x),
                        other => Err(other.dof()),
                    }
                }
            }
        )*
    };
}

/// `$body` with `$v` bound to the value inside the enum `$e` of type
/// `$name` and the constant `N` set to its joint count.
macro_rules! each {
    ($($args:tt)*) => {
        $crate::dof::with_dofs!(($crate::dof::each_impl) $($args)*)
    };
}

macro_rules! each_impl {
    ($([$n:literal $var:ident])* ; $e:expr, $name:ident, $v:pat => $body:expr) => {
        match $e {
            $(
                $name::$var($v) => {
                    #[allow(dead_code)]
                    const N: usize = $n;
                    $body
                }
            )*
        }
    };
}

/// `$body` for two enums of the same joint count (`N` set to it), else
/// `$mismatch` with the two counts.
macro_rules! each_pair {
    ($($args:tt)*) => {
        $crate::dof::with_dofs!(($crate::dof::each_pair_impl) $($args)*)
    };
}

macro_rules! each_pair_impl {
    ($([$n:literal $var:ident])* ; $a:expr, $an:ident, $va:pat, $b:expr, $bn:ident, $vb:pat => $body:expr, |$na:ident, $nb:ident| $mismatch:expr) => {
        match ($a, $b) {
            $(
                ($an::$var($va), $bn::$var($vb)) => {
                    #[allow(dead_code)]
                    const N: usize = $n;
                    $body
                }
            )*
            (a, b) => {
                let ($na, $nb) = (a.dof(), b.dof());
                $mismatch
            }
        }
    };
}

/// `$body` with the constant `N` set to the joint count `$count` (a
/// run-time number), else `$other`.
macro_rules! by_count {
    ($($args:tt)*) => {
        $crate::dof::with_dofs!(($crate::dof::by_count_impl) $($args)*)
    };
}

macro_rules! by_count_impl {
    ($([$n:literal $var:ident])* ; $count:expr, $body:expr, $other:expr) => {
        match $count {
            $(
                $n => {
                    #[allow(dead_code)]
                    const N: usize = $n;
                    $body
                }
            )*
            _ => $other,
        }
    };
}

/// Whether `count` is one of the joint counts.
pub fn supported(count: usize) -> bool {
    by_count!(count, true, false)
}

pub(crate) use {
    by_count, by_count_impl, by_dof, by_dof_impl, each, each_impl, each_pair, each_pair_impl,
    with_dofs,
};
