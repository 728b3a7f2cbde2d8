//! User-facing names of the option enums, parsed once: a [`FromStr`](std::str::FromStr) next to
//! each enum (through [`named_enum!`](crate::named_enum)), so every front end (the Python binding,
//! a CLI) reads `"nist"`, `"overlapping"`, `"resample"` … the same way and reports the same error.
//!
//! The error of an unknown name is `InvalidParameter { name: <option>, .. }` with the message
//! `must be 'a', 'b' or 'c', got "x"`.

use crate::error::AllanError;

/// `InvalidParameter` for `got`, listing `allowed` (and `extra`, an alternative that is not a name,
/// e.g. "an array of seconds", after them).
pub fn unknown<'a>(
    name: &'static str,
    allowed: impl IntoIterator<Item = &'a str>,
    extra: Option<&str>,
    got: &str,
) -> AllanError {
    let mut items: Vec<String> = allowed.into_iter().map(|a| format!("'{a}'")).collect();
    items.extend(extra.map(str::to_string));
    let list = match items.split_last() {
        Some((last, head)) if !head.is_empty() => format!("{} or {last}", head.join(", ")),
        Some((last, _)) => last.clone(),
        None => String::new(),
    };
    AllanError::InvalidParameter {
        name,
        message: format!("must be {list}, got {got:?}"),
    }
}

/// Give an option enum its names and a [`FromStr`](std::str::FromStr):
///
/// * `named_enum!(Kind, "kind", { Rate => "rate", Phase => "phase" })` defines `Kind::ALL`,
///   `Kind::name` and the parser;
/// * `named_enum!(RepairMode, "repair", [Auto, None, Resample])` for an enum that already has
///   `name()` defines `ALL` and the parser only;
/// * `…, or "an array of seconds"` after the list adds a non-name alternative to the error.
#[macro_export]
macro_rules! named_enum {
    ($ty:ident, $param:literal, { $($v:ident => $s:literal),+ $(,)? } $(, or $extra:literal)?) => {
        impl $ty {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$ty] = &[$($ty::$v),+];

            /// The name users type.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$v => $s),+
                }
            }
        }
        $crate::named_enum!(@parse $ty, $param, $crate::named_enum!(@extra $($extra)?));
    };
    ($ty:ident, $param:literal, [ $($v:ident),+ $(,)? ]) => {
        impl $ty {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$ty] = &[$($ty::$v),+];
        }
        $crate::named_enum!(@parse $ty, $param, None);
    };
    (@extra $extra:literal) => { Some($extra) };
    (@extra) => { None };
    (@parse $ty:ident, $param:literal, $extra:expr) => {
        impl ::std::str::FromStr for $ty {
            type Err = $crate::AllanError;

            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                Self::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| {
                    $crate::names::unknown($param, Self::ALL.iter().map(|v| v.name()), $extra, s)
                })
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use crate::grid::{Convention, GridKind};
    use crate::io::mcap::TimeSource;
    use crate::resample::{DuplicatePolicy, OrderPolicy, ResampleTimeBase, Sampling};
    use crate::strapdown::Mode;
    use crate::timing::repair::RepairMode;
    use crate::timing::{TimeBase, TimeUnit};
    use crate::{Estimator, Kind};
    use std::fmt::Debug;
    use std::str::FromStr;

    /// Every name parses back to its variant; an unknown name gives the documented message.
    fn round_trip<T>(all: &[T], name: fn(T) -> &'static str, param: &str, message: &str)
    where
        T: Copy + PartialEq + Debug + FromStr<Err = crate::AllanError>,
    {
        for &v in all {
            assert_eq!(name(v).parse::<T>().unwrap(), v);
        }
        let e = "nope".parse::<T>().unwrap_err().to_string();
        assert_eq!(e, format!("`{param}` {message}, got \"nope\""));
    }

    #[test]
    fn every_option_enum_parses_its_names_and_names_the_allowed_set() {
        round_trip(Kind::ALL, Kind::name, "kind", "must be 'rate' or 'phase'");
        round_trip(
            Estimator::ALL,
            Estimator::name,
            "estimator",
            "must be 'overlapping' or 'non-overlapping'",
        );
        round_trip(
            Convention::ALL,
            Convention::name,
            "convention",
            "must be 'nist' or 'matlab'",
        );
        round_trip(
            GridKind::ALL,
            GridKind::name,
            "taus",
            "must be 'octave', 'decade', 'log', 'all' or an array of seconds",
        );
        round_trip(
            TimeUnit::ALL,
            TimeUnit::name,
            "unit",
            "must be 's', 'ms', 'us' or 'ns'",
        );
        round_trip(
            Sampling::ALL,
            Sampling::name,
            "sampling",
            "must be 'average', 'point' or 'delta'",
        );
        round_trip(
            ResampleTimeBase::ALL,
            ResampleTimeBase::name,
            "time_base",
            "must be 'timestamps' or 'index'",
        );
        round_trip(
            DuplicatePolicy::ALL,
            DuplicatePolicy::name,
            "duplicates",
            "must be 'merge' or 'error'",
        );
        round_trip(
            OrderPolicy::ALL,
            OrderPolicy::name,
            "out_of_order",
            "must be 'split', 'drop' or 'error'",
        );
        round_trip(
            TimeBase::ALL,
            TimeBase::name,
            "time_base",
            "must be 'uniform', 'index', 'resample' or 'mean_rate'",
        );
        round_trip(
            TimeSource::ALL,
            TimeSource::name,
            "time",
            "must be 'header' or 'log'",
        );
        round_trip(
            RepairMode::ALL,
            RepairMode::name,
            "repair",
            "must be 'auto', 'none' or 'resample'",
        );
        round_trip(
            Mode::ALL,
            Mode::name,
            "mode",
            "must be 'strapdown' or 'accel'",
        );
    }

    #[test]
    fn a_single_name_or_none_is_listed_plainly() {
        let e = super::unknown("x", ["a"], None, "b").to_string();
        assert_eq!(e, "`x` must be 'a', got \"b\"");
        let e = super::unknown("x", [], Some("a number"), "b").to_string();
        assert_eq!(e, "`x` must be a number, got \"b\"");
    }
}
