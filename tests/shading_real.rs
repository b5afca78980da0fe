//! Shading on real course scenes: camera rays through a grid of pixels, every hit
//! shaded with `surface_at`, and the result checked for the invariants integrators
//! rely on (unit normals on the right side, finite BSDF values and samples, weights
//! that are eval/pdf). Skips cleanly when ../shared/scenes is absent.

use ember::accel::{self, Backend};
use ember::bsdf::SamplingStrategy;
use ember::camera::{Camera, CameraSample};
use ember::integrator::surface::surface_at;
use ember::math::{Rng, is_finite3};
use ember::scene::{LoadOptions, load};
use glam::Vec2;

mod common;
use common::shared::{scene_in, scenes_root as scenes_dir};

/// Scenes that exercise textures (all decal modes, bump and normal maps, Perlin,
/// checkerboards), BRDFs, mirrors, conductors, dielectrics and roughness.
const SCENES: &[&str] = &[
    "course-2022/hw4/inputs/bump_mapping_transformed.xml",
    "course-2022/hw4/inputs/brickwall_with_normalmap.xml",
    "course-2022/hw4/inputs/cube_perlin_bump.xml",
    "course-2022/hw4/inputs/wood_box_all.xml",
    "course-2022/hw3/inputs/metal_glass_plates.xml",
    "course-2019/hw4/perlin_types_bump.xml",
    "course-2019/hw5/brdf_torrancesparrow.xml",
    "course-2019/hw6/pathTracing/cornellbox_jaroslav_path_glass.xml",
];

#[test]
fn real_scene_hits_shade_to_finite_consistent_values() {
    let Some(dir) = scenes_dir() else { return };
    let mut hits = 0usize;
    for rel in SCENES {
        let Some(path) = scene_in(&dir, rel) else {
            continue;
        };
        let scene = load(&path, &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{rel}: {e}"))
            .scene;
        let accel = accel::build(Backend::Bvh, &scene.shapes, &scene.instances())
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        let Some(desc) = scene.cameras.first() else {
            continue;
        };
        let camera = Camera::new(desc).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let mut rng = Rng::new(7, 1);
        let n = 24;
        for j in 0..n {
            for i in 0..n {
                let px = (i * camera.width) / n;
                let py = (j * camera.height) / n;
                let sample = CameraSample {
                    film: Vec2::splat(0.5),
                    lens: Vec2::splat(0.5),
                    time: 0.5,
                };
                let ray = camera.generate_ray(px, py, &sample);
                let Some(hit) = accel.intersect(&ray) else {
                    continue;
                };
                hits += 1;
                let surf = surface_at(&scene, &ray, &hit);
                let si = &surf.si;
                let at = format!("{rel} pixel ({px}, {py})");
                for v in [si.p, si.ng, si.ns, si.wo, si.dpdu, si.dpdv] {
                    assert!(is_finite3(v), "{at}: {si:?}");
                }
                assert!((si.ng.length() - 1.0).abs() < 1e-3, "{at}");
                assert!((si.ns.length() - 1.0).abs() < 1e-3, "{at}");
                assert!(si.ng.dot(si.wo) >= -1e-4, "{at}: ng faces away from wo");
                assert!(si.ns.dot(si.ng) > 0.0, "{at}: ns below ng");
                assert!(is_finite3(surf.bsdf.kd) && is_finite3(surf.bsdf.ks), "{at}");
                for strategy in [
                    SamplingStrategy::Uniform,
                    SamplingStrategy::Cosine,
                    SamplingStrategy::Brdf,
                ] {
                    let Some(s) = surf
                        .bsdf
                        .sample(si.wo, rng.next_f32(), rng.next_2d(), strategy)
                    else {
                        continue;
                    };
                    assert!(
                        is_finite3(s.weight) && s.pdf.is_finite() && s.pdf > 0.0,
                        "{at}"
                    );
                    assert!((s.wi.length() - 1.0).abs() < 1e-3, "{at}");
                    if !s.delta {
                        let f = surf.bsdf.eval_cos(si.wo, s.wi);
                        let pdf = surf.bsdf.pdf(si.wo, s.wi, strategy);
                        let expect = f / pdf;
                        assert!(
                            (expect - s.weight).abs().max_element()
                                <= 2e-3 * expect.max_element() + 1e-5,
                            "{at}: weight {} vs f/pdf {expect}",
                            s.weight
                        );
                    }
                }
                for b in surf.bsdf.specular_branches(si.wo, rng.next_2d()) {
                    assert!(is_finite3(b.wi) && is_finite3(b.weight), "{at}");
                    assert!(b.weight.min_element() >= 0.0, "{at}");
                    assert_eq!(b.wi.dot(si.ng) < 0.0, b.transmitted, "{at}");
                }
            }
        }
    }
    if hits > 0 {
        eprintln!("shaded {hits} hits");
    }
}
