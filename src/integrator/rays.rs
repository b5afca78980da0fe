//! Camera rays through culled back faces. (Secondary rays leave surfaces by
//! `Surface::spawn_ray` / `spawn_ray_to`, in `integrator::surface`.)

use crate::accel::Hit;
use crate::geometry::interaction::{Detail, interaction_with, outgoing};
use crate::geometry::{Ray, Shape, SurfaceInteraction, TriangleMesh, winding_normal};
use crate::math::fast;
use crate::scene::Scene;
use glam::{Vec2, Vec3};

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
/// ruled out before any geometry is read; on an untransformed triangle the
/// facing comes from its corners and the ray direction alone, and only a back
/// face interpolates its hit point (`world_triangle_facing`); a transformed
/// mesh builds its interaction, at [`Detail::Shading`] and without material,
/// textures or BSDF. Facing, hit point and geometric normal
/// do not depend on the detail level, and textures only ever change the
/// shading normal, so nothing `past` reads differs from the full surface's.
pub fn culled_past(scene: &Scene, ray: &Ray, hit: &Hit) -> Option<Ray> {
    if !scene.backface_culling {
        return None;
    }
    let object = scene.objects.get(hit.object as usize)?;
    let shape = scene.shapes.get(object.instance.shape as usize)?;
    let Shape::Mesh(mesh) = shape else {
        return None;
    };
    let eps = scene.shadow_ray_epsilon;
    if object.instance.is_identity()
        && let Some(facing) = world_triangle_facing(mesh, ray, hit)
    {
        return match facing {
            Facing::Front => None,
            Facing::Back(si) => Some(past(ray, &si, eps)),
        };
    }
    let si = interaction_with(
        shape,
        &object.instance,
        object.flat_shading,
        ray,
        hit,
        Detail::Shading,
    );
    (!si.front_face).then(|| past(ray, &si, eps))
}

/// How `hit` on an untransformed triangle faces its ray.
enum Facing {
    Front,
    /// On the back: the interaction as far as [`past`] reads it (hit point and
    /// geometric normal facing the ray; nothing else is meaningful).
    Back(SurfaceInteraction),
}

/// The facing, hit point and geometric normal of the interaction of `hit` on
/// `mesh` placed by the identity (`interaction_with`), from the same
/// operations in the same order: the winding normal `e1 × e2` (+z where
/// degenerate) normalised, against the ray's direction normalised as there
/// (kept when within 1e-6 of unit length); the hit point only for a back
/// face. `None` for a mesh without triangles (left to `interaction_with`).
fn world_triangle_facing(mesh: &TriangleMesh, ray: &Ray, hit: &Hit) -> Option<Facing> {
    let (_, corners) = mesh.hit_triangle(hit.prim)?;
    let [p0, p1, p2] = corners;
    let ng = fast::try_normalize(winding_normal(corners)).unwrap_or(Vec3::Z);
    let wo = outgoing(ray.dir, ng);
    if wo.dot(ng) >= 0.0 {
        return Some(Facing::Front);
    }
    let (b1, b2) = (hit.u, hit.v);
    let b0 = 1.0 - b1 - b2;
    let p = b0 * p0 + b1 * p1 + b2 * p2;
    Some(Facing::Back(SurfaceInteraction {
        p,
        ng: -ng,
        ns: -ng,
        uv: Vec2::ZERO,
        p_object: p,
        dpdu: Vec3::ZERO,
        dpdv: Vec3::ZERO,
        wo,
        front_face: false,
        t: hit.t,
        object: hit.object,
        prim: hit.prim,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{self, Backend};
    use crate::geometry::{Instance, Sphere};
    use crate::integrator::surface::surface_at;
    use crate::material::Material;
    use crate::math::Rng;
    use crate::scene::Object;
    use crate::texture::{DecalMode, NoiseConversion, Texture, TextureKind};
    use glam::{Affine3A, Quat};
    use std::path::PathBuf;

    /// A bumpy, smooth-shaded, rotated and unevenly scaled octahedron (object
    /// 0), the same flat and untransformed (object 1: the corners-only facing
    /// test), and a sphere (object 2).
    fn scene() -> Scene {
        let p = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
        let mut indices = Vec::new();
        for (a, b) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
            indices.push([a, b, 4]);
            indices.push([b, a, 5]);
        }
        let mut mesh = TriangleMesh {
            positions: p.to_vec(),
            indices,
            normals: p.to_vec(),
            uvs: p.iter().map(|v| Vec2::new(v.x, v.y) * 0.5 + 0.5).collect(),
        };
        mesh.normals.iter_mut().for_each(|n| *n += Vec3::splat(0.1));
        let object = |shape, xf, textures| Object {
            name: format!("object {shape}"),
            instance: Instance {
                shape,
                object_to_world: xf,
                motion: Vec3::ZERO,
            },
            material: 0,
            textures,
            emission: None,
            flat_shading: shape == 1,
        };
        let bump = Texture::new(
            TextureKind::Perlin {
                scale: 4.0,
                conversion: NoiseConversion::Linear,
                octaves: 2,
            },
            DecalMode::BumpNormal,
        );
        let turned = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.5, 0.7, 1.1),
            Quat::from_euler(glam::EulerRot::XYZ, 0.3, 0.8, -0.2),
            Vec3::new(-2.0, 0.0, 0.0),
        );
        let sphere = Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        });
        Scene {
            source: PathBuf::from("hand-built"),
            background: Vec3::ZERO,
            background_texture: None,
            max_recursion_depth: 4,
            shadow_ray_epsilon: 1e-3,
            intersection_test_epsilon: 1e-5,
            backface_culling: true,
            cameras: vec![],
            ambient_light: Vec3::ZERO,
            lights: vec![],
            materials: vec![Material::default()],
            textures: vec![bump],
            shapes: vec![Shape::Mesh(mesh.clone()), Shape::Mesh(mesh), sphere],
            objects: vec![
                object(0, turned, vec![0]),
                object(1, Affine3A::IDENTITY, vec![]),
                object(2, Affine3A::from_translation(Vec3::Z * 3.0), vec![]),
            ],
        }
    }

    fn bits(r: &Ray) -> [u32; 9] {
        let v = |v: Vec3| v.to_array().map(f32::to_bits);
        let [a, b, c] = v(r.origin);
        let [d, e, f] = v(r.dir);
        let g = [r.t_min, r.t_max, r.time].map(f32::to_bits);
        [a, b, c, d, e, f, g[0], g[1], g[2]]
    }

    #[test]
    fn culled_past_decides_and_continues_as_the_full_surface_does() {
        let mut s = scene();
        let accel = accel::build(Backend::Bvh, &s.shapes, &s.instances()).unwrap();
        let mut rng = Rng::new(3, 1);
        let (mut culled, mut kept) = ([0; 3], [0; 3]);
        for k in 0..3000 {
            // From outside and from inside each object, unnormalised directions.
            let target = [Vec3::new(-2.0, 0.0, 0.0), Vec3::ZERO, Vec3::Z * 3.0][k % 3];
            let u = rng.next_2d();
            let w = rng.next_2d();
            let spread = Vec3::new(u.x - 0.5, u.y - 0.5, w.x - 0.5);
            let origin = if k % 2 == 0 {
                target + spread * 8.0 + Vec3::splat(0.1)
            } else {
                target + spread * 0.2
            };
            let mut ray = Ray::new(origin, (target - origin + spread) * (0.5 + w.y * 3.0));
            ray.time = w.y;
            let Some(hit) = accel.intersect(&ray) else {
                continue;
            };
            let si = surface_at(&s, &ray, &hit).si;
            let expect = back_of_triangle(&s, &hit, &si).then(|| past(&ray, &si, 1e-3));
            let got = culled_past(&s, &ray, &hit);
            assert_eq!(expect.as_ref().map(bits), got.as_ref().map(bits), "ray {k}");
            let o = hit.object as usize;
            if got.is_some() {
                culled[o] += 1;
            } else {
                kept[o] += 1;
            }
            s.backface_culling = false;
            assert!(culled_past(&s, &ray, &hit).is_none(), "culling off");
            s.backface_culling = true;
        }
        // Both sides of both meshes were met; spheres are never culled.
        assert!(culled[0] > 100 && culled[1] > 100, "{culled:?}");
        assert!(kept[0] > 100 && kept[1] > 100 && kept[2] > 100, "{kept:?}");
        assert_eq!(culled[2], 0);
    }
}
