//! Ember: a physically based CPU renderer for the CENG795 scene format.
//!
//! Layers, with dependencies pointing one way:
//! `math ← geometry ← {accel, texture, bsdf} ← {material, light} ← scene ←
//! integrator ← render ← cli`.

// `unsafe` lives only in the Embree wrapper (`accel::embree`), which opts back in.
#![deny(unsafe_code)]
#![forbid(unsafe_op_in_unsafe_fn)]

pub mod accel;
pub mod bsdf;
pub mod camera;
pub mod cli;
pub mod compare;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod job;
pub mod light;
pub mod material;
pub mod math;
pub mod render;
pub mod scene;
pub mod texture;
