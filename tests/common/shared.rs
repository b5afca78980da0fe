//! The one rule for tests and benches that read the course's shared scenes.
//!
//! The scenes folder is the first of `../shared/scenes` and `../../shared/scenes`
//! (relative to the crate root, so a checkout or a worktree folder beside `shared/`
//! both work) and `$EMBER_SCENES` that is a directory.
//!
//! * Without it, a test skips and says so on stderr. The notice bypasses libtest's
//!   output capture (it is written to the stderr handle, not with `eprintln!`), so a
//!   plain `cargo test` shows every skip, not only the failing tests' output.
//! * Under CI (`CI=true`), where `../shared` itself is present, a missing scenes folder
//!   or a missing scene file is a failure: a moved or renamed scene must not turn a
//!   test into a silent pass.
//!
//! Plain std, no `ember` import: the benches include this file too
//! (`#[path = "../tests/common/shared.rs"]`).
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// What a test should do about a shared path.
#[derive(Debug, PartialEq)]
pub enum Lookup {
    /// Use this path.
    Found(PathBuf),
    /// Skip, for this reason.
    Skip(String),
    /// Fail, for this reason (CI with `../shared` present).
    Fail(String),
}

/// Where the lookup runs: the candidate scenes folders in order, whether a
/// `shared/` folder is present beside the crate, and whether this is CI.
#[derive(Debug, Clone)]
pub struct Context {
    pub candidates: Vec<PathBuf>,
    pub shared_present: bool,
    pub ci: bool,
}

impl Context {
    /// The real one: the crate root's neighbours, `$EMBER_SCENES` and `$CI`.
    pub fn from_env() -> Self {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let shared = [root.join("../shared"), root.join("../../shared")];
        let mut candidates: Vec<PathBuf> = shared.iter().map(|s| s.join("scenes")).collect();
        candidates.extend(std::env::var_os("EMBER_SCENES").map(PathBuf::from));
        Context {
            candidates,
            shared_present: shared.iter().any(|s| s.is_dir()),
            ci: std::env::var("CI").is_ok_and(|v| v == "true" || v == "1"),
        }
    }

    /// The scenes folder, or why there is none.
    pub fn root(&self) -> Lookup {
        if let Some(dir) = self.candidates.iter().find(|d| d.is_dir()) {
            return Lookup::Found(dir.clone());
        }
        let looked = self
            .candidates
            .iter()
            .map(|c| c.display().to_string())
            .collect::<Vec<_>>()
            .join(", ");
        if self.ci && self.shared_present {
            Lookup::Fail(format!(
                "CI=true and ../shared is present, but no scenes folder at {looked}"
            ))
        } else {
            Lookup::Skip(format!("no shared scenes folder (looked at {looked})"))
        }
    }

    /// `rel` under the scenes folder, or why it cannot be used.
    pub fn file(&self, rel: &str) -> Lookup {
        let root = match self.root() {
            Lookup::Found(root) => root,
            other => return other,
        };
        let path = root.join(rel);
        if path.exists() {
            Lookup::Found(path)
        } else if self.ci && self.shared_present {
            Lookup::Fail(format!(
                "CI=true: shared scene {} is missing (a missing shared scene is a failure \
                 under CI, not a skip)",
                path.display()
            ))
        } else {
            Lookup::Skip(format!("{} not found", path.display()))
        }
    }
}

/// The test's name, from libtest's thread name; on the main thread (a bench) the
/// executable's name.
fn test_name() -> String {
    let thread = std::thread::current();
    match thread.name().filter(|n| *n != "main") {
        Some(name) => name.to_string(),
        None => std::env::current_exe()
            .ok()
            .and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "test".into()),
    }
}

/// Acts on a lookup: the path, or a printed skip notice and `None`, or a panic.
pub fn resolve(lookup: Lookup) -> Option<PathBuf> {
    match lookup {
        Lookup::Found(p) => Some(p),
        Lookup::Skip(why) => {
            // Straight to the handle: `eprintln!` output is captured by libtest
            // and shown only for failing tests.
            let _ = writeln!(std::io::stderr(), "skipping {}: {why}", test_name());
            None
        }
        Lookup::Fail(why) => panic!("{why}"),
    }
}

/// The shared scenes folder; `None` (after printing why) when the test must skip.
/// Panics under CI where `../shared` is present but the folder is not.
pub fn scenes_root() -> Option<PathBuf> {
    resolve(Context::from_env().root())
}

/// `rel` (a file or folder) under the shared scenes folder; `None` (after
/// printing why) when the test must skip. Panics under CI where `../shared` is
/// present but `rel` is not.
pub fn scene(rel: &str) -> Option<PathBuf> {
    resolve(Context::from_env().file(rel))
}

/// [`scene`] for a test that has already found the root: `root.join(rel)`, or a
/// skip notice / CI failure when it is missing.
pub fn scene_in(root: &Path, rel: &str) -> Option<PathBuf> {
    let ctx = Context {
        candidates: vec![root.to_path_buf()],
        ..Context::from_env()
    };
    resolve(ctx.file(rel))
}
