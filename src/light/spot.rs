//! The course's spot light: a point light limited to a cone with a quartic fall-off.

use super::point::delta_towards;
use super::{LightSample, LightSource};
use crate::math::{PI, luminance};
use glam::{Vec2, Vec3};

/// A spot light. Full intensity inside the fall-off cone, zero outside the
/// coverage cone, and `((cos α − cos_cov) / (cos_fall − cos_cov))⁴` between,
/// where α is the angle between `direction` and the ray from the light.
#[derive(Clone, Copy, Debug)]
pub struct SpotLight {
    pub position: Vec3,
    /// Unit axis of the cone (where the light shines).
    pub direction: Vec3,
    pub intensity: Vec3,
    pub cos_coverage: f32,
    pub cos_falloff: f32,
}

impl SpotLight {
    /// Half-angles in degrees. A fall-off angle larger than the coverage angle is
    /// clamped to it (hard edge). `None` for a zero direction.
    pub fn new(
        position: Vec3,
        direction: Vec3,
        intensity: Vec3,
        coverage_deg: f32,
        falloff_deg: f32,
    ) -> Option<Self> {
        let direction = direction.try_normalize()?;
        let cov = coverage_deg.clamp(0.0, 180.0).to_radians();
        let fall = falloff_deg.clamp(0.0, 180.0).to_radians().min(cov);
        Some(SpotLight {
            position,
            direction,
            intensity,
            cos_coverage: cov.cos(),
            cos_falloff: fall.cos(),
        })
    }

    /// Angular attenuation for the unit direction `w` leaving the light.
    pub fn falloff(&self, w: Vec3) -> f32 {
        let c = self.direction.dot(w);
        if c < self.cos_coverage {
            return 0.0;
        }
        if c >= self.cos_falloff {
            return 1.0;
        }
        let span = self.cos_falloff - self.cos_coverage;
        if !(span > 0.0) {
            return 1.0;
        }
        let s = ((c - self.cos_coverage) / span).clamp(0.0, 1.0);
        let s2 = s * s;
        s2 * s2
    }
}

impl LightSource for SpotLight {
    /// Delta sample: `li = intensity · falloff / d²`, pdf 1; `None` outside the cone.
    fn sample_li(&self, p: Vec3, _u: Vec2) -> Option<LightSample> {
        let mut s = delta_towards(self.position, p, self.intensity)?;
        let f = self.falloff(-s.wi);
        if f <= 0.0 {
            return None;
        }
        s.li *= f;
        Some(s)
    }

    fn pdf_li(&self, _p_ref: Vec3, _p_light: Vec3, _n_light: Vec3) -> f32 {
        0.0
    }

    fn le(&self, _dir: Vec3, _front_face: bool) -> Vec3 {
        Vec3::ZERO
    }

    /// Approximate flux: intensity over the cone up to the middle of the fall-off band.
    fn power(&self, _scene_radius: f32) -> f32 {
        let c = 0.5 * (self.cos_coverage + self.cos_falloff);
        2.0 * PI * (1.0 - c) * luminance(self.intensity)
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
    fn quartic_falloff_between_the_cones() {
        let l = SpotLight::new(Vec3::ZERO, -Vec3::Z, Vec3::ONE, 30.0, 10.0).unwrap();
        assert_eq!(l.falloff(-Vec3::Z), 1.0);
        let at = |deg: f32| {
            let a = deg.to_radians();
            l.falloff(Vec3::new(a.sin(), 0.0, -a.cos()))
        };
        assert_eq!(at(31.0), 0.0);
        assert_eq!(at(9.0), 1.0);
        let c = 20f32.to_radians().cos();
        let expect = ((c - 30f32.to_radians().cos())
            / (10f32.to_radians().cos() - 30f32.to_radians().cos()))
        .powi(4);
        assert!((at(20.0) - expect).abs() < 1e-5);
        assert!(at(25.0) < at(20.0) && at(20.0) < at(15.0));
        // A point behind the spot gets nothing.
        assert!(l.sample_li(Vec3::new(0.0, 0.0, 1.0), Vec2::ZERO).is_none());
        assert!(l.sample_li(Vec3::new(0.0, 0.0, -1.0), Vec2::ZERO).is_some());
    }
}
