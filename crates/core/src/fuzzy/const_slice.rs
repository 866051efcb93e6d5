//! Bounds-checked element access for `const fn` code (`<[T]>::get` is not `const`).
//!
//! The fuzzy system is built in `const fn`s so that a rule base can be a `const` item; these
//! helpers let that code stay free of panicking indexing.

/// `s.get(i)`, usable in `const fn`.
pub(super) const fn get<T>(s: &[T], i: usize) -> Option<&T> {
    match s.split_at_checked(i) {
        Some((_, rest)) => rest.first(),
        None => None,
    }
}

/// `s.get_mut(i)`, usable in `const fn`.
pub(super) const fn get_mut<T>(s: &mut [T], i: usize) -> Option<&mut T> {
    match s.split_at_mut_checked(i) {
        Some((_, rest)) => rest.first_mut(),
        None => None,
    }
}
