//! Packet queries: up to [`PACKET`] rays per call through `rtcIntersect16`
//! (present, with the same SoA layout, in Embree 3 and 4; the call signatures
//! differ as in `query.rs`). Packets pay off for coherent rays (camera rays of
//! a pixel and its neighbours).
//!
//! There is deliberately no occlusion packet (coherent shadow rays go as
//! closest-hit packets instead, `EmbreeAccel::occluded_batch`): on Debian's Embree 3.13.5,
//! `rtcOccluded16` never returned for some rays in a scene with sphere (point)
//! geometry (the rays of `tests::random`).

use super::ffi;
use super::query::{RawHit, RayQuery};
use super::scene::Scene;

/// Rays per Embree packet.
pub const PACKET: usize = 16;

// rtcIntersect16 requires 64-byte alignment; bindgen carries RTC_ALIGN(64) over.
const _: () = assert!(std::mem::align_of::<ffi::RTCRayHit16>() >= 64);

/// Lane masks: -1 active, 0 inactive (Embree's `valid` convention).
#[repr(C, align(64))]
struct Valid([i32; PACKET]);

/// Fills the SoA ray fields of lane `i` (sanitised as in [`RayQuery`]).
macro_rules! set_lane {
    ($r:expr, $i:expr, $q:expr) => {{
        let (r, i, q) = (&mut $r, $i, $q);
        r.org_x[i] = q.origin[0];
        r.org_y[i] = q.origin[1];
        r.org_z[i] = q.origin[2];
        r.tnear[i] = q.tnear.max(0.0); // NaN also becomes 0
        r.dir_x[i] = q.dir[0];
        r.dir_y[i] = q.dir[1];
        r.dir_z[i] = q.dir[2];
        r.time[i] = q.shutter_time();
        r.tfar[i] = q.tfar;
        r.mask[i] = u32::MAX;
        r.id[i] = 0;
        r.flags[i] = 0;
    }};
}

/// Active lanes: the rays Embree accepts (the others are reported as misses /
/// unoccluded, as the single-ray queries do).
fn valid_lanes(rays: &[RayQuery]) -> Valid {
    let mut v = Valid([0; PACKET]);
    for (lane, q) in v.0.iter_mut().zip(rays) {
        *lane = if q.is_valid() { -1 } else { 0 };
    }
    v
}

/// Closest hits of `rays` (at most [`PACKET`]) into `out[..rays.len()]`.
pub(super) fn intersect16(
    scene: &Scene,
    rays: &[RayQuery],
    out: &mut [Option<RawHit>],
    coherent: bool,
) {
    let n = rays.len().min(PACKET).min(out.len());
    let valid = valid_lanes(&rays[..n]);
    let mut rh = ffi::RTCRayHit16::default();
    for (i, q) in rays[..n].iter().enumerate() {
        // Inactive lanes keep the zeroed default: no NaN ever reaches Embree's SIMD code.
        if valid.0[i] != 0 {
            set_lane!(rh.ray, i, q);
        }
    }
    rh.hit.geomID = [ffi::RTC_INVALID_GEOMETRY_ID; PACKET];
    rh.hit.primID = [ffi::RTC_INVALID_GEOMETRY_ID; PACKET];
    for level in rh.hit.instID.iter_mut() {
        *level = [ffi::RTC_INVALID_GEOMETRY_ID; PACKET];
    }
    call_intersect16(scene, &valid, &mut rh, coherent);
    for (i, slot) in out[..n].iter_mut().enumerate() {
        *slot =
            (valid.0[i] != 0 && rh.hit.geomID[i] != ffi::RTC_INVALID_GEOMETRY_ID).then(|| RawHit {
                t: rh.ray.tfar[i],
                u: rh.hit.u[i],
                v: rh.hit.v[i],
                prim_id: rh.hit.primID[i],
                geom_id: rh.hit.geomID[i],
                inst_id: rh.hit.instID[0][i],
            });
    }
}

#[cfg(embree3)]
fn call_intersect16(scene: &Scene, valid: &Valid, rh: &mut ffi::RTCRayHit16, coherent: bool) {
    let mut ctx = super::query::intersect_context(coherent);
    // SAFETY: `scene` is committed and alive for the call; `valid` and `rh`
    // are 64-byte aligned (checked above); every active lane holds a ray that
    // passes Embree's `ray.valid()` with geomID/instID invalid, inactive lanes
    // are zeroed and ignored; `ctx` is initialised as rtcInitIntersectContext
    // would. Embree writes only into `rh`.
    unsafe { ffi::rtcIntersect16(valid.0.as_ptr(), scene.raw(), &mut ctx, rh) };
}

#[cfg(embree4)]
fn call_intersect16(scene: &Scene, valid: &Valid, rh: &mut ffi::RTCRayHit16, coherent: bool) {
    let mut args = super::query::intersect_arguments(coherent);
    // SAFETY: as in the Embree 3 version, with `args` initialised as
    // rtcInitIntersectArguments would.
    unsafe { ffi::rtcIntersect16(valid.0.as_ptr(), scene.raw(), rh, &mut args) };
}
