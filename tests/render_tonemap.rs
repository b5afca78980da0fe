//! The Photographic TMO against the course's own: the official HDR references
//! (EXR) tonemapped by Ember must reproduce the official PNGs beside them.
//!
//! The scenes folder is `../shared/scenes` next to the crate, or `$EMBER_SCENES`.

use ember::compare;
use ember::film::tonemap::to_ldr;
use ember::film::{Gamma, Tonemap};
use std::path::Path;

mod common;
use common::shared::{scene_in, scenes_root};

/// Byte statistics of ours against the reference PNG: (mean |Δ|, share of
/// channels within ±1, largest |Δ|).
fn byte_stats(ours: &[u8], reference: &[u8]) -> (f64, f64, u8) {
    let mut sum = 0u64;
    let mut close = 0usize;
    let mut max = 0u8;
    for (&a, &b) in ours.iter().zip(reference) {
        let d = a.abs_diff(b);
        sum += d as u64;
        close += (d <= 1) as usize;
        max = max.max(d);
    }
    let n = ours.len() as f64;
    (sum as f64 / n, close as f64 / n, max)
}

fn check(root: &Path, exr: &str, tm: Tonemap) -> Option<(f64, f64, u8)> {
    let exr_path = root.join(exr);
    let png_path = exr_path.with_extension("png");
    scene_in(root, exr)?;
    scene_in(
        root,
        &Path::new(exr).with_extension("png").to_string_lossy(),
    )?;
    let hdr = compare::read_image(&exr_path).unwrap();
    let png = image::open(&png_path).unwrap().to_rgb8();
    assert_eq!(
        (png.width() as usize, png.height() as usize),
        (hdr.width, hdr.height)
    );
    let ours = to_ldr(&hdr.pixels, Some(&tm));
    let stats = byte_stats(&ours, png.as_raw());
    eprintln!(
        "{exr}: mean |Δ| = {:.3}, within ±1: {:.4}, max |Δ| = {}",
        stats.0, stats.1, stats.2
    );
    Some(stats)
}

const fn tm(key: f32, burn_percent: f32) -> Tonemap {
    Tonemap {
        key,
        burn_percent,
        saturation: 1.0,
        gamma: Gamma::Power(2.2),
    }
}

#[test]
fn official_hdr_references_tonemap_to_official_pngs() {
    let Some(root) = scenes_root() else {
        return;
    };
    let cases = [
        (
            "course-2022/hw5/outputs/sphere_point_hdr_texture.exr",
            tm(0.01, 2.0),
        ),
        (
            "course-2022/hw5/outputs/mirror_sphere_env.exr",
            tm(0.18, 1.0),
        ),
        (
            "course-2022/hw5/outputs/glass_sphere_env.exr",
            tm(0.18, 1.0),
        ),
        (
            "course-2022/hw5/outputs/sphere_env_light.exr",
            tm(0.18, 1.0),
        ),
        ("course-2022/hw5/outputs/head_env_light.exr", tm(0.18, 1.0)),
    ];
    for (exr, t) in cases {
        if let Some((mean, within, _)) = check(&root, exr, t) {
            assert!(
                mean < 1.0 && within > 0.95,
                "{exr}: mean |Δ| {mean}, within ±1 {within}"
            );
        }
    }
}
