//! The SIMD vertex kernel: one turn of the path tracer's loop for [`LANES`]
//! paths at once, over structure-of-arrays lanes, for hits on the objects
//! [`FastScene`] admits.
//!
//! Each step below is the scalar step of the same name in `integrator::path`
//! (`reach_surface`, `on_emitter_hit`, `sample_ld`, `roulette`,
//! `continue_path`), written lane-wise with the same formulas in the same
//! order and drawing from each path's own stream in the same order; those
//! steps are the specification (`tests/path_wave.rs` holds the kernel to them).
//! What differs is rounding: sine and cosine come from a polynomial, and
//! `1/√x` is computed exactly rather than from the hardware estimate.
//!
//! Light sampling picks one light per lane and samples mesh, area, sphere and
//! environment lights lane-wise, every other kind with its scalar
//! `LightSet::sample_li`.

use super::tables::{FastObject, FastScene, FastSpecular, KdTerms};
use crate::bsdf::SamplingStrategy;
use crate::geometry::Ray;
use crate::integrator::path::{PathTracer, Roulette};
use crate::light::environment::EnvironmentLight;
use crate::light::{Light, LightSample, LightSet};
use crate::math::lanes::{F32s, LANES, Mask, V3s};
use crate::math::rng::RngLanes;
use crate::math::{INV_2PI, INV_PI, PI};

/// The paths of one kernel call, lane by lane: their state before the vertex
/// (filled by the caller) and after it (read back by the caller).
#[derive(Clone, Copy, Debug)]
pub struct VertexLanes {
    /// Lanes holding a path (the rest are padding and ignored).
    pub active: Mask,
    // ---- the path's ray and its hit
    pub origin: V3s,
    pub dir: V3s,
    pub time: F32s,
    /// Barycentrics of the hit (Embree's u, v).
    pub b1: F32s,
    pub b2: F32s,
    /// The hit triangle's corners.
    pub p0: V3s,
    pub p1: V3s,
    pub p2: V3s,
    /// The hit's ray parameter (`Hit::t`).
    pub t: F32s,
    /// Lanes that hit a sphere (of `center`, `radius`) rather than a triangle.
    pub sphere: Mask,
    pub center: V3s,
    pub radius: F32s,
    // ---- the object's material and emission
    /// Scene object of the hit (glossy lanes look their model up by it).
    pub object: [u32; LANES],
    /// Lanes whose object is textured: their diffuse coefficient at the hit
    /// is `kd`, which replaces the model's (`set_textured_kd`).
    pub textured: Mask,
    pub kd: V3s,
    /// Lanes whose smooth part has a glossy lobe (evaluated by the scalar model).
    pub glossy: Mask,
    /// Lanes sampling the smooth part cosine-weighted, or by the BRDF (the
    /// scalar mixture); the others sample uniformly.
    pub cosine: Mask,
    pub brdf: Mask,
    pub f: V3s,
    pub reflectance: V3s,
    pub has_smooth: Mask,
    pub emits: Mask,
    pub radiance: V3s,
    pub two_sided: Mask,
    pub inv_area: F32s,
    pub light_pmf: F32s,
    /// Lanes whose material is a perfect mirror (of `mirror_reflectance`) or
    /// a perfect dielectric (of index `eta`, absorbing inside where `absorbs`,
    /// with Beer's coefficient `absorption`); the rest have no specular lobe.
    pub mirror: Mask,
    pub mirror_reflectance: V3s,
    pub dielectric: Mask,
    pub eta: F32s,
    pub absorbs: Mask,
    pub absorption: V3s,
    /// The smooth part's weight against the specular branches.
    pub smooth_weight: F32s,
    // ---- the path
    pub beta: V3s,
    pub potential: V3s,
    pub l: V3s,
    pub depth: [u32; LANES],
    pub has_prev_pdf: Mask,
    pub prev_pdf: F32s,
    pub prev_p: V3s,
    pub rng: RngLanes,
    // ---- results
    /// Lanes the kernel did not shade (a camera ray meeting a back face):
    /// the scalar steps take them, from the state above as it was.
    pub bail: Mask,
    /// Paths that go on (with `origin`/`dir` their next ray).
    pub alive: Mask,
    /// Lanes with a shadow ray, its ray and what it adds if unoccluded.
    pub has_shadow: Mask,
    pub shadow_origin: V3s,
    pub shadow_dir: V3s,
    pub shadow_t_max: F32s,
    pub shadow_c: V3s,
}

impl VertexLanes {
    /// All lanes empty; fill lanes with [`set_object`](Self::set_object) and the path fields.
    pub fn empty(rng_template: (u64, u64)) -> Self {
        let z = V3s::splat(0.0);
        let zf = F32s::splat(0.0);
        let no = Mask::splat(false);
        VertexLanes {
            active: no,
            origin: z,
            dir: V3s::splat(1.0),
            time: zf,
            b1: zf,
            b2: zf,
            p0: z,
            p1: z,
            p2: z,
            t: zf,
            sphere: no,
            center: z,
            radius: zf,
            object: [0; LANES],
            textured: no,
            kd: z,
            glossy: no,
            cosine: no,
            brdf: no,
            f: z,
            reflectance: z,
            has_smooth: no,
            emits: no,
            radiance: z,
            two_sided: no,
            inv_area: zf,
            light_pmf: zf,
            mirror: no,
            mirror_reflectance: z,
            dielectric: no,
            eta: zf,
            absorbs: no,
            absorption: z,
            smooth_weight: zf,
            beta: z,
            potential: z,
            l: z,
            depth: [0; LANES],
            has_prev_pdf: no,
            prev_pdf: zf,
            prev_p: z,
            rng: RngLanes {
                state: [rng_template.0; LANES],
                inc: [rng_template.1; LANES],
            },
            bail: no,
            alive: no,
            has_shadow: no,
            shadow_origin: z,
            shadow_dir: z,
            shadow_t_max: zf,
            shadow_c: z,
        }
    }

    /// Lane `i` hits object `object`, `o`, whose smooth part is sampled with
    /// `strategy`. The fields only the special steps read (spheres, specular
    /// lobes) are filled when `special` (the call runs [`shade`] with them).
    pub fn set_object(
        &mut self,
        i: usize,
        object: u32,
        o: &FastObject,
        strategy: SamplingStrategy,
        special: bool,
    ) {
        self.object[i] = object;
        self.textured.set(i, false);
        self.glossy.set(i, !o.diffuse_only);
        self.cosine.set(i, strategy == SamplingStrategy::Cosine);
        self.brdf.set(i, strategy == SamplingStrategy::Brdf);
        self.f.set_lane(i, o.f);
        self.reflectance.set_lane(i, o.reflectance);
        self.has_smooth.set(i, o.has_smooth);
        self.emits.set(i, o.emitter.is_some());
        if let Some(e) = &o.emitter {
            self.radiance.set_lane(i, e.radiance);
            self.two_sided.set(i, e.two_sided);
            self.inv_area.0[i] = e.inv_area;
            self.light_pmf.0[i] = e.pmf;
        }
        if !special {
            return;
        }
        self.smooth_weight.0[i] = o.smooth_weight;
        let (mirror, dielectric) = match o.specular {
            FastSpecular::None => (false, false),
            FastSpecular::Mirror { reflectance } => {
                self.mirror_reflectance.set_lane(i, reflectance);
                (true, false)
            }
            FastSpecular::Dielectric { eta, absorption } => {
                self.eta.0[i] = eta;
                self.absorption.set_lane(i, absorption);
                self.absorbs.set(i, absorption != glam::Vec3::ZERO);
                (false, true)
            }
        };
        self.mirror.set(i, mirror);
        self.dielectric.set(i, dielectric);
        if !dielectric {
            self.absorbs.set(i, false);
        }
    }

    /// Lane `i` (set by [`set_object`](Self::set_object) to textured object
    /// `o`) has diffuse coefficient `kd` at its hit: every number the object's
    /// `kd` decided is replaced by this one's, as the scalar steps build the
    /// hit's BSDF from the textured `kd`.
    pub fn set_textured_kd(&mut self, i: usize, o: &FastObject, kd: glam::Vec3, special: bool) {
        let terms = KdTerms::of(&crate::bsdf::SmoothBrdf { kd, ..o.smooth });
        self.textured.set(i, true);
        self.kd.set_lane(i, kd);
        self.f.set_lane(i, terms.f);
        self.reflectance.set_lane(i, terms.reflectance);
        self.has_smooth.set(i, terms.has_smooth);
        if special {
            self.smooth_weight.0[i] = terms.smooth_weight;
        }
    }
}

/// What the kernel needs besides the lanes.
pub struct KernelParams<'a> {
    pub tracer: &'a PathTracer,
    pub lights: &'a LightSet,
    /// The scene's `ShadowRayEpsilon`.
    pub eps: f32,
    /// The objects of the lanes (their glossy models).
    pub fast: &'a FastScene,
}

/// The shading point of every lane.
pub(super) struct SurfaceLanes {
    pub(super) p: V3s,
    /// Unit geometric normal, flipped to the side of `wo` (also the shading normal).
    pub(super) n: V3s,
    /// The shading frame's tangents (`Frame::from_normal(n)`).
    fs: V3s,
    ft: V3s,
    /// The unit direction towards the ray's origin.
    wo: V3s,
    /// `wo` in that frame (`lo.z = wo·n`).
    lo: V3s,
    pub(super) front_face: Mask,
    /// Lanes with a smooth part here (a dielectric's coat is outside only).
    pub(super) smooth: Mask,
}

/// One vertex of every active lane (module docs). `SPECIAL`: some lane hit
/// a sphere or has a specular lobe (their steps are compiled out of the
/// calls without such lanes, which the caller makes most calls). Without
/// it the sphere and lobe fields are stale and must not be read, and the
/// steps skip the arithmetic of the lobe-free constants too: LLVM does not
/// fold masks and lanes that go through memory (removing those guards
/// cost 0.7 % more instructions on the bench box).
#[inline(always)]
pub fn shade<const SPECIAL: bool>(v: &mut VertexLanes, params: &KernelParams<'_>) {
    let tracer = params.tracer;
    let s = surface::<SPECIAL>(v);
    // reach_surface: a camera ray meeting the back of a triangle goes to the
    // scalar steps (culling or the back-face count); a ray that travelled
    // inside an absorbing dielectric is attenuated.
    let first = Mask::from_fn(|i| v.depth[i] == 0);
    v.bail = v.active & first & !s.front_face;
    if SPECIAL {
        v.bail = v.bail & !v.sphere;
    }
    let live = v.active & !v.bail;
    if SPECIAL {
        absorb(v, &s, live);
    }
    let emitted = on_emitter_hit(v, &s, tracer.nee);
    let branches = if SPECIAL {
        specular_branches(v, &s, live)
    } else {
        BranchLanes::none()
    };
    let limit = tracer.bounce_limit();
    let bounce = Mask::from_fn(|i| v.depth[i] < limit);
    sample_ld::<SPECIAL>(v, &s, &branches, live & bounce, live & !bounce, params);
    let (continues, scale) = roulette(v, live, bounce, emitted, tracer);
    v.shadow_c = v.shadow_c.scale(scale);
    continue_path::<SPECIAL>(v, &s, &branches, continues, params);
}

/// Beer's law (`Surface::beer_transmittance`) for the lanes of `live` whose
/// ray reached the inside of an absorbing dielectric: `β *= e^(−c·d)`, `d`
/// the distance travelled. Per lane: `exp` has no lane-wise form here, and
/// few lanes take it.
#[inline(always)]
fn absorb(v: &mut VertexLanes, s: &SurfaceLanes, live: Mask) {
    let inside = live & v.absorbs & !s.front_face;
    if !inside.any() {
        return;
    }
    for i in inside.lanes() {
        let distance = v.t.0[i] * v.dir.lane(i).length();
        let transmittance = (-v.absorption.lane(i) * distance).exp();
        v.beta.set_lane(i, v.beta.lane(i) * transmittance);
    }
}

/// The hit point and its normal (`mesh_local` and `interaction_with` for a
/// flat-shaded triangle whose corners the gather put in world space).
#[inline(always)]
pub(super) fn surface<const SPECIAL: bool>(v: &VertexLanes) -> SurfaceLanes {
    let b0 = 1.0 - v.b1 - v.b2;
    let mut p = v.p0.scale(b0) + v.p1.scale(v.b1) + v.p2.scale(v.b2);
    let raw = (v.p1 - v.p0).cross(v.p2 - v.p0);
    let valid = raw.length_squared().gt(F32s::splat(0.0)) & raw.is_finite();
    let mut raw = valid.select3(raw, z_axis());
    let spheres = v.active & v.sphere;
    if SPECIAL && spheres.any() {
        // `sphere_local`: the hit point projected onto the sphere, whose
        // outward normal is the direction from the centre.
        let at = v.origin + v.dir.scale(v.t);
        let d = normalize_or(at - v.center, y_axis());
        p = spheres.select3(v.center + d.scale(v.radius), p);
        raw = spheres.select3(d, raw);
    }
    let n = normalize_or(raw, z_axis());
    let len2 = v.dir.length_squared();
    let unit = (len2 - 1.0).abs().lt(F32s::splat(1e-6));
    let dir = unit.select3(v.dir, normalize_or(v.dir, V3s::splat(0.0)));
    let degenerate =
        dir.x.eq(F32s::splat(0.0)) & dir.y.eq(F32s::splat(0.0)) & dir.z.eq(F32s::splat(0.0));
    let wo = degenerate.select3(n, -dir);
    let front_face = wo.dot(n).ge(F32s::splat(0.0));
    let n = front_face.select3(n, -n);
    let (fs, ft) = frame(n);
    let lo = V3s {
        x: wo.dot(fs),
        y: wo.dot(ft),
        z: wo.dot(n),
    };
    SurfaceLanes {
        p,
        n,
        fs,
        ft,
        wo,
        lo,
        front_face,
        smooth: if SPECIAL {
            v.has_smooth & !(v.dielectric & !front_face)
        } else {
            v.has_smooth
        },
    }
}

/// Adds the MIS-weighted emission of emitter hits to `l`; returns what it
/// added (for the course roulette).
#[inline(always)]
fn on_emitter_hit(v: &mut VertexLanes, s: &SurfaceLanes, nee: bool) -> V3s {
    let zero = F32s::splat(0.0);
    let shows = v.emits & (v.two_sided | s.front_face);
    let nonzero = !(v.radiance.x.eq(zero) & v.radiance.y.eq(zero) & v.radiance.z.eq(zero));
    let counts = v.active & !v.bail & shows & nonzero;
    let light_pdf = v.light_pmf * area_to_solid_angle(v.inv_area, v.prev_p, s.p, s.n);
    let weighted = v.has_prev_pdf & Mask::splat(nee);
    let w = weighted.select(power_heuristic(v.prev_pdf, light_pdf), F32s::splat(1.0));
    let emitted = counts.select3(v.beta.mul_elem(v.radiance).scale(w), V3s::splat(0.0));
    v.l = v.l + emitted;
    emitted
}

/// The light sample of lanes `bouncing` (which weigh it against BSDF sampling)
/// and `last` (full weight: no BSDF sample follows), as the scalar `sample_ld`.
#[inline(always)]
fn sample_ld<const SPECIAL: bool>(
    v: &mut VertexLanes,
    s: &SurfaceLanes,
    branches: &BranchLanes,
    bouncing: Mask,
    last: Mask,
    params: &KernelParams<'_>,
) {
    let draws = (bouncing | last) & s.smooth & Mask::splat(params.tracer.nee);
    v.has_shadow = Mask::splat(false);
    if !draws.any() {
        return;
    }
    let u_pick = v.rng.next_f32(draws);
    let ux = v.rng.next_f32(draws);
    let uy = v.rng.next_f32(draws);
    let ls = sample_lights(s, draws, bouncing, u_pick, ux, uy, params.lights);
    let LightLanes {
        wi,
        li,
        distance,
        pdf,
        pmf,
        findable,
        sampled,
    } = ls;
    let f = eval_cos(v, s, wi, params.fast);
    let zero = F32s::splat(0.0);
    let f_zero = f.x.eq(zero) & f.y.eq(zero) & f.z.eq(zero);
    let ok = sampled & !f_zero & pdf.gt(zero) & pmf.gt(zero);
    (v.shadow_origin, v.shadow_dir, v.shadow_t_max) = shadow_lanes(s, wi, distance, params.eps);
    let pl = pmf * pdf;
    // `Bsdf::pdf`: the probability of picking the smooth part times its density.
    let mut bsdf_pdf = bsdf_pdf(v, s, wi, params.fast);
    if SPECIAL {
        bsdf_pdf = branches.p_smooth_pdf * bsdf_pdf;
    }
    let w = findable.select(power_heuristic(pl, bsdf_pdf), F32s::splat(1.0));
    v.shadow_c = v.beta.mul_elem(f.mul_elem(li).scale(w / pl));
    v.has_shadow = ok;
}

/// One light sample per lane of `draws`.
pub(super) struct LightLanes {
    pub(super) wi: V3s,
    pub(super) li: V3s,
    pub(super) distance: F32s,
    pub(super) pdf: F32s,
    pub(super) pmf: F32s,
    /// BSDF sampling could have found the sample (MIS applies).
    pub(super) findable: Mask,
    /// Lanes with a sample.
    pub(super) sampled: Mask,
}

impl LightLanes {
    /// No lane has a sample.
    pub(super) fn empty() -> Self {
        LightLanes {
            wi: V3s::splat(0.0),
            li: V3s::splat(0.0),
            distance: F32s::splat(0.0),
            pdf: F32s::splat(0.0),
            pmf: F32s::splat(0.0),
            findable: Mask::splat(false),
            sampled: Mask::splat(false),
        }
    }

    /// The lanes of `sample` (a light of radiance `radiance`) replace all
    /// lanes; a black light gives no sample.
    #[inline(always)]
    pub(super) fn set_shape(&mut self, sample: &ShapeSampleLanes, radiance: glam::Vec3) {
        self.wi = sample.wi;
        self.distance = sample.distance;
        self.pdf = sample.pdf;
        self.li = V3s::from_vec3(radiance);
        self.sampled = sample.ok & Mask::splat(radiance != glam::Vec3::ZERO);
    }

    /// The lanes `these` take the samples `sample` with radiance `li`; those
    /// of `sample.ok` (within `these`) are sampled. The others keep theirs.
    #[inline(always)]
    pub(super) fn merge(&mut self, these: Mask, sample: &ShapeSampleLanes, li: V3s) {
        self.wi = these.select3(sample.wi, self.wi);
        self.li = these.select3(li, self.li);
        self.distance = these.select(sample.distance, self.distance);
        self.pdf = these.select(sample.pdf, self.pdf);
        self.sampled = self.sampled | (these & sample.ok);
    }

    /// Lane `i` has the scalar sample `ls` (its pmf and `findable` aside).
    #[inline(always)]
    pub(super) fn set_sample(&mut self, i: usize, ls: &LightSample) {
        self.sampled.set(i, true);
        self.wi.set_lane(i, ls.wi);
        self.li.set_lane(i, ls.li);
        self.distance.0[i] = ls.distance;
        self.pdf.0[i] = ls.pdf;
    }
}

/// Picks one light per lane ∝ power (`LightSet::pick`) and samples it:
/// mesh lights lane-wise (`MeshLight::sample`: a triangle ∝ area, a uniform
/// point in it), area lights ([`area_sample_lanes`]), environment lights
/// ([`env_sample_lanes`]) and sphere lights seen from outside too
/// ([`sphere_cone_lanes`]), every other kind with its scalar `sample_li`.
#[inline(always)]
fn sample_lights(
    s: &SurfaceLanes,
    draws: Mask,
    bouncing: Mask,
    u_pick: F32s,
    ux: F32s,
    uy: F32s,
    lights: &LightSet,
) -> LightLanes {
    let mut out = LightLanes::empty();
    // The mesh-light lanes' triangles, gathered for the lane-wise part.
    let mut mesh = Mask::splat(false);
    let mut q = [V3s::splat(0.0); 3];
    let mut qn = V3s::splat(0.0);
    let mut ur = F32s::splat(0.0);
    let mut inv_area = F32s::splat(0.0);
    let mut two_sided = Mask::splat(false);
    let Some((picked, pmf)) = lights.pick_lanes(u_pick) else {
        return out;
    };
    out.pmf = draws.select(pmf, out.pmf);
    // One pass per distinct light among the lanes (most scenes have one or a
    // few): a mesh light's lanes pick their triangles together.
    let mut todo = draws;
    while let Some(first) = todo.lanes().next() {
        let light = picked[first];
        let these = todo & Mask::from_fn(|i| picked[i] == light);
        todo = todo & !these;
        let light = light as usize;
        let can_be_hit = lights.can_be_hit(light);
        out.findable = out.findable | (these & bouncing & Mask::splat(can_be_hit));
        if let Some(Light::Mesh { light: m, .. }) = lights.get(light) {
            let (tri, u) = m.pick_triangle_lanes(ux);
            m.triangle_lanes(&tri, these, &mut q, &mut qn);
            out.li = these.select3(V3s::from_vec3(m.radiance), out.li);
            mesh = mesh | these;
            ur = these.select(u, ur);
            inv_area = these.select(F32s::splat(1.0 / m.area), inv_area);
            two_sided = two_sided | (these & Mask::splat(m.two_sided));
            continue;
        }
        if let Some(Light::Area(area)) = lights.get(light) {
            let t = area_sample_lanes(s.p, ux, uy, area, these);
            out.merge(these, &t, V3s::from_vec3(area.radiance));
            continue;
        }
        if let Some(Light::Environment(env)) = lights.get(light) {
            let (e, li) = env_sample_lanes(env, ux, uy, these);
            out.merge(these, &e, li);
            continue;
        }
        let mut scalar = these;
        if let Some(Light::Sphere { light: sphere, .. }) = lights.get(light)
            && let Some((center, radius)) = sphere.world_sphere()
        {
            // Seen from outside, a sphere light's cone lane-wise.
            let (cone, inside) = sphere_cone_lanes(s.p, ux, uy, center, radius, these);
            out.merge(these & !inside, &cone, V3s::from_vec3(sphere.radiance));
            scalar = inside;
        }
        for i in scalar.lanes() {
            let Some(ls) = lights.sample_li(light, s.p.lane(i), glam::Vec2::new(ux.0[i], uy.0[i]))
            else {
                continue;
            };
            out.set_sample(i, &ls);
            out.findable.set(i, out.findable.get(i) && !ls.delta);
        }
    }
    if mesh.any() {
        let t = triangle_sample_lanes(s.p, &q, qn, ur, uy, inv_area, two_sided, mesh);
        out.wi = mesh.select3(t.wi, out.wi);
        out.distance = mesh.select(t.distance, out.distance);
        out.pdf = mesh.select(t.pdf, out.pdf);
        out.sampled = out.sampled | t.ok;
    }
    out
}

/// The environment light's samples for the lanes `draws`
/// ([`EnvironmentLight::sample_lanes`]), at infinite distance, and the
/// radiance each brings.
#[inline(always)]
pub(super) fn env_sample_lanes(
    env: &EnvironmentLight,
    ux: F32s,
    uy: F32s,
    draws: Mask,
) -> (ShapeSampleLanes, V3s) {
    let e = env.sample_lanes(ux, uy, draws);
    let sample = ShapeSampleLanes {
        wi: e.wi,
        distance: F32s::splat(f32::INFINITY),
        pdf: e.pdf,
        ok: e.ok,
    };
    (sample, e.li)
}

/// A light's sample per lane, from a point on the light's surface: the
/// direction, distance and solid-angle pdf from the shading point.
pub(super) struct ShapeSampleLanes {
    pub(super) wi: V3s,
    pub(super) distance: F32s,
    pub(super) pdf: F32s,
    /// Lanes with a usable sample.
    pub(super) ok: Mask,
}

/// `SphereLight::sample_sphere` for the lanes `draws` at points `p`, outside
/// the sphere (`center`, `radius`): a direction uniform in the cone that sees
/// it (`warp::uniform_cone_narrow` in the frame around the centre's
/// direction) and the distance to its near side; also the lanes inside (or
/// on) the sphere, which sample its surface instead.
#[inline(always)]
pub(super) fn sphere_cone_lanes(
    p: V3s,
    ux: F32s,
    uy: F32s,
    center: glam::Vec3,
    radius: f32,
    draws: Mask,
) -> (ShapeSampleLanes, Mask) {
    let zero = F32s::splat(0.0);
    let dc = V3s::from_vec3(center) - p;
    let d2 = dc.length_squared();
    let r2 = F32s::splat(radius * radius);
    let outside = d2.gt(r2 * 1.0001);
    // `visible_cone`: 1 − cos θmax without cancellation, and the uniform pdf.
    let sin2 = r2 / d2;
    let cos_max = (1.0 - sin2).max(zero).sqrt();
    let one_minus = sin2 / (1.0 + cos_max);
    let pdf = (1.0 + cos_max) * d2 / (2.0 * PI * r2);
    let inv_d = 1.0 / d2.sqrt();
    let a = ux * one_minus;
    let sin2_t = (a * (2.0 - a)).max(zero);
    let disc = (r2 - d2 * sin2_t).max(zero);
    let t = (d2 * inv_d * (1.0 - a) - disc.sqrt()).max(zero);
    let n = dc.scale(inv_d);
    let (fs, ft) = frame(n);
    let sin_t = sin2_t.sqrt();
    let (sin_p, cos_p) = (2.0 * PI * uy).sin_cos();
    let wi = fs.scale(sin_t * cos_p) + ft.scale(sin_t * sin_p) + n.scale(1.0 - a);
    let sample = ShapeSampleLanes {
        wi,
        distance: t,
        pdf,
        ok: draws & outside & d2.is_finite() & t.gt(zero) & pdf.is_finite(),
    };
    (sample, draws & !outside)
}

/// The point of triangle `q` (winding normal `qn`) at `(ur, uy)`
/// (`warp::uniform_triangle`, `ur` the pick's remapped sample) seen from
/// `p`, with the mesh light's `1 / area` and sidedness (`ShapeSample::from_area`;
/// `ok` also needs the triangle to face `p` unless two-sided).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn triangle_sample_lanes(
    p: V3s,
    q: &[V3s; 3],
    qn: V3s,
    ur: F32s,
    uy: F32s,
    inv_area: F32s,
    two_sided: Mask,
    lanes: Mask,
) -> ShapeSampleLanes {
    let su = ur.sqrt();
    let (b1, b2) = (1.0 - su, uy * su);
    let target = q[0].scale(1.0 - b1 - b2) + q[1].scale(b1) + q[2].scale(b2);
    point_sample_lanes(p, target, qn, inv_area, two_sided, lanes)
}

/// `AreaLight::sample` for the lanes `lanes` at points `p`: the point
/// `center + (ux − ½)·edge_u + (uy − ½)·edge_v` of the parallelogram, seen
/// from `p` (both faces emit).
#[inline(always)]
pub(super) fn area_sample_lanes(
    p: V3s,
    ux: F32s,
    uy: F32s,
    light: &crate::light::area::AreaLight,
    lanes: Mask,
) -> ShapeSampleLanes {
    let target = V3s::from_vec3(light.center)
        + V3s::from_vec3(light.edge_u).scale(ux - 0.5)
        + V3s::from_vec3(light.edge_v).scale(uy - 0.5);
    point_sample_lanes(
        p,
        target,
        V3s::from_vec3(light.normal),
        F32s::splat(1.0 / light.area),
        Mask::splat(true),
        lanes,
    )
}

/// `ShapeSample::from_area` for the lanes `lanes`: the light's point `target`
/// (unit normal `n`, area density `inv_area`) seen from `p`; `ok` also needs
/// the light to face `p` unless `two_sided`.
#[inline(always)]
fn point_sample_lanes(
    p: V3s,
    target: V3s,
    qn: V3s,
    inv_area: F32s,
    two_sided: Mask,
    lanes: Mask,
) -> ShapeSampleLanes {
    let d = target - p;
    let d2 = d.length_squared();
    let inv_distance = 1.0 / d2.sqrt();
    let wi = d.scale(inv_distance);
    let cos = qn.dot(wi).abs();
    let pdf = inv_area * d2 / cos;
    let zero = F32s::splat(0.0);
    let facing = two_sided | qn.dot(wi).lt(zero);
    let ok = lanes
        & d2.gt(F32s::splat(1e-30))
        & d2.is_finite()
        & cos.gt(F32s::splat(1e-7))
        & pdf.gt(zero)
        & pdf.is_finite()
        & facing;
    ShapeSampleLanes {
        wi,
        distance: d2 * inv_distance,
        pdf,
        ok,
    }
}

/// Russian roulette and the stop rule: which lanes go on to a BSDF sample, and
/// the factor on their light sample (the scalar `roulette`).
#[inline(always)]
fn roulette(
    v: &mut VertexLanes,
    live: Mask,
    bounce: Mask,
    emitted: V3s,
    tracer: &PathTracer,
) -> (Mask, F32s) {
    let one = F32s::splat(1.0);
    let zero = F32s::splat(0.0);
    let mut continues = live & bounce;
    if !tracer.rr {
        return (continues, one);
    }
    let q = match tracer.roulette {
        Roulette::Course => {
            let p = v.potential;
            ((p.x + p.y + p.z) / 3.0).min(one)
        }
        Roulette::Unbiased => {
            let deep = Mask::from_fn(|i| v.depth[i] >= tracer.rr_depth);
            let b = v.beta;
            deep.select(b.x.max(b.y).max(b.z).min(one), one)
        }
    };
    let plays = continues & q.lt(one);
    let draws = plays & q.gt(zero);
    let u = v.rng.next_f32(draws);
    let killed = plays & !(draws & u.lt(q));
    let survives = plays & !killed;
    continues = continues & !killed;
    let mut scale = one;
    if tracer.roulette == Roulette::Course {
        scale = survives.select(1.0 / q, one);
        v.l = v.l + survives.select3(emitted.scale(scale - 1.0), V3s::splat(0.0));
    }
    // `β /= q` per component, as the scalar code divides.
    let divided = V3s {
        x: v.beta.x / q,
        y: v.beta.y / q,
        z: v.beta.z / q,
    };
    v.beta = survives.select3(divided, v.beta);
    (continues, scale)
}

/// The ideal specular branches of the lanes with a lobe
/// (`specular::ideal_branches` about the normal, which is the shading normal
/// here) and their pick against the smooth part (`Bsdf::sample`,
/// `Bsdf::smooth_probability`). Lanes without a lobe pick the smooth part
/// with probability 1.
struct BranchLanes {
    /// Lanes with a specular lobe.
    lobe: Mask,
    /// The reflected direction and its weight; `reflects` where that branch exists.
    wr: V3s,
    reflect_weight: V3s,
    reflects: Mask,
    /// The refracted direction and its weight; `refracts` where it exists.
    wt: V3s,
    refract_weight: V3s,
    refracts: Mask,
    /// Pick weights: the smooth part's, each branch's (0 where absent).
    ws: F32s,
    w_reflect: F32s,
    w_refract: F32s,
    /// `ws + w_reflect + w_refract`, in `Bsdf::sample`'s order.
    total: F32s,
    /// The probability `Bsdf::pdf` gives the smooth part (1 without a lobe).
    p_smooth_pdf: F32s,
}

impl BranchLanes {
    /// No lane has a lobe.
    #[inline(always)]
    fn none() -> Self {
        let zero = F32s::splat(0.0);
        let none = V3s::splat(0.0);
        BranchLanes {
            lobe: Mask::splat(false),
            wr: none,
            reflect_weight: none,
            reflects: Mask::splat(false),
            wt: none,
            refract_weight: none,
            refracts: Mask::splat(false),
            ws: zero,
            w_reflect: zero,
            w_refract: zero,
            total: zero,
            p_smooth_pdf: F32s::splat(1.0),
        }
    }
}

/// The branches of the lanes of `live` with a lobe, at their `wo`.
#[inline(always)]
fn specular_branches(v: &VertexLanes, s: &SurfaceLanes, live: Mask) -> BranchLanes {
    let zero = F32s::splat(0.0);
    let one = F32s::splat(1.0);
    let none = V3s::splat(0.0);
    let lobe = live & (v.mirror | v.dielectric);
    let mut b = BranchLanes {
        lobe,
        ..BranchLanes::none()
    };
    if !lobe.any() {
        return b;
    }
    let (n, wo) = (s.n, s.wo);
    let cos_o = s.lo.z;
    let facing = lobe & cos_o.gt(zero);
    b.wr = normalize_or(n.scale(2.0 * cos_o) - wo, none);
    // Dielectric: the relative index seen from wo's side, Fresnel's F.
    let eta = s.front_face.select(v.eta, 1.0 / v.eta);
    let ci = cos_o.max(zero).min(one);
    let eta_ok = eta.gt(zero) & eta.is_finite();
    let sin2_t = (1.0 - ci * ci) / (eta * eta);
    let tir = sin2_t.ge(one);
    // The refracted cosine (`fresnel::cos_transmitted`; 0 where `tir`).
    let cos_t = (1.0 - sin2_t).max(zero).sqrt();
    let r_par = (eta * ci - cos_t) / (eta * ci + cos_t);
    let r_perp = (ci - eta * cos_t) / (ci + eta * cos_t);
    let f = 0.5 * (r_par * r_par + r_perp * r_perp);
    let f = (eta_ok & !tir & f.is_finite()).select(f.max(zero).min(one), one);
    let reflect_weight = v
        .mirror
        .select3(v.mirror_reflectance, V3s { x: f, y: f, z: f });
    let rw = reflect_weight;
    let positive = rw.x.gt(zero) | rw.y.gt(zero) | rw.z.gt(zero);
    b.reflect_weight = reflect_weight;
    b.reflects = facing & positive & rw.is_finite() & b.wr.is_finite();
    // `specular::refract`, where the ray is not totally reflected.
    let wt_raw = V3s {
        x: -wo.x / eta,
        y: -wo.y / eta,
        z: -wo.z / eta,
    } + n.scale(ci / eta - cos_t);
    let len2 = wt_raw.length_squared();
    let normalizable = len2.gt(zero) & len2.is_finite();
    b.wt = wt_raw.scale(1.0 / len2.sqrt());
    let g = 1.0 - f;
    b.refract_weight = V3s { x: g, y: g, z: g };
    b.refracts = facing
        & v.dielectric
        & eta_ok
        & sin2_t.lt(one)
        & normalizable
        & g.gt(zero)
        & b.wt.is_finite();
    let pick = |c: V3s| {
        let w = (c.x + c.y + c.z) / 3.0;
        w.is_finite().select(w.max(zero), zero)
    };
    b.ws = s.smooth.select(v.smooth_weight, zero);
    b.w_reflect = b.reflects.select(pick(b.reflect_weight), zero);
    b.w_refract = b.refracts.select(pick(b.refract_weight), zero);
    b.total = b.ws + b.w_reflect + b.w_refract;
    // `smooth_probability` sums the branches first: the same rounding.
    let sum = b.ws + (b.w_reflect + b.w_refract);
    let p = sum.gt(zero).select(b.ws / sum, zero);
    b.p_smooth_pdf = lobe.select(p, one);
    b
}

/// Samples the BSDF for the next ray of lanes `continues` and updates the
/// throughput, the course potential and the MIS state (the scalar
/// `continue_path`): the smooth part, or (lanes with a specular lobe) one of
/// `branches` picked ∝ weight; sets [`VertexLanes::alive`].
#[inline(always)]
fn continue_path<const SPECIAL: bool>(
    v: &mut VertexLanes,
    s: &SurfaceLanes,
    branches: &BranchLanes,
    continues: Mask,
    params: &KernelParams<'_>,
) {
    let zero = F32s::splat(0.0);
    let uc = v.rng.next_f32(continues);
    let ux = v.rng.next_f32(continues);
    let uy = v.rng.next_f32(continues);
    let cos_o = s.lo.z;
    // The pick between the smooth part and the branches (`Bsdf::sample`).
    let b = branches;
    let lobe = continues & b.lobe;
    let mut smooth = continues & !lobe;
    let mut p_smooth = F32s::splat(1.0);
    let mut delta = Mask::splat(false);
    let mut take_refract = Mask::splat(false);
    if SPECIAL && lobe.any() {
        let picked = lobe & b.total.gt(zero);
        let x = uc.max(zero).min(F32s::splat(1.0)) * b.total;
        let count_zero = !b.reflects & !b.refracts;
        let picks_smooth = x.lt(b.ws) | count_zero;
        smooth = smooth | (picked & picks_smooth);
        p_smooth = lobe.select(b.ws / b.total, p_smooth);
        delta = picked & !picks_smooth;
        let x = x - b.ws;
        take_refract = !b.reflects | (b.refracts & !x.lt(b.w_reflect));
    }
    // Each warp only where some lane takes it (the others' `local` is unused:
    // BRDF lanes are sampled below, and lanes that stop are masked off).
    let none = V3s::splat(0.0);
    let takes_cosine = smooth & v.cosine;
    let takes_uniform = smooth & !v.cosine & !v.brdf;
    let cosine = if takes_cosine.any() {
        cosine_hemisphere(ux, uy)
    } else {
        none
    };
    let uniform = if takes_uniform.any() {
        uniform_hemisphere(ux, uy)
    } else {
        none
    };
    let mut local = v.cosine.select3(cosine, uniform);
    let mut sampled = Mask::splat(true);
    let mut scalar = smooth & v.brdf & s.smooth & cos_o.gt(zero);
    if SPECIAL {
        scalar = scalar & p_smooth.gt(zero);
    }
    if scalar.any() {
        let lo = s.lo;
        for i in scalar.lanes() {
            let u = glam::Vec2::new(ux.0[i], uy.0[i]);
            match model(v, params.fast, i).sample_mixture(lo.lane(i), u) {
                Some(li) => local.set_lane(i, li),
                None => sampled.set(i, false),
            }
        }
    }
    let mut wi = s.fs.scale(local.x) + s.ft.scale(local.y) + s.n.scale(local.z);
    let mut pdf = strategy_pdf(v, s, local, params.fast);
    if SPECIAL {
        pdf = p_smooth * pdf;
    }
    let value = smooth_eval_cos(v, s, local, params.fast);
    let mut weight = V3s {
        x: value.x / pdf,
        y: value.y / pdf,
        z: value.z / pdf,
    };
    let mut smooth_ok = smooth
        & sampled
        & s.smooth
        & cos_o.gt(zero)
        & local.z.gt(zero)
        & wi.dot(s.n).gt(zero)
        & pdf.gt(zero)
        & pdf.is_finite();
    if SPECIAL {
        smooth_ok = smooth_ok & p_smooth.gt(zero);
    }
    if SPECIAL && delta.any() {
        // The picked branch: its direction, on its side of the surface, and
        // its weight over the probability of picking it.
        let w_pick = take_refract.select(b.w_refract, b.w_reflect);
        let prob = w_pick / b.total;
        let dwi = take_refract.select3(b.wt, b.wr);
        let bw = take_refract.select3(b.refract_weight, b.reflect_weight);
        let side = dwi.dot(s.n);
        let on_side = take_refract.select(-side, side).gt(zero);
        let delta_ok = delta & on_side & cos_o.gt(zero);
        wi = delta_ok.select3(dwi, wi);
        weight = delta_ok.select3(
            V3s {
                x: bw.x / prob,
                y: bw.y / prob,
                z: bw.z / prob,
            },
            weight,
        );
        pdf = delta_ok.select(prob, pdf);
        delta = delta_ok;
    }
    let weight_zero = weight.x.eq(zero) & weight.y.eq(zero) & weight.z.eq(zero);
    let carries = weight.is_finite() & !weight_zero;
    let smooth_ok = smooth_ok & carries;
    let delta_ok = delta & carries;
    let ok = if SPECIAL {
        smooth_ok | delta_ok
    } else {
        smooth_ok
    };
    v.beta = ok.select3(v.beta.mul_elem(weight), v.beta);
    if params.tracer.rr && params.tracer.roulette == Roulette::Course {
        // The reflectance bounced off: `(kd + ks)·cos θi`, or a branch's weight.
        let r = v.reflectance.scale(wi.dot(s.n).max(zero));
        let r = if SPECIAL {
            delta_ok.select3(weight, r)
        } else {
            r
        };
        v.potential = ok.select3(v.potential.mul_elem(r), v.potential);
    }
    v.has_prev_pdf = if SPECIAL {
        smooth_ok | (v.has_prev_pdf & !delta_ok)
    } else {
        smooth_ok | v.has_prev_pdf
    };
    v.prev_pdf = smooth_ok.select(pdf, v.prev_pdf);
    v.prev_p = ok.select3(s.p, v.prev_p);
    v.origin = ok.select3(offset_origin(s, wi, params.eps), v.origin);
    v.dir = ok.select3(wi, v.dir);
    // One more bounce in the lanes of `ok`, without a branch per lane.
    for (i, depth) in v.depth.iter_mut().enumerate() {
        *depth += ok.bits(i) & 1;
    }
    v.alive = ok;
}

// ---------------------------------------------------------------------------
// Lane-wise forms of the scalar helpers
// ---------------------------------------------------------------------------

#[inline(always)]
fn z_axis() -> V3s {
    V3s {
        x: F32s::splat(0.0),
        y: F32s::splat(0.0),
        z: F32s::splat(1.0),
    }
}

#[inline(always)]
fn y_axis() -> V3s {
    V3s {
        x: F32s::splat(0.0),
        y: F32s::splat(1.0),
        z: F32s::splat(0.0),
    }
}

/// `v / |v|`, or `fallback` where `|v|²` is zero, tiny (below 1e-30) or not finite.
#[inline(always)]
fn normalize_or(v: V3s, fallback: V3s) -> V3s {
    let len2 = v.length_squared();
    let ok = len2.gt(F32s::splat(1e-30)) & len2.is_finite();
    ok.select3(v.scale(1.0 / len2.sqrt()), fallback)
}

/// The surface point offset by `eps` along the normal, to the side `w` points to.
#[inline(always)]
fn offset_origin(s: &SurfaceLanes, w: V3s, eps: f32) -> V3s {
    let out = w.dot(s.n).ge(F32s::splat(0.0));
    let e = F32s::splat(eps);
    out.select3(s.p + s.n.scale(e), s.p - s.n.scale(e))
}

/// The shadow ray of a light sample in direction `wi` at `distance`: to the
/// sampled point (`spawn_ray_to`), or along `wi` for lights at infinity
/// (`spawn_ray`); origin, direction and `t_max`.
#[inline(always)]
pub(super) fn shadow_lanes(
    s: &SurfaceLanes,
    wi: V3s,
    distance: F32s,
    eps: f32,
) -> (V3s, V3s, F32s) {
    let at_point = distance.is_finite();
    let target = s.p + wi.scale(distance);
    let (to_origin, to_dir, to_t_max) = spawn_to(s, target, eps);
    let along_origin = offset_origin(s, wi, eps);
    (
        at_point.select3(to_origin, along_origin),
        at_point.select3(to_dir, wi),
        at_point.select(to_t_max, F32s::splat(f32::INFINITY)),
    )
}

/// `spawn_ray_to(target)`: origin, unit direction and `t_max` of a ray from
/// the surface ending `eps` short of `target`.
#[inline(always)]
fn spawn_to(s: &SurfaceLanes, target: V3s, eps: f32) -> (V3s, V3s, F32s) {
    let origin = offset_origin(s, target - s.p, eps);
    let d = target - origin;
    let len2 = d.length_squared();
    let ok = len2.gt(F32s::splat(1e-30)) & len2.is_finite();
    let r = 1.0 / len2.sqrt();
    let fallback = {
        let n = target - s.p;
        let rcp = 1.0 / n.length_squared().sqrt();
        let good = rcp.is_finite() & rcp.gt(F32s::splat(0.0));
        good.select3(n.scale(rcp), V3s::splat(0.0))
    };
    let len = ok.select(len2 * r, len2.sqrt());
    let dir = ok.select3(d.scale(r), fallback);
    let t_max = (len * (1.0 - 1e-4) - eps).max(F32s::splat(0.0));
    (origin, dir, t_max)
}

/// `pdf_area · d² / |cos θ_light|` seen from `p_ref` (0 when degenerate).
#[inline(always)]
fn area_to_solid_angle(pdf_area: F32s, p_ref: V3s, p_light: V3s, n_light: V3s) -> F32s {
    let zero = F32s::splat(0.0);
    let d = p_light - p_ref;
    let d2 = d.length_squared();
    let cos = (n_light.dot(d) / d2.sqrt()).abs();
    let pdf = pdf_area * d2 / cos;
    let ok = d2.gt(zero) & cos.gt(F32s::splat(1e-7)) & pdf.is_finite();
    ok.select(pdf, zero)
}

/// Power heuristic (β = 2) of `a` against `b`, as `path::power_heuristic`.
#[inline(always)]
fn power_heuristic(a: F32s, b: F32s) -> F32s {
    let (a2, b2) = (a * a, b * b);
    let sum = a2 + b2;
    let w = sum.gt(F32s::splat(0.0)).select(a2 / sum, F32s::splat(0.0));
    let infinite = a2.eq(F32s::splat(f32::INFINITY));
    infinite.select(F32s::splat(1.0), w)
}

/// The smooth part's `f·cos θi` in world directions (`Bsdf::eval_cos` on a
/// flat surface: the shading normal is the geometric one).
#[inline(always)]
pub(super) fn eval_cos(v: &VertexLanes, s: &SurfaceLanes, wi: V3s, fast: &FastScene) -> V3s {
    let zero = F32s::splat(0.0);
    let above = s.lo.z.gt(zero) & wi.dot(s.n).gt(zero) & s.smooth;
    above.select3(
        smooth_eval_cos(v, s, to_local(s, wi), fast),
        V3s::splat(0.0),
    )
}

/// `SmoothBrdf::eval_cos(wo, wi)` with `wi` local: lane-wise for diffuse-only
/// models, by the scalar model in glossy lanes.
#[inline(always)]
fn smooth_eval_cos(v: &VertexLanes, s: &SurfaceLanes, li: V3s, fast: &FastScene) -> V3s {
    let zero = F32s::splat(0.0);
    let co = s.lo.z;
    let above = co.gt(zero) & li.z.gt(zero);
    let value = v.f.scale(li.z);
    let keep = above & value.is_finite();
    let mut out = keep.select3(value.max(V3s::splat(0.0)), V3s::splat(0.0));
    let glossy = v.glossy & v.active & s.smooth;
    if glossy.any() {
        let lo = s.lo;
        for i in 0..LANES {
            if glossy.get(i) {
                out.set_lane(i, model(v, fast, i).eval_cos(lo.lane(i), li.lane(i)));
            }
        }
    }
    out
}

/// `Bsdf::pdf` of the light direction `wi` (smooth part only, picked with
/// probability 1).
#[inline(always)]
fn bsdf_pdf(v: &VertexLanes, s: &SurfaceLanes, wi: V3s, fast: &FastScene) -> F32s {
    let zero = F32s::splat(0.0);
    let (co, ci) = (s.lo.z, wi.dot(s.n));
    let above = co.gt(zero) & ci.gt(zero);
    above.select(strategy_pdf(v, s, to_local(s, wi), fast), zero)
}

/// The lane's strategy's solid-angle density of local direction `li`
/// (`Bsdf::strategy_pdf`; the BRDF mixture by the scalar model).
#[inline(always)]
fn strategy_pdf(v: &VertexLanes, s: &SurfaceLanes, li: V3s, fast: &FastScene) -> F32s {
    let zero = F32s::splat(0.0);
    let up = li.z.gt(zero);
    let cosine = up.select(li.z * INV_PI, zero);
    let uniform = up.select(F32s::splat(INV_2PI), zero);
    let mut out = v.cosine.select(cosine, uniform);
    let brdf = v.brdf & v.active;
    if brdf.any() {
        let lo = s.lo;
        for i in 0..LANES {
            if brdf.get(i) {
                out.0[i] = model(v, fast, i).pdf_mixture(lo.lane(i), li.lane(i));
            }
        }
    }
    out
}

/// World direction `w` in the lanes' shading frames (`Frame::to_local`).
#[inline(always)]
fn to_local(s: &SurfaceLanes, w: V3s) -> V3s {
    V3s {
        x: w.dot(s.fs),
        y: w.dot(s.ft),
        z: w.dot(s.n),
    }
}

/// The smooth model of lane `i`'s object (lanes only hold objects of
/// `fast`), with the lane's own `kd` where the object is textured.
#[inline(always)]
fn model(v: &VertexLanes, fast: &FastScene, i: usize) -> crate::bsdf::SmoothBrdf {
    let smooth = fast.object(v.object[i]).map_or_else(black, |o| o.smooth);
    if v.textured.get(i) {
        crate::bsdf::SmoothBrdf {
            kd: v.kd.lane(i),
            ..smooth
        }
    } else {
        smooth
    }
}

/// A model that reflects nothing (never used: every lane's object is in the table).
fn black() -> crate::bsdf::SmoothBrdf {
    crate::bsdf::SmoothBrdf::new(glam::Vec3::ZERO, glam::Vec3::ZERO, None, 1.0, 1.0)
}

/// `Frame::from_normal`: the tangents `s`, `t` around unit `n`.
#[inline(always)]
pub(super) fn frame(n: V3s) -> (V3s, V3s) {
    let sign = n.z.signum_nonzero();
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let s = V3s {
        x: 1.0 + sign * n.x * n.x * a,
        y: sign * b,
        z: -sign * n.x,
    };
    let t = V3s {
        x: b,
        y: sign + n.y * n.y * a,
        z: -n.y,
    };
    (s, t)
}

/// `warp::uniform_hemisphere`.
#[inline(always)]
fn uniform_hemisphere(ux: F32s, uy: F32s) -> V3s {
    let z = ux;
    let r = (1.0 - z * z).max(F32s::splat(0.0)).sqrt();
    let (sin, cos) = (2.0 * PI * uy).sin_cos();
    V3s {
        x: r * cos,
        y: r * sin,
        z,
    }
}

/// `warp::cosine_hemisphere` through the concentric disk.
#[inline(always)]
fn cosine_hemisphere(ux: F32s, uy: F32s) -> V3s {
    let zero = F32s::splat(0.0);
    let ox = 2.0 * ux - 1.0;
    let oy = 2.0 * uy - 1.0;
    let centre = ox.eq(zero) & oy.eq(zero);
    let wide = ox.abs().gt(oy.abs());
    let r = wide.select(ox, oy);
    let theta = wide.select(PI / 4.0 * (oy / ox), PI / 2.0 - PI / 4.0 * (ox / oy));
    let (sin, cos) = theta.sin_cos();
    let dx = centre.select(zero, r * cos);
    let dy = centre.select(zero, r * sin);
    let z = (1.0 - (dx * dx + dy * dy)).max(zero).sqrt();
    V3s { x: dx, y: dy, z }
}

/// Lane `i` of the next ray, as a scalar [`Ray`].
pub fn next_ray(v: &VertexLanes, i: usize) -> Ray {
    Ray {
        origin: v.origin.lane(i),
        dir: v.dir.lane(i),
        t_min: 0.0,
        t_max: f32::INFINITY,
        time: v.time.0[i],
    }
}

/// Lane `i`'s shadow ray, as a scalar [`Ray`].
pub fn shadow_ray(v: &VertexLanes, i: usize) -> Ray {
    Ray {
        origin: v.shadow_origin.lane(i),
        dir: v.shadow_dir.lane(i),
        t_min: 0.0,
        t_max: v.shadow_t_max.0[i],
        time: v.time.0[i],
    }
}
