//! Backends against the brute-force reference on generated scenes, and the
//! cross-check over every course scene that loads.

use ember::accel::brute::BruteForce;
use ember::accel::bvh::Bvh;
use ember::accel::{Accel, Backend, build};
use ember::camera::CameraDesc;
use ember::diagnostics::bench::BenchRays;
use ember::diagnostics::crosscheck::{CrosscheckReport, OCCLUDED_AGREE_MIN, crosscheck};
use ember::geometry::{Instance, Ray, Shape, Sphere, TriangleMesh};
use ember::math::Rng;
use ember::scene::{Object, Scene};
use glam::{Affine3A, Quat, Vec3};
use std::path::{Path, PathBuf};

mod common;

// ---- scene construction ----

fn scene(shapes: Vec<Shape>, instances: Vec<Instance>) -> Scene {
    let objects = instances
        .into_iter()
        .enumerate()
        .map(|(i, instance)| Object {
            name: format!("Object {i}"),
            instance,
            material: 0,
            textures: Vec::new(),
            emission: None,
            flat_shading: false,
        })
        .collect();
    Scene {
        source: PathBuf::from("generated.xml"),
        background: Vec3::ZERO,
        background_texture: None,
        max_recursion_depth: 6,
        shadow_ray_epsilon: 1e-3,
        intersection_test_epsilon: 1e-6,
        backface_culling: false,
        cameras: Vec::new(),
        ambient_light: Vec3::ZERO,
        lights: Vec::new(),
        materials: Vec::new(),
        textures: Vec::new(),
        shapes,
        objects,
    }
}

fn placed(shape: u32, m: Affine3A) -> Instance {
    Instance {
        shape,
        object_to_world: m,
        motion: Vec3::ZERO,
    }
}

fn v3(rng: &mut Rng) -> Vec3 {
    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32())
}

fn rotation(rng: &mut Rng) -> Quat {
    let axis = (v3(rng) - 0.5).normalize_or(Vec3::Z);
    Quat::from_axis_angle(axis, rng.next_f32() * std::f32::consts::TAU)
}

/// `n` random triangles in the unit cube, edge scale `size`.
fn soup(rng: &mut Rng, n: usize, size: f32) -> TriangleMesh {
    let mut m = TriangleMesh::default();
    for i in 0..n as u32 {
        let c = v3(rng);
        for _ in 0..3 {
            m.positions.push(c + (v3(rng) - 0.5) * size);
        }
        m.indices.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    m
}

/// A closed axis-aligned box `[lo, hi]` of 12 triangles.
fn cube(lo: Vec3, hi: Vec3) -> TriangleMesh {
    let p = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut m = TriangleMesh {
        positions: (0..8).map(p).collect(),
        ..Default::default()
    };
    for [a, b, c, d] in quads {
        m.indices.push([a, b, c]);
        m.indices.push([a, c, d]);
    }
    m
}

// ---- checking ----

fn backends(s: &Scene) -> (BruteForce, Vec<Box<dyn Accel>>) {
    let inst = s.instances();
    let brute = BruteForce::new(&s.shapes, &inst).unwrap();
    #[allow(unused_mut)]
    let mut v: Vec<Box<dyn Accel>> = vec![Box::new(Bvh::new(&s.shapes, &inst).unwrap())];
    #[cfg(feature = "embree")]
    v.push(build(Backend::Embree, &s.shapes, &inst).unwrap());
    (brute, v)
}

/// Cross-checks every backend against brute force and asserts the documented
/// tolerances, exact occlusion consistency for brute and BVH, and that the
/// scene was not trivially empty.
fn check(s: &Scene, rays: usize, seed: u64) -> CrosscheckReport {
    let (brute, others) = backends(s);
    let refs: Vec<&dyn Accel> = others.iter().map(|b| b.as_ref()).collect();
    let report = crosscheck(s, &refs, Some(&brute), rays, seed);
    for a in &report.per_backend {
        eprintln!("{a}");
    }
    eprintln!("{report}");
    assert!(report.within_tolerance(), "{report:#?}");
    assert_eq!(report.reference_occluded_agree, 1.0);
    let bvh = &report.per_backend[0];
    assert_eq!(bvh.backend, "bvh");
    assert_eq!(bvh.occluded_agree, 1.0);
    assert!(
        bvh.both_hit > rays / 20,
        "too few hits to test anything: {bvh}"
    );
    for b in &others {
        check_occluded_batches(s, b.as_ref(), rays, seed);
    }
    report
}

/// `occluded_batch` (Embree: 16-wide occlusion packets), coherent and not,
/// agrees with the backend's own `intersect(..).is_some()` as closely as
/// single-ray `occluded` must, on random rays and on tiled camera rays.
fn check_occluded_batches(s: &Scene, a: &dyn Accel, rays: usize, seed: u64) {
    let set = BenchRays::new(s, rays, seed);
    for (kind, rays) in [("incoherent", &set.incoherent), ("camera", &set.camera)] {
        let hit: Vec<bool> = rays.iter().map(|r| a.intersect(r).is_some()).collect();
        for coherent in [false, true] {
            let mut blocked = vec![false; rays.len()];
            a.occluded_batch(rays, &mut blocked, coherent);
            let agree = blocked.iter().zip(&hit).filter(|(b, h)| b == h).count();
            let fraction = agree as f64 / rays.len().max(1) as f64;
            assert!(
                fraction >= OCCLUDED_AGREE_MIN,
                "{} {kind} occluded_batch(coherent={coherent}) agrees with intersect on {fraction}",
                a.name()
            );
        }
    }
}

/// No hit record may contain NaN, and barycentrics lie in the triangle.
fn assert_sane(a: &dyn Accel, rays: &[Ray]) {
    for r in rays {
        if let Some(h) = a.intersect(r) {
            assert!(h.t.is_finite() && h.t >= r.t_min && h.t <= r.t_max, "{h:?}");
            assert!(h.u >= 0.0 && h.v >= 0.0 && h.u + h.v <= 1.0 + 1e-6, "{h:?}");
        }
    }
}

// ---- generated scenes ----

#[test]
fn triangle_soup() {
    let mut rng = Rng::new(11, 0);
    let shapes = vec![
        Shape::Mesh(soup(&mut rng, 3000, 0.08)),
        Shape::Mesh(soup(&mut rng, 300, 0.6)), // large, heavily overlapping
    ];
    let s = scene(
        shapes,
        vec![placed(0, Affine3A::IDENTITY), placed(1, Affine3A::IDENTITY)],
    );
    let r = check(&s, 15_000, 1);
    assert!(r.hit_agree > 0.9995 && r.max_rel_t_err < 1e-4, "{r}");
}

#[test]
fn spheres_and_ellipsoids() {
    let mut rng = Rng::new(12, 0);
    let unit = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    });
    let mut shapes = vec![unit];
    let mut inst = Vec::new();
    for i in 0..60 {
        if i % 3 == 0 {
            shapes.push(Shape::Sphere(Sphere {
                center: v3(&mut rng) * 10.0,
                radius: 0.2 + rng.next_f32(),
            }));
            inst.push(placed(shapes.len() as u32 - 1, Affine3A::IDENTITY));
        } else {
            // Ellipsoid: non-uniform scale, rotation, translation of the unit sphere.
            let m = Affine3A::from_scale_rotation_translation(
                Vec3::new(0.2, 0.5, 1.5) * (0.5 + rng.next_f32()),
                rotation(&mut rng),
                v3(&mut rng) * 10.0,
            );
            inst.push(placed(0, m));
        }
    }
    check(&scene(shapes, inst), 30_000, 2);
}

#[test]
fn shared_shapes_under_composed_transforms() {
    // The loader flattens nested instances into composed transforms; many
    // objects share one mesh and one sphere prototype.
    let mut rng = Rng::new(13, 0);
    let shapes = vec![
        // Above BAKE_MAX_TRIANGLES: a shared object-space BVH (two levels).
        Shape::Mesh(soup(&mut rng, 300, 0.3)),
        // Below it: baked into the merged world-space BVH for every instance.
        Shape::Mesh(cube(Vec3::splat(-0.5), Vec3::splat(0.5))),
        Shape::Sphere(Sphere {
            center: Vec3::new(0.3, 0.0, 0.0),
            radius: 0.4,
        }),
    ];
    let mut inst = Vec::new();
    for i in 0..60u32 {
        let parent = Affine3A::from_scale_rotation_translation(
            Vec3::splat(0.5 + rng.next_f32()),
            rotation(&mut rng),
            v3(&mut rng) * 8.0,
        );
        let child = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.0, 0.3 + rng.next_f32(), 1.0),
            rotation(&mut rng),
            v3(&mut rng),
        );
        inst.push(placed(i % 3, parent * child));
    }
    check(&scene(shapes, inst), 20_000, 3);
}

#[test]
fn degenerate_and_axis_aligned_triangles() {
    let mut rng = Rng::new(14, 0);
    // A 20 × 20 grid of axis-aligned quads on z = 0 (flat boxes everywhere),
    // axis-aligned walls, and degenerate triangles mixed in.
    let mut m = TriangleMesh::default();
    let mut degenerate = Vec::new();
    for i in 0..20 {
        for j in 0..20 {
            let b = m.positions.len() as u32;
            let (x, y) = (i as f32 * 0.1, j as f32 * 0.1);
            m.positions.extend([
                Vec3::new(x, y, 0.0),
                Vec3::new(x + 0.1, y, 0.0),
                Vec3::new(x + 0.1, y + 0.1, 0.0),
                Vec3::new(x, y + 0.1, 0.0),
            ]);
            m.indices.push([b, b + 1, b + 2]);
            m.indices.push([b, b + 2, b + 3]);
            // Zero-area: a repeated vertex, and three collinear points.
            degenerate.push(m.indices.len() as u32);
            m.indices.push([b, b, b + 2]);
            degenerate.push(m.indices.len() as u32);
            let c = m.positions.len() as u32;
            m.positions.extend([
                Vec3::new(x, y, 0.5),
                Vec3::new(x + 0.05, y + 0.05, 0.5),
                Vec3::new(x + 0.1, y + 0.1, 0.5),
            ]);
            m.indices.push([c, c + 1, c + 2]);
        }
    }
    let walls = cube(Vec3::new(0.0, 0.0, -1.0), Vec3::new(2.0, 2.0, 1.0));
    let s = scene(
        vec![Shape::Mesh(m), Shape::Mesh(walls)],
        vec![placed(0, Affine3A::IDENTITY), placed(1, Affine3A::IDENTITY)],
    );
    check(&s, 30_000, 4);
    // Rays along the grid lines and exactly in the planes of the flat quads.
    let (brute, others) = backends(&s);
    let mut rays = Vec::new();
    for k in 0..2000 {
        let o = Vec3::new(0.2 + rng.next_f32() * 1.6, 0.2 + rng.next_f32() * 1.6, 0.9);
        let d = if k % 2 == 0 {
            Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, -5.0) * 0.2
        } else {
            Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, 0.0) // in z = 0.9
        };
        rays.push(Ray::new(o, d));
        rays.push(Ray::new(Vec3::new(o.x, o.y, 0.0), d.with_z(0.0))); // in z = 0
    }
    for a in others
        .iter()
        .map(|b| b.as_ref())
        .chain([&brute as &dyn Accel])
    {
        assert_sane(a, &rays);
        for r in &rays {
            if let Some(h) = a.intersect(r)
                && h.object == 0
            {
                assert!(
                    !degenerate.contains(&h.prim),
                    "{} hit degenerate {h:?}",
                    a.name()
                );
            }
        }
    }
    // Straight down onto the grid: everything hits the plane at t = 0.9.
    for a in &others {
        for r in rays.iter().step_by(4) {
            let h = a.intersect(r).expect("grid hit");
            assert_eq!(h.object, 0);
            assert!((h.t - 0.9).abs() < 1e-5, "{h:?}"); // t in units of |d|: z drops by 1 per unit
        }
    }
}

#[test]
fn rays_leaving_surfaces() {
    // Closed convex shapes: from a surface point, outward rays escape the
    // shape and inward rays hit its far side.
    let make = |x: f32| {
        let shapes = vec![
            Shape::Mesh(cube(Vec3::splat(-1.0), Vec3::splat(1.0))),
            Shape::Sphere(Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
            }),
        ];
        let ellipsoid = Affine3A::from_scale_rotation_translation(
            Vec3::new(2.0, 1.0, 0.5),
            Quat::from_rotation_x(0.7),
            Vec3::new(x, 0.0, 0.0),
        );
        let inst = vec![
            placed(0, Affine3A::from_rotation_z(0.3)),
            placed(1, ellipsoid),
        ];
        scene(shapes, inst)
    };
    // Far apart, so a ray aimed at one object's centre meets it first.
    let s = make(50.0);
    let (brute, others) = backends(&s);
    let mut rng = Rng::new(15, 0);
    for a in others
        .iter()
        .map(|b| b.as_ref())
        .chain([&brute as &dyn Accel])
    {
        for k in 0..2000 {
            let (target, object) = if k % 2 == 0 {
                (Vec3::ZERO, 0)
            } else {
                (Vec3::new(50.0, 0.0, 0.0), 1)
            };
            let from = target + (v3(&mut rng) - 0.5).normalize() * 10.0;
            let h = a
                .intersect(&Ray::new(from, target - from))
                .expect("aimed at the centre");
            assert_eq!(h.object, object);
            let p = from + (target - from) * h.t;
            let inward = (target - p).normalize();
            let out = Ray {
                t_min: 1e-4,
                ..Ray::new(p, -inward)
            };
            let back = Ray {
                t_min: 1e-4,
                ..Ray::new(p, inward)
            };
            if let Some(x) = a.intersect(&out) {
                assert_ne!(
                    x.object,
                    object,
                    "{}: outward ray re-hit its surface",
                    a.name()
                );
            }
            let far = a.intersect(&back).expect("inward ray hits the far side");
            assert_eq!(far.object, object);
            assert!(far.t > 0.2, "{}: {far:?}", a.name());
        }
    }
    check(&make(3.5), 20_000, 5);
}

#[test]
fn moving_instances() {
    let mut rng = Rng::new(16, 0);
    let shapes = vec![
        Shape::Mesh(soup(&mut rng, 500, 0.15)),
        Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 0.3,
        }),
    ];
    let mut inst = Vec::new();
    for i in 0..80u32 {
        let m = Affine3A::from_scale_rotation_translation(
            Vec3::splat(1.5),
            rotation(&mut rng),
            v3(&mut rng) * 6.0,
        );
        inst.push(Instance {
            shape: i % 2,
            object_to_world: m,
            motion: if i % 4 < 2 {
                (v3(&mut rng) - 0.5) * 3.0
            } else {
                Vec3::ZERO
            },
        });
    }
    // One fast mover with a known path: the ray hits it only late in the shutter.
    inst.push(Instance {
        shape: 1,
        object_to_world: Affine3A::from_translation(Vec3::new(12.0, 0.0, 0.0)),
        motion: Vec3::new(0.0, 10.0, 0.0),
    });
    let s = scene(shapes, inst);
    check(&s, 30_000, 6);
    let (_, others) = backends(&s);
    let probe = |time: f32| Ray {
        time,
        ..Ray::new(Vec3::new(12.0, 8.0, -5.0), Vec3::Z)
    };
    for a in &others {
        assert!(a.intersect(&probe(0.1)).is_none(), "{}", a.name());
        let h = a
            .intersect(&probe(0.8))
            .expect("the mover is there at time 0.8");
        assert_eq!(h.object, 80);
        assert!(a.occluded(&probe(0.8)) && !a.occluded(&probe(0.1)));
    }
}

#[test]
fn empty_and_degenerate_only_scenes() {
    let flat = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    };
    let cases = [
        scene(Vec::new(), Vec::new()),
        scene(vec![Shape::Mesh(flat)], vec![placed(0, Affine3A::IDENTITY)]),
        scene(
            vec![Shape::Mesh(TriangleMesh::default())],
            vec![placed(0, Affine3A::IDENTITY)],
        ),
    ];
    for s in &cases {
        let (brute, others) = backends(s);
        let rays = ember::diagnostics::raygen::random_rays(
            -Vec3::ONE,
            Vec3::ONE * 2.0,
            2000,
            &mut Rng::new(1, 1),
        );
        for a in others
            .iter()
            .map(|b| b.as_ref())
            .chain([&brute as &dyn Accel])
        {
            for r in &rays {
                assert!(a.intersect(r).is_none() && !a.occluded(r), "{}", a.name());
            }
        }
        let refs: Vec<&dyn Accel> = others.iter().map(|b| b.as_ref()).collect();
        let report = crosscheck(s, &refs, Some(&brute), 3000, 7);
        assert!(report.within_tolerance(), "{report:?}");
    }
}

#[test]
fn bad_input_is_an_error() {
    let bad_index = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    };
    let nan = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::NAN],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    };
    let squashed = Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0)); // singular
    let bad_sphere = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 0.0,
    });
    let mut all = vec![Backend::Brute, Backend::Bvh];
    if cfg!(feature = "embree") {
        all.push(Backend::Embree);
    }
    for b in all {
        let ok = Shape::Mesh(cube(Vec3::ZERO, Vec3::ONE));
        assert!(build(b, std::slice::from_ref(&ok), &[placed(0, squashed)]).is_err());
        assert!(
            build(
                b,
                std::slice::from_ref(&bad_sphere),
                &[placed(0, Affine3A::IDENTITY)]
            )
            .is_err()
        );
        let moving_bad = Instance {
            motion: Vec3::new(f32::NAN, 0.0, 0.0),
            ..placed(0, Affine3A::IDENTITY)
        };
        assert!(build(b, &[ok], &[moving_bad]).is_err());
        assert!(
            build(
                b,
                &[Shape::Mesh(bad_index.clone())],
                &[placed(0, Affine3A::IDENTITY)]
            )
            .is_err()
        );
        assert!(
            build(
                b,
                &[Shape::Mesh(nan.clone())],
                &[placed(0, Affine3A::IDENTITY)]
            )
            .is_err()
        );
        assert!(build(b, &[], &[placed(0, Affine3A::IDENTITY)]).is_err());
        let inf = Affine3A::from_translation(Vec3::new(f32::INFINITY, 0.0, 0.0));
        let ok = Shape::Mesh(cube(Vec3::ZERO, Vec3::ONE));
        assert!(build(b, &[ok], &[placed(0, inf)]).is_err());
    }
}

#[test]
fn camera_rays_and_display() {
    let mut rng = Rng::new(17, 0);
    let mut s = scene(
        vec![Shape::Mesh(soup(&mut rng, 2000, 0.1))],
        vec![placed(0, Affine3A::IDENTITY)],
    );
    for left_handed in [false, true] {
        s.cameras = vec![CameraDesc {
            id: "1".into(),
            position: Vec3::new(0.5, 0.5, 3.0),
            gaze: Vec3::NEG_Z,
            up: Vec3::Y,
            near_plane: [-0.2, 0.2, -0.2, 0.2],
            near_distance: 1.0,
            width: 64,
            height: 64,
            samples: 1,
            image_name: "x.png".into(),
            left_handed,
            aperture_size: 0.0,
            focus_distance: 1.0,
            tonemap: None,
            integrator: Default::default(),
        }];
        let r = check(&s, 9000, 8);
        let line = r.to_string();
        assert!(
            line.starts_with(&format!("crosscheck rays={} hit_agree=", r.rays)),
            "{line}"
        );
        assert!(line.contains(" prim_agree=") && line.contains(" max_rel_t_err="));
        assert_eq!(r.camera_rays, 3000);
        assert!(r.surface_rays > 1000, "camera looks at the soup: {r:?}");
    }
}

// ---- the checker itself must be able to fail ----

/// Wraps a correct backend and corrupts its answers in one way.
struct Faulty<'a> {
    inner: &'a dyn Accel,
    fault: Fault,
}

#[derive(Clone, Copy, Debug)]
enum Fault {
    SwapUv,
    WrongPrim,
    DropEvery50th,
}

impl Accel for Faulty<'_> {
    fn intersect(&self, ray: &Ray) -> Option<ember::accel::Hit> {
        let mut h = self.inner.intersect(ray)?;
        match self.fault {
            Fault::SwapUv => std::mem::swap(&mut h.u, &mut h.v),
            Fault::WrongPrim => h.prim ^= 1,
            Fault::DropEvery50th => {
                // Deterministic per ray: drop hits whose t has low mantissa bits 0.
                if h.t.to_bits() % 50 == 0 {
                    return None;
                }
            }
        }
        Some(h)
    }
    fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }
    fn name(&self) -> &'static str {
        "faulty"
    }
}

#[test]
fn crosscheck_detects_faults() {
    let mut rng = Rng::new(18, 0);
    let s = scene(
        vec![Shape::Mesh(soup(&mut rng, 1000, 0.1))],
        vec![placed(0, Affine3A::from_rotation_y(0.4))],
    );
    let (brute, others) = backends(&s);
    for fault in [Fault::SwapUv, Fault::WrongPrim, Fault::DropEvery50th] {
        let f = Faulty {
            inner: others[0].as_ref(),
            fault,
        };
        let r = crosscheck(&s, &[&f], Some(&brute), 6000, 10);
        let a = &r.per_backend[0];
        eprintln!("{fault:?}: {a}");
        assert!(!r.within_tolerance(), "{fault:?} went unnoticed: {a}");
        match fault {
            Fault::SwapUv => assert!(a.consistent < 0.5 && a.prim_agree == 1.0, "{a}"),
            Fault::WrongPrim => assert!(a.prim_agree < 0.01 && a.coincident < 0.01, "{a}"),
            Fault::DropEvery50th => assert!(a.hit_agree < 0.999, "{a}"),
        }
    }
}

// ---- course scenes ----

fn xml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            xml_files(&p, out);
        } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("xml")) {
            out.push(p);
        }
    }
}

#[test]
fn course_scenes() {
    let Some(root) = common::shared::scenes_root() else {
        return;
    };
    let mut files = Vec::new();
    xml_files(&root, &mut files);
    files.sort();
    let (mut checked, mut failed) = (0, Vec::new());
    for f in &files {
        let loaded = std::panic::catch_unwind(|| {
            ember::scene::load(f, &ember::scene::LoadOptions::default())
        });
        let Ok(Ok(loaded)) = loaded else {
            eprintln!("skipping {}: does not load", f.display());
            continue;
        };
        let s = loaded.scene;
        let tris = s.triangle_count().max(1);
        // Brute force costs rays × triangles; keep each scene to ~2e8 tests.
        let rays = (200_000_000 / tris).clamp(300, 3000);
        let (brute, others) = backends(&s);
        let refs: Vec<&dyn Accel> = others.iter().map(|b| b.as_ref()).collect();
        let r = crosscheck(&s, &refs, Some(&brute), rays, 9);
        eprintln!("{}: {} triangles: {r}", f.display(), tris);
        checked += 1;
        if !r.within_tolerance() {
            failed.push(format!("{}: {r:?}", f.display()));
        }
    }
    eprintln!("checked {checked} of {} scene files", files.len());
    assert!(failed.is_empty(), "{failed:#?}");
}
