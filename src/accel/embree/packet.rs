//! Packet queries: up to [`PACKET`] rays per call through `rtcIntersect16` and
//! `rtcOccluded16` (present, with the same SoA layout, in Embree 3 and 4; the
//! call signatures differ as in `query.rs`). Packets pay off most for coherent
//! rays (camera rays of a pixel and its neighbours, shadow rays from their
//! hits), and on this machine's scenes also for the incoherent rays of a path
//! wave (see `EmbreeAccel::intersect_batch`).
//!
//! # Why occlusion packets never carry the coherent hint
//!
//! On Debian 12's Embree 3.13.5, `rtcOccluded16` with
//! `RTC_INTERSECT_CONTEXT_FLAG_COHERENT` can spin forever. That is a bug in the
//! library binary, not in how Ember calls it: the valid mask is `-1`/`0` ints,
//! the packet 64-byte aligned, every active lane passes `ray.valid()`, Ember
//! registered no callbacks (spheres were Embree's own `SPHERE_POINT`s when
//! this was found; they are user geometry now, see `sphere.rs`), and the
//! same packets return with the incoherent flag. With the coherent flag, each
//! BVH of the scene with AABB nodes and no motion blur (triangles, instances)
//! is traversed by `BVHNIntersectorKHybrid::occludedCoherent`, which loops over
//! ray octants: `size_t valid_bits = movemask(valid); do { … valid_bits &=
//! ~octant_lanes; … } while (valid_bits);`. In Debian's build of the 16-wide
//! AVX-512 kernels the compiler stores that mask with a 16-bit `kmovw` into an
//! 8-byte stack slot and reads the slot back as 64 bits (`cmpq`, `tzcnt`,
//! `andn`), so its upper 48 bits are whatever earlier code left there. When
//! they are not zero, `valid_bits` never reaches 0 and the loop never ends: in
//! gdb, lanes `0x3000` sat in a slot reading `0x40182d5a40183000`. Four
//! functions of `libembree3.so.3.13.5` have that store and wide load, all of
//! them occlusion kernels (BVH4/BVH8, robust or not, by their shape).
//!
//! Spheres were only the first trigger seen: a scene's point BVH is traversed
//! before its instance BVH within the same call and leaves float data in the
//! slot. A scene of one instanced triangle hangs the same way, in both
//! traversal modes, once the caller has filled the stack below it with junk;
//! coherent `rtcIntersect16` returns on the same scenes and stacks
//! (`tests::packets` checks all of this in child processes with a time limit).
//!
//! So [`occluded16`] always asks for incoherent traversal. The flag is only a
//! hint, the incoherent path keeps its mask in a register, and it is the
//! faster one anyway (`cargo bench --bench occlusion`, sphere scenes: 1.8–2.3×
//! the single-ray rate on Embree 3.13.5). Embree 4 gets the same: the 4.4
//! library of `tools/embree4-prefix.sh` (built with clang) returns either way
//! but runs occlusion packets 1.04–2.4× faster without the hint, and the octant
//! loop is the same source, which a GCC build (Debian 13's 4.3) may compile the
//! same way.

use super::ffi;
use super::layout::RayHit16Slot;
use super::query::{RawHit, RayQuery};
use super::scene::Scene;
use crate::accel::RayLanes;

/// Rays per Embree packet.
pub const PACKET: usize = 16;

// rtcIntersect16 requires 64-byte alignment; bindgen carries RTC_ALIGN(64) over.
const _: () = assert!(std::mem::align_of::<ffi::RTCRayHit16>() >= 64);

/// Lane masks: -1 active, 0 inactive (Embree's `valid` convention).
#[repr(C, align(64))]
pub(super) struct Valid(pub(super) [i32; PACKET]);

impl Valid {
    /// No lane active.
    pub(super) const NONE: Valid = Valid([0; PACKET]);
}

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

/// One packet's buffers, reused from packet to packet of a batch. Zeroed when
/// made; from then on each lane holds zeros or a ray some call accepted
/// (finite, with whatever Embree wrote back), never NaN. Rays given one by one
/// refill only the lanes in use; rays given side by side
/// ([`load_lanes`](Self::load_lanes)) refill every lane, with vector copies.
/// Zeroing the 1.4 KiB slot for every packet, with the rays
/// first copied into an array of [`RayQuery`]s and the hits out of one, cost
/// 5 % of the bench box's instructions (callgrind) and 6–14 % of its time.
pub(super) struct Packet {
    slot: RayHit16Slot,
    valid: Valid,
}

impl Packet {
    /// An all-zero packet, no lane active.
    pub(super) fn new() -> Self {
        Packet {
            slot: RayHit16Slot::default(),
            valid: Valid::NONE,
        }
    }

    /// Makes lanes `0..n` (at most [`PACKET`]) the rays `query(i)` that Embree
    /// accepts, active; every other lane inactive. The others are reported as
    /// misses / unoccluded, as the single-ray queries do.
    #[inline(always)]
    fn load(&mut self, n: usize, query: impl Fn(usize) -> RayQuery) {
        for i in 0..PACKET {
            let active = i < n && {
                let q = query(i);
                let ok = q.is_valid();
                if ok {
                    set_lane(&mut self.slot.rh, i, &q);
                }
                ok
            };
            self.valid.0[i] = if active { -1 } else { 0 };
        }
    }

    /// Makes lanes `0..used` the rays of `rays` that Embree accepts (the
    /// tests of [`RayQuery::is_valid`], `tnear` and `time` sanitised as
    /// [`set_lane`] does), active; every other lane inactive and zero. Lane
    /// by lane over whole arrays, with selects rather than branches, so that
    /// the loops vectorize.
    #[inline(always)]
    fn load_lanes(&mut self, rays: &RayLanes<'_>, used: usize) {
        let (o, d) = (rays.origin, rays.dir);
        let m = RayQuery::MAX_COORDINATE;
        // All ones in the lanes Embree takes, else zero.
        let mut keep = [0u32; PACKET];
        for (i, keep) in keep.iter_mut().enumerate() {
            let small = (o.x.0[i].abs() <= m)
                & (o.y.0[i].abs() <= m)
                & (o.z.0[i].abs() <= m)
                & (d.x.0[i].abs() <= m)
                & (d.y.0[i].abs() <= m)
                & (d.z.0[i].abs() <= m);
            let ok = (i < used) & small & !rays.t_max.0[i].is_nan();
            *keep = (ok as u32).wrapping_neg();
        }
        let masked = |dst: &mut [f32; PACKET], src: &[f32; PACKET]| {
            for i in 0..PACKET {
                dst[i] = f32::from_bits(src[i].to_bits() & keep[i]);
            }
        };
        let rh = &mut self.slot.rh;
        let r = &mut rh.ray;
        masked(&mut r.org_x, &o.x.0);
        masked(&mut r.org_y, &o.y.0);
        masked(&mut r.org_z, &o.z.0);
        masked(&mut r.dir_x, &d.x.0);
        masked(&mut r.dir_y, &d.y.0);
        masked(&mut r.dir_z, &d.z.0);
        masked(&mut r.tfar, &rays.t_max.0);
        // NaN becomes 0, as in `set_lane`.
        masked(&mut r.tnear, &rays.t_min.0.map(|t| t.max(0.0)));
        masked(&mut r.time, &rays.time.0.map(RayQuery::shutter));
        r.mask = [u32::MAX; PACKET];
        r.id = [0; PACKET];
        r.flags = [0; PACKET];
        rh.hit.geomID = [ffi::RTC_INVALID_GEOMETRY_ID; PACKET];
        rh.hit.primID = [ffi::RTC_INVALID_GEOMETRY_ID; PACKET];
        for level in rh.hit.instID.iter_mut() {
            *level = [ffi::RTC_INVALID_GEOMETRY_ID; PACKET];
        }
        for (valid, &k) in self.valid.0.iter_mut().zip(&keep) {
            *valid = k as i32;
        }
    }

    /// Closest hits of lanes `0..used` of `rays`, as one `rtcIntersect16`:
    /// `answer(i, hit)` for each, in order (a ray Embree would reject is a
    /// miss, as in [`intersect`](Self::intersect)).
    #[inline(always)]
    pub(super) fn intersect_lanes(
        &mut self,
        scene: &Scene,
        rays: &RayLanes<'_>,
        used: usize,
        coherent: bool,
        answer: impl FnMut(usize, Option<RawHit>),
    ) {
        let used = used.min(PACKET);
        self.load_lanes(rays, used);
        self.trace_loaded(scene, used, coherent, answer);
    }

    /// Closest hits of the rays `query(i)`, `i < n` (at most [`PACKET`]), as
    /// one `rtcIntersect16`: `answer(i, hit)` for each.
    #[inline(always)]
    pub(super) fn intersect(
        &mut self,
        scene: &Scene,
        n: usize,
        query: impl Fn(usize) -> RayQuery,
        coherent: bool,
        answer: impl FnMut(usize, Option<RawHit>),
    ) {
        let n = n.min(PACKET);
        self.load(n, query);
        self.trace_loaded(scene, n, coherent, answer);
    }

    /// `rtcIntersect16` on the loaded lanes; `answer(i, hit)` for `i < n`.
    #[inline(always)]
    fn trace_loaded(
        &mut self,
        scene: &Scene,
        n: usize,
        coherent: bool,
        mut answer: impl FnMut(usize, Option<RawHit>),
    ) {
        // SAFETY: `slot` is a RayHit16Slot; every active lane holds a ray that
        // passes Embree's `ray.valid()` with geomID/instID invalid, inactive
        // lanes hold finite values (see `Packet`) and are ignored.
        unsafe { raw_intersect16(scene, &self.valid, self.slot.as_mut_ptr(), coherent) };
        let rh = &self.slot.rh;
        for i in 0..n.min(PACKET) {
            let hit = self.valid.0[i] != 0 && rh.hit.geomID[i] != ffi::RTC_INVALID_GEOMETRY_ID;
            answer(
                i,
                hit.then(|| RawHit {
                    t: rh.ray.tfar[i],
                    u: rh.hit.u[i],
                    v: rh.hit.v[i],
                    prim_id: rh.hit.primID[i],
                    geom_id: rh.hit.geomID[i],
                    inst_id: rh.hit.instID[0][i],
                }),
            );
        }
    }

    /// Occlusion of the rays `query(i)`, `i < n` (at most [`PACKET`]), as one
    /// `rtcOccluded16`: `answer(i, occluded)` for each. Rays Embree would
    /// reject are unoccluded, as in [`query::occluded1`](super::query::occluded1).
    /// Always traversed as incoherent rays (see the module docs for why).
    #[inline(always)]
    pub(super) fn occluded(
        &mut self,
        scene: &Scene,
        n: usize,
        query: impl Fn(usize) -> RayQuery,
        answer: impl FnMut(usize, bool),
    ) {
        let n = n.min(PACKET);
        self.load(n, query);
        self.occlude_loaded(scene, n, answer);
    }

    /// Occlusion of lanes `0..used` of `rays`, as one `rtcOccluded16` (as in
    /// [`occluded`](Self::occluded)): `answer(i, occluded)` for each.
    #[inline(always)]
    pub(super) fn occluded_lanes(
        &mut self,
        scene: &Scene,
        rays: &RayLanes<'_>,
        used: usize,
        answer: impl FnMut(usize, bool),
    ) {
        let used = used.min(PACKET);
        self.load_lanes(rays, used);
        self.occlude_loaded(scene, used, answer);
    }

    /// `rtcOccluded16` on the loaded lanes; `answer(i, occluded)` for `i < n`.
    #[inline(always)]
    fn occlude_loaded(&mut self, scene: &Scene, n: usize, mut answer: impl FnMut(usize, bool)) {
        // SAFETY: `slot` is a RayHit16Slot (64-byte aligned) whose first
        // member, `rh.ray`, is the RTCRay16 at the slot's address; every active
        // lane holds a ray that passes Embree's `ray.valid()`, inactive lanes
        // hold finite values and are ignored. Occlusion writes only `tfar`.
        unsafe { raw_occluded16(scene, &self.valid, self.slot.as_mut_ptr().cast(), false) };
        let ray = &self.slot.rh.ray;
        for i in 0..n.min(PACKET) {
            // Embree marks an occluded lane with tfar = -inf.
            answer(i, self.valid.0[i] != 0 && ray.tfar[i] == f32::NEG_INFINITY);
        }
    }
}

/// Closest hits of `rays` (at most [`PACKET`]) into `out[..rays.len()]`.
pub(super) fn intersect16(
    scene: &Scene,
    rays: &[RayQuery],
    out: &mut [Option<RawHit>],
    coherent: bool,
) {
    let n = rays.len().min(out.len());
    Packet::new().intersect(scene, n, |i| rays[i], coherent, |i, h| out[i] = h);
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

/// Occlusion of `rays` (at most [`PACKET`]) into `out[..rays.len()]`, as one
/// `rtcOccluded16` ([`Packet::occluded`]).
pub(super) fn occluded16(scene: &Scene, rays: &[RayQuery], out: &mut [bool]) {
    let n = rays.len().min(out.len());
    Packet::new().occluded(scene, n, |i| rays[i], |i, o| out[i] = o);
}

/// `rtcOccluded16` on `ray` for the lanes `valid` marks, with the coherent
/// context flag when `coherent` (which can hang: see the module docs; only
/// `tests::packets` passes `true`, to probe whether the library still needs
/// the workaround).
///
/// # Safety
/// `ray` points to a writable, 64-byte aligned `RTCRay16` whose active lanes
/// hold rays Embree accepts (inactive lanes initialised).
#[cfg(embree3)]
pub(super) unsafe fn raw_occluded16(
    scene: &Scene,
    valid: &Valid,
    ray: *mut ffi::RTCRay16,
    coherent: bool,
) {
    let mut ctx = super::query::intersect_context(coherent);
    // SAFETY: `scene` is committed and alive for the call; `valid` is 64-byte
    // aligned; `ray` as the caller guarantees; `ctx` is initialised as
    // rtcInitIntersectContext would. Embree writes only the lanes' `tfar`.
    unsafe { ffi::rtcOccluded16(valid.0.as_ptr(), scene.raw(), &mut ctx, ray) };
}

/// `rtcOccluded16` on `ray` for the lanes `valid` marks.
///
/// # Safety
/// As for the Embree 3 version.
#[cfg(embree4)]
pub(super) unsafe fn raw_occluded16(
    scene: &Scene,
    valid: &Valid,
    ray: *mut ffi::RTCRay16,
    coherent: bool,
) {
    let mut args = super::query::occluded_arguments(coherent);
    // SAFETY: as in the Embree 3 version, with `args` initialised as
    // rtcInitOccludedArguments would.
    unsafe { ffi::rtcOccluded16(valid.0.as_ptr(), scene.raw(), ray, &mut args) };
}
