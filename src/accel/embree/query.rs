//! Single-ray queries, with the Embree 3 / Embree 4 API differences hidden
//! behind `cfg(embree3)` / `cfg(embree4)`:
//!
//! * Embree 3: `rtcIntersect1(scene, &mut context, &mut rayhit)` and
//!   `rtcOccluded1(scene, &mut context, &mut ray)`, with an `RTCIntersectContext`
//!   whose inline initialiser `rtcInitIntersectContext` is rewritten here; the
//!   coherent hint is a context flag.
//! * Embree 4: `rtcIntersect1(scene, &mut rayhit, &mut args)` and
//!   `rtcOccluded1(scene, &mut ray, &mut args)`, with `RTCIntersectArguments` /
//!   `RTCOccludedArguments` (inline `rtcInit*Arguments` rewritten here); the
//!   coherent hint is a ray-query flag.
//!
//! Both paths are run by the whole test suite: Embree 3 on Debian 12's
//! 3.13.5, Embree 4 on the 4.4 library of `tools/embree4-prefix.sh` (CI's
//! second leg). The ray/hit buffers Embree writes into are `layout.rs`'s slots,
//! which leave room for hit fields the header may not declare.

use super::ffi;
use super::layout::RayHitSlot;
use super::scene::Scene;

/// A ray as Embree takes it: `origin + t·dir` for `t` in `[tnear, tfar]`,
/// world space, at shutter `time` in `[0, 1]`.
///
/// Any value is safe to query with. Embree's own requirements are enforced at
/// query time: `tnear` below 0 (or NaN) is raised to 0 and `time` is clamped to
/// `[0, 1]` (NaN becomes 0). A ray Embree would reject (a NaN or huge
/// coordinate, a NaN `tfar`) is never handed to it and simply misses: Debian
/// builds Embree with assertions, and its `ray.valid()` check aborts the whole
/// process on such a ray.
#[derive(Clone, Copy, Debug)]
pub struct RayQuery {
    pub origin: [f32; 3],
    pub dir: [f32; 3],
    pub tnear: f32,
    pub tfar: f32,
    pub time: f32,
}

impl RayQuery {
    /// Stores the values as given; sanitising happens at query time.
    #[inline]
    pub fn new(origin: [f32; 3], dir: [f32; 3], tnear: f32, tfar: f32, time: f32) -> Self {
        RayQuery {
            origin,
            dir,
            tnear,
            tfar,
            time,
        }
    }

    /// The largest coordinate magnitude Embree accepts (`FLT_LARGE` in its sources).
    pub const MAX_COORDINATE: f32 = 1.844e18;

    /// True when Embree's `ray.valid()` accepts the ray: every origin and
    /// direction coordinate within ±[`Self::MAX_COORDINATE`] (so not NaN),
    /// and `tfar` not NaN (`tnear` is sanitised anyway).
    #[inline]
    pub fn is_valid(&self) -> bool {
        let small = |v: &[f32; 3]| v.iter().all(|c| c.abs() <= Self::MAX_COORDINATE);
        small(&self.origin) && small(&self.dir) && !self.tfar.is_nan()
    }

    /// `time` clamped into the shutter interval, NaN mapped to 0.
    #[inline]
    pub(super) fn shutter_time(&self) -> f32 {
        Self::shutter(self.time)
    }

    /// `time` clamped into the shutter interval, NaN mapped to 0 (the rule
    /// for rays given one by one and side by side alike).
    #[inline(always)]
    pub(super) fn shutter(time: f32) -> f32 {
        if time.is_nan() {
            0.0
        } else {
            time.clamp(0.0, 1.0)
        }
    }
}

/// What Embree reports for a hit. `geom_id` is the id of the hit geometry in
/// the scene that holds it (the top-level scene, or the instanced scene when
/// `inst_id` is valid); `inst_id` is the top-level id of the instance that was
/// entered, or `RTC_INVALID_GEOMETRY_ID` (`u32::MAX`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    pub prim_id: u32,
    pub geom_id: u32,
    pub inst_id: u32,
}

// rtcIntersect1 requires 16-byte alignment; bindgen carries RTC_ALIGN(16) over.
const _: () = assert!(std::mem::align_of::<ffi::RTCRayHit>() >= 16);
const _: () = assert!(std::mem::align_of::<ffi::RTCRay>() >= 16);

const INSTANCE_LEVELS: usize = ffi::RTC_MAX_INSTANCE_LEVEL_COUNT as usize;

#[inline]
fn make_ray(q: &RayQuery) -> ffi::RTCRay {
    ffi::RTCRay {
        org_x: q.origin[0],
        org_y: q.origin[1],
        org_z: q.origin[2],
        tnear: q.tnear.max(0.0), // NaN also becomes 0
        dir_x: q.dir[0],
        dir_y: q.dir[1],
        dir_z: q.dir[2],
        time: q.shutter_time(),
        tfar: q.tfar,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

#[inline]
pub(super) fn make_rayhit(q: &RayQuery) -> ffi::RTCRayHit {
    // `..Default::default()`: configuration-dependent fields (instPrimID).
    #[allow(clippy::needless_update)]
    let hit = ffi::RTCHit {
        geomID: ffi::RTC_INVALID_GEOMETRY_ID,
        primID: ffi::RTC_INVALID_GEOMETRY_ID,
        instID: [ffi::RTC_INVALID_GEOMETRY_ID; INSTANCE_LEVELS],
        ..Default::default()
    };
    ffi::RTCRayHit {
        ray: make_ray(q),
        hit,
    }
}

#[inline]
fn read_hit(rh: &ffi::RTCRayHit) -> Option<RawHit> {
    (rh.hit.geomID != ffi::RTC_INVALID_GEOMETRY_ID).then_some(RawHit {
        t: rh.ray.tfar,
        u: rh.hit.u,
        v: rh.hit.v,
        prim_id: rh.hit.primID,
        geom_id: rh.hit.geomID,
        inst_id: rh.hit.instID[0],
    })
}

// ---- Embree 3 ----------------------------------------------------------------

/// Rust version of Embree 3's inline `rtcInitIntersectContext`, plus the
/// coherence flag. Fields the header adds only in some configurations
/// (`instStackSize`, `minWidthDistanceFactor`) start zeroed by `Default`, which
/// is what the C initialiser sets them to.
#[cfg(embree3)]
#[inline]
pub(super) fn intersect_context(coherent: bool) -> ffi::RTCIntersectContext {
    // `..Default::default()` zeroes the configuration-dependent fields.
    #[allow(clippy::needless_update)]
    ffi::RTCIntersectContext {
        flags: if coherent {
            ffi::RTC_INTERSECT_CONTEXT_FLAG_COHERENT
        } else {
            ffi::RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT
        },
        filter: None,
        instID: [ffi::RTC_INVALID_GEOMETRY_ID; INSTANCE_LEVELS],
        ..Default::default()
    }
}

#[cfg(embree3)]
#[inline]
pub(super) fn intersect1(scene: &Scene, q: &RayQuery, coherent: bool) -> Option<RawHit> {
    if !q.is_valid() {
        return None;
    }
    let mut slot = RayHitSlot::new(make_rayhit(q));
    // SAFETY: `slot` is a RayHitSlot holding a ray that passes Embree's
    // `ray.valid()` (checked above) with geomID/instID invalid.
    unsafe { raw_intersect1(scene, slot.as_mut_ptr(), coherent) };
    read_hit(&slot.rh)
}

/// `rtcIntersect1` on `rh`.
///
/// # Safety
/// `rh` points to an initialised `RTCRayHit` (a valid ray, geomID/instID
/// invalid) at the start of a writable, 16-byte aligned region of at least
/// `size_of::<RayHitSlot>()` bytes: the library may write past the header's
/// struct (see `layout.rs`).
#[cfg(embree3)]
#[inline]
pub(super) unsafe fn raw_intersect1(scene: &Scene, rh: *mut ffi::RTCRayHit, coherent: bool) {
    let mut ctx = intersect_context(coherent);
    // SAFETY: `scene` is committed and alive for the call; `ctx` is
    // initialised as rtcInitIntersectContext would; `rh` as the caller
    // guarantees. Embree writes only into `*rh` and the room after it.
    unsafe { ffi::rtcIntersect1(scene.raw(), &mut ctx, rh) };
}

#[cfg(embree3)]
#[inline]
pub(super) fn occluded1(scene: &Scene, q: &RayQuery, coherent: bool) -> bool {
    if !q.is_valid() {
        return false;
    }
    let mut ctx = intersect_context(coherent);
    let mut ray = make_ray(q);
    // SAFETY: as in `intersect1`; Embree sets `tfar = -inf` on occlusion.
    unsafe { ffi::rtcOccluded1(scene.raw(), &mut ctx, &mut ray) };
    ray.tfar == f32::NEG_INFINITY
}

// ---- Embree 4 ----------------------------------------------------------------

#[cfg(embree4)]
#[inline]
fn query_flags(coherent: bool) -> ffi::RTCRayQueryFlags {
    if coherent {
        ffi::RTC_RAY_QUERY_FLAG_COHERENT
    } else {
        ffi::RTC_RAY_QUERY_FLAG_INCOHERENT
    }
}

/// Rust version of Embree 4's inline `rtcInitIntersectArguments` (with the
/// chosen flags); `minWidthDistanceFactor`, where present, stays zero.
#[cfg(embree4)]
#[inline]
pub(super) fn intersect_arguments(coherent: bool) -> ffi::RTCIntersectArguments {
    // `..Default::default()` zeroes the configuration-dependent fields.
    #[allow(clippy::needless_update)]
    ffi::RTCIntersectArguments {
        flags: query_flags(coherent),
        feature_mask: ffi::RTC_FEATURE_FLAG_ALL,
        context: std::ptr::null_mut(),
        filter: None,
        intersect: None,
        ..Default::default()
    }
}

/// Rust version of Embree 4's inline `rtcInitOccludedArguments`.
#[cfg(embree4)]
#[inline]
pub(super) fn occluded_arguments(coherent: bool) -> ffi::RTCOccludedArguments {
    // `..Default::default()` zeroes the configuration-dependent fields.
    #[allow(clippy::needless_update)]
    ffi::RTCOccludedArguments {
        flags: query_flags(coherent),
        feature_mask: ffi::RTC_FEATURE_FLAG_ALL,
        context: std::ptr::null_mut(),
        filter: None,
        occluded: None,
        ..Default::default()
    }
}

#[cfg(embree4)]
#[inline]
pub(super) fn intersect1(scene: &Scene, q: &RayQuery, coherent: bool) -> Option<RawHit> {
    if !q.is_valid() {
        return None;
    }
    let mut slot = RayHitSlot::new(make_rayhit(q));
    // SAFETY: `slot` is a RayHitSlot holding a ray that passes Embree's
    // `ray.valid()` (checked above) with geomID/instID invalid.
    unsafe { raw_intersect1(scene, slot.as_mut_ptr(), coherent) };
    read_hit(&slot.rh)
}

/// `rtcIntersect1` on `rh`.
///
/// # Safety
/// As for the Embree 3 version: `rh` starts a writable, 16-byte aligned region
/// of at least `size_of::<RayHitSlot>()` bytes holding an initialised ray/hit.
#[cfg(embree4)]
#[inline]
pub(super) unsafe fn raw_intersect1(scene: &Scene, rh: *mut ffi::RTCRayHit, coherent: bool) {
    let mut args = intersect_arguments(coherent);
    // SAFETY: `scene` is committed and alive for the call; `args` is
    // initialised as rtcInitIntersectArguments would; `rh` as the caller
    // guarantees. Embree writes only into `*rh` and the room after it.
    unsafe { ffi::rtcIntersect1(scene.raw(), rh, &mut args) };
}

#[cfg(embree4)]
#[inline]
pub(super) fn occluded1(scene: &Scene, q: &RayQuery, coherent: bool) -> bool {
    if !q.is_valid() {
        return false;
    }
    let mut args = occluded_arguments(coherent);
    let mut ray = make_ray(q);
    // SAFETY: as in `intersect1`; Embree sets `tfar = -inf` on occlusion.
    unsafe { ffi::rtcOccluded1(scene.raw(), &mut ray, &mut args) };
    ray.tfar == f32::NEG_INFINITY
}
