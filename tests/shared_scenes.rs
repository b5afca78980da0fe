//! The rule every shared-scene test follows (`tests/common/shared.rs`): skip with
//! a reason without the scenes, fail under CI where `../shared` is present.

mod common;

use common::shared::{Context, Lookup};
use std::path::PathBuf;

/// A temp folder holding `scenes/a.xml` (when `with_scenes`), and the context
/// that looks there.
fn fixture(with_scenes: bool, ci: bool) -> (PathBuf, Context) {
    let dir = common::temp_dir();
    let scenes = dir.join("scenes");
    if with_scenes {
        std::fs::create_dir_all(&scenes).unwrap();
        std::fs::write(scenes.join("a.xml"), "<Scene/>").unwrap();
    }
    let ctx = Context {
        candidates: vec![dir.join("nowhere"), scenes],
        shared_present: true,
        ci,
    };
    (dir, ctx)
}

#[test]
fn present_scene_is_found_in_and_out_of_ci() {
    for ci in [false, true] {
        let (dir, ctx) = fixture(true, ci);
        assert_eq!(ctx.root(), Lookup::Found(dir.join("scenes")));
        assert_eq!(ctx.file("a.xml"), Lookup::Found(dir.join("scenes/a.xml")));
    }
}

#[test]
fn missing_scene_skips_with_its_path_outside_ci() {
    let (dir, ctx) = fixture(true, false);
    let Lookup::Skip(why) = ctx.file("gone.xml") else {
        panic!("expected a skip")
    };
    assert!(
        why.contains(&dir.join("scenes/gone.xml").display().to_string()),
        "{why}"
    );
}

#[test]
fn missing_scene_fails_under_ci_with_shared_present() {
    let (_, ctx) = fixture(true, true);
    assert!(
        matches!(ctx.file("gone.xml"), Lookup::Fail(ref why) if why.contains("gone.xml")),
        "{:?}",
        ctx.file("gone.xml")
    );
}

#[test]
fn missing_folder_skips_outside_ci_and_fails_under_ci() {
    let (dir, ctx) = fixture(false, false);
    let Lookup::Skip(why) = ctx.root() else {
        panic!("expected a skip")
    };
    // The reason names every place looked at.
    assert!(
        why.contains(&dir.join("nowhere").display().to_string()),
        "{why}"
    );
    assert!(matches!(ctx.file("a.xml"), Lookup::Skip(_)));
    let ci = Context { ci: true, ..ctx };
    assert!(matches!(ci.root(), Lookup::Fail(_)), "{:?}", ci.root());
    assert!(matches!(ci.file("a.xml"), Lookup::Fail(_)));
}

#[test]
fn ci_without_any_shared_folder_still_skips() {
    let (_, ctx) = fixture(false, true);
    let ctx = Context {
        shared_present: false,
        ..ctx
    };
    assert!(matches!(ctx.root(), Lookup::Skip(_)));
    assert!(matches!(ctx.file("a.xml"), Lookup::Skip(_)));
}

#[test]
fn resolve_returns_the_path_or_none_and_panics_on_failure() {
    let (dir, ctx) = fixture(true, false);
    assert_eq!(
        common::shared::resolve(ctx.file("a.xml")),
        Some(dir.join("scenes/a.xml"))
    );
    assert_eq!(common::shared::resolve(ctx.file("gone.xml")), None);
    let failed = std::panic::catch_unwind(|| {
        common::shared::resolve(Lookup::Fail("CI=true: shared scene x is missing".into()))
    });
    assert!(failed.is_err());
}

/// On this checkout: where `../shared/scenes` exists, the real lookup finds it.
#[test]
fn the_real_context_finds_the_checkouts_shared_scenes() {
    let ctx = Context::from_env();
    let local = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/scenes");
    if !local.is_dir() {
        common::shared::resolve(Lookup::Skip(format!("{} absent", local.display())));
        return;
    }
    assert_eq!(ctx.root(), Lookup::Found(local));
}
