//! PCG32 (O'Neill): small, fast, and splittable into independent streams, so that
//! every pixel gets its own deterministic sequence whatever the thread count.

/// A PCG32 generator. Same seed and stream give the same sequence on every machine.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

impl Rng {
    const MULT: u64 = 6364136223846793005;

    /// A generator for `stream` (any u64; distinct streams are independent) seeded with `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Rng {
            state: 0,
            inc: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    /// A stream for pixel `(x, y)` of an image, derived from a user seed.
    pub fn for_pixel(seed: u64, x: u32, y: u32, width: u32) -> Self {
        let index = y as u64 * width as u64 + x as u64;
        Rng::new(seed ^ 0x9E37_79B9_7F4A_7C15, splitmix64(index))
    }

    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(Self::MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1): 24 random bits, so the result is never 1.0.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    /// Two uniform numbers in [0, 1)².
    #[inline]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        let x = self.next_f32();
        glam::Vec2::new(x, self.next_f32())
    }
}

impl Rng {
    /// The generator's `(state, increment)`, for [`RngLanes`].
    pub fn to_parts(&self) -> (u64, u64) {
        (self.state, self.inc)
    }

    /// The generator [`to_parts`](Self::to_parts) gave.
    pub fn from_parts(state: u64, inc: u64) -> Self {
        Rng { state, inc }
    }
}

/// [`LANES`](crate::math::lanes::LANES) independent [`Rng`]s side by side:
/// lane `i` draws exactly the sequence its own `Rng` would, and only the lanes
/// a mask selects advance, so a lane's stream does not depend on its neighbours.
#[derive(Clone, Copy, Debug)]
pub struct RngLanes {
    pub state: [u64; crate::math::lanes::LANES],
    pub inc: [u64; crate::math::lanes::LANES],
}

impl RngLanes {
    /// [`Rng::next_f32`] in the lanes `mask` selects (others return 0 and do not advance).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // the indexed form vectorizes
    pub fn next_f32(&mut self, mask: crate::math::lanes::Mask) -> crate::math::lanes::F32s {
        use crate::math::lanes::{F32s, LANES};
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            let old = self.state[i];
            let next = old.wrapping_mul(Rng::MULT).wrapping_add(self.inc[i]);
            let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
            let bits = xorshifted.rotate_right((old >> 59) as u32);
            // Lanes kept by bit masks, not `if`: LLVM turns a select between
            // the new and the stored state into a masked store, which the
            // next draw's load of the state cannot take its value from (a
            // store-forwarding stall of every draw after the first: 12 % of
            // the path kernel's time on an AVX2 CPU).
            let advance = mask.bits64(i);
            self.state[i] = (next & advance) | (old & !advance);
            let x = (bits >> 8) as f32 * (1.0 / (1u32 << 24) as f32);
            r[i] = f32::from_bits(x.to_bits() & mask.bits(i));
        }
        F32s(r)
    }
}

/// SplitMix64 finaliser: decorrelates consecutive integers.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproducible_and_in_range() {
        let mut a = Rng::new(7, 3);
        let mut b = Rng::new(7, 3);
        let mut c = Rng::new(7, 4);
        let mut differ = false;
        for _ in 0..1000 {
            let x = a.next_f32();
            assert_eq!(x, b.next_f32());
            assert!((0.0..1.0).contains(&x));
            differ |= x != c.next_f32();
        }
        assert!(differ);
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn lanes_draw_each_streams_own_sequence() {
        use crate::math::lanes::{LANES, Mask};
        let mut scalar: Vec<Rng> = (0..LANES as u64).map(|i| Rng::new(9, i)).collect();
        let mut lanes = RngLanes {
            state: std::array::from_fn(|i| scalar[i].to_parts().0),
            inc: std::array::from_fn(|i| scalar[i].to_parts().1),
        };
        for round in 0..50 {
            let mask = Mask::from_fn(|i| (i + round) % 3 != 0);
            let got = lanes.next_f32(mask);
            for i in 0..LANES {
                if mask.get(i) {
                    assert_eq!(got.0[i], scalar[i].next_f32());
                } else {
                    assert_eq!(got.0[i].to_bits(), 0, "lanes left out return 0");
                }
            }
        }
        for i in 0..LANES {
            assert_eq!(
                Rng::from_parts(lanes.state[i], lanes.inc[i]).next_u32(),
                scalar[i].next_u32()
            );
        }
    }

    #[test]
    fn mean_is_one_half() {
        let mut r = Rng::new(1, 1);
        let n = 100_000;
        let mean: f64 = (0..n).map(|_| r.next_f32() as f64).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
    }
}
