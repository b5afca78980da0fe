//! The smooth (diffuse + glossy) reflection models of the course, in the local
//! shading frame (normal = +z, both directions pointing away from the surface).
//!
//! With p the exponent, α_r the angle between `wo` and the mirror image of `wi`,
//! α_h the angle between the normal and the half vector:
//!
//! | model | f(wo, wi) |
//! |---|---|
//! | Original Phong | kd + ks cos^p α_r / cos θi |
//! | Modified Phong | kd + ks cos^p α_r (normalized: kd/π + ks (p+2)/(2π) cos^p α_r) |
//! | Original Blinn-Phong | kd + ks cos^p α_h / cos θi (the classic ray tracer's shading) |
//! | Modified Blinn-Phong | kd + ks cos^p α_h (normalized: kd/π + ks (p+8)/(8π) cos^p α_h) |
//! | Torrance-Sparrow | kd/π + ks D F G / (4 cos θi cos θo), D = (p+2)/(2π) cos^p α_h |
//!
//! Torrance-Sparrow uses Cook-Torrance's G = min(1, 2 cosα_h cosθo / (wo·h),
//! 2 cosα_h cosθi / (wo·h)) and F at β = ∠(wo, h): the exact conductor Fresnel
//! when the material has an AbsorptionIndex k > 0 (and the BRDF no
//! RefractiveIndex of its own), else Schlick's; with `kd_fresnel` the
//! diffuse part becomes (1 − F) kd / π. The course defines no normalized Original
//! variants; `normalized` is ignored for them.

use super::{BrdfKind, BrdfParams, fresnel};
use crate::math::{INV_2PI, INV_PI, PI, Vec2, Vec3, luminance, warp};

/// A smooth BRDF with its reflectances, ready to evaluate in the local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothBrdf {
    pub kd: Vec3,
    pub ks: Vec3,
    pub kind: BrdfKind,
    pub exponent: f32,
    pub normalized: bool,
    pub kd_fresnel: bool,
    /// Index of refraction of the Fresnel term (Torrance-Sparrow only).
    pub eta: f32,
    /// Extinction coefficient of the Fresnel term (Torrance-Sparrow only): 0
    /// means Schlick's approximation with `eta`, above 0 the exact conductor
    /// Fresnel of the complex index `eta + i·k`.
    pub k: f32,
}

impl SmoothBrdf {
    /// The model for a material's `brdf` (`None`: the classic Blinn-Phong, i.e.
    /// Original Blinn-Phong with `phong_exponent`). `material_eta` is the material's
    /// RefractionIndex, used when the BRDF has no RefractiveIndex of its own.
    /// Fresnel by Schlick's approximation; see [`for_material`](Self::for_material)
    /// for metals.
    pub fn new(
        kd: Vec3,
        ks: Vec3,
        brdf: Option<BrdfParams>,
        phong_exponent: f32,
        material_eta: f32,
    ) -> Self {
        Self::for_material(kd, ks, brdf, phong_exponent, material_eta, 0.0)
    }

    /// [`new`](Self::new) for a material that may carry an AbsorptionIndex
    /// `material_k` (2022 style: RefractionIndex and AbsorptionIndex on the
    /// material, e.g. gold 0.37 / 2.82). A Torrance-Sparrow BRDF on it uses the
    /// exact conductor Fresnel of `material_eta + i·material_k` when
    /// `material_k > 0`; a BRDF with its own RefractiveIndex (2018–19) keeps
    /// Schlick's approximation with that index, as does `material_k = 0`.
    pub fn for_material(
        kd: Vec3,
        ks: Vec3,
        brdf: Option<BrdfParams>,
        phong_exponent: f32,
        material_eta: f32,
        material_k: f32,
    ) -> Self {
        let k = match brdf {
            Some(b) if b.refractive_index.is_none() && material_k.is_finite() => {
                material_k.max(0.0)
            }
            _ => 0.0,
        };
        let (kind, exponent, normalized, kd_fresnel, eta) = match brdf {
            None => (
                BrdfKind::OriginalBlinnPhong,
                phong_exponent,
                false,
                false,
                material_eta,
            ),
            Some(b) => (
                b.kind,
                b.exponent,
                b.normalized,
                b.kd_fresnel,
                b.refractive_index.unwrap_or(material_eta),
            ),
        };
        let exponent = if exponent.is_finite() {
            exponent.max(0.0)
        } else {
            0.0
        };
        // An unset index (0) would make Schlick's R0 = 1; treat it as air (R0 = 0).
        let eta = if eta > 0.0 && eta.is_finite() {
            eta
        } else {
            1.0
        };
        SmoothBrdf {
            kd,
            ks,
            kind,
            exponent,
            normalized,
            kd_fresnel,
            eta,
            k,
        }
    }

    /// True when the glossy lobe is centred on the mirror direction of `wo`
    /// (Phong family) rather than on the half vector (Blinn-Phong, Torrance-Sparrow).
    fn phong_lobe(&self) -> bool {
        matches!(self.kind, BrdfKind::OriginalPhong | BrdfKind::ModifiedPhong)
    }

    /// True when the diffuse part is kd (not kd/π).
    fn diffuse_without_pi(&self) -> bool {
        match self.kind {
            BrdfKind::OriginalPhong | BrdfKind::OriginalBlinnPhong => true,
            BrdfKind::ModifiedPhong | BrdfKind::ModifiedBlinnPhong => !self.normalized,
            BrdfKind::TorranceSparrow => false,
        }
    }

    /// `f(wo, wi) · cos θi` for local unit vectors; zero unless both are above the surface.
    pub fn eval_cos(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let (co, ci) = (wo.z, wi.z);
        if !(co > 0.0 && ci > 0.0) {
            return Vec3::ZERO;
        }
        if self.ks == Vec3::ZERO && self.kind != BrdfKind::TorranceSparrow {
            // Diffuse only (the common case): skip the lobe's half vector and powf.
            let kd = if self.diffuse_without_pi() {
                self.kd
            } else {
                self.kd * INV_PI
            };
            let v = kd * ci;
            return if v.is_finite() {
                v.max(Vec3::ZERO)
            } else {
                Vec3::ZERO
            };
        }
        let p = self.exponent;
        let v = match self.kind {
            BrdfKind::OriginalPhong => self.kd * ci + self.ks * lobe_pow(cos_r(wo, wi), p),
            BrdfKind::ModifiedPhong => {
                let c = lobe_pow(cos_r(wo, wi), p);
                if self.normalized {
                    (self.kd * INV_PI + self.ks * ((p + 2.0) * INV_2PI * c)) * ci
                } else {
                    (self.kd + self.ks * c) * ci
                }
            }
            BrdfKind::OriginalBlinnPhong => self.kd * ci + self.ks * lobe_pow(cos_h(wo, wi), p),
            BrdfKind::ModifiedBlinnPhong => {
                let c = lobe_pow(cos_h(wo, wi), p);
                if self.normalized {
                    (self.kd * INV_PI + self.ks * ((p + 8.0) / (8.0 * PI) * c)) * ci
                } else {
                    (self.kd + self.ks * c) * ci
                }
            }
            BrdfKind::TorranceSparrow => self.torrance_sparrow_cos(wo, wi),
        };
        if v.is_finite() {
            v.max(Vec3::ZERO)
        } else {
            Vec3::ZERO
        }
    }

    /// `f(wo, wi)` itself (per steradian); zero unless both are above the surface.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if !(wi.z > 0.0) {
            return Vec3::ZERO;
        }
        let f = self.eval_cos(wo, wi) / wi.z;
        if f.is_finite() { f } else { Vec3::ZERO }
    }

    fn torrance_sparrow_cos(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let (co, ci) = (wo.z, wi.z);
        let Some(h) = (wo + wi).try_normalize() else {
            return Vec3::ZERO;
        };
        let nh = h.z.max(0.0);
        let oh = wo.dot(h);
        if !(oh > 0.0) {
            return Vec3::ZERO;
        }
        let p = self.exponent;
        let d = (p + 2.0) * INV_2PI * lobe_pow(nh, p);
        let f = self.fresnel(oh);
        let g = (2.0 * nh * co / oh).min(2.0 * nh * ci / oh).min(1.0);
        let kd = if self.kd_fresnel {
            self.kd * (1.0 - f)
        } else {
            self.kd
        };
        kd * (ci * INV_PI) + self.ks * (d * f * g / (4.0 * co))
    }

    /// Torrance-Sparrow's Fresnel term at `cos β = wo·h`: exact conductor
    /// Fresnel with an extinction coefficient, else Schlick's.
    fn fresnel(&self, cos_beta: f32) -> f32 {
        if self.k > 0.0 {
            fresnel::conductor_exact(cos_beta, self.eta, self.k)
        } else {
            fresnel::schlick(cos_beta, self.eta)
        }
    }

    /// Selection weights `(diffuse, glossy)` of the BRDF-proportional strategy:
    /// rough estimates of each part's directional albedo, from the parameters only.
    pub fn lobe_weights(&self) -> (f32, f32) {
        let p = self.exponent;
        let d = luminance(self.kd).max(0.0) * if self.diffuse_without_pi() { PI } else { 1.0 };
        let g = match self.kind {
            BrdfKind::OriginalPhong => 2.0 * PI / (p + 1.0),
            BrdfKind::ModifiedPhong if !self.normalized => 2.0 * PI / (p + 2.0),
            BrdfKind::OriginalBlinnPhong => 8.0 * PI / (p + 4.0),
            BrdfKind::ModifiedBlinnPhong if !self.normalized => 8.0 * PI / (p + 8.0),
            _ => 1.0,
        };
        let g = luminance(self.ks).max(0.0) * g;
        (
            if d.is_finite() { d } else { 0.0 },
            if g.is_finite() { g } else { 0.0 },
        )
    }

    /// Samples the glossy lobe: cos^p around the mirror direction (Phong family) or
    /// a cos^p-distributed half vector (the others). `None` below the surface.
    pub fn sample_glossy(&self, wo: Vec3, u: Vec2) -> Option<Vec3> {
        let local = power_cosine(u, self.exponent);
        let wi = if self.phong_lobe() {
            let r = Vec3::new(-wo.x, -wo.y, wo.z);
            crate::math::Frame::from_normal(r).to_world(local)
        } else {
            let oh = wo.dot(local);
            if !(oh > 0.0) {
                return None;
            }
            2.0 * oh * local - wo
        };
        (wi.z > 0.0 && wi.is_finite()).then(|| wi.normalize())
    }

    /// Solid-angle density of [`sample_glossy`](Self::sample_glossy).
    pub fn pdf_glossy(&self, wo: Vec3, wi: Vec3) -> f32 {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        let p = self.exponent;
        let pdf = if self.phong_lobe() {
            (p + 1.0) * INV_2PI * lobe_pow(cos_r(wo, wi), p)
        } else {
            let Some(h) = (wo + wi).try_normalize() else {
                return 0.0;
            };
            let oh = wo.dot(h);
            if !(oh > 0.0 && h.z > 0.0) {
                return 0.0;
            }
            (p + 1.0) * INV_2PI * lobe_pow(h.z, p) / (4.0 * oh)
        };
        if pdf.is_finite() { pdf } else { 0.0 }
    }

    /// Samples the BRDF-proportional mixture (cosine lobe for the diffuse part, the
    /// glossy lobe for the rest). `u.x` first picks the lobe and is then stretched
    /// back to [0, 1) for the direction.
    pub fn sample_mixture(&self, wo: Vec3, u: Vec2) -> Option<Vec3> {
        let pg = self.glossy_probability();
        let below_one = |x: f32| x.clamp(0.0, 1.0 - f32::EPSILON);
        if u.x < pg {
            self.sample_glossy(wo, Vec2::new(below_one(u.x / pg), u.y))
        } else {
            let x = below_one((u.x - pg) / (1.0 - pg));
            Some(warp::cosine_hemisphere(Vec2::new(x, u.y)))
        }
    }

    /// Density of [`sample_mixture`](Self::sample_mixture).
    pub fn pdf_mixture(&self, wo: Vec3, wi: Vec3) -> f32 {
        let pg = self.glossy_probability();
        let mut pdf = 0.0;
        if pg < 1.0 {
            pdf += (1.0 - pg) * warp::cosine_hemisphere_pdf(wi);
        }
        if pg > 0.0 {
            pdf += pg * self.pdf_glossy(wo, wi);
        }
        pdf
    }

    fn glossy_probability(&self) -> f32 {
        let (d, g) = self.lobe_weights();
        if d + g > 0.0 { g / (d + g) } else { 0.0 }
    }
}

/// `c^p` for a lobe cosine `c` in [0, 1] and exponent `p ≥ 0`, or 0 where it is
/// below 1e-12 (a skipped `powf`): `c^p = e^{p ln c} ≤ e^{−p (1 − c)}`, so
/// `p (1 − c) > 28` bounds it by e^{−28} ≈ 7e−13. Most directions of a sharp
/// lobe take the shortcut.
#[inline]
fn lobe_pow(c: f32, p: f32) -> f32 {
    if p * (1.0 - c) > 28.0 { 0.0 } else { c.powf(p) }
}

/// cos α_r, clamped at 0: `wo` against the mirror image of `wi` about +z.
#[inline]
fn cos_r(wo: Vec3, wi: Vec3) -> f32 {
    Vec3::new(-wi.x, -wi.y, wi.z).dot(wo).clamp(0.0, 1.0)
}

/// cos α_h, clamped at 0: the normal against the half vector.
#[inline]
fn cos_h(wo: Vec3, wi: Vec3) -> f32 {
    match (wo + wi).try_normalize() {
        Some(h) => h.z.clamp(0.0, 1.0),
        None => 0.0,
    }
}

/// A direction around +z with density (p+1)/(2π) cos^p θ.
fn power_cosine(u: Vec2, p: f32) -> Vec3 {
    let cos_t = u.x.powf(1.0 / (p + 1.0)).min(1.0);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

#[cfg(test)]
mod lobe_pow_tests {
    use super::lobe_pow;

    #[test]
    fn lobe_pow_is_powf_up_to_1e12() {
        for p in [0.0f32, 0.5, 1.0, 10.0, 90.0, 600.0, 1e4] {
            for i in 0..=1000 {
                let c = i as f32 / 1000.0;
                let (fast, exact) = (lobe_pow(c, p), c.powf(p));
                assert!((fast - exact).abs() <= 1e-12, "{c}^{p}: {fast} vs {exact}");
                if fast != 0.0 {
                    assert_eq!(fast, exact);
                }
            }
        }
        // The shortcut is taken where it matters (sharp lobes, off the peak).
        assert_eq!(lobe_pow(0.5, 90.0), 0.0);
        assert!(lobe_pow(0.999, 90.0) > 0.9);
    }
}
