//! The tile loop with a stand-in accelerator and integrator: determinism across
//! thread counts, per-pixel streams, counters and the summary line.

use ember::accel::{Accel, Hit};
use ember::camera::CameraDesc;
use ember::film::Filter;
use ember::geometry::Ray;
use ember::integrator::{Integrator, IntegratorDesc, RenderContext, RenderStats};
use ember::light::LightSet;
use ember::math::Rng;
use ember::render::{RenderOptions, render_camera};
use ember::scene::Scene;
use glam::Vec3;
use std::path::PathBuf;

struct NoHits;

impl Accel for NoHits {
    fn intersect(&self, _ray: &Ray) -> Option<Hit> {
        None
    }
    fn occluded(&self, _ray: &Ray) -> bool {
        false
    }
    fn name(&self) -> &'static str {
        "none"
    }
}

/// Returns (ray direction x, a random number, the ray time). With `nan_below`
/// set to `b`, rays through image-plane points with x < b and y < b (on the
/// plane z = −1) return NaN, so the counters can be checked.
struct Probe {
    nan_below: Option<f32>,
}

impl Integrator for Probe {
    fn li(&self, _: &RenderContext<'_>, ray: &Ray, rng: &mut Rng, stats: &mut RenderStats) -> Vec3 {
        stats.rays += 1;
        if let Some(b) = self.nan_below {
            let on_plane = ray.dir / -ray.dir.z;
            if on_plane.x < b && on_plane.y < b {
                return Vec3::NAN;
            }
        }
        Vec3::new(ray.dir.x, rng.next_f32(), ray.time)
    }
}

fn empty_scene() -> Scene {
    Scene {
        source: PathBuf::from("test.xml"),
        background: Vec3::ZERO,
        background_texture: None,
        max_recursion_depth: 6,
        shadow_ray_epsilon: 1e-3,
        intersection_test_epsilon: 1e-6,
        backface_culling: false,
        cameras: vec![],
        ambient_light: Vec3::ZERO,
        lights: vec![],
        materials: vec![],
        textures: vec![],
        shapes: vec![],
        objects: vec![],
    }
}

/// [`empty_scene`] plus one sphere that moves by `motion` over the shutter
/// (never hit: the tests trace against [`NoHits`]).
fn scene_moving_by(motion: Vec3) -> Scene {
    use ember::geometry::{Instance, Shape, Sphere};
    use ember::scene::Object;
    let mut scene = empty_scene();
    scene.shapes.push(Shape::Sphere(Sphere {
        center: Vec3::new(0.0, 0.0, -5.0),
        radius: 1.0,
    }));
    scene.objects.push(Object {
        name: "Sphere 1".into(),
        instance: Instance {
            shape: 0,
            object_to_world: glam::Affine3A::IDENTITY,
            motion,
        },
        material: 0,
        textures: vec![],
        emission: None,
        flat_shading: false,
    });
    scene
}

fn camera(w: u32, h: u32, spp: u32) -> CameraDesc {
    CameraDesc {
        id: "1".into(),
        position: Vec3::ZERO,
        gaze: Vec3::NEG_Z,
        up: Vec3::Y,
        near_plane: [-1.0, 1.0, -1.0, 1.0],
        near_distance: 1.0,
        width: w,
        height: h,
        samples: spp,
        image_name: "probe.png".into(),
        left_handed: false,
        aperture_size: 0.0,
        focus_distance: 0.0,
        tonemap: None,
        integrator: IntegratorDesc::Classic,
    }
}

fn options(threads: usize, seed: u64, filter: Filter) -> RenderOptions {
    RenderOptions {
        threads: Some(threads),
        seed,
        filter,
        progress: false,
        report: false,
        ..RenderOptions::default()
    }
}

fn bits(p: &[Vec3]) -> Vec<[u32; 3]> {
    p.iter().map(|v| v.to_array().map(f32::to_bits)).collect()
}

#[test]
fn same_seed_same_image_whatever_the_thread_count() {
    let scene = empty_scene();
    let lights = LightSet::new(&[], &[]);
    let ctx = RenderContext::new(&scene, &NoHits, &lights);
    let cam = camera(37, 21, 5); // tiles of 16 leave ragged edges
    let probe = Probe { nan_below: None };
    for filter in [Filter::Box, Filter::GAUSSIAN] {
        let a = render_camera(&ctx, &cam, &probe, &options(1, 7, filter)).unwrap();
        let b = render_camera(&ctx, &cam, &probe, &options(2, 7, filter)).unwrap();
        let c = render_camera(&ctx, &cam, &probe, &options(2, 8, filter)).unwrap();
        assert_eq!(bits(&a.pixels), bits(&b.pixels), "{filter:?}");
        assert_ne!(bits(&a.pixels), bits(&c.pixels), "{filter:?}");
        assert_eq!(a.stats.rays, 37 * 21 * 5);
    }
}

#[test]
fn pixels_average_their_own_samples() {
    // A moving object, so that shutter times are drawn.
    let scene = scene_moving_by(Vec3::X);
    let lights = LightSet::new(&[], &[]);
    let ctx = RenderContext::new(&scene, &NoHits, &lights);
    let cam = camera(8, 4, 64);
    let img = render_camera(
        &ctx,
        &cam,
        &Probe { nan_below: None },
        &options(2, 1, Filter::Box),
    )
    .unwrap();
    assert_eq!((img.width, img.height, img.spp), (8, 4, 64));
    // Stratified samples: the mean direction x is close to the pixel centre's.
    for x in 0..8 {
        let px = -1.0 + (x as f32 + 0.5) * 0.25;
        let centre_dx = Vec3::new(px, 0.75, -1.0).normalize().x;
        let got = img.pixels[x].x;
        assert!(
            (got - centre_dx).abs() < 0.01,
            "pixel {x}: {got} vs {centre_dx}"
        );
    }
    // Random numbers and shutter times average to about 1/2 over the image.
    let n = img.pixels.len() as f32;
    let mean_u: f32 = img.pixels.iter().map(|p| p.y).sum::<f32>() / n;
    let mean_t: f32 = img.pixels.iter().map(|p| p.z).sum::<f32>() / n;
    assert!(
        (mean_u - 0.5).abs() < 0.02 && (mean_t - 0.5).abs() < 0.02,
        "{mean_u} {mean_t}"
    );
    // Shutter times are stratified per pixel: each pixel's mean time is within
    // 1/(2·64) of 1/2 (independent uniform times would miss that by ~0.036).
    for p in &img.pixels {
        assert!((p.z - 0.5).abs() < 1.0 / 128.0 + 1e-4, "{}", p.z);
    }
    // Neighbouring pixels draw different streams.
    assert_ne!(img.pixels[0].y, img.pixels[1].y);
}

#[test]
fn nonfinite_samples_are_counted_and_dropped() {
    let scene = empty_scene();
    let lights = LightSet::new(&[], &[]);
    let ctx = RenderContext::new(&scene, &NoHits, &lights);
    let cam = camera(4, 4, 4);
    let mut opts = options(1, 3, Filter::Box);
    opts.spp = Some(9);
    let img = render_camera(
        &ctx,
        &cam,
        &Probe {
            nan_below: Some(-0.5),
        },
        &opts,
    )
    .unwrap();
    assert_eq!(img.spp, 9);
    // Bottom-left pixel: every sample has dir.y < −0.4 and dir.x < −0.6.
    assert_eq!(img.pixels[12], Vec3::ZERO);
    assert!(
        img.stats.nonfinite_samples >= 9,
        "{}",
        img.stats.nonfinite_samples
    );
    assert!(img.pixels.iter().all(|p| p.is_finite()));
    let line = img.summary();
    assert!(
        line.starts_with("rendered probe.png 4x4 spp=9 seconds="),
        "{line}"
    );
    assert!(
        line.contains(" msamples_per_s=") && line.contains(" backend=none"),
        "{line}"
    );
    assert!(line.contains("nonfinite_samples="), "{line}");
}

#[test]
fn invalid_camera_is_an_error_not_a_panic() {
    let scene = empty_scene();
    let lights = LightSet::new(&[], &[]);
    let ctx = RenderContext::new(&scene, &NoHits, &lights);
    let mut cam = camera(4, 4, 1);
    cam.gaze = Vec3::ZERO;
    assert!(
        render_camera(
            &ctx,
            &cam,
            &Probe { nan_below: None },
            &options(1, 0, Filter::Box)
        )
        .is_err()
    );
}

/// Returns (ray origin x, ray origin y, ray time).
struct OriginProbe;

impl Integrator for OriginProbe {
    fn li(&self, _: &RenderContext<'_>, ray: &Ray, _: &mut Rng, stats: &mut RenderStats) -> Vec3 {
        stats.rays += 1;
        Vec3::new(ray.origin.x, ray.origin.y, ray.time)
    }
}

/// Lens positions and shutter times are drawn exactly when the camera has an
/// aperture and an object moves (the loop leaves them out otherwise): a thin
/// lens spreads the ray origins, a moving object spreads the times around 0.5,
/// and without either every ray leaves the eye at time 0.
#[test]
fn lens_and_shutter_are_sampled_when_the_render_reads_them() {
    let lights = LightSet::new(&[], &[]);
    let spread = |img: &[Vec3], f: fn(&Vec3) -> f32| {
        let (lo, hi) = img
            .iter()
            .map(f)
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v), b.max(v)));
        (lo, hi, img.iter().map(f).sum::<f32>() / img.len() as f32)
    };
    for (aperture, motion) in [(0.0, Vec3::ZERO), (0.5, Vec3::ZERO), (0.0, Vec3::X)] {
        let scene = scene_moving_by(motion);
        let ctx = RenderContext::new(&scene, &NoHits, &lights);
        let mut cam = camera(16, 16, 1); // one lens sample a pixel
        cam.aperture_size = aperture;
        cam.focus_distance = 2.0;
        let img = render_camera(&ctx, &cam, &OriginProbe, &options(1, 3, Filter::Box)).unwrap();
        let (olo, ohi, _) = spread(&img.pixels, |p| p.x);
        let (tlo, thi, tmean) = spread(&img.pixels, |p| p.z);
        if aperture > 0.0 {
            assert!(ohi - olo > 0.05, "thin lens: origins {olo}..{ohi}");
        } else {
            assert_eq!((olo, ohi), (0.0, 0.0), "pinhole: every ray from the eye");
        }
        if motion != Vec3::ZERO {
            assert!(
                thi > tlo && (tmean - 0.5).abs() < 0.1,
                "times {tlo}..{thi}, mean {tmean}"
            );
        } else {
            assert_eq!((tlo, thi), (0.0, 0.0), "no motion: time 0");
        }
    }
}
