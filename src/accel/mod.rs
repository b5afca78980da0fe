//! Ray traversal behind one interface. Embree (through our safe wrapper), the
//! pure-Rust BVH and the brute-force reference all return the same [`Hit`], so
//! shading code is shared and the backends can be compared exactly.

pub mod brute;
pub mod bvh;
#[cfg(feature = "embree")]
#[allow(unsafe_code)] // the one place with FFI; every block documents its soundness
pub mod embree;
pub mod validate;

pub use crate::geometry::Hit;
use crate::geometry::{Instance, Ray, Shape};
use crate::math::lanes::{F32s, LANES, V3s};
use std::fmt;

/// A built, immutable acceleration structure, queried from many threads.
pub trait Accel: Send + Sync {
    /// Closest hit with `t` in `[ray.t_min, ray.t_max]`.
    fn intersect(&self, ray: &Ray) -> Option<Hit>;
    /// True when anything is hit with `t` in `[ray.t_min, ray.t_max]`; agrees with
    /// `intersect(ray).is_some()`.
    fn occluded(&self, ray: &Ray) -> bool;
    /// Closest hit for a coherent ray (camera rays); backends may use it as a hint.
    fn intersect_coherent(&self, ray: &Ray) -> Option<Hit> {
        self.intersect(ray)
    }
    /// Closest hits of a batch: `out[i] = intersect(&rays[i])` for
    /// `i < min(rays.len(), out.len())`. `coherent` says the rays are alike
    /// (same region, similar directions), so a backend may trace them as packets.
    fn intersect_batch(&self, rays: &[Ray], out: &mut [Option<Hit>], coherent: bool) {
        for (slot, ray) in out.iter_mut().zip(rays) {
            *slot = if coherent {
                self.intersect_coherent(ray)
            } else {
                self.intersect(ray)
            };
        }
    }
    /// Occlusion of a batch: `out[i] = occluded(&rays[i])`; `coherent` as in
    /// [`intersect_batch`](Self::intersect_batch).
    fn occluded_batch(&self, rays: &[Ray], out: &mut [bool], coherent: bool) {
        let _ = coherent;
        for (slot, ray) in out.iter_mut().zip(rays) {
            *slot = self.occluded(ray);
        }
    }
    /// Closest hits of the first `n` rays of the groups `groups` of
    /// [`LANES`] rays side by side (ray `i` is lane `i % LANES` of group
    /// `i / LANES`): `out[i] = intersect(&ray i)` for `i < n`, the other slots
    /// untouched. `coherent` as in [`intersect_batch`](Self::intersect_batch).
    fn intersect_lanes(
        &self,
        groups: &[RayLanes<'_>],
        n: usize,
        coherent: bool,
        out: &mut [Option<Hit>],
    ) {
        let mut batch = [Ray::new(glam::Vec3::ZERO, glam::Vec3::Z); LANES];
        for (rays, out) in with_slots(groups, n, out) {
            self.intersect_batch(rays.unpack(out.len(), &mut batch), out, coherent);
        }
    }
    /// Occlusion of the first `n` rays of `groups` (numbered as in
    /// [`intersect_lanes`](Self::intersect_lanes)): `out[i] = occluded(&ray i)`.
    fn occluded_lanes(&self, groups: &[RayLanes<'_>], n: usize, out: &mut [bool]) {
        let mut batch = [Ray::new(glam::Vec3::ZERO, glam::Vec3::Z); LANES];
        for (rays, out) in with_slots(groups, n, out) {
            self.occluded_batch(rays.unpack(out.len(), &mut batch), out, false);
        }
    }
    /// Backend name as the CLI prints it: `embree`, `bvh` or `brute`.
    fn name(&self) -> &'static str;
    /// How batches go to a packet library, as the CLI prints it (`16` for
    /// 16-ray packets, `8x2` for two 8-ray halves); `None` for backends that
    /// trace batches ray by ray.
    fn packets(&self) -> Option<&'static str> {
        None
    }
}

/// [`LANES`] rays side by side (structure of arrays), as the path tracer's
/// wave keeps them and Embree's packets take them: lane `i` is `origin + t·dir` for `t` in
/// `[t_min, t_max]`, at shutter time `time`, all lane `i` of each field.
#[derive(Clone, Copy)]
pub struct RayLanes<'a> {
    pub origin: &'a V3s,
    pub dir: &'a V3s,
    pub t_min: &'a F32s,
    pub t_max: &'a F32s,
    pub time: &'a F32s,
}

impl RayLanes<'_> {
    /// Lane `lane` (`< LANES`) as a scalar [`Ray`].
    #[inline]
    pub fn ray(&self, lane: usize) -> Ray {
        Ray {
            origin: self.origin.lane(lane),
            dir: self.dir.lane(lane),
            t_min: self.t_min.0[lane],
            t_max: self.t_max.0[lane],
            time: self.time.0[lane],
        }
    }

    /// Lanes `0..n` (at most [`LANES`]) as scalar [`Ray`]s, written into `batch`.
    fn unpack<'b>(&self, n: usize, batch: &'b mut [Ray; LANES]) -> &'b [Ray] {
        let batch = &mut batch[..n.min(LANES)];
        for (lane, ray) in batch.iter_mut().enumerate() {
            *ray = self.ray(lane);
        }
        batch
    }
}

/// Each of the groups holding the first `n` rays of `groups` (numbered as in
/// [`Accel::intersect_lanes`]), with its rays' slots in `out`: the last group's
/// slots stop at `n`, and at `out`'s end.
pub(crate) fn with_slots<'g, 'r, 'o, T>(
    groups: &'g [RayLanes<'r>],
    n: usize,
    out: &'o mut [T],
) -> impl Iterator<Item = (&'g RayLanes<'r>, &'o mut [T])> {
    let n = n.min(groups.len() * LANES).min(out.len());
    groups.iter().zip(out[..n].chunks_mut(LANES))
}

/// Which traversal backend to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    Embree,
    Bvh,
    Brute,
}

impl Backend {
    /// The default: Embree when compiled in, else the BVH.
    pub fn default_available() -> Self {
        if cfg!(feature = "embree") {
            Backend::Embree
        } else {
            Backend::Bvh
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Backend::Embree => "embree",
            Backend::Bvh => "bvh",
            Backend::Brute => "brute",
        })
    }
}

/// Errors from building an accelerator.
#[derive(Debug, thiserror::Error)]
pub enum AccelError {
    #[error("this Ember was built without Embree (the `embree` feature); use --backend bvh")]
    EmbreeUnavailable,
    #[error("embree: {0}")]
    Embree(String),
    #[error("invalid geometry: {0}")]
    InvalidGeometry(String),
}

/// How Embree traverses: watertight or fast (see [`embree::EmbreeAccel::new`]).
/// The BVH and brute force have one mode and ignore it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Traversal {
    /// `RTC_SCENE_FLAG_ROBUST`: no ray slips through shared edges; what the
    /// cross-check uses.
    Robust,
    /// Embree's default, faster kernels: what renders use unless asked.
    #[default]
    Fast,
}

/// Builds the chosen backend over `shapes` placed by `instances`, Embree in
/// robust mode. Instance `i` is reported as `Hit::object == i`.
pub fn build(
    backend: Backend,
    shapes: &[Shape],
    instances: &[Instance],
) -> Result<Box<dyn Accel>, AccelError> {
    build_with(backend, Traversal::Robust, shapes, instances)
}

/// [`build`] with Embree's traversal mode chosen.
pub fn build_with(
    backend: Backend,
    traversal: Traversal,
    shapes: &[Shape],
    instances: &[Instance],
) -> Result<Box<dyn Accel>, AccelError> {
    #[cfg(not(feature = "embree"))]
    let _ = traversal;
    match backend {
        Backend::Brute => Ok(Box::new(brute::BruteForce::new(shapes, instances)?)),
        Backend::Bvh => Ok(Box::new(bvh::Bvh::new(shapes, instances)?)),
        #[cfg(feature = "embree")]
        Backend::Embree => Ok(Box::new(embree::EmbreeAccel::new(
            shapes, instances, traversal,
        )?)),
        #[cfg(not(feature = "embree"))]
        Backend::Embree => Err(AccelError::EmbreeUnavailable),
    }
}
