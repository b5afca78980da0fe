//! The Whitted tracer's camera vertices over lanes: for camera rays that hit
//! objects of [`FastScene`](super::FastScene) with a plain material (no
//! specular lobe, so no branches and no absorption follow), the hit point and
//! normal, one light sample per light and the smooth part's `f·cos θ` are
//! computed [`LANES`] at a time with the path kernel's steps (`kernel::surface`,
//! `kernel::eval_cos`, `kernel::shadow_lanes`).
//!
//! The specification is the tracer's own camera vertex (`Whitted::reach`,
//! then `shade_direct` and `local_light`): the same formulas in the same
//! order, each sample drawing one 2D sample per light from its own stream in
//! light order, each sample's shadow rays handed on in light order. Sphere
//! lights (placed by a similarity, seen from outside), mesh lights, area
//! lights and environment lights are sampled lane-wise
//! (`SphereLight::sample_sphere`, `MeshLight::sample`, `AreaLight::sample`,
//! `EnvironmentLight::sample`); every other light by its scalar
//! `LightSet::sample_li` per lane. Rounding differs as the path kernel's does (`kernel` module docs);
//! `tests/whitted_batch.rs` holds the two to each other per sample.

use super::kernel::{self, VertexLanes};
use super::tables::FastSpecular;
use super::{Scratch, set_hit_geometry};
use crate::accel::Hit;
use crate::bsdf::SamplingStrategy;
use crate::geometry::Ray;
use crate::integrator::{RenderContext, RenderStats};
use crate::light::Light;
use crate::light::mesh::MeshLight;
use crate::math::Rng;
use crate::math::lanes::{F32s, LANES, Mask, V3s};
use glam::Vec3;

/// The lanes of a batch's camera vertices, kept per thread.
pub struct DirectScratch(Scratch);

impl Default for DirectScratch {
    fn default() -> Self {
        DirectScratch(Scratch::new())
    }
}

/// Shades the camera vertices of samples `0..n` (`rays[i]` met `hits[i]`)
/// that the lanes take: writes their emission and ambient light to `out[i]`,
/// and calls `shadow(i, ray, radiance)` for each of their light samples that
/// brings light if `ray` is unoccluded. Appends every other sample (misses,
/// objects the lanes do not take, back faces of triangles) to `rest`, its
/// stream untouched: the caller shades those.
#[allow(clippy::too_many_arguments)]
pub fn shade_camera_hits(
    ctx: &RenderContext<'_>,
    rays: &[Ray],
    hits: &[Option<Hit>],
    rngs: &mut [Rng],
    out: &mut [Vec3],
    shadow: &mut impl FnMut(usize, Ray, Vec3),
    rest: &mut Vec<u32>,
    stats: &mut RenderStats,
    scratch: &mut DirectScratch,
) {
    let n = rays.len().min(hits.len()).min(rngs.len()).min(out.len());
    let mut batch = CameraBatch {
        ctx,
        rays,
        hits,
        rngs,
        out,
        shadow,
        rest,
        stats,
    };
    let v = &mut scratch.0.0;
    let mut chunk = [0u32; LANES];
    let mut len = 0;
    for (i, hit) in hits[..n].iter().enumerate() {
        if takes(ctx, hit) {
            chunk[len] = i as u32;
            len += 1;
            if len == LANES {
                batch.shade_chunk(v, &chunk);
                len = 0;
            }
        } else {
            batch.rest.push(i as u32);
        }
    }
    if len > 0 {
        batch.shade_chunk(v, &chunk[..len]);
    }
}

/// The camera samples of one [`shade_camera_hits`] call and where their
/// results go.
struct CameraBatch<'a, 'c, F> {
    ctx: &'a RenderContext<'c>,
    rays: &'a [Ray],
    hits: &'a [Option<Hit>],
    rngs: &'a mut [Rng],
    out: &'a mut [Vec3],
    shadow: &'a mut F,
    rest: &'a mut Vec<u32>,
    stats: &'a mut RenderStats,
}

/// The lanes take a hit on an object of the table with a plain material and
/// no textures (the tracer reads camera hits' textures through mip levels
/// chosen by the pixel's footprint, which the lanes do not).
#[inline]
fn takes(ctx: &RenderContext<'_>, hit: &Option<Hit>) -> bool {
    hit.and_then(|h| ctx.fast.object(h.object))
        .is_some_and(|o| o.specular == FastSpecular::None && !o.textured)
}

impl<F: FnMut(usize, Ray, Vec3)> CameraBatch<'_, '_, F> {
    /// [`shade_camera_hits`] for the samples `chunk` (at most [`LANES`], all
    /// taken), in the lanes `v`.
    fn shade_chunk(&mut self, v: &mut VertexLanes, chunk: &[u32]) {
        let ctx = self.ctx;
        v.active = Mask::splat(false);
        for (lane, &i) in chunk.iter().enumerate() {
            let (ray, i) = (&self.rays[i as usize], i as usize);
            let Some(hit) = self.hits[i] else { continue };
            let Some(object) = ctx.fast.object(hit.object) else {
                continue;
            };
            if !set_hit_geometry(v, lane, ctx, &hit, object, true) {
                continue;
            }
            v.active.set(lane, true);
            v.t.0[lane] = hit.t;
            v.set_object(lane, hit.object, object, SamplingStrategy::Cosine, true);
            v.origin.set_lane(lane, ray.origin);
            v.dir.set_lane(lane, ray.dir);
            v.time.0[lane] = ray.time;
        }
        let s = surface_lanes(v);
        // `reach`: the back of a triangle (culled, or counted) is the caller's.
        let shaded = v.active & (s.front_face | v.sphere);
        for (lane, &i) in chunk.iter().enumerate() {
            if !shaded.get(lane) {
                self.rest.push(i);
            }
        }
        let mut light_lanes = kernel::LightLanes::empty();
        let draws = shaded & s.smooth;
        for light in 0..ctx.lights.len() {
            if !draws.any() {
                break;
            }
            light_lanes.sampled = Mask::splat(false);
            let (mut ux, mut uy) = (F32s::splat(0.0), F32s::splat(0.0));
            for lane in draws.lanes() {
                let u = self.rngs[chunk[lane] as usize].next_2d();
                (ux.0[lane], uy.0[lane]) = (u.x, u.y);
            }
            // Sphere lights' cones, mesh lights' triangles, area lights'
            // parallelograms and environment lights' texels lane-wise; every
            // other light (and the lanes inside a sphere light) by its
            // scalar `sample_li`.
            let mut scalar = draws;
            match ctx.lights.get(light) {
                Some(Light::Sphere { light: sphere, .. }) => {
                    if let Some((center, radius)) = sphere.world_sphere() {
                        let (cone, inside) = sphere_cone_lanes(s.p, ux, uy, center, radius, draws);
                        light_lanes.set_shape(&cone, sphere.radiance);
                        scalar = inside;
                    }
                }
                Some(Light::Mesh { light: mesh, .. }) => {
                    let t = mesh_light_lanes(mesh, s.p, ux, uy, draws);
                    light_lanes.set_shape(&t, mesh.radiance);
                    scalar = Mask::splat(false);
                }
                Some(Light::Area(area)) => {
                    let t = area_light_lanes(area, s.p, ux, uy, draws);
                    light_lanes.set_shape(&t, area.radiance);
                    scalar = Mask::splat(false);
                }
                Some(Light::Environment(env)) => {
                    let (e, li) = env_light_lanes(env, ux, uy, draws);
                    light_lanes.merge(draws, &e, li);
                    scalar = Mask::splat(false);
                }
                _ => {}
            }
            for lane in scalar.lanes() {
                let u = glam::Vec2::new(ux.0[lane], uy.0[lane]);
                let Some(ls) = ctx.lights.sample_li(light, s.p.lane(lane), u) else {
                    continue;
                };
                if ls.pdf.is_nan() || ls.pdf <= 0.0 || ls.li == Vec3::ZERO {
                    continue;
                }
                light_lanes.set_sample(lane, &ls);
            }
            let c = contribution_lanes(v, &s, &light_lanes, ctx);
            for lane in c.ok.lanes() {
                let ray = Ray {
                    origin: c.origin.lane(lane),
                    dir: c.dir.lane(lane),
                    t_min: 0.0,
                    t_max: c.t_max.0[lane],
                    time: v.time.0[lane],
                };
                (self.shadow)(chunk[lane] as usize, ray, c.radiance.lane(lane));
            }
        }
        // `local_light`: emission plus the ambient term.
        for lane in shaded.lanes() {
            let i = chunk[lane] as usize;
            let object = &ctx.scene.objects[v.object[lane] as usize];
            let ambient = ctx
                .scene
                .materials
                .get(object.material as usize)
                .map_or(Vec3::ZERO, |m| m.ambient);
            self.out[i] = object.emission.unwrap_or(Vec3::ZERO) + ctx.scene.ambient_light * ambient;
            self.stats.simd_vertices += 1;
        }
    }
}

/// `kernel::sphere_cone_lanes`, compiled per instruction set.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn sphere_cone_lanes(
    p: V3s,
    ux: F32s,
    uy: F32s,
    center: Vec3,
    radius: f32,
    draws: Mask,
) -> (kernel::ShapeSampleLanes, Mask) {
    kernel::sphere_cone_lanes(p, ux, uy, center, radius, draws)
}

/// `kernel::area_sample_lanes`, compiled per instruction set.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn area_light_lanes(
    light: &crate::light::area::AreaLight,
    p: V3s,
    ux: F32s,
    uy: F32s,
    draws: Mask,
) -> kernel::ShapeSampleLanes {
    kernel::area_sample_lanes(p, ux, uy, light, draws)
}

/// `kernel::env_sample_lanes`, compiled per instruction set.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn env_light_lanes(
    light: &crate::light::environment::EnvironmentLight,
    ux: F32s,
    uy: F32s,
    draws: Mask,
) -> (kernel::ShapeSampleLanes, V3s) {
    kernel::env_sample_lanes(light, ux, uy, draws)
}

/// `MeshLight::sample` for the lanes `draws` at points `p`: a triangle picked
/// ∝ area with `ux` (remapped for the point), a uniform point in it.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn mesh_light_lanes(
    m: &MeshLight,
    p: V3s,
    ux: F32s,
    uy: F32s,
    draws: Mask,
) -> kernel::ShapeSampleLanes {
    let (tri, ur) = m.pick_triangle_lanes(ux);
    let mut q = [V3s::splat(0.0); 3];
    let mut qn = V3s::splat(0.0);
    m.triangle_lanes(&tri, draws, &mut q, &mut qn);
    let inv_area = F32s::splat(1.0 / m.area);
    let two_sided = Mask::splat(m.two_sided);
    kernel::triangle_sample_lanes(p, &q, qn, ur, uy, inv_area, two_sided, draws)
}

/// What each lane's light sample brings (`light_contribution`): the shadow
/// ray and its radiance, where `ok`.
struct ContributionLanes {
    origin: V3s,
    dir: V3s,
    t_max: F32s,
    radiance: V3s,
    ok: Mask,
}

/// The lanes' hit points and normals, compiled per instruction set.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn surface_lanes(v: &VertexLanes) -> kernel::SurfaceLanes {
    kernel::surface::<true>(v)
}

/// `light_contribution` lane-wise: `f·cos θ` of the smooth part, the shadow
/// ray to the sampled point (or along `wi` for lights at infinity) and
/// `f · li / pdf`; lanes where `f` is zero bring nothing.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx2+fma",
))]
fn contribution_lanes(
    v: &VertexLanes,
    s: &kernel::SurfaceLanes,
    ls: &kernel::LightLanes,
    ctx: &RenderContext<'_>,
) -> ContributionLanes {
    let eps = ctx.scene.shadow_ray_epsilon;
    let f = kernel::eval_cos(v, s, ls.wi, &ctx.fast);
    let zero = F32s::splat(0.0);
    let f_zero = f.x.eq(zero) & f.y.eq(zero) & f.z.eq(zero);
    let (origin, dir, t_max) = kernel::shadow_lanes(s, ls.wi, ls.distance, eps);
    let fl = f.mul_elem(ls.li);
    ContributionLanes {
        origin,
        dir,
        t_max,
        radiance: V3s {
            x: fl.x / ls.pdf,
            y: fl.y / ls.pdf,
            z: fl.z / ls.pdf,
        },
        ok: ls.sampled & !f_zero,
    }
}
