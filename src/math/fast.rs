//! Reciprocal square roots without the `sqrt` + `div` latency chain.
//!
//! Shading code is dominated by normalisations whose results feed the next
//! step (profiles show the time waiting on `sqrtss`/`divss`). On x86-64 the
//! hardware estimate `rsqrtps` (12 bits, through the `wide` crate) refined by
//! one Newton–Raphson step is accurate to a few ulp (relative error < 5e-7,
//! tested below) in a fraction of the latency.

use glam::Vec3;

/// `1 / √x` for finite `x > 0` to a relative error below 5e-7. Other inputs
/// give unspecified (possibly non-finite) values: callers check `x` first.
#[inline]
pub fn rsqrt(x: f32) -> f32 {
    // `wide` maps this to `rsqrtps` on x86-64 (12 bits) and to `1 / sqrt`
    // where there is no estimate instruction.
    let y = wide::f32x4::splat(x).recip_sqrt().to_array()[0];
    // One Newton step: y' = y (1.5 − x y² / 2).
    y * (1.5 - 0.5 * x * y * y)
}

/// `v / |v|`, or `None` when `|v|²` is zero, subnormal-small or not finite.
#[inline]
pub fn try_normalize(v: Vec3) -> Option<Vec3> {
    let len2 = v.length_squared();
    // Below 1e-30 the estimate's input range (and v's precision) runs out.
    (len2 > 1e-30 && len2.is_finite()).then(|| v * rsqrt(len2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rsqrt_is_accurate_over_the_float_range() {
        let mut worst = 0.0f64;
        let mut x = 1e-30f32;
        while x < 1e30 {
            for k in 0..7 {
                let v = x * (1.0 + k as f32 * 0.37);
                let exact = 1.0 / (v as f64).sqrt();
                worst = worst.max(((rsqrt(v) as f64 - exact) / exact).abs());
            }
            x *= 1.9;
        }
        assert!(worst < 5e-7, "worst relative error {worst}");
    }

    #[test]
    fn try_normalize_gives_unit_vectors_and_rejects_degenerate_ones() {
        for v in [
            Vec3::new(3.0, -4.0, 12.0),
            Vec3::splat(1e-12),
            Vec3::new(0.0, 1e18, 0.0),
        ] {
            let n = try_normalize(v).unwrap();
            assert!(
                (n.length() - 1.0).abs() < 1e-6 && n.dot(v) > 0.0,
                "{v} -> {n}"
            );
        }
        for v in [
            Vec3::ZERO,
            Vec3::splat(f32::NAN),
            Vec3::new(f32::INFINITY, 0.0, 0.0),
        ] {
            assert!(try_normalize(v).is_none(), "{v}");
        }
    }
}
