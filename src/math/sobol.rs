//! Owen-scrambled Sobol points (dimensions 0 and 1): the camera samples of a
//! pixel as pure functions of the sample index.
//!
//! Sample `i` of a pixel depends only on `(i, seed)`, never on how many samples
//! the render takes, so any range of sample indices can be rendered on its own
//! (passes, shards, resume). The first two Sobol dimensions form a
//! (0,2)-sequence: every prefix of `2^m` points (and every aligned block of
//! `2^m`) has exactly one point in each elementary interval of area `2^-m`.
//! Nested (Owen) scrambling and digital shifts keep that property.

use glam::Vec2;

/// Generator matrix of Sobol dimension 1 (primitive polynomial `x + 1`), column `k` for index bit `k`.
const SOBOL_DIM1: [u32; 32] = sobol_dim1_matrix();

const fn sobol_dim1_matrix() -> [u32; 32] {
    let mut v = [0u32; 32];
    v[0] = 1 << 31;
    let mut k = 1;
    while k < 32 {
        v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        k += 1;
    }
    v
}

/// Sobol dimension 0 (van der Corput in base 2) of index `i`, as a 32-bit binary fraction.
#[inline]
pub fn sobol0(i: u32) -> u32 {
    i.reverse_bits()
}

/// Sobol dimension 1 of index `i`, as a 32-bit binary fraction: the XOR of the
/// generator columns of `i`'s set bits, looked up a byte at a time
/// (`SOBOL_DIM1_BYTES`) since scrambled indices have all 32 bits in use.
#[inline]
pub fn sobol1(i: u32) -> u32 {
    let t = &SOBOL_DIM1_BYTES;
    t[0][(i & 0xff) as usize]
        ^ t[1][((i >> 8) & 0xff) as usize]
        ^ t[2][((i >> 16) & 0xff) as usize]
        ^ t[3][(i >> 24) as usize]
}

/// The plain definition of [`sobol1`], bit by bit (the specification it is tested against).
pub fn sobol1_bitwise(i: u32) -> u32 {
    let mut out = 0;
    let mut bits = i;
    let mut k = 0;
    while bits != 0 {
        if bits & 1 != 0 {
            out ^= SOBOL_DIM1[k];
        }
        bits >>= 1;
        k += 1;
    }
    out
}

/// `SOBOL_DIM1_BYTES[b][x]`: the XOR of the generator columns `8b..8b+8` that
/// byte value `x` selects.
const SOBOL_DIM1_BYTES: [[u32; 256]; 4] = sobol_dim1_bytes();

const fn sobol_dim1_bytes() -> [[u32; 256]; 4] {
    let mut t = [[0u32; 256]; 4];
    let mut b = 0;
    while b < 4 {
        let mut x = 0;
        while x < 256 {
            let mut out = 0;
            let mut k = 0;
            while k < 8 {
                if x & (1 << k) != 0 {
                    out ^= SOBOL_DIM1[8 * b + k];
                }
                k += 1;
            }
            t[b][x] = out;
            x += 1;
        }
        b += 1;
    }
    t
}

/// A hash-based nested uniform (Owen) scramble of a 32-bit binary fraction:
/// output bit `j` (from the top) depends only on input bits `0..=j` and the seed,
/// which is what keeps nets nets. (Laine–Karras style permutation applied to the
/// bit-reversed value, with constants of our own choosing.)
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut v = x.reverse_bits();
    v = v.wrapping_add(seed);
    v ^= v.wrapping_mul(0x6c50_b47c);
    v ^= v.wrapping_mul(0xb82f_1e52);
    v ^= v.wrapping_mul(0xc7af_e638);
    v ^= v.wrapping_mul(0x8d22_f6e6);
    v.reverse_bits()
}

/// Permutes sample indices so that the `2^m` indices of any aligned block map
/// to an aligned block of `2^m` (a nested scramble of the index: bit `j` from
/// the top depends only on the bits above it): decorrelates one scrambled sequence from another while each
/// power-of-two prefix still takes a whole aligned block of points.
#[inline]
pub fn shuffle_index(i: u32, seed: u32) -> u32 {
    owen_scramble(i, seed)
}

/// 32-bit binary fraction to `[0, 1)` (24 bits kept, so the result is never 1).
#[inline]
pub fn to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// Scrambled 2D point `i`: Owen-scrambled Sobol dimensions 0 and 1, then a
/// digital shift that moves point 0 to `(0.5, 0.5)`. Every power-of-two prefix is
/// a (0,m,2)-net; point 0 is always the centre of the unit square.
#[inline]
pub fn centred_point(i: u32, seeds: [u32; 2]) -> Vec2 {
    let shift = |s: u32| owen_scramble(0, s) ^ (1 << 31);
    let x = owen_scramble(sobol0(i), seeds[0]) ^ shift(seeds[0]);
    let y = owen_scramble(sobol1(i), seeds[1]) ^ shift(seeds[1]);
    Vec2::new(to_unit(x), to_unit(y))
}

/// Scrambled 2D point at the shuffled index of `i` (no centring): for lens positions.
#[inline]
pub fn shuffled_point(i: u32, seeds: [u32; 3]) -> Vec2 {
    let j = shuffle_index(i, seeds[2]);
    Vec2::new(
        to_unit(owen_scramble(sobol0(j), seeds[0])),
        to_unit(owen_scramble(sobol1(j), seeds[1])),
    )
}

/// Scrambled 1D point (van der Corput) at the shuffled index of `i`: for shutter times.
#[inline]
pub fn shuffled_1d(i: u32, seeds: [u32; 2]) -> f32 {
    to_unit(owen_scramble(sobol0(shuffle_index(i, seeds[1])), seeds[0]))
}

#[cfg(test)]
mod tests {

    #[test]
    fn table_sobol1_equals_the_bitwise_definition() {
        let mut x = 0x1234_5678u32;
        for i in (0..4096).chain([u32::MAX, 1 << 31, 0x8000_0001]) {
            assert_eq!(sobol1(i), sobol1_bitwise(i), "{i}");
            x = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
            assert_eq!(sobol1(x), sobol1_bitwise(x), "{x}");
        }
    }

    use super::*;

    /// True when the first `2^m` points put one point in every elementary
    /// interval `2^-a × 2^-(m-a)` for every `a` in `0..=m`.
    fn is_net(points: &[Vec2], m: u32) -> bool {
        (0..=m).all(|a| {
            let (nx, ny) = (1u32 << a, 1u32 << (m - a));
            let mut seen = vec![false; (nx * ny) as usize];
            points.iter().all(|p| {
                let cell = (p.y * ny as f32) as u32 * nx + (p.x * nx as f32) as u32;
                !std::mem::replace(&mut seen[cell as usize], true)
            })
        })
    }

    #[test]
    fn unscrambled_dimensions_match_the_sobol_sequence() {
        let dim1: Vec<u32> = (0..8).map(|i| sobol1(i) >> 29).collect();
        // 0, 1/2, 3/4, 1/4, 5/8, 1/8, 3/8, 7/8 in eighths.
        assert_eq!(dim1, [0, 4, 6, 2, 5, 1, 3, 7]);
        assert_eq!(sobol0(1), 1 << 31);
    }

    #[test]
    fn every_power_of_two_prefix_is_a_net_and_point_zero_is_the_centre() {
        for seed in 0..20u32 {
            let seeds = [seed.wrapping_mul(0x9e37_79b9), seed ^ 0x1234_5678];
            let pts: Vec<Vec2> = (0..256).map(|i| centred_point(i, seeds)).collect();
            assert_eq!(pts[0], Vec2::splat(0.5));
            for m in 0..=8 {
                assert!(is_net(&pts[..1 << m], m), "seed {seed}, 2^{m} points");
            }
            // Blocks after the first are nets too.
            assert!(is_net(&pts[64..128], 6));
            let lens: Vec<Vec2> = (0..64).map(|i| shuffled_point(i, [seed, 7, 9])).collect();
            assert!(is_net(&lens, 6));
        }
    }

    #[test]
    fn scrambles_depend_on_the_seed() {
        let a: Vec<Vec2> = (1..16).map(|i| centred_point(i, [1, 2])).collect();
        let b: Vec<Vec2> = (1..16).map(|i| centred_point(i, [3, 4])).collect();
        assert_ne!(a, b);
        let mut idx: Vec<u32> = (0..64).map(|i| shuffle_index(i, 99)).collect();
        assert_ne!(idx, (0..64).collect::<Vec<_>>());
        idx.sort_unstable();
        let base = idx[0];
        assert_eq!(base % 64, 0, "an aligned block");
        assert_eq!(idx, (base..base + 64).collect::<Vec<_>>());
    }
}
