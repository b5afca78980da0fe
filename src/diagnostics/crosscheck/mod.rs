//! Cross-checks traversal backends against a reference on the same rays.
//!
//! Three ray families, a third of the budget each: camera rays (the scene's
//! first camera, uniformly jittered over the image), incoherent rays (origins
//! uniform in the grown scene bounds, uniform directions) and rays leaving
//! surfaces (from the reference's camera-ray hits in uniform directions with
//! `t_min = 1e-4 ×` the scene diagonal). Every ray carries a random shutter
//! time, so motion blur is exercised too.
//!
//! # Tolerances
//! Different float implementations legitimately disagree on rays that graze a
//! silhouette or pass within rounding distance of a shared edge; the fraction
//! of such rays is tiny, so the checks are statistical:
//! * `hit_agree ≥ 0.999`: both backends hit, or both miss;
//! * `prim_agree + coincident ≥ 0.999`, counted only where both hit:
//!   `prim_agree` is the fraction naming the same `(object, prim)`;
//!   `coincident` the fraction naming different primitives at the same place
//!   (the `t` error below within tolerance and both hit records consistent),
//!   which is legitimate on shared edges and coplanar overlapping faces;
//! * `consistent ≥ 0.999`: a hit record's primitive and barycentrics describe
//!   a point on the ray (see `geometry::hit_error`, tolerance 1e-3); this
//!   catches wrong primitive or instance ids and barycentric conventions,
//!   which a comparison of `t` alone would miss;
//! * `max_rel_t_err ≤ 1e-3`, over rays where both hit the same primitive: the
//!   same surface must give the same distance. The error is
//!   `|t_a − t_b|·|cos θ| / max(t_b, t_floor)`. The cosine of the incidence
//!   angle θ (from the primitive's world-space geometric normal) keeps the
//!   well-conditioned part: a rounding error δ in where the surface lies moves
//!   the hit by δ / |cos θ| along a grazing ray, so `|Δt|·|cos θ|` is the gap
//!   between the two hit points across the surface. `t_floor` is the distance
//!   of 0.1 % of the scene diagonal, because absolute errors scale with the
//!   scene's coordinates, not with `t` (rays leaving surfaces have tiny `t`);
//! * `occluded` agrees with `intersect(..).is_some()` on ≥ 0.9999 of the
//!   rays, for every backend and the reference (exact for brute and BVH).

mod geometry;

use super::raygen::{self, Pinhole};
use crate::accel::Accel;
use crate::geometry::Hit;
use crate::geometry::Ray;
use crate::math::Rng;
use crate::scene::Scene;
use geometry::{hit_error, incidence_cos};
use rayon::prelude::*;
use std::fmt;

/// Minimum fraction of rays on which hit/miss agrees.
pub const HIT_AGREE_MIN: f64 = 0.999;
/// Minimum fraction of both-hit rays reporting the same `(object, prim)`.
pub const PRIM_AGREE_MIN: f64 = 0.999;
/// Largest allowed relative `t` difference on the same primitive.
pub const REL_T_ERR_MAX: f64 = 1e-3;
/// Minimum fraction of a backend's hits whose record is consistent.
pub const CONSISTENT_MIN: f64 = 0.999;
/// Minimum fraction of rays on which `occluded == intersect.is_some()`.
pub const OCCLUDED_AGREE_MIN: f64 = 0.9999;

/// One backend compared with the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Agreement {
    pub backend: &'static str,
    pub reference: &'static str,
    pub rays: usize,
    /// Rays on which both backends hit.
    pub both_hit: usize,
    pub hit_agree: f64,
    pub prim_agree: f64,
    /// Fraction of both-hit rays naming different primitives at the same place.
    pub coincident: f64,
    pub max_rel_t_err: f64,
    /// Fraction of this backend's hits whose record is consistent with the scene.
    pub consistent: f64,
    /// Fraction of rays with `occluded == intersect.is_some()` for this backend.
    pub occluded_agree: f64,
}

impl Agreement {
    pub fn within_tolerance(&self) -> bool {
        self.hit_agree >= HIT_AGREE_MIN
            && self.prim_agree + self.coincident >= PRIM_AGREE_MIN
            && self.max_rel_t_err <= REL_T_ERR_MAX
            && self.consistent >= CONSISTENT_MIN
            && self.occluded_agree >= OCCLUDED_AGREE_MIN
    }
}

impl fmt::Display for Agreement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "crosscheck backend={} reference={} rays={} both_hit={} hit_agree={:.6} \
             prim_agree={:.6} coincident={:.6} max_rel_t_err={:.3e} consistent={:.6} \
             occluded_agree={:.6}",
            self.backend,
            self.reference,
            self.rays,
            self.both_hit,
            self.hit_agree,
            self.prim_agree,
            self.coincident,
            self.max_rel_t_err,
            self.consistent,
            self.occluded_agree
        )
    }
}

/// The result of [`crosscheck`]. The headline numbers are the worst over all
/// compared backends.
#[derive(Clone, Debug, PartialEq)]
pub struct CrosscheckReport {
    pub rays: usize,
    pub camera_rays: usize,
    pub random_rays: usize,
    pub surface_rays: usize,
    pub hit_agree: f64,
    pub prim_agree: f64,
    pub max_rel_t_err: f64,
    /// `occluded == intersect.is_some()` for the reference itself.
    pub reference_occluded_agree: f64,
    /// Fraction of the reference's hits whose record is consistent.
    pub reference_consistent: f64,
    pub per_backend: Vec<Agreement>,
}

impl CrosscheckReport {
    /// All tolerances of the module docs hold for every backend.
    pub fn within_tolerance(&self) -> bool {
        self.reference_occluded_agree >= OCCLUDED_AGREE_MIN
            && self.reference_consistent >= CONSISTENT_MIN
            && self.per_backend.iter().all(Agreement::within_tolerance)
    }
}

impl fmt::Display for CrosscheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "crosscheck rays={} hit_agree={:.6} prim_agree={:.6} max_rel_t_err={:.3e}",
            self.rays, self.hit_agree, self.prim_agree, self.max_rel_t_err
        )
    }
}

/// Compares every backend with `reference` (or, without one, with
/// `backends[0]`) on `rays` rays drawn with `seed`. Deterministic for a given
/// seed and scene. An empty scene yields only random rays around the origin.
pub fn crosscheck(
    scene: &Scene,
    backends: &[&dyn Accel],
    reference: Option<&dyn Accel>,
    rays: usize,
    seed: u64,
) -> CrosscheckReport {
    let (reference, others): (Option<&dyn Accel>, &[&dyn Accel]) = match reference {
        Some(r) => (Some(r), backends),
        None => match backends.split_first() {
            Some((first, rest)) => (Some(*first), rest),
            None => (None, &[]),
        },
    };
    let set = RaySet::generate(scene, reference, rays, seed);
    let (reference_occluded_agree, reference_consistent, per_backend) = match reference {
        Some(r) => {
            let hits: Vec<Option<Hit>> = set.rays.par_iter().map(|ray| r.intersect(ray)).collect();
            let ok = set
                .rays
                .par_iter()
                .zip(&hits)
                .filter(|(ray, h)| r.occluded(ray) == h.is_some())
                .count();
            let consistent = set
                .rays
                .par_iter()
                .zip(&hits)
                .filter_map(|(ray, h)| h.as_ref().map(|h| (ray, h)))
                .filter(|(ray, h)| hit_error(scene, ray, h, set.t_floor) <= REL_T_ERR_MAX)
                .count();
            let n_hits = hits.iter().filter(|h| h.is_some()).count();
            let per: Vec<Agreement> = others
                .iter()
                .map(|b| compare(scene, *b, r.name(), &set.rays, &hits, set.t_floor))
                .collect();
            (
                fraction(ok, set.rays.len()),
                fraction(consistent, n_hits),
                per,
            )
        }
        None => (1.0, 1.0, Vec::new()),
    };
    let worst = |f: fn(&Agreement) -> f64| per_backend.iter().map(f).fold(1.0f64, f64::min);
    CrosscheckReport {
        rays: set.rays.len(),
        camera_rays: set.camera,
        random_rays: set.random,
        surface_rays: set.surface,
        hit_agree: worst(|a| a.hit_agree),
        prim_agree: worst(|a| a.prim_agree),
        max_rel_t_err: per_backend
            .iter()
            .map(|a| a.max_rel_t_err)
            .fold(0.0, f64::max),
        reference_occluded_agree,
        reference_consistent,
        per_backend,
    }
}

struct RaySet {
    rays: Vec<Ray>,
    camera: usize,
    random: usize,
    surface: usize,
    /// `t` below which relative errors are measured against this floor.
    t_floor: f32,
}

impl RaySet {
    fn generate(scene: &Scene, reference: Option<&dyn Accel>, n: usize, seed: u64) -> RaySet {
        let instances = scene.instances();
        let mut rng = Rng::new(seed, 0xC505_C4EC);
        let bounds = raygen::scene_bounds(&scene.shapes, &instances);
        let (lo, hi) = bounds.unwrap_or((glam::Vec3::splat(-1.0), glam::Vec3::splat(1.0)));
        let diag = (hi - lo).length().max(1e-6);
        let cam: Option<Pinhole> = raygen::camera_for(&scene.cameras, &scene.shapes, &instances);
        let n_cam = if cam.is_some() { n / 3 } else { 0 };
        let n_surf = n_cam;
        let camera = cam.map_or_else(Vec::new, |c| {
            raygen::random_camera_rays(&c, n_cam, &mut rng)
        });
        let mut rays = camera.clone();
        rays.extend(raygen::random_rays(lo, hi, n - n_cam - n_surf, &mut rng));
        let eps = 1e-4 * diag;
        let mut surface = 0;
        for r in &camera {
            match reference.and_then(|a| a.intersect(r)) {
                Some(h) => {
                    rays.push(raygen::continuation(r, h.t, eps, &mut rng));
                    surface += 1;
                }
                None => rays.extend(raygen::random_rays(lo, hi, 1, &mut rng)),
            }
        }
        RaySet {
            random: rays.len() - camera.len() - surface,
            camera: camera.len(),
            surface,
            rays,
            t_floor: 1e-3 * diag,
        }
    }
}

#[derive(Default, Clone, Copy)]
struct Tally {
    hit_agree: usize,
    both_hit: usize,
    prim_agree: usize,
    coincident: usize,
    max_rel_t_err: f64,
    hits: usize,
    consistent: usize,
    occluded_agree: usize,
}

impl Tally {
    fn add(self, b: Tally) -> Tally {
        Tally {
            hit_agree: self.hit_agree + b.hit_agree,
            both_hit: self.both_hit + b.both_hit,
            prim_agree: self.prim_agree + b.prim_agree,
            coincident: self.coincident + b.coincident,
            max_rel_t_err: self.max_rel_t_err.max(b.max_rel_t_err),
            hits: self.hits + b.hits,
            consistent: self.consistent + b.consistent,
            occluded_agree: self.occluded_agree + b.occluded_agree,
        }
    }
}

fn compare(
    scene: &Scene,
    b: &dyn Accel,
    reference: &'static str,
    rays: &[Ray],
    ref_hits: &[Option<Hit>],
    t_floor: f32,
) -> Agreement {
    let t = rays
        .par_iter()
        .zip(ref_hits)
        .map(|(ray, &hr)| {
            let hb = b.intersect(ray);
            let ok = |h: &Hit| hit_error(scene, ray, h, t_floor) <= REL_T_ERR_MAX;
            let mut t = Tally {
                hit_agree: (hb.is_some() == hr.is_some()) as usize,
                occluded_agree: (b.occluded(ray) == hb.is_some()) as usize,
                hits: hb.is_some() as usize,
                consistent: hb.as_ref().is_some_and(ok) as usize,
                ..Tally::default()
            };
            if let (Some(x), Some(y)) = (hb, hr) {
                t.both_hit = 1;
                // Distances are in units of |dir|; the floor is in world units.
                let floor = t_floor / ray.dir.length().max(f32::MIN_POSITIVE);
                let cos = incidence_cos(scene, &y, ray) as f64;
                let err = (x.t - y.t).abs() as f64 * cos / y.t.abs().max(floor) as f64;
                let err = if err.is_nan() { f64::INFINITY } else { err };
                if (x.object, x.prim) == (y.object, y.prim) {
                    t.prim_agree = 1;
                    t.max_rel_t_err = err;
                } else if err <= REL_T_ERR_MAX && ok(&x) && ok(&y) {
                    t.coincident = 1;
                }
            }
            t
        })
        .reduce(Tally::default, Tally::add);
    Agreement {
        backend: b.name(),
        reference,
        rays: rays.len(),
        both_hit: t.both_hit,
        hit_agree: fraction(t.hit_agree, rays.len()),
        prim_agree: fraction(t.prim_agree, t.both_hit),
        coincident: if t.both_hit == 0 {
            0.0
        } else {
            t.coincident as f64 / t.both_hit as f64
        },
        max_rel_t_err: t.max_rel_t_err,
        consistent: fraction(t.consistent, t.hits),
        occluded_agree: fraction(t.occluded_agree, rays.len()),
    }
}

/// `num / den`, or 1 when there is nothing to compare.
fn fraction(num: usize, den: usize) -> f64 {
    if den == 0 {
        1.0
    } else {
        num as f64 / den as f64
    }
}
