//! The path tracer (course 2019 hw6, 2022 hw6) for cameras with
//! `<Renderer>PathTracing</Renderer>`.
//!
//! This module is the specification: [`PathTracer::li_reference`] traces one
//! path as pbrt-v4's `PathIntegrator::Li` reads, from the per-vertex steps below
//! (`on_miss`, `reach_surface`, `on_emitter_hit`, `sample_ld`, `roulette`,
//! `continue_path`); the batched engine renders run ([`super::wave`]) composes
//! the same steps and is tested against it sample by sample (`tests/path_wave.rs`).
//! The rules below are stated here once.
//!
//! One path per camera sample, built iteratively. At vertex `k` (reached after
//! `k` bounces) with throughput `β`:
//!
//! ```text
//! L += β · Le(wo) · w_bsdf        emitter hit (w = 1 for camera rays, delta bounces, no NEE)
//! L += β · f·|cos|·Li / p_light · w_light   NEE: one light ∝ power, shadow-tested
//! β *= f·|cos| / p_bsdf            continue with the BSDF sample
//! ```
//!
//! MIS between light and BSDF sampling uses the power heuristic; a vertex that
//! can no longer bounce (the last one of a truncated path) gives its light
//! sample full weight, since no BSDF sample from it exists.
//!
//! Depth semantics (they reproduce the official 2019 references per variant):
//! `MaxRecursionDepth` counts bounces. Without Russian roulette the path stops at
//! the vertex reached after `max_depth` bounces; that vertex still counts its
//! emission and, with NEE, still gathers direct light. With Russian roulette the
//! path is not cut at `MaxRecursionDepth` (2022 `hw6.tex`: "the scene results
//! shared with you do not implement [the combination with the maximum depth] —
//! only the direct application of Russian roulette is shown").
//!
//! Russian roulette comes in two rules ([`Roulette`]):
//!
//! * **Course** (what a camera asking for `RussianRoulette` gets; it reproduces
//!   the official references, which are ×1.3–1.4 brighter than the converged
//!   transport). The path carries a *potential* `P`, starting at (1, 1, 1) and
//!   multiplied at every bounce by the surface's reflectance (2019 `hw6.md`: "after
//!   bouncing off a surface with a reflectance of (0.2, 0.4, 0.6), its potential
//!   will be reduced by these factors") times the cosine at the sampled direction,
//!   `(kd + ks)·cos θi` (delta branches: their weight), whatever the sampling
//!   strategy, and never divided by earlier survival probabilities. At every vertex, after its own
//!   emission and light sample `E` are counted, the path survives with
//!   `q = min(1, mean of P's channels)`. A killed path keeps `E`; a surviving one
//!   divides the whole vertex estimate by `q` — the continuation *and* `E` (2022
//!   `hw6.tex`: `F' = F / q`, `F` the vertex's estimate). Expected value of a
//!   vertex: `(2 − q)·E + continuation`, biased bright where the potential is low.
//!   The light sample is MIS-weighted as in the other variants. The 2019 text
//!   says "the maximum of the RGB channel's potential"; the channel mean fits
//!   the references a little better (median 32-pixel block ratio to the eight
//!   references 0.96–1.01, against 0.95–0.99 for the maximum, at 100 spp and full
//!   size; the maximum also kills too few paths: 40% black pixels on the lower
//!   half of `diffuse_importance_russian`, against the reference's and the
//!   mean's 46%). Rejected readings, each rendered against the references:
//!   unbiased roulette (0.73–0.83 of their brightness); roulette only from
//!   `MaxRecursionDepth` on (0.76); `q` from the sample weights `f·cos/pdf`
//!   (uniform variants 0.77); `q` from the BRDF values `f·cos θ` without the
//!   factor π (the 2022 wording; right brightness but too many killed paths:
//!   median pixels 10% too dark, tails too heavy); the potential without the
//!   cosine (NEE variants 0.96); NEE without MIS (pixel quantiles further off).
//! * **Unbiased** (the converged mode, [`PathOverrides::converged`]): from depth
//!   `rr_depth` (the scene's `MaxRecursionDepth`) on, survive with
//!   `q = min(1, max component of β)` and divide `β` by `q`; the vertex's own
//!   terms are not touched.
//!
//! Delta lobes (mirror, dielectric, conductor) are followed by sampling one
//! branch; a ray travelling inside a dielectric is attenuated by Beer's law
//! `e^(−c·d)` (`c` the material's `AbsorptionCoefficient`, `d` the distance).
//! Rays leaving the scene see the environment light (MIS-weighted after a
//! non-delta bounce with NEE), else black; camera rays see `BackgroundColor`.

use super::rays::{MAX_CULLED_FACES, back_of_triangle, past};
use super::surface::{Surface, surface_at};
use super::{Integrator, PathTracingParams, RenderContext, RenderStats};
use crate::accel::Hit;
use crate::bsdf::SamplingStrategy;
use crate::geometry::Ray;
use crate::light::LightSet;
use crate::math::{Rng, is_finite3, max_component};
use crate::scene::Scene;
use glam::Vec3;
/// Safety cap on bounces for paths that are not truncated.
pub const MAX_BOUNCES: u32 = 1024;

/// How Russian roulette terminates and compensates paths (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Roulette {
    /// The course's rule, which the official references follow (biased bright).
    #[default]
    Course,
    /// Unbiased: survive with `q = max β` from `rr_depth` on, `β /= q`.
    Unbiased,
}

/// Command-line overrides of a camera's path-tracing parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathOverrides {
    /// Bounces before truncation; `Some(u32::MAX)` means never truncate.
    pub max_depth: Option<u32>,
    pub nee: Option<bool>,
    pub rr: Option<bool>,
    /// Force one strategy for every smooth BSDF.
    pub sampling: Option<SamplingStrategy>,
    /// Russian-roulette rule; default: [`Roulette::Unbiased`] for paths that are
    /// never truncated (`max_depth == Some(u32::MAX)`), else [`Roulette::Course`].
    pub roulette: Option<Roulette>,
}

impl PathOverrides {
    /// Converged mode: no truncation, unbiased Russian roulette on (every variant
    /// then estimates the same, complete light transport).
    pub fn converged() -> Self {
        PathOverrides {
            max_depth: Some(u32::MAX),
            rr: Some(true),
            roulette: Some(Roulette::Unbiased),
            ..Default::default()
        }
    }
}

/// The path tracer. Stateless apart from its options; shared by all threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathTracer {
    /// Bounces after which a path without Russian roulette stops (`None`: never).
    pub max_depth: Option<u32>,
    /// Depth from which unbiased Russian roulette runs (the course rule runs
    /// from the first vertex).
    pub rr_depth: u32,
    pub nee: bool,
    pub rr: bool,
    /// The rule Russian roulette follows when `rr` is on.
    pub roulette: Roulette,
    /// Cosine / BRDF sampling instead of uniform (the course's `ImportanceSampling`).
    pub importance: bool,
    /// A strategy forced for every vertex (overrides `importance`).
    pub sampling: Option<SamplingStrategy>,
}

impl PathTracer {
    /// A path tracer for a camera with `params` in a scene with
    /// `MaxRecursionDepth` `scene_depth`, after `overrides`. A path that is never
    /// truncated always gets Russian roulette, unbiased unless overridden.
    pub fn new(params: PathTracingParams, scene_depth: u32, overrides: &PathOverrides) -> Self {
        let depth = overrides.max_depth.unwrap_or(scene_depth);
        let max_depth = (depth != u32::MAX).then_some(depth);
        let rr = overrides.rr.unwrap_or(params.russian_roulette) || max_depth.is_none();
        PathTracer {
            max_depth,
            rr_depth: scene_depth.min(depth),
            nee: overrides.nee.unwrap_or(params.next_event_estimation),
            rr,
            roulette: overrides.roulette.unwrap_or(if max_depth.is_none() {
                Roulette::Unbiased
            } else {
                Roulette::Course
            }),
            importance: params.importance_sampling,
            sampling: overrides.sampling,
        }
    }

    /// The strategy for a smooth BSDF with specular coefficient `ks`: forced, or
    /// uniform, or (importance sampling) cosine for diffuse-only and BRDF-proportional
    /// sampling when there is a glossy part.
    #[inline]
    pub(super) fn strategy(&self, ks: Vec3) -> SamplingStrategy {
        match self.sampling {
            Some(s) => s,
            None if !self.importance => SamplingStrategy::Uniform,
            None if ks != Vec3::ZERO => SamplingStrategy::Brdf,
            None => SamplingStrategy::Cosine,
        }
    }

    /// Whether the vertex reached after `depth` bounces may bounce again:
    /// `depth <` [`bounce_limit`](Self::bounce_limit).
    #[inline]
    pub(super) fn may_bounce(&self, depth: u32) -> bool {
        depth < self.bounce_limit()
    }

    /// The depths that may bounce again are those below this: never
    /// [`MAX_BOUNCES`] or more; with Russian roulette no other limit, else
    /// `max_depth`'s. One comparison, so that the SIMD kernel compares all
    /// lanes at once.
    #[inline]
    pub(super) fn bounce_limit(&self) -> u32 {
        match self.max_depth {
            Some(d) if !self.rr => d.min(MAX_BOUNCES),
            _ => MAX_BOUNCES,
        }
    }
}

// ---------------------------------------------------------------------------
// The reference: one path at a time
// ---------------------------------------------------------------------------

impl PathTracer {
    /// The reference estimator: the radiance along camera ray `ray`, one path
    /// traced alone, as pbrt-v4's `PathIntegrator::Li` reads. Every vertex is
    /// one of the helpers below, which the batched engine
    /// ([`wave`](super::wave)) composes in the same order, drawing from `rng`
    /// in the same order, so both give the same value per sample.
    ///
    /// Russian roulette comes before the BSDF sample (pbrt draws it after):
    /// the course rule decides at the vertex, on the potential gathered so far,
    /// and scales that vertex's own emission and light sample.
    pub fn li_reference(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let mut path = PathState::new(*ray);
        while path.alive {
            // ---- Intersect; a miss sees the environment or the background
            stats.rays += 1;
            let Some(hit) = ctx.accel.intersect(&path.ray) else {
                self.on_miss(ctx, &mut path);
                break;
            };
            let surf = surface_at(ctx.scene, &path.ray, &hit);
            if !self.reach_surface(ctx.scene, &mut path, &hit, &surf, stats) {
                continue;
            }
            // ---- Emitted light, MIS-weighted against light sampling
            let emitted = self.on_emitter_hit(ctx.lights, &mut path, &surf);
            // ---- The BSDF and the stop rule
            let strategy = self.strategy(surf.bsdf.ks);
            let bounce = self.may_bounce(path.depth);
            // ---- Light sample (next-event estimation)
            let ld = self.sample_ld(ctx, &path, &surf, strategy, bounce, rng);
            // ---- Russian roulette
            let fate = self.roulette(&mut path, emitted, bounce, rng);
            if let Some((shadow, c)) = ld {
                stats.rays += 1;
                if !ctx.accel.occluded(&shadow) {
                    path.l += c * fate.scale;
                }
            }
            // ---- BSDF sample: the next ray
            if !fate.continues || !self.continue_path(&mut path, &surf, strategy, rng) {
                break;
            }
        }
        path.l
    }
}

// ---------------------------------------------------------------------------
// The per-vertex steps, shared by the reference and the batched engine
// ---------------------------------------------------------------------------

/// One path's state between bounces.
#[derive(Clone, Copy, Debug)]
pub(super) struct PathState {
    /// The ray to trace next.
    pub ray: Ray,
    /// Throughput.
    pub beta: Vec3,
    /// The course roulette's potential: product of the reflectances bounced off.
    pub potential: Vec3,
    /// Radiance gathered so far.
    pub l: Vec3,
    /// Bounces so far (0: `ray` is the camera ray).
    pub depth: u32,
    /// Solid-angle pdf of the last BSDF sample; `None` after a delta bounce or
    /// for the camera ray (emission then counts with full weight).
    pub prev_pdf: Option<f32>,
    /// The vertex `ray` leaves from.
    pub prev_p: Vec3,
    /// Back faces the camera ray has passed through (`BackfaceCulling`).
    pub culled: u32,
    /// False once the path has ended; `l` is then its estimate.
    pub alive: bool,
}

impl Default for PathState {
    fn default() -> Self {
        PathState::new(Ray::new(Vec3::ZERO, Vec3::Z))
    }
}

impl PathState {
    /// A path about to trace camera ray `ray`.
    pub fn new(ray: Ray) -> Self {
        PathState {
            ray,
            beta: Vec3::ONE,
            potential: Vec3::ONE,
            l: Vec3::ZERO,
            depth: 0,
            prev_pdf: None,
            prev_p: ray.origin,
            culled: 0,
            alive: true,
        }
    }

    /// The camera ray passes through a culled back face and goes on as `next`;
    /// the path ends once it has passed more than [`MAX_CULLED_FACES`].
    #[inline]
    pub fn pass_back_face(&mut self, next: Ray) {
        self.culled += 1;
        self.alive = self.culled <= MAX_CULLED_FACES;
        self.ray = next;
    }
}

/// What Russian roulette and the stop rule decided at a vertex.
#[derive(Clone, Copy, Debug)]
pub(super) struct Fate {
    /// The path goes on to a BSDF sample.
    pub continues: bool,
    /// The factor on the vertex's light sample (the course rule's `1/q` for a
    /// survivor, else 1).
    pub scale: f32,
}

impl PathTracer {
    /// The path's ray left the scene: it sees the environment light (MIS-weighted
    /// after a non-delta bounce with NEE) or, for a camera ray, the background.
    /// Ends the path.
    pub(super) fn on_miss(&self, ctx: &RenderContext<'_>, path: &mut PathState) {
        let lights = ctx.lights;
        let dir = path.ray.dir;
        match lights.environment_light() {
            // The direction is located on the map once, for the radiance and
            // the pdf: the same values as `environment_le` and `environment_pdf`.
            Some((index, env)) => {
                if let Some(point) = env.locate(dir) {
                    let le = env.radiance_at(&point);
                    if le != Vec3::ZERO {
                        let w = self.bsdf_sample_weight(path.prev_pdf, || {
                            lights.pmf(index) * env.pdf_at(&point)
                        });
                        path.l += path.beta * le * w;
                    }
                }
            }
            None if path.depth == 0 && ctx.scene.background != Vec3::ZERO => {
                path.l += path.beta * ctx.scene.background;
            }
            None => {}
        }
        path.alive = false;
    }

    /// What happens at a hit before shading: a camera ray passes through the back
    /// of a triangle when the scene culls back faces; Beer's law attenuates the
    /// segment just travelled inside a dielectric; a `replace_all` decal ends the
    /// path with its colour. True when a vertex is to be shaded here.
    pub(super) fn reach_surface(
        &self,
        scene: &Scene,
        path: &mut PathState,
        hit: &Hit,
        surf: &Surface<'_>,
        stats: &mut RenderStats,
    ) -> bool {
        let ray = path.ray;
        if path.depth == 0 && back_of_triangle(scene, hit, &surf.si) {
            if scene.backface_culling {
                // The camera ray passes through; no vertex here.
                path.pass_back_face(past(&ray, &surf.si, scene.shadow_ray_epsilon));
                return false;
            }
            stats.camera_back_faces += 1;
        }
        if let Some(t) = surf.beer_transmittance(hit.t * ray.dir.length()) {
            path.beta *= t;
        }
        if let Some(c) = surf.replace_all {
            path.l += path.beta * c;
            path.alive = false;
            return false;
        }
        true
    }

    /// Adds the emission of an emitter the path's ray hit, MIS-weighted against
    /// the light sample that could have found it; returns what it added (with
    /// the throughput), which the course roulette may scale.
    pub(super) fn on_emitter_hit(
        &self,
        lights: &LightSet,
        path: &mut PathState,
        surf: &Surface<'_>,
    ) -> Vec3 {
        let si = &surf.si;
        let Some(light) = lights.light_of_object(si.object) else {
            return Vec3::ZERO;
        };
        let le = lights.object_le(light, path.ray.dir, si.front_face);
        if le == Vec3::ZERO {
            return Vec3::ZERO;
        }
        let w = self.bsdf_sample_weight(path.prev_pdf, || {
            lights.pmf(light) * lights.pdf_li(light, path.prev_p, si.p, si.ng)
        });
        let emitted = path.beta * le * w;
        path.l += emitted;
        emitted
    }

    /// One light sample (picked ∝ power) at a surface with a smooth part, when
    /// NEE is on: the shadow ray to test and what it adds to the path's estimate
    /// if unoccluded (throughput included, before the roulette's scale).
    /// MIS-weighted against BSDF sampling with `strategy` (see
    /// [`light_sample_weight`](Self::light_sample_weight)). Draws nothing
    /// without NEE or without a smooth part.
    pub(super) fn sample_ld(
        &self,
        ctx: &RenderContext<'_>,
        path: &PathState,
        surf: &Surface<'_>,
        strategy: SamplingStrategy,
        bounce: bool,
        rng: &mut Rng,
    ) -> Option<(Ray, Vec3)> {
        if !(self.nee && surf.bsdf.has_smooth()) {
            return None;
        }
        let si = &surf.si;
        let u_pick = rng.next_f32();
        let u = rng.next_2d();
        let (light, pmf, ls) = ctx.lights.sample_one(si.p, u_pick, u)?;
        let f = surf.bsdf.eval_cos(si.wo, ls.wi);
        if f == Vec3::ZERO || !(ls.pdf > 0.0) || !(pmf > 0.0) {
            return None;
        }
        let shadow = match ls.point_from(si.p) {
            Some(p_light) => surf.spawn_ray_to(p_light),
            None => surf.spawn_ray(ls.wi),
        };
        let pl = pmf * ls.pdf;
        let findable = !ls.delta && bounce && ctx.lights.can_be_hit(light);
        let w = self.light_sample_weight(findable, pl, || surf.bsdf.pdf(si.wo, ls.wi, strategy));
        Some((shadow, path.beta * (f * ls.li * (w / pl))))
    }

    /// Russian roulette at a vertex whose emission `emitted` is counted, under
    /// the stop rule (`bounce` false: the vertex may not bounce). A course-rule
    /// survivor has its emission scaled by `1/q` here and its light sample by
    /// the returned [`Fate::scale`]; every survivor's throughput is divided by `q`.
    pub(super) fn roulette(
        &self,
        path: &mut PathState,
        emitted: Vec3,
        bounce: bool,
        rng: &mut Rng,
    ) -> Fate {
        let mut fate = Fate {
            continues: bounce,
            scale: 1.0,
        };
        if !bounce || !self.rr {
            return fate;
        }
        let q = match self.roulette {
            Roulette::Course => survival(path.potential),
            Roulette::Unbiased if path.depth >= self.rr_depth => max_component(path.beta).min(1.0),
            Roulette::Unbiased => 1.0,
        };
        if q < 1.0 {
            if !(q > 0.0) || rng.next_f32() >= q {
                fate.continues = false;
            } else {
                if self.roulette == Roulette::Course {
                    // F' = F / q for the whole vertex estimate.
                    fate.scale = 1.0 / q;
                    path.l += emitted * (fate.scale - 1.0);
                }
                path.beta /= q;
            }
        }
        fate
    }

    /// Samples the BSDF for the next ray and updates the throughput, the course
    /// potential and the MIS state. False (and the path ends) when the sample
    /// carries nothing.
    pub(super) fn continue_path(
        &self,
        path: &mut PathState,
        surf: &Surface<'_>,
        strategy: SamplingStrategy,
        rng: &mut Rng,
    ) -> bool {
        let bsdf = &surf.bsdf;
        let uc = rng.next_f32();
        let sampled = bsdf.sample(surf.si.wo, uc, rng.next_2d(), strategy);
        let Some(bs) = sampled.filter(|bs| bs.weight != Vec3::ZERO && is_finite3(bs.weight)) else {
            path.alive = false;
            return false;
        };
        path.beta *= bs.weight;
        if self.rr && self.roulette == Roulette::Course {
            path.potential *= reflectance(bsdf, &bs);
        }
        path.prev_pdf = (!bs.delta).then_some(bs.pdf);
        path.prev_p = surf.si.p;
        path.ray = surf.spawn_ray(bs.wi);
        path.depth += 1;
        true
    }

    // ---- MIS: the two sides of the power heuristic

    /// Weight of radiance found by the BSDF sample of pdf `prev_pdf` (`None`:
    /// camera ray or delta bounce), against the light sample whose pdf for the
    /// same direction `light_pdf` gives (pick pmf × solid-angle pdf); 1 without NEE.
    #[inline]
    fn bsdf_sample_weight(&self, prev_pdf: Option<f32>, light_pdf: impl FnOnce() -> f32) -> f32 {
        match prev_pdf {
            Some(pb) if self.nee => power_heuristic(pb, light_pdf()),
            _ => 1.0,
        }
    }

    /// Weight of a light sample of pdf `pl` (pick pmf × solid-angle pdf) against
    /// the BSDF sample whose pdf `bsdf_pdf` gives, when BSDF sampling could have
    /// found the light (`findable`); full weight where it cannot: delta lights,
    /// the course's `AreaLight` (not scene geometry), a vertex that does not bounce.
    #[inline]
    fn light_sample_weight(&self, findable: bool, pl: f32, bsdf_pdf: impl FnOnce() -> f32) -> f32 {
        if findable {
            power_heuristic(pl, bsdf_pdf())
        } else {
            1.0
        }
    }
}

/// The course rule's survival probability for a path with `potential`: the mean
/// of its channels, at most 1. (The 2019 text says the maximum channel; the
/// references' brightness and pixel statistics fit the mean better, see the module
/// docs.)
#[inline]
fn survival(potential: Vec3) -> f32 {
    ((potential.x + potential.y + potential.z) / 3.0).min(1.0)
}

/// The factor a bounce multiplies the course rule's potential by: for a smooth
/// sample the surface's reflectance coefficients times the cosine at the sampled
/// direction, `(kd + ks)·cos θi` (θi from the shading normal), whatever the
/// sampling strategy; for a delta branch its sample weight (`MirrorReflectance`;
/// ≈ F + (1 − F) for a dielectric).
#[inline]
fn reflectance(bsdf: &crate::bsdf::Bsdf, bs: &crate::bsdf::BsdfSample) -> Vec3 {
    if bs.delta {
        bs.weight
    } else {
        (bsdf.kd + bsdf.ks) * bs.wi.dot(bsdf.frame.n).max(0.0)
    }
}

/// Power heuristic (β = 2) weight of a strategy with pdf `a` against one with pdf `b`.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2.is_infinite() {
        return 1.0;
    }
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

impl Integrator for PathTracer {
    /// The reference, [`PathTracer::li_reference`].
    fn li(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        // Non-finite values go back as they are: the render loop drops and
        // counts them, for every integrator alike.
        self.li_reference(ctx, ray, rng, stats)
    }

    /// The engine renders run: waves of [`wave::WAVE`](super::wave::WAVE) paths.
    fn li_batch(
        &self,
        ctx: &RenderContext<'_>,
        rays: &[Ray],
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
    ) {
        super::wave::trace(self, ctx, rays, rngs, stats, out);
    }
}

#[cfg(test)]
#[path = "path_tests.rs"]
mod tests;
