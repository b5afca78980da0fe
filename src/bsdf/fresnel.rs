//! Fresnel reflectance: exact unpolarised dielectric, the course's conductor
//! formula (mirror-like conductors), the exact conductor formula (Torrance-Sparrow
//! on a material with an AbsorptionIndex), and Schlick's approximation
//! (Torrance-Sparrow otherwise).

/// Unpolarised Fresnel reflectance of a dielectric interface.
///
/// `cos_i` is the cosine between the incident direction and the normal on the
/// incident side (clamped to [0, 1]); `eta` = index of the far side / index of the
/// incident side. Returns 1 under total internal reflection. Result in [0, 1].
pub fn dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    if !(eta > 0.0) || !eta.is_finite() {
        return 1.0;
    }
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let f = 0.5 * (r_par * r_par + r_perp * r_perp);
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Cosine of the refracted direction for `cos_i` and relative index `eta`
/// (far side / incident side), or `None` under total internal reflection.
pub fn cos_transmitted(cos_i: f32, eta: f32) -> Option<f32> {
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    (sin2_t < 1.0).then(|| (1.0 - sin2_t).sqrt())
}

/// Fresnel reflectance of a conductor with index `eta` and extinction `k`
/// (the course's formula, from the textbook approximation for unpolarised light):
/// Rs = (η²+k² − 2η cosθ + cos²θ) / (η²+k² + 2η cosθ + cos²θ),
/// Rp = ((η²+k²) cos²θ − 2η cosθ + 1) / ((η²+k²) cos²θ + 2η cosθ + 1), F = (Rs+Rp)/2.
pub fn conductor(cos_i: f32, eta: f32, k: f32) -> f32 {
    let c = cos_i.clamp(0.0, 1.0);
    let c2 = c * c;
    let nk = eta * eta + k * k;
    let two_nc = 2.0 * eta * c;
    let rs = (nk - two_nc + c2) / (nk + two_nc + c2);
    let rp = (nk * c2 - two_nc + 1.0) / (nk * c2 + two_nc + 1.0);
    let f = 0.5 * (rs + rp);
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Exact unpolarised Fresnel reflectance of a conductor with complex index
/// `eta + i·k` (`k` the extinction coefficient, the course's AbsorptionIndex),
/// lit from a medium of index 1. `cos_i` is clamped to [0, 1]. With
/// `a² + b² = √((η² − k² − sin²θ)² + 4η²k²)` and `a² = (a² + b² + η² − k² − sin²θ)/2`:
/// Rs = (a²+b² − 2a cosθ + cos²θ) / (a²+b² + 2a cosθ + cos²θ),
/// Rp = Rs · (cos²θ (a²+b²) − 2a cosθ sin²θ + sin⁴θ) / (cos²θ (a²+b²) + 2a cosθ sin²θ + sin⁴θ),
/// F = (Rs + Rp)/2 in [0, 1]. At normal incidence F = ((η−1)² + k²)/((η+1)² + k²)
/// (gold, η = 0.37, k = 2.82: 0.849); with k = 0 and η > 1 it is [`dielectric`].
pub fn conductor_exact(cos_i: f32, eta: f32, k: f32) -> f32 {
    // f64: a² + b² − 2a cosθ + cos²θ cancels badly near normal incidence for small k.
    let c = f64::from(cos_i.clamp(0.0, 1.0));
    let (n, k) = (f64::from(eta), f64::from(k));
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let t = n * n - k * k - s2;
    let a2b2 = (t * t + 4.0 * n * n * k * k).sqrt();
    let a = (0.5 * (a2b2 + t)).max(0.0).sqrt();
    let rs = (a2b2 - 2.0 * a * c + c2) / (a2b2 + 2.0 * a * c + c2);
    let rp =
        rs * (c2 * a2b2 - 2.0 * a * c * s2 + s2 * s2) / (c2 * a2b2 + 2.0 * a * c * s2 + s2 * s2);
    let f = (0.5 * (rs + rp)) as f32;
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Schlick's approximation R0 + (1 − R0)(1 − cosβ)⁵ with R0 = ((η − 1)/(η + 1))².
pub fn schlick(cos_beta: f32, eta: f32) -> f32 {
    let r0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
    let r0 = if r0.is_finite() {
        r0.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let m = (1.0 - cos_beta.clamp(0.0, 1.0)).powi(5);
    r0 + (1.0 - r0) * m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glass_at_normal_incidence_reflects_four_percent() {
        assert!((dielectric(1.0, 1.5) - 0.04).abs() < 1e-5);
        // Same from the inside.
        assert!((dielectric(1.0, 1.0 / 1.5) - 0.04).abs() < 1e-5);
        assert!((schlick(1.0, 1.5) - 0.04).abs() < 1e-5);
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        let eta = 1.0 / 1.5;
        let critical = (1.0f32 / 1.5).asin();
        let just_below = (critical - 0.01).cos();
        let just_above = (critical + 0.01).cos();
        assert!(dielectric(just_below, eta) < 1.0);
        assert_eq!(dielectric(just_above, eta), 1.0);
        assert!(cos_transmitted(just_above, eta).is_none());
        assert!(cos_transmitted(just_below, eta).is_some());
    }

    #[test]
    fn dielectric_grazing_and_monotone() {
        assert!((dielectric(0.0, 1.5) - 1.0).abs() < 1e-5);
        let mut last = 0.0;
        for i in (0..=100).rev() {
            let f = dielectric(i as f32 / 100.0, 1.5);
            assert!(f + 1e-6 >= last, "not monotone at {i}");
            last = f;
        }
        // Matched media reflect nothing.
        assert!(dielectric(0.7, 1.0).abs() < 1e-7);
    }

    /// Unpolarised reflectance of a conductor with complex index n = η + ik
    /// straight from the Fresnel amplitude equations, in complex arithmetic:
    /// cosθt = √(1 − sin²θi / n²), rs = (cosθi − n cosθt)/(cosθi + n cosθt),
    /// rp = (n cosθi − cosθt)/(n cosθi + cosθt), F = (|rs|² + |rp|²)/2.
    fn amplitude_fresnel(cos_i: f64, eta: f64, k: f64) -> f64 {
        #[derive(Clone, Copy)]
        struct C(f64, f64);
        let add = |a: C, b: C| C(a.0 + b.0, a.1 + b.1);
        let sub = |a: C, b: C| C(a.0 - b.0, a.1 - b.1);
        let mul = |a: C, b: C| C(a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let div = |a: C, b: C| {
            let d = b.0 * b.0 + b.1 * b.1;
            C((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
        };
        let sqrt = |a: C| {
            let r = (a.0 * a.0 + a.1 * a.1).sqrt();
            let re = (0.5 * (r + a.0)).sqrt();
            let im = (0.5 * (r - a.0)).max(0.0).sqrt().copysign(a.1);
            C(re, im)
        };
        let norm2 = |a: C| a.0 * a.0 + a.1 * a.1;
        let n = C(eta, k);
        let ci = C(cos_i, 0.0);
        let sin2 = C(1.0 - cos_i * cos_i, 0.0);
        let ct = sqrt(sub(C(1.0, 0.0), div(sin2, mul(n, n))));
        let rs = div(sub(ci, mul(n, ct)), add(ci, mul(n, ct)));
        let rp = div(sub(mul(n, ci), ct), add(mul(n, ci), ct));
        0.5 * (norm2(rs) + norm2(rp))
    }

    #[test]
    fn exact_conductor_matches_the_amplitude_equations() {
        // Gold, copper-like, aluminium-like, a weak absorber and a dielectric.
        for (eta, k) in [
            (0.37, 2.82),
            (0.27, 3.41),
            (1.2, 7.0),
            (1.5, 0.05),
            (1.5, 0.0),
        ] {
            for i in 0..=100 {
                let c = i as f64 / 100.0;
                let want = amplitude_fresnel(c, eta, k);
                let got = conductor_exact(c as f32, eta as f32, k as f32) as f64;
                assert!(
                    (got - want).abs() < 1e-5,
                    "η={eta} k={k} cos={c}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn exact_conductor_known_values() {
        // Gold at normal incidence: ((η−1)² + k²)/((η+1)² + k²) = 0.8494; Schlick
        // with the real index alone gives 0.21 (the measured gap).
        let gold = conductor_exact(1.0, 0.37, 2.82);
        assert!((gold - 0.849_42).abs() < 1e-4, "{gold}");
        assert!((schlick(1.0, 0.37) - 0.2115).abs() < 1e-3);
        // Grazing: everything reflects. k = 0: the dielectric formula.
        assert!((conductor_exact(0.0, 0.37, 2.82) - 1.0).abs() < 1e-6);
        for i in 0..=20 {
            let c = i as f32 / 20.0;
            assert!((conductor_exact(c, 1.5, 0.0) - dielectric(c, 1.5)).abs() < 1e-5);
        }
        // The course's approximation agrees at normal incidence, not elsewhere.
        assert!((conductor(1.0, 0.37, 2.82) - gold).abs() < 1e-5);
    }

    #[test]
    fn conductor_known_values() {
        // Normal incidence: ((η−1)² + k²) / ((η+1)² + k²).
        let (eta, k) = (0.37f32, 2.82f32);
        let expected = ((eta - 1.0).powi(2) + k * k) / ((eta + 1.0).powi(2) + k * k);
        assert!((conductor(1.0, eta, k) - expected).abs() < 1e-5);
        assert!((conductor(0.0, eta, k) - 1.0).abs() < 1e-5);
        // k = 0 at normal incidence agrees with the dielectric.
        assert!((conductor(1.0, 1.5, 0.0) - 0.04).abs() < 1e-5);
    }
}
