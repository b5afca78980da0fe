//! Spheres as Embree user geometry: Embree's BVH finds the candidate sphere,
//! and Ember's analytic test ([`intersect_sphere`], the one the pure-Rust BVH
//! uses) answers it.
//!
//! Why not Embree's own `RTC_GEOMETRY_TYPE_SPHERE_POINT`: on Debian's Embree
//! 3.13.5 its point kernels cost far more than the test itself. Measured with
//! a C program against the library (one thread, 4 M random rays in a closed
//! box of 12 triangles): 52 ns a ray for the triangles alone, 97–112 ns with
//! two `SPHERE_POINT` spheres added, 80–81 ns with the same two spheres as
//! user geometry. Mitsuba 3 registers its spheres with Embree the same way.
//!
//! The callbacks follow Embree's N-wide convention (`valid[i] == -1` marks an
//! active lane; field `f` of lane `i` is word `f·N + i` of the SoA block), so
//! single rays (`N = 1`, the plain `RTCRayHit` layout) and packets (`N = 16`)
//! take the same test. A 16-lane packet is tested all lanes at once
//! ([`packet_roots`], vector code over the block's SoA words), the same
//! operations in the same order, so its answers are the scalar test's bit
//! for bit; glossy_area_sphere (whose shadow rays all end at a sphere light)
//! renders in 0.88–0.90× the time of the lane-by-lane loop, the 2018 box in
//! 0.90–0.94× (interleaved pairs), images byte-identical.
//!
//! A hit is the nearest root of the sphere in the ray's
//! `[tnear, tfar]` (the far side for a ray that starts inside, which
//! refraction needs); it reports `u = v = 0`, the object-space normal
//! `p − centre` (not normalised) and the instance ids of the context.

use super::ffi;
use crate::accel::brute::intersect_sphere;
use crate::geometry::{Ray, Sphere};
use crate::math::lanes::{F32s, LANES, Mask, V3s};

/// Lanes of the 8-ray packets `packet.rs` sends where 16 are not native.
const HALF: usize = LANES / 2;
use glam::Vec3;
use std::os::raw::c_void;

/// What a sphere geometry's callbacks read, owned by an `Arc` that the
/// geometry and every scene it is attached to keep (see `Geometry::user`).
#[derive(Clone, Copy, Debug)]
pub(super) struct SphereData {
    pub sphere: Sphere,
}

/// Words of the `RTCRay` part of an SoA ray/hit block, per lane.
const RAY_WORDS: usize = 12;
/// Word indices within the ray part (`RTCRayN_*` in `rtcore_ray.h`).
const ORG: usize = 0;
const TNEAR: usize = 3;
const DIR: usize = 4;
const TFAR: usize = 8;
/// Word indices within the hit part (`RTCHitN_*`), which follows the ray's.
const NG: usize = 0;
const U: usize = 3;
const V: usize = 4;
const PRIM_ID: usize = 5;
const GEOM_ID: usize = 6;
const INST_ID: usize = 7;
const LEVELS: usize = ffi::RTC_MAX_INSTANCE_LEVEL_COUNT as usize;

/// The lane-`i` ray of an SoA block of `n` lanes at `words`.
///
/// # Safety
/// `words` points to a live Embree ray block of `n ≥ i + 1` lanes (at least
/// the 12 ray words of each).
#[inline(always)]
unsafe fn lane_ray(words: *const f32, n: usize, i: usize) -> Ray {
    // SAFETY: the caller's contract: word `f·n + i` for `f < 12` is in the block.
    let w = |f: usize| unsafe { *words.add(f * n + i) };
    Ray {
        origin: Vec3::new(w(ORG), w(ORG + 1), w(ORG + 2)),
        dir: Vec3::new(w(DIR), w(DIR + 1), w(DIR + 2)),
        t_min: w(TNEAR),
        t_max: w(TFAR),
        time: 0.0,
    }
}

/// The nearest root of lane `i`'s ray on `data`'s sphere within
/// `[tnear, tfar]`.
///
/// # Safety
/// As for [`lane_ray`].
#[inline(always)]
unsafe fn lane_root(words: *const f32, n: usize, i: usize, data: &SphereData) -> Option<f32> {
    // SAFETY: the caller's contract, passed on.
    let ray = unsafe { lane_ray(words, n, i) };
    intersect_sphere(&ray, &data.sphere, ray.t_max)
}

/// The rays of an `N`-lane SoA block at `words` against `data`'s sphere, all
/// lanes at once: the lanes `valid` marks whose ray meets the sphere within
/// `[tnear, tfar]`, and that nearest root. `N` is [`LANES`] (16-ray packets)
/// or half of it (the 8-ray packets of CPUs without native 16-wide ones, see
/// `packet.rs`), whose block fills the first half of the lanes. The same
/// operations in the same order as [`intersect_sphere`], lane-wise, so each
/// lane's answer is the scalar test's bit for bit
/// (`tests::spheres_answer_with_the_analytic_test_bit_for_bit`). Inactive
/// lanes may hold anything: they compute garbage and are masked off; lanes
/// from `N` on are inactive zeros.
///
/// # Safety
/// `words` points to a live Embree ray block of `N` lanes (at least the 12
/// ray words of each) and `valid` to its `N` lane flags.
#[inline(always)]
unsafe fn packet_roots<const N: usize>(
    words: *const f32,
    valid: *const i32,
    data: &SphereData,
) -> (Mask, F32s) {
    const { assert!(N <= LANES) };
    // SAFETY: the caller's contract: field `f < 12` is the `N` words at
    // `f·N`, and `valid` holds `N` ints; unaligned reads of plain data.
    let (field, active) = unsafe {
        let field = |f: usize| {
            let mut lanes = [0.0f32; LANES];
            lanes[..N].copy_from_slice(&words.add(f * N).cast::<[f32; N]>().read_unaligned());
            F32s(lanes)
        };
        let flags = valid.cast::<[i32; N]>().read_unaligned();
        (field, Mask::from_fn(|i| i < N && flags[i] != 0))
    };
    let v3 = |f: usize| V3s {
        x: field(f),
        y: field(f + 1),
        z: field(f + 2),
    };
    let (origin, dir) = (v3(ORG), v3(DIR));
    let (tnear, tfar) = (field(TNEAR), field(TFAR));
    let s = data.sphere;
    let l = V3s {
        x: origin.x - s.center.x,
        y: origin.y - s.center.y,
        z: origin.z - s.center.z,
    };
    let a = dir.length_squared();
    let b = -l.dot(dir);
    let disc = a * s.radius * s.radius - l.cross(dir).length_squared();
    // `disc >= 0` is false for NaN, as the scalar test's early return.
    let meets = active & !a.eq(F32s::splat(0.0)) & disc.ge(F32s::splat(0.0));
    let c = l.length_squared() - s.radius * s.radius;
    let root = disc.sqrt();
    let q = b + F32s(std::array::from_fn(|i| root.0[i].copysign(b.0[i])));
    let (x, y) = (c / q, q / a);
    let ordered = x.lt(y) | x.eq(y);
    let tangent = q.eq(F32s::splat(0.0));
    let zero = F32s::splat(0.0);
    let t0 = tangent.select(zero, ordered.select(x, y));
    let t1 = tangent.select(zero, ordered.select(y, x));
    let within = |t: F32s| t.ge(tnear) & tfar.ge(t);
    let (in0, in1) = (within(t0), within(t1));
    (meets & (in0 | in1), in0.select(t0, t1))
}

/// Bounds of the sphere: the centre ± the radius, grown by a few ulps so that
/// rounding in Embree's box tests never drops a grazing hit the exact test
/// accepts.
pub(super) unsafe extern "C" fn bounds(args: *const ffi::RTCBoundsFunctionArguments) {
    // SAFETY: Embree passes valid arguments whose user pointer is the
    // `SphereData` this geometry was created with (kept alive by its `Arc`),
    // and a writable `bounds_o`.
    let (data, out) = unsafe {
        let args = &*args;
        (
            &*(args.geometryUserPtr as *const SphereData),
            &mut *args.bounds_o,
        )
    };
    let s = data.sphere;
    let r = s.radius.abs();
    let pad = Vec3::splat(r) + s.center.abs().max(Vec3::splat(r)) * (4.0 * f32::EPSILON);
    let (lo, hi) = (s.center - pad, s.center + pad);
    out.lower_x = lo.x;
    out.lower_y = lo.y;
    out.lower_z = lo.z;
    out.upper_x = hi.x;
    out.upper_y = hi.y;
    out.upper_z = hi.z;
}

/// Closest-hit callback: shortens `tfar` and writes the hit of every active
/// lane whose ray meets the sphere before its current `tfar`.
pub(super) unsafe extern "C" fn intersect(args: *const ffi::RTCIntersectFunctionNArguments) {
    // SAFETY: Embree passes valid arguments: `valid` holds `N` ints, `rayhit`
    // an SoA ray/hit block of `N` lanes (the ray's 12 words, then the hit's
    // 7 + LEVELS words, each `N` wide), `context` the query's context, and the
    // user pointer is this geometry's `SphereData` (kept alive by its `Arc`).
    unsafe {
        let args = &*args;
        let n = args.N as usize;
        let data = &*(args.geometryUserPtr as *const SphereData);
        let words = args.rayhit.cast::<f32>();
        let inst = (*args.context).instID;
        // Packets: every lane's root at once, then only the hit lanes written.
        let packet = match n {
            LANES => Some(packet_roots::<LANES>(words, args.valid, data)),
            HALF => Some(packet_roots::<HALF>(words, args.valid, data)),
            _ => None,
        };
        for i in 0..n {
            let root = match &packet {
                Some((hit, t)) => hit.get(i).then(|| t.0[i]),
                None if *args.valid.add(i) != 0 => lane_root(words, n, i, data),
                None => None,
            };
            let Some(t) = root else {
                continue;
            };
            let ray = lane_ray(words, n, i);
            let ng = ray.origin + ray.dir * t - data.sphere.center;
            *words.add(TFAR * n + i) = t;
            let hit = words.add(RAY_WORDS * n);
            let hit_u32 = hit.cast::<u32>();
            *hit.add(NG * n + i) = ng.x;
            *hit.add((NG + 1) * n + i) = ng.y;
            *hit.add((NG + 2) * n + i) = ng.z;
            *hit.add(U * n + i) = 0.0;
            *hit.add(V * n + i) = 0.0;
            *hit_u32.add(PRIM_ID * n + i) = args.primID;
            *hit_u32.add(GEOM_ID * n + i) = args.geomID;
            for (level, &id) in inst.iter().enumerate().take(LEVELS) {
                *hit_u32.add((INST_ID + level) * n + i) = id;
            }
        }
    }
}

/// Occlusion callback: sets `tfar` to −∞ (Embree's "occluded") for every
/// active lane whose ray meets the sphere within its range.
pub(super) unsafe extern "C" fn occluded(args: *const ffi::RTCOccludedFunctionNArguments) {
    // SAFETY: as in `intersect`, with `ray` an SoA ray block of `N` lanes.
    unsafe {
        let args = &*args;
        let n = args.N as usize;
        let data = &*(args.geometryUserPtr as *const SphereData);
        let words = args.ray.cast::<f32>();
        let packet = match n {
            LANES => Some(packet_roots::<LANES>(words, args.valid, data)),
            HALF => Some(packet_roots::<HALF>(words, args.valid, data)),
            _ => None,
        };
        if let Some((hit, _)) = packet {
            for i in hit.lanes() {
                *words.add(TFAR * n + i) = f32::NEG_INFINITY;
            }
            return;
        }
        for i in 0..n {
            if *args.valid.add(i) != 0 && lane_root(words, n, i, data).is_some() {
                *words.add(TFAR * n + i) = f32::NEG_INFINITY;
            }
        }
    }
}

/// The user pointer handed to Embree for `data`.
pub(super) fn user_ptr(data: &SphereData) -> *mut c_void {
    (data as *const SphereData).cast_mut().cast()
}
