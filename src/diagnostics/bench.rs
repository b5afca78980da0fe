//! Traversal throughput: million rays per second over all rayon threads, for
//! incoherent rays (`intersect`) and camera rays (`intersect_coherent`, traced
//! in 8 × 8 pixel tiles as a renderer would), plus shadow-style `occluded`
//! queries on the incoherent rays. Rays are generated before the clock starts;
//! each measurement is the best of a few runs, after one warm-up run.

use super::raygen::{self, Pinhole};
use crate::accel::{Accel, Hit};
use crate::geometry::Ray;
use crate::math::Rng;
use crate::scene::Scene;
use rayon::prelude::*;
use std::fmt;
use std::time::Instant;

/// Rays per rayon work item (a few tiles of camera rays).
const CHUNK: usize = 256;

/// Throughput of one backend on one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchReport {
    pub backend: &'static str,
    /// How batches went to the backend ([`Accel::packets`]), when it packs them.
    pub packets: Option<&'static str>,
    pub rays: usize,
    /// Million closest-hit queries per second, incoherent rays.
    pub incoherent_mrays_per_s: f64,
    /// Million closest-hit queries per second, camera rays.
    pub camera_mrays_per_s: f64,
    /// Million `occluded` queries per second, incoherent rays.
    pub occluded_mrays_per_s: f64,
    /// Million closest-hit queries per second, camera rays traced as batches
    /// of [`BATCH`] (`Accel::intersect_batch`, coherent).
    pub camera_batch_mrays_per_s: f64,
    /// The same for incoherent rays (`Accel::intersect_batch`, not coherent).
    pub incoherent_batch_mrays_per_s: f64,
    /// Fraction of incoherent / camera rays that hit something (a sanity check:
    /// a benchmark of rays that all miss measures little).
    pub incoherent_hit_fraction: f64,
    pub camera_hit_fraction: f64,
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kinds = [
            ("incoherent", self.incoherent_mrays_per_s),
            ("camera", self.camera_mrays_per_s),
            ("occluded", self.occluded_mrays_per_s),
            ("camera_batch", self.camera_batch_mrays_per_s),
            ("incoherent_batch", self.incoherent_batch_mrays_per_s),
        ];
        for (i, (kind, rate)) in kinds.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(
                f,
                "bench backend={} rays={} kind={kind} mrays_per_s={rate:.3}",
                self.backend, self.rays
            )?;
            if let (Some(p), true) = (self.packets, kind.ends_with("_batch")) {
                write!(f, " packets={p}")?;
            }
        }
        Ok(())
    }
}

/// The rays a benchmark traces, generated once so several backends can be
/// timed on identical input.
pub struct BenchRays {
    pub incoherent: Vec<Ray>,
    pub camera: Vec<Ray>,
}

impl BenchRays {
    /// About `rays` rays of each kind; deterministic for a seed. Camera rays
    /// come from the first camera (resolution scaled to `rays` pixels) or a
    /// framing camera; an empty scene gets rays around the origin.
    pub fn new(scene: &Scene, rays: usize, seed: u64) -> Self {
        let instances = scene.instances();
        let mut rng = Rng::new(seed, 0xBE7C);
        let (lo, hi) = raygen::scene_bounds(&scene.shapes, &instances)
            .unwrap_or((glam::Vec3::splat(-1.0), glam::Vec3::splat(1.0)));
        let cam = raygen::camera_for(&scene.cameras, &scene.shapes, &instances)
            .unwrap_or_else(|| Pinhole::framing(lo, hi));
        let mut camera = cam.with_pixel_count(rays).tiled_rays(&mut rng);
        camera.truncate(rays);
        BenchRays {
            incoherent: raygen::random_rays(lo, hi, rays, &mut rng),
            camera,
        }
    }
}

/// Measures `accel` on freshly generated rays (see [`BenchRays::new`]).
pub fn bench(accel: &dyn Accel, scene: &Scene, rays: usize, seed: u64) -> BenchReport {
    bench_rays(accel, &BenchRays::new(scene, rays, seed))
}

/// Measures `accel` on the given rays.
pub fn bench_rays(accel: &dyn Accel, rays: &BenchRays) -> BenchReport {
    let (inc, inc_hits) = throughput(&rays.incoherent, |r| accel.intersect(r).is_some());
    let (cam, cam_hits) = throughput(&rays.camera, |r| accel.intersect_coherent(r).is_some());
    let (occ, _) = throughput(&rays.incoherent, |r| accel.occluded(r));
    let (cam_packets, _) =
        batch_throughput(&rays.camera, |c, out| accel.intersect_batch(c, out, true));
    let (inc_packets, _) = batch_throughput(&rays.incoherent, |c, out| {
        accel.intersect_batch(c, out, false)
    });
    BenchReport {
        camera_batch_mrays_per_s: cam_packets,
        incoherent_batch_mrays_per_s: inc_packets,
        backend: accel.name(),
        packets: accel.packets(),
        rays: rays.incoherent.len(),
        incoherent_mrays_per_s: inc,
        camera_mrays_per_s: cam,
        occluded_mrays_per_s: occ,
        incoherent_hit_fraction: inc_hits,
        camera_hit_fraction: cam_hits,
    }
}

/// Rays per batch in [`bench_rays`]' batch measurements (one Embree packet).
pub const BATCH: usize = 16;

/// Best-of-3 Mrays/s for `query` answering batches of [`BATCH`] rays, and the
/// fraction of hits.
pub fn batch_throughput(
    rays: &[Ray],
    query: impl Fn(&[Ray], &mut [Option<Hit>]) + Sync,
) -> (f64, f64) {
    timed(rays, |c| {
        let mut out = [None; BATCH];
        c.chunks(BATCH)
            .map(|b| {
                query(b, &mut out[..b.len()]);
                out[..b.len()].iter().filter(|h| h.is_some()).count()
            })
            .sum()
    })
}

/// Best-of-3 Mrays/s for `query` over `rays`, and the fraction it returned true.
pub fn throughput(rays: &[Ray], query: impl Fn(&Ray) -> bool + Sync) -> (f64, f64) {
    timed(rays, |c| c.iter().filter(|r| query(r)).count())
}

/// Best-of-3 Mrays/s of `count_hits` run over `rays` in parallel chunks (after
/// one warm-up run: caches, page faults, rayon threads), and the fraction of
/// rays it counted.
fn timed(rays: &[Ray], count_hits: impl Fn(&[Ray]) -> usize + Sync) -> (f64, f64) {
    if rays.is_empty() {
        return (0.0, 0.0);
    }
    let run = || rays.par_chunks(CHUNK).map(&count_hits).sum::<usize>();
    let hits = run();
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        std::hint::black_box(run());
        best = best.min(start.elapsed().as_secs_f64());
    }
    (
        rays.len() as f64 / best.max(1e-9) / 1e6,
        hits as f64 / rays.len() as f64,
    )
}
