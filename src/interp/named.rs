//! Enums whose values have scene-file names (interpolation modes, easing, extrapolation): the
//! [`named_enum!`] macro declares the enum with each variant's name beside it, and derives from
//! that one list `ALL` (every value, in declaration order), `NAMES` (their names, in the same
//! order), `name()`, `Display` (the name) and `FromStr` (exactly the names: case-sensitive, no
//! surrounding whitespace), whose error, [`UnknownName`], lists the allowed names.

use thiserror::Error;

/// A name that is none of an enum's names.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {what} \"{found}\"; expected one of: {}", .expected.join(", "))]
pub struct UnknownName {
    /// What the name should have named (`"rotation interpolation"`, `"easing"`).
    pub what: &'static str,
    /// The name given.
    pub found: String,
    /// The allowed names, in the enum's order.
    pub expected: &'static [&'static str],
}

/// Declares an enum whose variants have names:
///
/// ```ignore
/// named_enum! {
///     /// Doc of the enum.
///     #[derive(Debug, Clone, Copy, PartialEq, Eq)]
///     pub enum Easing("easing") {
///         /// Doc of the variant.
///         None = "none",
///         In = "in",
///     }
/// }
/// ```
///
/// The string in parentheses says what the names name, for [`UnknownName`]'s message. The
/// enum gets `ALL`, `NAMES`, `const fn name(self)`, `Display` and `FromStr` (see the module).
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident ($what:literal) {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// Every value, in declaration order.
            pub const ALL: [$name; [$($text),+].len()] = [$($name::$variant),+];
            /// The scene-file names of [`Self::ALL`], in the same order.
            pub const NAMES: [&'static str; [$($text),+].len()] = [$($text),+];

            /// The scene-file name.
            pub const fn name(self) -> &'static str {
                match self {
                    $( $name::$variant => $text ),+
                }
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $name {
            type Err = $crate::interp::named::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$name>::ALL
                    .into_iter()
                    .find(|e| e.name() == s)
                    .ok_or_else(|| $crate::interp::named::UnknownName {
                        what: $what,
                        found: s.to_string(),
                        expected: &<$name>::NAMES,
                    })
            }
        }
    };
}
pub(crate) use named_enum;

#[cfg(test)]
mod tests {
    named_enum! {
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        enum Fruit("fruit") {
            Apple = "apple",
            /// A documented variant.
            BloodOrange = "blood-orange",
        }
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_allowed_ones() {
        assert_eq!(Fruit::ALL, [Fruit::Apple, Fruit::BloodOrange]);
        assert_eq!(Fruit::NAMES, ["apple", "blood-orange"]);
        for f in Fruit::ALL {
            assert_eq!(f.to_string().parse::<Fruit>(), Ok(f));
        }
        assert_eq!(Fruit::BloodOrange.name(), "blood-orange");
        for bad in ["Apple", " apple", "blood_orange", ""] {
            let e = bad.parse::<Fruit>().unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("unknown fruit \"{bad}\"; expected one of: apple, blood-orange")
            );
        }
    }
}
