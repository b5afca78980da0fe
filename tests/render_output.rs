//! Output files: formats, round trips, and atomic writes.

use ember::film::output::{OutputError, OutputFormat, write_exr_half, write_png};
use ember::film::{Gamma, Tonemap, write_image};
use glam::Vec3;
use std::fs;
use std::path::{Path, PathBuf};

/// A fresh empty folder under the target dir (no temp-dir crate needed).
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("render_output_{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn gradient(w: u32, h: u32) -> Vec<Vec3> {
    (0..w * h)
        .map(|i| Vec3::new((i % w) as f32 * 10.0, (i / w) as f32 * 20.0, 300.0))
        .collect()
}

#[test]
fn png_without_tonemap_is_clamped_values() {
    let dir = scratch("png");
    let px = gradient(4, 3);
    let files = write_image(&dir, "out.png", 4, 3, &px, None).unwrap();
    assert_eq!(files, vec![dir.join("out.png")]);
    assert_eq!(entries(&dir), vec!["out.png"]);
    let img = image::open(dir.join("out.png")).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (4, 3));
    assert_eq!(img.get_pixel(3, 2).0, [30, 40, 255]);
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 255]);
}

#[test]
fn ppm_and_jpeg_hold_the_png_pixels() {
    let dir = scratch("ppm");
    let px = gradient(4, 3);
    for name in ["out.png", "out.jpg"] {
        assert_eq!(
            write_image(&dir, name, 4, 3, &px, None).unwrap(),
            vec![dir.join(name)]
        );
    }
    fs::remove_file(dir.join("out.png")).unwrap();
    // A .ppm comes with the PNG beside it.
    assert_eq!(
        write_image(&dir, "out.ppm", 4, 3, &px, None).unwrap(),
        vec![dir.join("out.ppm"), dir.join("out.png")]
    );
    assert_eq!(entries(&dir), vec!["out.jpg", "out.png", "out.ppm"]);
    // P6 header, then the PNG's bytes exactly.
    let ppm = fs::read(dir.join("out.ppm")).unwrap();
    let header = b"P6\n4 3\n255\n";
    assert_eq!(&ppm[..header.len()], header);
    let png = image::open(dir.join("out.png")).unwrap().to_rgb8();
    assert_eq!(&ppm[header.len()..], png.as_raw().as_slice());
    // JPEG is lossy: close to the PNG on average.
    let jpg = image::open(dir.join("out.jpg")).unwrap().to_rgb8();
    assert_eq!((jpg.width(), jpg.height()), (4, 3));
    let diff: i32 = jpg
        .as_raw()
        .iter()
        .zip(png.as_raw())
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .sum();
    assert!(diff / 36 < 12, "mean JPEG error {}", diff / 36);
}

#[test]
fn exr_is_linear_and_comes_with_a_png() {
    let dir = scratch("exr");
    let px = gradient(5, 2);
    let tm = Tonemap {
        key: 0.18,
        burn_percent: 1.0,
        saturation: 1.0,
        gamma: Gamma::Srgb,
    };
    let files = write_image(&dir, "hdr.exr", 5, 2, &px, Some(&tm)).unwrap();
    assert_eq!(files, vec![dir.join("hdr.exr"), dir.join("hdr.png")]);
    assert_eq!(entries(&dir), vec!["hdr.exr", "hdr.png"]);
    let back = ember::compare::read_image(&dir.join("hdr.exr")).unwrap();
    assert_eq!((back.width, back.height), (5, 2));
    for (a, b) in back.pixels.iter().zip(&px) {
        assert_eq!(a, b, "EXR must hold the exact floats, no clamp or gamma");
    }
    let png = image::open(dir.join("hdr.png")).unwrap().to_rgb8();
    assert_eq!((png.width(), png.height()), (5, 2));
}

#[test]
fn hdr_output_round_trips_roughly() {
    let dir = scratch("hdr");
    // RGBE shares one exponent per pixel: keep the channels within a factor ~10.
    let px = vec![Vec3::new(50.0, 200.0, 1000.0); 6];
    write_image(&dir, "a.hdr", 3, 2, &px, None).unwrap();
    assert_eq!(entries(&dir), vec!["a.hdr", "a.png"]);
    let img = image::open(dir.join("a.hdr")).unwrap().to_rgb32f();
    let p = img.get_pixel(2, 1).0;
    assert!(
        (p[0] - 50.0).abs() < 4.0 && (p[1] - 200.0).abs() < 4.0,
        "{p:?}"
    );
    assert!((p[2] - 1000.0).abs() < 10.0, "{p:?}");
}

#[test]
fn unsupported_or_mismatched_input_is_an_error() {
    let dir = scratch("bad");
    let px = gradient(2, 2);
    assert!(matches!(
        write_image(&dir, "x.bmp", 2, 2, &px, None),
        Err(OutputError::UnsupportedFormat(_))
    ));
    assert!(matches!(
        write_image(&dir, "x.png", 3, 2, &px, None),
        Err(OutputError::Size { .. })
    ));
    assert!(write_png(&dir.join("y.png"), 2, 2, &[0; 5]).is_err());
    assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
    assert_eq!(
        OutputFormat::from_name(Path::new("A.EXR")).unwrap(),
        OutputFormat::Exr
    );
}

#[test]
fn missing_folder_gives_err_and_no_file() {
    let dir = scratch("missing");
    let px = gradient(2, 2);
    let err = write_image(&dir.join("nope"), "x.png", 2, 2, &px, None).unwrap_err();
    assert!(err.to_string().contains("nope"), "{err}");
    assert!(write_image(&dir.join("nope"), "x.exr", 2, 2, &px, None).is_err());
    assert!(entries(&dir).is_empty());
}

#[cfg(unix)]
#[test]
fn read_only_folder_gives_err_and_leaves_old_file_intact() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("readonly");
    let px = gradient(2, 2);
    write_image(&dir, "x.png", 2, 2, &px, None).unwrap();
    let before = fs::read(dir.join("x.png")).unwrap();
    fs::set_permissions(&dir, fs::Permissions::from_mode(0o555)).unwrap();
    // Root ignores directory permissions; then the check is meaningless.
    let probe = fs::File::create(dir.join("probe"));
    if probe.is_ok() {
        let _ = fs::remove_file(dir.join("probe"));
        fs::set_permissions(&dir, fs::Permissions::from_mode(0o755)).unwrap();
        eprintln!("skipping read-only check: running with permission override (root)");
        return;
    }
    let other = vec![Vec3::splat(99.0); 4];
    let r1 = write_image(&dir, "x.png", 2, 2, &other, None);
    let r2 = write_image(&dir, "y.exr", 2, 2, &other, None);
    fs::set_permissions(&dir, fs::Permissions::from_mode(0o755)).unwrap();
    assert!(r1.is_err() && r2.is_err());
    assert_eq!(entries(&dir), vec!["x.png"]);
    assert_eq!(fs::read(dir.join("x.png")).unwrap(), before);
}

#[test]
fn overwrite_replaces_whole_file_without_leftovers() {
    let dir = scratch("overwrite");
    write_image(&dir, "x.png", 2, 2, &gradient(2, 2), None).unwrap();
    write_image(&dir, "x.png", 2, 2, &[Vec3::splat(255.0); 4], None).unwrap();
    assert_eq!(entries(&dir), vec!["x.png"]);
    let img = image::open(dir.join("x.png")).unwrap().to_rgb8();
    assert_eq!(img.get_pixel(0, 0).0, [255, 255, 255]);
}

#[test]
fn half_exr_round_trips_within_half_precision() {
    let dir = scratch("half");
    let px = vec![
        Vec3::new(0.1, 1.0, 1000.0),
        Vec3::new(1e6, f32::NAN, 0.0),
        Vec3::new(3.3, 2.6, 1e-3),
    ];
    write_exr_half(&dir.join("h.exr"), 3, 1, &px).unwrap();
    let back = ember::compare::read_image(&dir.join("h.exr")).unwrap();
    assert_eq!((back.width, back.height), (3, 1));
    for (a, b) in back.pixels[0].to_array().iter().zip(px[0].to_array()) {
        assert!((a - b).abs() <= b.abs() * 1e-3, "{a} vs {b}");
    }
    assert_eq!(back.pixels[1], Vec3::new(65504.0, 0.0, 0.0));
    assert!((back.pixels[2].x - 3.3).abs() < 2e-3);
    // Half the bytes of the float file.
    ember::film::output::write_exr(&dir.join("f.exr"), 3, 1, &px).unwrap();
    assert!(
        fs::metadata(dir.join("h.exr")).unwrap().len()
            < fs::metadata(dir.join("f.exr")).unwrap().len()
    );
    assert_eq!(entries(&dir), vec!["f.exr", "h.exr"]);
}

#[test]
fn failed_rename_removes_the_temporary_file() {
    // The destination is a non-empty folder: the temporary file is written, the
    // rename fails (even as root), and nothing but the folder is left.
    let dir = scratch("rename");
    fs::create_dir_all(dir.join("x.png").join("keep")).unwrap();
    let err = write_image(&dir, "x.png", 2, 2, &gradient(2, 2), None).unwrap_err();
    assert!(matches!(err, OutputError::Io { .. }), "{err}");
    fs::create_dir_all(dir.join("y.exr").join("keep")).unwrap();
    assert!(write_image(&dir, "y.exr", 2, 2, &gradient(2, 2), None).is_err());
    assert_eq!(entries(&dir), vec!["x.png", "y.exr"]);
    assert!(dir.join("x.png").is_dir() && dir.join("y.exr").is_dir());
}
