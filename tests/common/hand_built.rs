//! Scenes built by hand in tests (no loader): an empty scene and the two
//! pieces most of them add.

use ember::geometry::{Instance, Shape, TriangleMesh};
use ember::material::Material;
use ember::scene::{Object, Scene};
use glam::{Affine3A, Vec3};

/// A scene with nothing in it: black background, no ambient light, shadow
/// epsilon 1e-4, `source` as its file name and `depth` as MaxRecursionDepth.
pub fn empty_scene(source: &str, depth: u32) -> Scene {
    Scene {
        source: source.into(),
        background: Vec3::ZERO,
        background_texture: None,
        max_recursion_depth: depth,
        shadow_ray_epsilon: 1e-4,
        intersection_test_epsilon: 1e-6,
        backface_culling: false,
        cameras: vec![],
        ambient_light: Vec3::ZERO,
        lights: vec![],
        materials: vec![],
        textures: vec![],
        shapes: vec![],
        objects: vec![],
    }
}

/// Adds `shape` placed by `m` with a material of its own (and `emission`, if any).
pub fn add(s: &mut Scene, shape: Shape, m: Affine3A, material: Material, emission: Option<Vec3>) {
    s.shapes.push(shape);
    s.materials.push(material);
    let i = s.objects.len();
    s.objects.push(Object {
        name: format!("Object {i}"),
        instance: Instance {
            shape: (s.shapes.len() - 1) as u32,
            object_to_world: m,
            motion: Vec3::ZERO,
        },
        material: (s.materials.len() - 1) as u32,
        textures: vec![],
        emission,
        flat_shading: false,
    });
}

/// Two triangles `(0, 1, 2)`, `(0, 2, 3)` over the corners, in order.
pub fn quad(corners: [Vec3; 4]) -> Shape {
    Shape::Mesh(TriangleMesh {
        positions: corners.to_vec(),
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    })
}
