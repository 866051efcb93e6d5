//! Tests of the fuzzy engine, Taskin's system and the controller.
//!
//! The reference for the exact centroid is an independent, straightforward f64 implementation
//! (`reference`: piecewise triangles with divisions, Table 2 typed in again as text, the
//! aggregated set sampled on a dense midpoint grid).

mod centroid;
mod controller;
mod fixed;
mod reference;
mod taskin;
