//! The classic ray tracer's batch (`Whitted::li_batch`, which renders run)
//! against its one-ray reference (`Whitted::li_reference`), sample by sample:
//! the same camera rays and per-sample random streams must give the same
//! radiance, on small hand-built scenes that between them use a mirror, a
//! dielectric with absorption, a rough conductor, textured (and bumped)
//! diffuse surfaces, a `replace_all` decal, object lights and point, spot,
//! directional, area, ambient and environment light, with and without
//! back-face culling, background textures and secondary backgrounds.

mod common;

use common::hand_built::{add, add_emitters, empty_scene, local_lights, patterned_sky, quad, sky};
use ember::accel::{self, Backend};
use ember::bsdf::{BrdfKind, BrdfParams};
use ember::camera::{Camera, CameraDesc};
use ember::geometry::{Ray, Shape, Sphere};
use ember::integrator::whitted::Whitted;
use ember::integrator::{Integrator, IntegratorDesc, RenderContext, RenderStats};
use ember::light::EnvMapping;
use ember::material::{Material, MaterialKind};
use ember::math::Rng;
use ember::render::scene_lights;
use ember::scene::Scene;
use ember::texture::{
    DecalMode, ImageData, Interpolation, NoiseConversion, Texture, TextureKind, Wrap,
};
use glam::{Affine3A, Vec3};
use std::sync::Arc;

/// Where the camera rays start, and where they look.
const EYE: Vec3 = Vec3::new(0.3, -4.0, 2.5);
const LOOK_AT: Vec3 = Vec3::new(0.0, 0.2, 0.5);

/// A classic (Blinn-Phong) material with diffuse `kd`, specular `ks` and ambient 0.1.
fn plain(kd: f32, ks: f32) -> Material {
    Material {
        ambient: Vec3::splat(0.1),
        diffuse: Vec3::new(kd, 0.8 * kd, 0.6 * kd),
        specular: Vec3::splat(ks),
        phong_exponent: 20.0,
        refraction_index: 1.0,
        ..Default::default()
    }
}

/// The specular materials, one per sphere: mirror, absorbing glass, clear
/// glass, rough conductor, and a shiny plain surface.
fn spheres() -> Vec<Material> {
    vec![
        Material {
            kind: MaterialKind::Mirror,
            mirror: Vec3::new(0.8, 0.7, 0.6),
            ..plain(0.1, 0.2)
        },
        Material {
            kind: MaterialKind::Dielectric,
            refraction_index: 1.5,
            absorption_coefficient: Vec3::new(0.5, 0.2, 0.1),
            ..plain(0.0, 0.0)
        },
        Material {
            kind: MaterialKind::Dielectric,
            refraction_index: 1.33,
            ..plain(0.0, 0.1)
        },
        Material {
            kind: MaterialKind::Conductor,
            refraction_index: 0.4,
            absorption_index: 3.0,
            mirror: Vec3::splat(0.9),
            roughness: 0.1,
            ..plain(0.0, 0.3)
        },
        plain(0.5, 0.5),
    ]
}

/// Texture 0: a checkerboard for kd; 1: Perlin bumps; 2: a `replace_all`
/// checkerboard; 3: a 4 × 2 background image (texel values 0–255).
fn textures() -> Vec<Texture> {
    let checker = |black: f32, white: f32, decal| {
        let kind = TextureKind::Checkerboard {
            scale: 1.5,
            offset: 0.0,
            black: Vec3::splat(black),
            white: Vec3::new(white, 0.5 * white, 0.2),
        };
        Texture::new(kind, decal)
    };
    let bumps = TextureKind::Perlin {
        scale: 4.0,
        conversion: NoiseConversion::Linear,
        octaves: 1,
    };
    let texels = (0..8)
        .map(|i| Vec3::new(30.0 * i as f32, 20.0, 200.0))
        .collect();
    let image = Arc::new(ImageData {
        path: "bg.png".into(),
        width: 4,
        height: 2,
        texels,
        hdr: false,
    });
    let background = TextureKind::Image {
        image,
        interpolation: Interpolation::Bilinear,
        wrap: Wrap::Clamp,
    };
    let mut background = Texture::new(background, DecalMode::ReplaceBackground);
    background.normalizer = 255.0;
    vec![
        checker(0.1, 0.8, DecalMode::ReplaceKd),
        Texture::new(bumps, DecalMode::BumpNormal),
        checker(20.0, 200.0, DecalMode::ReplaceAll),
        background,
    ]
}

/// A textured, bumped floor; a row of spheres with the materials of
/// [`spheres`]; a `replace_all` wall; a mesh light facing the floor and an
/// ellipsoid light; point, spot, directional, area and ambient light.
fn scene(depth: u32) -> Scene {
    let mut s = empty_scene("whitted-batch.xml", depth);
    s.background = Vec3::new(40.0, 10.0, 5.0);
    s.ambient_light = Vec3::splat(15.0);
    s.shadow_ray_epsilon = 1e-3;
    s.textures = textures();
    let floor = [(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)];
    let floor = quad(floor.map(|(x, y)| Vec3::new(x, y, 0.0)));
    add(&mut s, floor, Affine3A::IDENTITY, plain(0.7, 0.2), None);
    s.objects[0].textures = vec![0, 1];
    for (k, m) in spheres().into_iter().enumerate() {
        let (x, y) = ((k % 3) as f32 - 1.0, (k / 3) as f32 * 1.2 - 0.4);
        let sphere = Shape::Sphere(Sphere {
            center: Vec3::new(1.2 * x, y, 0.55),
            radius: 0.55,
        });
        add(&mut s, sphere, Affine3A::IDENTITY, m, None);
    }
    let wall = quad([
        Vec3::new(-3.0, 2.5, 0.0),
        Vec3::new(-1.0, 2.5, 0.0),
        Vec3::new(-1.0, 2.5, 2.0),
        Vec3::new(-3.0, 2.5, 2.0),
    ]);
    add(&mut s, wall, Affine3A::IDENTITY, plain(0.5, 0.0), None);
    s.objects.last_mut().unwrap().textures = vec![2];
    add_emitters(&mut s, plain(0.0, 0.0), 100.0);
    s.lights = local_lights(100.0);
    s
}

/// The camera the rays come from (for the background texture's screen position).
fn camera() -> CameraDesc {
    let gaze = (LOOK_AT - EYE).normalize();
    let up = (Vec3::Z - gaze * gaze.dot(Vec3::Z)).normalize();
    CameraDesc {
        id: "1".into(),
        position: EYE,
        gaze,
        up,
        near_plane: [-0.45, 0.45, -0.3, 0.3],
        near_distance: 1.0,
        width: 16,
        height: 10,
        samples: 1,
        image_name: "t.png".into(),
        left_handed: false,
        aperture_size: 0.0,
        focus_distance: 0.0,
        tonemap: None,
        integrator: IntegratorDesc::Classic,
    }
}

/// `n` rays from the eye through random points of a window a little larger
/// than the camera's near plane (so some leave the image, and some the scene).
fn rays(n: usize) -> Vec<Ray> {
    let cam = camera();
    let right = cam.gaze.cross(cam.up);
    let mut rng = Rng::new(11, 3);
    (0..n)
        .map(|_| {
            let u = rng.next_2d();
            let (x, y) = (u.x - 0.5, 0.7 * u.y - 0.35);
            let dir = cam.gaze + right * x + cam.up * y;
            Ray::new(EYE, dir.normalize())
        })
        .collect()
}

/// The samples' values and counters, traced by the batch and by the reference.
struct Traced {
    batch: Vec<Vec3>,
    reference: Vec<Vec3>,
    batch_stats: RenderStats,
    reference_stats: RenderStats,
}

/// The batch with its SIMD lanes off (the scalar steps only, which must equal
/// the reference bit for bit) against the reference.
fn trace_both(scene: &Scene, backend: Backend, whitted: &Whitted, rays: &[Ray]) -> Traced {
    trace_both_with(scene, backend, whitted, rays, false)
}

/// The batch (`simd`: as renders run it, its SIMD lanes on) against the reference.
fn trace_both_with(
    scene: &Scene,
    backend: Backend,
    whitted: &Whitted,
    rays: &[Ray],
    simd: bool,
) -> Traced {
    let accel = accel::build(backend, &scene.shapes, &scene.instances()).unwrap();
    let lights = scene_lights(scene);
    let ctx = if simd {
        RenderContext::new(scene, accel.as_ref(), &lights)
    } else {
        RenderContext::scalar(scene, accel.as_ref(), &lights)
    };
    let stream = |i: usize| Rng::new(9, i as u64);
    let mut rngs: Vec<Rng> = (0..rays.len()).map(stream).collect();
    let mut batch = vec![Vec3::ZERO; rays.len()];
    let mut batch_stats = RenderStats::default();
    whitted.li_batch(&ctx, rays, &mut rngs, &mut batch_stats, &mut batch);
    let mut reference_stats = RenderStats::default();
    let reference = rays
        .iter()
        .enumerate()
        .map(|(i, ray)| whitted.li_reference(&ctx, ray, &mut stream(i), &mut reference_stats))
        .collect();
    Traced {
        batch,
        reference,
        batch_stats,
        reference_stats,
    }
}

/// Checks the batch against the reference on `scene` traced by `whitted`;
/// returns the traced values for the caller's checks of what they show.
fn batch_equals_reference(
    name: &str,
    scene: &Scene,
    whitted: &Whitted,
    backend: Backend,
) -> Traced {
    let t = trace_both(scene, backend, whitted, &rays(150));
    for (i, (r, b)) in t.reference.iter().zip(&t.batch).enumerate() {
        // The BVH answers a batch ray by ray: bit-identical. Embree's packet
        // kernels may round t in the last bits, which refraction and bump
        // mapping carry on (up to ~1e-4 relative here).
        let same = match backend {
            Backend::Embree => {
                (*r - *b).abs().max_element() <= 1e-3 * r.abs().max_element().max(1.0)
            }
            _ => r.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits),
        };
        assert!(
            same,
            "{backend} {name} sample {i}: reference {r} vs batch {b}"
        );
    }
    if backend != Backend::Embree {
        let (b, r) = (&t.batch_stats, &t.reference_stats);
        assert_eq!(b.rays, r.rays, "{name}: rays traced");
        assert_eq!(b.camera_back_faces, r.camera_back_faces, "{name}");
    }
    t
}

/// A quad in front of the eye whose back the camera sees (winding normal +y,
/// away from the eye).
fn add_back_facing_quad(s: &mut Scene) {
    let q = quad([
        Vec3::new(-0.4, -3.0, 2.0),
        Vec3::new(-0.4, -3.0, 2.4),
        Vec3::new(0.1, -3.0, 2.4),
        Vec3::new(0.1, -3.0, 2.0),
    ]);
    add(s, q, Affine3A::IDENTITY, plain(0.4, 0.0), None);
}

/// The scenes and tracers the tests run: name, scene, tracer.
fn cases() -> Vec<(&'static str, Scene, Whitted)> {
    let mut cases = vec![("depth 6", scene(6), Whitted::new(None))];
    let mut textured = Whitted::new(Some(Camera::new(&camera()).unwrap()));
    textured.secondary_background = true;
    let mut bg = scene(4);
    bg.background_texture = Some(3);
    cases.push(("background texture, secondary background", bg, textured));
    let mut env = scene(3);
    env.lights.push(sky(100.0));
    cases.push(("environment", env, Whitted::new(None)));
    // Beyond EXACT_DEPTH, negligible branches are pruned.
    cases.push(("depth 12", scene(12), Whitted::new(None)));
    cases.push(("no bounce", scene(0), Whitted::new(None)));
    for culling in [false, true] {
        let mut s = scene(5);
        s.backface_culling = culling;
        add_back_facing_quad(&mut s);
        let name = if culling { "culled" } else { "back faces" };
        cases.push((name, s, Whitted::new(None)));
    }
    cases
}

#[test]
fn batch_equals_the_reference_sample_by_sample() {
    for (name, s, w) in cases() {
        let t = batch_equals_reference(name, &s, &w, Backend::Bvh);
        // Most samples see light, and some see the background.
        let lit = t.reference.iter().filter(|l| l.max_element() > 1.0).count();
        assert!(lit > 100, "{name}: only {lit} of 150 samples carry light");
        if name == "back faces" {
            assert!(t.reference_stats.camera_back_faces > 0, "{name}");
        }
    }
}

/// The batch shades camera samples two at a time: batches of odd length (a
/// sample left alone at the end) and pairs in which either sample, or both,
/// end at a miss instead of a vertex give the reference's values too.
#[test]
fn batch_pairs_and_odd_lengths_equal_the_reference() {
    let (s, w) = (scene(6), Whitted::new(None));
    let scene_rays = rays(40);
    // A ray the other way leaves the scene at once.
    let miss = Ray::new(EYE, -(LOOK_AT - EYE).normalize());
    // Pairs (hit, miss), (miss, hit), (miss, miss), (hit, hit), then one alone.
    let picks = [1, 0, 0, 1, 0, 0, 1, 1, 1];
    let seen = trace_both(&s, Backend::Bvh, &w, &scene_rays).reference;
    let mut hitting = scene_rays
        .iter()
        .zip(&seen)
        .filter(|&(_, l)| *l != s.background)
        .map(|(r, _)| *r);
    let mixed: Vec<Ray> = picks
        .iter()
        .map(|&hit| {
            if hit == 1 {
                hitting.next().unwrap()
            } else {
                miss
            }
        })
        .collect();
    for rays in [&mixed[..], &scene_rays[..39], &scene_rays[..1]] {
        let t = trace_both(&s, Backend::Bvh, &w, rays);
        for (i, (r, b)) in t.reference.iter().zip(&t.batch).enumerate() {
            let bits = |v: &Vec3| v.to_array().map(f32::to_bits);
            assert_eq!(
                bits(r),
                bits(b),
                "{} rays, sample {i}: {r} vs {b}",
                rays.len()
            );
        }
        assert_eq!(t.batch_stats.rays, t.reference_stats.rays);
    }
    // The mixed batch has what it claims: its misses see the background,
    // its hits something else.
    let t = trace_both(&s, Backend::Bvh, &w, &mixed);
    for (k, &hit) in picks.iter().enumerate() {
        let l = t.reference[k];
        assert_eq!(l != s.background, hit == 1, "sample {k}: {l}");
    }
}

/// The reference's values for `rays(150)` on `scene` (BVH).
fn reference(scene: &Scene, whitted: &Whitted) -> Vec<Vec3> {
    trace_both(scene, Backend::Bvh, whitted, &rays(150)).reference
}

/// How many samples differ between two runs.
fn changed(a: &[Vec3], b: &[Vec3]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

/// The cases exercise what they claim: turning one feature off changes
/// several samples.
#[test]
fn the_cases_exercise_their_features() {
    let plain = Whitted::new(Some(Camera::new(&camera()).unwrap()));
    let mut secondary = plain.clone();
    secondary.secondary_background = true;
    let base = reference(&scene(4), &plain);
    let mut bg = scene(4);
    bg.background_texture = Some(3);
    let mut env = scene(4);
    env.lights.push(sky(100.0));
    let mut culled = scene(5);
    add_back_facing_quad(&mut culled);
    let seen = reference(&culled, &plain);
    culled.backface_culling = true;
    let counts = [
        (
            "background texture",
            changed(&base, &reference(&bg, &plain)),
        ),
        (
            "secondary background",
            changed(&base, &reference(&scene(4), &secondary)),
        ),
        ("environment", changed(&base, &reference(&env, &plain))),
        (
            "depth",
            changed(
                &reference(&scene(6), &plain),
                &reference(&scene(12), &plain),
            ),
        ),
        ("culling", changed(&seen, &reference(&culled, &plain))),
    ];
    for (feature, n) in counts {
        assert!(n >= 3, "{feature} changes only {n} samples");
    }
}

#[cfg(feature = "embree")]
#[test]
fn batch_matches_the_reference_on_embree() {
    for (name, s, w) in cases() {
        batch_equals_reference(name, &s, &w, Backend::Embree);
    }
}

/// A plain material of diffuse `kd`, specular `ks` and the smooth model `kind`
/// (`None`: classic Blinn-Phong), for the SIMD lanes' scenes.
fn smooth(kd: f32, ks: f32, kind: Option<(BrdfKind, f32, bool)>) -> Material {
    let brdf = kind.map(|(kind, exponent, normalized)| BrdfParams {
        kind,
        exponent,
        normalized,
        kd_fresnel: kind == BrdfKind::TorranceSparrow,
        refractive_index: (kind == BrdfKind::TorranceSparrow).then_some(1.5),
    });
    Material {
        brdf,
        ..plain(kd, ks)
    }
}

/// What the batch's SIMD lanes take, and everything next to it: untextured
/// quads (one of them glowing) and spheres of every smooth model, a one-sided
/// mesh light facing away, a sphere light placed by a
/// similarity (sampled lane-wise) and one `inside` which every shading point
/// is (sampled by its scalar steps), beside the scene of the other tests
/// (textured, specular and emissive objects, every other kind of light).
fn lanes_scene(depth: u32, inside: bool) -> Scene {
    let mut s = scene(depth);
    let models = [
        None,
        Some((BrdfKind::OriginalPhong, 30.0, false)),
        Some((BrdfKind::ModifiedPhong, 90.0, true)),
        Some((BrdfKind::ModifiedBlinnPhong, 50.0, true)),
        Some((BrdfKind::TorranceSparrow, 40.0, false)),
    ];
    for (k, model) in models.into_iter().enumerate() {
        let x = -2.5 + k as f32;
        let wall = quad([
            Vec3::new(x, 3.0, 0.0),
            Vec3::new(x + 1.0, 3.0, 0.0),
            Vec3::new(x + 1.0, 3.0, 3.0),
            Vec3::new(x, 3.0, 3.0),
        ]);
        add(
            &mut s,
            wall,
            Affine3A::IDENTITY,
            smooth(0.5, 0.4, model),
            (k == 2).then_some(Vec3::new(30.0, 20.0, 10.0)),
        );
        let ball = Shape::Sphere(Sphere {
            center: Vec3::new(x + 0.5, 1.6, 1.9),
            radius: 0.3,
        });
        add(
            &mut s,
            ball,
            Affine3A::IDENTITY,
            smooth(0.3, 0.6, model),
            None,
        );
    }
    // A panel facing up, away from everything it could light: it lights
    // nothing unless taken for two-sided.
    let panel = quad([
        Vec3::new(0.5, 0.5, 2.8),
        Vec3::new(1.5, 0.5, 2.8),
        Vec3::new(1.5, 1.5, 2.8),
        Vec3::new(0.5, 1.5, 2.8),
    ]);
    add(
        &mut s,
        panel,
        Affine3A::IDENTITY,
        plain(0.0, 0.0),
        Some(Vec3::splat(50.0)),
    );
    let bulb = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 0.5,
    });
    let placed = Affine3A::from_translation(Vec3::new(-1.5, 0.5, 2.2))
        * Affine3A::from_scale(Vec3::splat(0.4));
    add(
        &mut s,
        bulb,
        placed,
        plain(0.0, 0.0),
        Some(Vec3::splat(300.0)),
    );
    if inside {
        let dome = Shape::Sphere(Sphere {
            center: Vec3::new(0.0, 0.0, 1.0),
            radius: 12.0,
        });
        add(
            &mut s,
            dome,
            Affine3A::IDENTITY,
            plain(0.0, 0.0),
            Some(Vec3::splat(2.0)),
        );
    }
    s
}

/// The batch as renders run it (SIMD lanes on) against the reference, per
/// sample up to the lanes' rounding, on the lanes' scenes with and without
/// culled back faces, and under a lat-long and a probe sky; the lanes shade
/// a good share of the camera vertices (the rest see textured, specular or
/// emissive objects, or nothing).
fn lanes_match_reference(backend: Backend) {
    for (name, inside, culling, sky) in [
        ("lanes", false, false, None),
        ("lanes, inside a sphere light", true, false, None),
        ("lanes, culled", false, true, None),
        (
            "lanes, lat-long sky",
            false,
            false,
            Some(EnvMapping::LatLong),
        ),
        ("lanes, probe sky", false, false, Some(EnvMapping::Probe)),
    ] {
        let mut s = lanes_scene(4, inside);
        s.backface_culling = culling;
        s.lights.extend(sky.map(|m| patterned_sky(20.0, m)));
        add_back_facing_quad(&mut s);
        let rays = rays(600);
        let t = trace_both_with(&s, backend, &Whitted::new(None), &rays, true);
        let close = t
            .reference
            .iter()
            .zip(&t.batch)
            .filter(|(r, b)| {
                (**r - **b).abs().max_element() <= 1e-4 * r.abs().max_element().max(1e-2)
            })
            .count();
        // A shadow ray whose origin rounds to the other side of an occluder's
        // edge changes its sample: allow one in a hundred.
        assert!(
            close * 100 >= rays.len() * 99,
            "{backend} {name}: only {close} of {} samples agree",
            rays.len()
        );
        let shaded = t.batch_stats.simd_vertices;
        assert!(
            shaded * 6 >= rays.len() as u64,
            "{backend} {name}: the lanes shaded only {shaded} camera vertices"
        );
        assert_eq!(
            t.batch_stats.camera_back_faces, t.reference_stats.camera_back_faces,
            "{name}"
        );
    }
}

#[test]
fn simd_camera_vertices_match_the_reference() {
    lanes_match_reference(Backend::Bvh);
}

#[cfg(feature = "embree")]
#[test]
fn simd_camera_vertices_match_the_reference_on_embree() {
    lanes_match_reference(Backend::Embree);
}
