//! The classic ray tracer on hand-built scenes with hand-computed radiance.
//!
//! The camera sits at the origin looking down −z through a tiny near plane, so
//! its single pixel sees (almost exactly) the point straight ahead.

use ember::accel::{self, Backend};
use ember::camera::{Camera, CameraDesc};
use ember::geometry::{Instance, Shape, Sphere};
use ember::integrator::debug::{Debug, DebugMode};
use ember::integrator::whitted::Whitted;
use ember::integrator::{Integrator, IntegratorDesc, RenderContext};
use ember::light::LightDesc;
use ember::material::{Material, MaterialKind};
use ember::render::{RenderOptions, render_camera, scene_lights};
use ember::scene::{Object, Scene};
use ember::texture::{DecalMode, ImageData, Interpolation, Texture, TextureKind, Wrap};
use glam::{Affine3A, Vec3};
use std::path::PathBuf;
use std::sync::Arc;

fn scene() -> Scene {
    Scene {
        source: PathBuf::from("hand-built.xml"),
        background: Vec3::new(100.0, 50.0, 25.0),
        background_texture: None,
        max_recursion_depth: 6,
        shadow_ray_epsilon: 1e-4,
        intersection_test_epsilon: 1e-6,
        backface_culling: false,
        cameras: vec![],
        ambient_light: Vec3::ZERO,
        lights: vec![],
        materials: vec![],
        textures: vec![],
        shapes: vec![],
        objects: vec![],
    }
}

fn add_sphere(
    s: &mut Scene,
    center: Vec3,
    radius: f32,
    material: Material,
    emission: Option<Vec3>,
) {
    s.shapes.push(Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    }));
    s.materials.push(material);
    s.objects.push(Object {
        name: format!("Sphere {}", s.objects.len() + 1),
        instance: Instance {
            shape: s.shapes.len() as u32 - 1,
            object_to_world: Affine3A::from_translation(center)
                * Affine3A::from_scale(Vec3::splat(radius)),
            motion: Vec3::ZERO,
        },
        material: s.materials.len() as u32 - 1,
        textures: vec![],
        emission,
        flat_shading: false,
    });
}

fn camera(spp: u32) -> CameraDesc {
    CameraDesc {
        id: "1".into(),
        position: Vec3::ZERO,
        gaze: Vec3::NEG_Z,
        up: Vec3::Y,
        near_plane: [-1e-3, 1e-3, -1e-3, 1e-3],
        near_distance: 1.0,
        width: 1,
        height: 1,
        samples: spp,
        image_name: "t.png".into(),
        left_handed: false,
        aperture_size: 0.0,
        focus_distance: 0.0,
        tonemap: None,
        integrator: IntegratorDesc::Classic,
    }
}

/// The one pixel's value.
fn render(s: &Scene, integrator: &dyn Integrator, spp: u32) -> Vec3 {
    render_image(s, integrator, spp).pixels[0]
}

/// The whole rendered image (one pixel) with its statistics.
fn render_image(s: &Scene, integrator: &dyn Integrator, spp: u32) -> ember::render::RenderedImage {
    let accel = accel::build(Backend::Brute, &s.shapes, &s.instances()).unwrap();
    let lights = scene_lights(s);
    let ctx = RenderContext::new(s, accel.as_ref(), &lights);
    let opts = RenderOptions {
        threads: Some(1),
        progress: false,
        ..RenderOptions::default()
    };
    render_camera(&ctx, &camera(spp), integrator, &opts).unwrap()
}

fn whitted() -> Whitted {
    Whitted::new(Some(Camera::new(&camera(1)).unwrap()))
}

fn diffuse(kd: f32, ka: f32) -> Material {
    Material {
        ambient: Vec3::splat(ka),
        diffuse: Vec3::splat(kd),
        phong_exponent: 1.0,
        refraction_index: 1.0,
        ..Material::default()
    }
}

/// Ambient light 10 and a diffuse sphere (kd 0.5, ka 0.1, radius 1) at z = −5,
/// in front of the camera: the start of several tests.
fn ambient_lit_sphere() -> Scene {
    let mut s = scene();
    s.ambient_light = Vec3::splat(10.0);
    add_sphere(
        &mut s,
        Vec3::new(0.0, 0.0, -5.0),
        1.0,
        diffuse(0.5, 0.1),
        None,
    );
    s
}

fn assert_close(got: Vec3, want: Vec3, rel: f32) {
    let tol = want.abs().max_element().max(1e-3) * rel;
    assert!(
        (got - want).abs().max_element() <= tol,
        "got {got}, want {want}"
    );
}

#[test]
fn ambient_plus_point_light_diffuse() {
    let mut s = ambient_lit_sphere();
    s.lights.push(LightDesc::Point {
        position: Vec3::new(0.0, 3.0, 0.0),
        intensity: Vec3::splat(2500.0),
    });
    // Hit (0, 0, −4), normal +z; light at distance 5 with cos θ = 4/5:
    // L = 10·0.1 + 0.5 · 0.8 · 2500 / 25 = 1 + 40.
    assert_close(render(&s, &whitted(), 1), Vec3::splat(41.0), 0.01);
}

#[test]
fn occluded_light_leaves_only_ambient() {
    let mut s = ambient_lit_sphere();
    // Halfway between the hit point and the light, off the camera ray.
    add_sphere(
        &mut s,
        Vec3::new(0.0, 1.5, -2.0),
        0.3,
        diffuse(0.5, 0.1),
        None,
    );
    s.lights.push(LightDesc::Point {
        position: Vec3::new(0.0, 3.0, 0.0),
        intensity: Vec3::splat(2500.0),
    });
    assert_close(render(&s, &whitted(), 1), Vec3::splat(1.0), 0.01);
}

#[test]
fn camera_miss_sees_background_secondary_miss_is_black_by_default() {
    let s = scene();
    assert_eq!(render(&s, &whitted(), 1), s.background);
    let mut s = scene();
    let mirror = Material {
        kind: MaterialKind::Mirror,
        mirror: Vec3::new(0.5, 0.25, 1.0),
        ..diffuse(0.0, 0.0)
    };
    add_sphere(&mut s, Vec3::new(0.0, 0.0, -5.0), 1.0, mirror, None);
    assert_close(render(&s, &whitted(), 1), Vec3::ZERO, 0.01);
    let w = Whitted {
        secondary_background: true,
        ..whitted()
    };
    // Reflected straight back: background × MirrorReflectance.
    assert_close(render(&s, &w, 1), Vec3::new(50.0, 12.5, 25.0), 0.01);
    // MaxRecursionDepth 0: no reflection at all.
    s.max_recursion_depth = 0;
    assert_close(render(&s, &w, 1), Vec3::ZERO, 0.01);
}

#[test]
fn beer_law_inside_a_dielectric() {
    let mut s = scene();
    // Index 1: no refraction, no Fresnel reflection; the ray crosses 2 units of glass.
    let glass = Material {
        kind: MaterialKind::Dielectric,
        refraction_index: 1.0,
        absorption_coefficient: Vec3::new(0.5, 0.0, 0.1),
        ..diffuse(0.0, 0.0)
    };
    add_sphere(&mut s, Vec3::new(0.0, 0.0, -5.0), 1.0, glass, None);
    let w = Whitted {
        secondary_background: true,
        ..whitted()
    };
    let want = s.background * Vec3::new((-1.0f32).exp(), 1.0, (-0.2f32).exp());
    assert_close(render(&s, &w, 1), want, 0.01);
}

#[test]
fn emitters_seen_directly_show_their_radiance() {
    let mut s = scene();
    add_sphere(
        &mut s,
        Vec3::new(0.0, 0.0, -5.0),
        1.0,
        diffuse(0.0, 0.0),
        Some(Vec3::new(7.0, 3.0, 1.0)),
    );
    assert_close(render(&s, &whitted(), 4), Vec3::new(7.0, 3.0, 1.0), 0.01);
}

#[test]
fn debug_normals_face_the_camera() {
    let mut s = scene();
    add_sphere(
        &mut s,
        Vec3::new(0.0, 0.0, -5.0),
        1.0,
        diffuse(0.5, 0.0),
        None,
    );
    let got = render(&s, &Debug::new(DebugMode::Normals), 1);
    assert_close(got, Vec3::new(127.5, 127.5, 255.0), 0.01);
    let got = render(&s, &Debug::new(DebugMode::EyeLight), 1);
    assert_close(got, Vec3::splat(127.5), 0.01);
    // Misses are black.
    assert_eq!(
        render(&scene(), &Debug::new(DebugMode::Normals), 1),
        Vec3::ZERO
    );
}

#[test]
fn background_texture_fills_the_screen_top_left_first() {
    let texels = vec![
        Vec3::new(10.0, 0.0, 0.0),
        Vec3::new(0.0, 20.0, 0.0),
        Vec3::new(0.0, 0.0, 30.0),
        Vec3::new(40.0, 40.0, 40.0),
    ];
    let mut s = scene();
    s.textures.push(Texture {
        kind: TextureKind::Image {
            image: Arc::new(ImageData {
                path: PathBuf::from("bg.png"),
                width: 2,
                height: 2,
                texels: texels.clone().into(),
                hdr: false,
            }),
            interpolation: Interpolation::Nearest,
            wrap: Wrap::Clamp,
        },
        decal: DecalMode::ReplaceBackground,
        normalizer: 255.0,
        bump_factor: 1.0,
        degamma: false,
    });
    s.background_texture = Some(0);
    let mut cam = camera(1);
    cam.width = 2;
    cam.height = 2;
    cam.near_plane = [-1.0, 1.0, -1.0, 1.0];
    let accel = accel::build(Backend::Brute, &s.shapes, &s.instances()).unwrap();
    let lights = scene_lights(&s);
    let ctx = RenderContext::new(&s, accel.as_ref(), &lights);
    let w = Whitted::new(Some(Camera::new(&cam).unwrap()));
    let opts = RenderOptions {
        progress: false,
        ..RenderOptions::default()
    };
    let img = render_camera(&ctx, &cam, &w, &opts).unwrap();
    // The image's own texel values, texel (i, j) at pixel (i, j).
    for (got, want) in img.pixels.iter().zip(&texels) {
        assert_close(*got, *want, 0.01);
    }
}

/// The batched classic tracer (camera packets, one batch of shadow rays)
/// gives every sample the value the single-ray tracer gives it with the same
/// stream: area-light sampling, mirror and glass recursion, misses.
#[test]
fn batched_samples_equal_single_samples() {
    use ember::geometry::Ray;
    use ember::integrator::RenderStats;
    use ember::math::Rng;
    let mut s = scene();
    s.ambient_light = Vec3::splat(2.0);
    add_sphere(
        &mut s,
        Vec3::new(-1.2, 0.0, -5.0),
        1.0,
        diffuse(0.5, 0.1),
        None,
    );
    let mirror = Material {
        kind: MaterialKind::Mirror,
        mirror: Vec3::splat(0.8),
        ..diffuse(0.2, 0.1)
    };
    add_sphere(&mut s, Vec3::new(1.2, 0.0, -5.0), 1.0, mirror, None);
    let glass = Material {
        kind: MaterialKind::Dielectric,
        refraction_index: 1.5,
        absorption_coefficient: Vec3::splat(0.1),
        ..diffuse(0.0, 0.0)
    };
    add_sphere(&mut s, Vec3::new(0.0, 1.2, -4.0), 0.6, glass, None);
    s.lights.push(LightDesc::Area {
        center: Vec3::new(0.0, 4.0, -4.0),
        edge_u: Vec3::new(2.0, 0.0, 0.0),
        edge_v: Vec3::new(0.0, 0.0, 2.0),
        radiance: Vec3::splat(300.0),
    });
    s.lights.push(LightDesc::Point {
        position: Vec3::new(3.0, 3.0, 0.0),
        intensity: Vec3::splat(900.0),
    });
    let mut backends = vec![Backend::Bvh];
    if cfg!(feature = "embree") {
        backends.push(Backend::Embree);
    }
    for backend in backends {
        let accel = accel::build(backend, &s.shapes, &s.instances()).unwrap();
        let lights = scene_lights(&s);
        let ctx = RenderContext::new(&s, accel.as_ref(), &lights);
        let mut rng = Rng::new(1, 1);
        let rays: Vec<Ray> = (0..200)
            .map(|_| {
                let d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.4, -1.0);
                Ray::new(Vec3::ZERO, d.normalize())
            })
            .collect();
        let mut rngs: Vec<Rng> = (0..rays.len()).map(|i| Rng::new(5, i as u64)).collect();
        let mut batched = vec![Vec3::ZERO; rays.len()];
        let mut stats = RenderStats::default();
        whitted().li_batch(&ctx, &rays, &mut rngs, &mut stats, &mut batched);
        let mut lit = 0;
        for (i, ray) in rays.iter().enumerate() {
            let single = whitted().li(&ctx, ray, &mut Rng::new(5, i as u64), &mut stats);
            let same = match backend {
                // Embree's packet kernels may round t in the last bits.
                Backend::Embree => {
                    (single - batched[i]).abs().max_element()
                        <= 1e-3 * single.max_element().max(1.0)
                }
                _ => single == batched[i],
            };
            assert!(same, "{backend} sample {i}: {single} vs {}", batched[i]);
            lit += (single != s.background && single.max_element() > 3.0) as usize;
        }
        assert!(lit > 20, "{backend}: only {lit} lit samples");
    }
}

/// `BackfaceCulling`: a camera ray passes through the back of a triangle
/// (here a quad facing away from the camera, in front of a lit sphere) and
/// sees what lies behind it; without culling the quad's back hides the
/// sphere. Both the single-ray (1 spp) and batched (4 spp) paths are checked.
#[test]
fn backface_culling_hides_back_faces_from_camera_rays_only() {
    use ember::geometry::TriangleMesh;
    let mut s = ambient_lit_sphere();
    // The quad z = −2, winding normal −z: the camera at the origin sees its back.
    s.shapes.push(Shape::Mesh(TriangleMesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, -2.0),
            Vec3::new(-1.0, 1.0, -2.0),
            Vec3::new(1.0, 1.0, -2.0),
            Vec3::new(1.0, -1.0, -2.0),
        ],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }));
    s.materials.push(diffuse(0.5, 0.3));
    s.objects.push(Object {
        name: "quad".into(),
        instance: Instance {
            shape: s.shapes.len() as u32 - 1,
            object_to_world: Affine3A::IDENTITY,
            motion: Vec3::ZERO,
        },
        material: s.materials.len() as u32 - 1,
        textures: vec![],
        emission: None,
        flat_shading: false,
    });
    // The quad's back: ambient only (10 · 0.3), and a hint to cull.
    assert_close(render(&s, &whitted(), 1), Vec3::splat(3.0), 0.01);
    let image = render_image(&s, &whitted(), 4);
    assert_eq!(image.stats.camera_back_faces, 4);
    assert!(
        image
            .back_face_warning()
            .is_some_and(|w| w.contains("--cull-backfaces"))
    );
    s.backface_culling = true;
    let image = render_image(&s, &whitted(), 4);
    assert_eq!(image.stats.camera_back_faces, 0);
    assert!(image.back_face_warning().is_none());
    // The sphere behind it: ambient only (10 · 0.1).
    assert_close(render(&s, &whitted(), 1), Vec3::splat(1.0), 0.01);
    assert_close(render(&s, &whitted(), 4), Vec3::splat(1.0), 0.01);
}
