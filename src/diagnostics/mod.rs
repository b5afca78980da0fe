//! Diagnostics over a loaded scene: traversal benchmarks, the cross-check of
//! every backend on the same rays, and the ray sets both trace.
//!
//! They sit above `scene` (they generate rays from a scene's cameras and
//! bounds) and below `cli`; the renderer never uses them.

pub mod bench;
pub mod crosscheck;
pub mod raygen;
