//! Rendering throughput (samples per second = pixels × spp / seconds) of the
//! path tracer and the classic tracer on the course scenes the performance
//! targets name, with every compiled-in backend. `cargo bench --bench render`.
//! Images are rendered at reduced resolution and sample count so one run takes a
//! few minutes; scenes missing from `../shared/scenes` are skipped with a message.
//! Full-size figures come from `ember render`'s own `rendered …` line.

use criterion::{Criterion, Throughput};
use ember::accel::{Backend, Traversal, build_with};
use ember::integrator::path::PathOverrides;
use ember::integrator::{self, IntegratorChoice, RenderContext};
use ember::render::{RenderOptions, render_camera, scene_lights};
use std::time::Duration;

/// (name, scene relative to ../shared/scenes, resolution scale, samples per pixel)
const SCENES: [(&str, &str, f32, u32); 4] = [
    (
        "path_importance_100",
        "seed-2018-hw7/cornellbox_path_importance_100.xml",
        0.25,
        8,
    ),
    (
        "glossy_area_sphere",
        "course-2019/hw6/directLighting/cornellbox_jaroslav_glossy_area_sphere.xml",
        0.25,
        16,
    ),
    (
        "glossy_area_ellipsoid",
        "course-2019/hw6/directLighting/cornellbox_jaroslav_glossy_area_ellipsoid.xml",
        0.25,
        16,
    ),
    (
        "head_env_light",
        "course-2019/hw6/environmentLight/head_env_light.xml",
        0.125,
        4,
    ),
];

#[path = "../tests/common/shared.rs"]
mod shared;

fn main() {
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .configure_from_args();
    let Some(dir) = shared::scenes_root() else {
        return;
    };
    let mut backends = vec![Backend::Bvh];
    if cfg!(feature = "embree") {
        backends.insert(0, Backend::Embree);
    }
    for (name, rel, scale, spp) in SCENES {
        let Some(path) = shared::scene_in(&dir, rel) else {
            continue;
        };
        let mut scene = match ember::scene::load(&path, &Default::default()) {
            Ok(l) => l.scene,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        let camera = &mut scene.cameras[0];
        camera.width = ((camera.width as f32 * scale) as u32).max(1);
        camera.height = ((camera.height as f32 * scale) as u32).max(1);
        let camera = scene.cameras[0].clone();
        let integrator = match integrator::for_camera(
            IntegratorChoice::Scene,
            &camera,
            scene.max_recursion_depth,
            &PathOverrides::default(),
        ) {
            Ok(i) => i,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        let lights = scene_lights(&scene);
        let options = RenderOptions {
            spp: Some(spp),
            progress: false,
            ..Default::default()
        };
        let mut group = c.benchmark_group(name);
        group.throughput(Throughput::Elements(
            camera.width as u64 * camera.height as u64 * spp as u64,
        ));
        for &backend in &backends {
            let accel = build_with(backend, Traversal::Fast, &scene.shapes, &scene.instances())
                .expect("accelerator");
            let ctx = RenderContext::new(&scene, accel.as_ref(), &lights);
            group.bench_function(backend.to_string(), |b| {
                b.iter(|| {
                    render_camera(&ctx, &camera, integrator.as_ref(), &options).expect("render")
                })
            });
        }
        group.finish();
    }
    c.final_summary();
}
