//! The ray/hit memory Embree writes into, sized for the library that runs, not
//! only for the header the build read.
//!
//! `RTCHit` grows with the library's build configuration: Embree 4.3 added
//! `instPrimID[RTC_MAX_INSTANCE_LEVEL_COUNT]` after `instID`, present when the
//! library is built with instance arrays (`EMBREE_GEOMETRY_INSTANCE_ARRAY`). A
//! 4.4 library built that way (the `embreex4` wheel's) writes it on every hit,
//! also through headers that lack it (the 4.2 headers of `embree4-sys`): 4 bytes
//! past a header-sized `RTCRayHit` and 64 past an `RTCRayHit16`. That is what
//! made `tests::wrapper::direct_geometry_reports_invalid_instance_id` segfault
//! on 4.4: the stray store landed in the test's stack frame.
//!
//! So every query hands Embree a `RayHitSlot` / `RayHit16Slot`: the header's
//! struct followed by spare room for `instPrimID` at the header's instance level
//! count. The fields Ember reads (`tfar`, `u`, `v`, `primID`, `geomID`,
//! `instID[0]`) sit at the same offsets in every Embree 3 and 4 layout (pinned by
//! the tests below). And before the first device is handed out, `check` traces
//! one ray of each kind through an instance into buffers with a large guard and
//! measures how far the library writes: a library that writes past the spare
//! room (say, one built with more instance levels than the header declares) is
//! refused with an error naming the header, so a mismatch is an `Err`, never a
//! memory overwrite.

use super::device::Device;
use super::ffi;
use super::geometry::Geometry;
use super::query::{self, RayQuery};
use super::scene::{Scene, SceneBuilder};
use crate::accel::Traversal;
use crate::geometry::TriangleMesh;
use glam::Vec3;
use std::sync::{Arc, OnceLock};

const LEVELS: usize = ffi::RTC_MAX_INSTANCE_LEVEL_COUNT as usize;
const PACKET: usize = 16;
const HALF: usize = PACKET / 2;

/// The `rtcore.h` the build generated its bindings from (set by `build.rs`).
pub const HEADER: &str = env!("EMBER_EMBREE_HEADER");

/// An `RTCRayHit` with room after it for the hit fields a library may append
/// (`instPrimID`). Embree gets a pointer to `rh`; it may write into `spare`.
#[repr(C, align(16))]
#[derive(Clone, Copy, Default)]
pub(super) struct RayHitSlot {
    pub rh: ffi::RTCRayHit,
    _spare: [u32; LEVELS],
}

/// An `RTCRayHit16` with room for `instPrimID[levels][16]` after it.
#[repr(C, align(64))]
#[derive(Clone, Copy, Default)]
pub(super) struct RayHit16Slot {
    pub rh: ffi::RTCRayHit16,
    _spare: [[u32; PACKET]; LEVELS],
}

/// An `RTCRayHit8` with room for `instPrimID[levels][8]` after it: the
/// half-packets of CPUs without native 16-wide packets (see `packet.rs`).
#[repr(C, align(32))]
#[derive(Clone, Copy, Default)]
pub(super) struct RayHit8Slot {
    pub rh: ffi::RTCRayHit8,
    _spare: [[u32; HALF]; LEVELS],
}

impl RayHitSlot {
    pub(super) fn new(rh: ffi::RTCRayHit) -> Self {
        RayHitSlot {
            rh,
            _spare: [0; LEVELS],
        }
    }

    /// The pointer Embree gets: to `rh`, derived from the whole slot, so the
    /// library's writes into the spare room stay inside what it points to.
    pub(super) fn as_mut_ptr(&mut self) -> *mut ffi::RTCRayHit {
        (self as *mut Self).cast()
    }
}

impl RayHit16Slot {
    /// As [`RayHitSlot::as_mut_ptr`].
    pub(super) fn as_mut_ptr(&mut self) -> *mut ffi::RTCRayHit16 {
        (self as *mut Self).cast()
    }
}

impl RayHit8Slot {
    /// As [`RayHitSlot::as_mut_ptr`].
    pub(super) fn as_mut_ptr(&mut self) -> *mut ffi::RTCRayHit8 {
        (self as *mut Self).cast()
    }
}

// Embree's alignment rules: 16 bytes for single rays, 32 for 8-ray packets,
// 64 for 16-ray packets.
const _: () = assert!(std::mem::align_of::<RayHitSlot>() >= 16);
const _: () = assert!(std::mem::align_of::<RayHit8Slot>() >= 32);
const _: () = assert!(std::mem::align_of::<RayHit16Slot>() >= 64);
// The spare room covers `instPrimID[levels]` (single) and `[levels][16]` (packet).
const _: () = assert!(Overrun::ALLOWED.single >= 4 * LEVELS);
const _: () = assert!(Overrun::ALLOWED.packet >= 4 * PACKET * LEVELS);
const _: () = assert!(Overrun::ALLOWED.half >= 4 * HALF * LEVELS);
// `rh` first, so a pointer to the slot is a pointer to the header's struct.
const _: () = assert!(std::mem::offset_of!(RayHitSlot, rh) == 0);
const _: () = assert!(std::mem::offset_of!(RayHit8Slot, rh) == 0);
const _: () = assert!(std::mem::offset_of!(RayHit16Slot, rh) == 0);

/// How far past the header's struct one library call wrote, in bytes, given
/// the guard bytes that followed it (filled with [`SENTINEL`] before the call).
fn written_past(guard: &[u8]) -> usize {
    guard
        .iter()
        .rposition(|&b| b != SENTINEL)
        .map_or(0, |i| i + 1)
}

const SENTINEL: u8 = 0x5a;
/// Guard bytes behind each probe buffer: far more than any known extension.
const GUARD: usize = 4096;

#[repr(C, align(64))]
struct Guarded<T> {
    value: T,
    guard: [u8; GUARD],
}

impl<T> Guarded<T> {
    fn new(value: T) -> Box<Self> {
        Box::new(Guarded {
            value,
            guard: [SENTINEL; GUARD],
        })
    }
}

/// What the probe measured: bytes the library wrote past the header's
/// `RTCRayHit`, `RTCRayHit16` and `RTCRayHit8`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overrun {
    pub single: usize,
    pub packet: usize,
    pub half: usize,
}

impl Overrun {
    /// The spare room every query provides behind the header's structs.
    pub const ALLOWED: Overrun = Overrun {
        single: std::mem::size_of::<RayHitSlot>() - std::mem::size_of::<ffi::RTCRayHit>(),
        packet: std::mem::size_of::<RayHit16Slot>() - std::mem::size_of::<ffi::RTCRayHit16>(),
        half: std::mem::size_of::<RayHit8Slot>() - std::mem::size_of::<ffi::RTCRayHit8>(),
    };

    fn fits(&self) -> bool {
        self.single <= Self::ALLOWED.single
            && self.packet <= Self::ALLOWED.packet
            && self.half <= Self::ALLOWED.half
    }
}

/// A top-level scene whose only geometry is an instance (id 0) of the unit
/// triangle `(0,0,0), (1,0,0), (0,1,0)`: a hit through it writes every hit field.
fn probe_scene(device: &Device) -> Result<Scene, String> {
    let tri = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    };
    let mut proto = SceneBuilder::new(device, Traversal::Robust)?;
    proto.attach(&Geometry::triangles(device, &tri)?, 0)?;
    let proto = Arc::new(proto.commit()?);
    let mut top = SceneBuilder::new(device, Traversal::Robust)?;
    top.attach_instance(&proto, &[glam::Affine3A::IDENTITY], 0)?;
    top.commit()
}

/// Traces one single ray, one full 16-ray packet and one full 8-ray packet at
/// the probe scene into guarded buffers and reports how far past the header's
/// structs the library wrote.
pub fn measure(device: &Device) -> Result<Overrun, String> {
    let scene = probe_scene(device)?;
    let q = RayQuery::new([0.25, 0.25, 1.0], [0.0, 0.0, -1.0], 0.0, f32::INFINITY, 0.0);

    let mut one = Guarded::new(query::make_rayhit(&q));
    let ptr: *mut Guarded<ffi::RTCRayHit> = &mut *one;
    // SAFETY: `ptr` points to a live, 64-byte aligned allocation of
    // `size_of::<ffi::RTCRayHit>() + GUARD` bytes that starts with an
    // initialised RTCRayHit; GUARD exceeds the slot's spare room.
    unsafe { query::raw_intersect1(&scene, ptr.cast(), false) };
    if one.value.hit.geomID == ffi::RTC_INVALID_GEOMETRY_ID {
        return Err("Embree layout probe: the probe ray missed its triangle".into());
    }

    let mut many = Guarded::new(ffi::RTCRayHit16::default());
    for lane in 0..PACKET {
        super::packet::set_lane(&mut many.value, lane, &q);
    }
    let ptr: *mut Guarded<ffi::RTCRayHit16> = &mut *many;
    // SAFETY: as above, for an RTCRayHit16 with every lane valid and initialised.
    unsafe { super::packet::raw_intersect16(&scene, &super::packet::ALL_LANES, ptr.cast(), false) };
    if many
        .value
        .hit
        .geomID
        .contains(&ffi::RTC_INVALID_GEOMETRY_ID)
    {
        return Err("Embree layout probe: a probe packet lane missed its triangle".into());
    }

    let mut half = Guarded::new(ffi::RTCRayHit8::default());
    for lane in 0..HALF {
        super::packet::set_lane8(&mut half.value, lane, &q);
    }
    let ptr: *mut Guarded<ffi::RTCRayHit8> = &mut *half;
    // SAFETY: as above, for an RTCRayHit8 with every lane valid and initialised.
    unsafe {
        super::packet::raw_intersect8(&scene, &super::packet::ALL_LANES.half(0), ptr.cast(), false)
    };
    if half
        .value
        .hit
        .geomID
        .contains(&ffi::RTC_INVALID_GEOMETRY_ID)
    {
        return Err("Embree layout probe: an 8-ray probe lane missed its triangle".into());
    }
    device.check("Embree layout probe")?;
    Ok(Overrun {
        single: written_past(&one.guard),
        packet: written_past(&many.guard),
        half: written_past(&half.guard),
    })
}

/// `Ok` when the running library writes no further past the header's ray/hit
/// structs than the spare room queries provide. Measured once per process
/// (the library is process-wide), on the first device created.
pub(super) fn check(device: &Device) -> Result<(), String> {
    static RESULT: OnceLock<Result<(), String>> = OnceLock::new();
    RESULT
        .get_or_init(|| {
            let overrun = measure(device)?;
            if overrun.fits() {
                Ok(())
            } else {
                Err(mismatch(device.version(), overrun))
            }
        })
        .clone()
}

fn mismatch(version: i64, o: Overrun) -> String {
    format!(
        "the Embree library ({}.{}.{}) writes {} bytes past RTCRayHit, {} past RTCRayHit16 \
         and {} past RTCRayHit8 as {} declares them (room for {}, {} and {}): header and \
         library disagree on the hit layout; build against the library's own headers \
         (EMBREE_DIR)",
        version / 10_000,
        version / 100 % 100,
        version % 100,
        o.single,
        o.packet,
        o.half,
        HEADER,
        Overrun::ALLOWED.single,
        Overrun::ALLOWED.packet,
        Overrun::ALLOWED.half,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// The fields Ember reads are where every Embree 3.x/4.x library writes
    /// them, whatever the header appends after `instID`.
    #[test]
    fn fields_read_back_sit_at_the_abi_offsets() {
        assert_eq!(size_of::<ffi::RTCRay>(), 48);
        assert_eq!(offset_of!(ffi::RTCRay, tfar), 32);
        assert_eq!(offset_of!(ffi::RTCHit, u), 12);
        assert_eq!(offset_of!(ffi::RTCHit, v), 16);
        assert_eq!(offset_of!(ffi::RTCHit, primID), 20);
        assert_eq!(offset_of!(ffi::RTCHit, geomID), 24);
        assert_eq!(offset_of!(ffi::RTCHit, instID), 28);
        assert_eq!(offset_of!(ffi::RTCRayHit, hit), 48);
        // Packets: SoA, 16 lanes of 4 bytes per field.
        assert_eq!(size_of::<ffi::RTCRay16>(), 12 * 64);
        assert_eq!(offset_of!(ffi::RTCRay16, tfar), 8 * 64);
        assert_eq!(offset_of!(ffi::RTCHit16, u), 3 * 64);
        assert_eq!(offset_of!(ffi::RTCHit16, v), 4 * 64);
        assert_eq!(offset_of!(ffi::RTCHit16, primID), 5 * 64);
        assert_eq!(offset_of!(ffi::RTCHit16, geomID), 6 * 64);
        assert_eq!(offset_of!(ffi::RTCHit16, instID), 7 * 64);
        assert_eq!(offset_of!(ffi::RTCRayHit16, hit), 12 * 64);
        // Half packets: 8 lanes of 4 bytes per field.
        assert_eq!(size_of::<ffi::RTCRay8>(), 12 * 32);
        assert_eq!(offset_of!(ffi::RTCRay8, tfar), 8 * 32);
        assert_eq!(offset_of!(ffi::RTCHit8, u), 3 * 32);
        assert_eq!(offset_of!(ffi::RTCHit8, geomID), 6 * 32);
        assert_eq!(offset_of!(ffi::RTCHit8, instID), 7 * 32);
        assert_eq!(offset_of!(ffi::RTCRayHit8, hit), 12 * 32);
    }

    #[test]
    fn written_past_finds_the_last_changed_guard_byte() {
        let mut g = [SENTINEL; 64];
        assert_eq!(written_past(&g), 0);
        g[3] = 0xff;
        assert_eq!(written_past(&g), 4);
        g[40] = 0;
        assert_eq!(written_past(&g), 41);
    }

    /// On the library this build runs: it writes within the spare room (and
    /// the measurement is printed, so a CI log shows each library's figure).
    #[test]
    fn running_library_writes_within_the_spare_room() {
        let device = Device::new().unwrap();
        let o = measure(&device).unwrap();
        eprintln!(
            "Embree {} with {HEADER}: writes {} / {} / {} bytes past RTCRayHit / RTCRayHit16 / \
             RTCRayHit8",
            device.version(),
            o.single,
            o.packet,
            o.half
        );
        assert!(o.fits(), "{}", mismatch(device.version(), o));
    }

    #[test]
    fn mismatch_names_header_library_and_sizes() {
        let m = mismatch(
            40400,
            Overrun {
                single: 68,
                packet: 1088,
                half: 544,
            },
        );
        assert!(m.contains("4.4.0") && m.contains(HEADER), "{m}");
        assert!(
            m.contains("68 bytes") && m.contains("1088") && m.contains("544"),
            "{m}"
        );
    }
}
