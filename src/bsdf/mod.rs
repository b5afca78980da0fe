//! Reflection models of the course: the Phong/Blinn-Phong family (original,
//! modified, normalized) and Torrance-Sparrow, plus the smooth specular lobes
//! (mirror, dielectric, conductor) that materials build.
//!
//! Directions point away from the surface. One name per quantity:
//! `eval` is the BRDF value f(wo, wi) itself (per steradian, no cosine;
//! [`SmoothBrdf::eval`](brdf::SmoothBrdf::eval)), `eval_cos` is f(wo, wi)·|cos θi|,
//! what the estimators multiply by radiance ([`Bsdf::eval_cos`] in world space,
//! `SmoothBrdf::eval_cos` in the local shading frame, normal = +z); `pdf` is a
//! solid-angle density.

// `!(x > 0.0)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// The BRDF families of the course.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BrdfKind {
    OriginalPhong,
    ModifiedPhong,
    OriginalBlinnPhong,
    ModifiedBlinnPhong,
    TorranceSparrow,
}

/// A `<BRDFs>` entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrdfParams {
    pub kind: BrdfKind,
    pub exponent: f32,
    /// `normalized="true"`: energy-normalised variant.
    pub normalized: bool,
    /// Torrance-Sparrow `kdfresnel="true"`: scale the diffuse part by (1 − F).
    pub kd_fresnel: bool,
    /// 2018–19 Torrance-Sparrow `RefractiveIndex` child (else the material's).
    pub refractive_index: Option<f32>,
}

pub mod brdf;
pub mod fresnel;
pub mod specular;
#[cfg(test)]
mod tests;

pub use brdf::SmoothBrdf;

use crate::math::{Frame, warp};
use glam::{Vec2, Vec3};

/// How the path tracer picks continuation directions from the smooth part of a BSDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SamplingStrategy {
    /// Uniform over the hemisphere of the shading normal (the course's default).
    Uniform,
    /// Cosine-weighted (the course's `ImportanceSampling`).
    Cosine,
    /// Proportional to the BRDF's lobes (diffuse and glossy mixture).
    Brdf,
}

/// A delta (perfectly smooth, or roughness-perturbed) specular component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpecularLobe {
    /// Reflection weighted by `reflectance`.
    Mirror { reflectance: Vec3 },
    /// Fresnel-weighted reflection and refraction; `eta` = inside / outside index.
    Dielectric { eta: f32 },
    /// Conductor Fresnel (η, k) times `reflectance` (the material's MirrorReflectance).
    Conductor { eta: f32, k: f32, reflectance: Vec3 },
}

/// One deterministic specular branch (the classic ray tracer follows all of them).
#[derive(Clone, Copy, Debug)]
pub struct SpecularBranch {
    /// World-space unit direction of the continued ray.
    pub wi: Vec3,
    /// Throughput multiplier of that ray (Fresnel × reflectance).
    pub weight: Vec3,
    /// True when the ray crosses the surface (refraction).
    pub transmitted: bool,
}

/// The specular branches of one vertex (at most two: reflection and
/// refraction), held inline: the classic tracer asks for them at every
/// specular hit, and a `Vec` cost a heap allocation each time. Reads as a
/// slice (`len`, `iter`, indexing) and iterates by value.
#[derive(Clone, Copy, Debug)]
pub struct SpecularBranches {
    items: [SpecularBranch; 2],
    len: usize,
}

impl SpecularBranches {
    /// No branch.
    pub const NONE: SpecularBranches = SpecularBranches {
        items: [SpecularBranch {
            wi: Vec3::ZERO,
            weight: Vec3::ZERO,
            transmitted: false,
        }; 2],
        len: 0,
    };

    /// Appends `b`; a third branch is dropped (no lobe has one).
    fn push(&mut self, b: SpecularBranch) {
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }
}

impl std::ops::Deref for SpecularBranches {
    type Target = [SpecularBranch];

    fn deref(&self) -> &[SpecularBranch] {
        &self.items[..self.len]
    }
}

impl IntoIterator for SpecularBranches {
    type Item = SpecularBranch;
    type IntoIter = std::iter::Take<std::array::IntoIter<SpecularBranch, 2>>;

    fn into_iter(self) -> Self::IntoIter {
        self.items.into_iter().take(self.len)
    }
}

/// A sampled direction.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// World-space unit direction.
    pub wi: Vec3,
    /// `f · |cos θi| / pdf` (for delta lobes: the lobe's weight / its pick probability).
    pub weight: Vec3,
    /// Solid-angle pdf (for delta lobes: the discrete pick probability).
    pub pdf: f32,
    pub delta: bool,
    pub transmitted: bool,
}

/// The BSDF at one shading point: a smooth part (diffuse + glossy BRDF) and an
/// optional specular lobe. Built by `material::Material::bsdf`.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    /// Shading frame (n = shading normal, facing the incoming ray's side).
    pub frame: Frame,
    /// Unit geometric normal on the same side as `frame.n`.
    pub ng: Vec3,
    pub kd: Vec3,
    pub ks: Vec3,
    /// The BRDF of the smooth part; `None` = the classic Blinn-Phong with `phong_exponent`.
    pub brdf: Option<BrdfParams>,
    pub phong_exponent: f32,
    /// Index of refraction for Torrance-Sparrow's Fresnel term.
    pub refraction_index: f32,
    /// The material's AbsorptionIndex (extinction coefficient k; 0: none), for
    /// Torrance-Sparrow's Fresnel term (see [`SmoothBrdf::for_material`]).
    pub absorption_index: f32,
    pub specular: Option<SpecularLobe>,
    /// Glossy perturbation of specular branches (0 = perfect).
    pub roughness: f32,
    /// True when `wo` is on the side the surface's outward normal points to
    /// (outside a dielectric). Decides the relative index of refraction.
    pub front_face: bool,
}

impl Default for Bsdf {
    /// A black BSDF around +z (outside, no specular lobe); fill in what you need.
    fn default() -> Self {
        Bsdf {
            frame: Frame::from_normal(Vec3::Z),
            ng: Vec3::Z,
            kd: Vec3::ZERO,
            ks: Vec3::ZERO,
            brdf: None,
            phong_exponent: 1.0,
            refraction_index: 1.0,
            absorption_index: 0.0,
            specular: None,
            roughness: 0.0,
            front_face: true,
        }
    }
}

/// Selection weight of a colour: its average component (never negative).
#[inline]
fn pick_weight(c: Vec3) -> f32 {
    let w = (c.x + c.y + c.z) / 3.0;
    if w.is_finite() { w.max(0.0) } else { 0.0 }
}

/// Selection weight of a smooth part `smooth` against specular branches: its
/// albedo estimate, at least 1e-4 when it is non-zero at all (`has_smooth`),
/// else 0.
pub fn smooth_pick_weight(smooth: &SmoothBrdf, has_smooth: bool) -> f32 {
    if has_smooth {
        let (d, g) = smooth.lobe_weights();
        (d + g).max(1e-4)
    } else {
        0.0
    }
}

impl Bsdf {
    /// The smooth part as a local-frame model.
    pub fn smooth(&self) -> SmoothBrdf {
        SmoothBrdf::for_material(
            self.kd,
            self.ks,
            self.brdf,
            self.phong_exponent,
            self.refraction_index,
            self.absorption_index,
        )
    }

    /// `f(wo, wi) · |cos θi|` of the smooth part, world-space unit vectors
    /// pointing away from the surface; θi is measured from the shading normal.
    /// Zero when either direction is below the geometric or the shading surface.
    pub fn eval_cos(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if !(wo.dot(self.ng) > 0.0 && wi.dot(self.ng) > 0.0 && self.has_smooth()) {
            return Vec3::ZERO;
        }
        let (lo, li) = (self.frame.to_local(wo), self.frame.to_local(wi));
        self.smooth().eval_cos(lo, li)
    }

    /// Solid-angle density with which [`sample`](Self::sample) returns `wi` through
    /// the smooth part: P(pick the smooth part) × the strategy's density. Zero when
    /// either direction is below the geometric or the shading surface.
    pub fn pdf(&self, wo: Vec3, wi: Vec3, strategy: SamplingStrategy) -> f32 {
        if !(wo.dot(self.ng) > 0.0 && wi.dot(self.ng) > 0.0) {
            return 0.0;
        }
        let (lo, li) = (self.frame.to_local(wo), self.frame.to_local(wi));
        if !(lo.z > 0.0 && li.z > 0.0) {
            return 0.0;
        }
        let p_smooth = self.smooth_probability(wo);
        if p_smooth == 0.0 {
            return 0.0;
        }
        p_smooth * self.strategy_pdf(lo, li, strategy)
    }

    fn strategy_pdf(&self, lo: Vec3, li: Vec3, strategy: SamplingStrategy) -> f32 {
        match strategy {
            SamplingStrategy::Uniform => warp::uniform_hemisphere_pdf(li),
            SamplingStrategy::Cosine => warp::cosine_hemisphere_pdf(li),
            SamplingStrategy::Brdf => self.smooth().pdf_mixture(lo, li),
        }
    }

    /// Probability that [`sample`](Self::sample) picks the smooth part at `wo`:
    /// smooth albedo estimate against the ideal specular branch weights.
    pub fn smooth_probability(&self, wo: Vec3) -> f32 {
        let ws = self.smooth_pick_weight();
        let Some(lobe) = &self.specular else {
            return if ws > 0.0 { 1.0 } else { 0.0 };
        };
        let (branches, _) =
            specular::ideal_branches(lobe, self.specular_normal(wo), wo, self.front_face);
        let wspec: f32 = branches
            .iter()
            .flatten()
            .map(|b| pick_weight(b.weight))
            .sum();
        if ws + wspec > 0.0 {
            ws / (ws + wspec)
        } else {
            0.0
        }
    }

    /// Selection weight of the smooth part against the specular branches: its
    /// albedo estimate, at least 1e-4 when it is non-zero at all.
    fn smooth_pick_weight(&self) -> f32 {
        smooth_pick_weight(&self.smooth(), self.has_smooth())
    }

    /// The normal specular lobes reflect about: the shading normal, or the
    /// geometric one when `wo` lies below the shading surface.
    fn specular_normal(&self, wo: Vec3) -> Vec3 {
        if wo.dot(self.frame.n) > 0.0 {
            self.frame.n
        } else {
            self.ng
        }
    }

    /// Samples the whole BSDF: the smooth part with `strategy`, or one specular
    /// branch, picked by `uc` with probability ∝ weight (see
    /// [`smooth_probability`](Self::smooth_probability)); `u` drives the direction
    /// (or the roughness perturbation). `None` when nothing is sampled (black BSDF,
    /// direction below the surface).
    pub fn sample(
        &self,
        wo: Vec3,
        uc: f32,
        u: Vec2,
        strategy: SamplingStrategy,
    ) -> Option<BsdfSample> {
        if !(wo.dot(self.ng) > 0.0) {
            return None;
        }
        if self.specular.is_none() {
            // No specular branch to choose against: the smooth part, if any.
            return if self.has_smooth() {
                self.sample_smooth(wo, u, strategy, 1.0)
            } else {
                None
            };
        }
        let ws = self.smooth_pick_weight();
        let (branches, count) = match &self.specular {
            Some(lobe) => {
                specular::ideal_branches(lobe, self.specular_normal(wo), wo, self.front_face)
            }
            None => ([None, None], 0),
        };
        let weights = [0, 1].map(|i| branches[i].map_or(0.0, |b| pick_weight(b.weight)));
        let total = ws + weights[0] + weights[1];
        if !(total > 0.0) {
            return None;
        }
        let mut x = uc.clamp(0.0, 1.0) * total;
        if x < ws || count == 0 {
            return self.sample_smooth(wo, u, strategy, ws / total);
        }
        x -= ws;
        let i = if x < weights[0] || count == 1 { 0 } else { 1 };
        let b = branches[i]?;
        let prob = weights[i] / total;
        let wi = specular::perturb(b.wi, self.roughness, u);
        let side = wi.dot(self.ng);
        if (b.transmitted && side >= 0.0) || (!b.transmitted && side <= 0.0) {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: b.weight / prob,
            pdf: prob,
            delta: true,
            transmitted: b.transmitted,
        })
    }

    fn sample_smooth(
        &self,
        wo: Vec3,
        u: Vec2,
        strategy: SamplingStrategy,
        p_smooth: f32,
    ) -> Option<BsdfSample> {
        let lo = self.frame.to_local(wo);
        if !(lo.z > 0.0) || !(p_smooth > 0.0) {
            return None;
        }
        let smooth = self.smooth();
        let li = match strategy {
            SamplingStrategy::Uniform => warp::uniform_hemisphere(u),
            SamplingStrategy::Cosine => warp::cosine_hemisphere(u),
            SamplingStrategy::Brdf => smooth.sample_mixture(lo, u)?,
        };
        if !(li.z > 0.0) {
            return None;
        }
        let wi = self.frame.to_world(li);
        if !(wi.dot(self.ng) > 0.0) {
            return None;
        }
        let pdf = p_smooth * self.strategy_pdf(lo, li, strategy);
        if !(pdf > 0.0) || !pdf.is_finite() {
            return None;
        }
        let weight = smooth.eval_cos(lo, li) / pdf;
        if !weight.is_finite() {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight,
            pdf,
            delta: false,
            transmitted: false,
        })
    }

    /// True when the smooth part is non-zero (light sampling is worthwhile).
    pub fn has_smooth(&self) -> bool {
        self.kd != Vec3::ZERO || self.ks != Vec3::ZERO
    }

    /// All specular branches at world direction `wo` (0, 1 or 2), directions in
    /// world space. `u` drives the roughness perturbation (the same `u` perturbs
    /// both branches). A perturbed direction that ends up on the wrong side of the
    /// geometric surface drops its branch. Weights: mirror → MirrorReflectance;
    /// dielectric → F and 1 − F (no η² radiance scaling, as in the course);
    /// conductor → F(η, k) × MirrorReflectance.
    pub fn specular_branches(&self, wo: Vec3, u: Vec2) -> SpecularBranches {
        let mut out = SpecularBranches::NONE;
        let Some(lobe) = &self.specular else {
            return out;
        };
        if !(wo.dot(self.ng) > 0.0) {
            return out;
        }
        let (branches, _) =
            specular::ideal_branches(lobe, self.specular_normal(wo), wo, self.front_face);
        for b in branches.into_iter().flatten() {
            let wi = specular::perturb(b.wi, self.roughness, u);
            let side = wi.dot(self.ng);
            let ok = if b.transmitted {
                side < 0.0
            } else {
                side > 0.0
            };
            if ok {
                out.push(SpecularBranch {
                    wi,
                    weight: b.weight,
                    transmitted: b.transmitted,
                });
            }
        }
        out
    }
}
