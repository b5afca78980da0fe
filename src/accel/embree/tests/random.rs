//! Random rays through a mixed scene (direct meshes and spheres, shared
//! prototypes, an ellipsoid, motion blur), checked against an f64 reference
//! written here, and for consistency between `intersect`, `occluded`,
//! `intersect_coherent` and threads.

use super::*;
use glam::{DAffine3, DVec3};
use rayon::prelude::*;

fn random_unit(rng: &mut Rng) -> Vec3 {
    let z = 1.0 - 2.0 * rng.next_f32();
    let phi = std::f32::consts::TAU * rng.next_f32();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

fn random_in_box(rng: &mut Rng, half: f32) -> Vec3 {
    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * (2.0 * half) - Vec3::splat(half)
}

fn soup(rng: &mut Rng, count: usize) -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    for t in 0..count as u32 {
        let c = random_in_box(rng, 2.5);
        for _ in 0..3 {
            mesh.positions.push(c + random_in_box(rng, 0.6));
        }
        mesh.indices.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    mesh
}

/// Shapes: 0 triangle soup, 1 sphere, 2 the unit triangle.
pub(super) fn mixed_scene() -> (Vec<Shape>, Vec<Instance>) {
    let mut rng = Rng::new(7, 1);
    let shapes = vec![
        Shape::Mesh(soup(&mut rng, 300)),
        sphere(Vec3::new(0.5, -0.5, 1.0), 0.8),
        Shape::Mesh(triangle_at(0.0)),
    ];
    let rot = Affine3A::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let instances = vec![
        placed(0, Affine3A::IDENTITY),
        placed(1, Affine3A::IDENTITY),
        placed(
            1,
            Affine3A::from_translation(Vec3::new(-3.0, 2.0, 0.0))
                * rot
                * Affine3A::from_scale(Vec3::new(2.0, 0.7, 1.2)),
        ),
        Instance {
            shape: 2,
            object_to_world: Affine3A::from_scale(Vec3::splat(3.0)),
            motion: Vec3::new(0.0, -4.0, 1.0),
        },
        placed(
            0,
            Affine3A::from_translation(Vec3::new(3.0, 3.0, -3.0)) * rot,
        ),
        Instance {
            shape: 1,
            object_to_world: Affine3A::from_translation(Vec3::new(2.0, -3.0, 2.0)),
            motion: Vec3::new(1.5, 0.0, 0.0),
        },
    ];
    (shapes, instances)
}

pub(super) fn random_rays(seed: u64, count: usize) -> Vec<Ray> {
    let mut rng = Rng::new(seed, 3);
    (0..count)
        .map(|_| {
            // Aim most rays at the populated middle so both outcomes are common.
            let origin = random_in_box(&mut rng, 6.0);
            let dir = if rng.next_f32() < 0.7 {
                (random_in_box(&mut rng, 3.0) - origin).normalize()
            } else {
                random_unit(&mut rng)
            };
            let mut r = Ray::new(origin, dir);
            r.dir *= 0.5 + rng.next_f32(); // t is in units of dir, not length
            r.time = rng.next_f32();
            if rng.next_f32() < 0.3 {
                r.t_min = 2.0 * rng.next_f32();
            }
            if rng.next_f32() < 0.5 {
                r.t_max = r.t_min + 10.0 * rng.next_f32();
            }
            r
        })
        .collect()
}

/// Closest root of the object-space sphere test in `[t0, t1]`.
fn ref_sphere(o: DVec3, d: DVec3, c: DVec3, r: f64, t0: f64, t1: f64) -> Option<f64> {
    let oc = o - c;
    let (a, b, k) = (d.dot(d), oc.dot(d), oc.dot(oc) - r * r);
    let disc = b * b - a * k;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [(-b - s) / a, (-b + s) / a]
        .into_iter()
        .find(|t| (t0..=t1).contains(t))
}

/// Möller–Trumbore in f64; returns (t, u, v).
fn ref_triangle(o: DVec3, d: DVec3, p: [DVec3; 3]) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let q = d.cross(e2);
    let det = e1.dot(q);
    if det.abs() < 1e-14 {
        return None;
    }
    let s = o - p[0];
    let u = s.dot(q) / det;
    let r = s.cross(e1);
    let v = d.dot(r) / det;
    let t = e2.dot(r) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0).then_some((t, u, v))
}

fn to_f64(m: &Affine3A) -> DAffine3 {
    DAffine3::from_cols_array(&m.to_cols_array().map(f64::from))
}

/// Reference closest hit as (t, object, prim, u, v); u = v = 0 for spheres.
pub(super) fn reference(
    shapes: &[Shape],
    instances: &[Instance],
    ray: &Ray,
) -> Option<(f64, u32, u32, f64, f64)> {
    let (t0, t1) = (ray.t_min.max(0.0) as f64, ray.t_max as f64);
    let mut best: Option<(f64, u32, u32, f64, f64)> = None;
    for (i, inst) in instances.iter().enumerate() {
        let inv = to_f64(&inst.transform_at(ray.time)).inverse();
        let o = inv.transform_point3(ray.origin.as_dvec3());
        let d = inv.transform_vector3(ray.dir.as_dvec3());
        let mut consider = |t: f64, prim: u32, u: f64, v: f64| {
            if (t0..=t1).contains(&t) && best.is_none_or(|b| t < b.0) {
                best = Some((t, i as u32, prim, u, v));
            }
        };
        match &shapes[inst.shape as usize] {
            Shape::Sphere(s) => {
                let c = s.center.as_dvec3();
                if let Some(t) = ref_sphere(o, d, c, s.radius as f64, t0, t1) {
                    consider(t, 0, 0.0, 0.0);
                }
            }
            Shape::Mesh(m) => {
                for prim in 0..m.indices.len() {
                    let p = m.triangle(prim).map(|v| v.as_dvec3());
                    if let Some((t, u, v)) = ref_triangle(o, d, p) {
                        consider(t, prim as u32, u, v);
                    }
                }
            }
        }
    }
    best
}

#[test]
fn random_rays_match_an_f64_reference() {
    let (shapes, instances) = mixed_scene();
    let a = build(&shapes, &instances);
    // Shape 0 (one rotated copy), 1 (ellipsoid and moving sphere), 2 (moving).
    assert_eq!(a.prototype_count(), 3);
    let rays = random_rays(11, 20_000);
    let (mut hits, mut mismatches) = (0, 0);
    for r in &rays {
        let got = a.intersect(r);
        let want = reference(&shapes, &instances, r);
        match (got, want) {
            (Some(g), Some((t, object, prim, u, v))) => {
                hits += 1;
                let same = g.object == object && g.prim == prim;
                let close = (g.t as f64 - t).abs() <= 1e-3 * t.max(1.0)
                    && (g.u as f64 - u).abs() <= 1e-3
                    && (g.v as f64 - v).abs() <= 1e-3;
                if !(same && close) {
                    mismatches += 1;
                }
            }
            (None, None) => {}
            _ => mismatches += 1,
        }
    }
    eprintln!(
        "{hits} hits, {mismatches} mismatches of {} rays",
        rays.len()
    );
    // Grazing rays at triangle edges or silhouettes may legitimately differ
    // between f32 and f64; anything systematic is far above this.
    assert!(hits > 4_000, "scene too sparse to test: {hits} hits");
    assert!(
        mismatches <= rays.len() / 500,
        "{mismatches} of {} rays disagree",
        rays.len()
    );
}

#[test]
fn occluded_agrees_with_intersect_and_coherent_with_incoherent() {
    let (shapes, instances) = mixed_scene();
    let a = build(&shapes, &instances);
    let mut hits = 0;
    for r in random_rays(5, 20_000) {
        let h = a.intersect(&r);
        hits += h.is_some() as usize;
        assert_eq!(a.occluded(&r), h.is_some(), "{r:?} -> {h:?}");
        assert_eq!(a.intersect_coherent(&r), h, "{r:?}");
    }
    assert!(
        hits > 4_000 && hits < 16_000,
        "{hits} hits: test needs both outcomes"
    );
}

#[test]
fn queries_from_several_rayon_threads_agree_with_serial() {
    let (shapes, instances) = mixed_scene();
    let a = build(&shapes, &instances);
    let rays = random_rays(9, 20_000);
    let serial: Vec<_> = rays
        .iter()
        .map(|r| (a.intersect(r), a.occluded(r)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let parallel: Vec<_> = pool.install(|| {
        rays.par_iter()
            .with_min_len(64)
            .map(|r| (a.intersect(r), a.occluded(r)))
            .collect()
    });
    assert_eq!(serial, parallel);
    // The accelerator can also move to another thread and be dropped there.
    let boxed: Box<dyn Accel> = Box::new(a);
    let first = rays[0];
    let remote = std::thread::spawn(move || boxed.intersect(&first))
        .join()
        .unwrap();
    assert_eq!(remote, serial[0].0);
}

/// A packet's answer against a single ray's: the same object and triangle,
/// and t, u, v within packet kernels' rounding of the last bits.
fn same_hit(packet: Option<Hit>, single: Option<Hit>) -> bool {
    match (packet, single) {
        (None, None) => true,
        (Some(p), Some(s)) => {
            let near = |a: f32, b: f32| (a - b).abs() <= 1e-5 * b.abs().max(1.0);
            p.object == s.object
                && p.prim == s.prim
                && near(p.t, s.t)
                && near(p.u, s.u)
                && near(p.v, s.v)
        }
        _ => false,
    }
}

/// Batches (`intersect_batch` / `occluded_batch`, coherent or not, including
/// a partial last packet and rays Embree must never see) answer exactly what
/// the single-ray queries answer, on both traversal modes and both packet
/// widths. (This scene, with
/// spheres, is also the one on which Debian's `rtcOccluded16` first hung with
/// the coherent flag; see `packet.rs` and `tests::packets`.)
#[test]
fn packets_agree_with_single_rays() {
    let (shapes, instances) = mixed_scene();
    let widths = [
        PacketWidth::Sixteen,
        PacketWidth::TwoEights,
        PacketWidth::Single,
    ];
    for (traversal, width) in [Traversal::Robust, Traversal::Fast]
        .into_iter()
        .flat_map(|t| widths.map(|w| (t, w)))
    {
        let mut a = EmbreeAccel::new(&shapes, &instances, traversal).unwrap();
        a.set_packet_width(width);
        let mut rays = random_rays(21, 1000);
        rays[5].origin.x = f32::NAN; // never handed to Embree: a miss
        rays[17].dir.y = 1e30;
        // Not a multiple of the packet size: the last packet's second half
        // is empty, which two 8-ray calls skip.
        let n = rays.len() - 3;
        for coherent in [true, false] {
            let mut hits = vec![None; n];
            let mut blocked = vec![false; n];
            a.intersect_batch(&rays[..n], &mut hits, coherent);
            a.occluded_batch(&rays[..n], &mut blocked, coherent);
            let mut hit_count = 0;
            for (i, ray) in rays[..n].iter().enumerate() {
                let single = a.intersect(ray);
                assert!(
                    same_hit(hits[i], single),
                    "ray {i} coherent {coherent} {traversal:?} {width:?}: {:?} vs {single:?}",
                    hits[i]
                );
                assert_eq!(blocked[i], a.occluded(ray), "ray {i} occluded");
                hit_count += single.is_some() as usize;
            }
            assert!(hits[5].is_none() && hits[17].is_none() && !blocked[5]);
            assert!(
                hit_count > n / 5 && hit_count < n,
                "{hit_count} hits of {n}"
            );
        }
    }
}

/// The rays `rays` side by side, as the wave hands them over.
struct Groups {
    origin: Vec<crate::math::lanes::V3s>,
    dir: Vec<crate::math::lanes::V3s>,
    t_min: Vec<crate::math::lanes::F32s>,
    t_max: Vec<crate::math::lanes::F32s>,
    time: Vec<crate::math::lanes::F32s>,
}

impl Groups {
    fn of(rays: &[Ray]) -> Self {
        use crate::math::lanes::{F32s, LANES, V3s};
        let n = rays.len().div_ceil(LANES);
        let mut g = Groups {
            origin: vec![V3s::splat(0.0); n],
            dir: vec![V3s::splat(0.0); n],
            t_min: vec![F32s::splat(0.0); n],
            t_max: vec![F32s::splat(0.0); n],
            time: vec![F32s::splat(0.0); n],
        };
        for (k, r) in rays.iter().enumerate() {
            let (i, lane) = (k / LANES, k % LANES);
            g.origin[i].set_lane(lane, r.origin);
            g.dir[i].set_lane(lane, r.dir);
            g.t_min[i].0[lane] = r.t_min;
            g.t_max[i].0[lane] = r.t_max;
            g.time[i].0[lane] = r.time;
        }
        g
    }

    fn lanes(&self) -> Vec<RayLanes<'_>> {
        (0..self.origin.len())
            .map(|i| RayLanes {
                origin: &self.origin[i],
                dir: &self.dir[i],
                t_min: &self.t_min[i],
                t_max: &self.t_max[i],
                time: &self.time[i],
            })
            .collect()
    }
}

/// `intersect_lanes` and `occluded_lanes` (Embree's vector-loaded packets,
/// of the width this CPU gets and of the other one, and the shared default
/// the BVH takes) answer as single rays do, rays
/// Embree would reject included, and leave the slots past `n` alone.
#[test]
fn ray_groups_agree_with_single_rays() {
    let (shapes, instances) = mixed_scene();
    let mut rays = random_rays(22, 1000);
    rays[3].origin.y = f32::NAN;
    rays[18].dir.z = -1e30;
    rays[40].t_max = f32::NAN;
    rays[41].time = f32::NAN;
    rays[42].time = 7.0;
    rays[43].t_min = f32::NAN;
    rays[44].t_max = 0.5;
    let n = rays.len() - 5; // the last group partly used
    let groups = Groups::of(&rays);
    let lanes = groups.lanes();
    let embree = EmbreeAccel::new(&shapes, &instances, Traversal::Robust).unwrap();
    let mut halves = EmbreeAccel::new(&shapes, &instances, Traversal::Robust).unwrap();
    let other = match embree.packet_width() {
        PacketWidth::Sixteen => PacketWidth::TwoEights,
        PacketWidth::TwoEights | PacketWidth::Single => PacketWidth::Sixteen,
    };
    halves.set_packet_width(other);
    let bvh = crate::accel::build(crate::accel::Backend::Bvh, &shapes, &instances).unwrap();
    for accel in [&embree as &dyn Accel, &halves, bvh.as_ref()] {
        for coherent in [true, false] {
            let sentinel = Some(Hit {
                t: -1.0,
                u: 0.0,
                v: 0.0,
                object: 99,
                prim: 99,
            });
            let mut hits = vec![sentinel; rays.len()];
            let mut blocked = vec![true; rays.len()];
            accel.intersect_lanes(&lanes, n, coherent, &mut hits);
            accel.occluded_lanes(&lanes, n, &mut blocked[..n]);
            let mut hit_count = 0;
            for (i, ray) in rays[..n].iter().enumerate() {
                let single = accel.intersect(ray);
                assert!(
                    same_hit(hits[i], single),
                    "{} ray {i} coherent {coherent}: {:?} vs {single:?}",
                    accel.name(),
                    hits[i]
                );
                assert_eq!(blocked[i], accel.occluded(ray), "{} ray {i}", accel.name());
                hit_count += single.is_some() as usize;
            }
            assert!(hits[3].is_none() && hits[18].is_none() && !blocked[3]);
            assert!(hits[n..].iter().all(|h| *h == sentinel), "slots past n");
            assert!(hit_count > n / 5, "{hit_count} hits of {n}");
        }
    }
}
