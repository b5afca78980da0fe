//! Camera rays through culled back faces, within the step that traced them.
//!
//! In a render that culls back faces, a camera ray that meets the back of a
//! triangle passes through it (`PathTracer::reach_surface`) and is traced
//! again from just beyond. The reference does that one ray at a time; here the
//! step's culled camera rays go on together, as one coherent batch per face
//! passed, until none meets a back face, so the step then shades real surfaces
//! only and the continued rays keep the camera rays' packet coherence. No
//! random numbers are drawn, so each path's stream is untouched.

use super::WAVE;
use crate::accel::Hit;
use crate::geometry::Ray;
use crate::integrator::path::PathState;
use crate::integrator::rays::culled_past;
use crate::integrator::{RenderContext, RenderStats};
use glam::Vec3;

/// Continues every camera ray (depth 0) of `live` whose hit in `hits` (indexed
/// like `live`) is a culled back face, as the reference does
/// ([`PathState::pass_back_face`]), and replaces its hit with that of the
/// continued ray, traced in batches (`coherent` passed on). A path that has
/// passed too many faces ends here (`alive` false, its hit left as it was):
/// the caller must not shade it. Does nothing unless the scene culls.
pub(super) fn pass_back_faces(
    ctx: &RenderContext<'_>,
    paths: &mut [PathState; WAVE],
    live: &[u8],
    hits: &mut [Option<Hit>; WAVE],
    stats: &mut RenderStats,
    coherent: bool,
) {
    if !ctx.scene.backface_culling {
        return;
    }
    // Positions in `live` still to check, and of them those traced again.
    let mut check = [0u8; WAVE];
    let mut count = 0;
    for (k, &i) in live.iter().enumerate() {
        if paths[i as usize].depth == 0 {
            check[count] = k as u8;
            count += 1;
        }
    }
    let mut again = [0u8; WAVE];
    let mut rays = [Ray::new(Vec3::ZERO, Vec3::Z); WAVE];
    let mut found = [None; WAVE];
    while count > 0 {
        let mut n = 0;
        for &k in &check[..count] {
            let path = &mut paths[live[k as usize] as usize];
            let Some(hit) = hits[k as usize] else {
                continue;
            };
            let Some(next) = culled_past(ctx.scene, &path.ray, &hit) else {
                continue;
            };
            path.pass_back_face(next);
            if path.alive {
                again[n] = k;
                rays[n] = next;
                n += 1;
            }
        }
        if n > 0 {
            stats.rays += n as u64;
            ctx.accel
                .intersect_batch(&rays[..n], &mut found[..n], coherent);
            for (&k, hit) in again[..n].iter().zip(&found[..n]) {
                hits[k as usize] = *hit;
            }
        }
        check[..n].copy_from_slice(&again[..n]);
        count = n;
    }
}
