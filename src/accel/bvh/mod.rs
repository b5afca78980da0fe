//! Pure-Rust two-level SAH BVH: the Embree fallback.
//!
//! Bottom level: static mesh instances whose shape is used once, or is small
//! (≤ [`BAKE_MAX_TRIANGLES`]), are baked into world space and merged into one
//! BVH whose triangles remember their instance: a scene of many overlapping
//! parts (the Audi TT is 393 meshes under one transform) then costs one
//! traversal instead of one per overlapping part. Every other shape gets one
//! object-space BVH (`mesh::MeshBvh`) shared by all its instances; spheres
//! are tested analytically. Top level: a BVH over the instances' world boxes
//! (a moving instance's box is the union of its boxes at shutter times 0 and 1,
//! exact for linear translation). A visited instance maps the ray into object
//! space with its world-to-object transform, leaving the direction
//! unnormalised so `t` is shared by both levels; identity instances skip the
//! transform.
//!
//! Guarantees: the same [`Hit`] convention as the other backends; `occluded`
//! stops at the first hit and agrees with `intersect(..).is_some()`; the same
//! input checks as Embree (see [`super::validate::check_shape`]); empty scenes and
//! zero-area triangles are accepted, the latter never hit.

mod build;
mod mesh;
mod node;

use super::brute::intersect_sphere;
use super::validate::{check_instance, check_shape};
use super::{Accel, AccelError, Hit};
use crate::geometry::{Instance, Ray, Shape, Sphere};
use build::{BuildParams, BuildPrim};
use glam::{Affine3A, Vec3, Vec3A};
use mesh::{MeshBvh, Part};
use node::{Aabb, Node, STACK, TraceRay};
use rayon::prelude::*;

/// Static mesh instances of shapes with at most this many triangles are
/// baked into the merged world-space BVH even when the shape is shared.
pub const BAKE_MAX_TRIANGLES: usize = 256;

/// `TopEntry::object` of the merged BVH: the object comes from the triangle.
const PER_TRIANGLE: u32 = u32::MAX;

/// A bottom-level structure.
enum Blas {
    Mesh(MeshBvh),
    Sphere(Sphere),
    /// A shape with no top-level entry of its own (all instances baked).
    Unused,
}

impl Blas {
    fn bounds(&self) -> Aabb {
        match self {
            Blas::Mesh(m) => m.bounds(),
            Blas::Sphere(s) => {
                let r = Vec3A::splat(s.radius);
                let c = Vec3A::from(s.center);
                Aabb {
                    lo: c - r,
                    hi: c + r,
                }
            }
            Blas::Unused => Aabb::EMPTY,
        }
    }
}

/// How a top-level leaf entry maps world rays into object space.
#[derive(Clone, Copy, Debug)]
enum Placement {
    Identity,
    /// World-to-object.
    Static(Affine3A),
    /// World-to-object at time 0, and the world translation over the shutter:
    /// at time `s` the object sees `inv · (o − motion·s)`.
    Moving {
        inv: Affine3A,
        motion: Vec3A,
    },
}

/// A top-level entry, stored in leaf order.
#[derive(Clone, Copy, Debug)]
struct TopEntry {
    placement: Placement,
    /// Index into `Bvh::blas`.
    blas: u32,
    object: u32,
}

/// The BVH backend; see the module docs.
pub struct Bvh {
    /// One per shape, then the merged BVH (if any).
    blas: Vec<Blas>,
    top: Vec<Node>,
    entries: Vec<TopEntry>,
}

impl Bvh {
    /// Builds the bottom levels (in parallel) and the top level. Errors on
    /// the input [`super::validate::check_shape`] and
    /// [`super::validate::check_instance`] reject.
    pub fn new(shapes: &[Shape], instances: &[Instance]) -> Result<Self, AccelError> {
        for (i, s) in shapes.iter().enumerate() {
            check_shape(i, s)?;
        }
        let mut uses = vec![0usize; shapes.len()];
        for (i, inst) in instances.iter().enumerate() {
            check_instance(i, inst, shapes.len())?;
            uses[inst.shape as usize] += 1;
        }
        let baked = |inst: &Instance| {
            let s = inst.shape as usize;
            inst.motion == Vec3::ZERO
                && matches!(&shapes[s], Shape::Mesh(m) if uses[s] == 1 || m.indices.len() <= BAKE_MAX_TRIANGLES)
        };
        let mut needed = vec![false; shapes.len()];
        let mut parts = Vec::new();
        for (i, inst) in instances.iter().enumerate() {
            if baked(inst) {
                let Shape::Mesh(mesh) = &shapes[inst.shape as usize] else {
                    unreachable!("only meshes are baked")
                };
                parts.push(Part {
                    mesh,
                    to_world: inst.object_to_world,
                    object: i as u32,
                });
            } else {
                needed[inst.shape as usize] = true;
            }
        }
        let (mut blas, merged) = rayon::join(
            || {
                shapes
                    .par_iter()
                    .zip(&needed)
                    .map(|(s, &need)| match s {
                        _ if !need => Blas::Unused,
                        Shape::Mesh(m) => Blas::Mesh(MeshBvh::new(m)),
                        Shape::Sphere(s) => Blas::Sphere(*s),
                    })
                    .collect::<Vec<_>>()
            },
            || {
                (!parts.is_empty())
                    .then(|| MeshBvh::merged(&parts))
                    .transpose()
            },
        );
        let mut prims = Vec::new();
        let mut staged = Vec::new();
        if let Some(m) = merged? {
            let b = m.bounds();
            if !b.is_empty() {
                prims.push(BuildPrim::new(b, 0));
                staged.push(TopEntry {
                    placement: Placement::Identity,
                    blas: blas.len() as u32,
                    object: PER_TRIANGLE,
                });
            }
            blas.push(Blas::Mesh(m));
        }
        for (i, inst) in instances.iter().enumerate() {
            if baked(inst) {
                continue;
            }
            let local = blas[inst.shape as usize].bounds();
            if local.is_empty() {
                continue;
            }
            let m = inst.object_to_world;
            let (world, placement) = if inst.is_identity() {
                (local, Placement::Identity)
            } else if inst.motion == Vec3::ZERO {
                (local.transformed(&m), Placement::Static(m.inverse()))
            } else {
                let at0 = local.transformed(&m);
                let motion = Vec3A::from(inst.motion);
                let placement = Placement::Moving {
                    inv: m.inverse(),
                    motion,
                };
                (at0.union(at0.translated(motion)), placement)
            };
            prims.push(BuildPrim::new(world, staged.len() as u32));
            staged.push(TopEntry {
                placement,
                blas: inst.shape,
                object: i as u32,
            });
        }
        let top = build::build(&mut prims, BuildParams::INSTANCES);
        let entries = prims.iter().map(|p| staged[p.id as usize]).collect();
        Ok(Bvh { blas, top, entries })
    }

    /// Top-level traversal; `visit(entry, ray, t_max)` returns true to stop.
    #[inline(always)]
    fn traverse(
        &self,
        ray: &Ray,
        t_max: &mut f32,
        mut visit: impl FnMut(&TopEntry, &TraceRay, &mut f32) -> bool,
    ) {
        let Some(root) = self.top.first() else {
            return;
        };
        let world = TraceRay::from_ray(ray);
        if world.enter(root, *t_max).is_none() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        let mut idx = 0usize;
        loop {
            let node = &self.top[idx];
            if node.is_leaf() {
                let first = node.offset as usize;
                for e in &self.entries[first..first + node.count as usize] {
                    let done = match e.placement {
                        Placement::Identity => visit(e, &world, t_max),
                        Placement::Static(inv) => visit(e, &world.transformed(&inv), t_max),
                        Placement::Moving { inv, motion } => {
                            let shifted =
                                TraceRay::new(world.o - motion * ray.time, world.d, world.t_min);
                            visit(e, &shifted.transformed(&inv), t_max)
                        }
                    };
                    if done {
                        return;
                    }
                }
            } else {
                let (l, r) = (idx + 1, node.offset as usize);
                let tl = world.enter(&self.top[l], *t_max);
                let tr = world.enter(&self.top[r], *t_max);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        stack[sp] = far as u32;
                        sp += 1;
                        idx = near;
                        continue;
                    }
                    (Some(_), None) => {
                        idx = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        idx = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            idx = stack[sp] as usize;
        }
    }
}

impl Accel for Bvh {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut best = None;
        let mut t_max = ray.t_max;
        self.traverse(ray, &mut t_max, |e, r, tm| {
            match &self.blas[e.blas as usize] {
                Blas::Mesh(m) => {
                    if let Some(h) = m.intersect(r, tm) {
                        let object = if e.object == PER_TRIANGLE {
                            h.object
                        } else {
                            e.object
                        };
                        best = Some(Hit {
                            t: h.t,
                            u: h.u,
                            v: h.v,
                            object,
                            prim: h.prim,
                        });
                    }
                }
                Blas::Sphere(s) => {
                    if let Some(t) = sphere(r, s, *tm) {
                        *tm = t;
                        best = Some(Hit {
                            t,
                            u: 0.0,
                            v: 0.0,
                            object: e.object,
                            prim: 0,
                        });
                    }
                }
                Blas::Unused => {}
            }
            false
        });
        best
    }

    fn occluded(&self, ray: &Ray) -> bool {
        let mut hit = false;
        let mut t_max = ray.t_max;
        self.traverse(ray, &mut t_max, |e, r, tm| {
            hit = match &self.blas[e.blas as usize] {
                Blas::Mesh(m) => m.occluded(r, *tm),
                Blas::Sphere(s) => sphere(r, s, *tm).is_some(),
                Blas::Unused => false,
            };
            hit
        });
        hit
    }

    fn name(&self) -> &'static str {
        "bvh"
    }
}

fn sphere(r: &TraceRay, s: &Sphere, t_max: f32) -> Option<f32> {
    let ray = Ray {
        origin: r.o.into(),
        dir: r.d.into(),
        t_min: r.t_min,
        t_max,
        time: 0.0,
    };
    intersect_sphere(&ray, s, t_max)
}
