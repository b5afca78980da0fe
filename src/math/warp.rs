//! Warps from the unit square to common domains, each with its pdf.
//! Hemisphere warps produce directions in the local frame (normal = +z).

use super::{INV_2PI, INV_4PI, INV_PI, PI};
use glam::{Vec2, Vec3};

/// Uniform direction on the +z hemisphere; pdf `1 / 2π` per steradian.
pub fn uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub fn uniform_hemisphere_pdf(w: Vec3) -> f32 {
    if w.z > 0.0 { INV_2PI } else { 0.0 }
}

/// Uniform direction on the unit sphere; pdf `1 / 4π`.
pub fn uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub fn uniform_sphere_pdf() -> f32 {
    INV_4PI
}

/// Concentric (Shirley–Chiu) map to the unit disk; pdf `1 / π` per unit area.
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, PI / 4.0 * (o.y / o.x))
    } else {
        (o.y, PI / 2.0 - PI / 4.0 * (o.x / o.y))
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

/// Cosine-weighted direction on the +z hemisphere; pdf `cos θ / π`.
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = concentric_disk(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

pub fn cosine_hemisphere_pdf(w: Vec3) -> f32 {
    if w.z > 0.0 { w.z * INV_PI } else { 0.0 }
}

/// Uniform direction in the cone around +z with half-angle `acos(cos_max)`,
/// given `1 − cos_max` (`one_minus_cos_max`), which callers can compute
/// without cancellation for narrow cones; pdf `1 / (2π (1 − cos_max))`.
pub fn uniform_cone_narrow(u: Vec2, one_minus_cos_max: f32) -> Vec3 {
    let a = u.x * one_minus_cos_max; // 1 − cos θ
    let cos_t = 1.0 - a;
    let sin_t = (a * (2.0 - a)).max(0.0).sqrt();
    let (sin_p, cos_p) = (2.0 * PI * u.y).sin_cos();
    Vec3::new(sin_t * cos_p, sin_t * sin_p, cos_t)
}

/// Uniform barycentrics `(b1, b2)` on a triangle (point = (1−b1−b2)·p0 + b1·p1 + b2·p2);
/// pdf `1 / area` per unit area.
pub fn uniform_triangle(u: Vec2) -> Vec2 {
    let su = u.x.sqrt();
    Vec2::new(1.0 - su, u.y * su)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rng;

    #[test]
    fn warps_stay_in_domain() {
        let mut rng = Rng::new(3, 0);
        for _ in 0..10_000 {
            let u = rng.next_2d();
            let h = uniform_hemisphere(u);
            assert!(h.z >= 0.0 && (h.length() - 1.0).abs() < 1e-4);
            let c = cosine_hemisphere(u);
            assert!(c.z >= 0.0 && (c.length() - 1.0).abs() < 1e-4);
            assert!(concentric_disk(u).length() <= 1.0 + 1e-5);
            let k = uniform_cone_narrow(u, 0.1);
            assert!(k.z >= 0.9 - 1e-5 && (k.length() - 1.0).abs() < 1e-4);
            let b = uniform_triangle(u);
            assert!(b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 + 1e-6);
        }
    }

    #[test]
    fn cosine_mean_z_is_two_thirds() {
        let mut rng = Rng::new(9, 0);
        let n = 200_000;
        let mean: f64 = (0..n)
            .map(|_| cosine_hemisphere(rng.next_2d()).z as f64)
            .sum::<f64>()
            / n as f64;
        assert!((mean - 2.0 / 3.0).abs() < 0.005, "{mean}");
    }
}
