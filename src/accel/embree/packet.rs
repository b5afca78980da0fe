//! Packet queries: up to [`PACKET`] rays per call through `rtcIntersect16` and
//! `rtcOccluded16` (present, with the same SoA layout, in Embree 3 and 4; the
//! call signatures differ as in `query.rs`). Packets pay off most for coherent
//! rays (camera rays of a pixel and its neighbours, shadow rays from their
//! hits), and on this machine's scenes also for the incoherent rays of a path
//! wave (see `EmbreeAccel::intersect_batch`).
//!
//! # Two 8-ray packets where 16-ray packets are not native
//!
//! Embree traces 16-ray packets natively only with its AVX-512 kernels. On an
//! AVX2 CPU both libraries still accept `rtcIntersect16`, but emulate it:
//! Embree 3 hands it to its ray-stream code, which splits it into 8-ray
//! packets, and Embree 4, which removed streams, traces it ray by ray. So
//! where the device reports 8-ray packets native and 16-ray ones not
//! ([`PacketWidth::for_device`]), a [`Packet`] keeps its 16 lanes but sends
//! them as two `rtcIntersect8` / `rtcOccluded8` calls, each half copied into
//! an 8-ray buffer and its answers copied back, and a half with no active
//! lane is not sent at all. The answers are the same rays' answers either
//! way (`tests::random::packets_agree_with_single_rays`).
//! `EMBER_EMBREE_PACKET` overrides the choice; its `1` sends the active lanes
//! one by one through the single-ray queries, to compare the two in whole
//! renders (on Embree 4.4, AVX2, the halves render the bench box in 0.80–0.92×
//! the single rays' time).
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

use super::device::NativePackets;
use super::ffi;
use super::layout::{RayHit8Slot, RayHit16Slot};
use super::query::{RawHit, RayQuery};
use super::scene::Scene;
use crate::accel::RayLanes;

/// The lane filler and the raw Embree calls of one packet width, written once
/// for 16-ray packets and 8-ray halves (their structs differ only in lane
/// count and alignment):
/// * `$set_lane(rh, i, q)` fills lane `i` of an `$rayhit` with `q` (sanitised
///   as in [`RayQuery`]) and invalid hit ids;
/// * `$intersect(scene, valid, rh, coherent)` is `$rtc_intersect` on `rh` for
///   the lanes `valid` marks;
/// * `$occluded(scene, valid, ray, coherent)` is `$rtc_occluded` on `ray`, with
///   the coherent context flag when `coherent` (which can hang: see the
///   module docs; only `tests::packets` passes `true`, to probe whether the
///   library still needs the workaround).
macro_rules! packet_calls {
    (
        $set_lane:ident,
        $intersect:ident,
        $occluded:ident,
        $rtc_intersect:ident,
        $rtc_occluded:ident,
        $rayhit:ident,
        $ray:ident,
        $valid:ident,
        $slot:ident
    ) => {
        #[doc = concat!("Fills lane `i` of an `", stringify!($rayhit), "`: the ray (sanitised")]
        /// as in [`RayQuery`]) and invalid hit ids.
        pub(super) fn $set_lane(rh: &mut ffi::$rayhit, i: usize, q: &RayQuery) {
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

        #[doc = concat!("`", stringify!($rtc_intersect), "` on `rh` for the lanes `valid` marks.")]
        ///
        /// # Safety
        #[doc = concat!("`rh` points to an `", stringify!($rayhit), "` whose active lanes hold")]
        /// rays Embree accepts (inactive lanes initialised), at the start of a
        #[doc = concat!("writable region as aligned as a `", stringify!($slot), "` and at least")]
        /// as large: the library may write past the header's struct (see
        /// `layout.rs`).
        #[cfg(embree3)]
        pub(super) unsafe fn $intersect(
            scene: &Scene,
            valid: &$valid,
            rh: *mut ffi::$rayhit,
            coherent: bool,
        ) {
            let mut ctx = super::query::intersect_context(coherent);
            // SAFETY: `scene` is committed and alive for the call; `valid` is
            // aligned as the call requires (its type's `repr(align)`); `rh`
            // as the caller guarantees; `ctx` is initialised as
            // rtcInitIntersectContext would. Embree writes only into `*rh`
            // and the room after it.
            unsafe { ffi::$rtc_intersect(valid.0.as_ptr(), scene.raw(), &mut ctx, rh) };
        }

        #[doc = concat!("`", stringify!($rtc_intersect), "` on `rh` for the lanes `valid` marks.")]
        ///
        /// # Safety
        /// As for the Embree 3 version.
        #[cfg(embree4)]
        pub(super) unsafe fn $intersect(
            scene: &Scene,
            valid: &$valid,
            rh: *mut ffi::$rayhit,
            coherent: bool,
        ) {
            let mut args = super::query::intersect_arguments(coherent);
            // SAFETY: as in the Embree 3 version, with `args` initialised as
            // rtcInitIntersectArguments would.
            unsafe { ffi::$rtc_intersect(valid.0.as_ptr(), scene.raw(), rh, &mut args) };
        }

        #[doc = concat!("`", stringify!($rtc_occluded), "` on `ray` for the lanes `valid` marks,")]
        /// with the coherent context flag when `coherent` (see
        /// `packet_calls!`).
        ///
        /// # Safety
        #[doc = concat!("`ray` points to a writable `", stringify!($ray), "`, aligned as a")]
        #[doc = concat!("`", stringify!($slot), "`, whose active lanes hold rays Embree")]
        /// accepts (inactive lanes initialised).
        #[cfg(embree3)]
        pub(super) unsafe fn $occluded(
            scene: &Scene,
            valid: &$valid,
            ray: *mut ffi::$ray,
            coherent: bool,
        ) {
            let mut ctx = super::query::intersect_context(coherent);
            // SAFETY: `scene` is committed and alive for the call; `valid` is
            // aligned as the call requires; `ray` as the caller guarantees;
            // `ctx` is initialised as rtcInitIntersectContext would. Embree
            // writes only the lanes' `tfar`.
            unsafe { ffi::$rtc_occluded(valid.0.as_ptr(), scene.raw(), &mut ctx, ray) };
        }

        #[doc = concat!("`", stringify!($rtc_occluded), "` on `ray` for the lanes `valid` marks.")]
        ///
        /// # Safety
        /// As for the Embree 3 version.
        #[cfg(embree4)]
        pub(super) unsafe fn $occluded(
            scene: &Scene,
            valid: &$valid,
            ray: *mut ffi::$ray,
            coherent: bool,
        ) {
            let mut args = super::query::occluded_arguments(coherent);
            // SAFETY: as in the Embree 3 version, with `args` initialised as
            // rtcInitOccludedArguments would.
            unsafe { ffi::$rtc_occluded(valid.0.as_ptr(), scene.raw(), ray, &mut args) };
        }
    };
}

/// Rays per Embree packet.
pub const PACKET: usize = 16;

/// Rays per half packet ([`PacketWidth::TwoEights`]).
const HALF: usize = PACKET / 2;

/// How the 16 lanes of a packet go to Embree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PacketWidth {
    /// One `rtcIntersect16` / `rtcOccluded16`.
    Sixteen,
    /// Two `rtcIntersect8` / `rtcOccluded8`, one per half with an active lane.
    TwoEights,
    /// `rtcIntersect1` / `rtcOccluded1` per active lane (only on request: to
    /// compare packets with single rays in whole renders).
    Single,
}

impl PacketWidth {
    /// The environment variable that overrides the choice: `16`, `8` or `1`.
    pub const OVERRIDE: &'static str = "EMBER_EMBREE_PACKET";

    /// The width for a device with `native` packets: 16 where 16-ray packets
    /// are native or 8-ray ones are not (then the library's own emulation of
    /// 16 is as good as any), else two 8s. `request`, when given, overrides
    /// it: `"16"`, `"8"` or `"1"`; anything else is an error naming the variable.
    pub fn choose(native: NativePackets, request: Option<&str>) -> Result<Self, String> {
        match request.map(str::trim) {
            None | Some("") => Ok(if native.ray8 && !native.ray16 {
                PacketWidth::TwoEights
            } else {
                PacketWidth::Sixteen
            }),
            Some("16") => Ok(PacketWidth::Sixteen),
            Some("8") => Ok(PacketWidth::TwoEights),
            Some("1") => Ok(PacketWidth::Single),
            Some(other) => Err(format!(
                "{}={other:?}: the Embree packet width must be 16, 8 or 1",
                Self::OVERRIDE
            )),
        }
    }

    /// [`choose`](Self::choose) for `device`, with the request read from
    /// [`OVERRIDE`](Self::OVERRIDE) in the environment (`"1"` asks for
    /// [`Single`](Self::Single)).
    pub fn for_device(device: &super::Device) -> Result<Self, String> {
        let request = std::env::var(Self::OVERRIDE).ok();
        Self::choose(device.native_packets(), request.as_deref())
    }

    /// Rays per Embree call.
    pub fn rays_per_call(self) -> usize {
        match self {
            PacketWidth::Sixteen => PACKET,
            PacketWidth::TwoEights => HALF,
            PacketWidth::Single => 1,
        }
    }
}

// rtcIntersect16 requires 64-byte alignment; bindgen carries RTC_ALIGN(64) over.
const _: () = assert!(std::mem::align_of::<ffi::RTCRayHit16>() >= 64);

/// Lane masks: -1 active, 0 inactive (Embree's `valid` convention).
#[repr(C, align(64))]
pub(super) struct Valid(pub(super) [i32; PACKET]);

impl Valid {
    /// No lane active.
    pub(super) const NONE: Valid = Valid([0; PACKET]);

    /// The masks of lanes `8h..8h + 8`.
    pub(super) fn half(&self, h: usize) -> Valid8 {
        let mut v = Valid8([0; HALF]);
        v.0.copy_from_slice(&self.0[h * HALF..(h + 1) * HALF]);
        v
    }
}

/// Lane masks of an 8-ray packet (32-byte aligned, as `rtcIntersect8` needs).
#[repr(C, align(32))]
pub(super) struct Valid8(pub(super) [i32; HALF]);

impl Valid8 {
    fn any(&self) -> bool {
        self.0.iter().any(|&v| v != 0)
    }
}

/// Every lane active.
pub(super) const ALL_LANES: Valid = Valid([-1; PACKET]);

packet_calls!(
    set_lane,
    raw_intersect16,
    raw_occluded16,
    rtcIntersect16,
    rtcOccluded16,
    RTCRayHit16,
    RTCRay16,
    Valid,
    RayHit16Slot
);
packet_calls!(
    set_lane8,
    raw_intersect8,
    raw_occluded8,
    rtcIntersect8,
    rtcOccluded8,
    RTCRayHit8,
    RTCRay8,
    Valid8,
    RayHit8Slot
);

/// Lane `i` of `rh`'s rays as a single-ray query (already sanitised when it
/// was loaded, which sanitising again leaves as it is).
#[inline(always)]
fn lane_query(rh: &ffi::RTCRayHit16, i: usize) -> RayQuery {
    let r = &rh.ray;
    RayQuery::new(
        [r.org_x[i], r.org_y[i], r.org_z[i]],
        [r.dir_x[i], r.dir_y[i], r.dir_z[i]],
        r.tnear[i],
        r.tfar[i],
        r.time[i],
    )
}

/// `dst` = lanes `8h..8h + 8` of `src`.
#[inline(always)]
fn take_half<T: Copy>(dst: &mut [T; HALF], src: &[T; PACKET], h: usize) {
    dst.copy_from_slice(&src[h * HALF..(h + 1) * HALF]);
}

/// Lanes `8h..8h + 8` of `dst` = `src`.
#[inline(always)]
fn put_half<T: Copy>(dst: &mut [T; PACKET], src: &[T; HALF], h: usize) {
    dst[h * HALF..(h + 1) * HALF].copy_from_slice(src);
}

/// The 8-ray buffer a [`PacketWidth::TwoEights`] packet sends each half
/// through. Its `mask`, `id` and `flags` are set once; each half then brings
/// its rays in and takes the hit fields Ember reads back out.
struct HalfPacket {
    slot: RayHit8Slot,
}

impl HalfPacket {
    fn new() -> Self {
        let mut slot = RayHit8Slot::default();
        slot.rh.ray.mask = [u32::MAX; HALF];
        HalfPacket { slot }
    }

    /// Lanes `8h..8h + 8` of `rh`'s rays, with invalid hit ids.
    #[inline(always)]
    fn load(&mut self, rh: &ffi::RTCRayHit16, h: usize) {
        let (dst, src) = (&mut self.slot.rh.ray, &rh.ray);
        take_half(&mut dst.org_x, &src.org_x, h);
        take_half(&mut dst.org_y, &src.org_y, h);
        take_half(&mut dst.org_z, &src.org_z, h);
        take_half(&mut dst.tnear, &src.tnear, h);
        take_half(&mut dst.dir_x, &src.dir_x, h);
        take_half(&mut dst.dir_y, &src.dir_y, h);
        take_half(&mut dst.dir_z, &src.dir_z, h);
        take_half(&mut dst.time, &src.time, h);
        take_half(&mut dst.tfar, &src.tfar, h);
        let hit = &mut self.slot.rh.hit;
        hit.geomID = [ffi::RTC_INVALID_GEOMETRY_ID; HALF];
        hit.primID = [ffi::RTC_INVALID_GEOMETRY_ID; HALF];
        for level in hit.instID.iter_mut() {
            *level = [ffi::RTC_INVALID_GEOMETRY_ID; HALF];
        }
    }

    /// The answers of a closest-hit call back into lanes `8h..8h + 8` of `rh`.
    #[inline(always)]
    fn store_hits(&self, rh: &mut ffi::RTCRayHit16, h: usize) {
        let src = &self.slot.rh;
        put_half(&mut rh.ray.tfar, &src.ray.tfar, h);
        put_half(&mut rh.hit.u, &src.hit.u, h);
        put_half(&mut rh.hit.v, &src.hit.v, h);
        put_half(&mut rh.hit.primID, &src.hit.primID, h);
        put_half(&mut rh.hit.geomID, &src.hit.geomID, h);
        put_half(&mut rh.hit.instID[0], &src.hit.instID[0], h);
    }

    /// The answers of an occlusion call (`tfar` only) back into `rh`.
    #[inline(always)]
    fn store_occlusion(&self, rh: &mut ffi::RTCRayHit16, h: usize) {
        put_half(&mut rh.ray.tfar, &self.slot.rh.ray.tfar, h);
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
    /// The 8-ray buffer, for [`PacketWidth::TwoEights`] only.
    half: Option<HalfPacket>,
    /// Lane by lane through the single-ray queries ([`PacketWidth::Single`]).
    single: bool,
}

impl Packet {
    /// An all-zero packet, no lane active, sent to Embree as `width` says.
    pub(super) fn new(width: PacketWidth) -> Self {
        Packet {
            slot: RayHit16Slot::default(),
            valid: Valid::NONE,
            half: (width == PacketWidth::TwoEights).then(HalfPacket::new),
            single: width == PacketWidth::Single,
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
        if self.single {
            for i in (0..PACKET).filter(|&i| self.valid.0[i] != 0) {
                let rh = &mut self.slot.rh;
                let hit = super::query::intersect1(scene, &lane_query(rh, i), coherent);
                let hit = hit.unwrap_or(RawHit {
                    t: rh.ray.tfar[i],
                    u: 0.0,
                    v: 0.0,
                    prim_id: ffi::RTC_INVALID_GEOMETRY_ID,
                    geom_id: ffi::RTC_INVALID_GEOMETRY_ID,
                    inst_id: ffi::RTC_INVALID_GEOMETRY_ID,
                });
                rh.ray.tfar[i] = hit.t;
                rh.hit.u[i] = hit.u;
                rh.hit.v[i] = hit.v;
                rh.hit.primID[i] = hit.prim_id;
                rh.hit.geomID[i] = hit.geom_id;
                rh.hit.instID[0][i] = hit.inst_id;
            }
        } else if let Some(half) = &mut self.half {
            for h in 0..2 {
                let valid = self.valid.half(h);
                if !valid.any() {
                    continue;
                }
                half.load(&self.slot.rh, h);
                // SAFETY: `half.slot` is a RayHit8Slot holding lanes of this
                // packet: every active one a ray that passes `ray.valid()`
                // with invalid hit ids, the others finite and ignored.
                unsafe { raw_intersect8(scene, &valid, half.slot.as_mut_ptr(), coherent) };
                half.store_hits(&mut self.slot.rh, h);
            }
        } else {
            // SAFETY: `slot` is a RayHit16Slot; every active lane holds a ray
            // that passes Embree's `ray.valid()` with geomID/instID invalid,
            // inactive lanes hold finite values (see `Packet`) and are ignored.
            unsafe { raw_intersect16(scene, &self.valid, self.slot.as_mut_ptr(), coherent) };
        }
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
        if self.single {
            for i in (0..PACKET).filter(|&i| self.valid.0[i] != 0) {
                if super::query::occluded1(scene, &lane_query(&self.slot.rh, i), false) {
                    self.slot.rh.ray.tfar[i] = f32::NEG_INFINITY;
                }
            }
        } else if let Some(half) = &mut self.half {
            for h in 0..2 {
                let valid = self.valid.half(h);
                if !valid.any() {
                    continue;
                }
                half.load(&self.slot.rh, h);
                // SAFETY: `half.slot` is a RayHit8Slot (32-byte aligned) whose
                // first member is the RTCRay8; lanes as in the 16-wide call.
                unsafe { raw_occluded8(scene, &valid, half.slot.as_mut_ptr().cast(), false) };
                half.store_occlusion(&mut self.slot.rh, h);
            }
        } else {
            // SAFETY: `slot` is a RayHit16Slot (64-byte aligned) whose first
            // member, `rh.ray`, is the RTCRay16 at the slot's address; every
            // active lane holds a ray that passes Embree's `ray.valid()`,
            // inactive lanes hold finite values and are ignored. Occlusion
            // writes only `tfar`.
            unsafe { raw_occluded16(scene, &self.valid, self.slot.as_mut_ptr().cast(), false) };
        }
        let ray = &self.slot.rh.ray;
        for i in 0..n.min(PACKET) {
            // Embree marks an occluded lane with tfar = -inf.
            answer(i, self.valid.0[i] != 0 && ray.tfar[i] == f32::NEG_INFINITY);
        }
    }
}

/// Closest hits of `rays` (at most [`PACKET`]) into `out[..rays.len()]`,
/// sent as `width` says.
pub(super) fn intersect16(
    scene: &Scene,
    rays: &[RayQuery],
    out: &mut [Option<RawHit>],
    coherent: bool,
    width: PacketWidth,
) {
    let n = rays.len().min(out.len());
    Packet::new(width).intersect(scene, n, |i| rays[i], coherent, |i, h| out[i] = h);
}

/// Occlusion of `rays` (at most [`PACKET`]) into `out[..rays.len()]`, as one
/// `rtcOccluded16` or two `rtcOccluded8` as `width` says ([`Packet::occluded`]).
pub(super) fn occluded16(scene: &Scene, rays: &[RayQuery], out: &mut [bool], width: PacketWidth) {
    let n = rays.len().min(out.len());
    Packet::new(width).occluded(scene, n, |i| rays[i], |i, o| out[i] = o);
}

#[cfg(test)]
mod width_tests {
    use super::*;

    const AVX2: NativePackets = NativePackets {
        ray8: true,
        ray16: false,
    };
    const AVX512: NativePackets = NativePackets {
        ray8: true,
        ray16: true,
    };
    const SSE: NativePackets = NativePackets {
        ray8: false,
        ray16: false,
    };

    #[test]
    fn halves_only_where_eight_is_native_and_sixteen_is_not() {
        assert_eq!(PacketWidth::choose(AVX2, None), Ok(PacketWidth::TwoEights));
        assert_eq!(PacketWidth::choose(AVX512, None), Ok(PacketWidth::Sixteen));
        assert_eq!(PacketWidth::choose(SSE, None), Ok(PacketWidth::Sixteen));
        assert_eq!(
            PacketWidth::choose(AVX2, Some("")),
            Ok(PacketWidth::TwoEights)
        );
    }

    #[test]
    fn the_override_wins_and_a_bad_one_is_named() {
        assert_eq!(
            PacketWidth::choose(AVX2, Some("16")),
            Ok(PacketWidth::Sixteen)
        );
        assert_eq!(
            PacketWidth::choose(SSE, Some(" 8")),
            Ok(PacketWidth::TwoEights)
        );
        let e = PacketWidth::choose(AVX512, Some("4")).unwrap_err();
        assert!(
            e.contains(PacketWidth::OVERRIDE) && e.contains("\"4\""),
            "{e}"
        );
    }
}
