//! Integrators: the classic recursive (Whitted-style) ray tracer and the path
//! tracer (its one-ray reference in `path`, the batched engine renders run in `wave`).

pub use crate::camera::{IntegratorDesc, PathTracingParams};

/// Counters an integrator keeps per thread; summed and printed after a render.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderStats {
    pub rays: u64,
    /// Samples that came out NaN or infinite and were dropped.
    pub nonfinite_samples: u64,
    /// Camera rays whose first visible hit is the back of a triangle (with
    /// back-face culling off): a hint that the scene expects culling.
    pub camera_back_faces: u64,
    /// Path vertices the SIMD kernel shaded (the rest took the scalar steps).
    pub simd_vertices: u64,
    /// Path vertices the batched engine shaded by the scalar steps (hits on
    /// objects the kernel does not admit, and lanes it handed back).
    pub scalar_vertices: u64,
}

impl std::ops::AddAssign for RenderStats {
    /// Adds another thread's, tile's or pass's counters.
    fn add_assign(&mut self, other: Self) {
        self.rays += other.rays;
        self.nonfinite_samples += other.nonfinite_samples;
        self.camera_back_faces += other.camera_back_faces;
        self.simd_vertices += other.simd_vertices;
        self.scalar_vertices += other.scalar_vertices;
    }
}

pub mod backface_probe;
pub mod debug;
pub mod path;
pub mod rays;
mod scratch;
pub mod surface;
pub mod wave;
pub mod whitted;

use crate::accel::Accel;
use crate::camera::{Camera, CameraDesc, CameraError};
use crate::geometry::Ray;
use crate::light::LightSet;
use crate::math::Rng;
use crate::scene::Scene;
use glam::Vec3;

/// Which integrator renders a camera: the scene's choice, or one forced on
/// every camera (the CLI's `--integrator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum IntegratorChoice {
    /// The scene's choice per camera (`<Renderer>` / `<Integrator>`).
    #[default]
    Scene,
    /// Classic recursive ray tracing.
    Whitted,
    /// Path tracing with the camera's parameters (or defaults).
    Path,
    /// Shading normals as colours.
    Normals,
}

/// The one factory of integrators: the integrator `choice` asks for on
/// `camera`, with the scene's `MaxRecursionDepth` and the path tracer's
/// `overrides` (ignored by the other integrators).
pub fn for_camera(
    choice: IntegratorChoice,
    camera: &CameraDesc,
    scene_depth: u32,
    overrides: &path::PathOverrides,
) -> Result<Box<dyn Integrator>, CameraError> {
    Ok(match (choice, camera.integrator) {
        (IntegratorChoice::Normals, _) => Box::new(debug::Debug::new(debug::DebugMode::Normals)),
        (IntegratorChoice::Whitted, _) | (IntegratorChoice::Scene, IntegratorDesc::Classic) => {
            Box::new(whitted::Whitted::new(Some(Camera::new(camera)?)))
        }
        (IntegratorChoice::Path, desc)
        | (IntegratorChoice::Scene, desc @ IntegratorDesc::PathTracing(_)) => {
            let params = match desc {
                IntegratorDesc::PathTracing(p) => p,
                IntegratorDesc::Classic => PathTracingParams::default(),
            };
            Box::new(path::PathTracer::new(params, scene_depth, overrides))
        }
    })
}

/// What an integrator reads while rendering one camera.
pub struct RenderContext<'a> {
    pub scene: &'a Scene,
    pub accel: &'a dyn Accel,
    pub lights: &'a LightSet,
    /// The objects the path tracer's SIMD kernel shades (empty: every hit
    /// takes the scalar per-vertex steps, the specification).
    pub fast: wave::FastScene,
}

impl<'a> RenderContext<'a> {
    /// The context for rendering `scene` through `accel` under `lights`, with
    /// the SIMD kernel's object table built from them.
    pub fn new(scene: &'a Scene, accel: &'a dyn Accel, lights: &'a LightSet) -> Self {
        RenderContext {
            scene,
            accel,
            lights,
            fast: wave::FastScene::new(scene, lights),
        }
    }

    /// [`new`](Self::new) without the SIMD kernel: every hit is shaded by the
    /// scalar steps (what the kernel is tested against).
    pub fn scalar(scene: &'a Scene, accel: &'a dyn Accel, lights: &'a LightSet) -> Self {
        RenderContext {
            scene,
            accel,
            lights,
            fast: wave::FastScene::default(),
        }
    }
}

/// Estimates the radiance arriving along a camera ray.
pub trait Integrator: Sync {
    /// Radiance (linear RGB) along `ray` towards its origin. May return non-finite
    /// values; the render loop counts and drops them.
    fn li(
        &self,
        ctx: &RenderContext<'_>,
        ray: &Ray,
        rng: &mut Rng,
        stats: &mut RenderStats,
    ) -> Vec3;

    /// Radiance along each of `rays` into `out`, path `i` drawing only from
    /// `rngs[i]`: the same values as calling [`li`](Self::li) per ray (so the
    /// image does not depend on batching). The rays are usually a pixel's
    /// samples, or a few neighbouring pixels', which lets integrators trace
    /// them as packets.
    fn li_batch(
        &self,
        ctx: &RenderContext<'_>,
        rays: &[Ray],
        rngs: &mut [Rng],
        stats: &mut RenderStats,
        out: &mut [Vec3],
    ) {
        for ((ray, rng), o) in rays.iter().zip(rngs.iter_mut()).zip(out.iter_mut()) {
            *o = self.li(ctx, ray, rng, stats);
        }
    }
}
