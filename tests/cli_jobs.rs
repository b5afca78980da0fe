//! `ember render` jobs and `ember merge` from the command line: shards and
//! merge, SIGINT/SIGTERM then resume, time budgets, refusals of bad input.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const EMBER: &str = env!("CARGO_BIN_EXE_ember");

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell_box.xml")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ember-cli-jobs-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn ember(args: &[&str]) -> Output {
    Command::new(EMBER).args(args).output().unwrap()
}

/// A job render: the render state is kept beside every image (`--keep-state`;
/// shards, budgets and resumes imply it anyway).
fn render(out: &Path, extra: &[&str]) -> Output {
    let s = scene();
    let mut args = vec![
        "render",
        s.to_str().unwrap(),
        "--scale",
        "0.05",
        "--threads",
        "2",
        "--keep-state",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ember(&args)
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn image(dir: &Path) -> PathBuf {
    dir.join("cornell_box.exr")
}

fn same_files(a: &Path, b: &Path) -> bool {
    let side = |p: &Path| PathBuf::from(format!("{}.ember", p.display()));
    fs::read(a).unwrap() == fs::read(b).unwrap()
        && fs::read(side(a)).unwrap() == fs::read(side(b)).unwrap()
}

fn no_temporaries(dir: &Path) -> bool {
    fs::read_dir(dir)
        .unwrap()
        .flatten()
        .all(|e| !e.file_name().to_string_lossy().contains(".tmp-"))
}

#[test]
fn shards_merged_in_any_order_equal_one_run() {
    let d = temp_dir("shards");
    let full = d.join("full");
    let o = render(&full, &["--spp", "10"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains(" passes="), "{}", text(&o));
    let mut parts = Vec::new();
    for k in 0..4 {
        let dir = d.join(format!("part{k}"));
        let o = render(&dir, &["--spp", "10", "--shard", &format!("{k}/4")]);
        assert!(o.status.success(), "{}", text(&o));
        parts.push(image(&dir).display().to_string());
    }
    fs::create_dir(d.join("merged")).unwrap();
    let out = image(&d.join("merged"));
    let order = [&parts[2], &parts[0], &parts[3], &parts[1]];
    let mut args = vec!["merge"];
    args.extend(order.iter().map(|s| s.as_str()));
    args.extend(["-o", out.to_str().unwrap()]);
    let o = ember(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(same_files(&out, &image(&full)));
    let png = d.join("merged/cornell_box.png");
    assert!(png.is_file());

    // Refusals: a gap, an overlap, a foreign file; nothing is written.
    let before = fs::read(&out).unwrap();
    let gap = ember(&["merge", &parts[0], &parts[2], "-o", out.to_str().unwrap()]);
    assert_eq!(gap.status.code(), Some(1));
    assert!(text(&gap).contains("missing"), "{}", text(&gap));
    let overlap = ember(&["merge", &parts[0], &parts[0], "-o", out.to_str().unwrap()]);
    assert_eq!(overlap.status.code(), Some(1));
    assert!(text(&overlap).contains("overlaps"), "{}", text(&overlap));
    let foreign = ember(&[
        "merge",
        png.to_str().unwrap(),
        &parts[1],
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(foreign.status.code(), Some(1));
    assert!(
        text(&foreign).contains("cornell_box.png"),
        "{}",
        text(&foreign)
    );
    assert_eq!(fs::read(&out).unwrap(), before);
    let _ = fs::remove_dir_all(&d);
}

/// Waits for `child` at most `limit`; kills it and fails on overrun.
fn wait_bounded(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("ember did not stop within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

fn spawn_long_render(out: &Path) -> Child {
    let s = scene();
    Command::new(EMBER)
        .args([
            "render",
            s.to_str().unwrap(),
            "--scale",
            "0.1",
            "--spp",
            "100000",
        ])
        .args(["--threads", "2", "--out", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the render has finished at least one pass (its first checkpoint-free
/// passes are tiny), so that the signal arrives while it renders.
fn let_it_render() {
    std::thread::sleep(Duration::from_millis(1500));
}

#[test]
fn sigint_writes_a_partial_render_that_resumes_to_the_same_bits() {
    let d = temp_dir("sigint");
    let child = spawn_long_render(&d);
    let_it_render();
    let sent = Instant::now();
    signal(&child, "INT");
    let o = wait_bounded(child, Duration::from_secs(20));
    let stop_seconds = sent.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(text(&o).contains(" partial"), "{}", text(&o));
    assert!(no_temporaries(&d));
    let state = fs::read_to_string(format!("{}.ember", image(&d).display())).unwrap_or_else(|_| {
        String::from_utf8_lossy(&fs::read(format!("{}.ember", image(&d).display())).unwrap())
            .into_owned()
    });
    assert!(state.contains("partial=1"));
    let done: u32 = state
        .lines()
        .find_map(|l| l.strip_prefix("done=0-"))
        .and_then(|n| n.parse().ok())
        .expect("a prefix of samples");
    eprintln!("stopped {stop_seconds:.2} s after SIGINT with {done} spp");

    // Resume to twice as many samples as it had, and compare with one run.
    let target = (done * 2).to_string();
    let img = image(&d);
    let s = scene();
    let o = ember(&[
        "render",
        s.to_str().unwrap(),
        "--scale",
        "0.1",
        "--threads",
        "1",
        "--out",
        d.to_str().unwrap(),
        "--resume",
        img.to_str().unwrap(),
        "--spp",
        &target,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let reference = d.join("ref");
    let o = ember(&[
        "render",
        s.to_str().unwrap(),
        "--scale",
        "0.1",
        "--threads",
        "2",
        "--keep-state",
        "--out",
        reference.to_str().unwrap(),
        "--spp",
        &target,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(same_files(&img, &image(&reference)));
    let note = ember::job::exr::read_note(&img).unwrap().unwrap();
    assert_eq!(
        note,
        format!(
            "partial=0 samples=0-{target} state=cornell_box.exr.ember version={}",
            env!("CARGO_PKG_VERSION")
        )
    );

    // A resume with other options says what differs and leaves the files alone.
    let before = fs::read(&img).unwrap();
    let o = ember(&[
        "render",
        s.to_str().unwrap(),
        "--scale",
        "0.1",
        "--out",
        d.to_str().unwrap(),
        "--resume",
        img.to_str().unwrap(),
        "--max-depth",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("max_depth"), "{}", text(&o));
    assert_eq!(fs::read(&img).unwrap(), before);
    let _ = fs::remove_dir_all(&d);
}

#[test]
fn sigterm_exits_143_and_a_second_sigint_exits_at_once() {
    let d = temp_dir("sigterm");
    let child = spawn_long_render(&d);
    let_it_render();
    signal(&child, "TERM");
    let o = wait_bounded(child, Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(143), "{}", text(&o));
    assert!(image(&d).is_file());

    let d2 = temp_dir("twice");
    let child = spawn_long_render(&d2);
    let_it_render();
    signal(&child, "INT");
    signal(&child, "INT");
    let o = wait_bounded(child, Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(no_temporaries(&d2));
    let _ = fs::remove_dir_all(&d);
    let _ = fs::remove_dir_all(&d2);
}

#[test]
fn time_budget_stops_on_whole_passes() {
    let d = temp_dir("time");
    let start = Instant::now();
    let o = render(&d, &["--time", "1s"]);
    assert!(o.status.success(), "{}", text(&o));
    let line = String::from_utf8_lossy(&o.stdout)
        .lines()
        .next()
        .unwrap_or("")
        .to_string();
    assert!(
        line.starts_with("rendered cornell_box.exr 20x20 spp="),
        "{line}"
    );
    let passes: u32 = line
        .split_whitespace()
        .find_map(|field| field.strip_prefix("passes="))
        .unwrap_or_else(|| panic!("no passes= in {line}"))
        .parse()
        .unwrap();
    assert!(passes >= 2, "{line}");
    // Loading and writing come on top of the budget; the passes never overrun it by much.
    assert!(start.elapsed() < Duration::from_secs(20));
    let _ = fs::remove_dir_all(&d);
}

#[test]
fn bad_resume_files_are_refused_and_nothing_is_overwritten() {
    let d = temp_dir("badresume");
    let o = render(&d, &["--spp", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let img = image(&d);
    let side = PathBuf::from(format!("{}.ember", img.display()));
    let (exr, good) = (fs::read(&img).unwrap(), fs::read(&side).unwrap());
    for (what, bytes) in [
        ("truncated", good[..good.len() / 2].to_vec()),
        ("foreign", exr.clone()),
        ("empty", Vec::new()),
    ] {
        fs::write(&side, &bytes).unwrap();
        let o = render(&d, &["--resume", img.to_str().unwrap(), "--spp", "4"]);
        assert_eq!(o.status.code(), Some(1), "{what}: {}", text(&o));
        assert!(
            text(&o).contains("not a valid Ember render state"),
            "{what}: {}",
            text(&o)
        );
        assert_eq!(fs::read(&img).unwrap(), exr, "{what}");
        assert_eq!(fs::read(&side).unwrap(), bytes, "{what}");
    }
    fs::remove_file(&side).unwrap();
    let o = render(&d, &["--resume", img.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("cannot read the render state"),
        "{}",
        text(&o)
    );
    let _ = fs::remove_dir_all(&d);
}

#[test]
fn a_failing_checkpoint_warns_once_and_keeps_the_last_good_file() {
    let d = temp_dir("ckpt");
    let img = image(&d);
    fs::write(&img, "last good").unwrap();
    // A folder where the state file goes: every state write fails.
    fs::create_dir(format!("{}.ember", img.display())).unwrap();
    let o = render(&d, &["--spp", "32", "--checkpoint", "1ms"]);
    let t = text(&o);
    assert_eq!(t.matches("checkpoint not written").count(), 1, "{t}");
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert_eq!(fs::read(&img).unwrap(), b"last good");
    assert!(no_temporaries(&d));
    let _ = fs::remove_dir_all(&d);
}
