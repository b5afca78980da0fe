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

/// The shared scene with a second camera writing `second` (the first writes `first`).
fn two_camera_scene(first: &str, second: &str) -> String {
    let xml = scene_with("", ONE_MESH).replace("out.png", first);
    let cam2 = r#"<Camera id="2"><Position>0 0 10</Position><Gaze>0 0 -1</Gaze><Up>0 1 0</Up>
        <NearPlane>-1 1 -1 1</NearPlane><NearDistance>1</NearDistance>
        <ImageResolution>8 6</ImageResolution><ImageName>SECOND</ImageName></Camera></Cameras>"#;
    xml.replace("</Cameras>", &cam2.replace("SECOND", second))
}

fn stderr_of(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_closed_stdout_does_not_stop_the_render() {
    let scene = write_scene(&two_camera_scene("a.png", "b.png"), &[]);
    let dir = scene.parent().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ember"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before anything is printed: every stdout write fails.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(dir.join("a.png").is_file() && dir.join("b.png").is_file());
}

#[test]
fn unknown_extension_writes_a_png_with_a_warning() {
    let (out, dir) = render_xml(
        &one_pixel_scene("", ONE_MESH).replace("out.png", "bunny.bpp"),
        &[],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(dir.join("bunny.png").is_file(), "{}", text(&out));
    assert!(!dir.join("bunny.bpp").exists());
    let err = stderr_of(&out);
    assert!(
        err.contains("warning") && err.contains("bunny.bpp") && err.contains("Camera 1"),
        "{err}"
    );
}

#[test]
fn a_missing_output_folder_is_refused_before_rendering_and_by_check() {
    let xml = one_pixel_scene("", ONE_MESH).replace("out.png", "nope/x.png");
    let (out, _) = render_xml(&xml, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let err = stderr_of(&out);
    assert!(err.contains("nope") && err.contains("Camera 1"), "{err}");
    // Said once, not "does not exist: does not exist".
    assert_eq!(err.matches("does not exist").count(), 1, "{err}");
    assert!(
        !String::from_utf8_lossy(&out.stdout).contains("rendered"),
        "{}",
        text(&out)
    );
    let scene = write_scene(&xml, &[]);
    let dir = scene.parent().unwrap().to_str().unwrap().to_string();
    let check = ember(&["check", scene.to_str().unwrap(), "--out", &dir]);
    assert_eq!(check.status.code(), Some(1), "{}", text(&check));
    assert!(stderr_of(&check).contains("nope"), "{}", text(&check));
}

#[test]
fn image_names_cannot_leave_the_output_folder() {
    let base = common::temp_dir();
    let out_dir = base.join("a").join("b");
    std::fs::create_dir_all(&out_dir).unwrap();
    let xml = one_pixel_scene("", ONE_MESH).replace("out.png", "../../escape.png");
    let scene = base.join("scene.xml");
    std::fs::write(&scene, xml).unwrap();
    let out = ember(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(out_dir.join("escape.png").is_file(), "{}", text(&out));
    assert!(!base.join("escape.png").exists());
    assert!(stderr_of(&out).contains("leaves --out"), "{}", text(&out));

    // An absolute name: refused without --out unless allowed.
    let target = base.join("abs.png");
    let xml = one_pixel_scene("", ONE_MESH).replace("out.png", target.to_str().unwrap());
    std::fs::write(&scene, xml).unwrap();
    let out = ember(&["render", scene.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(stderr_of(&out).contains("absolute"), "{}", text(&out));
    assert!(!target.exists());
    let out = ember(&["render", scene.to_str().unwrap(), "--allow-absolute-output"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(target.is_file());
}

#[test]
fn two_cameras_writing_the_same_file_are_refused() {
    // b.exr writes b.png beside it, which the first camera names too.
    let (out, dir) = render_xml(&two_camera_scene("b.png", "b.exr"), &[]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let err = stderr_of(&out);
    assert!(
        err.contains("cameras 1 and 2 both write") && err.contains("b.png"),
        "{err}"
    );
    assert!(!dir.join("b.png").exists());
}

#[test]
fn memory_hungry_commands_are_refused_with_the_figure_and_the_limit() {
    let xml = scene_with("", ONE_MESH).replace(
        "<ImageResolution>40 30</ImageResolution>",
        "<ImageResolution>32768 32768</ImageResolution>",
    );
    let (out, _) = render_xml(&xml, &["--max-memory", "16G"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let err = stderr_of(&out);
    assert!(
        err.contains("256.0 GiB") && err.contains("16.0 GiB") && err.contains("Camera 1"),
        "{err}"
    );
    let scene = write_scene(&scene_with("", ONE_MESH), &[]);
    let scene = scene.to_str().unwrap();
    let out = ember(&[
        "crosscheck",
        scene,
        "--rays",
        "100000000",
        "--max-memory",
        "1G",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(stderr_of(&out).contains("--max-memory"), "{}", text(&out));
    // 10^11 rays exceed any machine's default limit.
    let out = ember(&["bench", scene, "--rays", "100000000000"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(stderr_of(&out).contains("memory limit"), "{}", text(&out));
}

/// A 4×4 EXR of ones as the OpenEXR library writes it (half floats, ZIP,
/// one chunk), 344 bytes: magic and version, the header's attributes (a
/// line each) and its closing zero, then the offset table (the one chunk at
/// byte 321) and the chunk.
const SMALL_EXR: &[u8] = b"v/1\x01\x02\x00\x00\x00\
    channels\x00chlist\x007\x00\x00\x00B\x00\x02\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00\x01\x00\x00\x00G\x00\x02\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00\x01\x00\x00\x00R\x00\x02\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00\x01\x00\x00\x00\x00\
    compression\x00compression\x00\x01\x00\x00\x00\x03\
    dataWindow\x00box2i\x00\x10\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x00\x00\x03\x00\x00\x00\
    displayWindow\x00box2i\x00\x10\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x00\x00\x03\x00\x00\x00\
    lineOrder\x00lineOrder\x00\x01\x00\x00\x00\x00\
    pixelAspectRatio\x00float\x00\x04\x00\x00\x00\x00\x00\x80?\
    screenWindowCenter\x00v2f\x00\x08\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\
    screenWindowWidth\x00float\x00\x04\x00\x00\x00\x00\x00\x80?\x00\
    A\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x0f\x00\x00\x00x^c\xa05\xd8\xefHS\x08\x00\xf5\x08/\xc0";

/// `file`'s EXR header made to claim `side × side` texels (its data window
/// and display window), the file itself unchanged in size.
fn claim_exr_size(file: &std::path::Path, side: i32) {
    let mut bytes = std::fs::read(file).unwrap();
    for name in [&b"dataWindow\0"[..], &b"displayWindow\0"[..]] {
        let at = bytes.windows(name.len()).position(|w| w == name).unwrap();
        // name, then the type "box2i\0", the attribute's size (4 bytes), then
        // xmin, ymin, xmax, ymax.
        let at = at + name.len() + b"box2i\0".len() + 4;
        for (k, v) in [0, 0, side - 1, side - 1].into_iter().enumerate() {
            bytes[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(file, bytes).unwrap();
}

/// A few hundred bytes of image header can claim a billion texels: the
/// loader estimates the decoding from the header and refuses it within the
/// memory limit before allocating (the EXR below once took 12.6 GB and a
/// minute to fail), naming the file, the figure and the limit; images that
/// fit load, until together they would not.
#[test]
fn image_headers_claiming_more_than_the_memory_limit_are_refused_before_decoding() {
    let dir = common::temp_dir();
    std::fs::write(dir.join("env.exr"), SMALL_EXR).unwrap();
    claim_exr_size(&dir.join("env.exr"), 32768);
    let scene = dir.join("env.xml");
    std::fs::write(&scene, env_scene("env.exr")).unwrap();
    // Within the limit (the default one, on a large machine) the texels are
    // asked of the system untouched, so the decoder's error costs nothing.
    let out = ember(&["check", scene.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(stderr_of(&out).contains("env.exr"), "{}", text(&out));
    let out = ember(&["render", scene.to_str().unwrap(), "--max-memory", "1G"]);
    let err = stderr_of(&out);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        err.contains("env.exr")
            && err.contains("32768×32768")
            && err.contains("16.0 GiB")
            && err.contains("1.0 GiB")
            && err.contains("--max-memory"),
        "{err}"
    );
    // Within a budget: a 64×64 8-bit PNG needs about 64² × 10 bytes to
    // decode (the decoder's RGB buffer, then the texels' mip levels, 4 a
    // texel) and keeps 64² × 7 (its bytes and the mip levels): a budget of
    // 64² × 12 holds one, not two; 64² × 18 holds both.
    write_png(&dir.join("a.png"), 64, 64, &[7u8; 64 * 64 * 3]).unwrap();
    write_png(&dir.join("b.png"), 64, 64, &[9u8; 64 * 64 * 3]).unwrap();
    let mut cache = ember::scene::images::ImageCache::with_budget(64 * 64 * 12);
    let a = cache.get(&dir.join("a.png")).unwrap();
    assert_eq!(a.texels.get(0), Some(Vec3::splat(7.0)));
    assert!(
        cache.get(&dir.join("a.png")).is_ok(),
        "a cached image costs nothing more"
    );
    match cache.get(&dir.join("b.png")) {
        Ok(_) => panic!("b.png fits a budget one image fills"),
        Err(err) => assert!(
            err.contains("b.png") && err.contains("--max-memory"),
            "{err}"
        ),
    }
    let mut roomy = ember::scene::images::ImageCache::with_budget(64 * 64 * 18);
    assert!(roomy.get(&dir.join("a.png")).is_ok() && roomy.get(&dir.join("b.png")).is_ok());
    // A JPEG cut short whose header claims 32768² texels: the decoder would
    // spend half a minute and 3 GB filling the missing part with grey.
    let mut jpeg = Vec::new();
    image::RgbImage::from_pixel(64, 64, image::Rgb([200, 100, 50]))
        .write_to(
            &mut std::io::Cursor::new(&mut jpeg),
            image::ImageFormat::Jpeg,
        )
        .unwrap();
    let sof = jpeg.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
    // Marker, length (2 bytes), precision (1), then height and width.
    jpeg[sof + 5..sof + 9].copy_from_slice(&[0x80, 0x00, 0x80, 0x00]);
    std::fs::write(dir.join("big.jpg"), &jpeg).unwrap();
    match ember::scene::images::ImageCache::default().get(&dir.join("big.jpg")) {
        Ok(_) => panic!("a {}-byte JPEG decoded as 32768×32768", jpeg.len()),
        Err(err) => assert!(
            err.contains("32768×32768") && err.contains("truncated"),
            "{err}"
        ),
    }
}

/// An environment light's own copy of its image and its sampling tables
/// (28 bytes a texel at their peak) count against the memory limit with the
/// images: a 256² PNG that fits alone is refused as an environment light
/// whose tables would not, naming the light and the limit.
#[test]
fn environment_light_tables_count_against_the_memory_limit() {
    let dir = common::temp_dir();
    write_png(&dir.join("sky.png"), 256, 256, &[90u8; 256 * 256 * 3]).unwrap();
    let scene = dir.join("sky.xml");
    std::fs::write(&scene, env_scene("sky.png")).unwrap();
    let with_limit = |bytes: u64| {
        load(
            &scene,
            &LoadOptions {
                max_memory: Some(bytes),
                ..LoadOptions::default()
            },
        )
    };
    // The image keeps 256² × 7 bytes; the light's tables need 256² × 28 more.
    match with_limit(2 << 20) {
        Ok(_) => panic!("a 2 MiB limit held the image and the light's 1.8 MB of tables"),
        Err(e) => {
            let e = e.to_string();
            assert!(
                e.contains("SphericalDirectionalLight")
                    && e.contains("sky.png")
                    && e.contains("--max-memory"),
                "{e}"
            );
        }
    }
    let loaded = with_limit(3 << 20).unwrap();
    let lights = LightSet::new(&loaded.scene.lights, &[]);
    let le = lights.environment_le(Vec3::Y);
    assert!(
        (le - Vec3::splat(90.0 / 255.0)).abs().max_element() < 1e-6,
        "{le}"
    );
}

#[test]
fn out_of_range_and_contradictory_flags_are_usage_errors() {
    let scene_path = write_scene(&one_pixel_scene("", ONE_MESH), &[]);
    let out_dir = scene_path.parent().unwrap().to_str().unwrap().to_string();
    let scene = scene_path.to_str().unwrap();
    for (args, names) in [
        (vec!["--spp", "1000000000"], "--spp"),
        (vec!["--spp", "0"], "--spp"),
        (vec!["--nee", "--no-nee"], "--no-nee"),
        (vec!["--rr", "--no-rr"], "--no-rr"),
        (vec!["--max-depth", "1000000"], "--max-depth"),
        (vec!["--max-memory", "lots"], "--max-memory"),
    ] {
        let mut all = vec!["render", scene];
        all.extend(&args);
        let out = ember(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(stderr_of(&out).contains(names), "{args:?}: {}", text(&out));
    }
    let out = ember(&[
        "render",
        scene,
        "--max-depth",
        "4294967295",
        "--integrator",
        "path",
        "--spp",
        "1",
        "--out",
        &out_dir,
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    for bad in ["nan", "inf", "-1"] {
        let out = ember(&["compare", "a.png", "b.png", "--max-mre", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", text(&out));
        let out = ember(&["compare", "a.png", "b.png", "--ratio-tol", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", text(&out));
    }
    for cmd in ["crosscheck", "bench"] {
        let out = ember(&[cmd, scene, "--rays", "0"]);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {}", text(&out));
    }
}

#[test]
fn a_failed_companion_png_leaves_the_old_pair_intact() {
    let dir = common::temp_dir();
    std::fs::write(dir.join("x.exr"), b"old exr").unwrap();
    std::fs::create_dir(dir.join("x.png")).unwrap();
    let px = vec![Vec3::ONE; 4];
    let err = ember::film::write_image(&dir, "x.exr", 2, 2, &px, None).unwrap_err();
    assert!(err.to_string().contains("x.png"), "{err}");
    assert_eq!(std::fs::read(dir.join("x.exr")).unwrap(), b"old exr");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "temporaries left: {names:?}");
    let live = ember::film::output::live_temporaries();
    assert!(!live.iter().any(|p| p.starts_with(&dir)), "{live:?}");
}

/// The loader's warnings for `xml` written with `files`, as text.
fn warnings_of(xml: &str, files: &[(&str, &[u8])]) -> Vec<String> {
    let loaded = load(&write_scene(xml, files), &LoadOptions::default()).unwrap();
    loaded.warnings.iter().map(|w| w.to_string()).collect()
}

#[test]
fn bad_environment_texels_are_reported() {
    let dir = common::temp_dir();
    let texels = [Vec3::ONE, Vec3::NAN, Vec3::splat(-1.0), Vec3::INFINITY];
    write_exr(&dir.join("env.exr"), 2, 2, &texels).unwrap();
    let bytes = std::fs::read(dir.join("env.exr")).unwrap();
    let w = warnings_of(&env_scene("env.exr"), &[("env.exr", &bytes)]);
    let hit = w
        .iter()
        .find(|w| w.contains("3 texel(s)") && w.contains("env.exr"));
    assert!(hit.is_some_and(|w| w.contains("scene.xml:")), "{w:?}");
}

#[test]
fn a_truncated_jpeg_texture_is_reported() {
    let dir = common::temp_dir();
    let rgb: Vec<u8> = (0..64 * 64 * 3).map(|i| (i * 7 % 251) as u8).collect();
    ember::film::output::write_jpeg(&dir.join("t.jpg"), 64, 64, &rgb).unwrap();
    let whole = std::fs::read(dir.join("t.jpg")).unwrap();
    let textures = r#"<Textures><Images><Image id="1">t.jpg</Image></Images>
        <TextureMap id="1" type="image"><ImageId>1</ImageId><DecalMode>replace_kd</DecalMode></TextureMap></Textures>"#;
    let objects = r#"<Mesh id="1"><Material>1</Material><Textures>1</Textures><Faces>1 2 3 1 3 4</Faces></Mesh>"#;
    let xml = scene_with(textures, objects);
    let ok = warnings_of(&xml, &[("t.jpg", &whole)]);
    assert!(!ok.iter().any(|w| w.contains("truncated")), "{ok:?}");
    let cut = &whole[..whole.len() * 2 / 3];
    let w = warnings_of(&xml, &[("t.jpg", cut)]);
    assert!(
        w.iter()
            .any(|w| w.contains("t.jpg") && w.contains("truncated")),
        "{w:?}"
    );
}

#[cfg(unix)]
#[test]
fn an_image_that_is_a_folder_or_a_fifo_is_not_called_missing() {
    let textures = r#"<Textures><Images><Image id="1">img.png</Image></Images></Textures>"#;
    let scene = write_scene(&scene_with(textures, ONE_MESH), &[]);
    let img = scene.parent().unwrap().join("img.png");
    std::fs::create_dir(&img).unwrap();
    let e = load(&scene, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("is a folder") && e.contains("Image 1"), "{e}");
    std::fs::remove_dir(&img).unwrap();
    let made = Command::new("mkfifo").arg(&img).status();
    if made.is_ok_and(|s| s.success()) {
        // Only the metadata is looked at: opening a FIFO would block.
        let e = load(&scene, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
    } else {
        println!("skipped the FIFO case: mkfifo is not available");
    }
}
