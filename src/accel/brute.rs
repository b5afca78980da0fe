//! O(n) reference traversal, for tests.
//!
//! Every ray is tested against every primitive of every instance, with the
//! simplest correct code: a watertight ray/triangle test (Woop, Benthin & Wald
//! 2013, in its shear-and-project form) and an analytic sphere test that
//! reports the far root when the ray starts inside. It is deliberately written
//! independently of the BVH's Möller–Trumbore kernel so that the cross-check
//! compares two implementations, not one.

use super::validate::{check_instance, check_shape};
use super::{Accel, AccelError, Hit};
use crate::geometry::{Instance, Ray, Shape, Sphere};
use glam::{Affine3A, Vec3};

/// A shape as brute force stores it: corner positions, or a sphere.
enum Proto {
    /// Non-degenerate triangles with their index in the mesh.
    Triangles(Vec<(u32, [Vec3; 3])>),
    Sphere(Sphere),
}

/// How an instance maps a world ray into object space.
#[derive(Clone, Copy)]
enum Placement {
    Identity,
    /// Static: world-to-object.
    Static(Affine3A),
    /// Moving: object-to-world at time 0 and its world-space translation.
    Moving {
        object_to_world: Affine3A,
        motion: Vec3,
    },
}

/// The brute-force backend; see the module docs.
pub struct BruteForce {
    protos: Vec<Proto>,
    instances: Vec<(u32, Placement)>,
}

impl BruteForce {
    /// Checks the input with [`super::validate::check_shape`] and [`super::validate::check_instance`] and stores
    /// it. Degenerate (zero-area) triangles are accepted and never hit.
    pub fn new(shapes: &[Shape], instances: &[Instance]) -> Result<Self, AccelError> {
        let protos = shapes
            .iter()
            .enumerate()
            .map(|(i, s)| proto(i, s))
            .collect::<Result<Vec<_>, _>>()?;
        let instances = instances
            .iter()
            .enumerate()
            .map(|(i, inst)| {
                check_instance(i, inst, shapes.len())?;
                Ok((inst.shape, placement(inst)))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(BruteForce { protos, instances })
    }

    fn closest(&self, ray: &Ray, any: bool) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_max = ray.t_max;
        for (object, &(shape, placement)) in self.instances.iter().enumerate() {
            let local = Ray {
                t_max,
                ..to_object_space(ray, placement)
            };
            match &self.protos[shape as usize] {
                Proto::Triangles(tris) => {
                    for &(prim, ref tri) in tris {
                        if let Some((t, u, v)) = intersect_triangle_watertight(&local, tri, t_max) {
                            t_max = t;
                            best = Some(Hit {
                                t,
                                u,
                                v,
                                object: object as u32,
                                prim,
                            });
                            if any {
                                return best;
                            }
                        }
                    }
                }
                Proto::Sphere(s) => {
                    if let Some(t) = intersect_sphere(&local, s, t_max) {
                        t_max = t;
                        best = Some(Hit {
                            t,
                            u: 0.0,
                            v: 0.0,
                            object: object as u32,
                            prim: 0,
                        });
                        if any {
                            return best;
                        }
                    }
                }
            }
        }
        best
    }
}

impl Accel for BruteForce {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.closest(ray, false)
    }
    fn occluded(&self, ray: &Ray) -> bool {
        self.closest(ray, true).is_some()
    }
    fn name(&self) -> &'static str {
        "brute"
    }
}

fn proto(index: usize, shape: &Shape) -> Result<Proto, AccelError> {
    check_shape(index, shape)?;
    match shape {
        Shape::Mesh(m) => {
            let mut tris = Vec::with_capacity(m.indices.len());
            for t in 0..m.indices.len() {
                let p = m.triangle(t);
                // Zero-area triangles are never hit. Their edge functions are
                // zero only in exact arithmetic: a ray starting on the
                // triangle's line would "hit" it through rounding.
                let area2 = (p[1] - p[0]).cross(p[2] - p[0]).length_squared();
                if area2 > 0.0 && area2.is_finite() {
                    tris.push((t as u32, p));
                }
            }
            Ok(Proto::Triangles(tris))
        }
        Shape::Sphere(s) => Ok(Proto::Sphere(*s)),
    }
}

fn placement(inst: &Instance) -> Placement {
    if inst.is_identity() {
        Placement::Identity
    } else if inst.motion == Vec3::ZERO {
        Placement::Static(inst.object_to_world.inverse())
    } else {
        Placement::Moving {
            object_to_world: inst.object_to_world,
            motion: inst.motion,
        }
    }
}

/// The ray in object space; the direction is not renormalised so `t` is shared.
fn to_object_space(ray: &Ray, placement: Placement) -> Ray {
    let inv = match placement {
        Placement::Identity => return *ray,
        Placement::Static(inv) => inv,
        Placement::Moving {
            object_to_world,
            motion,
        } => (Affine3A::from_translation(motion * ray.time) * object_to_world).inverse(),
    };
    Ray {
        origin: inv.transform_point3(ray.origin),
        dir: inv.transform_vector3(ray.dir),
        ..*ray
    }
}

/// Watertight ray/triangle test. Returns `(t, u, v)` with Embree's barycentrics
/// (`u` weights `tri[1]`, `v` weights `tri[2]`) when `t ∈ [ray.t_min, t_max]`.
/// Zero-area triangles are never hit.
pub(crate) fn intersect_triangle_watertight(
    ray: &Ray,
    tri: &[Vec3; 3],
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let d = ray.dir;
    // Permute so that z is the dominant direction axis, keeping the winding.
    let kz = d.abs().max_position();
    let mut kx = (kz + 1) % 3;
    let mut ky = (kx + 1) % 3;
    if d[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    if d[kz] == 0.0 {
        return None; // zero direction
    }
    let sx = d[kx] / d[kz];
    let sy = d[ky] / d[kz];
    let sz = 1.0 / d[kz];

    let rel = tri.map(|p| p - ray.origin);
    let [a, b, c] = rel.map(|p| Vec3::new(p[kx] - sx * p[kz], p[ky] - sy * p[kz], sz * p[kz]));

    let mut e0 = c.x * b.y - c.y * b.x; // weight of a
    let mut e1 = a.x * c.y - a.y * c.x; // weight of b
    let mut e2 = b.x * a.y - b.y * a.x; // weight of c
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        // Exactly on an edge in single precision: decide in double precision.
        let cross = |p: Vec3, q: Vec3| (p.x as f64 * q.y as f64 - p.y as f64 * q.x as f64) as f32;
        e0 = cross(c, b);
        e1 = cross(a, c);
        e2 = cross(b, a);
    }
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let t_scaled = e0 * a.z + e1 * b.z + e2 * c.z;
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if !(t >= ray.t_min && t <= t_max) {
        return None;
    }
    Some((t, e1 * inv_det, e2 * inv_det))
}

/// Analytic ray/sphere test in the sphere's space. Returns the nearest root in
/// `[ray.t_min, t_max]`; a ray starting inside the sphere hits the far side.
#[inline]
pub(crate) fn intersect_sphere(ray: &Ray, s: &Sphere, t_max: f32) -> Option<f32> {
    let l = ray.origin - s.center;
    let a = ray.dir.length_squared();
    if a == 0.0 {
        return None;
    }
    // b² − ac = a·r² − |l × d|²: the cancellation-free discriminant (a, c as in
    // a t² − 2 b t + c with b = −l·d).
    let b = -l.dot(ray.dir);
    let disc = a * s.radius * s.radius - l.cross(ray.dir).length_squared();
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let c = l.length_squared() - s.radius * s.radius;
    let q = b + disc.sqrt().copysign(b);
    let (t0, t1) = if q == 0.0 {
        (0.0, 0.0) // ray starts on the surface, tangent: both roots at the origin
    } else {
        let (x, y) = (c / q, q / a);
        if x <= y { (x, y) } else { (y, x) }
    };
    [t0, t1].into_iter().find(|&t| t >= ray.t_min && t <= t_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::TriangleMesh;

    fn quad_mesh() -> Shape {
        Shape::Mesh(TriangleMesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        })
    }

    fn inst(shape: u32, m: Affine3A) -> Instance {
        Instance {
            shape,
            object_to_world: m,
            motion: Vec3::ZERO,
        }
    }

    #[test]
    fn triangle_barycentrics_follow_embree() {
        let b = BruteForce::new(&[quad_mesh()], &[inst(0, Affine3A::IDENTITY)]).unwrap();
        let ray = Ray::new(Vec3::new(0.7, 0.2, 1.0), Vec3::new(0.0, 0.0, -2.0));
        let h = b.intersect(&ray).unwrap();
        assert_eq!(h.prim, 0);
        assert!((h.t - 0.5).abs() < 1e-6);
        // (1-u-v) p0 + u p1 + v p2 = (u + v, v) = (0.7, 0.2)
        assert!(
            (h.u - 0.5).abs() < 1e-6 && (h.v - 0.2).abs() < 1e-6,
            "{h:?}"
        );
        let tri = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)];
        let p = (1.0 - h.u - h.v) * tri[0] + h.u * tri[1] + h.v * tri[2];
        assert!((p - ray.at(h.t)).length() < 1e-6);
    }

    #[test]
    fn sphere_from_inside_hits_far_side_and_respects_range() {
        let s = Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 2.0,
        });
        let b = BruteForce::new(&[s], &[inst(0, Affine3A::IDENTITY)]).unwrap();
        let h = b.intersect(&Ray::new(Vec3::ZERO, Vec3::X)).unwrap();
        assert!((h.t - 2.0).abs() < 1e-6);
        let outside = Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X * 0.5);
        assert!((b.intersect(&outside).unwrap().t - 6.0).abs() < 1e-5);
        let short = Ray {
            t_max: 5.9,
            ..outside
        };
        assert!(b.intersect(&short).is_none());
        assert!(!b.occluded(&short));
    }

    #[test]
    fn instance_scaling_keeps_world_t() {
        let s = Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        });
        let m = Affine3A::from_translation(Vec3::new(10.0, 0.0, 0.0))
            * Affine3A::from_scale(Vec3::new(3.0, 1.0, 1.0));
        let b = BruteForce::new(&[s], &[inst(0, m)]).unwrap();
        let h = b.intersect(&Ray::new(Vec3::ZERO, Vec3::X * 2.0)).unwrap();
        assert!((h.t - 3.5).abs() < 1e-5, "{h:?}"); // hits x = 7
    }

    #[test]
    fn degenerate_and_bad_input() {
        let flat = Shape::Mesh(TriangleMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
            indices: vec![[0, 1, 2], [0, 0, 0]],
            ..Default::default()
        });
        let b = BruteForce::new(&[flat], &[inst(0, Affine3A::IDENTITY)]).unwrap();
        for d in [Vec3::Y, Vec3::new(0.3, -1.0, 0.0), Vec3::Z] {
            assert!(
                b.intersect(&Ray::new(Vec3::new(1.0, 1.0, 0.0), -d))
                    .is_none()
            );
        }
        assert!(BruteForce::new(&[quad_mesh()], &[inst(1, Affine3A::IDENTITY)]).is_err());
        let bad = Shape::Mesh(TriangleMesh {
            positions: vec![Vec3::ZERO],
            indices: vec![[0, 0, 1]],
            ..Default::default()
        });
        assert!(BruteForce::new(&[bad], &[]).is_err());
    }
}
