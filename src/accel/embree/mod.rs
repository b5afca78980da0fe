//! Embree backend: the only module of the crate allowed `unsafe`.
//!
//! Layers: `ffi` is the bindgen output for the installed `rtcore.h`;
//! [`Device`], [`SceneBuilder`]/[`Scene`] and [`Geometry`] form a safe wrapper
//! with no lifetimes (reference-counted handles, Embree-owned buffers);
//! [`EmbreeAccel`] adapts it to [`Accel`]. Embree 3 and 4 differ only in
//! `query.rs`, selected by `cfg(embree3)` / `cfg(embree4)` from `build.rs`.
//!
//! Scene layout chosen by [`EmbreeAccel::new`]: an instance with the identity
//! transform and no motion gets its shape's geometry directly in the top-level
//! scene, and so does a still mesh that no other instance uses, with its
//! vertices moved to world space (one flat BVH instead of a two-level one:
//! the course's scenes transform most of their meshes once each, and entering
//! an instance costs more than a small mesh's own triangles). Every other
//! instance is an Embree instance of its shape's prototype scene, one prototype
//! per shape shared by all its instances. Hits are the same either way, up to
//! float rounding: barycentrics and the ray parameter `t` do not change under
//! an affine map. In the top-level
//! scene the geometry id of instance `i`'s geometry (direct or instance) is `i`
//! itself, so `Hit::object` is `instID[0]` when an instance was entered, else
//! `geomID`, and no lookup table is needed.
//!
//! Facts established by the tests in `tests/` (on Debian's Embree 3.13.5):
//! * Spheres are user geometry answered by Ember's analytic test
//!   (`sphere.rs`): Embree's own `RTC_GEOMETRY_TYPE_SPHERE_POINT` (which also
//!   reports the far side for a ray starting inside) made every ray of a
//!   scene with spheres up to twice as slow on Debian's 3.13.5.
//! * Debian's `rtcOccluded16` can loop forever when asked for coherent
//!   traversal (a miscompiled mask in its AVX-512 kernels, not Ember's
//!   input), so occlusion packets always go as incoherent (`packet.rs`).
//! * Debian builds Embree with assertions on: a ray with a NaN or huge
//!   coordinate aborts the process inside `rtcIntersect1`. Such rays never
//!   reach Embree (see [`RayQuery`]); they miss.
//! * The Embree 4 code path runs the whole test suite on Embree 4.4 (the
//!   `embreex4` wheel's library with the `embree4-sys` crate's 4.2 headers,
//!   `tools/embree4-prefix.sh`; CI's second leg). That library writes
//!   `RTCHit::instPrimID`, which those headers do not declare, past the end of
//!   every hit: `layout.rs` gives it room and refuses a library that writes
//!   further.
//! * Without AVX-512 neither library traces 16-ray packets natively; Embree
//!   4, which has no ray streams to split them, then traces them ray by ray.
//!   Such CPUs get their packets as two 8-ray halves (`packet.rs`).

mod device;
mod ffi;
mod geometry;
pub mod layout;
mod packet;
mod query;
mod scene;
mod sphere;
#[cfg(test)]
mod tests;

pub use device::Device;
pub use device::NativePackets;
pub use geometry::{BUFFER_PADDING, Geometry};
pub use packet::{PACKET, PacketWidth};

// The wave's lane groups fill one packet.
const _: () = assert!(LANES == PACKET);
pub use query::{RawHit, RayQuery};
pub use scene::{Scene, SceneBuilder};

use super::{Accel, AccelError, Hit, RayLanes, with_slots};
use crate::accel::Traversal;
use crate::geometry::{Instance, Ray, Shape};
use crate::math::lanes::LANES;
use std::collections::HashMap;
use std::sync::Arc;

/// [`Accel`] over Embree. Immutable once built, `Send + Sync`.
///
/// Hit convention (see [`Hit`]): `object` is the instance index, `prim` the
/// triangle index within that instance's shape, `(u, v)` Embree's barycentrics;
/// spheres report `u = v = 0`, `prim = 0`. `t` is in units of `ray.dir`,
/// world space. Rays are answered for `t` in `[max(t_min, 0), t_max]` (Embree
/// cannot start behind the origin) at `time` clamped to `[0, 1]`.
pub struct EmbreeAccel {
    scene: Scene,
    /// Per instance: its shape is a sphere (Embree's u, v mean nothing there).
    is_sphere: Vec<bool>,
    /// Number of prototype scenes built (one per instanced, non-empty shape
    /// that is not flattened into the top-level scene).
    prototype_count: usize,
    /// How batches go to Embree (16-ray packets or two 8-ray halves).
    width: PacketWidth,
}

impl std::fmt::Debug for EmbreeAccel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EmbreeAccel")
            .field("instances", &self.is_sphere.len())
            .finish_non_exhaustive()
    }
}

fn embree_err(e: String) -> AccelError {
    AccelError::Embree(e)
}

/// One object-space geometry for `shape`, or `None` for an empty mesh.
fn shape_geometry(device: &Device, shape: &Shape) -> Result<Option<Geometry>, AccelError> {
    match shape {
        Shape::Mesh(m) if m.indices.is_empty() => Ok(None),
        Shape::Mesh(m) => Geometry::triangles(device, m).map(Some).map_err(embree_err),
        Shape::Sphere(s) => Geometry::sphere(device, s).map(Some).map_err(embree_err),
    }
}

/// Scenes of at most this many directly held primitives may take Embree's
/// low-quality build ([`low_quality_build_pays`]).
const LOW_QUALITY_MAX_PRIMITIVES: usize = 256;

/// Whether the top-level scene, holding `triangles` triangles and `others`
/// spheres and instances, traces faster built by Embree's low-quality
/// (Morton) builder than by its default SAH one. Measured with `ember bench`
/// (1 thread, Debian's Embree 3.13.5), low against default:
/// - the bench Cornell box (38 triangles): random rays +31 %, camera rays
///   +7 %, shadow rays +25 %; its render 13 % faster;
/// - the 2018 path-tracing box (14 triangles, 2 spheres): random rays +19 %,
///   camera rays −11 %; its render 10–15 % faster;
/// - glossy_area_sphere (10 triangles, 3 spheres and instances): random rays
///   +11 %, camera rays −24 %; its (camera-heavy) render about the same;
/// - `course-2019/hw1/spheres` (2 triangles, 5 spheres): 12 % slower;
/// - the Audi TT: camera rays −23 %; bunny, dragon, science tree: unchanged.
///
/// A sphere or instance in a leaf is a callback or a child traversal, which
/// the low-quality tree's fuller leaves make dearer: the ratio below
/// separates the measured wins from the losses.
fn low_quality_build_pays(triangles: usize, others: usize) -> bool {
    triangles + others <= LOW_QUALITY_MAX_PRIMITIVES && others * 4 <= triangles
}

/// The world-space geometry of `instance` when it is a still, non-empty mesh
/// whose moved vertices are all finite; `None` otherwise (it stays an instance:
/// a scale that overflows is the instance transform's to apply, per ray).
fn flattened_mesh(
    device: &Device,
    shape: &Shape,
    instance: &Instance,
) -> Result<Option<Geometry>, AccelError> {
    let Shape::Mesh(mesh) = shape else {
        return Ok(None);
    };
    if instance.motion != glam::Vec3::ZERO || mesh.indices.is_empty() {
        return Ok(None);
    }
    let xf = instance.object_to_world;
    if !mesh
        .positions
        .iter()
        .all(|&p| xf.transform_point3(p).is_finite())
    {
        return Ok(None);
    }
    Geometry::triangles_moved(device, mesh, &xf)
        .map(Some)
        .map_err(embree_err)
}

impl EmbreeAccel {
    /// Builds on a new device with Embree's default configuration.
    /// `traversal` chooses the scene flags: [`Traversal::Robust`] sets
    /// `RTC_SCENE_FLAG_ROBUST` (watertight triangle tests, conservative box
    /// tests); [`Traversal::Fast`] takes Embree's faster default path, which may
    /// let a ray slip through a shared edge or vertex (about 25 % more rays per
    /// second on Debian's Embree 3.13.5). Instance `i` is reported as
    /// `Hit::object == i`.
    pub fn new(
        shapes: &[Shape],
        instances: &[Instance],
        traversal: Traversal,
    ) -> Result<Self, AccelError> {
        let device = Device::new().map_err(embree_err)?;
        Self::on_device(&device, shapes, instances, traversal)
    }

    /// [`new`](Self::new) on `device`. All input is validated first, by the
    /// rules every backend shares ([`crate::accel::validate`]): any non-finite
    /// coordinate, out-of-range index, non-positive radius, missing shape, or
    /// non-finite or singular transform or motion is an
    /// [`AccelError::InvalidGeometry`] and nothing is handed to Embree. Errors
    /// Embree reports while building come back as [`AccelError::Embree`].
    /// Errors are collected per device, so two builds running at the same time
    /// on one device may see each other's.
    pub fn on_device(
        device: &Device,
        shapes: &[Shape],
        instances: &[Instance],
        traversal: Traversal,
    ) -> Result<Self, AccelError> {
        for (i, shape) in shapes.iter().enumerate() {
            crate::accel::validate::check_shape(i, shape)?;
        }
        for (i, instance) in instances.iter().enumerate() {
            crate::accel::validate::check_instance(i, instance, shapes.len())?;
        }
        // Drop errors left over from other users of a shared device.
        device.take_errors();

        let mut top = SceneBuilder::new(device, traversal).map_err(embree_err)?;
        let mut prototypes: HashMap<u32, Option<Arc<Scene>>> = HashMap::new();
        let mut users = vec![0u32; shapes.len()];
        // What the top-level scene holds directly: triangles, and primitives
        // answered by callbacks or child scenes (spheres, instances).
        let (mut triangles, mut others) = (0usize, 0usize);
        for instance in instances {
            users[instance.shape as usize] += 1;
        }
        for (i, instance) in instances.iter().enumerate() {
            let id = i as u32; // < u32::MAX, checked by check_instance
            let shape = &shapes[instance.shape as usize];
            if instance.is_identity() {
                if let Some(g) = shape_geometry(device, shape)? {
                    top.attach(&g, id).map_err(embree_err)?;
                    match shape {
                        Shape::Mesh(m) => triangles += m.indices.len(),
                        _ => others += 1,
                    }
                }
                continue;
            }
            if users[instance.shape as usize] == 1
                && let Some(g) = flattened_mesh(device, shape, instance)?
            {
                top.attach(&g, id).map_err(embree_err)?;
                if let Shape::Mesh(m) = shape {
                    triangles += m.indices.len();
                }
                continue;
            }
            let proto = match prototypes.get(&instance.shape) {
                Some(p) => p.clone(),
                None => {
                    let p = Self::prototype(device, shape, traversal)?;
                    prototypes.insert(instance.shape, p.clone());
                    p
                }
            };
            let Some(proto) = proto else { continue }; // empty mesh
            let steps = if instance.motion == glam::Vec3::ZERO {
                vec![instance.object_to_world]
            } else {
                vec![instance.transform_at(0.0), instance.transform_at(1.0)]
            };
            top.attach_instance(&proto, &steps, id)
                .map_err(embree_err)?;
            others += 1;
        }
        if low_quality_build_pays(triangles, others) {
            top.use_low_quality_build().map_err(embree_err)?;
        }
        let scene = top.commit().map_err(embree_err)?;
        let is_sphere = instances
            .iter()
            .map(|inst| matches!(shapes[inst.shape as usize], Shape::Sphere(_)))
            .collect();
        let prototype_count = prototypes.values().filter(|p| p.is_some()).count();
        let width = PacketWidth::for_device(device).map_err(embree_err)?;
        Ok(EmbreeAccel {
            scene,
            is_sphere,
            prototype_count,
            width,
        })
    }

    /// The committed prototype scene for `shape` (its geometry under id 0), or
    /// `None` for an empty mesh.
    fn prototype(
        device: &Device,
        shape: &Shape,
        traversal: Traversal,
    ) -> Result<Option<Arc<Scene>>, AccelError> {
        let Some(g) = shape_geometry(device, shape)? else {
            return Ok(None);
        };
        let mut b = SceneBuilder::new(device, traversal).map_err(embree_err)?;
        b.attach(&g, 0).map_err(embree_err)?;
        Ok(Some(Arc::new(b.commit().map_err(embree_err)?)))
    }

    /// The committed top-level Embree scene, for callers that compare query
    /// kinds on it directly (`benches/occlusion.rs`).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// How batches go to Embree: as 16-ray packets or as two 8-ray halves
    /// ([`PacketWidth::for_device`], overridable by `EMBER_EMBREE_PACKET`).
    pub fn packet_width(&self) -> PacketWidth {
        self.width
    }

    /// Sends batches as `width` says from now on (benchmarks and tests compare
    /// the two; the answers are the same).
    pub fn set_packet_width(&mut self, width: PacketWidth) {
        self.width = width;
    }

    /// How many prototype scenes the build created: one per shape that some
    /// non-identity or moving instance uses (shared by all such instances).
    pub fn prototype_count(&self) -> usize {
        self.prototype_count
    }

    #[inline]
    fn query(ray: &Ray) -> RayQuery {
        RayQuery::new(
            ray.origin.to_array(),
            ray.dir.to_array(),
            ray.t_min,
            ray.t_max,
            ray.time,
        )
    }

    #[inline]
    fn to_hit(&self, raw: RawHit) -> Hit {
        let object = if raw.inst_id != ffi::RTC_INVALID_GEOMETRY_ID {
            raw.inst_id
        } else {
            raw.geom_id
        };
        if self
            .is_sphere
            .get(object as usize)
            .copied()
            .unwrap_or(false)
        {
            Hit {
                t: raw.t,
                u: 0.0,
                v: 0.0,
                object,
                prim: 0,
            }
        } else {
            Hit {
                t: raw.t,
                u: raw.u,
                v: raw.v,
                object,
                prim: raw.prim_id,
            }
        }
    }
}

impl Accel for EmbreeAccel {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.scene
            .intersect1(&Self::query(ray), false)
            .map(|h| self.to_hit(h))
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.scene.occluded1(&Self::query(ray), false)
    }

    fn intersect_coherent(&self, ray: &Ray) -> Option<Hit> {
        self.scene
            .intersect1(&Self::query(ray), true)
            .map(|h| self.to_hit(h))
    }

    /// Every batch goes to Embree as closest-hit packets of [`PACKET`]
    /// (`rtcIntersect16`, or two `rtcIntersect8` where the CPU has no native
    /// 16-wide packets: [`PacketWidth`]), flagged coherent or incoherent as
    /// the caller says.
    /// Measured on Embree 3.13.5, x86-64-v3: camera rays run 1.7–3.3× the
    /// single-ray rate (`ember bench`); a path's bounce rays 1.15× (bench box)
    /// and 1.25× (glossy_area_sphere) by `cargo bench --bench bounce`, and
    /// `ember bench`'s incoherent rays 1.29–1.45× (bench box, `veach-ajar`, a
    /// 2022 `tt` scan). The 2018 box and the bench box render 8–14 % faster
    /// on Embree 3 and 4 than with incoherent batches traced ray by ray.
    /// One packet buffer serves the whole batch (`packet::Packet`).
    fn intersect_batch(&self, rays: &[Ray], out: &mut [Option<Hit>], coherent: bool) {
        let mut packet = packet::Packet::new(self.width);
        for (rays, out) in rays.chunks(PACKET).zip(out.chunks_mut(PACKET)) {
            let n = rays.len().min(out.len());
            let query = |i: usize| Self::query(&rays[i]);
            packet.intersect(&self.scene, n, query, coherent, |i, h| {
                out[i] = h.map(|h| self.to_hit(h))
            });
        }
    }

    /// Every batch as occlusion packets of [`PACKET`] (`rtcOccluded16`,
    /// traversed as incoherent rays whatever `coherent` says: Debian's Embree
    /// 3.13.5 can hang on coherent ones, see `packet.rs`). Measured with
    /// `cargo bench --bench occlusion` on sphere scenes: 1.8–2.3× the
    /// single-ray rate for coherent and for incoherent shadow rays, and
    /// 1.3–2.6× the closest-hit packets that stood in for them before.
    fn occluded_batch(&self, rays: &[Ray], out: &mut [bool], _coherent: bool) {
        let mut packet = packet::Packet::new(self.width);
        for (rays, out) in rays.chunks(PACKET).zip(out.chunks_mut(PACKET)) {
            let n = rays.len().min(out.len());
            let query = |i: usize| Self::query(&rays[i]);
            packet.occluded(&self.scene, n, query, |i, o| out[i] = o);
        }
    }

    /// One packet per group (`rtcIntersect16` or two `rtcIntersect8`, as
    /// [`PacketWidth`] says), the lanes read straight from the wave's arrays
    /// (no [`Ray`]s between).
    fn intersect_lanes(
        &self,
        groups: &[RayLanes<'_>],
        n: usize,
        coherent: bool,
        out: &mut [Option<Hit>],
    ) {
        let mut packet = packet::Packet::new(self.width);
        for (rays, out) in with_slots(groups, n, out) {
            packet.intersect_lanes(&self.scene, rays, out.len(), coherent, |i, h| {
                out[i] = h.map(|h| self.to_hit(h))
            });
        }
    }

    /// One packet per group (`rtcOccluded16` or two `rtcOccluded8`), the
    /// lanes read straight from the queue's arrays (traversed as incoherent rays, as in
    /// [`occluded_batch`](Accel::occluded_batch)).
    fn occluded_lanes(&self, groups: &[RayLanes<'_>], n: usize, out: &mut [bool]) {
        let mut packet = packet::Packet::new(self.width);
        for (rays, out) in with_slots(groups, n, out) {
            packet.occluded_lanes(&self.scene, rays, out.len(), |i, o| out[i] = o);
        }
    }

    fn name(&self) -> &'static str {
        "embree"
    }

    fn packets(&self) -> Option<&'static str> {
        Some(match self.width {
            PacketWidth::Sixteen => "16",
            PacketWidth::TwoEights => "8x2",
            PacketWidth::Single => "1",
        })
    }
}
