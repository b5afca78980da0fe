//! Traversal throughput of every compiled-in backend on the Audi TT (≈372k
//! triangles, 393 meshes) and a Cornell box, for incoherent and camera rays.
//! `cargo bench --bench traversal`; scenes missing from `../shared/scenes` are
//! skipped with a message. Criterion reports rays/s as elements/s; at the end
//! a summary prints Mrays/s per backend and the BVH/Embree time ratio.

use criterion::{Criterion, Throughput};
use ember::accel::{Accel, Backend, build};
use ember::diagnostics::bench::{BenchRays, throughput};
use std::hint::black_box;
use std::time::Duration;

const RAYS: usize = 50_000;

const SCENES: [(&str, &str); 2] = [
    ("tt", "course-2022/hw5/inputs/tt/scene_pisa.xml"),
    (
        "cornell",
        "course-2019/hw6/directLighting/cornellbox_jaroslav_glossy.xml",
    ),
];

#[path = "../tests/common/shared.rs"]
mod shared;

fn backends() -> Vec<Backend> {
    let mut v = vec![Backend::Bvh];
    if cfg!(feature = "embree") {
        v.insert(0, Backend::Embree);
    }
    v
}

fn main() {
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    let Some(dir) = shared::scenes_root() else {
        return;
    };
    let mut summary = Vec::new();
    for (name, rel) in SCENES {
        let Some(path) = shared::scene_in(&dir, rel) else {
            continue;
        };
        let scene = match ember::scene::load(&path, &Default::default()) {
            Ok(l) => l.scene,
            Err(e) => {
                eprintln!("skipping {name}: {} does not load: {e}", path.display());
                continue;
            }
        };
        let rays = BenchRays::new(&scene, RAYS, 1);
        let accels: Vec<Box<dyn Accel>> = backends()
            .into_iter()
            .map(|b| build(b, &scene.shapes, &scene.instances()).expect("build"))
            .collect();
        for (kind, set) in [("incoherent", &rays.incoherent), ("camera", &rays.camera)] {
            let mut g = c.benchmark_group(format!("{name}/{kind}"));
            g.throughput(Throughput::Elements(set.len() as u64));
            for a in &accels {
                g.bench_function(a.name(), |b| {
                    b.iter(|| {
                        use rayon::prelude::*;
                        set.par_chunks(256)
                            .map(|c| {
                                c.iter()
                                    .filter(|r| {
                                        if kind == "camera" {
                                            a.intersect_coherent(r).is_some()
                                        } else {
                                            a.intersect(r).is_some()
                                        }
                                    })
                                    .count()
                            })
                            .sum::<usize>()
                    });
                });
            }
            g.finish();
            // Summary with the library's own best-of-3 timer.
            let m: Vec<(&str, f64)> = accels
                .iter()
                .map(|a| {
                    let coherent = kind == "camera";
                    let (mrays, _) = throughput(set, |r| {
                        black_box(if coherent {
                            a.intersect_coherent(r)
                        } else {
                            a.intersect(r)
                        })
                        .is_some()
                    });
                    (a.name(), mrays)
                })
                .collect();
            summary.push((name, kind, m));
        }
    }
    c.final_summary();
    for (scene, kind, m) in summary {
        for (b, mrays) in &m {
            println!("traversal scene={scene} kind={kind} backend={b} mrays_per_s={mrays:.3}");
        }
        let get = |n: &str| m.iter().find(|(b, _)| *b == n).map(|x| x.1);
        if let (Some(e), Some(b)) = (get("embree"), get("bvh")) {
            // Time ratio = inverse throughput ratio.
            println!(
                "traversal scene={scene} kind={kind} bvh_time_over_embree={:.2}",
                e / b
            );
        }
    }
}
