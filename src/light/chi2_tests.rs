//! Chi-square tests of every non-delta light's `sample_li` against its `pdf_li`
//! (directions from a reference point, densities found by intersecting the
//! light along each direction), plus pdf consistency and an analytic irradiance.

use super::{Emitter, EnvMapping, LightDesc, LightSet};
use crate::geometry::{Instance, Shape, Sphere, TriangleMesh};
use crate::math::chi2::{Chi2Options, chi2_sphere};
use crate::math::{PI, Rng};
use crate::texture::ImageData;
use glam::{Affine3A, Quat, Vec3};
use std::sync::Arc;

/// Number of chi-square tests in this file (Šidák correction).
const TESTS: usize = 9;

fn options() -> Chi2Options {
    Chi2Options {
        samples: 1_000_000,
        test_count: TESTS,
        integration_resolution: 64,
        ..Default::default()
    }
}

/// Möller–Trumbore; `t > 0` of the hit.
fn hit_triangle(o: Vec3, d: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let tv = o - a;
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    if u < 0.0 || v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qv) / det;
    (t > 1e-6).then_some(t)
}

fn instance(m: Affine3A) -> Instance {
    Instance {
        shape: 0,
        object_to_world: m,
        motion: Vec3::ZERO,
    }
}

/// Runs the chi-square test of light 0 of `set` from `p`, with `pdf` the density
/// of a direction.
fn check(set: &LightSet, p: Vec3, seed: u64, pdf: impl Fn(Vec3) -> f64) {
    let mut rng = Rng::new(seed, 7);
    let r = chi2_sphere(
        |_| set.sample_li(0, p, rng.next_2d()).map(|s| s.wi),
        pdf,
        options(),
    );
    assert!(r.is_ok(), "{r:?}");
}

/// Every sample's pdf agrees with `pdf_li` at the sampled point.
fn check_pdf_li(set: &LightSet, p: Vec3, normal_at: impl Fn(Vec3) -> Vec3) {
    let mut rng = Rng::new(3, 3);
    let mut n = 0;
    for _ in 0..20_000 {
        if let Some(s) = set.sample_li(0, p, rng.next_2d()) {
            let pl = p + s.wi * s.distance;
            let q = set.pdf_li(0, p, pl, normal_at(pl));
            assert!(
                (q - s.pdf).abs() <= 2e-3 * s.pdf,
                "pdf_li {q} vs sample pdf {}",
                s.pdf
            );
            n += 1;
        }
    }
    assert!(n > 1000);
}

fn mesh_shape() -> Shape {
    // An open, bent surface: three triangles of different areas, one folded back.
    Shape::Mesh(TriangleMesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.6),
            Vec3::new(0.0, 2.5, -0.5),
        ],
        indices: vec![[0, 1, 2], [0, 2, 3], [3, 2, 4]],
        ..Default::default()
    })
}

#[test]
fn mesh_light_chi2() {
    let shape = mesh_shape();
    let m = Affine3A::from_scale_rotation_translation(
        Vec3::new(1.5, 0.7, 1.0),
        Quat::from_rotation_x(0.4),
        Vec3::new(0.3, 0.2, 2.0),
    );
    let inst = instance(m);
    let e = Emitter {
        object: 0,
        shape: &shape,
        instance: &inst,
        radiance: Vec3::ONE,
    };
    let set = LightSet::new(&[], &[e]);
    let super::Light::Mesh { light, .. } = set.light(0) else {
        panic!("not a mesh light")
    };
    let tris: Vec<_> = (0..light.triangle_count())
        .map(|i| light.triangle(i))
        .collect();
    let area = light.area;
    let p = Vec3::new(0.1, -0.2, 4.0);
    let pdf = |w: Vec3| {
        tris.iter()
            .filter(|(_, n)| n.dot(w) < 0.0)
            .filter_map(|(t, n)| hit_triangle(p, w, *t).map(|t| (p + w * t, *n)))
            .map(|(pl, n)| super::area_to_solid_angle(1.0 / area, p, pl, n) as f64)
            .sum()
    };
    check(&set, p, 1, pdf);
    check_pdf_li(&set, p, |pl| {
        tris.iter()
            .find(|(t, _)| {
                let d = (pl - p).normalize();
                hit_triangle(p, d, *t).is_some_and(|tt| (p + d * tt - pl).length() < 1e-3)
            })
            .map(|(_, n)| *n)
            .unwrap()
    });
}

#[test]
fn area_light_chi2() {
    let desc = LightDesc::Area {
        center: Vec3::new(0.5, 0.0, 1.0),
        edge_u: Vec3::new(2.0, 0.0, 0.5),
        edge_v: Vec3::new(0.0, 1.5, 0.0),
        radiance: Vec3::ONE,
    };
    let set = LightSet::new(&[desc], &[]);
    let super::Light::Area(l) = set.light(0).clone() else {
        panic!()
    };
    let p = Vec3::new(0.0, 0.2, 0.1);
    let corners = |c: Vec3| {
        let (u, v) = (0.5 * l.edge_u, 0.5 * l.edge_v);
        [
            [c - u - v, c + u - v, c + u + v],
            [c - u - v, c + u + v, c - u + v],
        ]
    };
    let pdf = |w: Vec3| {
        corners(l.center)
            .iter()
            .find_map(|t| hit_triangle(p, w, *t))
            .map_or(0.0, |t| set.pdf_li(0, p, p + w * t, l.normal) as f64)
    };
    check(&set, p, 2, pdf);
    check_pdf_li(&set, p, |_| l.normal);
}

fn sphere_set(m: Affine3A) -> (Shape, Instance) {
    (
        Shape::Sphere(Sphere {
            center: Vec3::new(0.2, -0.1, 0.3),
            radius: 0.8,
        }),
        instance(m),
    )
}

fn sphere_case(m: Affine3A, p: Vec3, seed: u64) {
    let (shape, inst) = sphere_set(m);
    let e = Emitter {
        object: 4,
        shape: &shape,
        instance: &inst,
        radiance: Vec3::ONE,
    };
    let set = LightSet::new(&[], &[e]);
    assert_eq!(set.light_of_object(4), Some(0));
    let super::Light::Sphere { light, .. } = set.light(0).clone() else {
        panic!()
    };
    let pdf = |w: Vec3| {
        light
            .intersect(p, w)
            .map_or(0.0, |(t, n)| set.pdf_li(0, p, p + w * t, n) as f64)
    };
    check(&set, p, seed, pdf);
    check_pdf_li(&set, p, |_| Vec3::Z);
}

#[test]
fn sphere_light_outside_chi2() {
    let m = Affine3A::from_scale_rotation_translation(
        Vec3::splat(1.3),
        Quat::from_rotation_y(0.7),
        Vec3::new(0.0, 0.5, 2.2),
    );
    sphere_case(m, Vec3::new(0.3, -0.4, 0.0), 3);
}

#[test]
fn sphere_light_inside_chi2() {
    let m = Affine3A::from_translation(Vec3::new(0.1, 0.0, 0.0));
    sphere_case(m, Vec3::new(0.4, 0.1, 0.2), 4);
}

fn ellipsoid_m() -> Affine3A {
    Affine3A::from_translation(Vec3::new(0.0, 0.3, 2.0))
        * Affine3A::from_quat(Quat::from_rotation_z(0.5))
        * Affine3A::from_scale(Vec3::new(2.5, 0.6, 1.0))
        * Affine3A::from_quat(Quat::from_rotation_x(0.8))
}

#[test]
fn ellipsoid_light_outside_chi2() {
    sphere_case(ellipsoid_m(), Vec3::new(0.2, 0.1, -0.5), 5);
}

#[test]
fn ellipsoid_light_inside_chi2() {
    let m = ellipsoid_m();
    let p = m.transform_point3(Vec3::new(0.5, -0.3, 0.5));
    sphere_case(m, p, 6);
}

/// The jaroslav ellipsoid: a sphere scaled 5× along x, seen from close by.
#[test]
fn ellipsoid_light_flat_chi2() {
    let m = Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.0))
        * Affine3A::from_scale(Vec3::new(5.0, 1.0, 1.0));
    sphere_case(m, Vec3::new(0.5, 0.0, -0.6), 7);
}

/// A synthetic HDR environment: a dim gradient with one bright spot near a pole
/// and one across the u seam.
pub(super) fn synthetic_env(w: u32, h: u32) -> Arc<ImageData> {
    let mut texels = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let u = (x as f32 + 0.5) / w as f32;
            let v = (y as f32 + 0.5) / h as f32;
            let mut c = Vec3::new(0.2 + u, 0.5, 0.3 + v) * 0.5;
            if (u - 0.3).abs() < 0.06 && (v - 0.15).abs() < 0.08 {
                c += Vec3::new(40.0, 30.0, 20.0);
            }
            if !(0.04..=0.96).contains(&u) && (v - 0.6).abs() < 0.1 {
                c += Vec3::splat(15.0);
            }
            texels.push(c);
        }
    }
    Arc::new(ImageData {
        path: "synthetic.hdr".into(),
        width: w,
        height: h,
        texels: texels.into(),
        hdr: true,
    })
}

fn env_case(mapping: EnvMapping, w: u32, h: u32, seed: u64) {
    let desc = LightDesc::Environment {
        image: synthetic_env(w, h),
        mapping,
        scale: 2.0,
    };
    let set = LightSet::new(&[desc], &[]);
    assert_eq!(set.environment(), Some(0));
    let p = Vec3::new(1.0, 2.0, 3.0);
    check(&set, p, seed, |w| set.environment_pdf(w) as f64);
    // Sampled radiance is the lookup along the sampled direction.
    let mut rng = Rng::new(9, 9);
    for _ in 0..10_000 {
        if let Some(s) = set.sample_li(0, p, rng.next_2d()) {
            assert!((s.li - set.environment_le(s.wi)).length() <= 1e-4 * s.li.length());
            let q = set.environment_pdf(s.wi);
            assert!(
                (q - s.pdf).abs() <= 2e-3 * s.pdf,
                "{q} vs {} at {:?}",
                s.pdf,
                s.wi
            );
            assert!(s.distance.is_infinite() && !s.delta);
        }
    }
}

#[test]
fn environment_latlong_chi2() {
    env_case(EnvMapping::LatLong, 64, 32, 8);
}

#[test]
fn environment_probe_chi2() {
    env_case(EnvMapping::Probe, 48, 48, 9);
}

/// Irradiance at distance d facing a sphere of radius r and radiance L is
/// `π L (r/d)²`; the sphere-light estimator must converge to it.
#[test]
fn sphere_light_irradiance_is_analytic() {
    let shape = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 0.5,
    });
    let inst = instance(Affine3A::from_translation(Vec3::new(0.0, 0.0, 3.0)));
    let e = Emitter {
        object: 0,
        shape: &shape,
        instance: &inst,
        radiance: Vec3::splat(2.0),
    };
    let set = LightSet::new(&[], &[e]);
    let mut rng = Rng::new(5, 1);
    let n = 100_000;
    let mut acc = 0f64;
    for _ in 0..n {
        if let Some(s) = set.sample_li(0, Vec3::ZERO, rng.next_2d()) {
            acc += (s.li.x * s.wi.z.max(0.0) / s.pdf) as f64;
        }
    }
    let e_mc = acc / n as f64;
    let expect = (PI * 2.0 * (0.5f32 / 3.0).powi(2)) as f64;
    assert!((e_mc - expect).abs() < 2e-3 * expect, "{e_mc} vs {expect}");
}

/// A one-sided mesh light seen from behind gives no samples and no emission.
#[test]
fn mesh_light_is_one_sided() {
    let shape = Shape::Mesh(TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    });
    let inst = instance(Affine3A::IDENTITY);
    let e = Emitter {
        object: 2,
        shape: &shape,
        instance: &inst,
        radiance: Vec3::ONE,
    };
    let set = LightSet::new(&[], &[e]);
    let front = Vec3::new(0.2, 0.2, 1.0);
    let back = Vec3::new(0.2, 0.2, -1.0);
    let mut rng = Rng::new(1, 1);
    let mut front_hits = 0;
    for _ in 0..1000 {
        assert!(set.sample_li(0, back, rng.next_2d()).is_none());
        front_hits += set.sample_li(0, front, rng.next_2d()).is_some() as u32;
    }
    assert_eq!(front_hits, 1000);
    assert_eq!(set.object_le(0, -Vec3::Z, true), Vec3::ONE);
    assert_eq!(set.object_le(0, Vec3::Z, false), Vec3::ZERO);
    assert_eq!(set.light_of_object(2), Some(0));
    assert_eq!(set.light_of_object(0), None);
    assert_eq!(set.light_of_object(99), None);
}

/// The light sampler's pmf sums to one over a mixed set and follows power.
#[test]
fn mixed_set_pmf_sums_to_one() {
    let shape = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    });
    let inst = instance(Affine3A::IDENTITY);
    let e = Emitter {
        object: 0,
        shape: &shape,
        instance: &inst,
        radiance: Vec3::ONE,
    };
    let descs = [
        LightDesc::Point {
            position: Vec3::new(0.0, 3.0, 0.0),
            intensity: Vec3::splat(10.0),
        },
        LightDesc::Spot {
            position: Vec3::ZERO,
            direction: Vec3::Y,
            intensity: Vec3::ONE,
            coverage_deg: 30.0,
            falloff_deg: 20.0,
        },
        LightDesc::Directional {
            direction: -Vec3::Y,
            radiance: Vec3::ONE,
        },
        LightDesc::Area {
            center: Vec3::ZERO,
            edge_u: Vec3::X,
            edge_v: Vec3::Z,
            radiance: Vec3::ONE,
        },
        LightDesc::Area {
            center: Vec3::ZERO,
            edge_u: Vec3::X,
            edge_v: Vec3::X,
            radiance: Vec3::ONE,
        },
        LightDesc::Environment {
            image: synthetic_env(16, 8),
            mapping: EnvMapping::LatLong,
            scale: 1.0,
        },
    ];
    let set = LightSet::new(&descs, &[e]);
    // The degenerate area light is dropped.
    assert_eq!(set.len(), 6);
    let sum: f32 = (0..set.len()).map(|i| set.pmf(i)).sum();
    assert!((sum - 1.0).abs() < 1e-5, "{sum}");
    // Point (4π·10) outweighs the spot (≈ 2π·0.1·1).
    assert!(set.pmf(0) > 10.0 * set.pmf(1));
    let mut rng = Rng::new(2, 2);
    let mut counts = vec![0usize; set.len()];
    for _ in 0..100_000 {
        if let Some((i, pmf, _)) =
            set.sample_one(Vec3::new(0.0, 0.5, 2.0), rng.next_f32(), rng.next_2d())
        {
            assert!((pmf - set.pmf(i)).abs() < 1e-6);
            counts[i] += 1;
        }
    }
    assert!(counts[0] > 0 && counts.iter().sum::<usize>() > 50_000);
    assert!(set.pdf_li(0, Vec3::ZERO, Vec3::Y, Vec3::Y) == 0.0);
}

/// Irradiance from the course's closed box light (`glossy_area_small`) at a
/// ceiling point beside it: NEE sampling against brute-force hemisphere sampling.
#[test]
fn box_light_irradiance_matches_brute_force() {
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let positions = vec![
        v(-0.25, 0.25, 1.16002),
        v(0.25, 0.25, 1.16002),
        v(0.25, 0.25, 1.28002),
        v(-0.25, 0.25, 1.28002),
        v(-0.25, -0.25, 1.16002),
        v(0.25, -0.25, 1.16002),
        v(0.25, -0.25, 1.28002),
        v(-0.25, -0.25, 1.28002),
    ];
    let indices = vec![
        [0, 2, 1],
        [2, 0, 3],
        [3, 4, 7],
        [4, 3, 0],
        [1, 6, 5],
        [6, 1, 2],
        [4, 5, 6],
        [6, 7, 4],
        [0, 5, 4],
        [5, 0, 1],
    ];
    let shape = Shape::Mesh(TriangleMesh {
        positions,
        indices,
        ..Default::default()
    });
    let inst = instance(Affine3A::IDENTITY);
    let e = Emitter {
        object: 0,
        shape: &shape,
        instance: &inst,
        radiance: Vec3::ONE,
    };
    let set = LightSet::new(&[], &[e]);
    let super::Light::Mesh { light, .. } = set.light(0).clone() else {
        panic!()
    };
    for (p, n) in [
        (v(0.6, 0.1, 1.27), -Vec3::Z),
        (v(0.1, 1.0, 0.9), -Vec3::Y),
        (v(0.3, -0.2, 0.0), Vec3::Z),
        (v(-1.27, 0.3, 0.8), Vec3::X),
    ] {
        let mut rng = Rng::new(4, 4);
        let m = 400_000;
        let mut nee = 0f64;
        for _ in 0..m {
            if let Some(s) = set.sample_li(0, p, rng.next_2d()) {
                nee += (s.li.x * s.wi.dot(n).max(0.0) / s.pdf) as f64;
            }
        }
        nee /= m as f64;
        let frame = crate::math::Frame::from_normal(n);
        let mut brute = 0f64;
        for _ in 0..m {
            let w = frame.to_world(crate::math::warp::cosine_hemisphere(rng.next_2d()));
            let mut best: Option<(f32, Vec3)> = None;
            for i in 0..light.triangle_count() {
                let (t, nt) = light.triangle(i);
                if let Some(tt) = hit_triangle(p, w, t).filter(|&tt| best.is_none_or(|b| tt < b.0))
                {
                    best = Some((tt, nt));
                }
            }
            if best.is_some_and(|(_, nt)| nt.dot(w) < 0.0) {
                brute += PI as f64; // L cos / (cos/π)
            }
        }
        brute /= m as f64;
        assert!(
            (nee - brute).abs() < 0.03 * brute + 1e-4,
            "{p:?}: nee {nee} brute {brute}"
        );
    }
}
