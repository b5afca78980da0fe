//! The batch renders run
//! ([`li_batch`](crate::integrator::Integrator::li_batch)): the reference's
//! per-vertex steps over many camera samples, their camera rays traced as one
//! coherent packet and their shadow rays as one batch. Camera hits on plain
//! materials of still, untextured meshes and spheres are shaded 16 at a time
//! in SIMD lanes (`integrator::wave::direct`); the other hits by the scalar
//! steps, two samples at a time. Each sample draws from its own stream in the
//! order [`Whitted::li_reference`] does, so the values are the reference's:
//! bit for bit with the lanes off ([`RenderContext::scalar`]), up to the
//! lanes' rounding with them on (`tests/whitted_batch.rs` checks both).

use super::{
    Branch, RayTree, Vertex, Whitted, light_contribution, light_sample, local_light, shade_direct,
};
use crate::accel::Hit;
use crate::geometry::Ray;
use crate::integrator::wave::direct;
use crate::integrator::{RenderContext, RenderStats};
use crate::math::Rng;
use glam::Vec3;

impl Whitted {
    /// [`li_batch`](crate::integrator::Integrator::li_batch) with its lists in
    /// `scratch` (left empty, their capacity kept).
    pub(super) fn trace_batch(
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
            rest,
            lanes,
        } = scratch;
        // Empty already, unless a panic cut the thread's previous batch short.
        shadows.clear();
        trees.clear();
        rest.clear();
        // ---- Camera rays, one coherent packet
        hits.clear();
        hits.resize(n, None);
        stats.rays += n as u64;
        ctx.accel.intersect_batch(&rays[..n], hits, true);
        // ---- The camera vertices the SIMD lanes take (plain materials on
        // still, untextured meshes and spheres), their shadow rays queued
        if ctx.fast.is_empty() {
            rest.extend(0..n as u32);
        } else {
            direct::shade_camera_hits(
                ctx,
                &rays[..n],
                hits,
                &mut rngs[..n],
                &mut out[..n],
                &mut |i, ray, c| shadows.push(i, ray, c),
                rest,
                stats,
                lanes,
            );
        }
        // ---- Every other hit as the reference shades it, its shadow rays
        // queued; two samples at a time, interleaved (see `shade_camera_pair`)
        let mut pending = Pending {
            shadows,
            trees,
            spare_trees,
        };
        for pair in rest.chunks(2) {
            if let [a, b] = *pair {
                let (a, b) = (a as usize, b as usize);
                let Ok([ra, rb]) = rngs.get_disjoint_mut([a, b]) else {
                    continue;
                };
                let (la, lb) =
                    self.shade_two(ctx, [a, b], rays, hits, [ra, rb], stats, &mut pending);
                (out[a], out[b]) = (la, lb);
            } else {
                let i = pair[0] as usize;
                let rng = &mut rngs[i];
                out[i] = self.reach(ctx, Branch::camera(rays[i]), hits[i], stats, |v, _| {
                    self.shade_camera_vertex(ctx, i, v, rng, &mut pending)
                });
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
        scratch.trim();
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

/// The lists of one [`li_batch`](crate::integrator::Integrator::li_batch)
/// call, kept per thread so that a render allocates them once per thread
/// rather than once per batch (malloc, realloc and free were 2–3 % of a
/// `glossy_area_sphere` profile).
/// Between calls every list is empty; only the capacity carries over, so no
/// value of one batch can reach another.
#[derive(Default)]
pub(super) struct BatchScratch {
    /// The camera rays' first hits.
    hits: Vec<Option<Hit>>,
    shadows: ShadowQueue,
    /// `(sample, throughput, branches)` of the camera vertices with work to finish.
    trees: Vec<(usize, Vec3, RayTree)>,
    /// Empty ray trees whose stacks keep their capacity.
    spare_trees: Vec<RayTree>,
    /// The samples the SIMD lanes leave to the scalar steps.
    rest: Vec<u32>,
    lanes: direct::DirectScratch,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<BatchScratch> = std::cell::RefCell::default();
}

/// Entries each of the scratch's lists keeps room for between batches: a
/// batch is a few pixels' samples, so this covers every ordinary render, and
/// the one huge batch of a render with an extreme spp does not stay
/// allocated for the rest of the thread's life.
const KEPT_CAPACITY: usize = 4096;

impl BatchScratch {
    /// Gives back what exceeds [`KEPT_CAPACITY`] (the lists are empty here).
    fn trim(&mut self) {
        self.hits.shrink_to(KEPT_CAPACITY);
        self.shadows.rays.shrink_to(KEPT_CAPACITY);
        self.shadows.gains.shrink_to(KEPT_CAPACITY);
        self.shadows.blocked.shrink_to(KEPT_CAPACITY);
        self.trees.shrink_to(KEPT_CAPACITY);
        self.rest.shrink_to(KEPT_CAPACITY);
        self.spare_trees.truncate(KEPT_CAPACITY);
        for tree in &mut self.spare_trees {
            tree.stack.shrink_to(KEPT_CAPACITY);
        }
    }

    /// Runs `f` on this thread's scratch (`with_thread_scratch`).
    pub(super) fn with<R>(f: impl FnOnce(&mut BatchScratch) -> R) -> R {
        crate::integrator::scratch::with_thread_scratch(&SCRATCH, f)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A huge batch's room is given back after it; an ordinary batch's is kept.
    #[test]
    fn scratch_keeps_ordinary_room_only() {
        let mut s = BatchScratch::default();
        let huge = 10 * KEPT_CAPACITY;
        s.hits.reserve(huge);
        s.shadows.rays.reserve(huge);
        s.shadows.gains.reserve(huge);
        s.shadows.blocked.reserve(huge);
        s.trees.reserve(huge);
        let mut tree = RayTree::default();
        tree.stack.reserve(huge);
        s.spare_trees = (0..huge).map(|_| RayTree::default()).collect();
        s.spare_trees[0] = tree;
        s.trim();
        assert!(s.hits.capacity() <= KEPT_CAPACITY);
        assert!(s.shadows.rays.capacity() <= KEPT_CAPACITY);
        assert!(s.shadows.gains.capacity() <= KEPT_CAPACITY);
        assert!(s.shadows.blocked.capacity() <= KEPT_CAPACITY);
        assert!(s.trees.capacity() <= KEPT_CAPACITY);
        assert_eq!(s.spare_trees.len(), KEPT_CAPACITY);
        assert!(s.spare_trees[0].stack.capacity() <= KEPT_CAPACITY);
        // Ordinary batches keep their room.
        s.hits.reserve(100);
        let kept = s.hits.capacity();
        s.trim();
        assert_eq!(s.hits.capacity(), kept);
    }
}
