//! The command-line contract: commands, output lines and exit codes that users and
//! scripts rely on. Every command runs the real binary.

use std::path::PathBuf;
use std::process::{Command, Output};

fn ember(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ember"))
        .args(args)
        .output()
        .expect("run ember")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene(name: &str) -> String {
    root()
        .join("scenes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ember-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn check_summarises_a_valid_scene() {
    let o = ember(&["check", &scene("cornell_box.xml")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o).to_lowercase();
    assert!(out.contains("camera"), "{out}");
    assert!(out.contains("triangle"), "{out}");
}

#[test]
fn check_locates_errors_and_exits_1() {
    let dir = temp_dir("bad");
    let path = dir.join("bad.xml");
    std::fs::write(
        &path,
        "<Scene>\n  <MaxRecursionDepth>six</MaxRecursionDepth>\n</Scene>\n",
    )
    .unwrap();
    let o = ember(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    let expected = format!("error: {}:2:", path.display());
    assert!(err.contains(&expected), "wanted {expected:?} in {err:?}");
}

#[test]
fn missing_and_garbage_files_fail_cleanly() {
    let dir = temp_dir("garbage");
    let garbage = dir.join("garbage.xml");
    std::fs::write(&garbage, [0xffu8, 0xfe, 0x00, 0x3c, 0x3c, 0x00, 0x80]).unwrap();
    for path in [dir.join("does-not-exist.xml"), garbage] {
        for cmd in ["check", "render", "crosscheck", "bench"] {
            let o = ember(&[cmd, path.to_str().unwrap()]);
            assert_eq!(
                o.status.code(),
                Some(1),
                "{cmd} {}: {}",
                path.display(),
                stderr(&o)
            );
            assert!(stderr(&o).starts_with("error: "), "{cmd}: {}", stderr(&o));
        }
    }
}

fn rendered_line(out: &str) -> &str {
    out.lines()
        .find(|l| l.starts_with("rendered "))
        .unwrap_or_else(|| panic!("no rendered line in {out:?}"))
}

#[test]
fn render_writes_exr_and_png_and_reports() {
    let dir = temp_dir("render");
    let o = ember(&[
        "render",
        &scene("cornell_box.xml"),
        "--scale",
        "0.1",
        "--spp",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let line = rendered_line(&stdout(&o)).to_owned();
    for key in [
        "cornell_box.exr 40x40",
        "spp=2",
        "seconds=",
        "msamples_per_s=",
        "backend=",
        "passes=",
    ] {
        assert!(line.contains(key), "{key} missing in {line}");
    }
    // The build that rendered: this one, unless an x86-64-v3 variant sits
    // beside the binary (a release build after tools/build-x86-64-v3.sh).
    let isa = line
        .split(' ')
        .find_map(|f| f.strip_prefix("isa="))
        .unwrap_or_else(|| panic!("isa= missing in {line}"));
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_ember"));
    if bin.with_file_name(ember::isa::V3_FILE_NAME).exists() {
        assert!(["x86-64", "x86-64-v3"].contains(&isa), "{line}");
    } else {
        assert_eq!(isa, ember::isa::build_name(), "{line}");
    }
    for f in ["cornell_box.exr", "cornell_box.png"] {
        let meta = std::fs::metadata(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(meta.len() > 100, "{f} is too small");
    }
    // No temporary files left behind, and no render state without --keep-state.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn renders_are_reproducible_across_thread_counts() {
    let render = |threads: &str, tag: &str| -> Vec<u8> {
        let dir = temp_dir(tag);
        let o = ember(&[
            "render",
            &scene("classic_spheres.xml"),
            "--scale",
            "0.1",
            "--threads",
            threads,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        std::fs::read(dir.join("classic_spheres.png")).unwrap()
    };
    assert_eq!(render("1", "t1"), render("2", "t2"));
}

#[test]
fn crosscheck_prints_the_contract_line() {
    let o = ember(&["crosscheck", &scene("cornell_box.xml"), "--rays", "2000"]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let out = stdout(&o);
    let line = out
        .lines()
        .find(|l| l.starts_with("crosscheck rays="))
        .unwrap_or_else(|| panic!("{out}"));
    for key in ["hit_agree=", "prim_agree=", "max_rel_t_err="] {
        assert!(line.contains(key), "{line}");
    }
}

#[test]
fn bench_prints_both_ray_kinds() {
    let o = ember(&[
        "bench",
        &scene("cornell_box.xml"),
        "--backend",
        "bvh",
        "--rays",
        "5000",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for kind in ["kind=incoherent", "kind=camera"] {
        assert!(
            out.lines().any(|l| l.starts_with("bench backend=bvh rays=")
                && l.contains(kind)
                && l.contains("mrays_per_s=")),
            "{out}"
        );
    }
}

#[test]
fn unknown_camera_is_an_error() {
    let dir = temp_dir("cam");
    let o = ember(&[
        "render",
        &scene("cornell_box.xml"),
        "--camera",
        "nope",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no camera"), "{}", stderr(&o));
}

/// A camera outside a box whose walls face inwards (the 2018 path-tracing
/// boxes' layout, reduced to a front and a back wall with a light between).
const CLOSED_BOX: &str = r#"<Scene>
  <Cameras><Camera id="1"><Position>0 0 5</Position><Gaze>0 0 -1</Gaze><Up>0 1 0</Up>
    <NearPlane>-1 1 -1 1</NearPlane><NearDistance>1</NearDistance>
    <ImageResolution>8 8</ImageResolution><ImageName>box.exr</ImageName></Camera></Cameras>
  <Lights><PointLight id="1"><Position>0 0 0</Position><Intensity>10 10 10</Intensity></PointLight></Lights>
  <Materials><Material id="1"><DiffuseReflectance>0.5 0.5 0.5</DiffuseReflectance></Material></Materials>
  <VertexData>-10 -10 1  -10 10 1  10 10 1  10 -10 1
              -10 -10 -1  -10 10 -1  10 10 -1  10 -10 -1</VertexData>
  <Objects>
    <Mesh id="1"><Material>1</Material><Faces>1 2 3  1 3 4</Faces></Mesh>
    <Mesh id="2"><Material>1</Material><Faces>5 7 6  5 8 7</Faces></Mesh>
  </Objects>
</Scene>
"#;

/// Mean of the rendered `box.exr` in `dir`.
fn box_mean(dir: &std::path::Path) -> f32 {
    let img = ember::compare::read_image(&dir.join("box.exr")).unwrap();
    img.pixels.iter().map(|p| p.x + p.y + p.z).sum::<f32>() / (3 * img.pixels.len()) as f32
}

#[test]
fn render_probes_back_faces_and_a_flag_forces_either_choice() {
    let dir = temp_dir("backfaces");
    let path = dir.join("box.xml");
    std::fs::write(&path, CLOSED_BOX).unwrap();
    let run = |flag: Option<&str>, tag: &str| {
        let out = dir.join(tag);
        let mut args = vec![
            "render",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(flag);
        let o = ember(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        (stderr(&o), box_mean(&out))
    };
    // Auto: every probe ray meets the back of the front wall; culling goes on.
    let (err, auto) = run(None, "auto");
    let notes: Vec<&str> = err.lines().filter(|l| l.starts_with("note: ")).collect();
    assert_eq!(notes.len(), 1, "{err}");
    assert!(
        notes[0].contains("100 % of 4096 probe camera rays"),
        "{err}"
    );
    assert!(auto > 0.0, "the inside is lit");
    // Forced on: the same image, without the note.
    let (err, cull) = run(Some("--cull-backfaces"), "cull");
    assert!(!err.contains("note: "), "{err}");
    assert_eq!(cull, auto);
    // Forced off: the camera sees the unlit back of the front wall.
    let (err, keep) = run(Some("--no-cull-backfaces"), "keep");
    assert!(!err.contains("note: "), "{err}");
    assert!(err.contains("see the back of a triangle first"), "{err}");
    assert_eq!(keep, 0.0);
}

/// A lone wall whose winding faces away from the camera (shaded from either
/// side) has nothing behind it: the probe leaves culling off.
#[test]
fn render_keeps_a_lone_back_facing_wall() {
    let dir = temp_dir("lone-wall");
    let path = dir.join("wall.xml");
    let xml = CLOSED_BOX
        .replace(
            r#"<Mesh id="2"><Material>1</Material><Faces>5 7 6  5 8 7</Faces></Mesh>"#,
            "",
        )
        .replace("<Position>0 0 0</Position>", "<Position>0 0 3</Position>");
    std::fs::write(&path, xml).unwrap();
    let o = ember(&[
        "render",
        path.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("note: "), "{}", stderr(&o));
    assert!(
        box_mean(&dir) > 0.0,
        "the wall is lit from the camera's side"
    );
}
