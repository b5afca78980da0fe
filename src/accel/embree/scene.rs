//! Embree scenes: a [`SceneBuilder`] collects geometries under chosen ids and
//! commits into an immutable [`Scene`], which is `Send + Sync` and answers
//! single-ray queries from any number of threads.

use super::device::Device;
use super::ffi;
use super::geometry::Geometry;
use super::packet::{self, PacketWidth};
use super::query::{self, RawHit, RayQuery};
use super::sphere::SphereData;
use crate::accel::Traversal;
use std::sync::Arc;

/// A scene under construction. Not shared between threads.
pub struct SceneBuilder {
    raw: ffi::RTCScene,
    device: Device,
    /// Scenes instanced by this one. Embree retains them too; keeping our own
    /// references makes their lifetime obvious on the Rust side.
    children: Vec<Arc<Scene>>,
    /// The callback data of attached user geometries (see `Geometry::sphere`).
    user: Vec<Arc<SphereData>>,
}

impl Drop for SceneBuilder {
    fn drop(&mut self) {
        if !self.raw.is_null() {
            // SAFETY: `raw` is a valid scene we hold one reference to (null
            // once `commit` moved it into a `Scene`).
            unsafe { ffi::rtcReleaseScene(self.raw) };
        }
    }
}

impl SceneBuilder {
    /// An empty scene. [`Traversal::Robust`] selects `RTC_SCENE_FLAG_ROBUST`
    /// (no traversal shortcuts that trade accuracy for speed; watertight edges).
    pub fn new(device: &Device, traversal: Traversal) -> Result<Self, String> {
        // SAFETY: the device is valid while `device` lives.
        let raw = unsafe { ffi::rtcNewScene(device.raw()) };
        if raw.is_null() {
            let why = device.check("rtcNewScene").err();
            return Err(why.unwrap_or_else(|| "rtcNewScene returned null".into()));
        }
        let flags = if traversal == Traversal::Robust {
            ffi::RTC_SCENE_FLAG_ROBUST
        } else {
            ffi::RTC_SCENE_FLAG_NONE
        };
        // SAFETY: `raw` is a valid, uncommitted scene.
        unsafe { ffi::rtcSetSceneFlags(raw, flags) };
        let builder = SceneBuilder {
            raw,
            device: device.clone(),
            children: Vec::new(),
            user: Vec::new(),
        };
        device.check("rtcSetSceneFlags")?;
        Ok(builder)
    }

    /// Attaches `geometry` with geometry id `id` (reported back as
    /// [`RawHit::geom_id`], or as [`RawHit::inst_id`] for an instance). Ids
    /// must be unique within the scene and below `u32::MAX`.
    pub fn attach(&mut self, geometry: &Geometry, id: u32) -> Result<(), String> {
        if id == ffi::RTC_INVALID_GEOMETRY_ID {
            return Err("geometry id u32::MAX is reserved by Embree".into());
        }
        // SAFETY: both handles are valid; the scene retains the geometry, and
        // the data its callbacks read is kept below for the scene's lifetime.
        unsafe { ffi::rtcAttachGeometryByID(self.raw, geometry.raw(), id) };
        if let Some(data) = geometry.user_data() {
            self.user.push(Arc::clone(data));
        }
        self.device.check("rtcAttachGeometryByID")
    }

    /// Attaches an instance of `child` (see [`Geometry::instance`]) under `id`
    /// and keeps `child` alive as long as this scene.
    pub fn attach_instance(
        &mut self,
        child: &Arc<Scene>,
        steps: &[glam::Affine3A],
        id: u32,
    ) -> Result<(), String> {
        let geometry = Geometry::instance(&self.device, child, steps)?;
        self.attach(&geometry, id)?;
        if !self.children.iter().any(|c| Arc::ptr_eq(c, child)) {
            self.children.push(Arc::clone(child));
        }
        Ok(())
    }

    /// Builds this scene with Embree's low-quality (Morton-code) builder
    /// instead of its default SAH one: faster to trace for a handful of large
    /// triangles (see `EmbreeAccel::on_device`).
    pub fn use_low_quality_build(&mut self) -> Result<(), String> {
        // SAFETY: `raw` is a valid, uncommitted scene.
        unsafe { ffi::rtcSetSceneBuildQuality(self.raw, ffi::RTC_BUILD_QUALITY_LOW) };
        self.device.check("rtcSetSceneBuildQuality")
    }

    /// Builds the acceleration structure. Surfaces every error Embree reported
    /// while this scene was assembled.
    pub fn commit(mut self) -> Result<Scene, String> {
        // SAFETY: `raw` is a valid scene whose geometries are all committed.
        unsafe { ffi::rtcCommitScene(self.raw) };
        self.device.check("rtcCommitScene")?;
        let raw = std::mem::replace(&mut self.raw, std::ptr::null_mut());
        Ok(Scene {
            raw,
            device: self.device.clone(),
            _children: std::mem::take(&mut self.children),
            _user: std::mem::take(&mut self.user),
        })
    }
}

/// A committed, immutable Embree scene.
pub struct Scene {
    raw: ffi::RTCScene,
    // Field order matters only for readability: `Drop` releases `raw` first,
    // then the children and the device go.
    _children: Vec<Arc<Scene>>,
    /// Callback data of its user geometries, freed only after `raw` is
    /// released (`Drop` runs before the fields are dropped).
    _user: Vec<Arc<SphereData>>,
    device: Device,
}

// SAFETY: a committed scene is never modified again (no method takes it
// mutably or calls an Embree mutator), and Embree documents rtcIntersect1 /
// rtcOccluded1 on a committed scene as thread-safe. Releasing it from another
// thread is allowed too.
unsafe impl Send for Scene {}
// SAFETY: see `Send`; `&Scene` only offers queries.
unsafe impl Sync for Scene {}

impl Drop for Scene {
    fn drop(&mut self) {
        // SAFETY: `raw` is a valid scene we hold one reference to.
        unsafe { ffi::rtcReleaseScene(self.raw) };
    }
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("children", &self._children.len())
            .finish_non_exhaustive()
    }
}

impl Scene {
    pub(super) fn raw(&self) -> ffi::RTCScene {
        self.raw
    }

    /// The device this scene was built on.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// Closest hit along `ray`, or `None`. `coherent` marks camera-like rays.
    #[inline]
    pub fn intersect1(&self, ray: &RayQuery, coherent: bool) -> Option<RawHit> {
        query::intersect1(self, ray, coherent)
    }

    /// True when anything blocks `ray` within its `[tnear, tfar]`.
    #[inline]
    pub fn occluded1(&self, ray: &RayQuery, coherent: bool) -> bool {
        query::occluded1(self, ray, coherent)
    }

    /// [`intersect1`](Self::intersect1) for up to [`PACKET`](super::PACKET) rays at once
    /// (one `rtcIntersect16`, or two `rtcIntersect8` as `width` says):
    /// `out[i]` answers `rays[i]` for `i < min(rays.len(), out.len(), PACKET)`;
    /// other slots are untouched.
    #[inline]
    pub fn intersect16(
        &self,
        rays: &[RayQuery],
        out: &mut [Option<RawHit>],
        coherent: bool,
        width: PacketWidth,
    ) {
        packet::intersect16(self, rays, out, coherent, width)
    }

    /// [`occluded1`](Self::occluded1) for up to [`PACKET`](super::PACKET) rays
    /// at once (one `rtcOccluded16`, or two `rtcOccluded8`): `out[i]` answers
    /// `rays[i]` for `i < min(rays.len(), out.len(), PACKET)`; other slots are
    /// untouched. Always traversed as incoherent rays: Debian's Embree 3.13.5
    /// can hang on coherent occlusion packets (see `packet.rs`).
    #[inline]
    pub fn occluded16(&self, rays: &[RayQuery], out: &mut [bool], width: PacketWidth) {
        packet::occluded16(self, rays, out, width)
    }
}
