//! Bit-identical renders for the same seed whatever the thread count, with the
//! real loader, accelerators, lights and the classic ray tracer (the project's
//! own `scenes/classic_spheres.xml`: mirrors, glass, soft shadows, 4 spp).

use ember::accel::{self, Backend};
use ember::camera::Camera;
use ember::integrator::RenderContext;
use ember::integrator::whitted::Whitted;
use ember::render::{RenderOptions, render_camera, scene_lights};
use ember::scene::{LoadOptions, load};
use std::path::Path;

fn render(backend: Backend, threads: usize, seed: u64) -> Vec<[u32; 3]> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/classic_spheres.xml");
    let loaded = load(&path, &LoadOptions::default()).unwrap();
    let scene = &loaded.scene;
    let mut cam = scene.cameras[0].clone();
    cam.width /= 4;
    cam.height /= 4;
    let accel = accel::build(backend, &scene.shapes, &scene.instances()).unwrap();
    let lights = scene_lights(scene);
    let ctx = RenderContext::new(scene, accel.as_ref(), &lights);
    let integrator = Whitted::new(Some(Camera::new(&cam).unwrap()));
    let opts = RenderOptions {
        threads: Some(threads),
        seed,
        progress: false,
        ..RenderOptions::default()
    };
    let img = render_camera(&ctx, &cam, &integrator, &opts).unwrap();
    assert!(img.stats.rays > (cam.width * cam.height * cam.samples) as u64);
    img.pixels
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

#[test]
fn same_seed_same_bits_with_one_and_two_threads() {
    let backend = Backend::default_available();
    let a = render(backend, 1, 42);
    let b = render(backend, 2, 42);
    assert_eq!(a, b);
    // And the seed matters (soft shadows and jitter are random).
    assert_ne!(a, render(backend, 2, 43));
}

#[test]
fn bvh_gives_the_same_bits_across_thread_counts_too() {
    assert_eq!(render(Backend::Bvh, 1, 5), render(Backend::Bvh, 3, 5));
}
