//! Lane-parallel arithmetic for the SIMD shading kernels: [`LANES`] values of
//! one quantity side by side (structure of arrays), with every operation a
//! straight loop over the lanes that the compiler turns into vector code.
//!
//! There are no intrinsics here, so no `unsafe`: a kernel written on these
//! types compiles to SSE2 in the baseline x86-64 build and to AVX2 or AVX-512
//! where the caller is compiled for them (`integrator::wave::simd` dispatches
//! on the running CPU). Every lane computes what the scalar code would (the
//! same formulas in the same order), so lanes differ from the one-ray
//! reference only by the rounding of fused or reordered operations.
//!
//! Conditionals are masks ([`Mask`]) and selects, never branches: every lane
//! computes both sides and keeps one.

// Indexed loops over the lanes are the form the vectorizer reads best.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Lanes per vector: one AVX-512 register of `f32`, two AVX2 registers.
pub const LANES: usize = 16;

/// [`LANES`] floats.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F32s(pub [f32; LANES]);

/// [`LANES`] booleans, the result of a lane-wise comparison. Each lane is
/// stored as a vector compare leaves it, all ones (true) or all zeros
/// (false) in 32 bits, so logic and selects compile to one vector
/// instruction each (bytes of `bool` cost a conversion at every use).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mask([u32; LANES]);

/// A lane of [`Mask`]: all ones for true, zero for false.
#[inline(always)]
fn lane_bits(b: bool) -> u32 {
    (b as u32).wrapping_neg()
}

/// [`LANES`] three-vectors (x, y and z each a vector of lanes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3s {
    pub x: F32s,
    pub y: F32s,
    pub z: F32s,
}

#[inline(always)]
fn map(a: F32s, f: impl Fn(f32) -> f32) -> F32s {
    let mut r = [0.0; LANES];
    for i in 0..LANES {
        r[i] = f(a.0[i]);
    }
    F32s(r)
}

#[inline(always)]
fn zip(a: F32s, b: F32s, f: impl Fn(f32, f32) -> f32) -> F32s {
    let mut r = [0.0; LANES];
    for i in 0..LANES {
        r[i] = f(a.0[i], b.0[i]);
    }
    F32s(r)
}

#[inline(always)]
fn compare(a: F32s, b: F32s, f: impl Fn(f32, f32) -> bool) -> Mask {
    Mask::from_fn(|i| f(a.0[i], b.0[i]))
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F32s {
            type Output = F32s;
            #[inline(always)]
            fn $method(self, b: F32s) -> F32s {
                zip(self, b, |x, y| x $op y)
            }
        }
        impl $trait<f32> for F32s {
            type Output = F32s;
            #[inline(always)]
            fn $method(self, b: f32) -> F32s {
                map(self, |x| x $op b)
            }
        }
        impl $trait<F32s> for f32 {
            type Output = F32s;
            #[inline(always)]
            fn $method(self, b: F32s) -> F32s {
                map(b, |y| self $op y)
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F32s {
    type Output = F32s;
    #[inline(always)]
    fn neg(self) -> F32s {
        map(self, |x| -x)
    }
}

impl F32s {
    #[inline(always)]
    pub fn splat(x: f32) -> F32s {
        F32s([x; LANES])
    }

    #[inline(always)]
    pub fn sqrt(self) -> F32s {
        map(self, f32::sqrt)
    }

    #[inline(always)]
    pub fn abs(self) -> F32s {
        map(self, f32::abs)
    }

    /// Lane-wise `f32::min` (the other operand where one is NaN).
    #[inline(always)]
    pub fn min(self, b: F32s) -> F32s {
        zip(self, b, f32::min)
    }

    /// Lane-wise `f32::max` (the other operand where one is NaN).
    #[inline(always)]
    pub fn max(self, b: F32s) -> F32s {
        zip(self, b, f32::max)
    }

    /// `1` with the sign of each lane (`f32::copysign(1, x)`).
    #[inline(always)]
    pub fn signum_nonzero(self) -> F32s {
        map(self, |x| 1.0f32.copysign(x))
    }

    #[inline(always)]
    pub fn gt(self, b: F32s) -> Mask {
        compare(self, b, |x, y| x > y)
    }

    #[inline(always)]
    pub fn ge(self, b: F32s) -> Mask {
        compare(self, b, |x, y| x >= y)
    }

    #[inline(always)]
    pub fn lt(self, b: F32s) -> Mask {
        compare(self, b, |x, y| x < y)
    }

    #[inline(always)]
    pub fn eq(self, b: F32s) -> Mask {
        compare(self, b, |x, y| x == y)
    }

    /// Lanes that are finite (neither NaN nor infinite).
    #[inline(always)]
    pub fn is_finite(self) -> Mask {
        Mask::from_fn(|i| self.0[i].is_finite())
    }

    /// Sine and cosine of every lane, for arguments in [−2π, 2π] (larger
    /// magnitudes lose accuracy): reduction to [−π/4, π/4] by quarter turns,
    /// then Taylor polynomials to degree 11 (sine) and 12 (cosine), whose
    /// truncation error there is below 1e-10, far under one float ulp.
    #[inline(always)]
    pub fn sin_cos(self) -> (F32s, F32s) {
        let mut s = [0.0; LANES];
        let mut c = [0.0; LANES];
        for i in 0..LANES {
            (s[i], c[i]) = sin_cos_lane(self.0[i]);
        }
        (F32s(s), F32s(c))
    }
}

/// One lane of [`F32s::sin_cos`], branch-free so that it vectorizes.
#[inline(always)]
fn sin_cos_lane(x: f32) -> (f32, f32) {
    use std::f32::consts::FRAC_2_PI;
    // Quarter turns to take off: q = round(x · 2/π), then r = x − q·π/2 in two
    // parts (Cody–Waite) so the subtraction stays exact for |q| ≤ 4.
    let q = (x * FRAC_2_PI).round_ties_even();
    const PI_2_HI: f32 = 1.570_312_5; // few mantissa bits: q·PI_2_HI is exact
    const PI_2_LO: f32 = 4.838_268e-4; // π/2 − PI_2_HI
    let r = (x - q * PI_2_HI) - q * PI_2_LO;
    let r2 = r * r;
    // Taylor series of sin and cos around 0 (coefficients ±1/n!), Horner form.
    let sin_r = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0 + r2 * (-1.0 / 39_916_800.0))))));
    let cos_r = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0 + r2 * (-1.0 / 3_628_800.0 + r2 / 479_001_600.0)))));
    // Quadrant k = q mod 4 rotates (sin, cos) by k quarter turns. Float
    // arithmetic and plain selects throughout, so that the loop vectorizes.
    let k = q - 4.0 * (q * 0.25).floor();
    let odd = k == 1.0 || k == 3.0;
    let s0 = if odd { cos_r } else { sin_r };
    let c0 = if odd { sin_r } else { cos_r };
    let s = if k >= 2.0 { -s0 } else { s0 };
    let c = if k == 1.0 || k == 2.0 { -c0 } else { c0 };
    (s, c)
}

impl Mask {
    #[inline(always)]
    pub fn splat(b: bool) -> Mask {
        Mask([lane_bits(b); LANES])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> bool) -> Mask {
        let mut r = [0; LANES];
        for i in 0..LANES {
            r[i] = lane_bits(f(i));
        }
        Mask(r)
    }

    /// Lane `i` (`i < LANES`).
    #[inline(always)]
    pub fn get(&self, i: usize) -> bool {
        self.0[i] != 0
    }

    /// Lane `i` (`i < LANES`) as bits: all ones for true, zeros for false,
    /// for blends of integer lanes without branches.
    #[inline(always)]
    pub fn bits(&self, i: usize) -> u32 {
        self.0[i]
    }

    /// [`bits`](Self::bits) widened to 64 bits.
    #[inline(always)]
    pub fn bits64(&self, i: usize) -> u64 {
        self.0[i] as i32 as i64 as u64
    }

    /// Sets lane `i` (`i < LANES`) to `b`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, b: bool) {
        self.0[i] = lane_bits(b);
    }

    /// The lanes that are set, in order.
    #[inline(always)]
    pub fn lanes(self) -> impl Iterator<Item = usize> {
        (0..LANES).filter(move |&i| self.get(i))
    }

    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().fold(0, |a, &b| a | b) != 0
    }

    /// `a` where the mask is set, else `b` (bit for bit: a lane's bits are
    /// taken whole from one side).
    #[inline(always)]
    pub fn select(self, a: F32s, b: F32s) -> F32s {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            let m = self.0[i];
            r[i] = f32::from_bits((a.0[i].to_bits() & m) | (b.0[i].to_bits() & !m));
        }
        F32s(r)
    }

    /// [`select`](Self::select) of three-vectors.
    #[inline(always)]
    pub fn select3(self, a: V3s, b: V3s) -> V3s {
        V3s {
            x: self.select(a.x, b.x),
            y: self.select(a.y, b.y),
            z: self.select(a.z, b.z),
        }
    }
}

impl BitAnd for Mask {
    type Output = Mask;
    #[inline(always)]
    fn bitand(self, b: Mask) -> Mask {
        let mut r = [0; LANES];
        for i in 0..LANES {
            r[i] = self.0[i] & b.0[i];
        }
        Mask(r)
    }
}

impl BitOr for Mask {
    type Output = Mask;
    #[inline(always)]
    fn bitor(self, b: Mask) -> Mask {
        let mut r = [0; LANES];
        for i in 0..LANES {
            r[i] = self.0[i] | b.0[i];
        }
        Mask(r)
    }
}

impl Not for Mask {
    type Output = Mask;
    #[inline(always)]
    fn not(self) -> Mask {
        let mut r = [0; LANES];
        for i in 0..LANES {
            r[i] = !self.0[i];
        }
        Mask(r)
    }
}

impl V3s {
    #[inline(always)]
    pub fn splat(x: f32) -> V3s {
        V3s {
            x: F32s::splat(x),
            y: F32s::splat(x),
            z: F32s::splat(x),
        }
    }

    /// `v` in every lane.
    #[inline(always)]
    pub fn from_vec3(v: glam::Vec3) -> V3s {
        V3s {
            x: F32s::splat(v.x),
            y: F32s::splat(v.y),
            z: F32s::splat(v.z),
        }
    }

    /// Lane `i` as a scalar vector.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> glam::Vec3 {
        glam::Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Sets lane `i` to `v`.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, v: glam::Vec3) {
        self.x.0[i] = v.x;
        self.y.0[i] = v.y;
        self.z.0[i] = v.z;
    }

    #[inline(always)]
    pub fn dot(self, b: V3s) -> F32s {
        self.x * b.x + self.y * b.y + self.z * b.z
    }

    #[inline(always)]
    pub fn cross(self, b: V3s) -> V3s {
        V3s {
            x: self.y * b.z - b.y * self.z,
            y: self.z * b.x - b.z * self.x,
            z: self.x * b.y - b.x * self.y,
        }
    }

    #[inline(always)]
    pub fn length_squared(self) -> F32s {
        self.dot(self)
    }

    #[inline(always)]
    pub fn scale(self, s: F32s) -> V3s {
        V3s {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// Component-wise product.
    #[inline(always)]
    pub fn mul_elem(self, b: V3s) -> V3s {
        V3s {
            x: self.x * b.x,
            y: self.y * b.y,
            z: self.z * b.z,
        }
    }

    #[inline(always)]
    pub fn max(self, b: V3s) -> V3s {
        V3s {
            x: self.x.max(b.x),
            y: self.y.max(b.y),
            z: self.z.max(b.z),
        }
    }

    /// Lanes whose three components are all finite.
    #[inline(always)]
    pub fn is_finite(self) -> Mask {
        self.x.is_finite() & self.y.is_finite() & self.z.is_finite()
    }
}

impl Add for V3s {
    type Output = V3s;
    #[inline(always)]
    fn add(self, b: V3s) -> V3s {
        V3s {
            x: self.x + b.x,
            y: self.y + b.y,
            z: self.z + b.z,
        }
    }
}

impl Sub for V3s {
    type Output = V3s;
    #[inline(always)]
    fn sub(self, b: V3s) -> V3s {
        V3s {
            x: self.x - b.x,
            y: self.y - b.y,
            z: self.z - b.z,
        }
    }
}

impl Neg for V3s {
    type Output = V3s;
    #[inline(always)]
    fn neg(self) -> V3s {
        V3s {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Masks hold what was set and compared, select takes each lane's bits
    /// whole (NaN payloads, signed zeros), and the logic is lane-wise.
    #[test]
    fn masks_select_whole_lanes_and_combine_lane_wise() {
        let a = F32s(std::array::from_fn(|i| match i % 4 {
            0 => f32::from_bits(0x7fc0_1234),
            1 => -0.0,
            2 => i as f32,
            _ => f32::NEG_INFINITY,
        }));
        let b = F32s(std::array::from_fn(|i| -(i as f32) - 0.5));
        let m = Mask::from_fn(|i| i % 3 == 0);
        let picked = m.select(a, b);
        for i in 0..LANES {
            assert_eq!(m.get(i), i % 3 == 0);
            let want = if i % 3 == 0 { a.0[i] } else { b.0[i] };
            assert_eq!(picked.0[i].to_bits(), want.to_bits(), "lane {i}");
        }
        let n = Mask::from_fn(|i| i % 2 == 0);
        for i in 0..LANES {
            assert_eq!((m & n).get(i), m.get(i) && n.get(i));
            assert_eq!((m | n).get(i), m.get(i) || n.get(i));
            assert_eq!((!m).get(i), !m.get(i));
        }
        assert_eq!(m.lanes().collect::<Vec<_>>(), vec![0, 3, 6, 9, 12, 15]);
        assert!(m.any() && !Mask::splat(false).any() && Mask::splat(true).any());
        let mut one = Mask::splat(false);
        one.set(LANES - 1, true);
        assert!(one.any() && one.get(LANES - 1) && !one.get(0));
        let lt = b.lt(F32s::splat(-3.0));
        assert_eq!(lt.lanes().next(), Some(3));
        assert!(!a.is_finite().get(0) && a.is_finite().get(1) && !a.is_finite().get(3));
    }

    #[test]
    fn sin_cos_matches_libm_over_two_turns() {
        let mut worst = 0.0f32;
        let n = 200_000;
        for chunk in 0..n / LANES {
            let mut x = [0.0; LANES];
            for (i, v) in x.iter_mut().enumerate() {
                let k = chunk * LANES + i;
                *v = 2.0 * std::f32::consts::PI * (2.0 * k as f32 / n as f32 - 1.0);
            }
            let (s, c) = F32s(x).sin_cos();
            for i in 0..LANES {
                let (es, ec) = x[i].sin_cos();
                worst = worst.max((s.0[i] - es).abs()).max((c.0[i] - ec).abs());
            }
        }
        // A few ulp of 1: the reduction and the Horner sums round, libm rounds.
        assert!(worst < 3e-7, "worst absolute error {worst}");
    }

    #[test]
    fn lane_ops_are_the_scalar_ops_per_lane() {
        let a = F32s(std::array::from_fn(|i| i as f32 - 7.5));
        let b = F32s(std::array::from_fn(|i| 0.25 * i as f32 + 1.0));
        let m = a.gt(F32s::splat(0.0));
        let s = m.select(a * b, a / b);
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            assert_eq!(s.0[i], if x > 0.0 { x * y } else { x / y });
        }
        let v = V3s {
            x: a,
            y: b,
            z: a - b,
        };
        let w = v.cross(V3s::splat(1.0));
        for i in 0..LANES {
            assert_eq!(w.lane(i), v.lane(i).cross(glam::Vec3::ONE));
            assert_eq!(v.dot(v).0[i], v.lane(i).dot(v.lane(i)));
        }
    }
}
