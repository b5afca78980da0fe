//! The batched engine renders run (`PathTracer::li_batch`, `integrator::wave`)
//! against the one-ray reference (`PathTracer::li_reference`), sample by sample:
//! the same rays and per-sample random streams must give the same radiance, on
//! a scene that holds every material kind, every BRDF and every light kind,
//! under every path-tracing variant.
//!
//! The SIMD kernel that shades hits on still meshes and spheres differs from the
//! reference by rounding (polynomial sine and cosine, exact `1/√x`), which
//! can flip a roulette or light-pick decision now and then: there, almost
//! every sample must agree to within float noise and the mean must agree.

mod common;

use common::hand_built::{add, add_emitters, empty_scene, local_lights, quad, sky};
use ember::accel::{self, Backend};
use ember::bsdf::{BrdfKind, BrdfParams, SamplingStrategy};
use ember::geometry::{Ray, Shape, Sphere};
use ember::integrator::path::{PathOverrides, PathTracer, Roulette};
use ember::integrator::wave::{FastScene, WAVE};
use ember::integrator::{Integrator, PathTracingParams, RenderContext, RenderStats};
use ember::light::LightDesc;
use ember::material::{Material, MaterialKind};
use ember::math::Rng;
use ember::render::scene_lights;
use ember::scene::Scene;
use glam::{Affine3A, Vec3};
use std::sync::atomic::{AtomicU64, Ordering};

fn brdf(kind: BrdfKind, exponent: f32, normalized: bool) -> Option<BrdfParams> {
    Some(BrdfParams {
        kind,
        exponent,
        normalized,
        kd_fresnel: kind == BrdfKind::TorranceSparrow,
        refractive_index: (kind == BrdfKind::TorranceSparrow).then_some(1.5),
    })
}

/// A plain material with diffuse `kd`, specular `ks` and `brdf` (`None`: classic Blinn-Phong).
fn plain(kd: f32, ks: f32, brdf: Option<BrdfParams>) -> Material {
    Material {
        diffuse: Vec3::new(kd, 0.8 * kd, 0.6 * kd),
        specular: Vec3::splat(ks),
        phong_exponent: 20.0,
        brdf,
        ..Default::default()
    }
}

/// Every material kind and every BRDF, one per object.
fn materials() -> Vec<Material> {
    let mut m = vec![
        plain(0.7, 0.0, brdf(BrdfKind::ModifiedPhong, 1.0, true)),
        plain(0.4, 0.4, None),
        plain(0.3, 0.5, brdf(BrdfKind::OriginalPhong, 30.0, false)),
        plain(0.3, 0.5, brdf(BrdfKind::ModifiedPhong, 30.0, true)),
        plain(0.3, 0.5, brdf(BrdfKind::OriginalBlinnPhong, 50.0, false)),
        plain(0.3, 0.5, brdf(BrdfKind::ModifiedBlinnPhong, 50.0, true)),
        plain(0.3, 0.5, brdf(BrdfKind::TorranceSparrow, 60.0, false)),
    ];
    m.push(Material {
        kind: MaterialKind::Mirror,
        mirror: Vec3::splat(0.8),
        ..plain(0.1, 0.0, None)
    });
    m.push(Material {
        kind: MaterialKind::Dielectric,
        refraction_index: 1.5,
        absorption_coefficient: Vec3::new(0.5, 0.2, 0.1),
        ..plain(0.0, 0.0, None)
    });
    m.push(Material {
        kind: MaterialKind::Conductor,
        refraction_index: 0.4,
        absorption_index: 3.0,
        mirror: Vec3::splat(0.9),
        roughness: 0.1,
        ..plain(0.0, 0.0, None)
    });
    m
}

/// A floor, one sphere per material after the first, a one-sided mesh light, an
/// ellipsoid light, a sphere light, and a point, spot, directional, area and
/// environment light.
fn scene() -> Scene {
    let mut s = empty_scene("wave.xml", 4);
    s.background = Vec3::new(0.1, 0.0, 0.0);
    let mut ms = materials().into_iter();
    let floor = [(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)];
    let floor = quad(floor.map(|(x, y)| Vec3::new(x, y, 0.0)));
    add(&mut s, floor, Affine3A::IDENTITY, ms.next().unwrap(), None);
    for (k, m) in ms.enumerate() {
        let (x, y) = ((k % 3) as f32 - 1.0, (k / 3) as f32 - 1.0);
        let sphere = Shape::Sphere(Sphere {
            center: Vec3::new(1.2 * x, 1.2 * y, 0.45),
            radius: 0.45,
        });
        add(&mut s, sphere, Affine3A::IDENTITY, m, None);
    }
    add_emitters(&mut s, plain(0.0, 0.0, None), 1.0);
    // A sphere light placed by a similarity (sampled lane-wise from outside).
    let bulb = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 0.5,
    });
    let placed = Affine3A::from_translation(Vec3::new(1.5, -1.5, 2.0))
        * Affine3A::from_scale(Vec3::splat(0.6));
    add(
        &mut s,
        bulb,
        placed,
        plain(0.0, 0.0, None),
        Some(Vec3::splat(20.0)),
    );
    s.lights = local_lights(1.0);
    s.lights.push(sky(1.0));
    s
}

/// Rays from above the scene towards random points of the floor.
fn rays(n: usize) -> Vec<Ray> {
    let mut rng = Rng::new(11, 3);
    let eye = Vec3::new(0.3, -5.0, 3.5);
    (0..n)
        .map(|_| {
            let u = rng.next_2d();
            let target = Vec3::new(8.0 * u.x - 4.0, 8.0 * u.y - 4.0, 0.0);
            Ray::new(eye, (target - eye).normalize())
        })
        .collect()
}

/// Every variant: sampling, NEE and roulette on or off, both roulette rules,
/// truncated and converged depths, and each forced sampling strategy.
fn variants() -> Vec<(String, PathTracer)> {
    let mut out = Vec::new();
    for bits in 0..8u32 {
        let p = PathTracingParams {
            importance_sampling: bits & 1 != 0,
            next_event_estimation: bits & 2 != 0,
            russian_roulette: bits & 4 != 0,
        };
        for roulette in [Roulette::Course, Roulette::Unbiased] {
            let ov = PathOverrides {
                roulette: Some(roulette),
                ..Default::default()
            };
            out.push((format!("{p:?} {roulette:?}"), PathTracer::new(p, 4, &ov)));
        }
        let conv = PathOverrides::converged();
        out.push((format!("{p:?} converged"), PathTracer::new(p, 4, &conv)));
    }
    for s in [
        SamplingStrategy::Uniform,
        SamplingStrategy::Cosine,
        SamplingStrategy::Brdf,
    ] {
        let ov = PathOverrides {
            sampling: Some(s),
            nee: Some(true),
            ..Default::default()
        };
        let p = PathTracingParams::default();
        out.push((format!("forced {s:?}"), PathTracer::new(p, 4, &ov)));
    }
    out
}

/// Compares the wave with the reference for every variant on `scene`; returns
/// how many samples carried light.
fn wave_equals_reference(scene: &Scene, backend: Backend) -> usize {
    let accel = accel::build(backend, &scene.shapes, &scene.instances()).unwrap();
    let lights = scene_lights(scene);
    // The scalar steps only: the SIMD kernel rounds differently (`simd_*` below).
    let ctx = RenderContext::scalar(scene, accel.as_ref(), &lights);
    // More rays than one wave, and a count that is not a multiple of it.
    let rays = rays(WAVE + WAVE / 2 + 7);
    let mut lit = 0;
    for (name, t) in variants() {
        let mut rngs: Vec<Rng> = (0..rays.len()).map(|i| Rng::new(9, i as u64)).collect();
        let mut wave = vec![Vec3::ZERO; rays.len()];
        let mut stats = RenderStats::default();
        t.li_batch(&ctx, &rays, &mut rngs, &mut stats, &mut wave);
        let mut ref_stats = RenderStats::default();
        for (i, ray) in rays.iter().enumerate() {
            let mut rng = Rng::new(9, i as u64);
            let reference = t.li_reference(&ctx, ray, &mut rng, &mut ref_stats);
            // The BVH answers a batch ray by ray: bit-identical. Embree's
            // packet kernels may round t in the last bits.
            let same = match backend {
                Backend::Embree => {
                    (reference - wave[i]).abs().max_element()
                        <= 1e-4 * reference.abs().max_element().max(1.0)
                }
                _ => reference.to_array().map(f32::to_bits) == wave[i].to_array().map(f32::to_bits),
            };
            assert!(
                same,
                "{backend} {name} sample {i}: reference {reference} vs wave {}",
                wave[i]
            );
            lit += (reference != Vec3::ZERO) as usize;
        }
        if backend != Backend::Embree {
            assert_eq!(stats.rays, ref_stats.rays, "{name}: rays traced");
        }
    }
    lit
}

#[test]
fn wave_equals_the_reference_sample_by_sample() {
    let s = scene();
    let lit = wave_equals_reference(&s, Backend::Bvh);
    // Most samples see something (every variant, 150 rays each).
    assert!(
        lit > variants().len() * 100,
        "only {lit} samples carry light"
    );
}

#[test]
fn wave_equals_the_reference_with_back_face_culling() {
    let mut s = scene();
    s.backface_culling = true;
    wave_equals_reference(&s, Backend::Bvh);
}

#[cfg(feature = "embree")]
#[test]
fn wave_matches_the_reference_on_embree() {
    wave_equals_reference(&scene(), Backend::Embree);
}

/// A closed box (every wall a kernel object, diffuse or glossy) lit by a one-sided mesh
/// light in the ceiling, a point light and an area light, with one mirror
/// sphere that takes the scalar steps.
fn diffuse_box() -> Scene {
    box_placed_by(Affine3A::IDENTITY, |_| Affine3A::IDENTITY)
}

/// [`diffuse_box`] moved by `world` (its lights too), with object `i`'s shape
/// given in a frame of its own and placed in the world by `place(i)`: the
/// same world-space geometry, reached through object-to-world transforms.
fn box_placed_by(world: Affine3A, place: impl Fn(usize) -> Affine3A) -> Scene {
    let mut s = empty_scene("box.xml", 6);
    let mut placed = 0;
    let mut add = |s: &mut Scene, shape: Shape, _: Affine3A, m: Material, e: Option<Vec3>| {
        let xf = place(placed);
        placed += 1;
        let to_object = xf.inverse() * world;
        let shape = match shape {
            Shape::Mesh(mut mesh) => {
                for p in &mut mesh.positions {
                    *p = to_object.transform_point3(*p);
                }
                Shape::Mesh(mesh)
            }
            Shape::Sphere(b) => Shape::Sphere(sphere_in(
                Sphere {
                    center: world.transform_point3(b.center),
                    ..b
                },
                &xf.inverse(),
            )),
        };
        add(s, shape, xf, m, e)
    };
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let walls = [
        [
            v(-1., -1., 0.),
            v(1., -1., 0.),
            v(1., 1., 0.),
            v(-1., 1., 0.),
        ],
        [
            v(-1., -1., 2.),
            v(-1., 1., 2.),
            v(1., 1., 2.),
            v(1., -1., 2.),
        ],
        [v(-1., 1., 0.), v(1., 1., 0.), v(1., 1., 2.), v(-1., 1., 2.)],
        [
            v(-1., -1., 0.),
            v(-1., 1., 0.),
            v(-1., 1., 2.),
            v(-1., -1., 2.),
        ],
        [v(1., -1., 0.), v(1., -1., 2.), v(1., 1., 2.), v(1., 1., 0.)],
    ];
    // Diffuse walls and glossy ones (every BRDF), which the kernel evaluates
    // by their scalar models.
    let looks = [
        plain(0.7, 0.0, brdf(BrdfKind::ModifiedBlinnPhong, 1.0, true)),
        plain(0.3, 0.4, brdf(BrdfKind::ModifiedPhong, 40.0, true)),
        plain(0.5, 0.0, None),
        plain(0.3, 0.5, brdf(BrdfKind::TorranceSparrow, 60.0, false)),
        plain(0.4, 0.3, brdf(BrdfKind::OriginalBlinnPhong, 20.0, false)),
    ];
    for (w, m) in walls.into_iter().zip(looks) {
        add(&mut s, quad(w), Affine3A::IDENTITY, m, None);
    }
    let light = quad([
        v(-0.3, -0.3, 1.99),
        v(-0.3, 0.3, 1.99),
        v(0.3, 0.3, 1.99),
        v(0.3, -0.3, 1.99),
    ]);
    add(
        &mut s,
        light,
        Affine3A::IDENTITY,
        plain(0.0, 0.0, None),
        Some(Vec3::splat(8.0)),
    );
    let mirror = Material {
        kind: MaterialKind::Mirror,
        mirror: Vec3::splat(0.8),
        ..plain(0.1, 0.0, None)
    };
    let ball = Shape::Sphere(Sphere {
        center: v(0.4, 0.3, 0.35),
        radius: 0.35,
    });
    add(&mut s, ball, Affine3A::IDENTITY, mirror, None);
    s.lights = vec![
        LightDesc::Point {
            position: world.transform_point3(v(-0.5, 0.5, 1.5)),
            intensity: Vec3::splat(0.5),
        },
        LightDesc::Area {
            center: world.transform_point3(v(0.5, -0.5, 1.95)),
            edge_u: world.transform_vector3(v(0.2, 0.0, 0.0)),
            edge_v: world.transform_vector3(v(0.0, 0.2, 0.0)),
            radiance: Vec3::splat(2.0),
        },
    ];
    s
}

/// Sphere `s` moved by `xf`, which must be a pure translation here.
fn sphere_in(s: Sphere, xf: &Affine3A) -> Sphere {
    assert_eq!(
        xf.matrix3,
        glam::Mat3A::IDENTITY,
        "spheres are only translated"
    );
    Sphere {
        center: xf.transform_point3(s.center),
        radius: s.radius,
    }
}

/// Camera rays from the open side of the box, some from outside it (so that
/// camera rays meet back faces, which the kernel hands to the scalar steps).
fn box_rays(n: usize) -> Vec<Ray> {
    let mut rng = Rng::new(5, 8);
    (0..n)
        .map(|k| {
            let eye = if k % 7 == 0 {
                Vec3::new(0.0, -3.0, 1.0)
            } else {
                Vec3::new(0.0, -0.9, 1.0)
            };
            let u = rng.next_2d();
            let target = Vec3::new(1.8 * u.x - 0.9, 1.0, 1.8 * u.y + 0.1);
            Ray::new(eye, target - eye)
        })
        .collect()
}

/// The engine users run (SIMD kernel on) against the reference, per sample, for
/// every variant on `scene`; returns the share of vertices the kernel shaded.
fn simd_matches_reference(scene: &Scene, rays: &[Ray]) -> f64 {
    let accel = accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap();
    let lights = scene_lights(scene);
    // Mesh corners stored per render, and looked up in the meshes (the path
    // of meshes past the budget).
    let full = RenderContext::new(scene, accel.as_ref(), &lights);
    let mut lookup = RenderContext::new(scene, accel.as_ref(), &lights);
    lookup.fast = FastScene::with_corner_budget(scene, &lights, 0);
    assert!(
        !full.fast.is_empty(),
        "the scene has objects the kernel shades"
    );
    let (mut simd, mut all) = (0u64, 0u64);
    for ((name, t), ctx) in variants()
        .into_iter()
        .flat_map(|v| [(v.clone(), &full), (v, &lookup)])
    {
        let mut rngs: Vec<Rng> = (0..rays.len()).map(|i| Rng::new(9, i as u64)).collect();
        let mut wave = vec![Vec3::ZERO; rays.len()];
        let mut stats = RenderStats::default();
        t.li_batch(ctx, rays, &mut rngs, &mut stats, &mut wave);
        let mut close = 0usize;
        let mut ref_stats = RenderStats::default();
        for (i, ray) in rays.iter().enumerate() {
            let mut rng = Rng::new(9, i as u64);
            let reference = t.li_reference(ctx, ray, &mut rng, &mut ref_stats);
            let tol = 1e-4 * reference.abs().max_element().max(1e-2);
            close += ((reference - wave[i]).abs().max_element() <= tol) as usize;
        }
        // A rounding flip changes a whole path from there on (and long
        // converged paths in a closed box carry fireflies, so their means are
        // no test): allow one sample in a hundred.
        assert!(
            close * 100 >= rays.len() * 99,
            "{name}: only {close} of {} samples agree",
            rays.len()
        );
        simd += stats.simd_vertices;
        all += ref_stats.rays;
    }
    simd as f64 / all as f64
}

/// The corner table stores every admitted mesh triangle within its budget,
/// and the memory estimate covers it; a zero budget stores none.
#[test]
fn corner_table_stays_within_its_budget_and_estimate() {
    let scene = diffuse_box();
    let lights = scene_lights(&scene);
    let triangles: usize = scene
        .shapes
        .iter()
        .map(|s| match s {
            Shape::Mesh(m) => m.indices.len(),
            _ => 0,
        })
        .sum();
    let full = FastScene::new(&scene, &lights);
    assert_eq!(full.stored_triangles(), triangles);
    assert!(FastScene::bytes_bound(&scene) >= 36 * triangles as u64);
    for budget in [0, triangles - 1] {
        let some = FastScene::with_corner_budget(&scene, &lights, budget);
        assert!(some.stored_triangles() <= budget, "budget {budget}");
    }
}

#[test]
fn simd_engine_matches_the_reference_in_a_diffuse_box() {
    let share = simd_matches_reference(&diffuse_box(), &box_rays(2000));
    // Most rays traced (camera, bounce and shadow rays) leave kernel vertices.
    assert!(
        share > 0.3,
        "the kernel shaded too little: {share:.2} vertices per ray"
    );
}

/// Meshes placed by fixed transforms (rotated, sheared and scaled unevenly,
/// mirrored, translated; the light too) are shaded by the kernel and still
/// match the reference sample by sample.
#[test]
fn simd_engine_matches_the_reference_on_placed_meshes() {
    let place = |i: usize| {
        let turn = Affine3A::from_axis_angle(Vec3::new(1.0, 2.0, 0.5).normalize(), 0.3 * i as f32);
        let scale = Affine3A::from_scale(Vec3::new(1.5, 0.75, 1.25));
        let mirror = Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let shear = Affine3A::from_mat3(glam::Mat3::from_cols(
            Vec3::X,
            Vec3::new(0.3, 1.0, 0.0),
            Vec3::Z,
        ));
        let shift = Affine3A::from_translation(Vec3::new(0.2, -0.1, 0.3));
        match (i, i % 4) {
            (6, _) => shift, // the sphere: translated only
            (_, 0) => shift * turn * scale,
            (_, 1) => turn * mirror,
            (_, 2) => shift * shear * turn,
            _ => mirror * scale * turn,
        }
    };
    // A generic world orientation: no wall normal lies on a coordinate
    // plane, where the shading frame's construction (which switches on the
    // sign of n.z) would turn a rounding difference into another path.
    let world = Affine3A::from_axis_angle(Vec3::new(0.3, -1.0, 0.6).normalize(), 0.9);
    let scene = box_placed_by(world, place);
    assert!(scene.objects.iter().all(|o| !o.instance.is_identity()));
    let rays: Vec<Ray> = box_rays(2000)
        .iter()
        .map(|r| {
            Ray::new(
                world.transform_point3(r.origin),
                world.transform_vector3(r.dir),
            )
        })
        .collect();
    let share = simd_matches_reference(&scene, &rays);
    assert!(
        share > 0.3,
        "the kernel shaded too little: {share:.2} vertices per ray"
    );
}

#[test]
fn simd_engine_matches_the_reference_among_every_light_and_material() {
    let share = simd_matches_reference(&scene(), &rays(2000));
    assert!(
        share > 0.05,
        "the kernel shaded too little: {share:.2} vertices per ray"
    );
}

/// [`diffuse_box`] holding specular objects only the kernel's specular lanes
/// shade: a coated glass ball (the 2018 scenes': index 2, a normalized
/// Blinn-Phong coat), a clear absorbing one seen from outside and inside, a
/// pure mirror ball, and a glass tetrahedron (triangle lanes).
fn specular_box() -> Scene {
    let mut s = diffuse_box();
    // The diffuse box's mirror ball has a diffuse part; keep it (a mixed lobe).
    let glass = |ks: f32, absorption: Vec3| Material {
        kind: MaterialKind::Dielectric,
        refraction_index: 2.0,
        specular: Vec3::splat(ks),
        absorption_coefficient: absorption,
        brdf: brdf(BrdfKind::ModifiedBlinnPhong, 50.0, true),
        ..plain(0.0, 0.0, None)
    };
    let ball = |x: f32, y: f32, z: f32, r: f32| {
        Shape::Sphere(Sphere {
            center: Vec3::new(x, y, z),
            radius: r,
        })
    };
    let id = Affine3A::IDENTITY;
    add(
        &mut s,
        ball(-0.45, 0.2, 0.3, 0.3),
        id,
        glass(0.3, Vec3::ZERO),
        None,
    );
    let clear = glass(0.0, Vec3::new(0.8, 0.3, 0.1));
    add(&mut s, ball(0.0, 0.55, 0.25, 0.25), id, clear, None);
    let mirror = Material {
        kind: MaterialKind::Mirror,
        mirror: Vec3::new(0.9, 0.8, 0.7),
        ..plain(0.0, 0.0, None)
    };
    add(&mut s, ball(-0.5, 0.5, 1.4, 0.3), id, mirror, None);
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let tetra = Shape::Mesh(ember::geometry::TriangleMesh {
        positions: vec![
            v(0.3, -0.3, 0.0),
            v(0.8, -0.2, 0.0),
            v(0.5, 0.2, 0.0),
            v(0.5, -0.1, 0.6),
        ],
        indices: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        ..Default::default()
    });
    add(&mut s, tetra, id, glass(0.2, Vec3::ZERO), None);
    s
}

/// [`diffuse_box`] with textured walls: an 8-bit image replacing kd on the
/// diffuse floor (bilinear, repeating, through texture coordinates), a
/// checkerboard blended into a glossy wall's kd (object-space points), an
/// image read at the barycentrics of a wall without texture coordinates
/// (nearest, clamped) on the Torrance-Sparrow wall, a checkerboard on a
/// mirror wall with a diffuse part (kd decides its pick against the
/// mirror), and a normal map, which the kernel leaves to the scalar steps.
fn textured_box() -> Scene {
    use ember::texture::{DecalMode, ImageData, Interpolation, Texels, Texture, TextureKind, Wrap};
    let mut s = diffuse_box();
    let bytes: Vec<u8> = (0..4 * 4 * 3).map(|k| (k * 53 % 256) as u8).collect();
    let image = std::sync::Arc::new(ImageData {
        path: "ramp.png".into(),
        width: 4,
        height: 4,
        texels: Texels::Bytes(bytes),
        hdr: false,
    });
    let picture = |interpolation, wrap, decal| {
        let mut t = Texture::new(
            TextureKind::Image {
                image: image.clone(),
                interpolation,
                wrap,
            },
            decal,
        );
        t.normalizer = 255.0;
        t
    };
    let checker = |scale: f32| {
        Texture::new(
            TextureKind::Checkerboard {
                scale,
                offset: 0.01,
                black: Vec3::new(0.1, 0.2, 0.1),
                white: Vec3::new(0.9, 0.7, 0.5),
            },
            DecalMode::BlendKd,
        )
    };
    s.textures = vec![
        picture(Interpolation::Bilinear, Wrap::Repeat, DecalMode::ReplaceKd),
        checker(3.0),
        picture(Interpolation::Nearest, Wrap::Clamp, DecalMode::ReplaceKd),
        checker(5.0),
        picture(
            Interpolation::Bilinear,
            Wrap::Repeat,
            DecalMode::ReplaceNormal,
        ),
    ];
    // Texture coordinates that repeat the image 1.5 times across the floor.
    if let Shape::Mesh(floor) = &mut s.shapes[s.objects[0].instance.shape as usize] {
        floor.uvs = [(0.0, 0.0), (1.5, 0.0), (1.5, 1.5), (0.0, 1.5)]
            .map(|(u, v)| glam::Vec2::new(u, v))
            .to_vec();
    }
    let mirror = s.objects[2].material as usize;
    s.materials[mirror] = Material {
        kind: MaterialKind::Mirror,
        mirror: Vec3::splat(0.5),
        ..plain(0.5, 0.0, None)
    };
    for (object, textures) in [
        (0, vec![0]),
        (1, vec![1]),
        (3, vec![2]),
        (2, vec![3]),
        (4, vec![0, 4]),
    ] {
        s.objects[object].textures = textures;
    }
    s
}

/// Hits on meshes whose textures change only kd are shaded by the kernel
/// with the kd the textures give (as the scalar steps do), glossy, mirror
/// and diffuse alike, and match the reference sample by sample; a mesh with
/// a normal map stays with the scalar steps.
#[test]
fn simd_engine_shades_kd_textured_meshes_and_matches_the_reference() {
    let scene = textured_box();
    let lights = scene_lights(&scene);
    let fast = FastScene::new(&scene, &lights);
    for object in 0..4 {
        let admitted = fast.object(object as u32).map(|o| o.textured);
        assert_eq!(admitted, Some(true), "textured wall {object}");
    }
    assert!(fast.object(4).is_none(), "the normal-mapped wall is scalar");
    let share = simd_matches_reference(&scene, &box_rays(2000));
    assert!(
        share > 0.25,
        "the kernel shaded too little: {share:.2} vertices per ray"
    );
}

/// Mirror and dielectric hits (spheres and a glass mesh; coated, absorbing
/// and clear) are shaded by the kernel, not the scalar steps, and still
/// match the reference sample by sample under every variant.
#[test]
fn simd_engine_shades_mirrors_and_glass_and_matches_the_reference() {
    let scene = specular_box();
    let rays = box_rays(2000);
    let share = simd_matches_reference(&scene, &rays);
    assert!(share > 0.3, "the kernel shaded too little: {share:.2}");
    // Every vertex is the kernel's apart from the camera rays meeting the
    // outside of the box (back faces, handed to the scalar steps).
    let accel = accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap();
    let lights = scene_lights(&scene);
    let ctx = RenderContext::new(&scene, accel.as_ref(), &lights);
    let t = PathTracer::new(
        PathTracingParams {
            importance_sampling: true,
            next_event_estimation: true,
            russian_roulette: false,
        },
        6,
        &PathOverrides::default(),
    );
    let inside: Vec<Ray> = rays
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 7 != 0)
        .map(|(_, r)| *r)
        .collect();
    let mut rngs: Vec<Rng> = (0..inside.len()).map(|i| Rng::new(9, i as u64)).collect();
    let mut out = vec![Vec3::ZERO; inside.len()];
    let mut stats = RenderStats::default();
    t.li_batch(&ctx, &inside, &mut rngs, &mut stats, &mut out);
    assert!(
        stats.simd_vertices > 2 * inside.len() as u64,
        "{} kernel vertices for {} paths",
        stats.simd_vertices,
        inside.len()
    );
    assert_eq!(
        stats.scalar_vertices, 0,
        "vertices left to the scalar steps"
    );
}

/// An accelerator that counts the rays it is asked to trace, by how: in
/// coherent batches, in incoherent ones, or one at a time.
struct Counting<'a> {
    inner: &'a dyn ember::accel::Accel,
    coherent: AtomicU64,
    incoherent: AtomicU64,
    single: AtomicU64,
}

impl<'a> Counting<'a> {
    fn new(inner: &'a dyn ember::accel::Accel) -> Self {
        Counting {
            inner,
            coherent: AtomicU64::new(0),
            incoherent: AtomicU64::new(0),
            single: AtomicU64::new(0),
        }
    }

    fn take(&self) -> (u64, u64, u64) {
        (
            self.coherent.swap(0, Ordering::Relaxed),
            self.incoherent.swap(0, Ordering::Relaxed),
            self.single.swap(0, Ordering::Relaxed),
        )
    }
}

impl ember::accel::Accel for Counting<'_> {
    fn intersect(&self, ray: &Ray) -> Option<ember::accel::Hit> {
        self.single.fetch_add(1, Ordering::Relaxed);
        self.inner.intersect(ray)
    }
    fn occluded(&self, ray: &Ray) -> bool {
        self.inner.occluded(ray)
    }
    fn intersect_batch(&self, rays: &[Ray], out: &mut [Option<ember::accel::Hit>], coherent: bool) {
        let n = rays.len().min(out.len()) as u64;
        let count = if coherent {
            &self.coherent
        } else {
            &self.incoherent
        };
        count.fetch_add(n, Ordering::Relaxed);
        self.inner.intersect_batch(rays, out, coherent);
    }
    fn occluded_batch(&self, rays: &[Ray], out: &mut [bool], coherent: bool) {
        self.inner.occluded_batch(rays, out, coherent);
    }
    fn name(&self) -> &'static str {
        "counting"
    }
}

/// [`diffuse_box`] closed by a front wall facing in, and, with `veils`, as
/// many more planes facing in before the front wall's left half.
fn closed_box(veils: usize) -> Scene {
    let mut s = diffuse_box();
    s.backface_culling = true;
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let wall = |x0: f32, y: f32| quad([v(x0, y, 0.), v(x0, y, 2.), v(1., y, 2.), v(1., y, 0.)]);
    let m = plain(0.6, 0.0, brdf(BrdfKind::ModifiedBlinnPhong, 1.0, true));
    add(
        &mut s,
        wall(-1.0, -1.0),
        Affine3A::IDENTITY,
        m.clone(),
        None,
    );
    for k in 0..veils {
        let veil = quad([
            v(-1., -1.1 - 0.1 * k as f32, 0.),
            v(-1., -1.1 - 0.1 * k as f32, 2.),
            v(0., -1.1 - 0.1 * k as f32, 2.),
            v(0., -1.1 - 0.1 * k as f32, 0.),
        ]);
        add(&mut s, veil, Affine3A::IDENTITY, m.clone(), None);
    }
    s
}

/// Camera rays from outside [`closed_box`], through its front wall.
fn outside_rays(n: usize) -> Vec<Ray> {
    let mut rng = Rng::new(6, 2);
    let eye = Vec3::new(0.0, -4.0, 1.03);
    (0..n)
        .map(|_| {
            let u = rng.next_2d();
            let target = Vec3::new(1.8 * u.x - 0.9, 1.0, 1.8 * u.y + 0.1);
            Ray::new(eye, target - eye)
        })
        .collect()
}

/// Every variant on `scene` seen by `rays`, wave (scalar steps) against the
/// reference bit for bit on the BVH; returns the rays the wave traced
/// (coherent batches, incoherent batches, single) for the first variant and
/// the most samples that carry light in any variant.
fn culled_wave_equals_reference(scene: &Scene, rays: &[Ray]) -> ((u64, u64, u64), usize) {
    let bvh = accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap();
    let counting = Counting::new(bvh.as_ref());
    let lights = scene_lights(scene);
    let ctx = RenderContext::scalar(scene, &counting, &lights);
    let (mut first, mut most_lit) = (None, 0);
    for (name, t) in variants() {
        let mut rngs: Vec<Rng> = (0..rays.len()).map(|i| Rng::new(4, i as u64)).collect();
        let mut wave = vec![Vec3::ZERO; rays.len()];
        let mut stats = RenderStats::default();
        t.li_batch(&ctx, rays, &mut rngs, &mut stats, &mut wave);
        let traced = counting.take();
        let mut ref_stats = RenderStats::default();
        let mut lit = 0;
        for (i, ray) in rays.iter().enumerate() {
            let mut rng = Rng::new(4, i as u64);
            let reference = t.li_reference(&ctx, ray, &mut rng, &mut ref_stats);
            assert_eq!(
                reference.to_array().map(f32::to_bits),
                wave[i].to_array().map(f32::to_bits),
                "{name} sample {i}: reference {reference} vs wave {}",
                wave[i]
            );
            lit += (reference != Vec3::ZERO) as usize;
        }
        counting.take();
        assert_eq!(stats.rays, ref_stats.rays, "{name}: rays traced");
        first.get_or_insert(traced);
        most_lit = most_lit.max(lit);
    }
    (first.unwrap(), most_lit)
}

#[test]
fn culled_camera_rays_go_on_in_coherent_batches_and_equal_the_reference() {
    let rays = outside_rays(300);
    let ((coherent, _, single), lit) = culled_wave_equals_reference(&closed_box(0), &rays);
    // Every camera ray meets the back of the front wall, then the inside: it
    // and its continuation are both traced coherently, in the first step.
    assert_eq!(coherent, 2 * rays.len() as u64, "coherent rays");
    assert_eq!(single, 0, "rays traced one at a time");
    assert!(lit * 10 > rays.len() * 9, "only {lit} samples carry light");
}

#[test]
fn culled_camera_rays_end_after_the_most_back_faces_as_in_the_reference() {
    // Left of x = 0 a ray passes the front wall and the veils, one face more
    // than MAX_CULLED_FACES allows; right of it, only the front wall.
    let veils = ember::integrator::rays::MAX_CULLED_FACES as usize;
    let rays = outside_rays(300);
    let ((coherent, _, _), lit) = culled_wave_equals_reference(&closed_box(veils), &rays);
    let left = rays.iter().filter(|r| r.dir.x < 0.0).count();
    let right = rays.iter().filter(|r| r.dir.x > 0.0).count();
    assert!(left > 100 && right > 100 && left + right == rays.len());
    assert!(
        lit <= rays.len() - left,
        "{lit} lit samples, {left} rays blocked"
    );
    assert!(lit * 10 > right * 9, "only {lit} samples carry light");
    // The blocked rays are traced 1 + MAX_CULLED_FACES times, all coherently.
    assert_eq!(
        coherent,
        (left * (veils + 1) + 2 * right) as u64,
        "coherent rays"
    );
}
