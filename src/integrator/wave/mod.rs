//! The batched path-tracing engine that renders run: up to [`WAVE`] paths
//! advance together, one vertex per step, so each step's rays and shadow rays
//! go to the accelerator as batches (coherent packets for camera rays).
//!
//! Every vertex is the reference's ([`PathTracer::li_reference`]): the same
//! per-vertex helpers in the same order, each path drawing only from its own
//! random stream, so a path's value does not depend on the wave it is traced
//! in. The one difference is when shadow rays are tested: after every path of
//! the step has been shaded, which adds the same terms in the same order.
//!
//! Each step runs as a pipeline over queues: the live paths' rays go to the
//! accelerator as one batch; camera rays that met a culled back face go on past
//! it at once, traced again as batches of their own (`cull`); the hits on
//! objects the SIMD kernel admits ([`FastScene`]: still flat meshes, kd-only
//! textures allowed, and spheres with a plain, mirror or glass material) queue up and are shaded [`LANES`](crate::math::lanes::LANES) at a time over
//! structure-of-arrays lanes (`simd`); every other hit, miss and handed-back
//! lane takes the scalar steps; the step's shadow rays then go to the
//! accelerator as one batch. The kernel rounds differently from the scalar
//! steps (see `simd::kernel`), so a wave matches the reference bit for bit
//! only with the kernel off ([`RenderContext::scalar`]), and per sample up to
//! float rounding with it on (`tests/path_wave.rs` checks both). Memory is
//! bounded by the wave: [`WAVE`] paths and their queues, whatever the image.

mod cull;
mod ray_groups;
mod shadow;
mod simd;

pub use simd::FastScene;
pub(crate) use simd::direct;

use super::path::{PathState, PathTracer};
use super::surface::surface_at;
use super::{RenderContext, RenderStats};
use crate::accel::Hit;
use crate::geometry::Ray;
use crate::math::Rng;
use glam::Vec3;
use ray_groups::RayGroups;
use shadow::ShadowQueue;
use simd::FastKind;

/// Paths traced together, at most: large enough that most steps fill whole
/// packets and kernel calls (100 spp pixels traced as one wave rather than
/// 64 + 36 paths render the 2018 box 7–12 % faster), and still small: 59 KiB
/// a thread for the paths, their rays, hits, queues and kernel lanes (kept
/// from wave to wave), 16 KiB more on the stack in the back-face pass. Path
/// indices are `u8`.
pub const WAVE: usize = 256;
const _: () = assert!(WAVE <= 256);

/// Radiance along each of `rays` into `out` (as many as the shortest of the
/// three slices), in waves of at most [`WAVE`] paths; path `i` draws only from
/// `rngs[i]`.
pub fn trace(
    tracer: &PathTracer,
    ctx: &RenderContext<'_>,
    rays: &[Ray],
    rngs: &mut [Rng],
    stats: &mut RenderStats,
    out: &mut [Vec3],
) {
    let n = rays.len().min(rngs.len()).min(out.len());
    let size = wave_size(n);
    WaveScratch::with(|WaveScratch { wave, step }| {
        for ((rays, rngs), out) in rays[..n]
            .chunks(size)
            .zip(rngs[..n].chunks_mut(size))
            .zip(out[..n].chunks_mut(size))
        {
            wave.start(rays);
            wave.run(tracer, ctx, rngs, stats, out, step);
        }
    });
}

/// A thread's wave and step queues, kept from one wave to the next: building
/// them afresh for every wave (tens of kilobytes zeroed, then moved) cost
/// 2.4 % of the bench box's instructions (callgrind, ¼ scale, 8 spp).
/// Nothing of one wave reaches the next: a wave's [`start`](Wave::start) sets
/// every path it uses, and each step writes its queues before it reads them.
struct WaveScratch {
    wave: Wave,
    step: StepScratch,
}

/// The queues of one step of a wave.
struct StepScratch {
    rays: RayGroups,
    hits: [Option<Hit>; WAVE],
    shadow: ShadowQueue,
    /// Hits for the SIMD kernel: plain meshes, then spheres and specular objects.
    candidates: Vec<(u8, u8)>,
    special: Vec<(u8, u8)>,
    /// Lanes the kernel handed back to the scalar steps.
    bailed: Vec<(u8, u8)>,
    simd: simd::Scratch,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Option<Box<WaveScratch>>> =
        const { std::cell::RefCell::new(None) };
}

impl WaveScratch {
    fn new() -> Box<Self> {
        Box::new(WaveScratch {
            wave: Wave {
                paths: [PathState::default(); WAVE],
                len: 0,
                live: [0; WAVE],
                live_count: 0,
            },
            step: StepScratch {
                rays: RayGroups::default(),
                hits: [None; WAVE],
                shadow: ShadowQueue::default(),
                candidates: Vec::with_capacity(WAVE),
                special: Vec::with_capacity(WAVE),
                bailed: Vec::with_capacity(WAVE),
                simd: simd::Scratch::new(),
            },
        })
    }

    /// Runs `f` on this thread's scratch (`with_thread_scratch`), made on
    /// first use.
    fn with<R>(f: impl FnOnce(&mut WaveScratch) -> R) -> R {
        crate::integrator::scratch::with_thread_scratch(&SCRATCH, |slot| {
            f(slot.get_or_insert_with(WaveScratch::new))
        })
    }
}

/// The size of the waves `n` paths are traced in: as few waves as [`WAVE`]
/// allows, of equal size rounded up to whole packets and kernel calls
/// ([`LANES`](crate::math::lanes::LANES)), so that no wave runs nearly empty
/// (300 paths go as 2 × 160, not 256 + 44).
fn wave_size(n: usize) -> usize {
    let lanes = crate::math::lanes::LANES;
    let waves = n.div_ceil(WAVE).max(1);
    n.div_ceil(waves).next_multiple_of(lanes).clamp(lanes, WAVE)
}

/// The paths of one wave and the indices of those still alive, in order.
struct Wave {
    paths: [PathState; WAVE],
    len: usize,
    live: [u8; WAVE],
    live_count: usize,
}

impl Wave {
    /// Starts the camera rays `rays` (at most [`WAVE`] are used) as the
    /// wave's paths, all alive.
    fn start(&mut self, rays: &[Ray]) {
        let len = rays.len().min(WAVE);
        self.len = len;
        self.live_count = len;
        for (i, ray) in rays[..len].iter().enumerate() {
            self.paths[i] = PathState::new(*ray);
            self.live[i] = i as u8;
        }
    }

    /// Steps the wave until every path has ended; writes path `i`'s estimate to `out[i]`.
    fn run(
        &mut self,
        tracer: &PathTracer,
        ctx: &RenderContext<'_>,
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
        queues: &mut StepScratch,
    ) {
        let StepScratch {
            rays,
            hits,
            shadow,
            candidates,
            special,
            bailed,
            simd: scratch,
        } = queues;
        let simd_on = !ctx.fast.is_empty();
        let mut step = 0u32;
        while self.live_count > 0 {
            let live = &self.live[..self.live_count];
            for (k, &i) in live.iter().enumerate() {
                rays.set(k, &self.paths[i as usize].ray);
            }
            stats.rays += live.len() as u64;
            let coherent = step == 0;
            ctx.accel
                .intersect_lanes(&rays.lanes(), live.len(), coherent, &mut hits[..live.len()]);
            // Camera rays through culled back faces go on now, as batches of
            // their own; a path that passed too many ends unshaded.
            cull::pass_back_faces(ctx, &mut self.paths, live, hits, stats, coherent);
            shadow.clear();
            // Hits the SIMD kernel shades go to it, the rest (and the lanes it
            // hands back) to the scalar steps; each path is shaded once.
            candidates.clear();
            special.clear();
            bailed.clear();
            for (k, &i) in live.iter().enumerate() {
                if !self.paths[i as usize].alive {
                    continue;
                }
                let kind = match hits[k] {
                    Some(h) if simd_on => ctx.fast.kind(h.object),
                    _ => FastKind::Scalar,
                };
                // Spheres and specular lobes queue after the plain meshes, so
                // that few kernel calls hold both kinds and pay for both
                // kinds' steps.
                match kind {
                    FastKind::Plain => candidates.push((i, k as u8)),
                    FastKind::Special => special.push((i, k as u8)),
                    FastKind::Scalar => {
                        let i = i as usize;
                        let (path, rng) = (&mut self.paths[i], &mut rngs[i]);
                        vertex(tracer, ctx, path, hits[k], i, rng, shadow, stats);
                    }
                }
            }
            let first_special = candidates.len();
            candidates.extend_from_slice(special);
            if !candidates.is_empty() {
                simd::shade(
                    tracer,
                    ctx,
                    &mut self.paths,
                    rngs,
                    &hits[..],
                    candidates,
                    first_special,
                    shadow,
                    bailed,
                    scratch,
                );
                stats.simd_vertices += (candidates.len() - bailed.len()) as u64;
            }
            for &(i, k) in bailed.iter() {
                let (i, k) = (i as usize, k as usize);
                let (path, rng) = (&mut self.paths[i], &mut rngs[i]);
                vertex(tracer, ctx, path, hits[k], i, rng, shadow, stats);
            }
            shadow.resolve(ctx, &mut self.paths, stats);
            self.keep_live();
            step += 1;
        }
        for (o, p) in out.iter_mut().zip(&self.paths[..self.len]) {
            *o = p.l;
        }
    }

    /// Drops the paths that ended from the live list, keeping the order.
    fn keep_live(&mut self) {
        let mut kept = 0;
        for k in 0..self.live_count {
            let i = self.live[k];
            if self.paths[i as usize].alive {
                self.live[kept] = i;
                kept += 1;
            }
        }
        self.live_count = kept;
    }
}

/// Advances path `index` by one vertex, as one turn of the reference's loop:
/// its ray's `hit` (or miss), emission, a light sample queued in `shadow`,
/// Russian roulette and the next BSDF sample. Clears `path.alive` when the path ends.
#[allow(clippy::too_many_arguments)]
fn vertex(
    tracer: &PathTracer,
    ctx: &RenderContext<'_>,
    path: &mut PathState,
    hit: Option<Hit>,
    index: usize,
    rng: &mut Rng,
    shadow: &mut ShadowQueue,
    stats: &mut RenderStats,
) {
    let Some(hit) = hit else {
        tracer.on_miss(ctx, path);
        return;
    };
    let surf = surface_at(ctx.scene, &path.ray, &hit);
    if !tracer.reach_surface(ctx.scene, path, &hit, &surf, stats) {
        return;
    }
    stats.scalar_vertices += 1;
    let emitted = tracer.on_emitter_hit(ctx.lights, path, &surf);
    let strategy = tracer.strategy(surf.bsdf.ks);
    let bounce = tracer.may_bounce(path.depth);
    let ld = tracer.sample_ld(ctx, path, &surf, strategy, bounce, rng);
    let fate = tracer.roulette(path, emitted, bounce, rng);
    if let Some((ray, c)) = ld {
        shadow.push(index, ray, c * fate.scale);
    }
    if !fate.continues {
        path.alive = false;
        return;
    }
    tracer.continue_path(path, &surf, strategy, rng);
}

#[cfg(test)]
mod tests {
    use super::{WAVE, wave_size};
    use crate::math::lanes::LANES;

    #[test]
    fn keep_live_drops_the_ended_paths_in_order() {
        let mut scratch = super::WaveScratch::new();
        let wave = &mut scratch.wave;
        for (len, ended) in [
            (1, vec![0]),
            (5, vec![]),
            (WAVE, vec![0, 3, 4, 200, WAVE - 1]),
        ] {
            wave.len = len;
            wave.live_count = len;
            for i in 0..len {
                wave.live[i] = i as u8;
                wave.paths[i].alive = !ended.contains(&i);
            }
            wave.keep_live();
            let want: Vec<u8> = (0..len)
                .filter(|i| !ended.contains(i))
                .map(|i| i as u8)
                .collect();
            assert_eq!(&wave.live[..wave.live_count], &want[..]);
        }
    }

    #[test]
    fn a_threads_wave_and_queues_stay_small() {
        let bytes = std::mem::size_of::<super::WaveScratch>();
        assert!(bytes < 1 << 17, "{bytes} bytes");
    }

    #[test]
    fn waves_are_even_whole_lane_groups_within_bounds() {
        assert_eq!(wave_size(0), LANES);
        assert_eq!(wave_size(1), LANES);
        assert_eq!(wave_size(100), 100usize.next_multiple_of(LANES));
        assert_eq!(wave_size(WAVE), WAVE);
        assert_eq!(wave_size(300), 160);
        for n in 1..2000 {
            let size = wave_size(n);
            let waves = n.div_ceil(size);
            assert!(size <= WAVE && size.is_multiple_of(LANES), "{n}: {size}");
            assert_eq!(waves, n.div_ceil(WAVE), "{n}: as few waves as WAVE allows");
            // The last wave is short of the others by less than a lane group per wave.
            assert!(
                n - (waves - 1) * size + waves * LANES > size.min(n),
                "{n}: {size}"
            );
        }
    }
}
