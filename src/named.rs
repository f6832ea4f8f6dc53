//! The names of the enums that users type and files store (schemes, methods, channel modes,
//! environments, fading models, sweep options).
//!
//! Each enum lists its variants once, with `clap::ValueEnum` (the command line, `--help`) and
//! serde (mission, plan, summary and sweep files) deriving the same names from the same
//! `rename_all` rule or `name` attribute; a test (`tests/foundation/names.rs`) checks that the
//! two agree for every enum. `display_by_name!` gives every such enum its `name()`, `parse()` and a
//! `Display` that prints the name (honouring width and alignment, so tables can pad it);
//! [`Named`] adds case-insensitive parsing, the variant list and the list of names for
//! messages.

use clap::ValueEnum;

/// Parsing and variant lists of a `ValueEnum` enum (each also has an inherent `name()` from
/// `display_by_name!`).
pub trait Named: ValueEnum + Clone + 'static {
    /// The variant with this name (exact match), if any.
    fn from_name(name: &str) -> Option<Self> {
        Self::from_str(name, false).ok()
    }

    /// The variant with this name, ignoring ASCII case.
    fn from_name_ignore_case(name: &str) -> Option<Self> {
        Self::from_str(name, true).ok()
    }

    /// Every variant, in declaration order.
    fn all() -> &'static [Self] {
        Self::value_variants()
    }

    /// Every name, in declaration order, joined by `", "` (for "must be one of ..." messages).
    fn name_list() -> String {
        Self::all()
            .iter()
            .map(|v| {
                v.to_possible_value()
                    .expect("named enums skip no variant")
                    .get_name()
                    .to_string()
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl<T: ValueEnum + Clone + 'static> Named for T {}

/// For each enum: an inherent `name()` (the name as typed and stored, `"FUJ"`, `"eh-aware"`),
/// an inherent `parse()` (exact match), and `Display` printing the name (with `{:<7}` padding
/// honoured). The names come from the enum's `ValueEnum` derive, read once.
macro_rules! display_by_name {
    ($($t:ty),+ $(,)?) => {$(
        impl $t {
            /// The name users type and files store.
            pub fn name(&self) -> &'static str {
                static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
                let variants = <$t as clap::ValueEnum>::value_variants();
                let names = NAMES.get_or_init(|| {
                    variants
                        .iter()
                        .map(|v| {
                            clap::ValueEnum::to_possible_value(v)
                                .expect("named enums skip no variant")
                                .get_name()
                                .to_string()
                        })
                        .collect()
                });
                let i = variants
                    .iter()
                    .position(|v| v == self)
                    .expect("a variant of its own enum");
                &names[i]
            }

            /// The variant of this name (exact match).
            pub fn parse(name: &str) -> Option<Self> {
                <$t as clap::ValueEnum>::from_str(name, false).ok()
            }
        }

        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.pad(self.name())
            }
        }
    )+};
}
pub(crate) use display_by_name;
