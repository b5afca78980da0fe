//! Render jobs: any split of the samples (passes, shards, interruption then
//! resume, merges in any order) adds up to the bits of one uninterrupted run.
//! Random splits are drawn on Ember's own Cornell box at a thumbnail size,
//! rendered by the real loader, accelerator and path tracer.

use ember::accel::{self, Backend};
use ember::camera::Camera;
use ember::film::{Film, Filter};
use ember::integrator::path::{PathOverrides, PathTracer};
use ember::integrator::{IntegratorDesc, PathTracingParams, RenderContext};
use ember::job::merge::merge;
use ember::job::passes::Limits;
use ember::job::ranges::{RangeSet, Shard};
use ember::job::run::{Control, run};
use ember::job::signals::Interrupt;
use ember::job::state::{JobMeta, RenderState, filter_text};
use ember::math::Rng;
use ember::render::{SampleJob, render_camera, scene_lights, thread_pool};
use ember::scene::{LoadOptions, load};
use std::ops::Range;
use std::path::Path;

/// Samples per pixel of the reference run.
const SPP: u32 = 12;

struct Fixture {
    scene: ember::scene::Scene,
    accel: Box<dyn ember::accel::Accel>,
    cam: ember::camera::CameraDesc,
}

fn fixture() -> Fixture {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell_box.xml");
    let loaded = load(&path, &LoadOptions::default()).unwrap();
    let scene = loaded.scene;
    let mut cam = scene.cameras[0].clone();
    cam.width = 10;
    cam.height = 7;
    let accel = accel::build(
        Backend::default_available(),
        &scene.shapes,
        &scene.instances(),
    )
    .unwrap();
    Fixture { scene, accel, cam }
}

fn tracer(f: &Fixture) -> PathTracer {
    let params = match f.cam.integrator {
        IntegratorDesc::PathTracing(p) => p,
        IntegratorDesc::Classic => PathTracingParams::default(),
    };
    PathTracer::new(
        params,
        f.scene.max_recursion_depth,
        &PathOverrides::default(),
    )
}

fn empty_state(f: &Fixture) -> RenderState {
    RenderState {
        meta: JobMeta {
            version: "test".into(),
            scene_hash: "0".into(),
            camera: f.cam.id.clone(),
            image: "t.exr".into(),
            seed: 11,
            width: f.cam.width,
            height: f.cam.height,
            filter: filter_text(Filter::Box),
            options: String::new(),
        },
        done: RangeSet::new(),
        target: SPP,
        partial: false,
        nonfinite_samples: 0,
        tonemap: None,
        film: Film::new(f.cam.width, f.cam.height, Filter::Box),
    }
}

/// Cuts `0..n` at `cuts` random places.
fn random_cuts(rng: &mut Rng, n: u32, cuts: usize) -> Vec<Range<u32>> {
    let mut at: Vec<u32> = (0..cuts).map(|_| rng.next_u32() % (n + 1)).collect();
    at.push(0);
    at.push(n);
    at.sort_unstable();
    at.windows(2).map(|w| w[0]..w[1]).collect()
}

fn shuffle<T>(v: &mut [T], rng: &mut Rng) {
    for i in (1..v.len()).rev() {
        v.swap(i, rng.next_u32() as usize % (i + 1));
    }
}

#[test]
fn random_splits_give_the_bits_of_one_run() {
    let f = fixture();
    let lights = scene_lights(&f.scene);
    let ctx = RenderContext::new(&f.scene, f.accel.as_ref(), &lights);
    let integrator = tracer(&f);
    let cam = Camera::new(&f.cam).unwrap();
    let job = SampleJob {
        ctx: &ctx,
        cam: &cam,
        integrator: &integrator,
        seed: 11,
    };
    let pool = thread_pool(Some(2)).unwrap();
    let never = Interrupt::manual();
    let control = Control {
        limits: Limits::default(),
        interrupt: &never,
        show_progress: false,
    };

    // The reference: one run of 0..SPP (in its own growing passes).
    let mut reference = empty_state(&f);
    let outcome = run(&job, &pool, &mut reference, 0..SPP, &control, &mut |_| {});
    assert!(!outcome.interrupted && outcome.passes > 1);
    assert_eq!(reference.done, RangeSet::single(0..SPP));
    // render_camera (one pass, the library entry point) agrees with it.
    let options = ember::render::RenderOptions {
        threads: Some(1),
        seed: 11,
        spp: Some(SPP),
        progress: false,
        ..Default::default()
    };
    let image = render_camera(&ctx, &f.cam, &integrator, &options).unwrap();
    assert_eq!(image.pixels, reference.film.resolve());

    let mut rng = Rng::new(2024, 14);
    let mut interruptions = 0;
    for trial in 0..6 {
        // Shards of random sizes, each rendered as a run of its own…
        let pieces = random_cuts(&mut rng, SPP, 1 + trial % 4);
        let mut parts: Vec<RenderState> = Vec::new();
        for (i, r) in pieces.iter().enumerate() {
            let mut part = empty_state(&f);
            if i % 2 == 1 && r.end - r.start >= 2 {
                // …some interrupted after their first checkpointed pass, then resumed.
                let stop = Interrupt::manual();
                let every = Control {
                    limits: Limits {
                        budget: None,
                        checkpoint: Some(std::time::Duration::from_nanos(1)),
                    },
                    interrupt: &stop,
                    show_progress: false,
                };
                let out = run(&job, &pool, &mut part, r.clone(), &every, &mut |_| {
                    stop.raise(2)
                });
                assert!(out.interrupted && part.partial, "trial {trial}");
                assert!(part.done.count() < (r.end - r.start) as u64);
                let bytes = part.to_bytes();
                let mut resumed = RenderState::from_bytes(&bytes, Path::new("p.ember")).unwrap();
                let at = resumed.done.end();
                run(&job, &pool, &mut resumed, at..r.end, &control, &mut |_| {});
                part = resumed;
                interruptions += 1;
            } else {
                run(&job, &pool, &mut part, r.clone(), &control, &mut |_| {});
            }
            parts.push(part);
        }
        // …merged in a random order.
        shuffle(&mut parts, &mut rng);
        let names: Vec<String> = (0..parts.len()).map(|i| format!("part{i}")).collect();
        let merged = merge(&parts, &names, false).unwrap();
        assert_eq!(merged.done, reference.done, "trial {trial}: {pieces:?}");
        assert_eq!(merged.film, reference.film, "trial {trial}: {pieces:?}");
        assert_eq!(merged.film.resolve(), reference.film.resolve());
    }
    assert!(
        interruptions >= 2,
        "the draws must exercise interrupt-then-resume"
    );
}

#[test]
fn merge_refuses_overlaps_gaps_and_other_renders() {
    let f = fixture();
    let lights = scene_lights(&f.scene);
    let ctx = RenderContext::new(&f.scene, f.accel.as_ref(), &lights);
    let integrator = tracer(&f);
    let cam = Camera::new(&f.cam).unwrap();
    let job = SampleJob {
        ctx: &ctx,
        cam: &cam,
        integrator: &integrator,
        seed: 11,
    };
    let pool = thread_pool(Some(1)).unwrap();
    let never = Interrupt::manual();
    let control = Control {
        limits: Limits::default(),
        interrupt: &never,
        show_progress: false,
    };
    let shard = |k: u32| {
        let mut s = empty_state(&f);
        let r = Shard { k, n: 3 }.range(6);
        run(&job, &pool, &mut s, r, &control, &mut |_| {});
        s
    };
    let (a, b, c) = (shard(0), shard(1), shard(2));
    let names: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
    let e = merge(&[a.clone(), c.clone()], &names, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2..4") && e.contains("--allow-partial"), "{e}");
    let partial = merge(&[a.clone(), c.clone()], &names, true).unwrap();
    assert!(partial.partial);
    let e = merge(&[a.clone(), b.clone(), a.clone()], &names, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("c overlaps") && e.contains("0..2"), "{e}");
    let mut other = b.clone();
    other.meta.options = "max_depth=2".into();
    let e = merge(&[a, other, c], &names, false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("b is from a different render") && e.contains("options"),
        "{e}"
    );
}
