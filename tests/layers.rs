//! The layering that `src/lib.rs` states is the one in the code: every
//! `crate::MODULE` path in a module's files names a module of a lower layer
//! (or the module itself). The table is read from `lib.rs`'s own docs, so the
//! docs and this check cannot drift apart.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// `module → layer` from the `| layer | modules |` table in `src/lib.rs`.
fn stated_layers(lib_rs: &str) -> BTreeMap<String, u32> {
    let mut layers = BTreeMap::new();
    for line in lib_rs.lines() {
        let Some(row) = line.strip_prefix("//! | ") else {
            continue;
        };
        let mut cells = row.split('|');
        let (Some(layer), Some(modules)) = (cells.next(), cells.next()) else {
            continue;
        };
        let Ok(layer) = layer.trim().parse::<u32>() else {
            continue;
        };
        // Module names are the backquoted words before any parenthesis.
        for part in modules.split(',') {
            let name = part.split('(').next().unwrap_or("").trim();
            if let Some(name) = name.strip_prefix('`').and_then(|n| n.strip_suffix('`')) {
                layers.insert(name.to_string(), layer);
            }
        }
    }
    layers
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a source file belongs to (`src/accel/bvh/mod.rs` →
/// `accel`, `src/camera_tests.rs` → `camera`, `src/render.rs` → `render`).
fn owning_module(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).expect("file under src");
    let first = rel
        .components()
        .next()
        .expect("non-empty path")
        .as_os_str()
        .to_string_lossy()
        .to_string();
    let stem = first.trim_end_matches(".rs");
    stem.strip_suffix("_tests").unwrap_or(stem).to_string()
}

/// Names `X` of every `crate::X` in `text`.
fn crate_paths(text: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            names.push(name);
        }
    }
    names
}

#[test]
fn no_module_imports_a_higher_layer() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = root.join("src");
    let lib_rs = fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let layers = stated_layers(&lib_rs);
    assert!(
        layers.len() >= 10,
        "lib.rs's layer table lists too few modules: {layers:?}"
    );

    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut violations = Vec::new();
    for file in &files {
        let module = owning_module(&src, file);
        if module == "lib" || module == "main" {
            continue;
        }
        let Some(&own) = layers.get(&module) else {
            violations.push(format!(
                "{}: module `{module}` is not in lib.rs's layer table",
                file.display()
            ));
            continue;
        };
        let text = fs::read_to_string(file).expect("readable source file");
        for used in crate_paths(&text) {
            if used == module {
                continue;
            }
            match layers.get(&used) {
                Some(&theirs) if theirs < own => {}
                Some(&theirs) => violations.push(format!(
                    "{}: `{module}` (layer {own}) uses `crate::{used}` (layer {theirs})",
                    file.display()
                )),
                None => violations.push(format!(
                    "{}: `crate::{used}` is not in lib.rs's layer table",
                    file.display()
                )),
            }
        }
    }
    violations.dedup();
    assert!(
        violations.is_empty(),
        "layering broken:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_checker_sees_an_upward_import() {
    // The check itself must be able to fail: a lower layer naming a higher one.
    let layers = stated_layers("//! | 0 | `math` |\n//! | 4 | `scene` (the loader) |\n");
    assert_eq!(layers.get("math"), Some(&0));
    assert_eq!(layers.get("scene"), Some(&4));
    let uses = crate_paths("use crate::scene::Scene;\nlet x = crate::math::Rng::new(1, 2);");
    assert_eq!(uses, ["scene", "math"]);
}
