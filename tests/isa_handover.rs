//! The hand-over to the x86-64-v3 variant (`ember::isa`): a copy of the
//! `ember` binary in a folder of its own, beside a stand-in variant (a shell
//! script that reports its arguments), runs the stand-in in its place exactly
//! when the CPU has x86-64-v3, the stand-in is executable and no older than
//! the binary, and `EMBER_ISA` does not pin the baseline.

#![cfg(unix)]

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, SystemTime};

/// A folder holding a copy of `ember` and, if `variant`, a stand-in variant
/// (`executable` or not), an hour newer (`newer`) or older than the copy.
struct Setup {
    dir: PathBuf,
    ember: PathBuf,
}

impl Setup {
    fn new(name: &str, variant: bool, executable: bool, newer: bool) -> Self {
        let dir = std::env::temp_dir().join(format!("ember-isa-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let ember = dir.join("ember");
        fs::copy(env!("CARGO_BIN_EXE_ember"), &ember).unwrap();
        let now = SystemTime::now();
        set_mtime(&ember, now);
        if variant {
            let v = dir.join(ember::isa::V3_FILE_NAME);
            fs::write(&v, "#!/bin/sh\necho \"stand-in variant ran with: $*\"\n").unwrap();
            let mode = if executable { 0o755 } else { 0o644 };
            fs::set_permissions(&v, fs::Permissions::from_mode(mode)).unwrap();
            let hour = Duration::from_secs(3600);
            set_mtime(&v, if newer { now + hour } else { now - hour });
        }
        Setup { dir, ember }
    }

    fn run(&self, pin: bool) -> Output {
        let mut c = Command::new(&self.ember);
        c.args(["check", "--help"]);
        if pin {
            c.env(ember::isa::PIN_VARIABLE, "x86-64");
        } else {
            c.env_remove(ember::isa::PIN_VARIABLE);
        }
        c.output().unwrap()
    }
}

impl Drop for Setup {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

fn set_mtime(path: &Path, t: SystemTime) {
    let f = fs::File::options().write(true).open(path).unwrap();
    f.set_modified(t).unwrap();
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The variant's output, or `None` when the copy ran itself (its own help).
fn variant_ran(o: &Output) -> Option<String> {
    let (out, err) = text(o);
    if out.contains("stand-in variant ran") {
        assert_eq!(o.status.code(), Some(0), "{err}");
        Some(out)
    } else {
        assert_eq!(o.status.code(), Some(0), "{out}{err}");
        assert!(out.contains("Usage"), "the copy's own help: {out}{err}");
        None
    }
}

// One test: its cases write executables and run them, and a process spawned
// by a concurrent test while a file is open for writing would hold it open
// (Linux then refuses to run it: "text file busy").
#[test]
fn the_variant_takes_over_exactly_when_it_should() {
    a_current_executable_variant_takes_over_on_a_v3_cpu_with_the_same_arguments();
    an_older_or_unrunnable_variant_never_takes_over();
}

fn a_current_executable_variant_takes_over_on_a_v3_cpu_with_the_same_arguments() {
    let s = Setup::new("current", true, true, true);
    let ran = variant_ran(&s.run(false));
    if hands_over_here() {
        let out = ran.expect("the variant should have run");
        assert!(out.contains("with: check --help"), "{out}");
    } else {
        // No x86-64-v3 (or this test binary is the variant itself): never.
        assert!(ran.is_none());
    }
    // Pinned: the copy renders itself.
    assert!(variant_ran(&s.run(true)).is_none());
}

fn an_older_or_unrunnable_variant_never_takes_over() {
    let older = Setup::new("older", true, true, false);
    runs_itself_saying(&older.run(false), "is older than this binary");
    let unrunnable = Setup::new("unrunnable", true, false, true);
    runs_itself_saying(&unrunnable.run(false), "could not run");
    let none = Setup::new("none", false, false, false);
    assert!(variant_ran(&none.run(false)).is_none());
}

/// This test binary, on this CPU, is one whose copy would hand over.
fn hands_over_here() -> bool {
    ember::isa::cpu_has_v3() && !ember::isa::compiled_for_v3()
}

/// The copy ran itself and, where it would otherwise have handed over, said
/// `why` on stderr.
fn runs_itself_saying(o: &Output, why: &str) {
    assert!(variant_ran(o).is_none());
    if hands_over_here() {
        let (_, err) = text(o);
        assert!(err.contains(why), "{err}");
    }
}
