//! Everything shading needs at a hit, in one call shared by all integrators:
//! geometry (interaction), textures applied (decal modes, bump/normal maps),
//! the BSDF, and the object's emission.

use crate::accel::Hit;
use crate::bsdf::Bsdf;
use crate::camera::CameraDesc;
use crate::geometry::{
    Ray, SurfaceInteraction,
    interaction::{Detail, interaction_with},
};
use crate::material::{Material, MaterialKind};
use crate::scene::Scene;
use crate::texture::decal;
use glam::Vec3;

/// A shaded hit.
#[derive(Clone, Copy, Debug)]
pub struct Surface<'a> {
    pub si: SurfaceInteraction,
    pub bsdf: Bsdf,
    pub material: &'a Material,
    /// `replace_all` decal: the texture colour is the result, no lighting.
    pub replace_all: Option<Vec3>,
    /// Emitted radiance towards `si.wo` (zero for non-emitters / back faces of one-sided emitters).
    pub emitted: Vec3,
    /// The ambient reflectance after textures.
    pub ambient: Vec3,
    /// The scene's `ShadowRayEpsilon` (world units): how far rays leaving here
    /// start off the surface.
    pub eps: f32,
    /// Shutter time of the ray that found this hit, which rays leaving it keep.
    pub time: f32,
}

impl Surface<'_> {
    /// A ray leaving the surface along world direction `wi` (unit), offset by
    /// [`eps`](Self::eps) to the side `wi` points to, at [`time`](Self::time).
    #[inline]
    pub fn spawn_ray(&self, wi: Vec3) -> Ray {
        self.si.spawn_ray(wi, self.eps, self.time)
    }

    /// A ray from the surface to world point `p`, ending `eps` short of it
    /// ([`SurfaceInteraction::spawn_ray_to`]).
    #[inline]
    pub fn spawn_ray_to(&self, p: Vec3) -> Ray {
        self.si.spawn_ray_to(p, self.eps, self.time)
    }

    /// Beer's law for a ray that reached this hit travelling `distance` (world
    /// units) inside a dielectric: the transmittance `e^(−c·d)` per channel, with
    /// `c` the material's `AbsorptionCoefficient`. `None` where nothing is
    /// absorbed (the ray came from outside, or the material does not absorb).
    #[inline]
    pub fn beer_transmittance(&self, distance: f32) -> Option<Vec3> {
        self.absorbs()
            .then(|| (-self.material.absorption_coefficient * distance).exp())
    }

    /// True when the ray that reached this hit travelled inside an absorbing
    /// dielectric (so [`beer_transmittance`](Self::beer_transmittance) applies).
    #[inline]
    pub fn absorbs(&self) -> bool {
        !self.si.front_face
            && self.material.kind == MaterialKind::Dielectric
            && self.material.absorption_coefficient != Vec3::ZERO
    }
}

/// Shades `hit` of `ray` in `scene`, reading trilinear textures at their finest
/// level (see [`surface_at_footprint`]).
///
/// Textures are applied in the order the object lists them (see
/// [`decal::apply`]). Emission is currently two-sided: an object with `Radiance`
/// emits it towards `wo` from either face.
///
/// `hit` must come from an accelerator built over `scene.instances()`.
pub fn surface_at<'a>(scene: &'a Scene, ray: &Ray, hit: &Hit) -> Surface<'a> {
    surface_at_footprint(scene, ray, hit, 0.0)
}

/// The angle (radians) one pixel of `camera` subtends at the eye: the spread to
/// pass to [`surface_at_footprint`] for camera rays.
pub fn pixel_spread_angle(camera: &CameraDesc) -> f32 {
    let [l, r, b, t] = camera.near_plane;
    let px = ((r - l) / camera.width.max(1) as f32)
        .abs()
        .max(((t - b) / camera.height.max(1) as f32).abs());
    let a = px / camera.near_distance.abs().max(1e-6);
    if a.is_finite() { a } else { 0.0 }
}

/// [`surface_at`] with mip-mapping: `spread` is the ray's cone angle in radians
/// (e.g. [`pixel_spread_angle`] for camera rays); the footprint on the surface is
/// `spread · distance / |cos θo|` (cosine clamped at 0.2), in world units.
pub fn surface_at_footprint<'a>(
    scene: &'a Scene,
    ray: &Ray,
    hit: &Hit,
    spread: f32,
) -> Surface<'a> {
    let object = &scene.objects[hit.object as usize];
    let shape = &scene.shapes[object.instance.shape as usize];
    let material = &scene.materials[object.material as usize];
    let detail = if object.textures.is_empty() {
        Detail::Shading
    } else {
        Detail::Textured
    };
    let mut si = interaction_with(
        shape,
        &object.instance,
        object.flat_shading,
        ray,
        hit,
        detail,
    );
    let mut shade = decal::Shade {
        kd: material.diffuse,
        ks: material.specular,
        ambient: material.ambient,
        replace_all: None,
    };
    if !object.textures.is_empty() {
        let xf = object.instance.transform_at(ray.time);
        let distance = hit.t * ray.dir.length();
        let footprint = if spread > 0.0 {
            spread * distance / si.wo.dot(si.ng).abs().max(0.2)
        } else {
            0.0
        };
        for &t in &object.textures {
            if let Some(texture) = scene.textures.get(t as usize) {
                decal::apply(texture, &mut si, &mut shade, &xf, footprint);
            }
        }
    }
    let bsdf = material.bsdf(&si, shade.kd, shade.ks);
    Surface {
        si,
        bsdf,
        material,
        replace_all: shade.replace_all,
        emitted: object.emission.unwrap_or(Vec3::ZERO),
        ambient: shade.ambient,
        eps: scene.shadow_ray_epsilon,
        time: ray.time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::SpecularLobe;
    use crate::geometry::{Instance, Shape, Sphere, TriangleMesh};
    use crate::material::MaterialKind;
    use crate::scene::Object;
    use crate::texture::{DecalMode, NoiseConversion, Texture, TextureKind};
    use glam::{Affine3A, Vec2};
    use std::path::PathBuf;

    fn object(shape: u32, material: u32, textures: Vec<u32>, xf: Affine3A) -> Object {
        Object {
            name: format!("test {shape}"),
            instance: Instance {
                shape,
                object_to_world: xf,
                motion: Vec3::ZERO,
            },
            material,
            textures,
            emission: None,
            flat_shading: false,
        }
    }

    fn material(kind: MaterialKind) -> Material {
        Material {
            kind,
            ambient: Vec3::splat(0.1),
            diffuse: Vec3::new(0.5, 0.4, 0.3),
            specular: Vec3::splat(0.2),
            mirror: Vec3::splat(0.8),
            phong_exponent: 10.0,
            refraction_index: 1.5,
            ..Default::default()
        }
    }

    /// Object 0: unit sphere at the origin, object 1: the quad z = 0 over [0, 4]²
    /// (two triangles with uvs), object 2: a glass sphere at x = 10.
    fn scene(textures: Vec<Texture>, tex_on_sphere: Vec<u32>) -> Scene {
        let quad = TriangleMesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(4.0, 0.0, 0.0),
                Vec3::new(4.0, 4.0, 0.0),
                Vec3::new(0.0, 4.0, 0.0),
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            normals: vec![],
            uvs: vec![
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 0.0),
            ],
        };
        let mut lamp = object(1, 1, vec![], Affine3A::IDENTITY);
        lamp.emission = Some(Vec3::new(5.0, 4.0, 3.0));
        Scene {
            source: PathBuf::from("hand-built"),
            background: Vec3::ZERO,
            background_texture: None,
            max_recursion_depth: 6,
            shadow_ray_epsilon: 1e-3,
            intersection_test_epsilon: 1e-4,
            backface_culling: false,
            cameras: vec![],
            ambient_light: Vec3::ZERO,
            lights: vec![],
            materials: vec![
                material(MaterialKind::Plain),
                material(MaterialKind::Mirror),
                material(MaterialKind::Dielectric),
            ],
            textures,
            shapes: vec![
                Shape::Sphere(Sphere {
                    center: Vec3::ZERO,
                    radius: 1.0,
                }),
                Shape::Mesh(quad),
            ],
            objects: vec![
                object(0, 0, tex_on_sphere, Affine3A::IDENTITY),
                lamp,
                object(0, 2, vec![], Affine3A::from_translation(Vec3::X * 10.0)),
            ],
        }
    }

    fn hit(t: f32, u: f32, v: f32, object: u32, prim: u32) -> Hit {
        Hit {
            t,
            u,
            v,
            object,
            prim,
        }
    }

    /// A ray from +z straight down onto the unit sphere's top (hit at t = 4).
    fn sphere_ray() -> Ray {
        Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z)
    }

    #[test]
    fn plain_material_builds_its_bsdf_at_the_hit() {
        let s = scene(vec![], vec![]);
        let surf = surface_at(&s, &sphere_ray(), &hit(4.0, 0.0, 0.0, 0, 0));
        assert!((surf.si.p - Vec3::Z).length() < 1e-5);
        assert!((surf.bsdf.frame.n - Vec3::Z).length() < 1e-5);
        assert_eq!(surf.bsdf.kd, s.materials[0].diffuse);
        assert_eq!(surf.bsdf.ks, s.materials[0].specular);
        assert!(surf.bsdf.specular.is_none() && surf.replace_all.is_none());
        assert_eq!(surf.ambient, Vec3::splat(0.1));
        assert_eq!(surf.emitted, Vec3::ZERO);
        // Classic Blinn-Phong with the light straight above and the eye too:
        // kd·cosθ + ks·1.
        let f = surf.bsdf.eval_cos(surf.si.wo, Vec3::Z);
        assert!((f - (s.materials[0].diffuse + s.materials[0].specular)).length() < 1e-5);
    }

    #[test]
    fn textures_apply_in_order() {
        let checker = Texture::new(
            TextureKind::Checkerboard {
                scale: 1.0,
                offset: 0.0,
                black: Vec3::new(1.0, 0.0, 0.0),
                white: Vec3::new(0.0, 1.0, 0.0),
            },
            DecalMode::ReplaceKd,
        );
        let mut blend = checker.clone();
        blend.decal = DecalMode::BlendKd;
        blend.kind = TextureKind::Perlin {
            scale: 1.0,
            conversion: NoiseConversion::Linear,
            octaves: 1,
        };
        let s = scene(vec![checker, blend], vec![0, 1]);
        let surf = surface_at(&s, &sphere_ray(), &hit(4.0, 0.0, 0.0, 0, 0));
        // Top of the sphere, (0, 0, 1): cell (0, 0, 1) → one odd coordinate → black.
        let noise = s.textures[1].eval(surf.si.uv, surf.si.p_object);
        let expect = 0.5 * (Vec3::new(1.0, 0.0, 0.0) + noise);
        assert!((surf.bsdf.kd - expect).length() < 1e-6, "{}", surf.bsdf.kd);
        assert_eq!(surf.bsdf.ks, s.materials[0].specular);
    }

    #[test]
    fn replace_all_and_bump_reach_the_surface() {
        let all = Texture::new(
            TextureKind::Checkerboard {
                scale: 1.0,
                offset: 0.0,
                black: Vec3::splat(0.25),
                white: Vec3::splat(0.75),
            },
            DecalMode::ReplaceAll,
        );
        let bump = Texture::new(
            TextureKind::Perlin {
                scale: 3.0,
                conversion: NoiseConversion::Linear,
                octaves: 1,
            },
            DecalMode::BumpNormal,
        );
        let s = scene(vec![all, bump], vec![0, 1]);
        let ray = Ray::new(Vec3::new(0.3, 0.2, 5.0), -Vec3::Z);
        let target = Vec3::new(0.3, 0.2, (1.0f32 - 0.09 - 0.04).sqrt());
        let t = 5.0 - target.z;
        let surf = surface_at(&s, &ray, &hit(t, 0.0, 0.0, 0, 0));
        // Cell (0, 0, 0): all even → white.
        assert_eq!(surf.replace_all, Some(Vec3::splat(0.75)));
        assert!(surf.si.ns.dot(surf.si.ng) > 0.0);
        assert!((surf.si.ns - surf.si.ng).length() > 1e-3, "bump must tilt");
        assert!((surf.bsdf.frame.n - surf.si.ns).length() < 1e-6);
        assert!((surf.si.ng - target.normalize()).length() < 1e-4);
    }

    #[test]
    fn emitters_emit_from_both_faces_and_mirrors_get_their_lobe() {
        let s = scene(vec![], vec![]);
        for dz in [1.0f32, -1.0] {
            let ray = Ray::new(Vec3::new(3.0, 2.0, 3.0 * dz), Vec3::new(0.0, 0.0, -dz));
            let surf = surface_at(&s, &ray, &hit(3.0, 0.25, 0.5, 1, 0));
            assert_eq!(surf.emitted, Vec3::new(5.0, 4.0, 3.0));
            assert_eq!(surf.si.front_face, dz > 0.0);
            assert_eq!(
                surf.bsdf.specular,
                Some(SpecularLobe::Mirror {
                    reflectance: Vec3::splat(0.8)
                })
            );
            // 0.25·p0 + 0.25·p1 + 0.5·p2.
            assert!((surf.si.p - Vec3::new(3.0, 2.0, 0.0)).length() < 1e-6);
            // An untextured object skips texture coordinates (Detail::Shading)...
            assert_eq!(surf.si.uv, Vec2::ZERO);
            // ...which the full interaction has: the quad's first triangle at
            // barycentrics (0.25, 0.5).
            let o = &s.objects[1];
            let shape = &s.shapes[o.instance.shape as usize];
            let full = crate::geometry::interaction::interaction(
                shape,
                &o.instance,
                o.flat_shading,
                &ray,
                &hit(3.0, 0.25, 0.5, 1, 0),
            );
            assert!((full.uv - Vec2::new(0.75, 0.5)).length() < 1e-6);
        }
    }

    #[test]
    fn rays_leave_with_the_scene_epsilon_and_time() {
        let s = scene(vec![], vec![]);
        let mut ray = Ray::new(Vec3::new(3.0, 2.0, 3.0), -Vec3::Z);
        ray.time = 0.25;
        let surf = surface_at(&s, &ray, &hit(3.0, 0.25, 0.5, 1, 0));
        assert_eq!((surf.eps, surf.time), (1e-3, 0.25));
        // Leaving along a direction: offset to the side it points to.
        let up = surf.spawn_ray(Vec3::Z);
        assert!((up.origin - (surf.si.p + Vec3::Z * 1e-3)).length() < 1e-7);
        assert_eq!((up.dir, up.t_max, up.time), (Vec3::Z, f32::INFINITY, 0.25));
        let down = surf.spawn_ray(-Vec3::Z);
        assert!((down.origin - (surf.si.p - Vec3::Z * 1e-3)).length() < 1e-7);
        // Towards a point: aimed from the offset origin, ending eps short of it.
        let target = surf.si.p + Vec3::new(0.0, 3.0, 4.0);
        let to = surf.spawn_ray_to(target);
        assert!((to.origin - (surf.si.p + Vec3::Z * 1e-3)).length() < 1e-7);
        let reach = to.origin + to.dir * (to.t_max + 1e-3);
        assert!((reach - target).length() < 1e-3, "{reach} vs {target}");
        assert!((to.dir.length() - 1.0).abs() < 1e-6 && to.time == 0.25);
        assert!(to.t_max < (target - to.origin).length() - 0.9e-3);
        let below = surf.spawn_ray_to(surf.si.p - Vec3::new(0.0, 0.0, 2.0));
        assert!(below.origin.z < surf.si.p.z);
    }

    #[test]
    fn beer_attenuates_only_inside_an_absorbing_dielectric() {
        let mut s = scene(vec![], vec![]);
        let c = Vec3::new(0.5, 0.2, 0.0);
        s.materials[2].absorption_coefficient = c;
        let outside = Ray::new(Vec3::new(10.0, 0.0, 5.0), -Vec3::Z);
        assert_eq!(
            surface_at(&s, &outside, &hit(4.0, 0.0, 0.0, 2, 0)).beer_transmittance(4.0),
            None
        );
        let inside = Ray::new(Vec3::new(10.0, 0.0, 0.0), Vec3::Z);
        let surf = surface_at(&s, &inside, &hit(1.0, 0.0, 0.0, 2, 0));
        let t = surf.beer_transmittance(2.0).unwrap();
        assert!((t - (-c * 2.0).exp()).abs().max_element() < 1e-7, "{t}");
        assert_eq!(t.z, 1.0);
        // A mirror is not a medium, even seen from behind.
        let behind = Ray::new(Vec3::new(3.0, 2.0, -3.0), Vec3::Z);
        let mirror = surface_at(&s, &behind, &hit(3.0, 0.25, 0.5, 1, 0));
        assert!(!mirror.si.front_face && mirror.beer_transmittance(2.0).is_none());
        // Nothing absorbed: no factor at all.
        s.materials[2].absorption_coefficient = Vec3::ZERO;
        let surf = surface_at(&s, &inside, &hit(1.0, 0.0, 0.0, 2, 0));
        assert!(surf.beer_transmittance(2.0).is_none());
    }

    #[test]
    fn dielectrics_know_their_side() {
        let s = scene(vec![], vec![]);
        let outside = Ray::new(Vec3::new(10.0, 0.0, 5.0), -Vec3::Z);
        let surf = surface_at(&s, &outside, &hit(4.0, 0.0, 0.0, 2, 0));
        assert!(surf.bsdf.front_face && surf.si.front_face);
        let br = surf.bsdf.specular_branches(surf.si.wo, Vec2::ZERO);
        assert_eq!(br.len(), 2);
        let inside = Ray::new(Vec3::new(10.0, 0.0, 0.0), Vec3::Z);
        let surf = surface_at(&s, &inside, &hit(1.0, 0.0, 0.0, 2, 0));
        assert!(!surf.bsdf.front_face);
        assert!((surf.si.ng + Vec3::Z).length() < 1e-5);
        // Straight out of the glass: transmitted along +z.
        let br = surf.bsdf.specular_branches(surf.si.wo, Vec2::ZERO);
        let t = br.iter().find(|b| b.transmitted).unwrap();
        assert!((t.wi - Vec3::Z).length() < 1e-5);
    }

    #[test]
    fn footprints_pick_coarser_mip_levels_far_away() {
        use crate::texture::{ImageData, Interpolation};
        use std::sync::Arc;
        // A 64×64 checker of single texels: its mip levels average to grey.
        let texels = (0..64 * 64)
            .map(|i| Vec3::splat(((i % 64 + i / 64) % 2) as f32))
            .collect();
        let image = Arc::new(ImageData {
            path: PathBuf::from("checker"),
            width: 64,
            height: 64,
            texels,
            hdr: false,
        });
        let tex = Texture::new(
            TextureKind::Image {
                image,
                interpolation: Interpolation::Trilinear,
                wrap: Default::default(),
            },
            DecalMode::ReplaceKd,
        );
        let mut s = scene(vec![tex], vec![]);
        s.objects[1].textures = vec![0];
        let ray = Ray::new(Vec3::new(3.0, 2.0, 3.0), -Vec3::Z);
        let h = hit(3.0, 0.25, 0.5, 1, 0);
        let sharp = surface_at(&s, &ray, &h).bsdf.kd;
        assert!(sharp.x == 0.0 || sharp.x == 1.0, "{sharp}");
        // A footprint of 1 world unit covers 16 texels: level 4, grey.
        let blurred = surface_at_footprint(&s, &ray, &h, 1.0 / 3.0).bsdf.kd;
        assert!((blurred.x - 0.5).abs() < 0.05, "{blurred}");
    }
}
