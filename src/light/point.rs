//! Delta lights without extent: the isotropic point light and the directional light.

use super::{LightSample, LightSource};
use crate::math::{PI, luminance};
use glam::{Vec2, Vec3};

/// An isotropic point light of radiant intensity `intensity` (W/sr per channel).
#[derive(Clone, Copy, Debug)]
pub struct PointLight {
    pub position: Vec3,
    pub intensity: Vec3,
}

impl LightSource for PointLight {
    /// The delta sample towards the light: `li` is the irradiance factor
    /// `intensity / d²` (multiply by the BSDF and the cosine at `p`), `pdf` is 1.
    fn sample_li(&self, p: Vec3, _u: Vec2) -> Option<LightSample> {
        delta_towards(self.position, p, self.intensity)
    }

    fn pdf_li(&self, _p_ref: Vec3, _p_light: Vec3, _n_light: Vec3) -> f32 {
        0.0
    }

    fn le(&self, _dir: Vec3, _front_face: bool) -> Vec3 {
        Vec3::ZERO
    }

    /// Emitted flux (luminance): `4π · I`.
    fn power(&self, _scene_radius: f32) -> f32 {
        4.0 * PI * luminance(self.intensity)
    }

    fn is_delta(&self) -> bool {
        true
    }

    fn can_be_hit(&self) -> bool {
        false
    }
}

/// The sample of a delta light at `position` with intensity `intensity` (already
/// attenuated by any angular fall-off) as seen from `p`.
pub(super) fn delta_towards(position: Vec3, p: Vec3, intensity: Vec3) -> Option<LightSample> {
    let d = position - p;
    let d2 = d.length_squared();
    if !(d2 > 0.0) || !d2.is_finite() || intensity == Vec3::ZERO {
        return None;
    }
    let distance = d2.sqrt();
    Some(LightSample {
        wi: d / distance,
        distance,
        li: intensity / d2,
        pdf: 1.0,
        delta: true,
    })
}

/// Light arriving everywhere from one direction (a sun at infinity).
#[derive(Clone, Copy, Debug)]
pub struct DirectionalLight {
    /// Unit direction in which the light travels.
    pub direction: Vec3,
    /// Radiance as the course defines it: the irradiance factor on a surface
    /// facing the light (multiplied by the cosine at the receiver).
    pub radiance: Vec3,
}

impl DirectionalLight {
    /// `None` for a zero direction.
    pub fn new(direction: Vec3, radiance: Vec3) -> Option<Self> {
        let direction = direction.try_normalize()?;
        Some(DirectionalLight {
            direction,
            radiance,
        })
    }
}

impl LightSource for DirectionalLight {
    /// The delta sample: `wi = −direction`, infinite distance, `li = radiance`, pdf 1.
    fn sample_li(&self, _p: Vec3, _u: Vec2) -> Option<LightSample> {
        if self.radiance == Vec3::ZERO {
            return None;
        }
        Some(LightSample {
            wi: -self.direction,
            distance: f32::INFINITY,
            li: self.radiance,
            pdf: 1.0,
            delta: true,
        })
    }

    fn pdf_li(&self, _p_ref: Vec3, _p_light: Vec3, _n_light: Vec3) -> f32 {
        0.0
    }

    fn le(&self, _dir: Vec3, _front_face: bool) -> Vec3 {
        Vec3::ZERO
    }

    /// Flux through a disk of radius `scene_radius` facing the light.
    fn power(&self, scene_radius: f32) -> f32 {
        PI * scene_radius * scene_radius * luminance(self.radiance)
    }

    fn is_delta(&self) -> bool {
        true
    }

    fn can_be_hit(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_falls_off_with_distance_squared() {
        let l = PointLight {
            position: Vec3::new(0.0, 0.0, 2.0),
            intensity: Vec3::splat(8.0),
        };
        let s = l.sample_li(Vec3::ZERO, Vec2::ZERO).unwrap();
        assert!((s.wi - Vec3::Z).length() < 1e-6);
        assert!((s.distance - 2.0).abs() < 1e-6);
        assert!((s.li - Vec3::splat(2.0)).length() < 1e-6);
        assert!(s.delta && s.pdf == 1.0);
        assert!(l.sample_li(l.position, Vec2::ZERO).is_none());
    }

    #[test]
    fn directional_light_comes_from_minus_direction() {
        let l = DirectionalLight::new(Vec3::new(0.0, -2.0, 0.0), Vec3::ONE).unwrap();
        let s = l.sample_li(Vec3::ZERO, Vec2::ZERO).unwrap();
        assert!((s.wi - Vec3::Y).length() < 1e-6 && s.distance.is_infinite());
        assert!(DirectionalLight::new(Vec3::ZERO, Vec3::ONE).is_none());
    }
}
