//! Light sources. `LightDesc` is what the scene describes; object lights
//! (`LightMesh`, `LightSphere`, any object with `Radiance`) are scene objects
//! with an `emission` and become lights when the renderer builds its light list.

pub mod area;
pub mod environment;
mod interface;
pub mod mesh;
pub mod point;
pub mod sampler;
mod set;
pub mod sphere;
pub mod spot;

#[cfg(test)]
mod chi2_tests;

pub use interface::{LightSample, LightSource};
pub use set::{Light, LightSet};

use crate::geometry::{Instance, Shape};
use crate::texture::ImageData;
use glam::Vec3;
use std::sync::Arc;

/// Whether mesh lights emit from both faces. One-sided (front = winding normal
/// `(p1 − p0) × (p2 − p0)` in world space): the official 2019 references are
/// identical either way (their light meshes face into the room or are closed
/// boxes), and one-sided sampling wastes no shadow rays on back faces.
pub const MESH_LIGHTS_TWO_SIDED: bool = false;

/// How an environment image maps directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EnvMapping {
    /// θ = acos(y), φ = atan2(z, x), u = (π − φ) / 2π, v = θ / π.
    #[default]
    LatLong,
    /// Debevec light probe (angular map).
    Probe,
}

/// A non-object light as the scene describes it (world space).
#[derive(Clone, Debug)]
pub enum LightDesc {
    /// Radiant intensity `intensity` (W/sr per channel), falls off with 1/d².
    Point { position: Vec3, intensity: Vec3 },
    /// A point light limited to a cone with the course's quartic fall-off between
    /// `falloff_deg` and `coverage_deg` (half-angles, degrees, from `direction`).
    Spot {
        position: Vec3,
        direction: Vec3,
        intensity: Vec3,
        coverage_deg: f32,
        falloff_deg: f32,
    },
    /// Radiance arriving from direction `-direction` (direction is where light travels).
    Directional { direction: Vec3, radiance: Vec3 },
    /// A parallelogram `center ± edge_u/2 ± edge_v/2` emitting `radiance`
    /// on both sides.
    Area {
        center: Vec3,
        edge_u: Vec3,
        edge_v: Vec3,
        radiance: Vec3,
    },
    /// An environment map at infinity; `scale` multiplies its texels as stored
    /// (for an 8-bit image it includes the 1/255 that brings them to `[0, 1]`).
    Environment {
        image: Arc<ImageData>,
        mapping: EnvMapping,
        scale: f32,
    },
}

/// An emissive scene object handed to [`LightSet::new`].
#[derive(Clone, Copy, Debug)]
pub struct Emitter<'a> {
    /// Scene object index (`Hit::object`).
    pub object: u32,
    pub shape: &'a Shape,
    pub instance: &'a Instance,
    pub radiance: Vec3,
}

/// A point sampled on an emitter's surface, as seen from a reference point.
#[derive(Clone, Copy, Debug)]
pub struct ShapeSample {
    /// World-space point on the light.
    pub p: Vec3,
    /// Unit geometric normal there (winding normal for meshes, outward for spheres).
    pub n: Vec3,
    /// Unit direction from the reference point towards `p`.
    pub wi: Vec3,
    pub distance: f32,
    /// Solid-angle pdf of `wi` at the reference point.
    pub pdf: f32,
}

impl ShapeSample {
    /// From an area-density sample `p_light` (normal `n`, area pdf `pdf_area`) as
    /// seen from `p_ref`; `None` when the conversion degenerates (grazing, coincident).
    pub fn from_area(p_ref: Vec3, p_light: Vec3, n: Vec3, pdf_area: f32) -> Option<Self> {
        let d = p_light - p_ref;
        let d2 = d.length_squared();
        if !(d2 > 1e-30 && d2.is_finite()) {
            return None;
        }
        let inv_distance = crate::math::fast::rsqrt(d2);
        let wi = d * inv_distance;
        // pdf_area · d² / |cos θ_light|, as `area_to_solid_angle`.
        let cos = n.dot(wi).abs();
        if !(cos > 1e-7) {
            return None;
        }
        let pdf = pdf_area * d2 / cos;
        if !(pdf > 0.0) || !pdf.is_finite() {
            return None;
        }
        Some(ShapeSample {
            p: p_light,
            n,
            wi,
            distance: d2 * inv_distance,
            pdf,
        })
    }
}

/// Converts an area density at `p_light` (unit normal `n_light`) into the solid-angle
/// density seen from `p_ref`: `pdf_area · d² / |cos θ_light|` (0 when degenerate).
pub fn area_to_solid_angle(pdf_area: f32, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32 {
    let d = p_light - p_ref;
    let d2 = d.length_squared();
    if !(d2 > 0.0) {
        return 0.0;
    }
    let cos = (n_light.dot(d) / d2.sqrt()).abs();
    if !(cos > 1e-7) {
        return 0.0;
    }
    let pdf = pdf_area * d2 / cos;
    if pdf.is_finite() { pdf } else { 0.0 }
}
