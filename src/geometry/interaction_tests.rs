//! Tests of `interaction`: spheres (uv, poles, seam, ellipsoids), triangles
//! (uv, tangents, smooth/flat normals), mirrored instances, degenerate input.

use super::*;
use crate::math::Frame;

fn instance(xf: Affine3A) -> Instance {
    Instance {
        shape: 0,
        object_to_world: xf,
        motion: Vec3::ZERO,
    }
}

fn hit(t: f32, u: f32, v: f32) -> Hit {
    Hit {
        t,
        u,
        v,
        object: 0,
        prim: 0,
    }
}

/// Ray from `origin` towards `target`, with the hit at `target` (t = 1).
fn ray_to(origin: Vec3, target: Vec3) -> Ray {
    Ray::new(origin, target - origin)
}

fn unit_sphere() -> Shape {
    Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    })
}

#[test]
fn sphere_uv_follows_the_course_mapping() {
    // φ = atan2(z, x) = 0 on +x: u = 1/2; the equator has v = 1/2.
    let (uv, _, _) = sphere_uv(Vec3::X);
    assert!((uv - Vec2::new(0.5, 0.5)).length() < 1e-6);
    // +z: φ = π/2, u = 1/4; −z: u = 3/4.
    assert!((sphere_uv(Vec3::Z).0.x - 0.25).abs() < 1e-6);
    assert!((sphere_uv(-Vec3::Z).0.x - 0.75).abs() < 1e-6);
    // Poles: v = 0 at +y (top row of the image), v = 1 at −y.
    assert!(sphere_uv(Vec3::Y).0.y.abs() < 1e-6);
    assert!((sphere_uv(-Vec3::Y).0.y - 1.0).abs() < 1e-6);
    // The seam is at −x: u → 0 from one side and → 1 from the other.
    let a = sphere_uv(Vec3::new(-1.0, 0.0, 1e-4).normalize()).0.x;
    let b = sphere_uv(Vec3::new(-1.0, 0.0, -1e-4).normalize()).0.x;
    assert!(a < 1e-3 && b > 1.0 - 1e-3, "{a} {b}");
}

#[test]
fn sphere_hit_point_normal_and_derivatives() {
    let shape = unit_sphere();
    let inst = instance(Affine3A::from_translation(Vec3::new(0.0, 0.0, -5.0)));
    let target = Vec3::new(0.6, 0.0, -5.0 + 0.8);
    let si = interaction(
        &shape,
        &inst,
        false,
        &ray_to(Vec3::ZERO, target),
        &hit(1.0, 0.0, 0.0),
    );
    assert!((si.p - target).length() < 1e-5);
    assert!((si.ng - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-5);
    assert!(si.front_face);
    assert!(si.dpdu.dot(si.ng).abs() < 1e-4 && si.dpdv.dot(si.ng).abs() < 1e-4);
    // ∂p/∂u by finite differences of the mapping.
    let eps = 1e-3;
    let d = Vec3::new(0.6, 0.0, 0.8);
    let (uv, theta, phi) = sphere_uv(d);
    let phi2 = phi - 2.0 * PI * eps; // u + eps
    let d2 = Vec3::new(
        theta.sin() * phi2.cos(),
        theta.cos(),
        theta.sin() * phi2.sin(),
    );
    assert!((sphere_uv(d2).0.x - (uv.x + eps)).abs() < 1e-4);
    let fd = (d2 - d) / eps;
    assert!(
        (fd - si.dpdu).length() < 1e-2 * si.dpdu.length(),
        "{fd} vs {}",
        si.dpdu
    );
}

#[test]
fn sphere_poles_have_a_usable_frame() {
    let shape = unit_sphere();
    let inst = instance(Affine3A::IDENTITY);
    let si = interaction(
        &shape,
        &inst,
        false,
        &ray_to(Vec3::new(0.0, 3.0, 0.0), Vec3::Y),
        &hit(1.0, 0.0, 0.0),
    );
    assert!((si.ng - Vec3::Y).length() < 1e-5);
    assert!(si.uv.y.abs() < 1e-5);
    let c = si.dpdu.cross(si.dpdv);
    assert!(c.length() > 1e-3 && si.dpdu.is_finite() && si.dpdv.is_finite());
    assert!(si.dpdu.dot(si.ng).abs() < 1e-4);
}

#[test]
fn inside_hits_flip_the_normal() {
    let si = interaction(
        &unit_sphere(),
        &instance(Affine3A::IDENTITY),
        false,
        &ray_to(Vec3::ZERO, Vec3::X),
        &hit(1.0, 0.0, 0.0),
    );
    assert!(!si.front_face);
    assert!((si.ng + Vec3::X).length() < 1e-5);
    assert!(si.ng.dot(si.wo) > 0.0);
}

#[test]
fn ellipsoid_normal_is_orthogonal_to_the_surface() {
    // Sphere scaled by (3, 1, 0.5) then rotated: check ng ⟂ the surface tangents.
    let xf = Affine3A::from_rotation_y(0.7) * Affine3A::from_scale(Vec3::new(3.0, 1.0, 0.5));
    let inst = instance(xf);
    let shape = unit_sphere();
    for d in [
        Vec3::new(0.3, 0.5, 0.81).normalize(),
        Vec3::new(-0.7, 0.1, 0.3).normalize(),
        Vec3::new(0.0, -0.2, 1.0).normalize(),
    ] {
        let target = xf.transform_point3(d);
        let origin = target + xf.transform_vector3(d) * 4.0 + Vec3::new(0.1, 0.2, 0.0);
        let si = interaction(
            &shape,
            &inst,
            false,
            &ray_to(origin, target),
            &hit(1.0, 0.0, 0.0),
        );
        assert!((si.p - target).length() < 1e-4);
        // Two tangents of the ellipsoid at d: images of object-space tangents.
        let f = Frame::from_normal(d);
        for t in [f.s, f.t] {
            let wt = xf.transform_vector3(t).normalize();
            assert!(si.ng.dot(wt).abs() < 1e-4, "ng {} tangent {}", si.ng, wt);
        }
        assert!(si.dpdu.dot(si.ng).abs() < 1e-3 * si.dpdu.length());
        // A uniform sphere's normal would be wrong here.
        let naive = (target - xf.transform_point3(Vec3::ZERO)).normalize();
        assert!(naive.dot(si.ng) < 0.9999);
    }
}

fn quad_mesh(with_uv: bool, with_normals: bool) -> Shape {
    let mut m = TriangleMesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ],
        indices: vec![[0, 1, 2]],
        normals: vec![],
        uvs: vec![],
    };
    if with_uv {
        m.uvs = vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 0.0),
        ];
    }
    if with_normals {
        m.normals = vec![
            Vec3::Z,
            Vec3::new(1.0, 0.0, 1.0).normalize(),
            Vec3::new(0.0, 1.0, 1.0).normalize(),
        ];
    }
    Shape::Mesh(m)
}

#[test]
fn triangle_point_uv_and_tangents() {
    let shape = quad_mesh(true, false);
    let inst = instance(Affine3A::IDENTITY);
    let target = Vec3::new(0.5, 1.0, 0.0); // b1 = 0.25, b2 = 0.5
    let si = interaction(
        &shape,
        &inst,
        false,
        &ray_to(Vec3::new(0.5, 1.0, 3.0), target),
        &hit(1.0, 0.25, 0.5),
    );
    assert!((si.p - target).length() < 1e-6);
    assert!((si.ng - Vec3::Z).length() < 1e-6 && si.front_face);
    assert!((si.uv - Vec2::new(0.25, 0.5)).length() < 1e-6);
    // u grows along +x (2 units per u), v shrinks along +y.
    assert!(
        (si.dpdu - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5,
        "{}",
        si.dpdu
    );
    assert!(
        (si.dpdv - Vec3::new(0.0, -2.0, 0.0)).length() < 1e-5,
        "{}",
        si.dpdv
    );
    assert_eq!(si.ns, si.ng);
}

#[test]
fn smooth_and_flat_shading_normals() {
    let shape = quad_mesh(false, true);
    let inst = instance(Affine3A::from_scale(Vec3::new(1.0, 1.0, 1.0)));
    let ray = ray_to(Vec3::new(1.0, 0.5, -3.0), Vec3::new(1.0, 0.5, 0.0));
    let smooth = interaction(&shape, &inst, false, &ray, &hit(1.0, 0.5, 0.25));
    // Seen from below: ng flips to −z, ns follows to the same side.
    assert!(!smooth.front_face && (smooth.ng + Vec3::Z).length() < 1e-6);
    let expect = -(0.25 * Vec3::Z
        + 0.5 * Vec3::new(1.0, 0.0, 1.0).normalize()
        + 0.25 * Vec3::new(0.0, 1.0, 1.0).normalize())
    .normalize();
    assert!((smooth.ns - expect).length() < 1e-5, "{}", smooth.ns);
    let flat = interaction(&shape, &inst, true, &ray, &hit(1.0, 0.5, 0.25));
    assert_eq!(flat.ns, flat.ng);
    // Without uvs the barycentrics are the uvs.
    assert!((flat.uv - Vec2::new(0.5, 0.25)).length() < 1e-6);
}

#[test]
fn mirrored_instances_keep_outward_normals() {
    let shape = quad_mesh(false, false);
    let inst = instance(Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0)));
    let ray = ray_to(Vec3::new(0.5, 0.5, 3.0), Vec3::new(0.5, 0.5, 0.0));
    let si = interaction(&shape, &inst, false, &ray, &hit(1.0, 0.25, 0.25));
    // The object's +z normal maps to −z; a ray from +z sees the back face.
    assert!(!si.front_face);
    assert!((si.ng - Vec3::Z).length() < 1e-6);
}

#[test]
fn degenerate_triangles_do_not_produce_nan() {
    let shape = Shape::Mesh(TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        indices: vec![[0, 1, 2]],
        normals: vec![],
        uvs: vec![Vec2::ZERO, Vec2::ZERO, Vec2::ZERO],
    });
    let si = interaction(
        &shape,
        &instance(Affine3A::IDENTITY),
        false,
        &ray_to(Vec3::Z, Vec3::X),
        &hit(1.0, 0.3, 0.3),
    );
    for v in [si.p, si.ng, si.ns, si.dpdu, si.dpdv, si.wo] {
        assert!(v.is_finite());
    }
    assert!((si.ng.length() - 1.0).abs() < 1e-5);
}

#[test]
fn shading_detail_matches_the_textured_interaction() {
    // Ellipsoid, translated sphere, smooth mesh under a shear: everything but
    // uv and the tangents must be the same at both levels of detail.
    let xfs = [
        Affine3A::from_scale(Vec3::new(2.0, 0.5, 1.0)),
        Affine3A::from_translation(Vec3::new(0.0, 0.0, -5.0)),
        Affine3A::from_cols_array(&[1.0, 0.3, 0.0, 0.0, 1.0, 0.2, 0.1, 0.0, 1.5, 0.5, -1.0, 2.0]),
    ];
    let shapes = [unit_sphere(), quad_mesh(true, true)];
    for (shape, xf) in shapes.iter().flat_map(|s| xfs.iter().map(move |x| (s, x))) {
        let inst = instance(*xf);
        let target = xf.transform_point3(Vec3::new(0.3, 0.4, 0.0).normalize() * 0.9);
        let ray = ray_to(xf.transform_point3(Vec3::new(0.1, 0.2, 3.0)), target);
        let h = hit(0.9, 0.25, 0.5);
        let full = interaction_with(shape, &inst, false, &ray, &h, Detail::Textured);
        let lean = interaction_with(shape, &inst, false, &ray, &h, Detail::Shading);
        for (a, b) in [
            (full.p, lean.p),
            (full.ng, lean.ng),
            (full.ns, lean.ns),
            (full.wo, lean.wo),
        ] {
            assert!((a - b).length() <= 1e-6 * a.length().max(1.0), "{a} vs {b}");
        }
        assert_eq!(full.front_face, lean.front_face);
        assert_eq!(full.p_object, lean.p_object);
    }
}
