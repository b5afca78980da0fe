//! The SIMD stage of the wave: the hits on objects the kernel admits
//! ([`FastScene`]) are shaded [`LANES`] at a time over structure-of-arrays
//! lanes ([`kernel`]); the rest, and the lanes the kernel hands back, take the
//! scalar per-vertex steps.
//!
//! The kernel is compiled for AVX-512, AVX2 + FMA and the baseline, and the
//! running CPU picks one (`multiversion`); FMA contraction is not enabled, so
//! every variant rounds as the scalar code does, apart from the kernel's own
//! documented differences.

pub mod direct;
mod kernel;
mod tables;

pub(super) use tables::FastKind;
pub use tables::FastScene;

use super::WAVE;
use super::shadow::ShadowQueue;
use crate::accel::Hit;
use crate::geometry::Shape;
use crate::geometry::interaction::mesh_texture_point;
use crate::integrator::RenderContext;
use crate::integrator::path::{PathState, PathTracer};
use crate::math::Rng;
use crate::math::lanes::LANES;
use crate::texture::DecalMode;
use crate::texture::decal::decal_kd;
use kernel::{KernelParams, VertexLanes};
use tables::FastShape;

/// The kernel's lanes, kept for a whole traced batch of waves: refilling only
/// the active lanes (the others are masked off) saves clearing kilobytes per
/// step.
pub(super) struct Scratch(VertexLanes);

impl Scratch {
    pub(super) fn new() -> Self {
        Scratch(VertexLanes::empty(Rng::new(0, 0).to_parts()))
    }
}

/// Shades the paths `candidates` (path index, index of its hit in `hits`), all
/// hitting objects of `ctx.fast`, one vertex each: their light samples go to
/// `shadow`; the candidates the kernel does not shade are appended to `bailed`.
/// From index `first_special` on the candidates hit spheres or specular
/// objects ([`FastObject::is_special`](tables::FastObject::is_special)): only
/// the kernel calls holding those run the steps they need.
#[allow(clippy::too_many_arguments)]
pub(super) fn shade(
    tracer: &PathTracer,
    ctx: &RenderContext<'_>,
    paths: &mut [PathState; WAVE],
    rngs: &mut [Rng],
    hits: &[Option<Hit>],
    candidates: &[(u8, u8)],
    first_special: usize,
    shadow: &mut ShadowQueue,
    bailed: &mut Vec<(u8, u8)>,
    scratch: &mut Scratch,
) {
    let params = KernelParams {
        tracer,
        lights: ctx.lights,
        eps: ctx.scene.shadow_ray_epsilon,
        fast: &ctx.fast,
    };
    let lanes = &mut scratch.0;
    for (c, chunk) in candidates.chunks(LANES).enumerate() {
        let special = c * LANES + chunk.len() > first_special;
        gather(lanes, tracer, ctx, paths, rngs, hits, chunk, special);
        shade_lanes(lanes, &params, special);
        scatter(lanes, paths, rngs, chunk, shadow, bailed);
    }
}

/// The kernel, compiled per instruction set; the CPU picks at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn shade_lanes(lanes: &mut VertexLanes, params: &KernelParams<'_>, special: bool) {
    if special {
        kernel::shade::<true>(lanes, params);
    } else {
        kernel::shade::<false>(lanes, params);
    }
}

/// Fills `v` with the lanes of the paths `chunk` (at most [`LANES`]); the
/// lanes past the chunk keep stale data but are inactive. `special`: the
/// call runs the sphere and specular steps, so their fields are filled too.
#[allow(clippy::too_many_arguments)]
fn gather(
    v: &mut VertexLanes,
    tracer: &PathTracer,
    ctx: &RenderContext<'_>,
    paths: &[PathState; WAVE],
    rngs: &[Rng],
    hits: &[Option<Hit>],
    chunk: &[(u8, u8)],
    special: bool,
) {
    v.active = crate::math::lanes::Mask::splat(false);
    for (lane, &(i, k)) in chunk.iter().enumerate() {
        let (path, rng) = (&paths[i as usize], &rngs[i as usize]);
        let Some(hit) = hits[k as usize] else {
            continue;
        };
        let Some(object) = ctx.fast.object(hit.object) else {
            continue;
        };
        if !set_hit_geometry(v, lane, ctx, &hit, object, special) {
            continue;
        }
        v.active.set(lane, true);
        if special {
            v.t.0[lane] = hit.t;
        }
        v.set_object(
            lane,
            hit.object,
            object,
            tracer.strategy(object.ks),
            special,
        );
        if object.textured {
            let Some(kd) = textured_kd(ctx, &hit, object) else {
                v.active.set(lane, false);
                continue;
            };
            v.set_textured_kd(lane, object, kd, special);
        }
        v.origin.set_lane(lane, path.ray.origin);
        v.dir.set_lane(lane, path.ray.dir);
        v.time.0[lane] = path.ray.time;
        v.beta.set_lane(lane, path.beta);
        v.potential.set_lane(lane, path.potential);
        v.l.set_lane(lane, path.l);
        v.depth[lane] = path.depth;
        v.has_prev_pdf.set(lane, path.prev_pdf.is_some());
        v.prev_pdf.0[lane] = path.prev_pdf.unwrap_or(0.0);
        v.prev_p.set_lane(lane, path.prev_p);
        (v.rng.state[lane], v.rng.inc[lane]) = rng.to_parts();
    }
}

/// Fills lane `lane`'s hit geometry for `hit` on `object`: a triangle's
/// world-space corners and barycentrics, or a sphere's centre and radius
/// (`special`: the sphere flag too). False when the triangle cannot be read
/// (the lane must then stay inactive).
#[inline(always)]
fn set_hit_geometry(
    v: &mut VertexLanes,
    lane: usize,
    ctx: &RenderContext<'_>,
    hit: &Hit,
    object: &tables::FastObject,
    special: bool,
) -> bool {
    match &object.shape {
        FastShape::Mesh {
            shape,
            to_world,
            mirrored,
            stored,
        } => {
            let corners = match stored {
                Some(stored) => ctx.fast.stored_corners(*stored, hit.prim),
                None => lookup_corners(ctx, *shape, hit.prim, *to_world, *mirrored),
            };
            let Some(c) = corners else {
                return false;
            };
            // World-space corners: the same point and normal as the
            // reference's object-space ones moved by the transform, up to
            // rounding; a mirroring one swapped two corners, so the
            // barycentrics swap too.
            let (b1, b2) = if *mirrored {
                (hit.v, hit.u)
            } else {
                (hit.u, hit.v)
            };
            if special {
                v.sphere.set(lane, false);
            }
            v.p0.set_lane(lane, c[0]);
            v.p1.set_lane(lane, c[1]);
            v.p2.set_lane(lane, c[2]);
            v.b1.0[lane] = b1;
            v.b2.0[lane] = b2;
        }
        FastShape::Sphere { center, radius } => {
            v.sphere.set(lane, true);
            v.center.set_lane(lane, *center);
            v.radius.0[lane] = *radius;
        }
    }
    true
}

/// The diffuse coefficient at `hit` on textured mesh `object`: the
/// material's (the table's model holds it), changed by each of the object's
/// textures in order, read at
/// the finest level as the path tracer's hits read them (`surface_at`).
/// `None` when the hit's triangle cannot be read (the lane then stays
/// inactive, for the scalar steps).
fn textured_kd(
    ctx: &RenderContext<'_>,
    hit: &Hit,
    object: &tables::FastObject,
) -> Option<glam::Vec3> {
    let FastShape::Mesh { shape, .. } = object.shape else {
        return None;
    };
    let Some(Shape::Mesh(mesh)) = ctx.scene.shapes.get(shape as usize) else {
        return None;
    };
    let (uv, p_object) = mesh_texture_point(mesh, hit.prim, hit.u, hit.v)?;
    let scene_object = ctx.scene.objects.get(hit.object as usize)?;
    let mut kd = object.smooth.kd;
    for &t in &scene_object.textures {
        // The other admitted mode (`replace_background`) does nothing at a hit.
        if let Some(texture) = ctx.scene.textures.get(t as usize)
            && matches!(texture.decal, DecalMode::ReplaceKd | DecalMode::BlendKd)
        {
            kd = decal_kd(texture.decal, kd, texture.eval(uv, p_object));
        }
    }
    Some(kd)
}

/// The world-space corners of triangle `prim` of mesh `shape`, read from the
/// mesh (for meshes past `tables::CORNER_BUDGET`).
fn lookup_corners(
    ctx: &RenderContext<'_>,
    shape: u32,
    prim: u32,
    to_world: Option<glam::Affine3A>,
    mirrored: bool,
) -> Option<[glam::Vec3; 3]> {
    let Some(Shape::Mesh(mesh)) = ctx.scene.shapes.get(shape as usize) else {
        return None;
    };
    // The corners `mesh_local` reads (clamped primitive, missing ones at 0).
    let (_, corners) = mesh.hit_triangle(prim)?;
    Some(tables::world_corners(corners, to_world, mirrored))
}

/// Writes the shaded lanes back to their paths and streams, queues their
/// shadow rays, and lists the lanes the kernel handed back in `bailed`.
fn scatter(
    v: &VertexLanes,
    paths: &mut [PathState; WAVE],
    rngs: &mut [Rng],
    chunk: &[(u8, u8)],
    shadow: &mut ShadowQueue,
    bailed: &mut Vec<(u8, u8)>,
) {
    for (lane, &(i, k)) in chunk.iter().enumerate() {
        if !v.active.get(lane) || v.bail.get(lane) {
            bailed.push((i, k));
            continue;
        }
        let path = &mut paths[i as usize];
        path.beta = v.beta.lane(lane);
        path.potential = v.potential.lane(lane);
        path.l = v.l.lane(lane);
        path.depth = v.depth[lane];
        path.prev_pdf = v.has_prev_pdf.get(lane).then_some(v.prev_pdf.0[lane]);
        path.prev_p = v.prev_p.lane(lane);
        path.alive = v.alive.get(lane);
        if path.alive {
            path.ray = kernel::next_ray(v, lane);
        }
        rngs[i as usize] = Rng::from_parts(v.rng.state[lane], v.rng.inc[lane]);
        if v.has_shadow.get(lane) {
            shadow.push(
                i as usize,
                kernel::shadow_ray(v, lane),
                v.shadow_c.lane(lane),
            );
        }
    }
}
