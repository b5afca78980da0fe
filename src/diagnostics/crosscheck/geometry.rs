//! What the cross-check needs to know about a hit's geometry: the incidence
//! angle on the claimed primitive, and whether the claimed primitive and
//! barycentrics really describe a point on the ray.

use crate::geometry::{Hit, Ray, Shape};
use crate::scene::Scene;
use glam::{Vec3, Vec3A};

/// `|cos θ|` between the ray and the world-space geometric normal of the hit
/// primitive at the ray's time; 1 when the hit does not name valid geometry.
pub fn incidence_cos(scene: &Scene, h: &Hit, ray: &Ray) -> f32 {
    let Some(obj) = scene.objects.get(h.object as usize) else {
        return 1.0;
    };
    let m = obj.instance.transform_at(ray.time);
    let n_obj = match scene.shapes.get(obj.instance.shape as usize) {
        Some(Shape::Mesh(mesh)) if (h.prim as usize) < mesh.indices.len() => {
            let [a, b, c] = mesh.triangle(h.prim as usize);
            (b - a).cross(c - a)
        }
        Some(Shape::Sphere(s)) => m.inverse().transform_point3(ray.at(h.t)) - s.center,
        _ => return 1.0,
    };
    // Normals transform with the inverse transpose.
    let n = Vec3::from(m.matrix3.inverse().transpose() * Vec3A::from(n_obj));
    let cos = n.normalize_or_zero().dot(ray.dir.normalize_or_zero()).abs();
    if cos.is_finite() { cos.min(1.0) } else { 1.0 }
}

/// Relative inconsistency of a hit record with the scene: for a triangle, the
/// distance of the point `(1 − u − v)·p0 + u·p1 + v·p2` (in the world at the
/// ray's time) from the ray's line, over `max(t·|dir|, t_floor)` (world
/// units); for a sphere, how far `ray.at(t)` is from its surface in object
/// space, over the larger of the radius and the object-space distance
/// travelled. Perpendicular distances stay well-conditioned for grazing rays,
/// where the position along the ray is not. Infinite for a hit naming
/// geometry that does not exist.
pub fn hit_error(scene: &Scene, ray: &Ray, h: &Hit, t_floor: f32) -> f64 {
    let Some(obj) = scene.objects.get(h.object as usize) else {
        return f64::INFINITY;
    };
    let m = obj.instance.transform_at(ray.time);
    let err = match scene.shapes.get(obj.instance.shape as usize) {
        Some(Shape::Mesh(mesh)) if (h.prim as usize) < mesh.indices.len() => {
            let [a, b, c] = mesh.triangle(h.prim as usize);
            let p = m.transform_point3((1.0 - h.u - h.v) * a + h.u * b + h.v * c);
            let d = ray.dir.normalize_or_zero();
            let off_line = (p - ray.origin).cross(d).length();
            off_line / (h.t * ray.dir.length()).max(t_floor)
        }
        Some(Shape::Sphere(s)) => {
            let inv = m.inverse();
            let p = inv.transform_point3(ray.at(h.t));
            let o = inv.transform_point3(ray.origin);
            ((p - s.center).length() - s.radius).abs() / s.radius.max((p - o).length())
        }
        _ => return f64::INFINITY,
    };
    if err.is_nan() {
        f64::INFINITY
    } else {
        err as f64
    }
}
