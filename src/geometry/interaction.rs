//! From a [`Hit`] to everything shading needs.
//!
//! [`interaction`] recomputes the hit point from the surface itself (barycentric
//! interpolation of the triangle corners, or projection onto the sphere) instead of
//! trusting `origin + t·dir`, transforms points with the instance's object-to-world
//! transform at the ray's shutter time and normals with its inverse transpose, so
//! ellipsoids (spheres under non-uniform scaling) get correct normals.

// `!(x > 0.0)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::Hit;
use super::{Instance, Ray, Shape, Sphere, TriangleMesh, winding_normal};
use crate::math::{PI, fast};
use glam::{Affine3A, Mat3A, Vec2, Vec3, Vec3A};

/// A ray–surface intersection in world space.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceInteraction {
    /// Hit point.
    pub p: Vec3,
    /// Unit geometric normal, facing the side the ray came from.
    pub ng: Vec3,
    /// Unit shading normal (interpolated / bump-mapped), same hemisphere as `ng`.
    pub ns: Vec3,
    /// Texture coordinates (zero unless built with `Detail::Textured`).
    pub uv: Vec2,
    /// Object-space hit point (procedural textures).
    pub p_object: Vec3,
    /// World-space ∂p/∂u and ∂p/∂v (bump and normal mapping; meaningful only
    /// with `Detail::Textured`).
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    /// Unit direction towards the ray origin.
    pub wo: Vec3,
    /// True when the ray hit the side the geometric normal points to.
    pub front_face: bool,
    pub t: f32,
    pub object: u32,
    pub prim: u32,
}

impl SurfaceInteraction {
    /// A ray origin for leaving the surface along world direction `w`: the hit point
    /// pushed `eps` (world units) along the geometric normal, to the side `w` points to.
    #[inline]
    pub fn offset_origin(&self, w: Vec3, eps: f32) -> Vec3 {
        if w.dot(self.ng) >= 0.0 {
            self.p + self.ng * eps
        } else {
            self.p - self.ng * eps
        }
    }

    /// A ray leaving the surface along world direction `w` (origin offset by `eps`).
    #[inline]
    pub fn spawn_ray(&self, w: Vec3, eps: f32, time: f32) -> Ray {
        Ray {
            origin: self.offset_origin(w, eps),
            dir: w,
            t_min: 0.0,
            t_max: f32::INFINITY,
            time,
        }
    }

    /// A ray from the surface to world point `target` (a light sample): the origin
    /// is offset by `eps` to the side `target` lies on, the ray is aimed from there
    /// at `target` (unit direction) and ends `eps` short of it, at shutter `time`.
    ///
    /// Aiming from the offset origin matters: a ray parallel to the unoffset
    /// direction would meet the light elsewhere, and at grazing emission angles
    /// hit the emitter's own surface before `t_max` (a visible darkening of
    /// next-event estimation near small lights).
    #[inline]
    pub fn spawn_ray_to(&self, target: Vec3, eps: f32, time: f32) -> Ray {
        let origin = self.offset_origin(target - self.p, eps);
        let d = target - origin;
        let len2 = d.length_squared();
        let (len, dir) = if len2 > 1e-30 && len2.is_finite() {
            let r = fast::rsqrt(len2);
            (len2 * r, d * r)
        } else {
            (len2.sqrt(), (target - self.p).normalize_or_zero())
        };
        Ray {
            origin,
            dir,
            t_min: 0.0,
            t_max: (len * (1.0 - 1e-4) - eps).max(0.0),
            time,
        }
    }
}

/// Object-space differential geometry before transformation.
struct Local {
    p: Vec3,
    /// Outward geometric normal (any length).
    ng: Vec3,
    /// Shading normal (any length), if the surface has one distinct from `ng`.
    ns: Option<Vec3>,
    uv: Vec2,
    dpdu: Vec3,
    dpdv: Vec3,
}

/// How much of the differential geometry [`interaction_with`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Point, normals and `wo`: all an untextured material needs. `uv` is
    /// zero and `dpdu`/`dpdv` are unspecified (this skips the sphere's
    /// `acos`/`atan2` and the triangle's texture-space solve).
    Shading,
    /// Also texture coordinates and ∂p/∂u, ∂p/∂v (textures, bump mapping).
    Textured,
}

/// [`interaction_with`] at [`Detail::Textured`].
pub fn interaction(
    shape: &Shape,
    instance: &Instance,
    flat: bool,
    ray: &Ray,
    hit: &Hit,
) -> SurfaceInteraction {
    interaction_with(shape, instance, flat, ray, hit, Detail::Textured)
}

/// Builds the surface interaction of `hit` on `shape` placed by `instance`.
///
/// `flat` forces geometric normals even when the mesh has vertex normals. The ray
/// is the one in whose frame `hit` was found (world space, with its shutter time).
/// Never panics on degenerate input: zero-area triangles and points at the sphere's
/// centre fall back to an arbitrary but unit normal and a tangent frame around it.
pub fn interaction_with(
    shape: &Shape,
    instance: &Instance,
    flat: bool,
    ray: &Ray,
    hit: &Hit,
    detail: Detail,
) -> SurfaceInteraction {
    let textured = detail == Detail::Textured;
    // Most objects sit in the world untransformed: skip the matrix work for them.
    let identity = instance.is_identity();
    let xf = if identity {
        Affine3A::IDENTITY
    } else {
        instance.transform_at(ray.time)
    };
    // Normals transform with the inverse transpose of the linear part.
    let (to_object, normal_xf) = if identity {
        (Affine3A::IDENTITY, Mat3A::IDENTITY)
    } else {
        inverse_and_normal_matrix(&xf)
    };
    let local = match shape {
        Shape::Mesh(mesh) => mesh_local(mesh, hit, flat, textured),
        Shape::Sphere(sphere) => sphere_local(
            sphere,
            (!identity).then_some(&to_object),
            ray,
            hit,
            textured,
        ),
    };
    let p = if identity {
        local.p
    } else {
        xf.transform_point3(local.p)
    };
    // Normals to world space (the identity's product is skipped: it changes
    // nothing but the sign of zero components).
    let to_world_normal = |n: Vec3| {
        if identity {
            n
        } else {
            Vec3::from(normal_xf * Vec3A::from(n))
        }
    };
    let mut ng = safe_normalize(to_world_normal(local.ng), Vec3::Z);
    let wo = outgoing(ray.dir, ng);
    let front_face = wo.dot(ng) >= 0.0;
    if !front_face {
        ng = -ng;
    }
    // Without a shading normal of its own, `ns` is `ng`: already on its side.
    let ns = match local.ns {
        Some(n) => {
            let ns = safe_normalize(to_world_normal(n), ng);
            if ns.dot(ng) < 0.0 { -ns } else { ns }
        }
        None => ng,
    };
    SurfaceInteraction {
        p,
        ng,
        ns,
        uv: local.uv,
        p_object: local.p,
        dpdu: if identity || !textured {
            local.dpdu
        } else {
            xf.transform_vector3(local.dpdu)
        },
        dpdv: if identity || !textured {
            local.dpdv
        } else {
            xf.transform_vector3(local.dpdv)
        },
        wo,
        front_face,
        t: hit.t,
        object: hit.object,
        prim: hit.prim,
    }
}

/// The inverse of `xf` and the inverse transpose of its linear part (both the
/// identity when the transform is singular), from one matrix inversion.
fn inverse_and_normal_matrix(xf: &Affine3A) -> (Affine3A, Mat3A) {
    let m = xf.matrix3;
    let det = m.determinant();
    if det.abs() > 1e-30 && det.is_finite() {
        let inv = m.inverse();
        let to_object = Affine3A {
            matrix3: inv,
            translation: -(inv * xf.translation),
        };
        (to_object, inv.transpose())
    } else {
        (Affine3A::IDENTITY, Mat3A::IDENTITY)
    }
}

/// The unit direction back along a ray of direction `dir`, as an
/// interaction's `wo`: `-dir`, normalised unless it is within 1e-6 of unit
/// length already (bounce and shadow rays carry unit directions: the sqrt is
/// skipped); `fallback` for a zero or non-normalisable direction.
#[inline]
pub fn outgoing(dir: Vec3, fallback: Vec3) -> Vec3 {
    let len2 = dir.length_squared();
    let dir = if (len2 - 1.0).abs() < 1e-6 {
        dir
    } else {
        fast::try_normalize(dir).unwrap_or(Vec3::ZERO)
    };
    if dir == Vec3::ZERO { fallback } else { -dir }
}

fn safe_normalize(v: Vec3, fallback: Vec3) -> Vec3 {
    fast::try_normalize(v).unwrap_or(fallback)
}

fn mesh_local(mesh: &TriangleMesh, hit: &Hit, flat: bool, textured: bool) -> Local {
    let Some(([i0, i1, i2], corners)) = mesh.hit_triangle(hit.prim) else {
        return Local {
            p: Vec3::ZERO,
            ng: Vec3::Z,
            ns: None,
            uv: Vec2::ZERO,
            dpdu: Vec3::X,
            dpdv: Vec3::Y,
        };
    };
    let [p0, p1, p2] = corners;
    let (b1, b2) = (hit.u, hit.v);
    let b0 = 1.0 - b1 - b2;
    let p = blend([b0, b1, b2], corners);
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let ng = winding_normal(corners);

    let ns = if !flat && mesh.normals.len() == mesh.positions.len() && !mesh.normals.is_empty() {
        let n = b0 * mesh.normals[i0] + b1 * mesh.normals[i1] + b2 * mesh.normals[i2];
        (n.length_squared() > 0.0 && n.is_finite()).then_some(n)
    } else {
        None
    };

    if !textured {
        return Local {
            p,
            ng,
            ns,
            uv: Vec2::ZERO,
            dpdu: e1,
            dpdv: e2,
        };
    }
    // Without texture coordinates the barycentrics (b1, b2) serve as (u, v), so that
    // ∂p/∂u = p1 − p0 and ∂p/∂v = p2 − p0 exactly.
    let (uv, mut dpdu, mut dpdv) = if has_uvs(mesh) {
        let (t0, t1, t2) = (mesh.uvs[i0], mesh.uvs[i1], mesh.uvs[i2]);
        let uv = blend([b0, b1, b2], [t0, t1, t2]);
        let (d1, d2) = (t1 - t0, t2 - t0);
        let det = d1.x * d2.y - d1.y * d2.x;
        if det.abs() > 1e-12 {
            let inv = 1.0 / det;
            (
                uv,
                (d2.y * e1 - d1.y * e2) * inv,
                (d1.x * e2 - d2.x * e1) * inv,
            )
        } else {
            (uv, Vec3::ZERO, Vec3::ZERO)
        }
    } else {
        (Vec2::new(b1, b2), e1, e2)
    };
    if !(dpdu.is_finite() && dpdv.is_finite()) || dpdu.cross(dpdv).length_squared() == 0.0 {
        let f = crate::math::Frame::from_normal(ng.normalize());
        dpdu = f.s;
        dpdv = f.t;
    }
    Local {
        p,
        ng,
        ns,
        uv,
        dpdu,
        dpdv,
    }
}

/// The mesh has a texture coordinate per vertex.
fn has_uvs(mesh: &TriangleMesh) -> bool {
    mesh.uvs.len() == mesh.positions.len() && !mesh.uvs.is_empty()
}

/// `b0·a0 + b1·a1 + b2·a2`, in that order (every caller rounds alike).
#[inline]
fn blend<T>([b0, b1, b2]: [f32; 3], [a0, a1, a2]: [T; 3]) -> T
where
    f32: std::ops::Mul<T, Output = T>,
    T: std::ops::Add<Output = T>,
{
    b0 * a0 + b1 * a1 + b2 * a2
}

/// The texture coordinates and object-space point of a hit at barycentrics
/// `(b1, b2)` (Embree's u, v) on triangle `prim` of `mesh`: the `uv` and
/// `p_object` that [`interaction_with`] gives a textured mesh hit, bit for
/// bit. `None` when the triangle cannot be read.
pub fn mesh_texture_point(
    mesh: &TriangleMesh,
    prim: u32,
    b1: f32,
    b2: f32,
) -> Option<(Vec2, Vec3)> {
    let ([i0, i1, i2], corners) = mesh.hit_triangle(prim)?;
    let b = [1.0 - b1 - b2, b1, b2];
    let uv = if has_uvs(mesh) {
        let uv = |i: usize| mesh.uvs.get(i).copied();
        blend(b, [uv(i0)?, uv(i1)?, uv(i2)?])
    } else {
        Vec2::new(b1, b2)
    };
    Some((uv, blend(b, corners)))
}

/// The course's spherical mapping, in object space relative to the centre:
/// θ = acos(y/r), φ = atan2(z, x), u = (π − φ) / 2π, v = θ / π.
/// Returns `(uv, θ, φ)` for a unit direction `d` from the centre.
pub fn sphere_uv(d: Vec3) -> (Vec2, f32, f32) {
    let theta = d.y.clamp(-1.0, 1.0).acos();
    let phi = d.z.atan2(d.x);
    (Vec2::new((PI - phi) / (2.0 * PI), theta / PI), theta, phi)
}

/// `to_object` is the world-to-object transform, `None` for the identity.
fn sphere_local(
    sphere: &Sphere,
    to_object: Option<&Affine3A>,
    ray: &Ray,
    hit: &Hit,
    textured: bool,
) -> Local {
    // Back to object space, then project onto the sphere to remove the error of
    // origin + t·dir.
    let p_world = ray.at(hit.t);
    let p_obj = match to_object {
        Some(m) => m.transform_point3(p_world),
        None => p_world,
    };
    let d = match (p_obj - sphere.center).try_normalize() {
        Some(d) => d,
        None => Vec3::Y,
    };
    let r = sphere.radius;
    let p = sphere.center + d * r;
    if !textured {
        return Local {
            p,
            ng: d,
            ns: None,
            uv: Vec2::ZERO,
            dpdu: Vec3::ZERO,
            dpdv: Vec3::ZERO,
        };
    }
    let (uv, _, _) = sphere_uv(d);
    // sin/cos of θ = acos(d.y) and φ = atan2(d.z, d.x), straight from d.
    let cos_t = d.y.clamp(-1.0, 1.0);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let rho = (d.x * d.x + d.z * d.z).sqrt();
    let (sin_p, cos_p) = if rho > 0.0 {
        (d.z / rho, d.x / rho)
    } else {
        (0.0, 1.0)
    };
    // p = c + r (sinθ cosφ, cosθ, sinθ sinφ), with dφ/du = −2π and dθ/dv = π.
    let mut dpdu = 2.0 * PI * r * Vec3::new(sin_t * sin_p, 0.0, -sin_t * cos_p);
    let mut dpdv = PI * r * Vec3::new(cos_t * cos_p, -sin_t, cos_t * sin_p);
    if dpdu.length_squared() < 1e-12 * r * r {
        // At a pole ∂p/∂u vanishes (∂p/∂v does not): use the direction it has just
        // off the pole, d × ∂p/∂v, with the length it has at the equator.
        dpdu = d.cross(dpdv).normalize_or_zero() * (2.0 * PI * r);
        if dpdu == Vec3::ZERO {
            let f = crate::math::Frame::from_normal(d);
            dpdu = f.s * (2.0 * PI * r);
            dpdv = f.t * (PI * r);
        }
    }
    Local {
        p,
        ng: d,
        ns: None,
        uv,
        dpdu,
        dpdv,
    }
}

#[cfg(test)]
#[path = "interaction_tests.rs"]
mod tests;
