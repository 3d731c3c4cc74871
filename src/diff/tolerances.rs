//! How far apart two renders may be and still match: the [`Tolerances`] of a diff.

use serde::Serialize;

use crate::error::{Error, Result};

/// How far apart two renders may be and still match. See the rules in [`crate::diff`].
/// `#[non_exhaustive]`: outside the crate, start from `Tolerances::default()` (or
/// [`Tolerances::exact`]) and set fields with the `with_*` methods.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Tolerances {
    /// Absolute tolerance on float values. Default `1e-5`.
    pub max_abs: f64,
    /// Relative tolerance on float values (of the expected value). Default `1e-5`.
    pub max_rel: f64,
    /// Pixels allowed to differ in id/mask/preview files, and silhouette pixels allowed in float
    /// files, as a count. Default `0`.
    pub max_mismatched_ids: usize,
    /// The same allowance as a fraction of the image's pixels; the larger of the two applies.
    /// Default `0.0`.
    pub max_mismatched_fraction: f64,
    /// Tolerance on PNG preview samples, normalised to `[0, 1]`. Default `1/256`.
    pub preview_max_abs: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            max_abs: 1e-5,
            max_rel: 1e-5,
            max_mismatched_ids: 0,
            max_mismatched_fraction: 0.0,
            preview_max_abs: 1.0 / 256.0,
        }
    }
}

crate::builder::with_fields!(Tolerances {
    with_max_abs: max_abs: f64,
    with_max_rel: max_rel: f64,
    with_max_mismatched_ids: max_mismatched_ids: usize,
    with_max_mismatched_fraction: max_mismatched_fraction: f64,
    with_preview_max_abs: preview_max_abs: f64,
});

impl Tolerances {
    /// Exact comparison: every tolerance and allowance zero.
    pub const fn exact() -> Self {
        Tolerances {
            max_abs: 0.0,
            max_rel: 0.0,
            max_mismatched_ids: 0,
            max_mismatched_fraction: 0.0,
            preview_max_abs: 0.0,
        }
    }

    /// Mismatching pixels allowed in an image of `pixels` pixels:
    /// `max(max_mismatched_ids, floor(max_mismatched_fraction · pixels))`.
    pub fn allowance(&self, pixels: usize) -> usize {
        let f = if self.max_mismatched_fraction.is_finite() {
            self.max_mismatched_fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let by_fraction = (f * pixels as f64).floor() as usize;
        self.max_mismatched_ids.max(by_fraction)
    }

    /// Checks that every tolerance is finite and not negative.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("max_abs", self.max_abs),
            ("max_rel", self.max_rel),
            ("max_mismatched_fraction", self.max_mismatched_fraction),
            ("preview_max_abs", self.preview_max_abs),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidArgument(format!(
                    "tolerance {name} must be finite and ≥ 0, got {v}"
                )));
            }
        }
        if self.max_mismatched_fraction > 1.0 {
            return Err(Error::InvalidArgument(format!(
                "max_mismatched_fraction must be at most 1, got {}",
                self.max_mismatched_fraction
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allowance_is_the_larger() {
        let t = Tolerances {
            max_mismatched_ids: 3,
            max_mismatched_fraction: 0.01,
            ..Tolerances::default()
        };
        assert_eq!(t.allowance(100), 3);
        assert_eq!(t.allowance(1000), 10);
        assert_eq!(Tolerances::default().allowance(1_000_000), 0);
    }
}
