//! The instruction set a build was compiled for, and which build a process
//! runs.
//!
//! `cargo build` compiles Ember for the baseline x86-64 (SSE2), which runs on
//! every x86-64 CPU. The SIMD kernel is compiled per instruction set inside
//! that binary already (`multiversion`), but the rest of the renderer cannot
//! be: a function's target features stop at every call it does not inline,
//! and the scalar steps are a deep tree of calls. Compiled whole for
//! x86-64-v3 (AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE) the scalar steps run
//! faster: on the development machine, in interleaved pairs, the classic
//! tracer's `cornellbox_jaroslav_glossy_area_sphere` took 0.77–0.87× the
//! baseline build's time (2 threads) and the 2018 path-tracing box 0.85–0.87×
//! (1 thread); the bench box, whose time is Embree's and the kernel's, is
//! unchanged (0.96–1.02×).
//!
//! So the choice is made per process. `tools/build-x86-64-v3.sh` (which
//! `setup.sh` runs) builds that variant and puts it beside the baseline binary
//! as [`V3_FILE_NAME`]. A baseline `ember` that starts on a CPU with every
//! x86-64-v3 feature and finds the variant beside it, no older than itself,
//! runs it in its place ([`Choice::RunVariant`]: `exec`, same arguments and
//! environment). Everywhere else it runs itself, so the baseline binary still
//! runs on any x86-64. `EMBER_ISA=x86-64` keeps the baseline; the render line
//! ends in `isa=` naming the build that rendered.
//!
//! Images are reproducible per build: the variant rounds differently only
//! where the vector library fuses a multiply and an add (glam's `Vec3A`
//! cross product, quaternion products), as Embree's own per-CPU kernels do.

/// File name of the x86-64-v3 build, beside the baseline binary.
pub const V3_FILE_NAME: &str = "ember-x86-64-v3";

/// The environment variable that pins a process to the build it started as
/// (`x86-64`: never run the variant).
pub const PIN_VARIABLE: &str = "EMBER_ISA";

/// True when this binary was compiled with every x86-64-v3 feature.
pub const fn compiled_for_v3() -> bool {
    cfg!(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma",
        target_feature = "bmi1",
        target_feature = "bmi2",
        target_feature = "f16c",
        target_feature = "lzcnt",
        target_feature = "movbe",
    ))
}

/// The instruction set level this binary was compiled for: `x86-64-v3` or
/// the baseline `x86-64` (or the target architecture elsewhere).
pub fn build_name() -> &'static str {
    if compiled_for_v3() {
        "x86-64-v3"
    } else if cfg!(target_arch = "x86_64") {
        "x86-64"
    } else {
        std::env::consts::ARCH
    }
}

/// True when the running CPU (and the OS, for the wide registers) supports
/// every x86-64-v3 feature.
pub fn cpu_has_v3() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
            && std::arch::is_x86_feature_detected!("bmi1")
            && std::arch::is_x86_feature_detected!("bmi2")
            && std::arch::is_x86_feature_detected!("f16c")
            && std::arch::is_x86_feature_detected!("lzcnt")
            && std::arch::is_x86_feature_detected!("movbe")
            && std::arch::is_x86_feature_detected!("xsave")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Which build a starting process runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    /// This binary, for the reason given.
    This(Keep),
    /// The x86-64-v3 build beside it.
    RunVariant,
}

/// Why a process keeps the build it started as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// It is the x86-64-v3 build already.
    IsVariant,
    /// The CPU lacks an x86-64-v3 feature.
    CpuLacksV3,
    /// No x86-64-v3 build sits beside it.
    NoVariant,
    /// The x86-64-v3 build beside it is older than it (worth a note: a
    /// rebuild of the variant would be used).
    VariantOlder,
    /// `EMBER_ISA` pins the baseline.
    Pinned,
}

/// What the choice depends on, gathered at start (see [`Choice`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Situation {
    /// This binary is the x86-64-v3 build already.
    pub this_is_v3: bool,
    /// The CPU supports x86-64-v3.
    pub cpu_has_v3: bool,
    /// `EMBER_ISA` asks for the baseline.
    pub pinned: bool,
    /// The variant beside this binary exists as a file.
    pub variant_present: bool,
    /// The variant is no older than this binary (a variant left from an older
    /// build of the sources would render with older code).
    pub variant_current: bool,
}

/// The build to run in `s`. Where several reasons keep this build, the first
/// in [`Keep`]'s order is given (so a stale variant is reported even when
/// `EMBER_ISA` pins the baseline).
pub fn choose(s: Situation) -> Choice {
    let keep = if s.this_is_v3 {
        Keep::IsVariant
    } else if !s.cpu_has_v3 {
        Keep::CpuLacksV3
    } else if !s.variant_present {
        Keep::NoVariant
    } else if !s.variant_current {
        Keep::VariantOlder
    } else if s.pinned {
        Keep::Pinned
    } else {
        return Choice::RunVariant;
    };
    Choice::This(keep)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_yes() -> Situation {
        Situation {
            this_is_v3: false,
            cpu_has_v3: true,
            pinned: false,
            variant_present: true,
            variant_current: true,
        }
    }

    #[test]
    fn the_variant_runs_only_when_every_condition_holds() {
        assert_eq!(choose(all_yes()), Choice::RunVariant);
        let no = |f: fn(&mut Situation)| {
            let mut s = all_yes();
            f(&mut s);
            choose(s)
        };
        assert_eq!(no(|s| s.this_is_v3 = true), Choice::This(Keep::IsVariant));
        assert_eq!(no(|s| s.cpu_has_v3 = false), Choice::This(Keep::CpuLacksV3));
        assert_eq!(no(|s| s.pinned = true), Choice::This(Keep::Pinned));
        assert_eq!(
            no(|s| s.variant_present = false),
            Choice::This(Keep::NoVariant)
        );
        assert_eq!(
            no(|s| s.variant_current = false),
            Choice::This(Keep::VariantOlder)
        );
        // A stale variant is reported even when pinned.
        assert_eq!(
            no(|s| {
                s.variant_current = false;
                s.pinned = true;
            }),
            Choice::This(Keep::VariantOlder)
        );
    }

    #[test]
    fn the_build_names_itself() {
        // Tests build at the baseline unless RUSTFLAGS say otherwise.
        assert_eq!(build_name() == "x86-64-v3", compiled_for_v3());
        if compiled_for_v3() {
            // A v3 test binary runs only where the CPU has the features.
            assert!(cpu_has_v3());
        }
    }
}
