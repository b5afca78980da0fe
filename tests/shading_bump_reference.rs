//! Bump mapping against the course's reference images (2022 hw4): the image bump
//! convention (per-texel height differences on the file's 0–255 scale, object
//! space, carried to world space by the inverse transpose) on scaled and mirrored
//! objects. Rendered at 1/4 of the resolution with 16 stratified samples per
//! pixel, against the box-filtered reference.
//!
//! The scenes folder is `../shared/scenes` next to the crate, or `$EMBER_SCENES`;
//! the test skips (with a message) when neither has the scene.

use ember::accel::{self, Backend};
use ember::camera::Camera;
use ember::compare::{self, RgbImage};
use ember::film::tonemap::to_ldr;
use ember::integrator::RenderContext;
use ember::integrator::whitted::Whitted;
use ember::render::{RenderOptions, render_camera, scene_lights};
use ember::scene::{LoadOptions, load};
use glam::Vec3;

mod common;

const SHRINK: usize = 4;

/// Our render after the 8-bit round trip, linearised like the references.
fn linearised(pixels: &[Vec3], w: u32, h: u32, tm: Option<&ember::film::Tonemap>) -> RgbImage {
    ember::compare::from_srgb8(&to_ldr(pixels, tm), w as usize, h as usize)
}

/// Box filter by `k` in both directions.
fn shrink(img: &RgbImage, k: usize) -> RgbImage {
    let (w, h) = (img.width / k, img.height / k);
    let mut pixels = vec![Vec3::ZERO; w * h];
    for (i, p) in pixels.iter_mut().enumerate() {
        let (x, y) = (i % w, i / w);
        for yy in 0..k {
            for xx in 0..k {
                *p += img.pixels[(y * k + yy) * img.width + x * k + xx];
            }
        }
        *p /= (k * k) as f32;
    }
    RgbImage {
        width: w,
        height: h,
        pixels,
    }
}

/// (lum_ratio, block_mre) of our render of `scene` against `reference`, or
/// `None` when the scenes folder is absent.
fn measure(scene: &str, reference: &str) -> Option<(f64, f64)> {
    let root = common::shared::scenes_root()?;
    common::shared::scene_in(&root, scene)?;
    common::shared::scene_in(&root, reference)?;
    let loaded = load(&root.join(scene), &LoadOptions::default()).expect("scene loads");
    let scene = &loaded.scene;
    let mut cam = scene.cameras[0].clone();
    let full = compare::read_image(&root.join(reference)).expect("reference reads");
    let reference = shrink(&full, SHRINK);
    cam.width /= SHRINK as u32;
    cam.height /= SHRINK as u32;
    let accel = accel::build(
        Backend::default_available(),
        &scene.shapes,
        &scene.instances(),
    )
    .expect("accelerator builds");
    let lights = scene_lights(scene);
    let ctx = RenderContext::new(scene, accel.as_ref(), &lights);
    let integrator = Whitted::new(Some(Camera::new(&cam).expect("camera")));
    let opts = RenderOptions {
        spp: Some(16),
        seed: 1,
        progress: false,
        ..RenderOptions::default()
    };
    let img = render_camera(&ctx, &cam, &integrator, &opts).expect("renders");
    let ours = linearised(&img.pixels, img.width, img.height, cam.tonemap.as_ref());
    let cmp = compare::compare(&ours, &reference, 8).expect("same size");
    eprintln!("{}: {cmp}", scene.source.display());
    Some((cmp.lum_ratio, cmp.block_mre))
}

/// Before the per-texel convention: lum_ratio 0.78, block_mre 0.15 (full size).
#[test]
fn bump_mapping_transformed_matches_the_reference() {
    let Some((ratio, mre)) = measure(
        "course-2022/hw4/inputs/bump_mapping_transformed.xml",
        "course-2022/hw4/outputs/bump_mapping_transformed.png",
    ) else {
        return;
    };
    assert!((ratio - 1.0).abs() < 0.04, "lum_ratio {ratio}");
    assert!(mre < 0.06, "block_mre {mre}");
}
