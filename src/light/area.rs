//! The parallelogram area light (`AreaLight`): not a scene object, emits on both sides.

use super::{LightSample, LightSource, ShapeSample, area_to_solid_angle};
use crate::math::{PI, luminance};
use glam::{Vec2, Vec3};

/// A parallelogram `center ± edge_u/2 ± edge_v/2` emitting `radiance` from both faces.
#[derive(Clone, Copy, Debug)]
pub struct AreaLight {
    pub center: Vec3,
    pub edge_u: Vec3,
    pub edge_v: Vec3,
    /// Unit normal `edge_u × edge_v` (emission is two-sided, so only for cosines).
    pub normal: Vec3,
    /// World-space area.
    pub area: f32,
    pub radiance: Vec3,
}

impl AreaLight {
    /// `None` for a degenerate (zero-area or non-finite) parallelogram.
    pub fn new(center: Vec3, edge_u: Vec3, edge_v: Vec3, radiance: Vec3) -> Option<Self> {
        let c = edge_u.cross(edge_v);
        let area = c.length();
        if !(area > 0.0) || !area.is_finite() || !center.is_finite() {
            return None;
        }
        Some(AreaLight {
            center,
            edge_u,
            edge_v,
            normal: c / area,
            area,
            radiance,
        })
    }

    /// Uniform point on the parallelogram (area pdf `1/area`), converted to the
    /// solid-angle pdf seen from `p`.
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<ShapeSample> {
        let pl = self.center + (u.x - 0.5) * self.edge_u + (u.y - 0.5) * self.edge_v;
        ShapeSample::from_area(p, pl, self.normal, 1.0 / self.area)
    }
}

impl LightSource for AreaLight {
    fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        Some(LightSample::on_surface(self.sample(p, u)?, self.radiance))
    }

    /// Solid-angle pdf of `sample` producing the direction to `p_light` (normal `n_light`).
    fn pdf_li(&self, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32 {
        area_to_solid_angle(1.0 / self.area, p_ref, p_light, n_light)
    }

    /// Both faces emit `radiance` (though no ray meets an `AreaLight`).
    fn le(&self, _dir: Vec3, _front_face: bool) -> Vec3 {
        self.radiance
    }

    /// Flux from both faces: `2 · π · area · L`.
    fn power(&self, _scene_radius: f32) -> f32 {
        2.0 * PI * self.area * luminance(self.radiance)
    }

    fn is_delta(&self) -> bool {
        false
    }

    /// Not scene geometry: only light sampling finds it.
    fn can_be_hit(&self) -> bool {
        false
    }
}
