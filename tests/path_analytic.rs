//! Analytic checks of the path tracer on hand-built scenes (no loader needed):
//! a closed emitting diffuse sphere (Le / (1 − ρ), and the truncated sums that
//! define the depth semantics), a white furnace, and agreement of all sampling
//! variants on scenes with a mesh light and an ellipsoid light.

mod common;

use common::hand_built::{add, empty_scene, quad};
use ember::accel::{self, Backend};
use ember::bsdf::{BrdfKind, BrdfParams, SamplingStrategy};
use ember::geometry::{Ray, Shape, Sphere};
use ember::integrator::path::{PathOverrides, PathTracer, Roulette};
use ember::integrator::{Integrator, PathTracingParams, RenderContext, RenderStats};
use ember::light::{EnvMapping, LightDesc};
use ember::material::Material;
use ember::math::{Rng, warp};
use ember::render::scene_lights as build_lights;
use ember::scene::Scene;
use ember::texture::ImageData;
use glam::{Affine3A, Vec3};
use std::sync::Arc;

fn lambert(albedo: Vec3) -> Material {
    Material {
        diffuse: albedo,
        brdf: Some(BrdfParams {
            kind: BrdfKind::ModifiedPhong,
            exponent: 1.0,
            normalized: true,
            kd_fresnel: false,
            refractive_index: None,
        }),
        ..Default::default()
    }
}

fn glossy(kd: Vec3, ks: Vec3, exponent: f32) -> Material {
    Material {
        diffuse: kd,
        specular: ks,
        brdf: Some(BrdfParams {
            kind: BrdfKind::ModifiedBlinnPhong,
            exponent,
            normalized: true,
            kd_fresnel: false,
            refractive_index: None,
        }),
        ..Default::default()
    }
}

/// Mean and standard error of `n` path samples along rays from `ray_of`.
fn estimate(
    scene: &Scene,
    tracer: &PathTracer,
    n: usize,
    seed: u64,
    mut ray_of: impl FnMut(&mut Rng) -> Ray,
) -> (Vec3, Vec3) {
    let accel = accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap();
    let lights = build_lights(scene);
    let ctx = RenderContext::new(scene, accel.as_ref(), &lights);
    let mut rng = Rng::new(seed, 17);
    let mut stats = RenderStats::default();
    let (mut s, mut s2) = (Vec3::ZERO, Vec3::ZERO);
    for _ in 0..n {
        let ray = ray_of(&mut rng);
        // The engine renders run (the wave), one ray at a time.
        let mut l = Vec3::ZERO;
        tracer.li_batch(
            &ctx,
            std::slice::from_ref(&ray),
            std::slice::from_mut(&mut rng),
            &mut stats,
            std::slice::from_mut(&mut l),
        );
        s += l;
        s2 += l * l;
    }
    assert_eq!(stats.nonfinite_samples, 0);
    let mean = s / n as f32;
    let var = (s2 / n as f32 - mean * mean).max(Vec3::ZERO);
    (mean, (var / n as f32).powf(0.5))
}

fn tracer(is: bool, nee: bool, rr: bool, depth: u32, ov: PathOverrides) -> PathTracer {
    let p = PathTracingParams {
        importance_sampling: is,
        next_event_estimation: nee,
        russian_roulette: rr,
    };
    PathTracer::new(p, depth, &ov)
}

fn assert_close(what: &str, got: (Vec3, Vec3), expect: Vec3, rel: f32) {
    let (m, se) = got;
    for c in 0..3 {
        let tol = (4.0 * se[c]).max(1e-6) + rel * expect[c];
        assert!(
            (m[c] - expect[c]).abs() <= tol,
            "{what}: channel {c}: {} vs {} (± {})",
            m[c],
            expect[c],
            se[c]
        );
    }
}

fn closed_sphere(rho: f32, le: Vec3) -> Scene {
    let mut s = empty_scene("analytic.xml", 3);
    add(
        &mut s,
        Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        }),
        Affine3A::from_translation(Vec3::new(0.3, -0.2, 0.1)),
        lambert(Vec3::splat(rho)),
        Some(le),
    );
    s
}

fn from_inside(rng: &mut Rng) -> Ray {
    Ray::new(
        Vec3::new(0.3, -0.2, 0.1) + 0.3 * warp::uniform_sphere(rng.next_2d()) * rng.next_f32(),
        warp::uniform_sphere(rng.next_2d()),
    )
}

#[test]
fn closed_sphere_converges_to_le_over_one_minus_rho() {
    let rho = 0.5;
    let le = Vec3::new(1.0, 0.5, 0.25);
    let scene = closed_sphere(rho, le);
    let expect = le / (1.0 - rho);
    for (is, nee) in [(false, false), (true, false), (false, true), (true, true)] {
        let t = tracer(is, nee, false, 3, PathOverrides::converged());
        let got = estimate(&scene, &t, 40_000, 1, from_inside);
        assert_close(&format!("is={is} nee={nee}"), got, expect, 0.01);
    }
    // Unbiased Russian roulette alone does not cut paths either.
    let unbiased = PathOverrides {
        roulette: Some(Roulette::Unbiased),
        ..Default::default()
    };
    let t = tracer(false, false, true, 3, unbiased);
    assert_close(
        "rr",
        estimate(&scene, &t, 40_000, 2, from_inside),
        expect,
        0.01,
    );
}

/// The course's roulette (what `RussianRoulette` cameras get): the emission seen
/// at vertex j ≥ 1 counts `(2 − q_j)` times on average, `q_j` the mean of the
/// potential `Π ρ·cos θ` over the j bounces, whose expectation is `(2ρ/3)^j` under
/// uniform and cosine sampling alike (E[2c²] for uniform c, E[c] for c ∝ 2c).
/// So `L = Le · (1 + Σ ρ^j (2 − (2ρ/3)^j)) = Le · (1 + 2ρ/(1 − ρ) − a/(1 − a))`,
/// `a = 2ρ²/3`: 2.8 Le for ρ = ½, against the unbiased 2 Le.
#[test]
fn closed_sphere_course_roulette_has_its_analytic_bias() {
    let rho = 0.5f32;
    let le = Vec3::new(1.0, 0.5, 0.25);
    let scene = closed_sphere(rho, le);
    let a = 2.0 * rho * rho / 3.0;
    let expect = le * (1.0 + 2.0 * rho / (1.0 - rho) - a / (1.0 - a));
    for is in [false, true] {
        let t = tracer(is, false, true, 3, PathOverrides::default());
        assert_eq!(t.roulette, Roulette::Course);
        let got = estimate(&scene, &t, 40_000, 5, from_inside);
        assert_close(&format!("course rr is={is}"), got, expect, 0.01);
    }
}

/// Truncation: without NEE a path counts emission at vertices 0..=D; with NEE the
/// last vertex also gathers direct light, adding one more bounce.
#[test]
fn closed_sphere_truncated_sums_match_the_depth_semantics() {
    let rho = 0.6f32;
    let le = Vec3::ONE;
    let scene = closed_sphere(rho, le);
    let sum = |k: i32| (0..=k).map(|i| rho.powi(i)).sum::<f32>();
    for depth in [0u32, 1, 3] {
        let ov = PathOverrides {
            max_depth: Some(depth),
            ..Default::default()
        };
        let plain = tracer(true, false, false, depth, ov);
        let got = estimate(&scene, &plain, 40_000, 3, from_inside);
        assert_close(
            &format!("plain D={depth}"),
            got,
            le * sum(depth as i32),
            0.01,
        );
        let nee = tracer(true, true, false, depth, ov);
        let got = estimate(&scene, &nee, 40_000, 4, from_inside);
        assert_close(
            &format!("nee D={depth}"),
            got,
            le * sum(depth as i32 + 1),
            0.01,
        );
    }
}

fn constant_env(value: Vec3) -> LightDesc {
    LightDesc::Environment {
        image: Arc::new(ImageData {
            path: "constant.hdr".into(),
            width: 8,
            height: 4,
            texels: vec![value; 32].into(),
            hdr: true,
        }),
        mapping: EnvMapping::LatLong,
        scale: 1.0,
    }
}

#[test]
fn white_furnace_returns_the_environment() {
    // Two albedo-1 spheres that see each other, in a constant environment.
    let env = Vec3::new(0.8, 1.0, 1.2);
    let mut scene = empty_scene("analytic.xml", 5);
    scene.lights.push(constant_env(env));
    add(
        &mut scene,
        Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        }),
        Affine3A::IDENTITY,
        lambert(Vec3::ONE),
        None,
    );
    add(
        &mut scene,
        Shape::Sphere(Sphere {
            center: Vec3::new(2.5, 0.0, 0.0),
            radius: 0.7,
        }),
        Affine3A::IDENTITY,
        lambert(Vec3::ONE),
        None,
    );
    let towards = |rng: &mut Rng| {
        let o = Vec3::new(1.0, 0.5, 6.0);
        let target = Vec3::new(rng.next_f32() * 3.5 - 1.0, rng.next_f32() * 2.0 - 1.0, 0.0);
        Ray::new(o, (target - o).normalize())
    };
    for (is, nee) in [(false, false), (true, false), (false, true), (true, true)] {
        let t = tracer(is, nee, false, 5, PathOverrides::converged());
        let got = estimate(&scene, &t, 20_000, 5, towards);
        assert_close(&format!("furnace is={is} nee={nee}"), got, env, 0.005);
    }
}

/// The Lambertian floor [−3, 3]² at z = 0, facing up.
fn add_floor(s: &mut Scene, albedo: Vec3) {
    let corners = [(-3.0, -3.0), (3.0, -3.0), (3.0, 3.0), (-3.0, 3.0)];
    let floor = quad(corners.map(|(x, y)| Vec3::new(x, y, 0.0)));
    add(s, floor, Affine3A::IDENTITY, lambert(albedo), None);
}

/// A floor, a glossy sphere and a one-sided quad light facing down.
fn mesh_light_scene() -> Scene {
    let mut s = empty_scene("analytic.xml", 3);
    add_floor(&mut s, Vec3::new(0.7, 0.6, 0.5));
    add(
        &mut s,
        Shape::Sphere(Sphere {
            center: Vec3::new(0.5, 0.3, 0.6),
            radius: 0.6,
        }),
        Affine3A::IDENTITY,
        glossy(Vec3::splat(0.3), Vec3::splat(0.5), 40.0),
        None,
    );
    // Winding (p1 − p0) × (p2 − p0) points down (−z): the light faces the floor.
    add(
        &mut s,
        quad([
            Vec3::new(-0.5, -0.5, 2.0),
            Vec3::new(-0.5, 0.5, 2.0),
            Vec3::new(0.5, 0.5, 2.0),
            Vec3::new(0.5, -0.5, 2.0),
        ]),
        Affine3A::IDENTITY,
        lambert(Vec3::ZERO),
        Some(Vec3::splat(5.0)),
    );
    s
}

/// The same floor and sphere lit by an ellipsoid light (a sphere scaled 3 × 0.5 × 1).
fn ellipsoid_light_scene() -> Scene {
    let mut s = mesh_light_scene();
    s.objects.pop();
    add(
        &mut s,
        Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 0.3,
        }),
        Affine3A::from_translation(Vec3::new(-0.4, 0.0, 2.0))
            * Affine3A::from_scale(Vec3::new(3.0, 0.5, 1.0)),
        lambert(Vec3::ZERO),
        Some(Vec3::splat(8.0)),
    );
    s
}

fn down_rays(rng: &mut Rng) -> Ray {
    let o = Vec3::new(0.0, -4.0, 3.0);
    let target = Vec3::new(rng.next_f32() * 3.0 - 1.5, rng.next_f32() * 3.0 - 1.5, 0.0);
    Ray::new(o, (target - o).normalize())
}

fn variants_agree(scene: &Scene, truncated: Option<u32>) {
    let ov = |sampling| PathOverrides {
        max_depth: truncated.or(Some(u32::MAX)),
        rr: Some(truncated.is_none()),
        sampling,
        ..Default::default()
    };
    let reference = estimate(
        scene,
        &tracer(true, true, false, 3, ov(None)),
        100_000,
        10,
        down_rays,
    );
    for (nee, sampling) in [
        (false, Some(SamplingStrategy::Uniform)),
        (false, Some(SamplingStrategy::Cosine)),
        (false, None),
        (true, Some(SamplingStrategy::Uniform)),
        (true, Some(SamplingStrategy::Cosine)),
    ] {
        if truncated.is_some() && !nee {
            continue; // truncated NEE and non-NEE estimate different sums
        }
        let got = estimate(
            scene,
            &tracer(true, nee, false, 3, ov(sampling)),
            100_000,
            11,
            down_rays,
        );
        let se = (got.1 * got.1 + reference.1 * reference.1).powf(0.5);
        for c in 0..3 {
            assert!(
                (got.0[c] - reference.0[c]).abs() <= 4.5 * se[c] + 1e-3 * reference.0[c],
                "nee={nee} {sampling:?} channel {c}: {} vs {} (± {})",
                got.0[c],
                reference.0[c],
                se[c]
            );
        }
    }
}

#[test]
fn sampling_variants_agree_with_a_mesh_light() {
    variants_agree(&mesh_light_scene(), None);
    variants_agree(&mesh_light_scene(), Some(3));
}

#[test]
fn sampling_variants_agree_with_an_ellipsoid_light() {
    variants_agree(&ellipsoid_light_scene(), None);
}

/// Tracing paths as one wave (packets, deferred shadow rays) gives every path
/// exactly the value it has when traced alone with the same stream, for every
/// variant, on both backends.
#[test]
fn batched_paths_equal_single_paths() {
    let scene = mesh_light_scene();
    let mut backends = vec![Backend::Bvh];
    if cfg!(feature = "embree") {
        backends.push(Backend::Embree);
    }
    for backend in backends {
        let accel = accel::build(backend, &scene.shapes, &scene.instances()).unwrap();
        let lights = build_lights(&scene);
        // The scalar steps only: the SIMD kernel's rounding is held to the
        // reference in `tests/path_wave.rs`.
        let ctx = RenderContext::scalar(&scene, accel.as_ref(), &lights);
        for (is, nee, rr) in [
            (false, false, false),
            (true, true, false),
            (true, true, true),
        ] {
            let t = tracer(is, nee, rr, 4, PathOverrides::default());
            let mut rng = Rng::new(3, 4);
            // More rays than one wave, and a count that is not a multiple of it.
            let rays: Vec<Ray> = (0..150).map(|_| down_rays(&mut rng)).collect();
            let mut batch_rngs: Vec<Rng> = (0..rays.len()).map(|i| Rng::new(9, i as u64)).collect();
            let mut batched = vec![Vec3::ZERO; rays.len()];
            let mut stats = RenderStats::default();
            t.li_batch(&ctx, &rays, &mut batch_rngs, &mut stats, &mut batched);
            let mut nonzero = 0;
            for (i, ray) in rays.iter().enumerate() {
                let mut rng = Rng::new(9, i as u64);
                let single = t.li(&ctx, ray, &mut rng, &mut stats);
                // The BVH answers a batch ray by ray: bit-identical. Embree's
                // packet kernels may round t in the last bits, which can move a
                // path's vertices by as much.
                let same = match backend {
                    Backend::Embree => {
                        (single - batched[i]).abs().max_element()
                            <= 1e-4 * single.max_element().max(1.0)
                    }
                    _ => single == batched[i],
                };
                assert!(
                    same,
                    "{backend} path {i} (is {is} nee {nee} rr {rr}): {single} vs {}",
                    batched[i]
                );
                nonzero += (single != Vec3::ZERO) as usize;
            }
            // Without NEE few paths find the light; with it most do.
            let expected = if nee { 100 } else { 1 };
            assert!(
                nonzero >= expected,
                "{backend}: only {nonzero} paths carry light"
            );
        }
    }
}

/// An `AreaLight` is not scene geometry, so BSDF sampling never finds it: the
/// path tracer's light sample must then carry full weight (no MIS), and NEE
/// with one bounce must give exactly the classic tracer's direct light.
#[test]
fn area_lights_get_full_weight_in_next_event_estimation() {
    use ember::integrator::whitted::Whitted;
    let mut s = empty_scene("analytic.xml", 1);
    add_floor(&mut s, Vec3::splat(0.5));
    // A large light close to the floor: BSDF sampling would find much of it.
    s.lights.push(LightDesc::Area {
        center: Vec3::new(0.0, 0.0, 1.0),
        edge_u: Vec3::new(3.0, 0.0, 0.0),
        edge_v: Vec3::new(0.0, 3.0, 0.0),
        radiance: Vec3::splat(2.0),
    });
    let accel = accel::build(Backend::Bvh, &s.shapes, &s.instances()).unwrap();
    let lights = build_lights(&s);
    let ctx = RenderContext::new(&s, accel.as_ref(), &lights);
    let n = 40_000;
    let mut rng = Rng::new(4, 4);
    let mut stats = RenderStats::default();
    let whitted = Whitted::new(None);
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let l = whitted
            .li(&ctx, &down_rays(&mut rng), &mut rng, &mut stats)
            .x as f64;
        sum += l;
        sum2 += l * l;
    }
    let classic = sum / n as f64;
    let se = ((sum2 / n as f64 - classic * classic).max(0.0) / n as f64).sqrt();
    let t = tracer(true, true, false, 1, PathOverrides::default());
    let (pt, pt_se) = estimate(&s, &t, n, 5, down_rays);
    let tol = 4.0 * (se + pt_se.x as f64) + 0.01 * classic;
    assert!(classic > 0.05, "the floor is lit: {classic}");
    assert!(
        (pt.x as f64 - classic).abs() <= tol,
        "path tracer {} vs classic direct light {classic} (± {tol})",
        pt.x
    );
}
