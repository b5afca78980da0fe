//! Tests of the BSDF layer: sampling against pdfs (chi-square), energy bounds,
//! reciprocity, specular branches.

use super::*;
use crate::math::chi2::{Chi2Options, chi2_sphere};
use crate::math::{PI, Rng};

const KINDS: [BrdfKind; 5] = [
    BrdfKind::OriginalPhong,
    BrdfKind::ModifiedPhong,
    BrdfKind::OriginalBlinnPhong,
    BrdfKind::ModifiedBlinnPhong,
    BrdfKind::TorranceSparrow,
];

fn params(kind: BrdfKind, exponent: f32, normalized: bool) -> BrdfParams {
    BrdfParams {
        kind,
        exponent,
        normalized,
        kd_fresnel: false,
        refractive_index: Some(1.5),
    }
}

/// A BSDF in the local frame (n = ng = +z).
fn local_bsdf(kd: Vec3, ks: Vec3, brdf: Option<BrdfParams>) -> Bsdf {
    Bsdf {
        kd,
        ks,
        brdf,
        phong_exponent: 20.0,
        refraction_index: 1.5,
        ..Default::default()
    }
}

fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

/// All (BSDF, strategy) pairs of the chi-square suite.
fn chi2_cases() -> Vec<(String, Bsdf, SamplingStrategy)> {
    let mut cases = Vec::new();
    let kd = Vec3::new(0.5, 0.4, 0.3);
    let ks = Vec3::new(0.4, 0.4, 0.5);
    for kind in KINDS {
        for (exponent, normalized) in [(10.0, true), (80.0, false)] {
            let b = local_bsdf(kd, ks, Some(params(kind, exponent, normalized)));
            for s in [
                SamplingStrategy::Uniform,
                SamplingStrategy::Cosine,
                SamplingStrategy::Brdf,
            ] {
                cases.push((format!("{kind:?} p={exponent} {s:?}"), b, s));
            }
        }
    }
    // The classic Blinn-Phong and a glossy-only BSDF.
    cases.push((
        "classic".into(),
        local_bsdf(kd, ks, None),
        SamplingStrategy::Brdf,
    ));
    cases.push((
        "glossy only".into(),
        local_bsdf(
            Vec3::ZERO,
            ks,
            Some(params(BrdfKind::ModifiedPhong, 200.0, true)),
        ),
        SamplingStrategy::Brdf,
    ));
    // Smooth part mixed with a mirror: delta picks count as failures.
    let mut mixed = local_bsdf(
        kd,
        ks,
        Some(params(BrdfKind::ModifiedBlinnPhong, 30.0, true)),
    );
    mixed.specular = Some(SpecularLobe::Mirror {
        reflectance: Vec3::splat(0.5),
    });
    cases.push(("mixed with mirror".into(), mixed, SamplingStrategy::Brdf));
    // The course's glass with a glossy coat (Specular 0.3, normalized Modified
    // Phong), seen from outside and from inside.
    for front_face in [true, false] {
        let glass = Bsdf {
            specular: Some(SpecularLobe::Dielectric { eta: 2.0 }),
            front_face,
            ..local_bsdf(
                Vec3::ZERO,
                Vec3::splat(0.3),
                Some(params(BrdfKind::ModifiedPhong, 90.0, true)),
            )
        };
        cases.push((
            format!("coated glass front={front_face}"),
            glass,
            SamplingStrategy::Cosine,
        ));
    }
    cases
}

#[test]
fn chi_square_of_every_brdf_and_strategy() {
    let cases = chi2_cases();
    let n = cases.len() * 2;
    let mut failures = Vec::new();
    for (name, bsdf, strategy) in &cases {
        for wo in [dir(30.0, 20.0), dir(75.0, 200.0)] {
            let mut rng = Rng::new(17, 3);
            let o = Chi2Options {
                test_count: n,
                ..Default::default()
            };
            let r = chi2_sphere(
                |_| {
                    let s = bsdf.sample(wo, rng.next_f32(), rng.next_2d(), *strategy)?;
                    (!s.delta).then_some(s.wi)
                },
                |wi| bsdf.pdf(wo, wi, *strategy) as f64,
                o,
            );
            if let Err(e) = r {
                failures.push(format!("{name} wo={wo:?}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn chi_square_rejects_a_wrong_pdf() {
    // The harness must be able to fail with our sampler: pair BRDF sampling with
    // the cosine pdf.
    let b = local_bsdf(
        Vec3::splat(0.2),
        Vec3::splat(0.7),
        Some(params(BrdfKind::ModifiedPhong, 50.0, true)),
    );
    let wo = dir(30.0, 0.0);
    let mut rng = Rng::new(1, 1);
    let r = chi2_sphere(
        |_| {
            b.sample(wo, rng.next_f32(), rng.next_2d(), SamplingStrategy::Brdf)
                .map(|s| s.wi)
        },
        |wi| b.pdf(wo, wi, SamplingStrategy::Cosine) as f64,
        Chi2Options {
            samples: 200_000,
            ..Default::default()
        },
    );
    assert!(r.is_err());
}

#[test]
fn sample_weight_is_eval_over_pdf() {
    let mut rng = Rng::new(5, 0);
    for (name, bsdf, strategy) in chi2_cases() {
        let wo = dir(40.0, 10.0);
        for _ in 0..2000 {
            let Some(s) = bsdf.sample(wo, rng.next_f32(), rng.next_2d(), strategy) else {
                continue;
            };
            if s.delta {
                continue;
            }
            let pdf = bsdf.pdf(wo, s.wi, strategy);
            assert!(
                (pdf - s.pdf).abs() <= 1e-3 * pdf,
                "{name}: {pdf} vs {}",
                s.pdf
            );
            let expected = bsdf.eval_cos(wo, s.wi) / pdf;
            assert!(
                (expected - s.weight).abs().max_element() <= 1e-3 * expected.max_element() + 1e-6,
                "{name}: {expected} vs {}",
                s.weight
            );
        }
    }
}

/// Directional albedo ∫ f cos dω at `wo`, by cosine-weighted Monte Carlo.
fn albedo(b: &Bsdf, wo: Vec3, n: usize) -> Vec3 {
    let mut rng = Rng::new(11, 7);
    let mut acc = Vec3::ZERO;
    for _ in 0..n {
        let wi = warp::cosine_hemisphere(rng.next_2d());
        acc += b.eval_cos(wo, wi) / warp::cosine_hemisphere_pdf(wi);
    }
    acc / n as f32
}

#[test]
fn normalized_variants_conserve_energy() {
    let normalized = [
        (BrdfKind::ModifiedPhong, true),
        (BrdfKind::ModifiedBlinnPhong, true),
        (BrdfKind::TorranceSparrow, false),
    ];
    for (kind, norm) in normalized {
        for p in [1.0, 10.0, 100.0] {
            for theta in [0.0, 45.0, 80.0] {
                let wo = dir(theta, 0.0);
                let spec = local_bsdf(Vec3::ZERO, Vec3::ONE, Some(params(kind, p, norm)));
                let a = albedo(&spec, wo, 200_000);
                // (p+8)/(8π) is the course's approximate Blinn-Phong normalisation;
                // it overshoots by up to 7.5% (p ≈ 10, normal incidence; see
                // `course_blinn_normalisation_overshoot`).
                let bound = if kind == BrdfKind::ModifiedBlinnPhong {
                    1.08
                } else {
                    1.01
                };
                assert!(a.x <= bound, "{kind:?} p={p} θ={theta}: glossy albedo {a}");
                let diff = local_bsdf(Vec3::ONE, Vec3::ZERO, Some(params(kind, p, norm)));
                let a = albedo(&diff, wo, 20_000);
                assert!((a.x - 1.0).abs() < 0.01, "{kind:?}: diffuse albedo {a}");
            }
        }
    }
    // Normalized modified Phong at normal incidence is exactly 1.
    let spec = local_bsdf(
        Vec3::ZERO,
        Vec3::ONE,
        Some(params(BrdfKind::ModifiedPhong, 30.0, true)),
    );
    let a = albedo(&spec, Vec3::Z, 400_000);
    assert!((a.x - 1.0).abs() < 0.02, "{a}");
}

#[test]
fn course_blinn_normalisation_overshoot() {
    // At normal incidence θh = θi / 2, so the albedo of ks (p+8)/(8π) cos^p θh is
    // (p+8)/4 ∫ cos^p(θ/2) cos θ sin θ dθ: 1.0748 for p = 10 (midpoint quadrature).
    let p = 10.0f64;
    let n = 100_000;
    let q: f64 = (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
            (t / 2.0).cos().powf(p) * t.cos() * t.sin()
        })
        .sum::<f64>()
        * std::f64::consts::FRAC_PI_2
        / n as f64
        * (p + 8.0)
        / 4.0;
    let b = local_bsdf(
        Vec3::ZERO,
        Vec3::ONE,
        Some(params(BrdfKind::ModifiedBlinnPhong, 10.0, true)),
    );
    let a = albedo(&b, Vec3::Z, 400_000).x as f64;
    assert!(
        (a - q).abs() < 0.01 && (q - 1.0748).abs() < 1e-3,
        "{a} vs {q}"
    );
}

#[test]
fn unnormalized_diffuse_has_albedo_pi_kd() {
    // The course's unnormalized models use kd without 1/π: albedo π kd.
    let b = local_bsdf(Vec3::splat(0.1), Vec3::ZERO, None);
    let a = albedo(&b, dir(20.0, 0.0), 20_000);
    assert!((a.x - PI * 0.1).abs() < 0.01, "{a}");
}

#[test]
fn reciprocity_of_modified_and_torrance_sparrow() {
    let mut rng = Rng::new(2, 2);
    for kind in [
        BrdfKind::ModifiedPhong,
        BrdfKind::ModifiedBlinnPhong,
        BrdfKind::TorranceSparrow,
    ] {
        for norm in [false, true] {
            let b = SmoothBrdf::new(
                Vec3::splat(0.3),
                Vec3::splat(0.6),
                Some(params(kind, 15.0, norm)),
                1.0,
                1.5,
            );
            for _ in 0..1000 {
                let a = warp::uniform_hemisphere(rng.next_2d());
                let c = warp::uniform_hemisphere(rng.next_2d());
                let (f1, f2) = (b.eval(a, c), b.eval(c, a));
                assert!(
                    (f1 - f2).abs().max_element() <= 1e-4 * f1.max_element().max(1.0),
                    "{kind:?}: {f1} vs {f2}"
                );
            }
        }
    }
    // The original variants divide by cos θi and are not reciprocal.
    let b = SmoothBrdf::new(
        Vec3::ZERO,
        Vec3::ONE,
        Some(params(BrdfKind::OriginalPhong, 5.0, false)),
        1.0,
        1.5,
    );
    let (a, c) = (dir(10.0, 0.0), dir(60.0, 180.0));
    assert!((b.eval(a, c) - b.eval(c, a)).length() > 1e-3);
}

#[test]
fn classic_blinn_phong_matches_the_ray_tracer_formula() {
    let kd = Vec3::new(0.5, 0.2, 0.1);
    let ks = Vec3::splat(0.3);
    let b = Bsdf {
        phong_exponent: 40.0,
        ..local_bsdf(kd, ks, None)
    };
    let (wo, wi) = (dir(30.0, 0.0), dir(20.0, 180.0));
    let h = (wo + wi).normalize();
    let expected = kd * wi.z + ks * h.z.powf(40.0);
    assert!((b.eval_cos(wo, wi) - expected).length() < 1e-5);
}

#[test]
fn below_the_surface_is_black_and_never_nan() {
    let b = local_bsdf(
        Vec3::ONE,
        Vec3::ONE,
        Some(params(BrdfKind::TorranceSparrow, 5.0, false)),
    );
    assert_eq!(b.eval_cos(dir(30.0, 0.0), dir(120.0, 0.0)), Vec3::ZERO);
    assert_eq!(b.eval_cos(dir(120.0, 0.0), dir(30.0, 0.0)), Vec3::ZERO);
    assert_eq!(
        b.pdf(dir(30.0, 0.0), dir(120.0, 0.0), SamplingStrategy::Cosine),
        0.0
    );
    assert!(
        b.sample(
            dir(100.0, 0.0),
            0.5,
            Vec2::splat(0.5),
            SamplingStrategy::Brdf
        )
        .is_none()
    );
    // Grazing and exactly opposite directions stay finite.
    for (wo, wi) in [
        (dir(90.0, 0.0), dir(90.0, 180.0)),
        (dir(89.9, 0.0), dir(89.9, 180.0)),
        (Vec3::Z, Vec3::Z),
    ] {
        for kind in KINDS {
            let b = local_bsdf(Vec3::ONE, Vec3::ONE, Some(params(kind, 3.0, true)));
            assert!(b.eval_cos(wo, wi).is_finite());
            assert!(b.pdf(wo, wi, SamplingStrategy::Brdf).is_finite());
        }
    }
}

#[test]
fn kd_fresnel_darkens_the_diffuse_part() {
    let mut p = params(BrdfKind::TorranceSparrow, 10.0, false);
    let plain = local_bsdf(Vec3::ONE, Vec3::ZERO, Some(p));
    p.kd_fresnel = true;
    let fres = local_bsdf(Vec3::ONE, Vec3::ZERO, Some(p));
    let (wo, wi) = (dir(70.0, 0.0), dir(10.0, 90.0));
    let (a, b) = (plain.eval_cos(wo, wi).x, fres.eval_cos(wo, wi).x);
    let h = (wo + wi).normalize();
    let f = fresnel::schlick(wo.dot(h), 1.5);
    assert!(b < a && (b - a * (1.0 - f)).abs() < 1e-5);
}

// ---- Specular branches ----

fn dielectric(front_face: bool) -> Bsdf {
    Bsdf {
        specular: Some(SpecularLobe::Dielectric { eta: 1.5 }),
        front_face,
        ..Default::default()
    }
}

#[test]
fn mirror_reflects_about_the_normal() {
    let b = Bsdf {
        specular: Some(SpecularLobe::Mirror {
            reflectance: Vec3::new(0.9, 0.5, 0.1),
        }),
        ..Default::default()
    };
    let wo = dir(35.0, 60.0);
    let br = b.specular_branches(wo, Vec2::splat(0.5));
    assert_eq!(br.len(), 1);
    assert!((br[0].wi - dir(35.0, 240.0)).length() < 1e-5);
    assert_eq!(br[0].weight, Vec3::new(0.9, 0.5, 0.1));
    assert!(!br[0].transmitted);
}

#[test]
fn dielectric_branches_sum_to_one_and_refraction_through_a_slab_is_undone() {
    let wo = dir(50.0, 30.0);
    let br = dielectric(true).specular_branches(wo, Vec2::ZERO);
    assert_eq!(br.len(), 2);
    let total = br[0].weight + br[1].weight;
    assert!((total - Vec3::ONE).abs().max_element() < 1e-6);
    let t = br.iter().find(|b| b.transmitted).unwrap();
    assert!(t.wi.z < 0.0);
    // Snell: sin θt = sin θi / 1.5.
    let sin_t = (1.0 - t.wi.z * t.wi.z).sqrt();
    assert!((sin_t - 50f32.to_radians().sin() / 1.5).abs() < 1e-5);
    // Leaving through the parallel face below: its outward normal is −z, which
    // flipped towards the arriving ray's wo = −t.wi is +z again, seen from inside.
    let exit = dielectric(false);
    let br2 = exit.specular_branches(-t.wi, Vec2::ZERO);
    let out = br2.iter().find(|b| b.transmitted).unwrap().wi;
    // The ray continues parallel to its original direction −wo.
    assert!((out - (-wo)).length() < 1e-5, "{out} vs {}", -wo);
}

#[test]
fn total_internal_reflection_leaves_only_reflection() {
    let b = dielectric(false);
    let wo = dir(60.0, 0.0); // beyond the critical angle of 41.8° from inside
    let br = b.specular_branches(wo, Vec2::ZERO);
    assert_eq!(br.len(), 1);
    assert!(!br[0].transmitted);
    assert!((br[0].weight - Vec3::ONE).length() < 1e-6);
}

#[test]
fn conductor_weight_is_fresnel_times_reflectance() {
    let refl = Vec3::new(1.0, 0.8, 0.4);
    let b = Bsdf {
        specular: Some(SpecularLobe::Conductor {
            eta: 0.37,
            k: 2.82,
            reflectance: refl,
        }),
        ..Default::default()
    };
    let wo = dir(25.0, 0.0);
    let br = b.specular_branches(wo, Vec2::ZERO);
    let f = fresnel::conductor(wo.z, 0.37, 2.82);
    assert_eq!(br.len(), 1);
    assert!((br[0].weight - refl * f).length() < 1e-6);
}

#[test]
fn roughness_perturbs_within_the_course_bound() {
    let b = Bsdf {
        specular: Some(SpecularLobe::Mirror {
            reflectance: Vec3::ONE,
        }),
        roughness: 0.2,
        ..Default::default()
    };
    let wo = dir(30.0, 0.0);
    let ideal = dir(30.0, 180.0);
    let mut rng = Rng::new(3, 3);
    let mut max_dev: f32 = 0.0;
    let mut moved = false;
    for _ in 0..1000 {
        let br = b.specular_branches(wo, rng.next_2d());
        let wi = br[0].wi;
        moved |= (wi - ideal).length() > 1e-3;
        max_dev = max_dev.max(wi.dot(ideal).clamp(-1.0, 1.0).acos());
    }
    // Offsets are at most 0.1 along each of two axes: atan(0.1·√2).
    assert!(
        moved && max_dev <= (0.1f32 * 2f32.sqrt()).atan() + 1e-4,
        "{max_dev}"
    );
}

#[test]
fn sample_picks_branches_in_proportion_to_weight() {
    let b = dielectric(true);
    let wo = dir(70.0, 0.0);
    let br = b.specular_branches(wo, Vec2::ZERO);
    let f = br.iter().find(|b| !b.transmitted).unwrap().weight.x;
    let mut rng = Rng::new(8, 8);
    let n = 100_000;
    let mut refl = 0;
    let mut mean = Vec3::ZERO;
    for _ in 0..n {
        let s = b
            .sample(wo, rng.next_f32(), rng.next_2d(), SamplingStrategy::Cosine)
            .unwrap();
        assert!(s.delta);
        refl += (!s.transmitted) as usize;
        mean += s.weight;
    }
    let frac = refl as f32 / n as f32;
    assert!((frac - f).abs() < 0.01, "{frac} vs {f}");
    // The estimator of the total weight (1) is unbiased.
    assert!(((mean / n as f32) - Vec3::ONE).abs().max_element() < 0.01);
}

/// Torrance-Sparrow's glossy value at `(wo, wi)` for Fresnel value `f`
/// (kd = 0, ks = 1, exponent `p`), times cos θi: D F G / (4 cos θo) · ... / cos θi · cos θi.
fn torrance_sparrow_cos_with(f: f32, p: f32, wo: Vec3, wi: Vec3) -> f32 {
    let h = (wo + wi).normalize();
    let d = (p + 2.0) / (2.0 * PI) * h.z.powf(p);
    let oh = wo.dot(h);
    let g = (2.0 * h.z * wo.z / oh).min(2.0 * h.z * wi.z / oh).min(1.0);
    d * f * g / (4.0 * wo.z)
}

#[test]
fn torrance_sparrow_on_a_metal_uses_the_exact_conductor_fresnel() {
    // 2022 style: gold's RefractionIndex and AbsorptionIndex on the material,
    // no RefractiveIndex on the BRDF.
    let brdf = BrdfParams {
        refractive_index: None,
        ..params(BrdfKind::TorranceSparrow, 50.0, false)
    };
    let gold = Bsdf {
        refraction_index: 0.37,
        absorption_index: 2.82,
        ..local_bsdf(Vec3::ZERO, Vec3::ONE, Some(brdf))
    };
    for (wo, wi) in [
        (dir(30.0, 0.0), dir(30.0, 180.0)),
        (dir(60.0, 0.0), dir(55.0, 170.0)),
        (dir(5.0, 90.0), dir(8.0, 275.0)),
    ] {
        let oh = wo.dot((wo + wi).normalize());
        let want =
            torrance_sparrow_cos_with(fresnel::conductor_exact(oh, 0.37, 2.82), 50.0, wo, wi);
        let got = gold.eval_cos(wo, wi);
        assert!(
            (got - Vec3::splat(want)).abs().max_element() < 1e-4 * want.max(1.0),
            "{got} vs {want}"
        );
        // About four times what Schlick's real-index Fresnel (R0 = 0.21) gives.
        let schlick = torrance_sparrow_cos_with(fresnel::schlick(oh, 0.37), 50.0, wo, wi);
        assert!(got.x > 3.0 * schlick, "{} vs Schlick {schlick}", got.x);
    }
}

#[test]
fn torrance_sparrow_keeps_schlick_without_absorption_or_with_its_own_index() {
    let (wo, wi) = (dir(40.0, 0.0), dir(35.0, 180.0));
    let oh = wo.dot((wo + wi).normalize());
    let schlick = |eta| torrance_sparrow_cos_with(fresnel::schlick(oh, eta), 50.0, wo, wi);
    // 2019: RefractiveIndex on the BRDF wins, even on a material with an AbsorptionIndex.
    let own_index = Bsdf {
        refraction_index: 0.37,
        absorption_index: 2.82,
        ..local_bsdf(
            Vec3::ZERO,
            Vec3::ONE,
            Some(params(BrdfKind::TorranceSparrow, 50.0, false)),
        )
    };
    assert!((own_index.eval_cos(wo, wi).x - schlick(1.5)).abs() < 1e-5);
    // No AbsorptionIndex: Schlick with the material's RefractionIndex.
    let dielectric_like = Bsdf {
        refraction_index: 0.37,
        ..local_bsdf(
            Vec3::ZERO,
            Vec3::ONE,
            Some(BrdfParams {
                refractive_index: None,
                ..params(BrdfKind::TorranceSparrow, 50.0, false)
            }),
        )
    };
    assert!((dielectric_like.eval_cos(wo, wi).x - schlick(0.37)).abs() < 1e-5);
}

/// The inline branch list reads as the slice of the branches pushed and
/// iterates over exactly those by value.
#[test]
fn specular_branches_read_as_their_slice() {
    let none = SpecularBranches::NONE;
    assert!(none.is_empty() && none.into_iter().next().is_none());
    let wo = Vec3::new(0.2, 0.1, 1.0).normalize();
    let br = dielectric(true).specular_branches(wo, Vec2::ZERO);
    assert_eq!(br.len(), 2);
    let by_value: Vec<_> = br.into_iter().map(|b| (b.wi, b.weight)).collect();
    let by_ref: Vec<_> = br.iter().map(|b| (b.wi, b.weight)).collect();
    assert_eq!(by_value, by_ref);
    assert!(br[0].transmitted != br[1].transmitted);
}
