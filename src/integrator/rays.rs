//! Camera rays through culled back faces. (Secondary rays leave surfaces by
//! `Surface::spawn_ray` / `spawn_ray_to`, in `integrator::surface`.)

use crate::accel::Hit;
use crate::geometry::interaction::{Detail, interaction_with};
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

/// The ray a culled camera ray `ray` goes on as past `hit`, when the scene
/// culls back faces and `hit` is the back of a triangle; `None` otherwise.
///
/// The same decision and ray as [`back_of_triangle`] and [`past`] on the full
/// surface (`surface_at`), bit for bit, at a fraction of its cost: spheres are
/// ruled out before any geometry is read, and a triangle's interaction is
/// built at [`Detail::Shading`] without material, textures or BSDF. Facing,
/// hit point and geometric normal do not depend on the detail level, and
/// textures only ever change the shading normal, so nothing `past` reads
/// differs from the full surface's.
pub fn culled_past(scene: &Scene, ray: &Ray, hit: &Hit) -> Option<Ray> {
    if !scene.backface_culling {
        return None;
    }
    let object = scene.objects.get(hit.object as usize)?;
    let shape = scene.shapes.get(object.instance.shape as usize)?;
    if !matches!(shape, Shape::Mesh(_)) {
        return None;
    }
    let si = interaction_with(
        shape,
        &object.instance,
        object.flat_shading,
        ray,
        hit,
        Detail::Shading,
    );
    (!si.front_face).then(|| past(ray, &si, scene.shadow_ray_epsilon))
}
