//! CPU mirrors of the lab candidates ([`crate::lab::candidates`], `shaders/lab/`): `mt`'s
//! arithmetic ([`super::mt()`]) with each candidate's acceptance.

use glam::Vec3;

use super::mt::{mt32, mt_scaled};
use super::{Arith, Isect};

/// KEEP IN SYNC with shaders/lab/mt_noscale.wgsl (candidate A): MT97's arithmetic, no
/// normalisation, refusing only `det == 0`.
pub fn mt_noscale<A: Arith>(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    mt32::<A>(orig, dir, [a, b, c], |det, _, _| det == 0.0)
}

/// KEEP IN SYNC with shaders/lab/mt_rel_eps.wgsl (candidate B): [`super::mt()`] refusing
/// `|det| <= 2^-20·max|e1|·max|e2|`, the edges being mt's scaled ones.
pub fn mt_rel_eps<A: Arith>(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    let eps = 2f32.powi(-20);
    let refuse = |det: f32, e1: Vec3, e2: Vec3| {
        let (me1, me2) = (e1.abs().max_element(), e2.abs().max_element());
        // Refused unless greater (a NaN det is refused too, as the WGSL's `>` does).
        det.abs().partial_cmp(&(eps * me1 * me2)) != Some(std::cmp::Ordering::Greater)
    };
    mt_scaled::<A>(orig, dir, [a, b, c], refuse, 0.0)
}

/// KEEP IN SYNC with shaders/lab/mt_wide.wgsl (candidate C): [`super::mt()`] with the bounds
/// widened by 2^-20.
pub fn mt_wide<A: Arith>(orig: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Isect> {
    mt_scaled::<A>(orig, dir, [a, b, c], |det, _, _| det == 0.0, 2f32.powi(-20))
}
