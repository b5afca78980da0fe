//! Embree geometries: triangle meshes, spheres and instances.
//!
//! A [`Geometry`] is created, filled and committed in one constructor, then
//! attached to a scene builder (which retains it). Buffers are allocated by
//! Embree (`rtcNewBuffer`) and filled in place, so no Rust memory is shared
//! with Embree for meshes. The one exception is a sphere's [`SphereData`],
//! which its callbacks read: it lives in an `Arc` held by the geometry and by
//! every scene it is attached to (`SceneBuilder::attach`), so it outlives every
//! query that can reach it. Every buffer is over-
//! allocated by [`BUFFER_PADDING`] bytes so that the last vertex can be read
//! with a 16-byte SSE load, as Embree requires.
//!
//! Inputs are assumed validated by the caller (`accel::validate`): finite data,
//! indices in range. Embree would reject some bad input itself, but NaNs or
//! out-of-range indices would only surface as wrong hits or reads past the end
//! of a buffer.

use super::device::Device;
use super::ffi;
use super::scene::Scene;
use super::sphere::{self, SphereData};
use crate::geometry::{Sphere, TriangleMesh};
use glam::Affine3A;
use std::sync::Arc;

/// Extra bytes at the end of every buffer (the 16-byte-load rule).
pub const BUFFER_PADDING: usize = 16;

/// Our reference to an Embree buffer, released on drop (also on early return).
struct BufferRef(ffi::RTCBuffer);

impl Drop for BufferRef {
    fn drop(&mut self) {
        if !self.0.is_null() {
            // SAFETY: a valid buffer we hold one reference to.
            unsafe { ffi::rtcReleaseBuffer(self.0) };
        }
    }
}

/// An owned, committed Embree geometry.
pub struct Geometry {
    raw: ffi::RTCGeometry,
    device: Device,
    /// What the callbacks of a user geometry read (spheres); `None` otherwise.
    user: Option<Arc<SphereData>>,
}

impl Drop for Geometry {
    fn drop(&mut self) {
        // SAFETY: `raw` is a valid geometry we hold one reference to; a scene
        // it was attached to keeps its own reference.
        unsafe { ffi::rtcReleaseGeometry(self.raw) };
    }
}

impl Geometry {
    fn new(device: &Device, kind: ffi::RTCGeometryType) -> Result<Self, String> {
        // SAFETY: `device` is valid while the clone we store lives.
        let raw = unsafe { ffi::rtcNewGeometry(device.raw(), kind) };
        if raw.is_null() {
            let why = device.check("rtcNewGeometry").err();
            return Err(why.unwrap_or_else(|| "rtcNewGeometry returned null".into()));
        }
        Ok(Geometry {
            raw,
            device: device.clone(),
            user: None,
        })
    }

    pub(super) fn raw(&self) -> ffi::RTCGeometry {
        self.raw
    }

    /// The data this geometry's callbacks read, which a scene it is attached
    /// to must keep alive.
    pub(super) fn user_data(&self) -> Option<&Arc<SphereData>> {
        self.user.as_ref()
    }

    /// Binds a new padded Embree buffer to `kind`, slot 0, holding `count`
    /// items of `stride` bytes in `format`. `fill` writes the `count · stride / 4`
    /// 32-bit words (float bits or indices) straight into Embree's memory, so
    /// large meshes are not copied twice.
    fn set_buffer(
        &mut self,
        kind: ffi::RTCBufferType,
        format: ffi::RTCFormat,
        stride: usize,
        count: usize,
        fill: impl FnOnce(&mut [u32]),
    ) -> Result<(), String> {
        let len = stride
            .checked_mul(count)
            .filter(|len| len % 4 == 0 && u32::try_from(count).is_ok())
            .ok_or_else(|| format!("buffer of {count} items of {stride} bytes is too large"))?;
        let size = len + BUFFER_PADDING;
        // SAFETY: the device is valid; a null result is handled below.
        let buffer = BufferRef(unsafe { ffi::rtcNewBuffer(self.device.raw(), size) });
        if buffer.0.is_null() {
            let why = self.device.check("rtcNewBuffer").err();
            return Err(why.unwrap_or_else(|| format!("rtcNewBuffer({size} bytes) failed")));
        }
        // SAFETY: `buffer` is a valid buffer of `size` bytes.
        let data = unsafe { ffi::rtcGetBufferData(buffer.0) }.cast::<u8>();
        if data.is_null() || !data.cast::<u32>().is_aligned() {
            return Err("rtcGetBufferData returned an unusable pointer".into());
        }
        // SAFETY: `data` is writable for `size` bytes, owned by `buffer` and
        // used by no one else yet. Zeroing all of it (padding included) makes
        // every word initialised; `data` is 4-aligned (checked), so the first
        // `len / 4` words form a valid `&mut [u32]` for the duration of `fill`.
        let words = unsafe {
            std::ptr::write_bytes(data, 0, size);
            std::slice::from_raw_parts_mut(data.cast::<u32>(), len / 4)
        };
        fill(words);
        // SAFETY: both handles are valid; the geometry retains the buffer and
        // `buffer`'s Drop gives up our reference.
        unsafe { ffi::rtcSetGeometryBuffer(self.raw, kind, 0, format, buffer.0, 0, stride, count) };
        self.device.check("rtcSetGeometryBuffer")
    }

    fn commit(self) -> Result<Self, String> {
        // SAFETY: `raw` is valid and fully described (buffers/transforms set).
        unsafe { ffi::rtcCommitGeometry(self.raw) };
        self.device.check("rtcCommitGeometry")?;
        Ok(self)
    }

    /// A triangle mesh with the positions and indices of `mesh` (object space).
    /// Primitive `i` is `mesh.indices[i]`.
    pub fn triangles(device: &Device, mesh: &TriangleMesh) -> Result<Self, String> {
        Self::triangles_moved(device, mesh, &Affine3A::IDENTITY)
    }

    /// The triangle mesh `mesh` with every vertex moved by `xf` (world space
    /// for a flattened instance); primitive `i` is `mesh.indices[i]`. The moved
    /// vertices are written straight into Embree's buffer (no copy of the mesh
    /// is made here). Every moved coordinate must be finite and every index in
    /// range (the caller checks: `accel::validate`, `flattened_mesh`).
    pub fn triangles_moved(
        device: &Device,
        mesh: &TriangleMesh,
        xf: &Affine3A,
    ) -> Result<Self, String> {
        let mut g = Geometry::new(device, ffi::RTC_GEOMETRY_TYPE_TRIANGLE)?;
        let (vertex, index) = (ffi::RTC_BUFFER_TYPE_VERTEX, ffi::RTC_BUFFER_TYPE_INDEX);
        let identity = *xf == Affine3A::IDENTITY;
        g.set_buffer(
            vertex,
            ffi::RTC_FORMAT_FLOAT3,
            12,
            mesh.positions.len(),
            |w| {
                for (dst, &p) in w.chunks_exact_mut(3).zip(&mesh.positions) {
                    let p = if identity { p } else { xf.transform_point3(p) };
                    dst.copy_from_slice(&p.to_array().map(f32::to_bits));
                }
            },
        )?;
        g.set_buffer(index, ffi::RTC_FORMAT_UINT3, 12, mesh.indices.len(), |w| {
            for (dst, tri) in w.chunks_exact_mut(3).zip(&mesh.indices) {
                dst.copy_from_slice(tri);
            }
        })?;
        g.commit()
    }

    /// One sphere in object space, as user geometry whose callbacks are
    /// Ember's analytic test (`sphere.rs` says why not `SPHERE_POINT`).
    pub fn sphere(device: &Device, sphere: &Sphere) -> Result<Self, String> {
        let mut g = Geometry::new(device, ffi::RTC_GEOMETRY_TYPE_USER)?;
        let data = Arc::new(SphereData { sphere: *sphere });
        let ptr = sphere::user_ptr(&data);
        g.user = Some(data);
        // SAFETY: `g.raw` is a valid user geometry; `ptr` points to the
        // `SphereData` that `g.user` (and later every scene `g` is attached to)
        // keeps alive for as long as Embree can call the callbacks, which only
        // read it. The callbacks have the signatures Embree declares.
        unsafe {
            ffi::rtcSetGeometryUserPrimitiveCount(g.raw, 1);
            ffi::rtcSetGeometryUserData(g.raw, ptr);
            ffi::rtcSetGeometryBoundsFunction(g.raw, Some(sphere::bounds), ptr);
            ffi::rtcSetGeometryIntersectFunction(g.raw, Some(sphere::intersect));
            ffi::rtcSetGeometryOccludedFunction(g.raw, Some(sphere::occluded));
        }
        g.device.check("rtcSetGeometryUserPrimitiveCount")?;
        g.commit()
    }

    /// An instance of the committed `scene` with one object-to-world transform
    /// per time step: one for a static instance, two (shutter open, shutter
    /// close) for linear motion blur over ray time `[0, 1]`.
    pub fn instance(device: &Device, scene: &Scene, steps: &[Affine3A]) -> Result<Self, String> {
        if steps.is_empty() || steps.len() > 2 {
            return Err(format!(
                "instance needs 1 or 2 time steps, got {}",
                steps.len()
            ));
        }
        let g = Geometry::new(device, ffi::RTC_GEOMETRY_TYPE_INSTANCE)?;
        // SAFETY: `g.raw` is a valid instance geometry and `scene.raw()` a valid
        // committed scene, which the instance retains.
        unsafe {
            ffi::rtcSetGeometryInstancedScene(g.raw, scene.raw());
            ffi::rtcSetGeometryTimeStepCount(g.raw, steps.len() as u32);
        }
        for (step, xf) in steps.iter().enumerate() {
            let cols = xf.to_cols_array();
            // SAFETY: `cols` holds 12 floats, the layout of
            // RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR; Embree copies them.
            unsafe {
                ffi::rtcSetGeometryTransform(
                    g.raw,
                    step as u32,
                    ffi::RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR,
                    cols.as_ptr().cast(),
                )
            };
        }
        device.check("rtcSetGeometryTransform")?;
        g.commit()
    }
}
