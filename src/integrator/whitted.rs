//! The classic ray tracer (course 2019 hw1–hw3, 2022 hw2–hw4) for
//! cameras without a `<Renderer>`.
//!
//! This module is the specification: [`Whitted::li_reference`] traces one
//! camera sample's ray tree from the per-vertex steps below (`reach`, which
//! ends at a miss (`on_miss`) or a decal; `local_light`; `shade_direct`;
//! `finish`, with Beer's law and `spawn_branches`); the batch renders run
//! ([`li_batch`](Integrator::li_batch)) composes the same steps over many
//! samples, tracing their camera rays and their shadow rays as batches, and is
//! tested against it sample by sample (`tests/whitted_batch.rs`).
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

use super::rays::{MAX_CULLED_FACES, back_of_triangle, past};
use super::surface::{Surface, surface_at};
use super::{Integrator, RenderContext, RenderStats};
use crate::accel::Hit;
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
}

// ---------------------------------------------------------------------------
// The reference: one camera sample at a time
// ---------------------------------------------------------------------------

impl Whitted {
    /// The reference estimator: the radiance along camera ray `ray`, its ray
    /// tree traced alone, depth first from an explicit stack (no recursion, so
    /// no depth can overflow the thread's stack). Every hit is shaded by the
    /// per-vertex steps below, which [`li_batch`](Integrator::li_batch)
    /// composes in the same order, drawing from `rng` in the same order, so
    /// both give the same value per sample.
    pub fn li_reference(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let mut tree = RayTree::default();
        // ---- The camera ray's own hit, which pushes the first branches
        let l = self.shade(ctx, Branch::camera(*ray), rng, stats, &mut tree);
        // ---- Then the whole tree of specular branches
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
            l += self.shade(ctx, b, rng, stats, tree);
        }
        l
    }

    /// The throughput of branch `b` × the radiance its ray brings from its
    /// first hit (emission, ambient and direct light, absorption); pushes the
    /// hit's specular branches onto `tree`.
    fn shade(
        &self,
        ctx: &RenderContext<'_>,
        b: Branch,
        rng: &mut Rng,
        stats: &mut RenderStats,
        tree: &mut RayTree,
    ) -> Vec3 {
        // ---- Intersect; a miss or a `replace_all` decal ends the branch
        let hit = intersect(ctx, &b.ray, b.depth, stats);
        self.reach(ctx, b, hit, stats, |v, stats| {
            // ---- Emission and the ambient term
            let mut l = local_light(ctx, v.surf);
            // ---- One sample of every light, unless shadowed
            shade_direct(ctx, v.surf, rng, |shadow, c| {
                if !occluded(ctx, &shadow, stats) {
                    l += c;
                }
            });
            // ---- Beer's law, then the mirror, dielectric and conductor branches
            self.finish(ctx, v, rng, tree) * l
        })
    }
}

// ---------------------------------------------------------------------------
// The per-vertex steps, shared by the reference and the batch
// ---------------------------------------------------------------------------

/// A ray waiting to be traced: the camera ray or a specular branch.
#[derive(Clone, Copy, Debug)]
struct Branch {
    ray: Ray,
    /// Bounces before this ray.
    depth: u32,
    /// Product of the branch weights and absorptions from the camera to this ray.
    throughput: Vec3,
}

impl Branch {
    /// The camera ray of a sample: no bounce yet, full weight.
    fn camera(ray: Ray) -> Self {
        Branch {
            ray,
            depth: 0,
            throughput: Vec3::ONE,
        }
    }
}

/// A hit to shade.
struct Vertex<'s, 'a> {
    /// The branch that reached it (a camera ray continued past culled back faces).
    branch: Branch,
    hit: Hit,
    surf: &'s Surface<'a>,
}

/// The first hit of `ray` (camera rays, `depth` 0, as coherent rays); counts the ray.
fn intersect(
    ctx: &RenderContext<'_>,
    ray: &Ray,
    depth: u32,
    stats: &mut RenderStats,
) -> Option<Hit> {
    stats.rays += 1;
    if depth == 0 {
        ctx.accel.intersect_coherent(ray)
    } else {
        ctx.accel.intersect(ray)
    }
}

/// True when something blocks shadow ray `ray`; counts the ray.
fn occluded(ctx: &RenderContext<'_>, ray: &Ray, stats: &mut RenderStats) -> bool {
    stats.rays += 1;
    ctx.accel.occluded(ray)
}

impl Whitted {
    /// The radiance branch `b` brings (its throughput included), given `hit`,
    /// the first hit of its ray: [`on_miss`](Self::on_miss) for a miss, the
    /// colour of a `replace_all` decal, else what `shade` makes of the vertex.
    /// A camera ray that meets the back of a triangle passes through it when
    /// the scene culls back faces (tracing on, at most [`MAX_CULLED_FACES`]
    /// times), and is counted in `camera_back_faces` when it does not.
    ///
    /// `shade` sees the surface where it was built: a surface is a few hundred
    /// bytes, and moving it into a returned value or a batch's list (copied
    /// just after being written) made the batch 7–10 % slower on
    /// `cornellbox_area`.
    #[inline(always)]
    fn reach<'a>(
        &self,
        ctx: &RenderContext<'a>,
        mut b: Branch,
        mut hit: Option<Hit>,
        stats: &mut RenderStats,
        shade: impl FnOnce(&Vertex<'_, 'a>, &mut RenderStats) -> Vec3,
    ) -> Vec3 {
        let mut skipped = 0;
        loop {
            let Some(h) = hit else {
                return b.throughput * self.on_miss(ctx, &b.ray, b.depth);
            };
            let surf = surface_at(ctx.scene, &b.ray, &h);
            let si = &surf.si;
            if b.depth == 0 && back_of_triangle(ctx.scene, &h, si) {
                if !ctx.scene.backface_culling {
                    stats.camera_back_faces += 1;
                } else if skipped < MAX_CULLED_FACES {
                    // The camera ray passes through.
                    b.ray = past(&b.ray, si, ctx.scene.shadow_ray_epsilon);
                    skipped += 1;
                    hit = intersect(ctx, &b.ray, b.depth, stats);
                    continue;
                }
            }
            return match surf.replace_all {
                Some(c) => b.throughput * c,
                None => {
                    let v = Vertex {
                        branch: b,
                        hit: h,
                        surf: &surf,
                    };
                    shade(&v, stats)
                }
            };
        }
    }

    /// What multiplies the radiance gathered at `v` (emission, ambient and
    /// direct light) and everything its branches bring: its branch's
    /// throughput, attenuated by Beer's law for a ray that travelled inside a
    /// dielectric. Below `MaxRecursionDepth`, pushes the specular branches onto
    /// `tree` with their share of it.
    #[inline]
    fn finish(
        &self,
        ctx: &RenderContext<'_>,
        v: &Vertex<'_, '_>,
        rng: &mut Rng,
        tree: &mut RayTree,
    ) -> Vec3 {
        let b = &v.branch;
        let mut throughput = b.throughput;
        if let Some(t) = v.surf.beer_transmittance(v.hit.t * b.ray.dir.length()) {
            throughput *= t;
        }
        if b.depth < ctx.scene.max_recursion_depth {
            spawn_branches(v.surf, b.depth, throughput, rng, tree);
        }
        throughput
    }

    /// False when [`finish`](Self::finish) would leave the vertex's radiance
    /// unchanged and push no branch (nothing absorbed, no specular lobe or no
    /// depth left). For a camera vertex, whose sample draws nothing after it,
    /// it may then be skipped.
    fn has_work_to_finish(&self, ctx: &RenderContext<'_>, v: &Vertex<'_, '_>) -> bool {
        let branches =
            v.branch.depth < ctx.scene.max_recursion_depth && v.surf.bsdf.specular.is_some();
        branches || v.surf.absorbs()
    }

    /// Radiance of a ray that left the scene after `depth` bounces (before
    /// its throughput).
    fn on_miss(&self, ctx: &RenderContext<'_>, ray: &Ray, depth: u32) -> Vec3 {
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

    /// Empties the tree for another sample, keeping the stack's capacity.
    fn reset(&mut self) {
        self.stack.clear();
        self.accepted = 0;
    }
}

/// The rays leaving `surf` by reflection or refraction (mirror, dielectric,
/// conductor; none for other materials), pushed onto `tree` one bounce deeper
/// than `depth` with `throughput` × their weight. Draws one 2D sample from
/// `rng` (the roughness perturbation, shared by both branches).
fn spawn_branches(
    surf: &Surface<'_>,
    depth: u32,
    throughput: Vec3,
    rng: &mut Rng,
    tree: &mut RayTree,
) {
    let u = rng.next_2d();
    // Pushed in reverse: the first branch is traced (and draws) first.
    for branch in surf.bsdf.specular_branches(surf.si.wo, u).iter().rev() {
        if branch.weight == Vec3::ZERO {
            continue;
        }
        tree.push(
            surf.spawn_ray(branch.wi),
            depth + 1,
            throughput * branch.weight,
        );
    }
}

/// Emission plus the ambient term at a hit.
fn local_light(ctx: &RenderContext<'_>, surf: &Surface<'_>) -> Vec3 {
    surf.emitted + ctx.scene.ambient_light * surf.ambient
}

/// Direct light at `surf`, one sample of every light: calls
/// `add(shadow_ray, radiance)` for each sample that brings light if
/// `shadow_ray` is unoccluded. Draws one 2D sample per light from `rng`, in
/// light order (nothing for a surface without a smooth part).
fn shade_direct(
    ctx: &RenderContext<'_>,
    surf: &Surface<'_>,
    rng: &mut Rng,
    mut add: impl FnMut(Ray, Vec3),
) {
    sample_lights(ctx, surf, rng, |ls| {
        if let Some((shadow, c)) = light_contribution(surf, &ls) {
            add(shadow, c);
        }
    });
}

/// The light samples of [`shade_direct`] (one per light, in light order, one
/// 2D sample drawn from `rng` each), before the BSDF: calls `add` for each
/// usable one. Nothing is drawn for a surface without a smooth part.
fn sample_lights(
    ctx: &RenderContext<'_>,
    surf: &Surface<'_>,
    rng: &mut Rng,
    mut add: impl FnMut(LightSample),
) {
    if !surf.bsdf.has_smooth() {
        return;
    }
    for light in 0..ctx.lights.len() {
        if let Some(ls) = light_sample(ctx, light, surf, rng) {
            add(ls);
        }
    }
}

/// One sample of light `light` at `surf` (one 2D sample drawn from `rng`),
/// if it is usable: a positive pdf and some radiance.
#[inline(always)]
fn light_sample(
    ctx: &RenderContext<'_>,
    light: usize,
    surf: &Surface<'_>,
    rng: &mut Rng,
) -> Option<LightSample> {
    let ls = ctx.lights.sample_li(light, surf.si.p, rng.next_2d())?;
    let usable = !(ls.pdf.is_nan() || ls.pdf <= 0.0 || ls.li == Vec3::ZERO);
    usable.then_some(ls)
}

/// The shadow ray and the radiance it brings if unoccluded, for light sample
/// `ls` at `surf`; `None` where the BSDF is zero. Always inlined: its
/// result, returned through memory, stalled the batch's shadow queue.
#[inline(always)]
fn light_contribution(surf: &Surface<'_>, ls: &LightSample) -> Option<(Ray, Vec3)> {
    let f = surf.bsdf.eval_cos(surf.si.wo, ls.wi);
    if f == Vec3::ZERO {
        return None;
    }
    let shadow = match ls.point_from(surf.si.p) {
        Some(p_light) => surf.spawn_ray_to(p_light),
        None => surf.spawn_ray(ls.wi),
    };
    Some((shadow, f * ls.li / ls.pdf))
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

// ---------------------------------------------------------------------------
// The batch renders run: the same steps over many samples (in `batch`)
// ---------------------------------------------------------------------------

mod batch;

impl Integrator for Whitted {
    /// The reference, [`Whitted::li_reference`].
    fn li(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3 {
        self.li_reference(ctx, ray, rng, stats)
    }

    /// Camera rays as one coherent packet, their hits shaded two samples at a
    /// time (interleaved, see `shade_two`), then all their shadow rays as one
    /// batch; specular branches continue sample by sample. The steps are the
    /// reference's, and each sample draws from its own stream in the order
    /// [`li_reference`](Whitted::li_reference) does, so the values are the same.
    /// The batch's lists live in a per-thread scratch (`batch::BatchScratch`),
    /// reused from one batch to the next.
    fn li_batch(
        &self,
        ctx: &RenderContext<'_>,
        rays: &[Ray],
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
    ) {
        batch::BatchScratch::with(|scratch| self.trace_batch(ctx, rays, rngs, stats, out, scratch));
    }
}
