//! Ember: a physically based CPU renderer for the CENG795 scene format.
//!
//! Layers, with dependencies pointing one way (a module may use the modules of
//! lower layers only; `tests/layers.rs` checks every `crate::` path):
//!
//! | layer | modules |
//! |---|---|
//! | 0 | `math`, `isa` (the build's instruction set level, which build a process runs) |
//! | 1 | `geometry` (rays, shapes, instances, the backends' `Hit`, interactions), `film`, `compare` |
//! | 2 | `accel`, `texture`, `bsdf` |
//! | 3 | `material`, `light`, `camera` (camera descriptions, how each is rendered), `memory` (estimates the commands check before allocating) |
//! | 4 | `scene` (the XML loader: builds the plain description the renderer sees) |
//! | 5 | `integrator` |
//! | 6 | `render` |
//! | 7 | `diagnostics` (bench, crosscheck, their ray sets), `job` (render state, passes, signals, shards, merge) |
//! | 8 | `cli` |

// `unsafe` lives only in the Embree wrapper (`accel::embree`), which opts back in.
#![deny(unsafe_code)]
#![forbid(unsafe_op_in_unsafe_fn)]
// `!(x > 0.0)` is the test we mean wherever it appears: it also rejects NaN,
// which `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// Every line Ember prints goes through these: a closed or failing stdout or
// stderr (`ember render … | head -1`) must never end a render.
/// `println!` that ignores a closed or failing stdout.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `eprintln!` that ignores a closed or failing stderr.
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

pub mod accel;
pub mod bsdf;
pub mod camera;
pub mod cli;
pub mod compare;
pub mod diagnostics;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod isa;
pub mod job;
pub mod light;
pub mod material;
pub mod math;
pub mod memory;
pub mod render;
pub mod scene;
pub mod texture;
