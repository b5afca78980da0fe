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
    for f in ["cornell_box.exr", "cornell_box.png", "cornell_box.exr.ember"] {
        let meta = std::fs::metadata(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(meta.len() > 100, "{f} is too small");
    }
    // No temporary files left behind: the image, its PNG and its render state.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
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
