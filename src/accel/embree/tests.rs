//! Analytic tests of the Embree backend (run on Embree 3 and on Embree 4).

use super::*;
use crate::geometry::{Sphere, TriangleMesh};
use crate::math::Rng;
use glam::{Affine3A, Vec3};

mod packets;
mod random;
mod wrapper;

const EPS: f32 = 1e-5;

/// The triangle (0,0,z), (1,0,z), (0,1,z): a hit at (x, y, z) has u = x, v = y.
pub(super) fn triangle_at(z: f32) -> TriangleMesh {
    TriangleMesh {
        positions: vec![
            Vec3::new(0.0, 0.0, z),
            Vec3::new(1.0, 0.0, z),
            Vec3::new(0.0, 1.0, z),
        ],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    }
}

/// The unit square [0,1]² at z = 0 as two triangles: 0 below the diagonal
/// x + y = 1, 1 above it.
fn quad() -> TriangleMesh {
    TriangleMesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ],
        indices: vec![[0, 1, 2], [3, 2, 1]],
        ..Default::default()
    }
}

pub(super) fn sphere(center: Vec3, radius: f32) -> Shape {
    Shape::Sphere(Sphere { center, radius })
}

pub(super) fn placed(shape: u32, object_to_world: Affine3A) -> Instance {
    Instance {
        shape,
        object_to_world,
        motion: Vec3::ZERO,
    }
}

pub(super) fn build(shapes: &[Shape], instances: &[Instance]) -> EmbreeAccel {
    EmbreeAccel::new(shapes, instances, Traversal::Robust).expect("valid scene builds")
}

fn ray(origin: [f32; 3], dir: [f32; 3]) -> Ray {
    Ray::new(Vec3::from(origin), Vec3::from(dir))
}

fn down_at(x: f32, y: f32) -> Ray {
    ray([x, y, 1.0], [0.0, 0.0, -1.0])
}

fn assert_close(a: f32, b: f32, what: &str) {
    assert!(
        (a - b).abs() <= EPS * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn triangle_hit_reports_t_u_v_in_embree_convention() {
    let a = build(
        &[Shape::Mesh(triangle_at(0.0))],
        &[placed(0, Affine3A::IDENTITY)],
    );
    // dir of length 2: t is in multiples of dir.
    let h = a
        .intersect(&ray([0.25, 0.125, 1.0], [0.0, 0.0, -2.0]))
        .expect("hit");
    assert_close(h.t, 0.5, "t");
    assert_close(h.u, 0.25, "u");
    assert_close(h.v, 0.125, "v");
    assert_eq!((h.object, h.prim), (0, 0));
    assert_eq!(a.name(), "embree");
}

#[test]
fn prim_is_the_triangle_index() {
    let a = build(&[Shape::Mesh(quad())], &[placed(0, Affine3A::IDENTITY)]);
    assert_eq!(a.intersect(&down_at(0.2, 0.2)).unwrap().prim, 0);
    let h = a.intersect(&down_at(0.9, 0.7)).unwrap();
    assert_eq!(h.prim, 1);
    // Triangle 1 is (p3, p2, p1): the point is (1-u-v)·p3 + u·p2 + v·p1.
    let p = (1.0 - h.u - h.v) * Vec3::new(1.0, 1.0, 0.0)
        + h.u * Vec3::new(0.0, 1.0, 0.0)
        + h.v * Vec3::new(1.0, 0.0, 0.0);
    assert!((p - Vec3::new(0.9, 0.7, 0.0)).length() < 1e-5, "{p}");
}

#[test]
fn miss_is_none_and_not_occluded() {
    let a = build(
        &[Shape::Mesh(triangle_at(0.0))],
        &[placed(0, Affine3A::IDENTITY)],
    );
    for r in [
        down_at(0.8, 0.8),
        down_at(-0.1, 0.5),
        ray([0.2, 0.2, 1.0], [0.0, 0.0, 1.0]),
    ] {
        assert_eq!(a.intersect(&r), None, "{r:?}");
        assert!(!a.occluded(&r));
    }
}

#[test]
fn empty_scene_and_empty_mesh_are_misses() {
    let a = build(&[], &[]);
    assert_eq!(a.intersect(&down_at(0.2, 0.2)), None);
    let shapes = [
        Shape::Mesh(TriangleMesh::default()),
        Shape::Mesh(triangle_at(0.0)),
    ];
    let moved = Affine3A::from_translation(Vec3::new(0.0, 0.0, 0.5));
    let a = build(
        &shapes,
        &[
            placed(0, Affine3A::IDENTITY),
            placed(0, moved),
            placed(1, Affine3A::IDENTITY),
        ],
    );
    assert_eq!(a.intersect(&down_at(0.2, 0.2)).unwrap().object, 2);
}

#[test]
fn t_min_and_t_max_bound_the_hit() {
    // Two triangles on the ray: t = 1 (z = 0) and t = 2 (z = -1).
    let shapes = [
        Shape::Mesh(triangle_at(0.0)),
        Shape::Mesh(triangle_at(-1.0)),
    ];
    let a = build(
        &shapes,
        &[placed(0, Affine3A::IDENTITY), placed(1, Affine3A::IDENTITY)],
    );
    let mut r = down_at(0.25, 0.25);
    assert_eq!(a.intersect(&r).unwrap().object, 0);
    r.t_min = 1.001;
    let h = a.intersect(&r).unwrap();
    assert_eq!(h.object, 1);
    assert_close(h.t, 2.0, "t behind t_min");
    r.t_max = 1.999;
    assert_eq!(a.intersect(&r), None);
    assert!(!a.occluded(&r));
    r.t_min = 0.0;
    r.t_max = 0.999;
    assert_eq!(a.intersect(&r), None);
    r.t_max = 1.001;
    assert_eq!(a.intersect(&r).unwrap().object, 0);
    assert!(a.occluded(&r));
}

#[test]
fn negative_t_min_acts_as_zero_and_nan_rays_miss() {
    let a = build(
        &[Shape::Mesh(triangle_at(0.0))],
        &[placed(0, Affine3A::IDENTITY)],
    );
    // Origin below the triangle, looking down: the hit is behind (t = -1).
    let mut r = ray([0.25, 0.25, -1.0], [0.0, 0.0, -1.0]);
    r.t_min = -5.0;
    assert_eq!(a.intersect(&r), None);
    let bad = ray([f32::NAN, 0.25, 1.0], [0.0, 0.0, -1.0]);
    assert_eq!(a.intersect(&bad), None);
    assert!(!a.occluded(&bad));
    let mut backwards = down_at(0.25, 0.25);
    backwards.t_min = 3.0;
    backwards.t_max = 2.0;
    assert_eq!(a.intersect(&backwards), None);
}

/// Spheres are answered by Ember's analytic test (user geometry, `sphere.rs`):
/// single rays and packets give the same `t` as `brute::intersect_sphere`,
/// bit for bit, also for rays grazing the sphere's silhouette at the faces of
/// its bounding box (which the callbacks' padded bounds must not cull), and
/// miss where it misses.
#[test]
fn spheres_answer_with_the_analytic_test_bit_for_bit() {
    let spheres = [
        Sphere {
            center: Vec3::new(0.3, -1.2, 2.0),
            radius: 1.7,
        },
        Sphere {
            center: Vec3::new(1e3, 2e3, -5e2),
            radius: 0.25,
        },
    ];
    let shapes: Vec<Shape> = spheres.iter().map(|s| Shape::Sphere(*s)).collect();
    let instances = [placed(0, Affine3A::IDENTITY), placed(1, Affine3A::IDENTITY)];
    let a = build(&shapes, &instances);
    let mut rng = Rng::new(7, 3);
    let mut rays = Vec::new();
    for s in &spheres {
        for _ in 0..400 {
            // Aimed at a random point near the silhouette seen along z, from
            // far away: half of these graze just inside, half just outside.
            let angle = rng.next_f32() * std::f32::consts::TAU;
            let rim = 1.0 + (rng.next_f32() - 0.5) * 2e-6;
            let offset = Vec3::new(angle.cos(), angle.sin(), 0.0) * s.radius * rim;
            let mut r = ray(
                (s.center + offset + Vec3::Z * 50.0).into(),
                [0.0, 0.0, -1.0],
            );
            r.t_min = 1e-3;
            rays.push(r);
            // And a random ray from inside (refraction's case).
            let d = Vec3::new(
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
            );
            rays.push(ray((s.center + d * s.radius).into(), (d + Vec3::X).into()));
        }
    }
    // Packets, coherent and not, call the callbacks 16 or 8 lanes at a time
    // (`sphere::packet_roots`); single rays one at a time. Each packet width
    // is checked on its own: a CPU without native 16-wide packets gets 8-lane
    // callbacks from the halves, and whatever its library makes of 16.
    let mut a = a;
    let mut hits = 0;
    for width in [
        PacketWidth::Sixteen,
        PacketWidth::TwoEights,
        PacketWidth::Single,
    ] {
        a.set_packet_width(width);
        let mut packed = vec![None; rays.len()];
        a.intersect_batch(&rays, &mut packed, true);
        let mut incoherent = vec![None; rays.len()];
        a.intersect_batch(&rays, &mut incoherent, false);
        let mut blocked = vec![false; rays.len()];
        a.occluded_batch(&rays, &mut blocked, false);
        hits = 0;
        for (i, r) in rays.iter().enumerate() {
            let want = spheres
                .iter()
                .enumerate()
                .filter_map(|(k, s)| {
                    crate::accel::brute::intersect_sphere(r, s, r.t_max).map(|t| (t, k))
                })
                .min_by(|x, y| x.0.total_cmp(&y.0));
            let got = a.intersect(r).map(|h| (h.t, h.object as usize));
            assert_eq!(got, want, "ray {i}: {r:?}");
            let t_object = |h: Option<Hit>| h.map(|h| (h.t, h.object as usize));
            assert_eq!(t_object(packed[i]), want, "{width:?} packet, ray {i}");
            assert_eq!(
                t_object(incoherent[i]),
                want,
                "{width:?} incoherent packet, ray {i}"
            );
            assert_eq!(a.occluded(r), want.is_some(), "occluded, ray {i}");
            assert_eq!(
                blocked[i],
                want.is_some(),
                "{width:?} occlusion packet, ray {i}"
            );
            hits += want.is_some() as usize;
        }
    }
    assert!(
        hits > rays.len() / 2 + 100 && hits < rays.len() - 100,
        "{hits} hits"
    );
}

#[test]
fn sphere_from_outside_and_from_inside() {
    let shapes = [sphere(Vec3::new(0.0, 0.0, 0.0), 2.0)];
    let shifted = Affine3A::from_translation(Vec3::new(10.0, 0.0, 0.0));
    // Object 0 sits directly in the top-level scene, object 1 in a prototype.
    let a = build(
        &shapes,
        &[placed(0, Affine3A::IDENTITY), placed(0, shifted)],
    );
    for (object, cx) in [(0, 0.0), (1, 10.0)] {
        let h = a.intersect(&ray([cx, 0.0, 5.0], [0.0, 0.0, -1.0])).unwrap();
        assert_close(h.t, 3.0, "outside");
        assert_eq!((h.object, h.prim, h.u, h.v), (object, 0, 0.0, 0.0));
        // From the centre: the far side at distance r.
        let h = a.intersect(&ray([cx, 0.0, 0.0], [0.0, 0.0, -1.0])).unwrap();
        assert_close(h.t, 2.0, "inside, centre");
        assert_eq!(h.object, object);
        // Off-centre inside, as a refracted ray starts just past the surface.
        let h = a.intersect(&ray([cx, 1.0, 0.0], [0.0, 0.0, 1.0])).unwrap();
        assert_close(h.t, 3f32.sqrt(), "inside, off centre");
        let mut r = ray([cx, 0.0, 1.9999], [0.0, 0.0, -1.0]);
        r.t_min = 1e-3;
        assert_close(
            a.intersect(&r).unwrap().t,
            3.9999,
            "just inside the near side",
        );
    }
}

#[test]
fn ellipsoid_through_non_uniform_instance() {
    let xf = Affine3A::from_translation(Vec3::new(10.0, 0.0, 0.0))
        * Affine3A::from_scale(Vec3::new(2.0, 1.0, 0.5));
    let a = build(&[sphere(Vec3::ZERO, 1.0)], &[placed(0, xf)]);
    let h = a
        .intersect(&ray([10.0, 0.0, 5.0], [0.0, 0.0, -1.0]))
        .unwrap();
    assert_close(h.t, 4.5, "top of the z semi-axis 0.5");
    let h = a.intersect(&ray([0.0, 0.0, 0.0], [1.0, 0.0, 0.0])).unwrap();
    assert_close(h.t, 8.0, "x semi-axis 2");
    let h = a
        .intersect(&ray([10.0, 0.0, 0.0], [0.0, 1.0, 0.0]))
        .unwrap();
    assert_close(h.t, 1.0, "inside, y semi-axis 1");
    // (11.9, 0, 0) lies inside; (10, 0, 0.6) does not.
    assert!(
        a.intersect(&ray([11.9, -5.0, 0.0], [0.0, 1.0, 0.0]))
            .is_some()
    );
    assert!(
        a.intersect(&ray([10.0, -5.0, 0.6], [0.0, 1.0, 0.0]))
            .is_none()
    );
    assert_eq!(a.prototype_count(), 1);
}

#[test]
fn instances_share_one_prototype_and_report_their_own_index() {
    let t = |x: f32| Affine3A::from_translation(Vec3::new(x, 0.0, 0.0));
    let shapes = [
        sphere(Vec3::new(0.0, 0.0, -3.0), 0.5),
        Shape::Mesh(triangle_at(0.0)),
    ];
    let instances = [
        placed(0, Affine3A::IDENTITY), // direct, no prototype
        placed(1, t(5.0)),
        placed(1, Affine3A::IDENTITY), // direct copy of shape 1
        placed(1, t(-5.0)),
        placed(
            1,
            Affine3A::from_rotation_z(std::f32::consts::PI) * t(-10.0),
        ),
    ];
    let a = build(&shapes, &instances);
    assert_eq!(a.prototype_count(), 1, "shape 1 is instanced three times");
    for (x, object) in [(5.25, 1), (0.25, 2), (-4.75, 3), (9.75, 4)] {
        let h = a.intersect(&down_at(x, 0.25 * if object == 4 { -1.0 } else { 1.0 }));
        let h = h.unwrap_or_else(|| panic!("object {object} at x = {x}"));
        assert_eq!(h.object, object, "x = {x}");
        assert_eq!(h.prim, 0);
        // Barycentrics are in the prototype's own (object-space) frame.
        assert_close(h.u, 0.25, "u");
        assert_close(h.v, 0.25, "v");
    }
    let h = a
        .intersect(&ray([0.0, 0.0, -1.0], [0.0, 0.0, -1.0]))
        .unwrap();
    assert_eq!(h.object, 0);
    assert_close(h.t, 1.5, "sphere below");
}

/// A still mesh only one instance uses is moved to world space (no
/// prototype), and answers as the same mesh entered through an instance does:
/// same object, triangle and barycentrics (object-space), `t` to rounding.
#[test]
fn a_mesh_placed_once_is_flattened_and_hits_as_its_instance_does() {
    let xf = Affine3A::from_translation(Vec3::new(0.3, -0.2, 0.1))
        * Affine3A::from_rotation_z(0.4)
        * Affine3A::from_scale(Vec3::new(2.0, 1.5, 1.0));
    let once = build(&[Shape::Mesh(quad())], &[placed(0, xf)]);
    assert_eq!(once.prototype_count(), 0, "flattened");
    // The same quad used twice (the other copy far away) stays instanced.
    let far = Affine3A::from_translation(Vec3::new(100.0, 0.0, 0.0));
    let twice = build(&[Shape::Mesh(quad())], &[placed(0, xf), placed(0, far)]);
    assert_eq!(twice.prototype_count(), 1, "instanced");
    let mut rng = Rng::new(5, 1);
    let mut hits = 0;
    for _ in 0..2000 {
        let (x, y) = (rng.next_f32() * 3.0 - 0.5, rng.next_f32() * 3.0 - 0.5);
        let r = down_at(x, y);
        match (once.intersect(&r), twice.intersect(&r)) {
            (Some(a), Some(b)) => {
                hits += 1;
                assert_eq!((a.object, a.prim), (b.object, b.prim), "at ({x}, {y})");
                assert_close(a.t, b.t, "t");
                assert!(
                    (a.u - b.u).abs() < 1e-4 && (a.v - b.v).abs() < 1e-4,
                    "uv at ({x}, {y})"
                );
            }
            (None, None) => {}
            (a, b) => {
                // Only a ray grazing an edge may differ.
                let Some(h) = a.or(b) else { unreachable!() };
                let (u, v) = (h.u, h.v);
                let edge = u.min(v).min(1.0 - u - v);
                assert!(edge < 1e-4, "at ({x}, {y}): {a:?} vs {b:?}");
            }
        }
    }
    assert!(
        hits > 300,
        "the quad covers part of the square: {hits} hits"
    );
}

/// A placement whose moved vertices overflow `f32` is left to Embree's
/// instance transform rather than flattened into infinities.
#[test]
fn a_mesh_that_would_overflow_in_world_space_stays_instanced() {
    let mut big = quad();
    for p in &mut big.positions {
        *p *= 3e30;
    }
    let xf = Affine3A::from_scale(Vec3::splat(1e12));
    let a = build(&[Shape::Mesh(big)], &[placed(0, xf)]);
    assert_eq!(a.prototype_count(), 1, "kept as an instance");
}

#[test]
fn motion_blur_moves_the_instance_over_the_shutter() {
    let shapes = [
        Shape::Mesh(triangle_at(0.0)),
        sphere(Vec3::new(0.0, 5.0, 0.0), 0.5),
    ];
    let moving = |shape| Instance {
        shape,
        object_to_world: Affine3A::IDENTITY, // identity, but moving: still instanced
        motion: Vec3::new(10.0, 0.0, 0.0),
    };
    let a = build(&shapes, &[moving(0), moving(1)]);
    let at = |x: f32, y: f32, time: f32| Ray {
        time,
        ..down_at(x, y)
    };
    assert_eq!(a.intersect(&at(0.25, 0.25, 0.0)).map(|h| h.object), Some(0));
    assert_eq!(a.intersect(&at(0.25, 0.25, 1.0)), None);
    assert!(!a.occluded(&at(0.25, 0.25, 1.0)));
    assert_eq!(a.intersect(&at(10.25, 0.25, 0.0)), None);
    let h = a.intersect(&at(10.25, 0.25, 1.0)).unwrap();
    assert_eq!(h.object, 0);
    assert_close(h.u, 0.25, "u at time 1");
    assert_eq!(a.intersect(&at(5.25, 0.25, 0.5)).map(|h| h.object), Some(0));
    assert_eq!(a.intersect(&at(0.0, 5.0, 0.0)).map(|h| h.object), Some(1));
    assert_eq!(a.intersect(&at(10.0, 5.0, 1.0)).map(|h| h.object), Some(1));
    assert_eq!(a.intersect(&at(10.0, 5.0, 0.0)), None);
    // Times outside the shutter are clamped to it.
    assert_eq!(
        a.intersect(&at(10.25, 0.25, 7.0)).map(|h| h.object),
        Some(0)
    );
    assert_eq!(
        a.intersect(&at(0.25, 0.25, f32::NAN)).map(|h| h.object),
        Some(0)
    );
    assert_eq!(a.prototype_count(), 2);
}

#[test]
fn invalid_input_is_an_error_not_ub() {
    let expect_invalid =
        |shapes: &[Shape], instances: &[Instance], needle: &str| match EmbreeAccel::new(
            shapes,
            instances,
            Traversal::Robust,
        ) {
            Err(AccelError::InvalidGeometry(msg)) => {
                assert!(msg.contains(needle), "{msg:?} lacks {needle:?}")
            }
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("accepted bad input ({needle})"),
        };
    let id = [placed(0, Affine3A::IDENTITY)];
    let mut nan = triangle_at(0.0);
    nan.positions[1].y = f32::NAN;
    expect_invalid(&[Shape::Mesh(nan)], &id, "vertex 1");
    let mut inf = triangle_at(0.0);
    inf.positions[2].x = f32::INFINITY;
    expect_invalid(&[Shape::Mesh(inf)], &id, "vertex 2");
    let mut bad_index = triangle_at(0.0);
    bad_index.indices.push([0, 1, 3]);
    expect_invalid(&[Shape::Mesh(bad_index)], &id, "triangle 1 uses vertex 3");
    for r in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        expect_invalid(&[sphere(Vec3::ZERO, r)], &id, "radius");
    }
    expect_invalid(&[sphere(Vec3::splat(f32::NAN), 1.0)], &id, "centre");
    let tri = [Shape::Mesh(triangle_at(0.0))];
    expect_invalid(
        &tri,
        &[placed(1, Affine3A::IDENTITY)],
        "shape 1 does not exist",
    );
    let nan_xf = Affine3A::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
    expect_invalid(&tri, &[placed(0, nan_xf)], "instance 0");
    let mut inf_xf = Affine3A::IDENTITY;
    inf_xf.matrix3.y_axis.z = f32::INFINITY;
    let two = [placed(0, Affine3A::IDENTITY), placed(0, inf_xf)];
    expect_invalid(&tri, &two, "instance 1");
    let mut fast = placed(0, Affine3A::IDENTITY);
    fast.motion = Vec3::new(0.0, f32::INFINITY, 0.0);
    expect_invalid(&tri, &[fast], "instance 0");
}

#[test]
fn singular_instances_are_rejected() {
    // The rule every backend shares (accel::validate::check_instance): a transform that
    // flattens its shape is an input error, caught before Embree would invert it.
    let shapes = [sphere(Vec3::ZERO, 1.0), Shape::Mesh(quad())];
    let flat = Affine3A::from_scale(Vec3::new(1.0, 1.0, 0.0));
    for shape in 0..2 {
        let r = EmbreeAccel::new(&shapes, &[placed(shape, flat)], Traversal::Robust);
        assert!(
            matches!(r, Err(AccelError::InvalidGeometry(_))),
            "shape {shape}"
        );
    }
    assert!(
        EmbreeAccel::new(
            &shapes,
            &[placed(0, Affine3A::from_translation(Vec3::Z * -5.0))],
            Traversal::Robust,
        )
        .is_ok()
    );
}

#[test]
fn accel_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<EmbreeAccel>();
    check::<Scene>();
    check::<Device>();
}

#[test]
fn a_thousand_instances_of_one_sphere_share_one_prototype() {
    let instances: Vec<Instance> = (0..1000)
        .map(|i| {
            let (x, y) = ((i % 40) as f32 * 3.0, (i / 40) as f32 * 3.0);
            placed(0, Affine3A::from_translation(Vec3::new(x, y, 0.0)))
        })
        .collect();
    let a = build(&[sphere(Vec3::ZERO, 1.0)], &instances);
    assert_eq!(a.prototype_count(), 1);
    for i in [0u32, 1, 39, 40, 517, 999] {
        let (x, y) = ((i % 40) as f32 * 3.0, (i / 40) as f32 * 3.0);
        let h = a
            .intersect(&ray([x + 0.5, y, 5.0], [0.0, 0.0, -1.0]))
            .unwrap();
        assert_eq!(h.object, i);
        assert_close(h.t, 5.0 - 0.75f32.sqrt(), "t");
    }
    assert_eq!(a.intersect(&ray([1.5, 1.5, 5.0], [0.0, 0.0, -1.0])), None);
}

/// The low-quality build goes to the measured wins only (see
/// `low_quality_build_pays`): the two Cornell boxes, not the sphere scenes
/// or large meshes.
#[test]
fn low_quality_build_only_for_small_triangle_scenes() {
    assert!(low_quality_build_pays(38, 0), "bench Cornell box");
    assert!(low_quality_build_pays(14, 2), "2018 path-tracing box");
    assert!(!low_quality_build_pays(10, 3), "glossy_area_sphere");
    assert!(!low_quality_build_pays(2, 5), "hw1/spheres");
    assert!(!low_quality_build_pays(4968, 0), "bunny");
    assert!(!low_quality_build_pays(300, 0), "past the size limit");
}
