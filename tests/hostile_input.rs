//! Hostile and careless input (issue 10): each case once ended in an abort, a
//! silent loss or a wrong image; each must now give a correct result or a
//! located error.

mod common;

use common::{ONE_MESH, scene_with, write_scene};
use ember::film::output::{write_exr, write_png};
use ember::light::LightSet;
use ember::scene::{LoadOptions, load};
use glam::Vec3;
use std::process::{Command, Output};

/// Runs the `ember` binary.
fn ember(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ember"))
        .args(args)
        .output()
        .expect("ember runs")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The `rays=N` figure of `ember render`'s summary line.
fn rays_of(o: &Output) -> u64 {
    let out = String::from_utf8_lossy(&o.stdout);
    out.split_whitespace()
        .find_map(|w| w.strip_prefix("rays="))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no rays= in {}", text(o)))
}

/// The shared scene with a 1×1 image, `extra` elements and `objects`.
fn one_pixel_scene(extra: &str, objects: &str) -> String {
    scene_with(extra, objects)
        .replace(
            "<ImageResolution>40 30</ImageResolution>",
            "<ImageResolution>1 1</ImageResolution>",
        )
        .replace("</Materials>", &format!("{MIRROR}</Materials>"))
}

/// Material 2 a perfect mirror, 3 clear glass (added to the shared scene's material 1).
const MIRROR: &str = r#"<Material id="2" type="mirror">
    <MirrorReflectance>1 1 1</MirrorReflectance></Material>
    <Material id="3" type="dielectric"><RefractionIndex>1.5</RefractionIndex></Material>"#;

/// Renders `xml` (written to a fresh folder) into that folder.
fn render_xml(xml: &str, extra_args: &[&str]) -> (Output, std::path::PathBuf) {
    let scene = write_scene(xml, &[]);
    let dir = scene.parent().unwrap().to_path_buf();
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra_args);
    (ember(&args), dir)
}

#[test]
fn facing_mirrors_at_the_deepest_accepted_depth_do_not_overflow_the_stack() {
    // The camera inside a mirror sphere: its ray bounces through the centre
    // at every reflection, with weight 1, until MaxRecursionDepth.
    let xml = one_pixel_scene(
        "<MaxRecursionDepth>10000</MaxRecursionDepth>",
        r#"<Sphere id="1"><Material>2</Material><Center>1</Center><Radius>20</Radius></Sphere>"#,
    );
    let (out, _) = render_xml(&xml, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert_eq!(rays_of(&out), 10_001, "{}", text(&out));
}

#[test]
fn glass_inside_a_mirror_sphere_at_depth_60_has_bounded_work() {
    // Every glass hit splits in two and every branch comes back: 2^60 rays
    // unpruned. Weight pruning and the per-sample budget bound it.
    let xml = one_pixel_scene(
        "<MaxRecursionDepth>60</MaxRecursionDepth>",
        r#"<Sphere id="1"><Material>2</Material><Center>1</Center><Radius>20</Radius></Sphere>
           <Sphere id="2"><Material>3</Material><Center>1</Center><Radius>2</Radius></Sphere>"#,
    );
    let (out, _) = render_xml(&xml, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let rays = rays_of(&out);
    let bound = 1 + ember::integrator::whitted::MAX_BRANCHES_PER_SAMPLE as u64;
    assert!((100..=bound).contains(&rays), "{rays} rays\n{}", text(&out));
}

/// A scene whose only light is the lat-long environment map `file`.
fn env_scene(file: &str) -> String {
    scene_with(
        &format!(
            "<Lights><SphericalDirectionalLight id=\"1\"><EnvMapName>{file}</EnvMapName>\
             </SphericalDirectionalLight></Lights>"
        ),
        ONE_MESH,
    )
}

#[test]
fn white_png_environment_equals_exr_of_ones() {
    let dir = common::temp_dir();
    write_png(&dir.join("env.png"), 4, 2, &[255u8; 4 * 2 * 3]).unwrap();
    write_exr(&dir.join("env.exr"), 4, 2, &[Vec3::ONE; 8]).unwrap();
    let radiance = |file: &str| {
        let scene = dir.join(format!("{file}.xml"));
        std::fs::write(&scene, env_scene(file)).unwrap();
        let loaded = load(&scene, &LoadOptions::default()).unwrap();
        let lights = LightSet::new(&loaded.scene.lights, &[]);
        lights.environment_le(Vec3::new(0.3, 0.8, -0.5).normalize())
    };
    let (png, exr) = (radiance("env.png"), radiance("env.exr"));
    assert!((png - Vec3::ONE).abs().max_element() < 1e-6, "png {png}");
    assert!((exr - Vec3::ONE).abs().max_element() < 1e-6, "exr {exr}");
}
