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
use super::layout::RayHit16Slot;
use super::query::{RawHit, RayQuery};
use super::scene::Scene;

/// Rays per Embree packet.
pub const PACKET: usize = 16;

// rtcIntersect16 requires 64-byte alignment; bindgen carries RTC_ALIGN(64) over.
const _: () = assert!(std::mem::align_of::<ffi::RTCRayHit16>() >= 64);

/// Lane masks: -1 active, 0 inactive (Embree's `valid` convention).
#[repr(C, align(64))]
pub(super) struct Valid([i32; PACKET]);

/// Every lane active.
pub(super) const ALL_LANES: Valid = Valid([-1; PACKET]);

/// Fills lane `i` of `rh`: the ray (sanitised as in [`RayQuery`]) and invalid
/// hit ids.
pub(super) fn set_lane(rh: &mut ffi::RTCRayHit16, i: usize, q: &RayQuery) {
    let r = &mut rh.ray;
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
    rh.hit.geomID[i] = ffi::RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[i] = ffi::RTC_INVALID_GEOMETRY_ID;
    for level in rh.hit.instID.iter_mut() {
        level[i] = ffi::RTC_INVALID_GEOMETRY_ID;
    }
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
    let mut slot = RayHit16Slot::default();
    let rh = &mut slot.rh;
    for (i, q) in rays[..n].iter().enumerate() {
        // Inactive lanes keep the zeroed default: no NaN ever reaches Embree's SIMD code.
        if valid.0[i] != 0 {
            set_lane(rh, i, q);
        }
    }
    // SAFETY: `slot` is a RayHit16Slot; every active lane holds a ray that
    // passes Embree's `ray.valid()` with geomID/instID invalid, inactive lanes
    // are zeroed and ignored.
    unsafe { raw_intersect16(scene, &valid, slot.as_mut_ptr(), coherent) };
    let rh = &slot.rh;
    for (i, out) in out[..n].iter_mut().enumerate() {
        *out =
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

/// `rtcIntersect16` on `rh` for the lanes `valid` marks.
///
/// # Safety
/// `rh` points to an `RTCRayHit16` whose active lanes hold rays Embree accepts
/// (inactive lanes initialised), at the start of a writable, 64-byte aligned
/// region of at least `size_of::<RayHit16Slot>()` bytes: the library may write
/// past the header's struct (see `layout.rs`).
#[cfg(embree3)]
pub(super) unsafe fn raw_intersect16(
    scene: &Scene,
    valid: &Valid,
    rh: *mut ffi::RTCRayHit16,
    coherent: bool,
) {
    let mut ctx = super::query::intersect_context(coherent);
    // SAFETY: `scene` is committed and alive for the call; `valid` is 64-byte
    // aligned; `rh` as the caller guarantees; `ctx` is initialised as
    // rtcInitIntersectContext would. Embree writes only into `*rh` and the
    // room after it.
    unsafe { ffi::rtcIntersect16(valid.0.as_ptr(), scene.raw(), &mut ctx, rh) };
}

/// `rtcIntersect16` on `rh` for the lanes `valid` marks.
///
/// # Safety
/// As for the Embree 3 version.
#[cfg(embree4)]
pub(super) unsafe fn raw_intersect16(
    scene: &Scene,
    valid: &Valid,
    rh: *mut ffi::RTCRayHit16,
    coherent: bool,
) {
    let mut args = super::query::intersect_arguments(coherent);
    // SAFETY: as in the Embree 3 version, with `args` initialised as
    // rtcInitIntersectArguments would.
    unsafe { ffi::rtcIntersect16(valid.0.as_ptr(), scene.raw(), rh, &mut args) };
}
