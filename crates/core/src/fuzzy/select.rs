//! `min`/`max`/`clamp` as compare-and-select, for the per-call path (generic: the `f32` engine
//! and the fixed-point one share them).
//!
//! On the Cortex-M4F (FPv4-SP has no `VMINNM`/`VMAXNM`) `f32::min`/`f32::max` compile to calls
//! of `fminf`/`fmaxf`; a comparison compiles to `vcmp`, `vmrs` and a conditional move. The NaN
//! behaviour differs from `f32::min`, so each use states why no NaN can reach it or what a NaN
//! does there.

/// `a` if `a < b`, else `b` (so `b` when either is NaN).
#[inline(always)]
pub(super) fn min<T: PartialOrd>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

/// `a` if `a > b`, else `b` (so `b` when either is NaN).
#[inline(always)]
pub(super) fn max<T: PartialOrd>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

/// `x` clamped to `[lo, hi]` (for `lo <= hi`); NaN gives `lo`.
#[inline(always)]
pub(super) fn clamp<T: PartialOrd>(x: T, lo: T, hi: T) -> T {
    min(max(x, lo), hi)
}
