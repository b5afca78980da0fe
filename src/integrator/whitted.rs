//! The classic recursive ray tracer (course 2019 hw1–hw3, 2022 hw2–hw4) for
//! cameras without a `<Renderer>`.
//!
//! At each hit, with `wo` towards the ray origin:
//!
//! ```text
//! L = Le(wo)                                   emission of object lights
//!   + ambient_light · ka                       ambient term (after textures)
//!   + Σ_lights  f(wo, wi)·|cos θi| · Li / pdf  one light sample each, unless shadowed
//!   + Σ_branches weight · L(branch ray)        mirror / dielectric / conductor, while depth < MaxRecursionDepth
//! ```
//!
//! A `replace_all` decal short-circuits everything: the texture colour is the result.
//! A ray travelling inside a dielectric (it hit the back of a dielectric surface)
//! is attenuated by Beer's law, `e^(−c·d)` per channel with the material's
//! `AbsorptionCoefficient` `c` and the distance `d` travelled inside.
//! Camera rays that miss see the environment light if there is one, else the
//! `replace_background` texture (looked up at the pixel's screen position,
//! `uv = (0, 0)` top-left, `(1, 1)` bottom-right, and giving the image's own
//! texel values, i.e. 0–255 for 8-bit images) or `BackgroundColor`. Secondary rays that miss see the environment light,
//! or the background colour when [`Whitted::secondary_background`] is set, else black.
//!
//! Radiance units are the scene's: with the course's classic scenes these are
//! display values (0–255) and the film clamps them for a PNG.

use super::rays::{MAX_CULLED_FACES, back_of_triangle, offset_ray, past, shadow_ray};
use super::surface::{Surface, surface_at};
use super::{Integrator, RenderContext, RenderStats};
use crate::accel::Hit;
use crate::bsdf::Bsdf;
use crate::camera::Camera;
use crate::geometry::Ray;
use crate::light::LightSample;
use crate::material::MaterialKind;
use crate::math::Rng;
use crate::texture::{Texture, TextureKind};
use glam::{Vec2, Vec3};

/// The classic ray tracer. Stateless apart from its options; shared by all threads.
#[derive(Clone, Debug, Default)]
pub struct Whitted {
    /// The camera being rendered, for looking up a background texture by screen position.
    pub camera: Option<Camera>,
    /// Secondary rays that miss return the background colour (instead of black).
    pub secondary_background: bool,
}

impl Whitted {
    /// A classic ray tracer for `camera` (needed only for background textures).
    pub fn new(camera: Option<Camera>) -> Self {
        Whitted {
            camera,
            secondary_background: false,
        }
    }

    /// Radiance towards the origin of `ray`, which has been bounced `depth` times.
    fn trace(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        depth: u32,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let mut ray = *ray;
        let mut skipped = 0;
        let (hit, surf) = loop {
            stats.rays += 1;
            let hit = if depth == 0 {
                ctx.accel.intersect_coherent(&ray)
            } else {
                ctx.accel.intersect(&ray)
            };
            let Some(hit) = hit else {
                return self.miss(ctx, &ray, depth);
            };
            let surf = surface_at(ctx.scene, &ray, &hit);
            if depth == 0 && back_of_triangle(ctx.scene, &hit, &surf.si) {
                if !ctx.scene.backface_culling {
                    stats.camera_back_faces += 1;
                } else if skipped < MAX_CULLED_FACES {
                    // The camera ray passes through.
                    ray = past(&ray, &surf.si, ctx.scene.shadow_ray_epsilon);
                    skipped += 1;
                    continue;
                }
            }
            break (hit, surf);
        };
        let ray = &ray;
        if let Some(c) = surf.replace_all {
            return c;
        }
        let mut l = local_light(ctx, &surf);
        direct_light(ctx, &surf, ray.time, rng, |shadow, c| {
            stats.rays += 1;
            if !ctx.accel.occluded(&shadow) {
                l += c;
            }
        });
        self.finish(ctx, ray, &hit, &surf, l, depth, rng, stats)
    }

    /// Completes the radiance `l` gathered at a hit (emission, ambient and
    /// direct light) with the specular branches, then applies Beer's law for
    /// a ray that travelled inside a dielectric.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        hit: &Hit,
        surf: &Surface<'_>,
        mut l: Vec3,
        depth: u32,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let scene = ctx.scene;
        let si = &surf.si;
        let eps = scene.shadow_ray_epsilon;
        if depth < scene.max_recursion_depth {
            let u = rng.next_2d();
            for branch in surf.bsdf.specular_branches(si.wo, u) {
                if branch.weight == Vec3::ZERO {
                    continue;
                }
                let next = offset_ray(si.p, si.ng, branch.wi, eps, f32::INFINITY, ray.time);
                l += branch.weight * self.trace(ctx, &next, depth + 1, rng, stats);
            }
        }
        if let Some(t) = surf.beer_transmittance(hit.t * ray.dir.length()) {
            l *= t;
        }
        l
    }

    /// False when [`finish`](Self::finish) would return `l` unchanged (no
    /// specular branch to follow, no absorption to apply) without drawing
    /// from the sample's stream.
    fn has_work_to_finish(&self, ctx: &RenderContext<'_>, surf: &Surface<'_>, depth: u32) -> bool {
        let branches = depth < ctx.scene.max_recursion_depth && surf.bsdf.specular.is_some();
        let absorbs = !surf.si.front_face
            && surf.material.kind == MaterialKind::Dielectric
            && surf.material.absorption_coefficient != Vec3::ZERO;
        branches || absorbs
    }

    /// Radiance of a ray that left the scene.
    fn miss(&self, ctx: &RenderContext<'_>, ray: &Ray, depth: u32) -> Vec3 {
        let scene = ctx.scene;
        if ctx.lights.environment().is_some() {
            return ctx.lights.environment_le(ray.dir);
        }
        if depth > 0 {
            return if self.secondary_background {
                scene.background
            } else {
                Vec3::ZERO
            };
        }
        if let (Some(t), Some(cam)) = (scene.background_texture, &self.camera)
            && let (Some(tex), Some(uv)) = (scene.textures.get(t as usize), cam.screen_uv(ray.dir))
        {
            // The image's own texel values (0–255 for 8-bit images), like BackgroundColor:
            // undo the normalizer that `eval` divides by.
            let n = if tex.normalizer > 0.0 && tex.normalizer.is_finite() {
                tex.normalizer
            } else {
                1.0
            };
            let uv = background_uv(tex, uv);
            return tex.eval(uv, Vec3::new(uv.x, uv.y, 0.0)) * n;
        }
        scene.background
    }
}

/// Emission plus the ambient term at a hit.
fn local_light(ctx: &RenderContext<'_>, surf: &Surface<'_>) -> Vec3 {
    surf.emitted + ctx.scene.ambient_light * surf.ambient
}

/// One sample of every light at a hit: calls `add(shadow_ray, radiance)` for
/// each sample that brings light if `shadow_ray` is unoccluded. Draws one 2D
/// sample per light from `rng`, in light order.
fn direct_light(
    ctx: &RenderContext<'_>,
    surf: &Surface<'_>,
    time: f32,
    rng: &mut Rng,
    mut add: impl FnMut(Ray, Vec3),
) {
    let lit = LitPoint::of(0, surf);
    sample_lights(ctx, &lit, rng, |ls| {
        if let Some((shadow, c)) = light_contribution(ctx, &lit, &ls, time) {
            add(shadow, c);
        }
    });
}

/// What direct lighting needs of a shaded hit: about half a [`Surface`],
/// which a batch copies for every camera ray.
#[derive(Clone, Copy)]
struct LitPoint {
    /// The sample (index in the batch) the hit belongs to.
    sample: usize,
    p: Vec3,
    /// Geometric normal, facing the incoming ray (the shadow ray's offset).
    ng: Vec3,
    wo: Vec3,
    bsdf: Bsdf,
}

impl LitPoint {
    fn of(sample: usize, surf: &Surface<'_>) -> Self {
        LitPoint {
            sample,
            p: surf.si.p,
            ng: surf.si.ng,
            wo: surf.si.wo,
            bsdf: surf.bsdf,
        }
    }
}

/// The light samples of [`direct_light`] (one per light, in light order, one
/// 2D sample drawn from `rng` each), before the BSDF: calls `add` for each
/// usable one. Nothing is drawn for a surface without a smooth part.
fn sample_lights(
    ctx: &RenderContext<'_>,
    lit: &LitPoint,
    rng: &mut Rng,
    mut add: impl FnMut(LightSample),
) {
    if !lit.bsdf.has_smooth() {
        return;
    }
    for light in 0..ctx.lights.len() {
        let Some(ls) = ctx.lights.sample_li(light, lit.p, rng.next_2d()) else {
            continue;
        };
        if ls.pdf.is_nan() || ls.pdf <= 0.0 || ls.li == Vec3::ZERO {
            continue;
        }
        add(ls);
    }
}

/// The shadow ray and the radiance it brings if unoccluded, for light sample
/// `ls` at `lit`; `None` where the BSDF is zero.
fn light_contribution(
    ctx: &RenderContext<'_>,
    lit: &LitPoint,
    ls: &LightSample,
    time: f32,
) -> Option<(Ray, Vec3)> {
    let f = lit.bsdf.eval_cos(lit.wo, ls.wi);
    if f == Vec3::ZERO {
        return None;
    }
    let eps = ctx.scene.shadow_ray_epsilon;
    Some((
        shadow_ray(lit.p, lit.ng, ls.wi, ls.distance, eps, time),
        f * ls.li / ls.pdf,
    ))
}

/// Texture coordinates of screen position `screen` (`[0, 1]²`, top-left origin)
/// for a background texture. Image texels sit at integer texel positions
/// (`texture::image`), so the screen is mapped onto the texel *centres*: with an
/// image as large as the film, pixel `(i, j)` shows texel `(i, j)`; beyond the
/// outermost centres the edge texels repeat (no wrap-around).
pub fn background_uv(tex: &Texture, screen: Vec2) -> Vec2 {
    let screen = screen.clamp(Vec2::ZERO, Vec2::ONE);
    match &tex.kind {
        TextureKind::Image { image, .. } if image.width > 0 && image.height > 0 => {
            let size = Vec2::new(image.width as f32, image.height as f32);
            ((screen * size - Vec2::splat(0.5)).clamp(Vec2::ZERO, size - Vec2::ONE)) / size
        }
        _ => screen,
    }
}

impl Integrator for Whitted {
    fn li(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        self.trace(ctx, ray, 0, rng, stats)
    }

    /// Camera rays as one coherent batch, then all their shadow rays as
    /// another; specular branches continue ray by ray. Each sample draws from
    /// its own stream in the order [`li`](Integrator::li) does, so the values
    /// are the same.
    fn li_batch(
        &self,
        ctx: &RenderContext<'_>,
        rays: &[Ray],
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
    ) {
        let n = rays.len().min(rngs.len()).min(out.len());
        let mut hits = vec![None; n];
        stats.rays += n as u64;
        ctx.accel.intersect_batch(&rays[..n], &mut hits, true);
        // Stage by stage over the batch (shade all hits, sample all lights,
        // evaluate all BSDFs): each loop body is short enough for the CPU to
        // overlap the square-root and division chains of neighbouring samples.
        let mut lit = Vec::with_capacity(n);
        let mut pending = Vec::new();
        for i in 0..n {
            let Some(hit) = hits[i] else {
                out[i] = self.miss(ctx, &rays[i], 0);
                continue;
            };
            let surf = surface_at(ctx.scene, &rays[i], &hit);
            if back_of_triangle(ctx.scene, &hit, &surf.si) {
                if !ctx.scene.backface_culling {
                    stats.camera_back_faces += 1;
                } else {
                    // BackfaceCulling: this camera ray continues alone.
                    let next = past(&rays[i], &surf.si, ctx.scene.shadow_ray_epsilon);
                    out[i] = self.trace(ctx, &next, 0, &mut rngs[i], stats);
                    continue;
                }
            }
            if let Some(c) = surf.replace_all {
                out[i] = c;
                continue;
            }
            out[i] = local_light(ctx, &surf);
            if surf.bsdf.has_smooth() {
                lit.push(LitPoint::of(i, &surf));
            }
            if self.has_work_to_finish(ctx, &surf, 0) {
                pending.push((i, hit, surf));
            }
        }
        let mut light_samples = Vec::with_capacity(lit.len());
        for (k, point) in lit.iter().enumerate() {
            sample_lights(ctx, point, &mut rngs[point.sample], |ls| {
                light_samples.push((k, ls))
            });
        }
        let (mut shadow_rays, mut queued) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (k, ls) in &light_samples {
            let point = &lit[*k];
            let i = point.sample;
            if let Some((shadow, c)) = light_contribution(ctx, point, ls, rays[i].time) {
                shadow_rays.push(shadow);
                queued.push((i, c));
            }
        }
        let mut blocked = vec![false; shadow_rays.len()];
        stats.rays += shadow_rays.len() as u64;
        ctx.accel.occluded_batch(&shadow_rays, &mut blocked, true);
        for (&(i, c), &b) in queued.iter().zip(&blocked) {
            if !b {
                out[i] += c;
            }
        }
        for (i, hit, surf) in &pending {
            let i = *i;
            out[i] = self.finish(ctx, &rays[i], hit, surf, out[i], 0, &mut rngs[i], stats);
        }
    }
}
