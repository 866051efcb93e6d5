//! `min`/`max`/`clamp` as compare-and-select, for the per-call path.
//!
//! On the Cortex-M4F (FPv4-SP has no `VMINNM`/`VMAXNM`) `f32::min`/`f32::max` compile to calls
//! of `fminf`/`fmaxf`; a comparison compiles to `vcmp`, `vmrs` and a conditional move. The NaN
//! behaviour differs from `f32::min`, so each use states why no NaN can reach it or what a NaN
//! does there.

/// `a` if `a < b`, else `b` (so `b` when either is NaN).
#[inline(always)]
pub(super) fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// `a` if `a > b`, else `b` (so `b` when either is NaN).
#[inline(always)]
pub(super) fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// `x` clamped to `[lo, hi]` (for `lo <= hi`); NaN gives `lo`.
#[inline(always)]
pub(super) fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    min(max(x, lo), hi)
}
