//! Unit tests of the path tracer's rules (depth semantics, the course
//! roulette's survival and potential, the power heuristic).

use super::*;

#[test]
fn depth_semantics_follow_the_variant() {
    let p = PathTracingParams::default();
    let t = PathTracer::new(p, 3, &PathOverrides::default());
    assert_eq!(t.max_depth, Some(3));
    assert!(!t.rr && !t.nee && t.may_bounce(2) && !t.may_bounce(3));
    assert_eq!(t.strategy(Vec3::ONE), SamplingStrategy::Uniform);
    let rr = PathTracingParams {
        russian_roulette: true,
        importance_sampling: true,
        ..p
    };
    let t = PathTracer::new(rr, 3, &PathOverrides::default());
    assert!(t.may_bounce(3) && t.may_bounce(50) && t.rr_depth == 3);
    assert_eq!(t.strategy(Vec3::ZERO), SamplingStrategy::Cosine);
    assert_eq!(t.strategy(Vec3::ONE), SamplingStrategy::Brdf);
    assert_eq!(t.roulette, Roulette::Course);
    let c = PathTracer::new(p, 3, &PathOverrides::converged());
    assert!(c.max_depth.is_none() && c.rr && c.may_bounce(100) && !c.may_bounce(MAX_BOUNCES));
    assert_eq!(c.roulette, Roulette::Unbiased);
    let never_cut = PathOverrides {
        max_depth: Some(u32::MAX),
        ..Default::default()
    };
    assert_eq!(
        PathTracer::new(rr, 3, &never_cut).roulette,
        Roulette::Unbiased
    );
    let course = PathOverrides {
        roulette: Some(Roulette::Course),
        ..PathOverrides::converged()
    };
    assert_eq!(PathTracer::new(rr, 3, &course).roulette, Roulette::Course);
    let forced = PathOverrides {
        nee: Some(true),
        sampling: Some(SamplingStrategy::Cosine),
        max_depth: Some(5),
        rr: Some(false),
        roulette: None,
    };
    let t = PathTracer::new(rr, 3, &forced);
    assert!(t.nee && !t.rr && t.max_depth == Some(5));
    assert_eq!(t.strategy(Vec3::ONE), SamplingStrategy::Cosine);
}

#[test]
fn course_survival_is_the_clamped_channel_mean() {
    assert_eq!(survival(Vec3::ONE), 1.0);
    assert!((survival(Vec3::new(0.8, 0.15, 0.15)) - 1.1 / 3.0).abs() < 1e-6);
    assert_eq!(survival(Vec3::new(3.0, 0.0, 0.0)), 1.0);
    assert_eq!(survival(Vec3::ZERO), 0.0);
}

#[test]
fn course_potential_factor_is_kd_cos_for_a_diffuse_surface() {
    use crate::bsdf::{Bsdf, BsdfSample};
    let kd = Vec3::new(0.8, 0.4, 0.2);
    let bsdf = Bsdf {
        kd,
        ..Default::default()
    };
    let wi = Vec3::new(0.6, 0.0, 0.8);
    let bs = BsdfSample {
        wi,
        weight: Vec3::ONE,
        pdf: 1.0,
        delta: false,
        transmitted: false,
    };
    let r = reflectance(&bsdf, &bs);
    assert!((r - kd * 0.8).abs().max_element() < 1e-5, "{r}");
    let mirror = BsdfSample {
        weight: Vec3::splat(0.9),
        delta: true,
        ..bs
    };
    assert_eq!(reflectance(&bsdf, &mirror), Vec3::splat(0.9));
}

#[test]
fn power_heuristic_weights_sum_to_one() {
    for (a, b) in [(1.0, 1.0), (0.3, 2.0), (5.0, 0.0), (1e-3, 1e3)] {
        let s = power_heuristic(a, b) + power_heuristic(b, a);
        assert!((s - 1.0).abs() < 1e-6, "{a} {b}");
    }
    assert_eq!(power_heuristic(f32::INFINITY, 1.0), 1.0);
    assert_eq!(power_heuristic(0.0, 0.0), 0.0);
}

#[test]
fn the_bounce_limit_is_the_depth_rule() {
    // The rule `may_bounce` (and the SIMD kernel's lane-wise comparison)
    // stands for: never MAX_BOUNCES or more; with roulette no other limit,
    // else max_depth's.
    let rule = |t: &PathTracer, depth: u32| {
        depth < MAX_BOUNCES && (t.rr || t.max_depth.is_none_or(|d| depth < d))
    };
    let base = PathTracer::new(PathTracingParams::default(), 3, &PathOverrides::default());
    for max_depth in [
        None,
        Some(0),
        Some(1),
        Some(5),
        Some(MAX_BOUNCES + 7),
        Some(u32::MAX),
    ] {
        for rr in [false, true] {
            let t = PathTracer {
                max_depth,
                rr,
                ..base
            };
            for depth in [0, 1, 4, 5, 6, MAX_BOUNCES - 1, MAX_BOUNCES, u32::MAX] {
                assert_eq!(
                    t.may_bounce(depth),
                    rule(&t, depth),
                    "{max_depth:?} {rr} {depth}"
                );
                assert_eq!(depth < t.bounce_limit(), rule(&t, depth));
            }
        }
    }
}
