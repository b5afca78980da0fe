//! Interleaved timing rounds shared by the query-kind benches (`bounce`,
//! `occlusion`): each round times every kind once, in turn, so a change in
//! the machine's load hits all kinds alike; a figure is the kind's best round.
#![allow(dead_code)]

use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// Rounds per figure.
pub const ROUNDS: usize = 9;
/// Rays per rayon work item.
pub const CHUNK: usize = 256;

/// A query kind: its name, and how many of a chunk's rays it answers "yes" for
/// (hit, or occluded).
pub type Kind<'a, Q> = (&'static str, &'a (dyn Fn(&[Q]) -> usize + Sync));

/// Per kind: best-of-[`ROUNDS`] Mrays/s over `rays` in parallel chunks of
/// [`CHUNK`] (after one warm-up run each), and the fraction answered "yes".
pub fn timed<Q: Sync>(rays: &[Q], kinds: &[Kind<'_, Q>]) -> Vec<(f64, f64)> {
    let run =
        |count: &(dyn Fn(&[Q]) -> usize + Sync)| rays.par_chunks(CHUNK).map(count).sum::<usize>();
    let fractions: Vec<f64> = kinds
        .iter()
        .map(|(_, count)| run(*count) as f64 / rays.len().max(1) as f64)
        .collect();
    let mut best = vec![f64::INFINITY; kinds.len()];
    for _ in 0..ROUNDS {
        for ((_, count), best) in kinds.iter().zip(&mut best) {
            let start = Instant::now();
            black_box(run(*count));
            *best = best.min(start.elapsed().as_secs_f64());
        }
    }
    best.iter()
        .zip(fractions)
        .map(|(t, f)| (rays.len() as f64 / t.max(1e-9) / 1e6, f))
        .collect()
}

/// The scene at `path`, or `None` after saying why it is skipped.
pub fn load_scene(name: &str, path: &std::path::Path) -> Option<ember::scene::Scene> {
    match ember::scene::load(path, &Default::default()) {
        Ok(l) => Some(l.scene),
        Err(e) => {
            eprintln!("skipping {name}: {} does not load: {e}", path.display());
            None
        }
    }
}

/// How many of `rays` hit, traced as closest-hit packets of 16 with the
/// `coherent` hint or without, sent as `width` says.
#[cfg(feature = "embree")]
pub fn closest_hit_packets(
    scene: &ember::accel::embree::Scene,
    rays: &[ember::accel::embree::RayQuery],
    coherent: bool,
    width: ember::accel::embree::PacketWidth,
) -> usize {
    use ember::accel::embree::PACKET;
    let mut out = [None; PACKET];
    rays.chunks(PACKET)
        .map(|c| {
            scene.intersect16(c, &mut out, coherent, width);
            out[..c.len()].iter().filter(|h| h.is_some()).count()
        })
        .sum()
}
