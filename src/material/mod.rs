//! Materials as the scene describes them, and the BSDF they build at a hit.

use crate::bsdf::{BrdfParams, Bsdf, SpecularLobe};
use crate::geometry::SurfaceInteraction;
use crate::math::Frame;
use glam::Vec3;

/// The course's material types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MaterialKind {
    /// Ambient + diffuse + specular (Blinn-Phong, or the BRDF if one is given).
    #[default]
    Plain,
    Mirror,
    Dielectric,
    Conductor,
}

/// A `<Material>`. Reflectances are linear RGB in [0, 1] (already degammaed when
/// the material says `degamma="true"`).
#[derive(Clone, Debug, Default)]
pub struct Material {
    pub kind: MaterialKind,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub mirror: Vec3,
    pub phong_exponent: f32,
    pub refraction_index: f32,
    /// Beer–Lambert absorption per unit distance inside dielectrics.
    pub absorption_coefficient: Vec3,
    /// Conductor extinction coefficient k.
    pub absorption_index: f32,
    /// Glossy perturbation of reflected/refracted directions (0: perfect).
    pub roughness: f32,
    /// The material's BRDF; `None` means the classic Blinn-Phong.
    pub brdf: Option<BrdfParams>,
}

impl Material {
    /// The specular lobe of this material type (`None` for plain materials).
    /// Dielectric: `eta` = RefractionIndex (inside / outside); conductor: η =
    /// RefractionIndex, k = AbsorptionIndex, times MirrorReflectance.
    pub fn specular_lobe(&self) -> Option<SpecularLobe> {
        match self.kind {
            MaterialKind::Plain => None,
            MaterialKind::Mirror => Some(SpecularLobe::Mirror {
                reflectance: self.mirror,
            }),
            MaterialKind::Dielectric => Some(SpecularLobe::Dielectric {
                eta: self.refraction_index,
            }),
            MaterialKind::Conductor => Some(SpecularLobe::Conductor {
                eta: self.refraction_index,
                k: self.absorption_index,
                reflectance: self.mirror,
            }),
        }
    }

    /// The BSDF at `si` with diffuse and specular reflectances `kd`, `ks` (the
    /// material's own, or what textures made of them). The shading frame is built
    /// around `si.ns` with its `s` axis along `si.dpdu`.
    pub fn bsdf(&self, si: &SurfaceInteraction, kd: Vec3, ks: Vec3) -> Bsdf {
        // A dielectric's diffuse/glossy coat sits on its outside. Seen from inside
        // the medium only the interface acts (Fresnel reflection and refraction sum
        // to one); adding the coat there too would gain energy at every inner
        // bounce, which untruncated (Russian-roulette) paths turn into fireflies.
        let (kd, ks) = if self.kind == MaterialKind::Dielectric && !si.front_face {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            (kd, ks)
        };
        Bsdf {
            // Every BRDF of the course is isotropic: the tangent's direction
            // does not matter, so take the frame that needs no square root.
            frame: Frame::from_normal(si.ns),
            ng: si.ng,
            kd,
            ks,
            brdf: self.brdf,
            phong_exponent: self.phong_exponent,
            refraction_index: self.refraction_index,
            absorption_index: self.absorption_index,
            specular: self.specular_lobe(),
            roughness: self.roughness,
            front_face: si.front_face,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn hit(front_face: bool) -> SurfaceInteraction {
        SurfaceInteraction {
            p: Vec3::ZERO,
            ng: Vec3::Z,
            ns: Vec3::Z,
            uv: Vec2::ZERO,
            p_object: Vec3::ZERO,
            dpdu: Vec3::X,
            dpdv: Vec3::Y,
            wo: Vec3::Z,
            front_face,
            t: 1.0,
            object: 0,
            prim: 0,
        }
    }

    /// The coat of a dielectric acts only outside: from inside, the sampled
    /// weights of reflection + refraction may not exceed one (no energy gain).
    #[test]
    fn dielectric_coat_is_outside_only() {
        let glass = Material {
            kind: MaterialKind::Dielectric,
            specular: Vec3::splat(0.3),
            refraction_index: 2.0,
            ..Default::default()
        };
        let outside = glass.bsdf(&hit(true), glass.diffuse, glass.specular);
        assert!(outside.has_smooth());
        let inside = glass.bsdf(&hit(false), glass.diffuse, glass.specular);
        assert!(!inside.has_smooth());
        let wo = Vec3::new(0.3, 0.0, 1.0).normalize();
        let total: Vec3 = inside
            .specular_branches(wo, Vec2::splat(0.5))
            .iter()
            .map(|b| b.weight)
            .sum();
        assert!(total.max_element() <= 1.0 + 1e-5, "{total}");
    }

    /// A 2022 metal (RefractionIndex + AbsorptionIndex under Torrance-Sparrow)
    /// hands its extinction coefficient to the BSDF's Fresnel term.
    #[test]
    fn absorption_index_reaches_the_brdf() {
        let gold = Material {
            refraction_index: 0.37,
            absorption_index: 2.82,
            ..Default::default()
        };
        let b = gold.bsdf(&hit(true), Vec3::ZERO, Vec3::ONE);
        assert_eq!((b.refraction_index, b.absorption_index), (0.37, 2.82));
    }
}
