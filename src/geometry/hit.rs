//! The hit record every traversal backend returns.

/// The smallest useful hit record.
///
/// Barycentrics follow Embree: the hit point on triangle `(p0, p1, p2)` is
/// `(1 − u − v)·p0 + u·p1 + v·p2`. For spheres `u = v = 0` (shading recomputes
/// everything from the hit point). `object` indexes the instance list the
/// accelerator was built from (one instance per scene object), `prim` the
/// triangle within that object's shape (0 for a sphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    pub object: u32,
    pub prim: u32,
}
