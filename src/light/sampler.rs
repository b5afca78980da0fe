//! Picks one light per shading point proportionally to its power.

use crate::math::AliasTable;
use crate::math::lanes::{F32s, LANES};

/// A power-proportional discrete distribution over a scene's lights.
/// Lights with zero or non-finite power are never picked unless every light
/// has zero power, in which case the pick is uniform.
#[derive(Clone, Debug)]
pub struct LightSampler {
    table: AliasTable,
}

impl LightSampler {
    /// `None` for an empty light list.
    pub fn new(powers: &[f32]) -> Option<Self> {
        if powers.is_empty() {
            return None;
        }
        Some(LightSampler {
            table: AliasTable::new(powers),
        })
    }

    /// `(light, pmf)` for `u` in [0, 1).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32) {
        self.table.sample(u)
    }

    /// [`sample`](Self::sample) for each of 16 lanes: `(lights, pmfs)`.
    #[inline(always)]
    pub fn sample_lanes(&self, u: F32s) -> ([u32; LANES], F32s) {
        self.table.sample_lanes(u)
    }

    /// Probability of picking `light`.
    #[inline]
    pub fn pmf(&self, light: usize) -> f32 {
        if light < self.table.len() {
            self.table.pmf(light)
        } else {
            0.0
        }
    }

    pub fn len(&self) -> usize {
        self.table.len()
    }

    pub fn is_empty(&self) -> bool {
        self.table.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pmf_sums_to_one_and_follows_power() {
        let s = LightSampler::new(&[1.0, 0.0, 3.0, f32::NAN]).unwrap();
        let sum: f32 = (0..4).map(|i| s.pmf(i)).sum();
        assert!((sum - 1.0).abs() < 1e-6);
        assert!((s.pmf(2) - 0.75).abs() < 1e-6 && s.pmf(1) == 0.0 && s.pmf(3) == 0.0);
        assert_eq!(s.pmf(7), 0.0);
        let z = LightSampler::new(&[0.0, 0.0]).unwrap();
        assert!((z.pmf(0) - 0.5).abs() < 1e-6);
        assert!(LightSampler::new(&[]).is_none());
    }
}
