//! Cameras as the scene describes them, and primary ray generation.
//!
//! The course's camera (`<Camera>`): an eye at `Position` looking along `Gaze`
//! with `Up`, an image plane `NearPlane = left right bottom top` at
//! `NearDistance` in front of the eye, and `ImageResolution` pixels on it. Pixel
//! `(i, j)` counts columns from the left and rows from the top; a ray through its
//! sample `(i + fx, j + fy)` (`fx, fy` in `[0, 1)`, `0.5` = pixel centre) passes
//! through the image-plane point
//!
//! ```text
//! s = e + gaze·near + (l + (i+fx)/W·(r−l))·u + (t − (j+fy)/H·(t−b))·v
//! ```
//!
//! where `v` is the up vector and `u = gaze × up` points right (mirrored for
//! `handedness="left"`).
//!
//! Depth of field (`ApertureSize`, `FocusDistance`, course 2019 hw2 and 2022
//! hw3): the pinhole ray through `s` meets the focal plane — the plane at
//! distance `FocusDistance` from the eye, perpendicular to the gaze — at `p`;
//! the actual ray starts at a uniform point `a` of the square lens of side
//! `ApertureSize` centred on the eye (spanned by `u` and `v`) and goes to `p`.
//!
//! ```xml
//! <Camera id="1">
//!     <Position>0 0 20</Position> <Gaze>0 0 -1</Gaze> <Up>0 1 0</Up>
//!     <NearPlane>-1 1 -1 1</NearPlane> <NearDistance>10</NearDistance>
//!     <ImageResolution>800 800</ImageResolution> <NumSamples>16</NumSamples>
//!     <ApertureSize>0.5</ApertureSize> <FocusDistance>14</FocusDistance>
//!     <ImageName>spheres_dof.png</ImageName>
//! </Camera>
//! ```

use crate::geometry::Ray;
use crate::math::Rng;
use glam::{Vec2, Vec3};

/// A pinhole or thin-lens camera. The image plane is the rectangle
/// `[left, right] × [bottom, top]` at distance `near_distance` along `gaze`.
/// Look-at cameras have already been converted to this form by the loader.
#[derive(Clone, Debug)]
pub struct CameraDesc {
    /// The XML id, for messages and `--camera`.
    pub id: String,
    /// Eye position (world space).
    pub position: Vec3,
    /// Unit viewing direction.
    pub gaze: Vec3,
    /// Unit up vector, orthogonal to `gaze`.
    pub up: Vec3,
    /// `left, right, bottom, top` of the near plane.
    pub near_plane: [f32; 4],
    /// Distance from the eye to the image plane along `gaze` (world units).
    pub near_distance: f32,
    /// Image resolution in pixels.
    pub width: u32,
    pub height: u32,
    /// Samples per pixel (`NumSamples`, ≥ 1).
    pub samples: u32,
    /// Output file name as written in the scene (relative to the output folder).
    pub image_name: String,
    /// `handedness="left"`: mirror the horizontal axis.
    pub left_handed: bool,
    /// Thin-lens aperture (side/diameter of the lens; 0 = pinhole).
    pub aperture_size: f32,
    /// Distance from the eye to the focal plane, measured along `gaze` (world units).
    pub focus_distance: f32,
    /// `<Tonemap>`: how the PNG is made from the linear image.
    pub tonemap: Option<crate::film::Tonemap>,
    /// `<Renderer>`: classic ray tracing or path tracing.
    pub integrator: IntegratorDesc,
}

/// Where one camera sample goes: all components in `[0, 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSample {
    /// Position inside the pixel (`(0.5, 0.5)` is the centre, `(0, 0)` its top-left corner).
    pub film: Vec2,
    /// Position on the square lens (ignored by pinhole cameras).
    pub lens: Vec2,
    /// Shutter time for motion blur.
    pub time: f32,
}

impl CameraSample {
    /// The pixel centre at time 0 with the lens centre: single-sample rendering.
    pub const CENTER: CameraSample = CameraSample {
        film: Vec2::splat(0.5),
        lens: Vec2::splat(0.5),
        time: 0.0,
    };
}

/// Errors in a camera description that would make ray generation meaningless.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("camera {0}: image resolution must be at least 1×1")]
    EmptyImage(String),
    #[error("camera {0}: gaze and up must be finite, non-zero and not parallel")]
    DegenerateBasis(String),
    #[error(
        "camera {0}: near plane and near distance must be finite with left ≠ right, bottom ≠ top"
    )]
    DegenerateNearPlane(String),
    #[error(
        "camera {0}: aperture size and focus distance must be finite and ≥ 0 (focus > 0 with an aperture)"
    )]
    BadLens(String),
}

/// A camera ready to generate world-space primary rays.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Image resolution in pixels.
    pub width: u32,
    pub height: u32,
    eye: Vec3,
    gaze: Vec3,
    /// Right vector (mirrored when left-handed), unit length.
    u: Vec3,
    /// Up vector, unit length, orthogonal to `gaze` and `u`.
    v: Vec3,
    /// World position of the top-left corner of the image plane.
    top_left: Vec3,
    /// Image-plane step per pixel to the right and per pixel downwards (world vectors).
    step_x: Vec3,
    step_y: Vec3,
    aperture: f32,
    focus_distance: f32,
}

impl Camera {
    /// Validates `desc` and precomputes its basis. The up vector is
    /// re-orthogonalised against the gaze, so a slightly skew `Up` is accepted.
    pub fn new(desc: &CameraDesc) -> Result<Self, CameraError> {
        let id = || desc.id.clone();
        if desc.width == 0 || desc.height == 0 {
            return Err(CameraError::EmptyImage(id()));
        }
        let gaze = desc
            .gaze
            .try_normalize()
            .ok_or_else(|| CameraError::DegenerateBasis(id()))?;
        let right = gaze
            .cross(desc.up)
            .try_normalize()
            .ok_or_else(|| CameraError::DegenerateBasis(id()))?;
        if !desc.position.is_finite() {
            return Err(CameraError::DegenerateBasis(id()));
        }
        let v = right.cross(gaze);
        let u = if desc.left_handed { -right } else { right };
        let [l, r, b, t] = desc.near_plane;
        let d = desc.near_distance;
        if ![l, r, b, t, d].iter().all(|x| x.is_finite()) || l == r || b == t {
            return Err(CameraError::DegenerateNearPlane(id()));
        }
        let (ap, fd) = (desc.aperture_size, desc.focus_distance);
        if !(ap.is_finite() && ap >= 0.0 && fd.is_finite() && fd >= 0.0) || (ap > 0.0 && fd <= 0.0)
        {
            return Err(CameraError::BadLens(id()));
        }
        let top_left = desc.position + gaze * d + u * l + v * t;
        Ok(Camera {
            width: desc.width,
            height: desc.height,
            eye: desc.position,
            gaze,
            u,
            v,
            top_left,
            step_x: u * ((r - l) / desc.width as f32),
            step_y: -v * ((t - b) / desc.height as f32),
            aperture: ap,
            focus_distance: fd,
        })
    }

    /// The world-space image-plane point of film position `(x, y)` in pixel units
    /// (`(0, 0)` the top-left corner of the image, `(W, H)` the bottom-right).
    pub fn image_plane_point(&self, x: f32, y: f32) -> Vec3 {
        self.top_left + self.step_x * x + self.step_y * y
    }

    /// True for a thin-lens camera (non-zero aperture).
    pub fn has_lens(&self) -> bool {
        self.aperture > 0.0
    }

    /// The primary ray for `sample` in pixel `(px, py)`: world space, unit
    /// direction, `t_min = 0`, `t_max = ∞`, `time = sample.time`.
    pub fn generate_ray(&self, px: u32, py: u32, sample: &CameraSample) -> Ray {
        let s = self.image_plane_point(px as f32 + sample.film.x, py as f32 + sample.film.y);
        let pinhole = s - self.eye;
        let (origin, dir) = if self.has_lens() {
            // Focal plane: dot(p − e, gaze) = focus_distance.
            let t_focus = self.focus_distance / pinhole.dot(self.gaze);
            let p = self.eye + pinhole * t_focus;
            let o = sample.lens - Vec2::splat(0.5);
            let a = self.eye + (self.u * o.x + self.v * o.y) * self.aperture;
            (a, p - a)
        } else {
            (self.eye, pinhole)
        };
        let mut ray = Ray::new(origin, dir.normalize_or(self.gaze));
        ray.time = sample.time;
        ray
    }

    /// Screen coordinates in `[0, 1]²` (u to the right, v downwards from the
    /// top-left corner) of the pinhole ray along world direction `dir`; `None`
    /// when `dir` points away from the image plane. Used for background textures.
    pub fn screen_uv(&self, dir: Vec3) -> Option<Vec2> {
        let along = dir.dot(self.gaze);
        if along.is_nan() || along <= 0.0 {
            return None;
        }
        let near = (self.top_left - self.eye).dot(self.gaze);
        let hit = self.eye + dir * (near / along) - self.top_left;
        let x = hit.dot(self.step_x) / self.step_x.length_squared();
        let y = hit.dot(self.step_y) / self.step_y.length_squared();
        Some(Vec2::new(x / self.width as f32, y / self.height as f32))
    }
}

/// Stratified (jittered) sample positions in the unit square for one pixel.
///
/// With `n` samples the pixel is cut into the largest `k × k` grid with `k² ≤ n`;
/// the first `k²` samples are jittered one per cell (row by row from the top
/// left), the remaining `n − k²` are uniform over the whole pixel. A single
/// sample is the cell centre `(0.5, 0.5)` (course hw1: rays through pixel
/// centres), so one-sample renders are free of jitter.
pub fn stratified_samples(n: u32, rng: &mut Rng, out: &mut Vec<Vec2>) {
    out.clear();
    if n == 1 {
        // One sample per pixel: the centre, as the course's single-sample ray tracer does.
        out.push(Vec2::splat(0.5));
        return;
    }
    let k = (n as f64).sqrt().floor() as u32;
    let inv = 1.0 / k.max(1) as f32;
    for j in 0..k {
        for i in 0..k {
            let u = rng.next_2d();
            // Keep the sample strictly inside its cell and the pixel ([0, 1)).
            let x = ((i as f32 + u.x) * inv).min(1.0 - f32::EPSILON / 2.0);
            let y = ((j as f32 + u.y) * inv).min(1.0 - f32::EPSILON / 2.0);
            out.push(Vec2::new(x, y));
        }
    }
    for _ in k * k..n {
        out.push(rng.next_2d());
    }
}

/// How a camera is rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum IntegratorDesc {
    /// No `<Renderer>`: recursive ray tracing with shadows, mirrors, dielectrics.
    #[default]
    Classic,
    PathTracing(PathTracingParams),
}

/// `RendererParams` of a path-tracing camera (or 2018's `IntegratorParams`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PathTracingParams {
    /// `ImportanceSampling`: cosine-weighted (and BRDF) sampling instead of uniform.
    pub importance_sampling: bool,
    pub next_event_estimation: bool,
    pub russian_roulette: bool,
}

#[cfg(test)]
#[path = "camera_tests.rs"]
mod tests;
