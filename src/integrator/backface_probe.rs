//! Before rendering: do the cameras look at the backs of triangles?
//!
//! The 2018 path-tracing boxes (`seed-2018-hw7/cornellbox_path_*`) put the
//! camera outside a closed box; its rays meet the back of the front wall first,
//! and the seed's images show the inside, as if camera rays passed through back
//! faces. [`probe_camera`] traces a small grid of pinhole camera rays through
//! the accelerator and counts those whose first hit is the back of a triangle
//! *and* which, passing through back faces, then meet a front face (the inside
//! of the box): a lone plane whose winding faces away from the camera (common in
//! the course's files, and shaded from either side) sees nothing behind itself
//! and does not count. [`choose_culling`] turns culling on for a render when
//! most rays count, unless a flag forces the choice.

use super::rays::{MAX_CULLED_FACES, back_of_triangle, past};
use super::surface::surface_at;
use crate::accel::Accel;
use crate::camera::{Camera, CameraDesc, CameraError, CameraSample};
use crate::geometry::Ray;
use crate::scene::Scene;

/// Camera rays traced per probed camera (a 64 × 64 grid; a few milliseconds).
pub const PROBE_RAYS: u32 = 4096;

/// What a probe saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ProbeCount {
    /// Camera rays traced.
    pub rays: u32,
    /// Of those, rays whose first hit is the back of a triangle and which,
    /// passing through at most [`MAX_CULLED_FACES`] back faces, then hit a
    /// front face or a sphere.
    pub back_faces: u32,
}

impl ProbeCount {
    /// True when strictly more than half of the rays saw a back face first.
    pub fn mostly_back_faces(&self) -> bool {
        u64::from(self.back_faces) * 2 > u64::from(self.rays)
    }

    /// Back-face rays in percent of all rays (0 when no ray was traced).
    pub fn percent(&self) -> f64 {
        if self.rays == 0 {
            0.0
        } else {
            100.0 * f64::from(self.back_faces) / f64::from(self.rays)
        }
    }

    fn add(self, other: ProbeCount) -> ProbeCount {
        ProbeCount {
            rays: self.rays + other.rays,
            back_faces: self.back_faces + other.back_faces,
        }
    }
}

/// Traces about `rays` camera rays of `camera` (pixel-grid points spread
/// evenly over the image, through the lens centre at time 0) and counts those
/// that see the inside of a closed surface through its back faces (see
/// [`ProbeCount::back_faces`]; back faces as [`back_of_triangle`] defines
/// them). Deterministic: no random numbers. `accel` must be built over
/// `scene.instances()`.
pub fn probe_camera(
    scene: &Scene,
    accel: &dyn Accel,
    camera: &CameraDesc,
    rays: u32,
) -> Result<ProbeCount, CameraError> {
    let cam = Camera::new(camera)?;
    let side = f64::from(rays.max(1)).sqrt().ceil() as u32;
    let mut count = ProbeCount::default();
    for j in 0..side {
        for i in 0..side {
            // Cell centres of a side × side grid over the film, in pixel units.
            let x = (f64::from(i) + 0.5) / f64::from(side) * f64::from(cam.width);
            let y = (f64::from(j) + 0.5) / f64::from(side) * f64::from(cam.height);
            let (px, py) = (x.floor() as u32, y.floor() as u32);
            let sample = CameraSample {
                film: glam::Vec2::new((x - x.floor()) as f32, (y - y.floor()) as f32),
                ..CameraSample::CENTER
            };
            let ray = cam.generate_ray(px.min(cam.width - 1), py.min(cam.height - 1), &sample);
            count.rays += 1;
            if sees_inside_through_back_faces(scene, accel, ray) {
                count.back_faces += 1;
            }
        }
    }
    Ok(count)
}

/// True when `ray` first meets the back of a triangle and, continuing past
/// back faces as a culled camera ray does, then meets a front face.
fn sees_inside_through_back_faces(scene: &Scene, accel: &dyn Accel, mut ray: Ray) -> bool {
    for passed in 0..=MAX_CULLED_FACES {
        let Some(hit) = accel.intersect(&ray) else {
            return false;
        };
        let si = surface_at(scene, &ray, &hit).si;
        if !back_of_triangle(scene, &hit, &si) {
            return passed > 0;
        }
        ray = past(&ray, &si, scene.shadow_ray_epsilon);
    }
    false
}

/// How the command line asks camera rays to treat back faces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackfaceChoice {
    /// The scene's `<BackfaceCulling>`, else the probe decides.
    #[default]
    Auto,
    /// Camera rays pass through back faces.
    Cull,
    /// Camera rays stop at back faces, whatever the scene says.
    Keep,
}

/// Whether camera rays of a render pass through back faces, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CullingDecision {
    /// The value for `Scene::backface_culling`.
    pub cull: bool,
    /// The one line to print when the probe (not the scene or a flag) turned
    /// culling on.
    pub note: Option<String>,
}

/// Decides back-face culling for a render of the cameras of `scene` (the one
/// with id `camera_id`, or all): forced by `choice`; with `Auto`, the scene's
/// `<BackfaceCulling>` when it asks for culling, else on exactly when most of
/// the probe rays of those cameras together see a back face first.
pub fn choose_culling(
    scene: &Scene,
    accel: &dyn Accel,
    camera_id: Option<&str>,
    choice: BackfaceChoice,
) -> Result<CullingDecision, CameraError> {
    let decided = |cull| CullingDecision { cull, note: None };
    match choice {
        BackfaceChoice::Cull => return Ok(decided(true)),
        BackfaceChoice::Keep => return Ok(decided(false)),
        BackfaceChoice::Auto if scene.backface_culling => return Ok(decided(true)),
        BackfaceChoice::Auto => {}
    }
    let mut total = ProbeCount::default();
    for camera in &scene.cameras {
        if camera_id.is_none_or(|id| id == camera.id) {
            total = total.add(probe_camera(scene, accel, camera, PROBE_RAYS)?);
        }
    }
    if !total.mostly_back_faces() {
        return Ok(decided(false));
    }
    Ok(CullingDecision {
        cull: true,
        note: Some(format!(
            "{:.0} % of {} probe camera rays see the back of a triangle first and a \
             front face behind it: camera rays pass through back faces \
             (--no-cull-backfaces keeps them)",
            total.percent(),
            total.rays
        )),
    })
}
