//! Sphere and ellipsoid lights (`LightSphere`, or a sphere object with `Radiance`).
//!
//! The light is an object-space sphere under an affine object-to-world map `M`.
//! Sampling happens in object space and the density is carried to world space:
//! from a reference point outside the sphere, directions are uniform in the
//! cone that sees the (object-space) sphere; inside, points are uniform on its
//! surface. A line maps to a line under `M`, so the object-space sample point is
//! the world-space point the world ray reaches, and the world solid-angle pdf is
//!
//! `p_w = p_o · (cos_o / d_o²) · (d_w² / (cos_w · J))`,
//!
//! where `cos/d` are the emitter-side cosine and distance in each space and `J =
//! |det A| · |A⁻ᵀ n_o|` is the surface-area scale of `M` at the point (A the
//! linear part). For a similarity transform the factor is exactly 1 and is skipped.

use super::{LightSample, LightSource, ShapeSample};
use crate::math::{Frame, PI, fast, luminance, warp};
use glam::{Affine3A, Mat3A, Vec2, Vec3, Vec3A};

/// The cone of directions that sees a sphere of squared radius `r2` from
/// squared distance `d2 > r2`: `(1 − cos θmax, uniform solid-angle pdf)`, the
/// first without cancellation for small spheres, the second without a division
/// by it (`1 / (2π (1 − cos θmax)) = (1 + cos θmax) d² / (2π r²)`).
fn visible_cone(d2: f32, r2: f32) -> (f32, f32) {
    let sin2 = r2 / d2;
    let cos_max = (1.0 - sin2).max(0.0).sqrt();
    (
        sin2 / (1.0 + cos_max),
        (1.0 + cos_max) * d2 / (2.0 * PI * r2),
    )
}

/// An emissive sphere or ellipsoid, emitting `radiance` from its surface on both
/// sides (the outside is what a scene sees; the inside only matters for points
/// enclosed by the light).
#[derive(Clone, Copy, Debug)]
pub struct SphereLight {
    center: Vec3,
    radius: f32,
    to_world: Affine3A,
    to_object: Affine3A,
    /// Inverse transpose of the linear part (normals).
    normal_matrix: Mat3A,
    det_abs: f32,
    /// `M` is a similarity (rotation × uniform scale + translation).
    similarity: bool,
    /// World-space centre and radius (meaningful for a similarity only).
    world_center: Vec3,
    world_radius: f32,
    inv_world_radius: f32,
    /// World-space surface area (exact for spheres, numerical for ellipsoids).
    pub area: f32,
    pub radiance: Vec3,
}

impl SphereLight {
    /// `None` for a non-positive radius or a singular transform.
    pub fn new(center: Vec3, radius: f32, to_world: Affine3A, radiance: Vec3) -> Option<Self> {
        let a = to_world.matrix3;
        let det = a.determinant();
        if !(radius > 0.0) || !radius.is_finite() || !(det.abs() > 1e-12) || !det.is_finite() {
            return None;
        }
        let normal_matrix = a.inverse().transpose();
        let ata = a.transpose() * a;
        let s2 = ata.x_axis.x;
        let tol = 1e-5 * s2.abs();
        let similarity = (ata.y_axis.y - s2).abs() <= tol
            && (ata.z_axis.z - s2).abs() <= tol
            && ata.x_axis.y.abs() <= tol
            && ata.x_axis.z.abs() <= tol
            && ata.y_axis.z.abs() <= tol;
        let mut light = SphereLight {
            center,
            radius,
            to_world,
            to_object: to_world.inverse(),
            normal_matrix,
            det_abs: det.abs(),
            similarity,
            world_center: to_world.transform_point3(center),
            world_radius: radius * s2.sqrt(),
            inv_world_radius: 1.0 / (radius * s2.sqrt()),
            area: 0.0,
            radiance,
        };
        light.area = if similarity {
            4.0 * PI * radius * radius * s2
        } else {
            // Mean area scale over a Fibonacci lattice of object-space normals.
            let n = 4096;
            let golden = PI * (3.0 - 5f32.sqrt());
            let mean: f64 = (0..n)
                .map(|i| {
                    let z = 1.0 - (2 * i + 1) as f32 / n as f32;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let phi = golden * i as f32;
                    light.area_scale(Vec3::new(r * phi.cos(), r * phi.sin(), z)) as f64
                })
                .sum::<f64>()
                / n as f64;
            4.0 * PI * radius * radius * mean as f32
        };
        Some(light)
    }

    /// Surface-area scale `dA_world / dA_object` at the object normal `n_o`.
    fn area_scale(&self, n_o: Vec3) -> f32 {
        self.det_abs * (self.normal_matrix * Vec3A::from(n_o)).length()
    }

    /// World-space unit normal at the object-space unit normal `n_o` (outwards).
    fn world_normal(&self, n_o: Vec3) -> Vec3 {
        Vec3::from(self.normal_matrix * Vec3A::from(n_o)).normalize_or_zero()
    }

    /// Samples a direction from world point `p` towards the light.
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<ShapeSample> {
        if self.similarity {
            return self.sample_sphere(p, u);
        }
        let q = self.to_object.transform_point3(p);
        let dc = self.center - q;
        let d2 = dc.length_squared();
        let r2 = self.radius * self.radius;
        let (x, pdf_o) = if d2 > r2 * 1.0001 {
            let (one_minus, pdf) = visible_cone(d2, r2);
            let frame = Frame::from_normal(dc / d2.sqrt());
            let w = frame.to_world(warp::uniform_cone_narrow(u, one_minus));
            // Nearest intersection of q + t·w with the sphere (tangent point when
            // rounding puts the ray just outside).
            let b = w.dot(dc);
            let disc = (r2 - (d2 - b * b)).max(0.0);
            let t = (b - disc.sqrt()).max(0.0);
            (q + t * w, pdf)
        } else {
            let n = warp::uniform_sphere(u);
            let x = self.center + self.radius * n;
            let w = x - q;
            let do2 = w.length_squared();
            let cos = (n.dot(w) / do2.sqrt()).abs();
            if !(cos > 1e-7) || !(do2 > 0.0) {
                return None;
            }
            (x, do2 / (cos * 4.0 * PI * r2))
        };
        let n_o = ((x - self.center) / self.radius).normalize_or_zero();
        let pl = self.to_world.transform_point3(x);
        let n_w = self.world_normal(n_o);
        let pdf = self.world_pdf(pdf_o, q, x, n_o, p, pl, n_w)?;
        let wv = pl - p;
        let distance = wv.length();
        if !(distance > 0.0) || !pdf.is_finite() {
            return None;
        }
        Some(ShapeSample {
            p: pl,
            n: n_w,
            wi: wv / distance,
            distance,
            pdf,
        })
    }

    /// The world-space centre and radius of a light placed by a similarity
    /// transform (which [`sample`](Self::sample) samples as that sphere);
    /// `None` for an ellipsoid.
    pub fn world_sphere(&self) -> Option<(Vec3, f32)> {
        self.similarity
            .then_some((self.world_center, self.world_radius))
    }

    /// [`sample`](Self::sample) for a similarity transform, where the world
    /// shape is the sphere (`world_center`, `world_radius`) and the cone can be
    /// sampled in world space directly (same density as the general path).
    fn sample_sphere(&self, p: Vec3, u: Vec2) -> Option<ShapeSample> {
        let (c, r) = (self.world_center, self.world_radius);
        let dc = c - p;
        let d2 = dc.length_squared();
        let r2 = r * r;
        if !(d2 > r2 * 1.0001) {
            // Inside (or on) the sphere: a uniform point on its surface.
            let n = warp::uniform_sphere(u);
            let x = c + r * n;
            return ShapeSample::from_area(p, x, n, 1.0 / (4.0 * PI * r2));
        }
        if !d2.is_finite() {
            return None;
        }
        let (one_minus, pdf) = visible_cone(d2, r2);
        let inv_d = fast::rsqrt(d2);
        // The distance to the near intersection follows from the sampled angle
        // θ alone (p, the centre and the point form a triangle): t = d cos θ −
        // √(r² − d² sin² θ), with 1 − cos θ = a and sin² θ = a (2 − a) as in
        // the warp. Computed before the direction, its square root overlaps
        // the frame's arithmetic instead of waiting for `w` (and d² sin² θ has
        // none of the cancellation of d² − (w·dc)²).
        let a = u.x * one_minus;
        let disc = (r2 - d2 * (a * (2.0 - a)).max(0.0)).max(0.0);
        let t = (d2 * inv_d * (1.0 - a) - disc.sqrt()).max(0.0);
        let w = Frame::from_normal(dc * inv_d).to_world(warp::uniform_cone_narrow(u, one_minus));
        let x = p + t * w;
        if !(t > 0.0) || !pdf.is_finite() {
            return None;
        }
        Some(ShapeSample {
            p: x,
            // On the sphere up to rounding: unit length to ~1e-6 without a sqrt.
            n: (x - c) * self.inv_world_radius,
            wi: w,
            distance: t,
            pdf,
        })
    }

    /// Converts an object-space solid-angle pdf at object points `q → x` into the
    /// world solid-angle pdf at `p → pl`.
    #[allow(clippy::too_many_arguments)]
    fn world_pdf(
        &self,
        pdf_o: f32,
        q: Vec3,
        x: Vec3,
        n_o: Vec3,
        p: Vec3,
        pl: Vec3,
        n_w: Vec3,
    ) -> Option<f32> {
        if !(pdf_o > 0.0) || !pdf_o.is_finite() {
            return None;
        }
        if self.similarity {
            return Some(pdf_o);
        }
        let wo = x - q;
        let do2 = wo.length_squared();
        let ww = pl - p;
        let dw2 = ww.length_squared();
        let cos_o = (n_o.dot(wo) / do2.sqrt()).abs();
        let cos_w = (n_w.dot(ww) / dw2.sqrt()).abs();
        if !(cos_w > 1e-7) || !(do2 > 0.0) {
            return None;
        }
        let pdf = pdf_o * (cos_o / do2) * (dw2 / (cos_w * self.area_scale(n_o)));
        (pdf.is_finite() && pdf > 0.0).then_some(pdf)
    }

    /// Solid-angle pdf with which `sample(p_ref, ·)` produces the direction towards
    /// the world point `p_light` on the light (the normal is recomputed here).
    pub fn pdf(&self, p_ref: Vec3, p_light: Vec3) -> f32 {
        if self.similarity {
            let (c, r) = (self.world_center, self.world_radius);
            let d2 = (c - p_ref).length_squared();
            let r2 = r * r;
            if d2 > r2 * 1.0001 {
                return visible_cone(d2, r2).1;
            }
            let Some(n) = (p_light - c).try_normalize() else {
                return 0.0;
            };
            return super::area_to_solid_angle(1.0 / (4.0 * PI * r2), p_ref, c + r * n, n);
        }
        let q = self.to_object.transform_point3(p_ref);
        let dc = self.center - q;
        let d2 = dc.length_squared();
        let r2 = self.radius * self.radius;
        let xo = self.to_object.transform_point3(p_light) - self.center;
        let Some(n_o) = xo.try_normalize() else {
            return 0.0;
        };
        let x = self.center + self.radius * n_o;
        let pdf_o = if d2 > r2 * 1.0001 {
            visible_cone(d2, r2).1
        } else {
            let w = x - q;
            let do2 = w.length_squared();
            let cos = (n_o.dot(w) / do2.sqrt()).abs();
            if !(cos > 1e-7) {
                return 0.0;
            }
            do2 / (cos * 4.0 * PI * r2)
        };
        let pl = self.to_world.transform_point3(x);
        self.world_pdf(pdf_o, q, x, n_o, p_ref, pl, self.world_normal(n_o))
            .unwrap_or(0.0)
    }

    /// True when world point `p` lies inside the light.
    pub fn contains(&self, p: Vec3) -> bool {
        let q = self.to_object.transform_point3(p);
        (q - self.center).length_squared() <= self.radius * self.radius * 1.0001
    }

    /// Nearest world-space hit of the ray `o + t·d` (t > 0) with the light: `(t, unit
    /// outward normal)`. For tests and for callers without an accelerator.
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        let oo = self.to_object.transform_point3(o) - self.center;
        let dd = self.to_object.transform_vector3(d);
        let a = dd.length_squared();
        let b = oo.dot(dd);
        let c = oo.length_squared() - self.radius * self.radius;
        let disc = b * b - a * c;
        if disc.is_nan() || disc < 0.0 || !(a > 0.0) {
            return None;
        }
        let s = disc.sqrt();
        let t0 = (-b - s) / a;
        let t1 = (-b + s) / a;
        let t = if t0 > 1e-6 {
            t0
        } else if t1 > 1e-6 {
            t1
        } else {
            return None;
        };
        let n_o = (oo + t * dd) / self.radius;
        Some((t, self.world_normal(n_o)))
    }
}

impl LightSource for SphereLight {
    fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        Some(LightSample::on_surface(self.sample(p, u)?, self.radiance))
    }

    /// [`SphereLight::pdf`] (the normal is recomputed from `p_light`).
    fn pdf_li(&self, p_ref: Vec3, p_light: Vec3, _n_light: Vec3) -> f32 {
        self.pdf(p_ref, p_light)
    }

    /// `radiance` from either side.
    fn le(&self, _dir: Vec3, _front_face: bool) -> Vec3 {
        self.radiance
    }

    /// Flux from the outside: `π · area · L`.
    fn power(&self, _scene_radius: f32) -> f32 {
        PI * self.area * luminance(self.radiance)
    }

    fn is_delta(&self) -> bool {
        false
    }

    fn can_be_hit(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rng;
    use glam::Quat;

    /// Samples from outside land on the sphere where the ray `p + t·wi` first
    /// meets it (`distance` is that `t`), with a unit outward normal, for
    /// spheres seen at every size: far and tiny, moderate, almost touching,
    /// and in directions up to the cone's rim.
    #[test]
    fn cone_samples_lie_on_the_sphere_at_the_first_crossing() {
        let to_world = Affine3A::from_scale_rotation_translation(
            Vec3::splat(0.7),
            Quat::from_rotation_z(0.4),
            Vec3::new(0.3, -0.2, 1.0),
        );
        let light = SphereLight::new(Vec3::new(0.1, 0.2, -0.3), 0.4, to_world, Vec3::ONE).unwrap();
        assert!(light.similarity);
        let (c, r) = (light.world_center, light.world_radius);
        let mut rng = Rng::new(7, 3);
        for distance in [1000.0, 30.0, 3.0 * r, 1.02 * r] {
            let dir = Vec3::new(0.3, -0.8, 0.52).normalize();
            let p = c - dir * distance;
            for k in 0..2000 {
                // The last samples sit on the rim of the cone.
                let u = if k < 1990 {
                    rng.next_2d()
                } else {
                    Vec2::new(1.0 - (k - 1990) as f32 * 1e-7, rng.next_2d().y)
                };
                let s = light.sample(p, u).expect("outside: always a sample");
                let tol = 2e-6 * distance + 1e-5 * r;
                assert!(
                    ((s.p - c).length() - r).abs() < tol,
                    "{distance} {u}: off the sphere"
                );
                assert!((s.p - (p + s.wi * s.distance)).length() < tol);
                assert!((s.wi.length() - 1.0).abs() < 1e-6);
                // (The normal is off by the point's error over the radius.)
                let n_tol = 1e-5 + tol / r;
                assert!((s.n.length() - 1.0).abs() < n_tol && s.n.dot(s.wi) <= n_tol);
                // The first crossing: no nearer point of the sphere on the ray
                // (the ray's closest approach to the centre is beyond it, or
                // the ray grazes the sphere).
                // (In f64: d² − along² cancels for far spheres.)
                let (cp, w) = ((c - p).as_dvec3(), s.wi.as_dvec3().normalize());
                let along = cp.dot(w);
                let miss2 = cp.length_squared() - along * along;
                let chord = ((r as f64).powi(2) - miss2).max(0.0).sqrt();
                let first = along - chord;
                // At the rim the crossing is ill-conditioned: a direction
                // rounded by ε moves it by up to √(2 r d ε).
                let graze = if k < 1990 {
                    0.0
                } else {
                    (2.0 * r * distance * 2e-7).sqrt()
                };
                assert!(
                    (s.distance as f64 - first).abs() < (tol + 1e-3 * r + graze) as f64,
                    "{distance} {u}: {} vs {first}",
                    s.distance
                );
            }
        }
    }
}
