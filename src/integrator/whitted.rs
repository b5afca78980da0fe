//! The classic ray tracer (course 2019 hw1–hw3, 2022 hw2–hw4) for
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

    /// Radiance towards the origin of `ray`, which has been bounced `depth`
    /// times: the ray's own hit, then its whole tree of specular branches,
    /// traced depth first from an explicit stack (no recursion, so no depth
    /// can overflow the thread's stack).
    fn trace(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        depth: u32,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let mut tree = RayTree::default();
        let l = self.shade(ctx, ray, depth, Vec3::ONE, rng, stats, &mut tree);
        l + self.trace_tree(ctx, &mut tree, rng, stats)
    }

    /// Traces the branches waiting in `tree` (and those they add) and returns
    /// the sum of their weighted radiance. The last branch pushed is traced
    /// first, so the sample's stream is drawn in the order a recursive tracer
    /// would draw it.
    fn trace_tree(
        &self,
        ctx: &RenderContext<'_>,
        tree: &mut RayTree,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let mut l = Vec3::ZERO;
        while let Some(b) = tree.stack.pop() {
            l += self.shade(ctx, &b.ray, b.depth, b.throughput, rng, stats, tree);
        }
        l
    }

    /// `throughput` × the radiance that `ray` brings from its first hit
    /// (emission, ambient and direct light, absorption); pushes the hit's
    /// specular branches onto `tree`.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        depth: u32,
        throughput: Vec3,
        rng: &mut Rng,
        stats: &mut RenderStats,
        tree: &mut RayTree,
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
                return throughput * self.miss(ctx, &ray, depth);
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
            return throughput * c;
        }
        let mut l = local_light(ctx, &surf);
        direct_light(ctx, &surf, ray.time, rng, |shadow, c| {
            stats.rays += 1;
            if !ctx.accel.occluded(&shadow) {
                l += c;
            }
        });
        self.finish(ctx, ray, &hit, &surf, l, depth, throughput, rng, tree)
    }

    /// `throughput` × the radiance `l` gathered at a hit (emission, ambient
    /// and direct light), attenuated by Beer's law for a ray that travelled
    /// inside a dielectric; pushes the specular branches onto `tree` with
    /// their share of the throughput (absorption included, since it scales
    /// everything the branches bring too).
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        hit: &Hit,
        surf: &Surface<'_>,
        l: Vec3,
        depth: u32,
        throughput: Vec3,
        rng: &mut Rng,
        tree: &mut RayTree,
    ) -> Vec3 {
        let scene = ctx.scene;
        let si = &surf.si;
        let eps = scene.shadow_ray_epsilon;
        let mut throughput = throughput;
        if let Some(t) = surf.beer_transmittance(hit.t * ray.dir.length()) {
            throughput *= t;
        }
        if depth < scene.max_recursion_depth {
            let u = rng.next_2d();
            // Pushed in reverse: the first branch is traced (and draws) first.
            for branch in surf.bsdf.specular_branches(si.wo, u).iter().rev() {
                if branch.weight == Vec3::ZERO {
                    continue;
                }
                let next = offset_ray(si.p, si.ng, branch.wi, eps, f32::INFINITY, ray.time);
                tree.push(next, depth + 1, throughput * branch.weight);
            }
        }
        throughput * l
    }

    /// False when [`finish`](Self::finish) would return `l` unchanged (no
    /// specular branch to follow, no absorption to apply) without drawing
    /// from the sample's stream.
    fn has_work_to_finish(&self, ctx: &RenderContext<'_>, surf: &Surface<'_>, depth: u32) -> bool {
        let branches = depth < ctx.scene.max_recursion_depth && surf.bsdf.specular.is_some();
        branches || surf.absorbs()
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

/// Branches deeper than [`EXACT_DEPTH`] whose throughput (largest channel) is
/// below this are not traced: each could change its pixel by at most this
/// fraction of the radiance it would bring. With the per-sample budget, this
/// keeps a glass box at depth 60 finite.
pub const MIN_BRANCH_THROUGHPUT: f32 = 1e-4;

/// Up to this many bounces every branch with a non-zero weight is traced (at
/// most 2^(EXACT_DEPTH+1) rays per sample). Pruning shallower branches would
/// shift the random numbers their siblings draw, and so the noise of the
/// course's scenes (MaxRecursionDepth ≤ 6), which this keeps bit-identical.
pub const EXACT_DEPTH: u32 = 8;

/// Most specular branches one camera sample may trace; later ones are
/// dropped, which bounds the work of a sample whatever the depth.
pub const MAX_BRANCHES_PER_SAMPLE: u32 = 1 << 14;

/// A specular branch waiting to be traced.
struct Branch {
    ray: Ray,
    /// Bounces before this ray.
    depth: u32,
    /// Product of the branch weights and absorptions from the camera to this ray.
    throughput: Vec3,
}

/// The pending branches of one camera sample's ray tree.
#[derive(Default)]
struct RayTree {
    stack: Vec<Branch>,
    /// Branches accepted so far (bounded by [`MAX_BRANCHES_PER_SAMPLE`]).
    accepted: u32,
}

impl RayTree {
    /// Queues a branch unless, past [`EXACT_DEPTH`], its throughput is
    /// negligible, or the sample's budget is spent.
    fn push(&mut self, ray: Ray, depth: u32, throughput: Vec3) {
        let weight = throughput.max_element();
        // (A NaN weight is dropped too.)
        let negligible = depth > EXACT_DEPTH && (weight.is_nan() || weight < MIN_BRANCH_THROUGHPUT);
        if negligible || self.accepted >= MAX_BRANCHES_PER_SAMPLE {
            return;
        }
        self.accepted += 1;
        self.stack.push(Branch {
            ray,
            depth,
            throughput,
        });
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
            let mut tree = RayTree::default();
            let rng = &mut rngs[i];
            let l = self.finish(
                ctx,
                &rays[i],
                hit,
                surf,
                out[i],
                0,
                Vec3::ONE,
                rng,
                &mut tree,
            );
            out[i] = l + self.trace_tree(ctx, &mut tree, rng, stats);
        }
    }
}
