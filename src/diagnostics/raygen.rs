//! Deterministic test and benchmark rays: scene bounds, a pinhole camera from
//! a [`CameraDesc`], uniformly random rays and rays leaving surfaces.
//! Shared by the cross-check and the traversal benchmark; not the renderer's
//! camera model (no lens, no pixel filter).

use crate::camera::CameraDesc;
use crate::geometry::{Instance, Ray, Shape};
use crate::math::{Rng, warp};
use glam::{Vec2, Vec3};

/// World-space bounds `(lo, hi)` of every instance (moving ones at shutter
/// times 0 and 1), or `None` for an empty scene.
pub fn scene_bounds(shapes: &[Shape], instances: &[Instance]) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for inst in instances {
        let Some(shape) = shapes.get(inst.shape as usize) else {
            continue;
        };
        let (slo, shi) = match shape {
            Shape::Mesh(m) => {
                if m.indices.is_empty() {
                    continue;
                }
                let empty = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
                m.positions
                    .iter()
                    .fold(empty, |(a, b), &p| (a.min(p), b.max(p)))
            }
            Shape::Sphere(s) => (
                s.center - Vec3::splat(s.radius.abs()),
                s.center + Vec3::splat(s.radius.abs()),
            ),
        };
        if !(slo.cmple(shi).all()) {
            continue;
        }
        for time in [0.0, 1.0] {
            let m = inst.transform_at(time);
            for i in 0..8 {
                let c = Vec3::new(
                    if i & 1 == 0 { slo.x } else { shi.x },
                    if i & 2 == 0 { slo.y } else { shi.y },
                    if i & 4 == 0 { slo.z } else { shi.z },
                );
                let p = m.transform_point3(c);
                if p.is_finite() {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
    }
    lo.cmple(hi).all().then_some((lo, hi))
}

/// A pinhole camera: pixel `(x, y)` (y down, continuous coordinates) maps to
/// a ray from the eye through the near plane. Directions are not normalised.
#[derive(Clone, Copy, Debug)]
pub struct Pinhole {
    eye: Vec3,
    /// Near-plane point of the image's top-left corner.
    corner: Vec3,
    /// Near-plane step per pixel to the right and downwards.
    du: Vec3,
    dv: Vec3,
    pub width: u32,
    pub height: u32,
}

impl Pinhole {
    /// The course camera: `u = gaze × up` (mirrored for left-handed cameras),
    /// image plane `[l, r] × [b, t]` at `near_distance` along the gaze.
    pub fn from_desc(c: &CameraDesc) -> Self {
        let gaze = c.gaze.normalize_or(Vec3::NEG_Z);
        let up = c.up.normalize_or(Vec3::Y);
        let right = gaze.cross(up).normalize_or(Vec3::X);
        let v = right.cross(gaze);
        let u = if c.left_handed { -right } else { right };
        let [l, r, b, t] = c.near_plane;
        let (w, h) = (c.width.max(1), c.height.max(1));
        Pinhole {
            eye: c.position,
            corner: c.position + gaze * c.near_distance + u * l + v * t,
            du: u * ((r - l) / w as f32),
            dv: -v * ((t - b) / h as f32),
            width: w,
            height: h,
        }
    }

    /// A 45° camera looking at the centre of `(lo, hi)` from outside, for
    /// scenes without cameras.
    pub fn framing(lo: Vec3, hi: Vec3) -> Self {
        let centre = 0.5 * (lo + hi);
        let eye = centre + (hi - lo).max(Vec3::splat(1e-3)) * Vec3::new(0.9, 0.7, 1.1);
        let gaze = (centre - eye).normalize();
        let up = (Vec3::Y - gaze * gaze.y).normalize_or(Vec3::Z);
        let s = (22.5f32).to_radians().tan();
        Pinhole::from_desc(&CameraDesc {
            id: String::new(),
            position: eye,
            gaze,
            up,
            near_plane: [-s, s, -s, s],
            near_distance: 1.0,
            width: 256,
            height: 256,
            samples: 1,
            image_name: String::new(),
            left_handed: false,
            aperture_size: 0.0,
            focus_distance: 1.0,
            tonemap: None,
            integrator: Default::default(),
        })
    }

    /// The ray through continuous pixel position `p` (pixel centres at `+0.5`).
    pub fn ray(&self, p: Vec2, time: f32) -> Ray {
        let q = self.corner + self.du * p.x + self.dv * p.y;
        Ray {
            time,
            ..Ray::new(self.eye, q - self.eye)
        }
    }

    /// The same camera with its resolution scaled so it has about `n` pixels
    /// (coherent benchmark rays cover the whole view at any ray count).
    pub fn with_pixel_count(&self, n: usize) -> Self {
        let scale = (n.max(1) as f32 / (self.width as f32 * self.height as f32)).sqrt();
        let w = ((self.width as f32 * scale).round() as u32).max(1);
        let h = ((self.height as f32 * scale).round() as u32).max(1);
        Pinhole {
            du: self.du * (self.width as f32 / w as f32),
            dv: self.dv * (self.height as f32 / h as f32),
            width: w,
            height: h,
            ..*self
        }
    }

    /// All pixel-centre rays in 8 × 8 tiles (the order a renderer traces them).
    pub fn tiled_rays(&self, rng: &mut Rng) -> Vec<Ray> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        for ty in (0..self.height).step_by(8) {
            for tx in (0..self.width).step_by(8) {
                for y in ty..(ty + 8).min(self.height) {
                    for x in tx..(tx + 8).min(self.width) {
                        let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                        out.push(self.ray(p, rng.next_f32()));
                    }
                }
            }
        }
        out
    }
}

/// The camera rays come from: the scene's first camera, else a framing camera
/// (`None` for an empty scene without cameras).
pub fn camera_for(
    cameras: &[CameraDesc],
    shapes: &[Shape],
    instances: &[Instance],
) -> Option<Pinhole> {
    match cameras.first() {
        Some(c) => Some(Pinhole::from_desc(c)),
        None => scene_bounds(shapes, instances).map(|(lo, hi)| Pinhole::framing(lo, hi)),
    }
}

/// `n` random camera rays (uniform pixel positions and shutter times).
pub fn random_camera_rays(cam: &Pinhole, n: usize, rng: &mut Rng) -> Vec<Ray> {
    let size = Vec2::new(cam.width as f32, cam.height as f32);
    (0..n)
        .map(|_| {
            let p = rng.next_2d() * size;
            cam.ray(p, rng.next_f32())
        })
        .collect()
}

/// `n` incoherent rays: origins uniform in the box `(lo, hi)` grown by 5 %,
/// unit directions uniform on the sphere, uniform shutter times.
pub fn random_rays(lo: Vec3, hi: Vec3, n: usize, rng: &mut Rng) -> Vec<Ray> {
    let pad = (hi - lo) * 0.05;
    let (lo, ext) = (lo - pad, (hi - lo) + 2.0 * pad);
    (0..n)
        .map(|_| {
            let o = lo + ext * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let d = warp::uniform_sphere(rng.next_2d());
            Ray {
                time: rng.next_f32(),
                ..Ray::new(o, d)
            }
        })
        .collect()
}

/// A ray leaving the hit point of `ray` at distance `t` in a uniformly random
/// direction, with `t_min = eps` (world units, the direction is unit length).
pub fn continuation(ray: &Ray, t: f32, eps: f32, rng: &mut Rng) -> Ray {
    Ray {
        t_min: eps,
        time: ray.time,
        ..Ray::new(ray.at(t), warp::uniform_sphere(rng.next_2d()))
    }
}
