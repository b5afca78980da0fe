//! Mesh lights (`LightMesh`, or any mesh object with `Radiance`): the emitter's
//! triangles in world space, picked proportionally to area with an alias table.

use super::{LightSample, LightSource, ShapeSample, area_to_solid_angle};
use crate::geometry::TriangleMesh;
use crate::math::lanes::{F32s, LANES, Mask, V3s};
use crate::math::{AliasTable, PI, luminance, warp};
use glam::{Affine3A, Vec2, Vec3};

/// Mesh lights of at most this many triangles are read lane-wise by one
/// select per triangle ([`MeshLight::triangle_lanes`]). The bound is an
/// estimate, not a measured crossover: with 16 lanes one triangle's selects
/// take about as many instructions as reading two lanes one by one.
pub const FEW_TRIANGLES: usize = 8;

/// A triangle-mesh emitter in world space.
///
/// Emission is one-sided by default: each triangle emits on the side of its
/// winding normal `(p1 − p0) × (p2 − p0)` (world space, after the transform).
/// The official 2019 references cannot tell one- from two-sided emission (their
/// light meshes face into the room or are closed boxes), and one-sided sampling
/// never spends shadow rays on faces that cannot light the point.
#[derive(Clone, Debug)]
pub struct MeshLight {
    /// World-space triangles with non-zero area.
    tris: Vec<[Vec3; 3]>,
    /// Unit winding normals, one per triangle.
    normals: Vec<Vec3>,
    table: AliasTable,
    /// Total world-space area.
    pub area: f32,
    pub radiance: Vec3,
    pub two_sided: bool,
}

impl MeshLight {
    /// Transforms `mesh` by `to_world`; `None` when no triangle has positive area.
    pub fn new(
        mesh: &TriangleMesh,
        to_world: &Affine3A,
        radiance: Vec3,
        two_sided: bool,
    ) -> Option<Self> {
        let mut tris = Vec::with_capacity(mesh.indices.len());
        let mut normals = Vec::with_capacity(mesh.indices.len());
        let mut areas = Vec::with_capacity(mesh.indices.len());
        for idx in &mesh.indices {
            let Some(corners) = idx
                .iter()
                .map(|&i| mesh.positions.get(i as usize).copied())
                .collect::<Option<Vec<Vec3>>>()
            else {
                continue;
            };
            let t = [
                to_world.transform_point3(corners[0]),
                to_world.transform_point3(corners[1]),
                to_world.transform_point3(corners[2]),
            ];
            let c = (t[1] - t[0]).cross(t[2] - t[0]);
            let a2 = c.length();
            if !(a2 > 0.0) || !a2.is_finite() {
                continue;
            }
            tris.push(t);
            normals.push(c / a2);
            areas.push(0.5 * a2);
        }
        if tris.is_empty() {
            return None;
        }
        let area = areas.iter().map(|&a| a as f64).sum::<f64>() as f32;
        Some(MeshLight {
            table: AliasTable::new(&areas),
            tris,
            normals,
            area,
            radiance,
            two_sided,
        })
    }

    /// Number of (non-degenerate) triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// World-space triangle `i` and its unit winding normal.
    pub fn triangle(&self, i: usize) -> ([Vec3; 3], Vec3) {
        (self.tris[i], self.normals[i])
    }

    /// The triangles `tri` of the lanes `these` into `corners` and `normals`
    /// (the other lanes are left as they are): [`triangle`](Self::triangle)
    /// lane-wise. An index past the last triangle reads the last one (picks
    /// never are). A light of at most [`FEW_TRIANGLES`] triangles (a quad is
    /// two) is read as one select over all lanes per triangle: lane-by-lane
    /// reads of the bench box's quad light took 11 % of the path kernel's
    /// time. A larger light is read lane by lane. Both copy the same numbers.
    #[inline(always)]
    pub fn triangle_lanes(
        &self,
        tri: &[u32; LANES],
        these: Mask,
        corners: &mut [V3s; 3],
        normals: &mut V3s,
    ) {
        let n = self.tris.len().min(self.normals.len());
        let (Some(last), tris, ns) = (n.checked_sub(1), &self.tris[..n], &self.normals[..n]) else {
            return;
        };
        let clamped: [u32; LANES] = std::array::from_fn(|k| tri[k].min(last as u32));
        if n <= FEW_TRIANGLES {
            for (j, (t, m)) in tris.iter().zip(ns).enumerate() {
                let on = these & Mask::from_fn(|k| clamped[k] == j as u32);
                for (q, p) in corners.iter_mut().zip(t) {
                    *q = on.select3(V3s::from_vec3(*p), *q);
                }
                *normals = on.select3(V3s::from_vec3(*m), *normals);
            }
            return;
        }
        // Lane by lane, as selects rather than per-lane branches and stores.
        for (k, &t) in clamped.iter().enumerate() {
            let t = t as usize;
            let on = these.get(k);
            for (q, p) in corners.iter_mut().zip(&tris[t]) {
                q.x.0[k] = if on { p.x } else { q.x.0[k] };
                q.y.0[k] = if on { p.y } else { q.y.0[k] };
                q.z.0[k] = if on { p.z } else { q.z.0[k] };
            }
            let m = ns[t];
            normals.x.0[k] = if on { m.x } else { normals.x.0[k] };
            normals.y.0[k] = if on { m.y } else { normals.y.0[k] };
            normals.z.0[k] = if on { m.z } else { normals.z.0[k] };
        }
    }

    /// The triangle [`sample`](Self::sample) picks with `u` (∝ area), and `u`
    /// remapped to [0, 1) for reuse in the point.
    #[inline]
    pub fn pick_triangle(&self, u: f32) -> (usize, f32) {
        let (i, _pmf, ux) = self.table.sample_remapped(u);
        (i, ux)
    }

    /// [`pick_triangle`](Self::pick_triangle) for each of 16 lanes.
    #[inline(always)]
    pub fn pick_triangle_lanes(&self, u: F32s) -> ([u32; LANES], F32s) {
        self.table.sample_remapped_lanes(u)
    }

    /// Picks a triangle ∝ area with `u.x` (reused for the point), a uniform point in
    /// it: area pdf `1 / area` over the whole mesh, converted to solid angle at `p`.
    /// The returned normal is the triangle's winding normal.
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<ShapeSample> {
        let (i, ux) = self.pick_triangle(u.x);
        let b = warp::uniform_triangle(Vec2::new(ux, u.y));
        let [p0, p1, p2] = self.tris[i];
        let pl = (1.0 - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
        ShapeSample::from_area(p, pl, self.normals[i], 1.0 / self.area)
    }
}

impl LightSource for MeshLight {
    /// [`MeshLight::sample`]; `None` for a point whose emitting side faces
    /// away from `p` (one-sided lights).
    fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        let s = self.sample(p, u)?;
        if !self.two_sided && s.n.dot(s.wi) >= 0.0 {
            return None;
        }
        Some(LightSample::on_surface(s, self.radiance))
    }

    /// Solid-angle pdf of `sample` producing the direction towards `p_light`.
    fn pdf_li(&self, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32 {
        area_to_solid_angle(1.0 / self.area, p_ref, p_light, n_light)
    }

    /// `radiance` on the emitting side(s), zero on the back of a one-sided light.
    fn le(&self, _dir: Vec3, front_face: bool) -> Vec3 {
        if self.two_sided || front_face {
            self.radiance
        } else {
            Vec3::ZERO
        }
    }

    /// Flux: `π · area · L` per emitting side.
    fn power(&self, _scene_radius: f32) -> f32 {
        let sides = if self.two_sided { 2.0 } else { 1.0 };
        sides * PI * self.area * luminance(self.radiance)
    }

    fn is_delta(&self) -> bool {
        false
    }

    fn can_be_hit(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rng;

    /// A fan of `n` triangles of different sizes around the origin.
    fn fan(n: u32) -> MeshLight {
        let mut mesh = TriangleMesh {
            positions: vec![Vec3::ZERO],
            ..Default::default()
        };
        for k in 0..=n {
            let a = k as f32 * 0.3;
            mesh.positions
                .push(Vec3::new(a.cos(), a.sin(), 0.1 * a) * (1.0 + a));
        }
        mesh.indices = (1..=n).map(|k| [0, k, k + 1]).collect();
        MeshLight::new(&mesh, &Affine3A::IDENTITY, Vec3::ONE, false).unwrap()
    }

    #[test]
    fn triangle_lanes_read_each_lanes_triangle_and_keep_the_others() {
        let mut rng = Rng::new(7, 0);
        for n in [1, 2, FEW_TRIANGLES as u32, FEW_TRIANGLES as u32 + 1, 40] {
            let light = fan(n);
            assert_eq!(light.triangle_count(), n as usize);
            for _ in 0..50 {
                // Indices past the last triangle included (they read the last).
                let tri: [u32; LANES] =
                    std::array::from_fn(|_| (rng.next_f32() * (n + 3) as f32) as u32);
                let these = Mask::from_fn(|_| rng.next_f32() < 0.7);
                let stale = V3s::splat(-7.0);
                let (mut q, mut qn) = ([stale; 3], stale);
                light.triangle_lanes(&tri, these, &mut q, &mut qn);
                for (k, &t) in tri.iter().enumerate() {
                    let (c, m) = if these.get(k) {
                        light.triangle((t as usize).min(n as usize - 1))
                    } else {
                        ([stale.lane(k); 3], stale.lane(k))
                    };
                    for (q, c) in q.iter().zip(c) {
                        assert_eq!(
                            q.lane(k).to_array().map(f32::to_bits),
                            c.to_array().map(f32::to_bits)
                        );
                    }
                    assert_eq!(qn.lane(k), m, "{n} triangles, lane {k}");
                }
            }
        }
    }
}
