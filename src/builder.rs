//! `with_*` builder methods for the `#[non_exhaustive]` option structs.
//!
//! Why: an option struct marked `#[non_exhaustive]` can gain a field without breaking callers,
//! but callers outside the crate (tests, examples, the CLI, embedders) can then no longer
//! write it as a struct literal, not even with `..Default::default()`. They write
//! `RenderOptions::default().with_t_min(0.1)` instead, and this macro writes those methods
//! once for every struct, so that no two are written by hand.

/// `with_fields!(Type { with_name: field: FieldType, ... })`: for each field, a
/// `#[must_use] pub const fn with_name(self, field: FieldType) -> Self` that sets it (const, so
/// that a `const` of options can be written with them).
macro_rules! with_fields {
    ($ty:ty { $($with:ident : $field:ident : $t:ty),* $(,)? }) => {
        impl $ty {
            $(
                #[doc = concat!("This value with `", stringify!($field), "` set (see the field).")]
                #[must_use]
                pub const fn $with(mut self, $field: $t) -> Self {
                    self.$field = $field;
                    self
                }
            )*
        }
    };
}

pub(crate) use with_fields;
