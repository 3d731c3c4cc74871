//! Comparing two loaded files channel by channel under the [`Tolerances`]: which pixels match,
//! which are silhouettes, how far apart the others are, and how severe each pixel is.

use std::path::Path;

use super::load::{Loaded, Samples};
use super::report::{ChannelDiff, CompareKind, FileDiff, Pixel};
use super::tolerances::Tolerances;
use crate::error::{Error, Result};

/// Severity of a hard mismatch in [`FileDiff::severity`].
const HARD: f32 = f32::INFINITY;
/// Severity of a difference where the tolerance is zero.
const BEYOND_ZERO_TOL: f32 = 1e30;

fn ratio(d: f64, threshold: f64) -> f32 {
    if d == 0.0 {
        0.0
    } else if threshold > 0.0 {
        ((d / threshold) as f32).min(BEYOND_ZERO_TOL)
    } else {
        BEYOND_ZERO_TOL
    }
}

#[derive(Default)]
pub(super) struct Acc {
    pub(super) value: usize,
    pub(super) nan: usize,
    pub(super) silhouette: usize,
    max_abs: Option<(f64, usize)>,
    max_rel: Option<(f64, usize)>,
    pub(super) first: Option<usize>,
}

impl Acc {
    fn mismatch(&mut self, i: usize) {
        if self.first.is_none() {
            self.first = Some(i);
        }
    }
    fn abs(&mut self, d: f64, i: usize) {
        if self.max_abs.is_none_or(|(m, _)| d > m) {
            self.max_abs = Some((d, i));
        }
    }
    fn rel(&mut self, r: f64, i: usize) {
        if self.max_rel.is_none_or(|(m, _)| r > m) {
            self.max_rel = Some((r, i));
        }
    }
}

pub(super) type Hits<'a> = Option<(&'a [bool], &'a [bool])>;

fn silhouette_at(hits: Hits<'_>, i: usize) -> bool {
    hits.is_some_and(|(e, a)| e[i] != a[i])
}

pub(super) fn compare_float(
    e: &[f32],
    a: &[f32],
    hits: Hits<'_>,
    tol: &Tolerances,
    sev: &mut [f32],
) -> Acc {
    let mut acc = Acc::default();
    for i in 0..e.len() {
        let (ev, av) = (f64::from(e[i]), f64::from(a[i]));
        let s = if ev.is_nan() || av.is_nan() {
            acc.nan += 1;
            acc.mismatch(i);
            HARD
        } else if ev.is_infinite() || av.is_infinite() {
            if ev == av {
                0.0
            } else {
                // One side a miss, the other a hit (or +inf against -inf).
                if ev.is_infinite() != av.is_infinite() {
                    acc.silhouette += 1;
                } else {
                    acc.value += 1;
                }
                acc.mismatch(i);
                HARD
            }
        } else if silhouette_at(hits, i) {
            acc.silhouette += 1;
            acc.mismatch(i);
            HARD
        } else {
            let d = (av - ev).abs();
            acc.abs(d, i);
            if ev != 0.0 {
                acc.rel(d / ev.abs(), i);
            }
            let threshold = tol.max_abs.max(tol.max_rel * ev.abs());
            if d > threshold {
                acc.value += 1;
                acc.mismatch(i);
            }
            ratio(d, threshold)
        };
        sev[i] = sev[i].max(s);
    }
    acc
}

fn compare_exact(e: &[u32], a: &[u32], miss: u32, sev: &mut [f32]) -> Acc {
    let mut acc = Acc::default();
    for i in 0..e.len() {
        if e[i] != a[i] {
            if (e[i] == miss) != (a[i] == miss) {
                acc.silhouette += 1;
            } else {
                acc.value += 1;
            }
            acc.mismatch(i);
            sev[i] = HARD;
        }
    }
    acc
}

pub(super) fn compare_preview(
    e: &[u16],
    a: &[u16],
    max: u16,
    hits: Hits<'_>,
    tol: &Tolerances,
    sev: &mut [f32],
) -> Acc {
    let mut acc = Acc::default();
    let full = f64::from(max.max(1));
    for i in 0..e.len() {
        let d = (f64::from(a[i]) - f64::from(e[i])).abs() / full;
        acc.abs(d, i);
        let s = if d == 0.0 {
            0.0
        } else if silhouette_at(hits, i) {
            acc.silhouette += 1;
            acc.mismatch(i);
            HARD
        } else {
            if d > tol.preview_max_abs {
                acc.value += 1;
                acc.mismatch(i);
            }
            ratio(d, tol.preview_max_abs)
        };
        sev[i] = sev[i].max(s);
    }
    acc
}

pub(super) fn incomparable(expected: &Path, actual: &Path, reason: impl Into<String>) -> Error {
    Error::Incomparable {
        expected: expected.to_path_buf(),
        actual: actual.to_path_buf(),
        reason: reason.into(),
    }
}

pub(super) fn compare_loaded(
    name: &str,
    (ep, e): (&Path, Loaded),
    (ap, a): (&Path, Loaded),
    hits: Hits<'_>,
    tol: &Tolerances,
) -> Result<FileDiff> {
    if (e.width, e.height) != (a.width, a.height) {
        return Err(incomparable(
            ep,
            ap,
            format!(
                "image size differs: expected {}×{}, actual {}×{}",
                e.width, e.height, a.width, a.height
            ),
        ));
    }
    if e.dtype != a.dtype {
        return Err(incomparable(
            ep,
            ap,
            format!(
                "data type or channels differ: expected {}, actual {}",
                e.dtype, a.dtype
            ),
        ));
    }
    let n = e.width * e.height;
    let hits = hits.filter(|(he, ha)| he.len() == n && ha.len() == n);
    let allowance = tol.allowance(n);
    let mut severity = vec![0f32; n];
    let mut channels = Vec::with_capacity(e.channels.len());
    for ((cname, es), (_, as_)) in e.channels.iter().zip(&a.channels) {
        let acc = match (es, as_) {
            (Samples::Float(x), Samples::Float(y)) => compare_float(x, y, hits, tol, &mut severity),
            (Samples::Exact(x, miss), Samples::Exact(y, _)) => {
                compare_exact(x, y, *miss, &mut severity)
            }
            (Samples::Preview(x, max), Samples::Preview(y, _)) => {
                compare_preview(x, y, *max, hits, tol, &mut severity)
            }
            _ => unreachable!("same dtype implies the same sample kind"),
        };
        let mismatches = acc.value + acc.nan + acc.silhouette;
        let pass = match e.kind {
            CompareKind::Float => acc.value + acc.nan == 0 && acc.silhouette <= allowance,
            CompareKind::Exact | CompareKind::Preview => mismatches <= allowance,
        };
        let px = |i: usize| Pixel {
            col: (i % e.width) as u32,
            row: (i / e.width) as u32,
        };
        let (max_abs, max_abs_at) = match (e.kind, acc.max_abs) {
            (CompareKind::Exact, _) | (_, None) => (None, None),
            (_, Some((m, i))) => (Some(m), Some(px(i))),
        };
        let (max_rel, max_rel_at) = match acc.max_rel {
            Some((m, i)) => (Some(m), Some(px(i))),
            None => (None, None),
        };
        channels.push(ChannelDiff {
            channel: cname.clone(),
            pixels: n,
            mismatches,
            value_mismatches: acc.value,
            nan_pixels: acc.nan,
            silhouette_mismatches: acc.silhouette,
            allowance,
            max_abs,
            max_abs_at,
            max_rel,
            max_rel_at,
            first_mismatch_at: acc.first.map(px),
            pass,
        });
    }
    Ok(FileDiff {
        name: name.to_string(),
        expected: ep.to_path_buf(),
        actual: ap.to_path_buf(),
        kind: e.kind,
        width: e.width as u32,
        height: e.height as u32,
        pass: channels.iter().all(|c| c.pass),
        advisory: false,
        channels,
        severity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inf_and_nan_rules() {
        let tol = Tolerances::default();
        let inf = f32::INFINITY;
        let e = [inf, inf, 1.0, f32::NAN, 1.0, -inf];
        let a = [inf, 1.0, inf, f32::NAN, f32::NAN, inf];
        let mut sev = [0f32; 6];
        let acc = compare_float(&e, &a, None, &tol, &mut sev);
        assert_eq!(acc.silhouette, 2);
        assert_eq!(acc.nan, 2); // NaN never matches, not even NaN
        assert_eq!(acc.value, 1); // -inf vs +inf
        assert_eq!(sev[0], 0.0);
        assert!(sev[1..].iter().all(|s| s.is_infinite()));
        assert_eq!(acc.first, Some(1));
    }

    #[test]
    fn previews_tolerate_quantisation_but_not_changes() {
        let tol = Tolerances::default();
        let mut sev = [0f32; 3];
        let acc = compare_preview(
            &[1000, 0, 0],
            &[1100, 0, 40000],
            65535,
            None,
            &tol,
            &mut sev,
        );
        assert_eq!(acc.value, 1); // 100/65535 < 1/256; 40000 not
        assert!(sev[0] > 0.0 && sev[0] <= 1.0);
        assert_eq!(sev[1], 0.0);
        assert!(sev[2] > 1.0 && sev[2].is_finite());
    }
}
