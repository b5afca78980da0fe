//! Camera rays through culled back faces. (Secondary rays leave surfaces by
//! `Surface::spawn_ray` / `spawn_ray_to`, in `integrator::surface`.)

use crate::accel::Hit;
use crate::geometry::{Ray, Shape, SurfaceInteraction};
use crate::scene::Scene;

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
