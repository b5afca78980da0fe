//! A step's rays side by side, as the accelerator's packets read them.

use super::WAVE;
use crate::accel::RayLanes;
use crate::geometry::Ray;
use crate::math::lanes::{F32s, LANES, V3s};

/// The lane groups of a wave's worth of rays.
const GROUPS: usize = WAVE / LANES;
const _: () = assert!(WAVE.is_multiple_of(LANES));

/// Up to [`WAVE`] rays in structure-of-arrays form, [`LANES`] to a group
/// ([`RayLanes`]): a packet of them is loaded with vector copies
/// ([`Accel::intersect_lanes`](crate::accel::Accel::intersect_lanes)), where
/// rays kept as [`Ray`]s are moved into it one field of one lane at a time
/// (measured on the bench box: 1.8 % fewer instructions in all, the calls
/// into Embree 7.6–8.4 % of the time before and 4.0–4.3 % after).
pub(super) struct RayGroups([RayGroup; GROUPS]);

/// [`LANES`] rays side by side.
#[derive(Clone, Copy)]
struct RayGroup {
    origin: V3s,
    dir: V3s,
    t_min: F32s,
    t_max: F32s,
    time: F32s,
}

impl Default for RayGroups {
    fn default() -> Self {
        let zero = F32s::splat(0.0);
        RayGroups(
            [RayGroup {
                origin: V3s::splat(0.0),
                dir: V3s::splat(0.0),
                t_min: zero,
                t_max: zero,
                time: zero,
            }; GROUPS],
        )
    }
}

impl RayGroups {
    /// Makes ray `k` (`< WAVE`) `ray`.
    #[inline(always)]
    pub(super) fn set(&mut self, k: usize, ray: &Ray) {
        let (group, lane) = (&mut self.0[k / LANES], k % LANES);
        group.origin.set_lane(lane, ray.origin);
        group.dir.set_lane(lane, ray.dir);
        group.t_min.0[lane] = ray.t_min;
        group.t_max.0[lane] = ray.t_max;
        group.time.0[lane] = ray.time;
    }

    /// Every group, as the accelerator takes them (a call on rays `0..n`
    /// reads the first `n.div_ceil(LANES)`).
    pub(super) fn lanes(&self) -> [RayLanes<'_>; GROUPS] {
        std::array::from_fn(|g| {
            let r = &self.0[g];
            RayLanes {
                origin: &r.origin,
                dir: &r.dir,
                t_min: &r.t_min,
                t_max: &r.t_max,
                time: &r.time,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn rays_come_back_as_they_were_set() {
        let mut groups = RayGroups::default();
        let ray = |k: usize| {
            let mut r = Ray::new(
                Vec3::new(k as f32, 1.0, -2.0),
                Vec3::new(0.5, k as f32, 3.0),
            );
            r.t_min = k as f32 * 0.25;
            r.t_max = 100.0 + k as f32;
            r.time = 1.0 / (k + 1) as f32;
            r
        };
        for k in 0..WAVE {
            groups.set(k, &ray(k));
        }
        let lanes = groups.lanes();
        for k in 0..WAVE {
            let got = lanes[k / LANES].ray(k % LANES);
            let want = ray(k);
            assert_eq!(
                (got.origin, got.dir, got.t_min, got.t_max, got.time),
                (want.origin, want.dir, want.t_min, want.t_max, want.time),
                "ray {k}"
            );
        }
    }
}
