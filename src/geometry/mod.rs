//! Geometry as the accelerators and the shading code see it: rays, shapes in
//! object space, and instances that place a shape in the world.

pub mod hit;
pub mod interaction;

pub use hit::Hit;
pub use interaction::SurfaceInteraction;

use glam::{Affine3A, Vec2, Vec3};

/// A ray `origin + t·dir` for `t` in `[t_min, t_max]`. `dir` need not be unit
/// length; `t` is measured in multiples of `dir`. `time` in [0, 1] is the shutter
/// time used by motion blur.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub t_min: f32,
    pub t_max: f32,
    pub time: f32,
}

impl Ray {
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray {
            origin,
            dir,
            t_min: 0.0,
            t_max: f32::INFINITY,
            time: 0.0,
        }
    }

    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// An indexed triangle mesh in object space. Invariants (checked by the scene
/// loader before anything is built): every index is `< positions.len()`, all
/// coordinates are finite, `normals` and `uvs` are either empty or one per vertex.
#[derive(Clone, Debug, Default)]
pub struct TriangleMesh {
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    /// Per-vertex shading normals; non-empty means smooth shading.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates; may be empty.
    pub uvs: Vec<Vec2>,
}

impl TriangleMesh {
    /// Area-weighted vertex normals (the course's smooth shading: each vertex gets
    /// the average of the normals of the triangles sharing it).
    pub fn compute_vertex_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for tri in &self.indices {
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a); // length = 2 × area: area weighting
            for &i in tri {
                acc[i as usize] += n;
            }
        }
        self.normals = acc
            .into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3::Z))
            .collect();
    }

    /// The three corner positions of triangle `prim`.
    #[inline]
    pub fn triangle(&self, prim: usize) -> [Vec3; 3] {
        self.indices[prim].map(|i| self.positions[i as usize])
    }

    /// The vertex indices and corner positions of the triangle a hit with
    /// primitive `prim` names, never panicking: `prim` is clamped into range
    /// and a missing vertex reads as the origin. `None` for a mesh without
    /// triangles. (Accelerators only report valid primitives; the clamping is
    /// for hand-made hits.)
    #[inline]
    pub fn hit_triangle(&self, prim: u32) -> Option<([usize; 3], [Vec3; 3])> {
        let prim = (prim as usize).min(self.indices.len().saturating_sub(1));
        let idx = self.indices.get(prim)?.map(|i| i as usize);
        let corner = |i: usize| self.positions.get(i).copied().unwrap_or(Vec3::ZERO);
        Some((idx, idx.map(corner)))
    }
}

/// The winding normal `(p1 − p0) × (p2 − p0)` of a triangle, not normalised;
/// `+z` for a degenerate (zero-area or non-finite) one.
#[inline]
pub fn winding_normal([p0, p1, p2]: [Vec3; 3]) -> Vec3 {
    let n = (p1 - p0).cross(p2 - p0);
    if n.length_squared() > 0.0 && n.is_finite() {
        n
    } else {
        Vec3::Z
    }
}

/// A sphere in object space (ellipsoids are spheres under a non-uniform instance transform).
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
}

/// A shape in object space; accelerators build one prototype per shape.
#[derive(Clone, Debug)]
pub enum Shape {
    Mesh(TriangleMesh),
    Sphere(Sphere),
}

impl Shape {
    /// Number of primitives (triangles, or 1 for a sphere).
    pub fn primitive_count(&self) -> usize {
        match self {
            Shape::Mesh(m) => m.indices.len(),
            Shape::Sphere(_) => 1,
        }
    }
}

/// Places shape `shape` in the world. At shutter time `time` the object-to-world
/// transform is `translation(motion · time) · object_to_world`.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    pub shape: u32,
    pub object_to_world: Affine3A,
    /// World-space translation over the whole shutter interval (zero: static).
    pub motion: Vec3,
}

impl Instance {
    /// The object-to-world transform at shutter time `time` in [0, 1].
    #[inline]
    pub fn transform_at(&self, time: f32) -> Affine3A {
        if self.motion == Vec3::ZERO {
            self.object_to_world
        } else {
            Affine3A::from_translation(self.motion * time) * self.object_to_world
        }
    }

    pub fn is_identity(&self) -> bool {
        self.motion == Vec3::ZERO && self.object_to_world == Affine3A::IDENTITY
    }
}
