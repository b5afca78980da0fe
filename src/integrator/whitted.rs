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
// The batch renders run: the same steps over many samples
// ---------------------------------------------------------------------------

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
    /// The batch's lists live in a per-thread [`BatchScratch`], reused from one
    /// batch to the next.
    fn li_batch(
        &self,
        ctx: &RenderContext<'_>,
        rays: &[Ray],
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
    ) {
        BatchScratch::with(|scratch| self.trace_batch(ctx, rays, rngs, stats, out, scratch));
    }
}

impl Whitted {
    /// [`li_batch`](Integrator::li_batch) with its lists in `scratch` (left
    /// empty, their capacity kept).
    fn trace_batch(
        &self,
        ctx: &RenderContext<'_>,
        rays: &[Ray],
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
        scratch: &mut BatchScratch,
    ) {
        let n = rays.len().min(rngs.len()).min(out.len());
        let BatchScratch {
            hits,
            shadows,
            trees,
            spare_trees,
        } = scratch;
        // Empty already, unless a panic cut the thread's previous batch short.
        shadows.clear();
        trees.clear();
        // ---- Camera rays, one coherent packet
        hits.clear();
        hits.resize(n, None);
        stats.rays += n as u64;
        ctx.accel.intersect_batch(&rays[..n], hits, true);
        // ---- Each hit as the reference shades it, its shadow rays queued;
        // two samples at a time, interleaved (see `shade_camera_pair`)
        let mut pending = Pending {
            shadows,
            trees,
            spare_trees,
        };
        let mut i = 0;
        while i < n {
            if i + 1 < n {
                let (head, tail) = rngs[i..].split_at_mut(1);
                let (ra, rb) = (&mut head[0], &mut tail[0]);
                let (a, b) =
                    self.shade_two(ctx, [i, i + 1], rays, hits, [ra, rb], stats, &mut pending);
                (out[i], out[i + 1]) = (a, b);
                i += 2;
            } else {
                let rng = &mut rngs[i];
                out[i] = self.reach(ctx, Branch::camera(rays[i]), hits[i], stats, |v, _| {
                    self.shade_camera_vertex(ctx, i, v, rng, &mut pending)
                });
                i += 1;
            }
        }
        // ---- All shadow rays in one batch
        shadows.trace(ctx, stats, out);
        // ---- Each sample's tree of specular branches
        for (i, throughput, mut tree) in trees.drain(..) {
            out[i] = throughput * out[i] + self.trace_tree(ctx, &mut tree, &mut rngs[i], stats);
            tree.reset();
            spare_trees.push(tree);
        }
    }
}

/// Where the batch's camera vertices leave their work: shadow rays to trace
/// and trees of specular branches to follow.
struct Pending<'q> {
    shadows: &'q mut ShadowQueue,
    trees: &'q mut Vec<(usize, Vec3, RayTree)>,
    spare_trees: &'q mut Vec<RayTree>,
}

impl Whitted {
    /// The radiance camera vertex `v` of sample `i` gathers itself (emission
    /// and ambient), its shadow rays and specular branches left in `pending`:
    /// the reference's `shade` without the rays it traces.
    #[inline(always)]
    fn shade_camera_vertex(
        &self,
        ctx: &RenderContext<'_>,
        i: usize,
        v: &Vertex<'_, '_>,
        rng: &mut Rng,
        pending: &mut Pending<'_>,
    ) -> Vec3 {
        shade_direct(ctx, v.surf, rng, |ray, c| pending.shadows.push(i, ray, c));
        self.finish_camera_vertex(ctx, i, v, rng, pending);
        local_light(ctx, v.surf)
    }

    /// `finish` for camera vertex `v` of sample `i`, where there is work to
    /// finish: its throughput and branches are left in `pending`.
    #[inline(always)]
    fn finish_camera_vertex(
        &self,
        ctx: &RenderContext<'_>,
        i: usize,
        v: &Vertex<'_, '_>,
        rng: &mut Rng,
        pending: &mut Pending<'_>,
    ) {
        if self.has_work_to_finish(ctx, v) {
            let mut tree = pending.spare_trees.pop().unwrap_or_default();
            let throughput = self.finish(ctx, v, rng, &mut tree);
            pending.trees.push((i, throughput, tree));
        }
    }

    /// Samples `i[0]` and `i[1]` as [`shade_camera_vertex`](Self::shade_camera_vertex)
    /// shades them one after the other, with the same values: where both
    /// camera rays reach a vertex, their surfaces are built back to back and
    /// their light samples drawn and evaluated side by side
    /// ([`shade_camera_pair`](Self::shade_camera_pair)). One sample's
    /// arithmetic is a chain of dependent square roots and divisions, and the
    /// other sample's independent chain fills its waits.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn shade_two(
        &self,
        ctx: &RenderContext<'_>,
        i: [usize; 2],
        rays: &[Ray],
        hits: &[Option<Hit>],
        [ra, rb]: [&mut Rng; 2],
        stats: &mut RenderStats,
        pending: &mut Pending<'_>,
    ) -> (Vec3, Vec3) {
        let camera = |k: usize| Branch::camera(rays[i[k]]);
        let mut lb = None;
        let la = self.reach(ctx, camera(0), hits[i[0]], stats, |va, stats| {
            let mut la = None;
            lb = Some(self.reach(ctx, camera(1), hits[i[1]], stats, |vb, _| {
                let (a, b) =
                    self.shade_camera_pair(ctx, i, [va, vb], [&mut *ra, &mut *rb], pending);
                la = Some(a);
                b
            }));
            // Sample 1 ended without a vertex to shade: sample 0 alone.
            la.unwrap_or_else(|| self.shade_camera_vertex(ctx, i[0], va, ra, pending))
        });
        // Sample 0 ended without a vertex to shade: sample 1 alone.
        let lb = lb.unwrap_or_else(|| {
            self.reach(ctx, camera(1), hits[i[1]], stats, |vb, _| {
                self.shade_camera_vertex(ctx, i[1], vb, rb, pending)
            })
        });
        (la, lb)
    }

    /// [`shade_camera_vertex`](Self::shade_camera_vertex) for the vertices of
    /// samples `i[0]` and `i[1]`, interleaved: each draws from its own stream
    /// in the reference's order, and each sample's shadow rays are queued in
    /// its own order, so both get the values the one-at-a-time steps give.
    #[inline(always)]
    fn shade_camera_pair(
        &self,
        ctx: &RenderContext<'_>,
        i: [usize; 2],
        [va, vb]: [&Vertex<'_, '_>; 2],
        [ra, rb]: [&mut Rng; 2],
        pending: &mut Pending<'_>,
    ) -> (Vec3, Vec3) {
        let surfs = [va.surf, vb.surf];
        let smooth = surfs.map(|s| s.bsdf.has_smooth());
        for light in 0..ctx.lights.len() {
            // ---- Both light samples, then both contributions
            let sa = smooth[0]
                .then(|| light_sample(ctx, light, va.surf, ra))
                .flatten();
            let sb = smooth[1]
                .then(|| light_sample(ctx, light, vb.surf, rb))
                .flatten();
            let ca = sa.and_then(|ls| light_contribution(va.surf, &ls));
            let cb = sb.and_then(|ls| light_contribution(vb.surf, &ls));
            if let Some((ray, c)) = ca {
                pending.shadows.push(i[0], ray, c);
            }
            if let Some((ray, c)) = cb {
                pending.shadows.push(i[1], ray, c);
            }
        }
        self.finish_camera_vertex(ctx, i[0], va, ra, pending);
        self.finish_camera_vertex(ctx, i[1], vb, rb, pending);
        (local_light(ctx, va.surf), local_light(ctx, vb.surf))
    }
}

/// The lists of one [`li_batch`](Integrator::li_batch) call, kept per thread
/// so that a render allocates them once per thread rather than once per batch
/// (malloc, realloc and free were 2–3 % of a `glossy_area_sphere` profile).
/// Between calls every list is empty; only the capacity carries over, so no
/// value of one batch can reach another.
#[derive(Default)]
struct BatchScratch {
    /// The camera rays' first hits.
    hits: Vec<Option<Hit>>,
    shadows: ShadowQueue,
    /// `(sample, throughput, branches)` of the camera vertices with work to finish.
    trees: Vec<(usize, Vec3, RayTree)>,
    /// Empty ray trees whose stacks keep their capacity.
    spare_trees: Vec<RayTree>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<BatchScratch> = std::cell::RefCell::default();
}

impl BatchScratch {
    /// Runs `f` on this thread's scratch, or on a fresh one should the
    /// thread's be in use already (a batch started from inside another, which
    /// Ember never does) or gone (the thread is exiting).
    fn with<R>(f: impl FnOnce(&mut BatchScratch) -> R) -> R {
        let mut f = Some(f);
        let reused = SCRATCH.try_with(|cell| {
            cell.try_borrow_mut()
                .ok()
                .map(|mut scratch| (f.take().expect("runs once"))(&mut scratch))
        });
        match reused {
            Ok(Some(r)) => r,
            _ => (f.take().expect("not run yet"))(&mut BatchScratch::default()),
        }
    }
}

/// The shadow rays of a batch, each with the sample it belongs to and the
/// radiance it brings that sample if unoccluded.
#[derive(Default)]
struct ShadowQueue {
    rays: Vec<Ray>,
    /// `(sample, radiance)`, one per ray.
    gains: Vec<(usize, Vec3)>,
    /// Occlusion of each ray, filled by [`trace`](Self::trace).
    blocked: Vec<bool>,
}

impl ShadowQueue {
    fn clear(&mut self) {
        self.rays.clear();
        self.gains.clear();
    }

    fn push(&mut self, sample: usize, ray: Ray, radiance: Vec3) {
        self.rays.push(ray);
        self.gains.push((sample, radiance));
    }

    /// Traces every queued ray as one batch and adds each unoccluded one's
    /// radiance to `out[sample]`, in the order they were queued (per sample,
    /// the order in which the reference adds them); leaves the queue empty.
    fn trace(&mut self, ctx: &RenderContext<'_>, stats: &mut RenderStats, out: &mut [Vec3]) {
        self.blocked.clear();
        self.blocked.resize(self.rays.len(), false);
        stats.rays += self.rays.len() as u64;
        ctx.accel
            .occluded_batch(&self.rays, &mut self.blocked, true);
        for (&(i, c), &b) in self.gains.iter().zip(&self.blocked) {
            if !b {
                out[i] += c;
            }
        }
        self.clear();
    }
}
