//! Math shared by every layer: glam re-exports, orthonormal frames, sample warps,
//! discrete and piecewise-constant distributions, and a deterministic RNG.
//!
//! Conventions: `f32` everywhere; directions are unit vectors unless a name says
//! otherwise; solid-angle pdfs are per steradian.

pub mod chi2;
pub mod distribution;
pub mod fast;
pub mod frame;
pub mod lanes;
pub mod rng;
pub mod sobol;
pub mod warp;

pub use distribution::{AliasTable, Distribution1D, Distribution2D};
pub use frame::Frame;
pub use glam::{Affine3A, Mat3, Mat3A, Mat4, Vec2, Vec3, Vec3A, Vec4};
pub use rng::Rng;

pub const PI: f32 = std::f32::consts::PI;
pub const INV_PI: f32 = std::f32::consts::FRAC_1_PI;
pub const INV_2PI: f32 = 0.5 * std::f32::consts::FRAC_1_PI;
pub const INV_4PI: f32 = 0.25 * std::f32::consts::FRAC_1_PI;

/// Rec. 709 luminance of a linear RGB triple.
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Largest of the three components.
#[inline]
pub fn max_component(c: Vec3) -> f32 {
    c.x.max(c.y).max(c.z)
}

/// True when every component is finite.
#[inline]
pub fn is_finite3(v: Vec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// Reflects `wo` (pointing away from the surface) about the normal `n`.
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * wo.dot(n) * n - wo
}
