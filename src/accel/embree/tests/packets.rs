//! Occlusion packets (`rtcOccluded16`) on the scenes where Debian's Embree
//! 3.13.5 never returns from a coherent occlusion packet (see `packet.rs`).
//!
//! A hang cannot be caught inside the process, so each check runs this test
//! binary again as a child process, on one `#[ignore]`d test, and fails when
//! the child has not finished within [`LIMIT`]. Run directly (with
//! `--ignored`), the child tests check the same answers in-process.

use super::*;
use crate::accel::embree::packet::{self, Valid};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How long a child gets. Its work is two packets and a scene build; on a
/// loaded 2-core machine that is well under a second.
const LIMIT: Duration = Duration::from_secs(20);

/// Environment variable naming what a child runs (see [`Mode`]).
const MODE_VAR: &str = "EMBER_OCC16_CHILD";

/// What a child process runs.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    /// `Scene::occluded16`, the wrapper's occlusion packets.
    Wrapper,
    /// `rtcOccluded16` with the coherent context flag, which the wrapper avoids.
    RawCoherent,
}

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Mode::Wrapper => "wrapper",
            Mode::RawCoherent => "raw-coherent",
        }
    }

    /// The mode this process was started for; [`Mode::Wrapper`] when run directly.
    fn current() -> Mode {
        match std::env::var(MODE_VAR).as_deref() {
            Ok("raw-coherent") => Mode::RawCoherent,
            _ => Mode::Wrapper,
        }
    }
}

/// How a child process ended.
#[derive(Debug, PartialEq)]
enum Outcome {
    Passed,
    Failed(String),
    /// Still running after [`LIMIT`]; killed.
    Hung,
}

/// Runs the test `name` (path below the crate root) of this binary in a child
/// process in `mode`, killing it after [`LIMIT`]. The child's output is small
/// (one test's), so the pipes cannot fill up while it runs.
fn run_child(name: &str, mode: Mode) -> Outcome {
    let exe = std::env::current_exe().expect("test binary path");
    let mut child = Command::new(exe)
        .args([
            name,
            "--exact",
            "--ignored",
            "--test-threads=1",
            "--nocapture",
        ])
        .env(MODE_VAR, mode.name())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the test binary again");
    let start = Instant::now();
    loop {
        match child.try_wait().expect("poll child") {
            Some(status) => {
                let out = child.wait_with_output().expect("child output");
                let stdout = String::from_utf8_lossy(&out.stdout);
                let stderr = String::from_utf8_lossy(&out.stderr);
                // A name that matches no test would also exit 0.
                return if status.success() && stdout.contains("test result: ok. 1 passed") {
                    Outcome::Passed
                } else {
                    Outcome::Failed(format!("{status}: {stdout}{stderr}"))
                };
            }
            None if start.elapsed() > LIMIT => {
                // The child only spins; killing it loses nothing.
                let _ = child.kill();
                let _ = child.wait();
                return Outcome::Hung;
            }
            None => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// The smallest scene found to hang: a sphere as direct geometry (Embree's
/// point BVH) and an instanced triangle (the instance BVH, traversed second).
fn hang_scene() -> (Vec<Shape>, Vec<Instance>) {
    let rot = Affine3A::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let shapes = vec![
        sphere(Vec3::new(0.5, -0.5, 1.0), 0.8),
        Shape::Mesh(triangle_at(0.0)),
    ];
    let instances = vec![
        placed(0, Affine3A::IDENTITY),
        placed(
            1,
            Affine3A::from_translation(Vec3::new(3.0, 3.0, -3.0)) * rot,
        ),
    ];
    (shapes, instances)
}

/// Two rays in lanes 12 and 13 (where `tests::random` first hung): lane 12
/// hits the sphere, lane 13 misses everything. The other lanes are inactive.
fn hang_packet() -> Vec<RayQuery> {
    let off = RayQuery::new([f32::NAN; 3], [0.0, 0.0, 1.0], 0.0, 0.0, 0.0);
    let mut rays = vec![off; PACKET];
    rays[12] = RayQuery::new(
        [0.226_746_56, -2.290_58, -0.661_410_33],
        [0.318_571_12, 1.014_880_5, 0.755_030_45],
        0.0,
        f32::INFINITY,
        0.3,
    );
    rays[13] = RayQuery::new(
        [2.773_971_6, -1.091_969_5, 3.192_504],
        [-0.073_079_556, -0.802_942_9, -0.749_962],
        0.0,
        f32::INFINITY,
        0.1,
    );
    rays
}

/// Leaves non-zero bytes in the stack below the caller's frame, where the
/// next call's frames (Embree's kernels among them) will lie.
#[inline(never)]
fn dirty_stack() {
    let mut junk = [0x5a_u8; 256 * 1024];
    std::hint::black_box(&mut junk);
}

/// `rtcOccluded16` with the coherent flag, as the wrapper used to call it.
fn raw_coherent(scene: &Scene, rays: &[RayQuery]) -> Vec<bool> {
    let mut valid = Valid::NONE;
    let mut slot = crate::accel::embree::layout::RayHit16Slot::default();
    for (i, q) in rays.iter().enumerate() {
        if q.is_valid() {
            valid.0[i] = -1;
            packet::set_lane(&mut slot.rh, i, q);
        }
    }
    // SAFETY: as in `packet::occluded16`: an aligned slot, valid active lanes.
    unsafe { packet::raw_occluded16(scene, &valid, slot.as_mut_ptr().cast(), true) };
    (0..rays.len())
        .map(|i| valid.0[i] != 0 && slot.rh.ray.tfar[i] == f32::NEG_INFINITY)
        .collect()
}

/// Occlusion of `rays` as this process's [`Mode`] asks, checked against
/// `rtcOccluded1` ray by ray; in [`Mode::Wrapper`] also the closest hits of
/// a coherent `rtcIntersect16` (whose octant loop is the same source) against
/// `rtcIntersect1`, for both packet widths. Each packet call gets a dirty
/// stack below it.
fn check_packet(scene: &Scene, rays: &[RayQuery]) {
    let want: Vec<bool> = rays.iter().map(|q| scene.occluded1(q, false)).collect();
    if Mode::current() == Mode::RawCoherent {
        dirty_stack();
        assert_eq!(raw_coherent(scene, rays), want);
        return;
    }
    for width in [
        PacketWidth::Sixteen,
        PacketWidth::TwoEights,
        PacketWidth::Single,
    ] {
        let mut out = vec![false; rays.len()];
        dirty_stack();
        scene.occluded16(rays, &mut out, width);
        assert_eq!(out, want, "{width:?}");
        let mut hits = vec![None; rays.len()];
        dirty_stack();
        scene.intersect16(rays, &mut hits, true, width);
        let ids = |h: &[Option<RawHit>]| h.iter().map(|h| h.map(|h| h.geom_id)).collect::<Vec<_>>();
        let single: Vec<_> = rays.iter().map(|q| scene.intersect1(q, false)).collect();
        assert_eq!(ids(&hits), ids(&single), "{width:?}");
    }
}

#[test]
#[ignore = "child of occlusion_packets_return_on_the_sphere_scene"]
fn child_sphere_scene() {
    let (shapes, instances) = hang_scene();
    let rays = hang_packet();
    for traversal in [Traversal::Robust, Traversal::Fast] {
        let a = EmbreeAccel::new(&shapes, &instances, traversal).unwrap();
        assert!(a.scene.occluded1(&rays[12], false) && !a.scene.occluded1(&rays[13], false));
        check_packet(&a.scene, &rays);
    }
}

#[test]
#[ignore = "child of occlusion_packets_return_on_a_dirty_stack"]
fn child_dirty_stack() {
    // No sphere: the instanced triangle alone, with junk where Embree's frame goes.
    let (shapes, instances) = hang_scene();
    let rays = hang_packet();
    for traversal in [Traversal::Robust, Traversal::Fast] {
        let a = EmbreeAccel::new(&shapes, &instances[1..], traversal).unwrap();
        check_packet(&a.scene, &rays);
    }
}

/// The scene `tests::random` first hung on, reduced: occlusion packets
/// through the wrapper return, with the answers of single rays.
#[test]
fn occlusion_packets_return_on_the_sphere_scene() {
    let name = "accel::embree::tests::packets::child_sphere_scene";
    assert_eq!(run_child(name, Mode::Wrapper), Outcome::Passed);
}

/// The hang needs no sphere, only non-zero bytes in one stack slot: the
/// wrapper's packets (occlusion, and coherent closest-hit) return on a scene
/// of one instanced triangle after the stack below the caller was filled
/// with junk.
#[test]
fn occlusion_packets_return_on_a_dirty_stack() {
    let name = "accel::embree::tests::packets::child_dirty_stack";
    assert_eq!(run_child(name, Mode::Wrapper), Outcome::Passed);
}

/// Whether the library still needs the workaround: on Debian's Embree 3.13.5
/// a coherent occlusion packet on either scene never returns. Ignored (it
/// asserts a library bug, and takes [`LIMIT`] per scene); run it with
/// `--ignored` after an Embree 3 upgrade: if it fails, the coherent path works
/// there. (The 4.4 library of `tools/embree4-prefix.sh` returns either way.)
#[cfg(embree3)]
#[test]
#[ignore = "probe of the library bug; see packet.rs"]
fn library_hangs_on_coherent_occlusion_packets() {
    for name in ["child_sphere_scene", "child_dirty_stack"] {
        let name = format!("accel::embree::tests::packets::{name}");
        let outcome = run_child(&name, Mode::RawCoherent);
        eprintln!("{name} with the coherent flag: {outcome:?}");
        assert_eq!(outcome, Outcome::Hung, "{name}");
    }
}
