//! Build script: finds the installed Embree (4 or 3), generates bindings for
//! its C API with bindgen, links it and tells the crate which major version it
//! got through `cfg(embree4)` / `cfg(embree3)`.
//!
//! Search order (the first hit wins):
//! 1. `EMBREE_DIR`: a prefix holding `include/embree4/rtcore.h` or
//!    `include/embree3/rtcore.h`, and the library in `lib/` (or `lib64/`).
//! 2. `pkg-config embree4`, then `pkg-config embree3` (Debian 12 ships no `.pc`
//!    file for Embree 3, so this usually finds nothing there).
//! 3. `/usr/local/include/embree{4,3}` and `/usr/include/embree{4,3}`, the library
//!    in the multiarch directory (`/usr/lib/x86_64-linux-gnu`), `lib64` or `lib`.
//!
//! A library found outside the system directories is also recorded as an
//! rpath, so test and CLI binaries find it at run time.
//!
//! All of it is gated on the `embree` feature: `cargo build
//! --no-default-features` runs neither bindgen (so needs no libclang) nor the
//! search.

use std::env;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo::rustc-check-cfg=cfg(embree3)");
    println!("cargo::rustc-check-cfg=cfg(embree4)");
    println!("cargo::rerun-if-changed=build.rs");
    #[cfg(feature = "embree")]
    embree::configure();
}

/// One Embree installation: the directory holding `rtcore.h`, the major
/// version, and (when known) the directory holding the shared library.
#[cfg_attr(not(feature = "embree"), allow(dead_code))]
struct Install {
    header_dir: PathBuf,
    major: u32,
    lib_dir: Option<PathBuf>,
}

/// `include/embree4` or `include/embree3` under `include_root`, newest first.
#[cfg_attr(not(feature = "embree"), allow(dead_code))]
fn header_dir_in(include_root: &Path) -> Option<(PathBuf, u32)> {
    [4, 3].into_iter().find_map(|major| {
        let dir = include_root.join(format!("embree{major}"));
        dir.join("rtcore.h").is_file().then_some((dir, major))
    })
}

/// The first of `dirs` that holds `libembree{major}.so` (or a static/dylib variant).
#[cfg_attr(not(feature = "embree"), allow(dead_code))]
fn lib_dir_in(dirs: &[PathBuf], major: u32) -> Option<PathBuf> {
    let names = [
        format!("libembree{major}.so"),
        format!("libembree{major}.dylib"),
        format!("libembree{major}.a"),
        format!("embree{major}.lib"),
    ];
    dirs.iter()
        .find(|d| names.iter().any(|n| d.join(n).exists()))
        .cloned()
}

/// Debian's multiarch tuple for the target, e.g. `x86_64-linux-gnu`.
#[cfg_attr(not(feature = "embree"), allow(dead_code))]
fn multiarch() -> Option<String> {
    let target = env::var("TARGET").ok()?;
    let parts: Vec<&str> = target.split('-').collect();
    match parts.as_slice() {
        [arch, _vendor, os, abi] => Some(format!("{arch}-{os}-{abi}")),
        _ => None,
    }
}

#[cfg(feature = "embree")]
mod embree {
    use super::*;
    use std::process::Command;

    pub fn configure() {
        println!("cargo::rerun-if-env-changed=EMBREE_DIR");
        println!("cargo::rerun-if-env-changed=PKG_CONFIG_PATH");
        println!("cargo::rerun-if-env-changed=LIBCLANG_PATH");
        let Some(install) = from_env().or_else(from_pkg_config).or_else(from_system) else {
            fail();
        };
        println!(
            "cargo::rerun-if-changed={}",
            install.header_dir.join("rtcore.h").display()
        );
        match &install.lib_dir {
            Some(dir) => {
                println!("cargo::rustc-link-search=native={}", dir.display());
                // A private prefix (EMBREE_DIR, a pkg-config path outside the
                // system dirs) is not on the loader's path: record it in the
                // binaries so they run without LD_LIBRARY_PATH.
                let unix = env::var("CARGO_CFG_TARGET_FAMILY").is_ok_and(|f| f == "unix");
                if unix && !system_lib_dirs().contains(dir) {
                    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.display());
                }
            }
            None => println!(
                "cargo::warning=found the Embree {} header in {} but not the library; \
                 `cargo check` works, linking may not",
                install.major,
                install.header_dir.display()
            ),
        }
        println!("cargo::rustc-link-lib=dylib=embree{}", install.major);
        // Named in the error for a header that does not match the library.
        println!(
            "cargo::rustc-env=EMBER_EMBREE_HEADER={}",
            install.header_dir.join("rtcore.h").display()
        );
        println!("cargo::rustc-cfg=embree{}", install.major);
        generate_bindings(&install);
    }

    /// The one message for "no Embree": names the packages and the way out.
    fn fail() -> ! {
        println!(
            "cargo::error=Embree 3 or 4 was not found (looked at EMBREE_DIR, pkg-config \
             embree4/embree3, /usr/include/embree4 and /usr/include/embree3). Install it \
             (Debian/Ubuntu: `apt-get install libembree-dev libclang-dev`; bindgen needs \
             libclang), set EMBREE_DIR to an Embree prefix, or build without Embree: \
             `cargo build --no-default-features` (the pure-Rust BVH is used then)."
        );
        std::process::exit(0);
    }

    fn from_env() -> Option<Install> {
        let prefix = PathBuf::from(env::var_os("EMBREE_DIR")?);
        let Some((header_dir, major)) = header_dir_in(&prefix.join("include")) else {
            println!(
                "cargo::warning=EMBREE_DIR={} has no include/embree4/rtcore.h or \
                 include/embree3/rtcore.h; ignoring it",
                prefix.display()
            );
            return None;
        };
        let lib_dir = lib_dir_in(&[prefix.join("lib"), prefix.join("lib64")], major);
        Some(Install {
            header_dir,
            major,
            lib_dir,
        })
    }

    fn from_pkg_config() -> Option<Install> {
        [4, 3].into_iter().find_map(|major| {
            let out = Command::new("pkg-config")
                .args([
                    "--cflags-only-I",
                    "--libs-only-L",
                    &format!("embree{major}"),
                ])
                .output()
                .ok()?;
            if !out.status.success() {
                return None;
            }
            let text = String::from_utf8(out.stdout).ok()?;
            let mut includes = Vec::new();
            let mut libs = Vec::new();
            for flag in text.split_whitespace() {
                if let Some(dir) = flag.strip_prefix("-I") {
                    includes.push(PathBuf::from(dir));
                } else if let Some(dir) = flag.strip_prefix("-L") {
                    libs.push(PathBuf::from(dir));
                }
            }
            // With no -I the header lives in the default include path.
            includes.push(PathBuf::from("/usr/include"));
            let header_dir = includes.iter().find_map(|inc| {
                // The .pc may point at include/ or at include/embreeN itself.
                let direct = inc.join("rtcore.h").is_file().then(|| inc.clone());
                direct.or_else(|| {
                    header_dir_in(inc)
                        .filter(|(_, m)| *m == major)
                        .map(|(d, _)| d)
                })
            })?;
            libs.extend(system_lib_dirs());
            Some(Install {
                header_dir,
                major,
                lib_dir: lib_dir_in(&libs, major),
            })
        })
    }

    fn system_lib_dirs() -> Vec<PathBuf> {
        let mut dirs = Vec::new();
        for root in ["/usr/local/lib", "/usr/lib"] {
            if let Some(tuple) = multiarch() {
                dirs.push(Path::new(root).join(tuple));
            }
            dirs.push(PathBuf::from(root));
        }
        dirs.push(PathBuf::from("/usr/lib64"));
        dirs
    }

    fn from_system() -> Option<Install> {
        ["/usr/local/include", "/usr/include"]
            .into_iter()
            .find_map(|root| {
                let (header_dir, major) = header_dir_in(Path::new(root))?;
                let lib_dir = lib_dir_in(&system_lib_dirs(), major);
                Some(Install {
                    header_dir,
                    major,
                    lib_dir,
                })
            })
    }

    fn generate_bindings(install: &Install) {
        let include_root = install
            .header_dir
            .parent()
            .expect("header dir has a parent");
        let bindings = bindgen::Builder::default()
            .header(install.header_dir.join("rtcore.h").to_string_lossy())
            .clang_arg(format!("-I{}", include_root.display()))
            .allowlist_function("rtc.*")
            .allowlist_type("RTC.*")
            .allowlist_var("RTC.*")
            // Plain integer constants: an out-of-range value from C can never be UB.
            .default_enum_style(bindgen::EnumVariation::Consts)
            .prepend_enum_name(false)
            .derive_default(true)
            .layout_tests(true);
        // A missing libclang makes bindgen panic rather than return an error;
        // silence the default hook so the one message below is all that shows.
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let bindings = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
            bindings.generate().map_err(|e| e.to_string())
        }));
        std::panic::set_hook(hook);
        let bindings = bindings.unwrap_or_else(|payload| {
            let why = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied())
                .unwrap_or("bindgen panicked");
            Err(why.to_string())
        });
        let bindings = match bindings {
            Ok(b) => b,
            Err(e) => {
                println!(
                    "cargo::error=bindgen failed on {}: {e}. bindgen needs libclang \
                     (Debian/Ubuntu: `apt-get install libclang-dev`); or build without \
                     Embree: `cargo build --no-default-features`.",
                    install.header_dir.join("rtcore.h").display()
                );
                std::process::exit(0);
            }
        };
        let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
        bindings
            .write_to_file(out.join("embree_bindings.rs"))
            .expect("write embree_bindings.rs to OUT_DIR");
    }
}
