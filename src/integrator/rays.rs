//! Camera rays through culled back faces, and the old secondary-ray helpers
//! (rays now leave surfaces by `Surface::spawn_ray` / `spawn_ray_to`).

use crate::accel::Hit;
use crate::geometry::{Ray, Shape, SurfaceInteraction};
use crate::math::fast;
use crate::scene::Scene;
use glam::Vec3;

/// Deprecated: the old six-float helper, kept only for `whitted.rs` until its
/// rewrite; new code uses `Surface::spawn_ray` (`integrator::surface`).
///
/// A ray leaving `p` along unit `dir`, its origin pushed by `eps` along the
/// geometric normal `ng` to the side `dir` goes, reaching up to `distance − eps`
/// (whole ray for an infinite distance).
pub fn offset_ray(p: Vec3, ng: Vec3, dir: Vec3, eps: f32, distance: f32, time: f32) -> Ray {
    let side = if ng.dot(dir) >= 0.0 { ng } else { -ng };
    let mut ray = Ray::new(p + side * eps, dir);
    ray.t_max = if distance.is_finite() {
        (distance * (1.0 - 1e-4) - eps).max(0.0)
    } else {
        f32::INFINITY
    };
    ray.time = time;
    ray
}

/// Deprecated: the old six-float helper, kept only for `whitted.rs` until its
/// rewrite; new code uses `Surface::spawn_ray_to` (`integrator::surface`).
///
/// A shadow ray from surface point `p` (geometric normal `ng`) towards the light
/// point `p + wi · distance`: the origin is pushed `eps` along `ng`, and the ray is
/// aimed from there at the light point (not parallel to `wi`), ending `eps` short
/// of it. Aiming matters: with a parallel ray the origin offset shifts where the
/// ray meets the light, and at grazing emission angles it would hit the emitter's
/// own surface before `t_max` (a visible darkening of NEE near small lights).
pub fn shadow_ray(p: Vec3, ng: Vec3, wi: Vec3, distance: f32, eps: f32, time: f32) -> Ray {
    if !distance.is_finite() {
        return offset_ray(p, ng, wi, eps, distance, time);
    }
    let side = if ng.dot(wi) >= 0.0 { ng } else { -ng };
    let origin = p + side * eps;
    let d = p + wi * distance - origin;
    let len2 = d.length_squared();
    let (len, dir) = if len2 > 1e-30 && len2.is_finite() {
        let r = fast::rsqrt(len2);
        (len2 * r, d * r)
    } else {
        (len2.sqrt(), wi)
    };
    let mut ray = Ray::new(origin, dir);
    ray.t_max = (len * (1.0 - 1e-4) - eps).max(0.0);
    ray.time = time;
    ray
}

/// Back faces a camera ray may pass through before a culled render gives up
/// (a safety bound; real scenes need one or two).
pub const MAX_CULLED_FACES: u32 = 16;

/// True when `hit` met the back of a triangle (its winding normal points away
/// from the ray's origin). With `scene.backface_culling`, camera rays pass
/// through such hits, as the course describes culling: secondary rays
/// (refraction inside glass, shadow rays) always see both sides, and spheres
/// are never culled.
pub fn back_of_triangle(scene: &Scene, hit: &Hit, si: &SurfaceInteraction) -> bool {
    !si.front_face
        && scene
            .objects
            .get(hit.object as usize)
            .and_then(|o| scene.shapes.get(o.instance.shape as usize))
            .is_some_and(|s| matches!(s, Shape::Mesh(_)))
}

/// The camera ray continued past a culled hit at `si`: same direction and
/// time, from just beyond the surface.
pub fn past(ray: &Ray, si: &SurfaceInteraction, eps: f32) -> Ray {
    let dir = ray.dir.normalize_or_zero();
    let mut next = si.spawn_ray(dir, eps, ray.time);
    next.dir = ray.dir; // keep the camera ray's parametrisation
    next
}
