//! The path tracer against the official 2019 references
//! (`course-2019/hw6/pathTracing`, MaxRecursionDepth 3), at a reduced resolution:
//! our render at 1/8 of the size is compared with the reference box-filtered to
//! the same size. Skips cleanly without `../shared/scenes`.

use ember::accel::{self, Backend};
use ember::camera::CameraDesc;
use ember::compare::{RgbImage, compare, read_image};
use ember::integrator::path::{PathOverrides, PathTracer, Roulette};
use ember::integrator::{IntegratorDesc, PathTracingParams, RenderContext};
use ember::render::scene_lights as build_lights;
use ember::render::{RenderOptions, render_camera};
use ember::scene::{LoadOptions, Scene, load};
use std::path::PathBuf;

mod common;

/// The 2019 path-tracing folder of the shared scenes (`None`: skip, said why).
fn scenes() -> Option<PathBuf> {
    common::shared::scene("course-2019/hw6/pathTracing")
}

const SHRINK: usize = 8;

fn shrink(img: &RgbImage, k: usize) -> RgbImage {
    let (w, h) = (img.width / k, img.height / k);
    let mut pixels = vec![glam::Vec3::ZERO; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = glam::Vec3::ZERO;
            for dy in 0..k {
                for dx in 0..k {
                    acc += img.pixels[(y * k + dy) * img.width + x * k + dx];
                }
            }
            pixels[y * w + x] = acc / (k * k) as f32;
        }
    }
    RgbImage {
        width: w,
        height: h,
        pixels,
    }
}

fn render(scene: &Scene, camera: &CameraDesc, spp: u32, ov: PathOverrides) -> RgbImage {
    let accel = accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap();
    let lights = build_lights(scene);
    let ctx = RenderContext::new(scene, accel.as_ref(), &lights);
    let IntegratorDesc::PathTracing(params) = camera.integrator else {
        panic!("{} is not a path-tracing camera", camera.image_name)
    };
    let tracer = PathTracer::new(params, scene.max_recursion_depth, &ov);
    let mut cam = camera.clone();
    cam.width /= SHRINK as u32;
    cam.height /= SHRINK as u32;
    let options = RenderOptions {
        spp: Some(spp),
        progress: false,
        report: false,
        seed: 7,
        ..Default::default()
    };
    let image = render_camera(&ctx, &cam, &tracer, &options).unwrap();
    RgbImage {
        width: cam.width as usize,
        height: cam.height as usize,
        pixels: image.pixels,
    }
}

/// Our render of camera `image_name` of `file` (2019 pathTracing folder) with
/// overrides `ov`, and its reference shrunk to the same size; `None` (skip)
/// without ../shared/scenes.
fn ours_and_reference(
    file: &str,
    image_name: &str,
    spp: u32,
    ov: PathOverrides,
) -> Option<(RgbImage, RgbImage)> {
    let dir = scenes()?;
    let scene = load(&dir.join(file), &LoadOptions::default())
        .unwrap()
        .scene;
    let camera = scene
        .cameras
        .iter()
        .find(|c| c.image_name == image_name)
        .unwrap();
    let ours = render(&scene, camera, spp, ov);
    let reference = shrink(&read_image(&dir.join(image_name)).unwrap(), SHRINK);
    Some((ours, reference))
}

/// `(lum_ratio, block_mre)` of our render of camera `image_name` against its reference.
fn against_reference(file: &str, image_name: &str, spp: u32) -> Option<(f64, f64)> {
    let (ours, reference) = ours_and_reference(file, image_name, spp, PathOverrides::default())?;
    let c = compare(&ours, &reference, 8).unwrap();
    eprintln!(
        "{image_name}: lum_ratio {:.4} block_mre {:.4}",
        c.lum_ratio, c.block_mre
    );
    Some((c.lum_ratio, c.block_mre))
}

#[test]
fn diffuse_uniform_and_importance_match_their_references() {
    for name in ["diffuse.exr", "diffuse_importance.exr"] {
        let Some((ratio, mre)) =
            against_reference("cornellbox_jaroslav_path_diffuse.xml", name, 256)
        else {
            return;
        };
        assert!((ratio - 1.0).abs() < 0.03, "{name}: lum_ratio {ratio}");
        assert!(mre < 0.08, "{name}: block_mre {mre}");
    }
}

/// NEE: the last vertex still gathers direct light (×1.6 over plain sampling,
/// which cannot see the scene's point light at all).
#[test]
fn diffuse_nee_matches_its_reference() {
    let Some((ratio, mre)) = against_reference(
        "cornellbox_jaroslav_path_diffuse.xml",
        "diffuse_next_importance.exr",
        64,
    ) else {
        return;
    };
    assert!((ratio - 1.0).abs() < 0.03, "lum_ratio {ratio}");
    assert!(mre < 0.06, "block_mre {mre}");
}

/// Median over `block`-pixel blocks of our block luminance over the reference's,
/// leaving out blocks where the reference sees the emitter (luminance > 10).
/// Robust to the heavy-tailed noise of the course's Russian roulette, which makes
/// the mean brightness of a 100-spp reference uncertain by several per cent.
fn median_block_ratio(ours: &RgbImage, reference: &RgbImage, block: usize) -> f64 {
    let lum = |p: glam::Vec3| (0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z) as f64;
    let (a, b) = (shrink(ours, block), shrink(reference, block));
    let mut r: Vec<f64> = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(_, q)| lum(**q) < 10.0)
        .map(|(p, q)| lum(*p) / lum(*q).max(1e-6))
        .collect();
    r.sort_by(f64::total_cmp);
    r[r.len() / 2]
}

/// `(median block ratio, block_mre)` of a Russian-roulette camera against its
/// reference with the given roulette rule.
fn roulette_against_reference(
    file: &str,
    image_name: &str,
    spp: u32,
    roulette: Roulette,
) -> Option<(f64, f64)> {
    let ov = PathOverrides {
        roulette: Some(roulette),
        ..Default::default()
    };
    let (ours, reference) = ours_and_reference(file, image_name, spp, ov)?;
    let c = compare(&ours, &reference, 8).unwrap();
    let m = median_block_ratio(&ours, &reference, 8);
    eprintln!(
        "{image_name} ({roulette:?}): median block ratio {m:.4} lum_ratio {:.4} block_mre {:.4}",
        c.lum_ratio, c.block_mre
    );
    Some((m, c.block_mre))
}

/// Russian roulette as the course's references do it (the `Course` rule, see
/// `integrator::path`), which is also what a camera asking for it gets by
/// default; the unbiased rule (×0.6–0.8 here) must not match. Many samples: our
/// blocks must average nearly as many paths as the reference's for their medians
/// to agree (at 256 spp the course rule's median ratio is 0.94).
#[test]
fn russian_roulette_variants_match_their_references() {
    let cases = [
        (
            "cornellbox_jaroslav_path_diffuse.xml",
            "diffuse_next_importance_russian.exr",
            2048,
            0.05,
        ),
        (
            "cornellbox_jaroslav_path_glass.xml",
            "glass_next_russian.exr",
            2048,
            0.05,
        ),
        (
            "cornellbox_jaroslav_path_diffuse.xml",
            "diffuse_importance_russian.exr",
            4096,
            0.08,
        ),
    ];
    assert_eq!(PathOverrides::default().roulette, None);
    let rr = PathTracingParams {
        russian_roulette: true,
        ..Default::default()
    };
    let t = PathTracer::new(rr, 3, &PathOverrides::default());
    assert_eq!(t.roulette, Roulette::Course);
    // (Without NEE the noise is heavier-tailed: looser bounds.)
    for (file, name, spp, tol) in cases {
        let Some((ratio, mre)) = roulette_against_reference(file, name, spp, Roulette::Course)
        else {
            return;
        };
        let (unbiased, _) =
            roulette_against_reference(file, name, spp, Roulette::Unbiased).unwrap();
        assert!(
            (ratio - 1.0).abs() < tol,
            "{name}: median block ratio {ratio}"
        );
        assert!(mre < 2.0 * tol, "{name}: block_mre {mre}");
        assert!(
            unbiased < 0.85,
            "{name}: unbiased median block ratio {unbiased}"
        );
    }
}

/// Unbiased Russian roulette: paths are not cut at MaxRecursionDepth, so the
/// render converges to the untruncated transport (here ×1.08 over the 3-bounce
/// plain render).
#[test]
fn unbiased_russian_roulette_is_not_truncated() {
    let Some(dir) = scenes() else { return };
    let scene = load(
        &dir.join("cornellbox_jaroslav_path_diffuse.xml"),
        &LoadOptions::default(),
    )
    .unwrap()
    .scene;
    let camera = scene
        .cameras
        .iter()
        .find(|c| c.image_name == "diffuse_importance_russian.exr")
        .unwrap();
    let unbiased = PathOverrides {
        roulette: Some(Roulette::Unbiased),
        ..Default::default()
    };
    let rr = render(&scene, camera, 256, unbiased);
    let deep = render(
        &scene,
        camera,
        128,
        PathOverrides {
            max_depth: Some(40),
            rr: Some(false),
            ..Default::default()
        },
    );
    let plain = render(
        &scene,
        camera,
        128,
        PathOverrides {
            rr: Some(false),
            ..Default::default()
        },
    );
    let c = compare(&rr, &deep, 8).unwrap();
    let p = compare(&rr, &plain, 8).unwrap();
    eprintln!("unbiased rr vs depth 40: {c:?}; vs plain: {p:?}");
    assert!((c.lum_ratio - 1.0).abs() < 0.03, "{c:?}");
    assert!(p.lum_ratio > 1.04, "{p:?}");
}

/// Converged mode: with the scene's point light removed (pure path tracing cannot
/// see it), plain and NEE (MIS) renders of the same camera agree.
#[test]
fn converged_variants_agree_on_the_cornell_box() {
    let Some(dir) = scenes() else { return };
    let mut scene = load(
        &dir.join("cornellbox_jaroslav_path_diffuse.xml"),
        &LoadOptions::default(),
    )
    .unwrap()
    .scene;
    scene.lights.clear();
    let mut cams = scene.cameras.iter();
    let camera = cams
        .find(|c| c.image_name == "diffuse_next_importance.exr")
        .unwrap();
    let nee = render(&scene, camera, 64, PathOverrides::converged());
    let plain = render(
        &scene,
        camera,
        256,
        PathOverrides {
            nee: Some(false),
            ..PathOverrides::converged()
        },
    );
    let c = compare(&plain, &nee, 8).unwrap();
    eprintln!("converged plain vs nee: {c:?}");
    assert!((c.lum_ratio - 1.0).abs() < 0.03, "{c:?}");
}
