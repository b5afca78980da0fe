//! The one interface every light answers ([`LightSource`]), and the one sample
//! type it returns ([`LightSample`]).
//!
//! Each light kind implements the trait in its own file; [`Light`](super::Light)
//! is the closed enum over them (pbrt's tagged pointer) and dispatches each
//! method in one place. Adding a light means its file, its enum variant and one
//! line of that dispatch.

use glam::{Vec2, Vec3};

/// What every light can be asked, in world space.
pub trait LightSource {
    /// A light sample as seen from world point `p` with the 2D sample `u`:
    /// `None` when it carries no light (outside a spot cone, the back of a
    /// one-sided mesh light, degenerate geometry). Delta lights ignore `u`.
    fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample>;

    /// Solid-angle pdf with which `sample_li(p_ref, ·)` produces the direction
    /// towards `p_light` (world point on the light, unit normal `n_light` there,
    /// either orientation). For the environment, `p_light − p_ref` is the
    /// direction. Zero for delta lights.
    fn pdf_li(&self, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32;

    /// Radiance the light sends back along a ray of world direction `dir` that
    /// ends on it: on its surface, seen from the side of its geometric normal
    /// (`front_face`) or the back; for the environment, the ray escaping the
    /// scene (`front_face` is ignored). Zero for delta lights, which no ray meets.
    fn le(&self, dir: Vec3, front_face: bool) -> Vec3;

    /// Approximate emitted flux (luminance, W) for the light sampler;
    /// `scene_radius` (world units) sizes lights at infinity.
    fn power(&self, scene_radius: f32) -> f32;

    /// Point, spot and directional lights: a single direction per point, so no
    /// MIS and no ray ever hits them.
    fn is_delta(&self) -> bool;

    /// True when a ray can reach the light by itself (scene-object lights, the
    /// environment), so BSDF sampling competes with light sampling for it.
    /// False for delta lights and for the course's `AreaLight`, which is not
    /// scene geometry.
    fn can_be_hit(&self) -> bool;
}

/// A light sample towards a shading point: the one type every
/// [`LightSource::sample_li`] returns.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// World-space unit direction from the shading point towards the light.
    pub wi: Vec3,
    /// Distance to the sampled point (`f32::INFINITY` for directional/environment).
    pub distance: f32,
    /// Incident radiance (or, for delta lights, intensity / d² irradiance factor)
    /// before dividing by `pdf`.
    pub li: Vec3,
    /// Solid-angle pdf of `wi` (1 for delta lights).
    pub pdf: f32,
    /// Point and direction lights: no MIS, no BSDF hit possible.
    pub delta: bool,
}

impl LightSample {
    /// The sample of a surface light: the sampled point `s` with emitted radiance `li`.
    pub fn on_surface(s: super::ShapeSample, li: Vec3) -> Self {
        LightSample {
            wi: s.wi,
            distance: s.distance,
            li,
            pdf: s.pdf,
            delta: false,
        }
    }

    /// The point the sample reached, seen from `p` (`None` for lights at infinity).
    pub fn point_from(&self, p: Vec3) -> Option<Vec3> {
        self.distance
            .is_finite()
            .then(|| p + self.wi * self.distance)
    }
}
