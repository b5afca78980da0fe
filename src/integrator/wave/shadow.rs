//! The shadow rays of one step of a wave, tested as one batch.

use super::WAVE;
use super::ray_groups::RayGroups;
use crate::geometry::Ray;
use crate::integrator::path::PathState;
use crate::integrator::{RenderContext, RenderStats};
use glam::Vec3;

/// The shadow rays of one step and what each adds to its path if unoccluded.
pub(super) struct ShadowQueue {
    rays: RayGroups,
    path: [u8; WAVE],
    contribution: [Vec3; WAVE],
    len: usize,
}

impl Default for ShadowQueue {
    fn default() -> Self {
        ShadowQueue {
            rays: RayGroups::default(),
            path: [0; WAVE],
            contribution: [Vec3::ZERO; WAVE],
            len: 0,
        }
    }
}

impl ShadowQueue {
    pub(super) fn clear(&mut self) {
        self.len = 0;
    }

    /// Queues `ray` for path `path` (one per path and step, so never more than [`WAVE`]).
    pub(super) fn push(&mut self, path: usize, ray: Ray, contribution: Vec3) {
        if self.len < WAVE {
            self.rays.set(self.len, &ray);
            self.path[self.len] = path as u8;
            self.contribution[self.len] = contribution;
            self.len += 1;
        }
    }

    /// Tests all queued rays as one batch and adds the unoccluded contributions.
    pub(super) fn resolve(
        &self,
        ctx: &RenderContext<'_>,
        paths: &mut [PathState; WAVE],
        stats: &mut RenderStats,
    ) {
        if self.len == 0 {
            return;
        }
        let mut blocked = [false; WAVE];
        stats.rays += self.len as u64;
        ctx.accel
            .occluded_lanes(&self.rays.lanes(), self.len, &mut blocked[..self.len]);
        for k in 0..self.len {
            if !blocked[k] {
                paths[self.path[k] as usize].l += self.contribution[k];
            }
        }
    }
}
