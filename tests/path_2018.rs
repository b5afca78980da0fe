//! The seed's 2018 path-tracing dialect (`<Integrator>PathTracing</Integrator>`
//! with an `IntegratorParams` that names no NextEventEstimation): direct light
//! at every vertex, and camera rays that look into the closed box through the
//! back of its front wall. Uses `../shared/scenes/seed-2018-hw7`; skips with a
//! message where it is absent, and fails under `CI=true` where `../shared` is
//! present but the scene is not.

mod common;

use ember::accel::{self, Accel, Backend};
use ember::camera::CameraDesc;
use ember::compare::read_image;
use ember::integrator::backface_probe::{BackfaceChoice, choose_culling, probe_camera};
use ember::integrator::path::{PathOverrides, PathTracer};
use ember::integrator::{IntegratorDesc, RenderContext};
use ember::render::{RenderOptions, render_camera, scene_lights};
use ember::scene::{LoadOptions, Scene, load};
use glam::Vec3;
use std::path::PathBuf;

const BOX: &str = "seed-2018-hw7/cornellbox_path_importance_100.xml";
/// The render size divisor: 750×600 → 75×60.
const SHRINK: u32 = 10;

fn load_box() -> Option<(Scene, PathBuf)> {
    let path = common::shared::scene(BOX)?;
    let scene = load(&path, &LoadOptions::default()).unwrap().scene;
    Some((scene, path))
}

fn bvh(scene: &Scene) -> Box<dyn Accel> {
    accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap()
}

/// Luminance of each pixel of a render of `camera` at 1/SHRINK size, 100 spp.
fn render_lum(
    scene: &Scene,
    accel: &dyn Accel,
    camera: &CameraDesc,
    ov: &PathOverrides,
    seed: u64,
) -> Vec<f64> {
    let lights = scene_lights(scene);
    let ctx = RenderContext::new(scene, accel, &lights);
    let IntegratorDesc::PathTracing(params) = camera.integrator else {
        panic!(
            "the 2018 box is a path-tracing scene: {:?}",
            camera.integrator
        )
    };
    let tracer = PathTracer::new(params, scene.max_recursion_depth, ov);
    let mut cam = camera.clone();
    cam.width /= SHRINK;
    cam.height /= SHRINK;
    let options = RenderOptions {
        spp: Some(100),
        seed,
        progress: false,
        report: false,
        ..Default::default()
    };
    let image = render_camera(&ctx, &cam, &tracer, &options).unwrap();
    image.pixels.iter().map(|p| lum(*p)).collect()
}

fn lum(p: Vec3) -> f64 {
    f64::from(0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Relative per-pixel noise (standard deviation over the image mean) of a
/// render, from two renders with independent seeds: Var = E[(a − b)²] / 2.
fn two_seed_noise(a: &[f64], b: &[f64]) -> f64 {
    let var = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / (2.0 * a.len() as f64);
    var.sqrt() / (0.5 * (mean(a) + mean(b)))
}

/// Relative per-pixel noise of a single image: the residual of each pixel
/// against the mean of its four neighbours has variance 1.25 σ² for white noise;
/// the median (robust to the box's edges) of squared residuals over 0.455
/// (the median of χ²₁) estimates that variance. For heavy-tailed noise the
/// median reads lower than [`two_seed_noise`]'s mean square, so bounding our
/// noise by a multiple of the seed image's this way errs on the strict side.
fn single_image_noise(width: usize, height: usize, l: &[f64]) -> f64 {
    let mut r2 = Vec::new();
    for y in 1..height - 1 {
        for x in 1..width - 1 {
            let at = |x: usize, y: usize| l[y * width + x];
            let nb = (at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1)) / 4.0;
            r2.push((at(x, y) - nb).powi(2));
        }
    }
    r2.sort_by(f64::total_cmp);
    let sigma2 = r2[r2.len() / 2] / 0.455 / 1.25;
    sigma2.sqrt() / mean(l)
}

#[test]
fn the_probe_sees_the_back_of_the_front_wall_and_turns_culling_on() {
    let Some((mut scene, _)) = load_box() else {
        return;
    };
    assert!(!scene.backface_culling, "the file does not ask for culling");
    let accel = bvh(&scene);
    let count = probe_camera(&scene, accel.as_ref(), &scene.cameras[0], 4096).unwrap();
    eprintln!(
        "probe: {} of {} rays see a back face",
        count.back_faces, count.rays
    );
    assert!(count.mostly_back_faces(), "{count:?}");
    let auto = choose_culling(&scene, accel.as_ref(), None, BackfaceChoice::Auto).unwrap();
    assert!(auto.cull);
    assert!(auto.note.unwrap().contains("pass through back faces"));
    let keep = choose_culling(&scene, accel.as_ref(), None, BackfaceChoice::Keep).unwrap();
    assert!(!keep.cull && keep.note.is_none());
    // A scene that asks for culling keeps it under Auto; Keep still wins.
    scene.backface_culling = true;
    let auto = choose_culling(&scene, accel.as_ref(), None, BackfaceChoice::Auto).unwrap();
    assert!(auto.cull && auto.note.is_none());
    let keep = choose_culling(&scene, accel.as_ref(), None, BackfaceChoice::Keep).unwrap();
    assert!(!keep.cull);
}

/// Direct light at every vertex: the 2018 scene's own settings (no
/// NextEventEstimation listed) render with NEE's noise, well below plain path
/// tracing's (measured: relative noise 0.16 against 0.45, variance ÷ 7.5) and
/// near the seed's own image at the same 100 spp (0.13; it is full size, so
/// each of its pixels averages less of the image's own variation).
#[test]
fn the_2018_box_at_100_spp_has_the_noise_of_nee() {
    let Some((mut scene, path)) = load_box() else {
        return;
    };
    scene.backface_culling = true;
    let accel = bvh(&scene);
    let camera = scene.cameras[0].clone();
    let noise = |ov: PathOverrides| {
        let a = render_lum(&scene, accel.as_ref(), &camera, &ov, 1);
        let b = render_lum(&scene, accel.as_ref(), &camera, &ov, 2);
        (two_seed_noise(&a, &b), mean(&a))
    };
    let (scene_noise, scene_mean) = noise(PathOverrides::default());
    let (plain_noise, plain_mean) = noise(PathOverrides {
        nee: Some(false),
        ..Default::default()
    });
    let reference = read_image(
        &path
            .parent()
            .unwrap()
            .join("Results/cornellbox_path_importance_100.exr"),
    )
    .unwrap();
    let ref_lum: Vec<f64> = reference.pixels.iter().map(|p| lum(*p)).collect();
    let ref_noise = single_image_noise(reference.width, reference.height, &ref_lum);
    eprintln!(
        "relative noise at 100 spp: scene settings {scene_noise:.3} (mean {scene_mean:.4}), \
         without NEE {plain_noise:.3} (mean {plain_mean:.4}), seed's image {ref_noise:.3}"
    );
    assert!(
        plain_noise > 2.0 * scene_noise,
        "NEE should cut the noise: {scene_noise} vs {plain_noise}"
    );
    assert!(
        scene_noise < 2.0 * ref_noise,
        "noisier than the seed's image: {scene_noise} vs {ref_noise}"
    );
}
