//! Scenes built by hand in tests (no loader): an empty scene and the two
//! pieces most of them add.

use ember::geometry::{Instance, Shape, Sphere, TriangleMesh};
use ember::light::{EnvMapping, LightDesc};
use ember::material::Material;
use ember::scene::{Object, Scene};
use ember::texture::ImageData;
use glam::{Affine3A, Vec3};
use std::sync::Arc;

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

/// A one-sided mesh light facing the floor (radiance `4·scale`) and an
/// ellipsoid light (`6·scale`) above it, both of material `lamp`.
pub fn add_emitters(s: &mut Scene, lamp: Material, scale: f32) {
    // Winding normal −z: the mesh light faces the floor.
    let light = quad([
        Vec3::new(-0.5, -0.5, 2.5),
        Vec3::new(-0.5, 0.5, 2.5),
        Vec3::new(0.5, 0.5, 2.5),
        Vec3::new(0.5, -0.5, 2.5),
    ]);
    add(
        s,
        light,
        Affine3A::IDENTITY,
        lamp.clone(),
        Some(Vec3::splat(4.0 * scale)),
    );
    let ellipsoid = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 0.2,
    });
    let xf = Affine3A::from_translation(Vec3::new(2.0, 1.5, 1.8))
        * Affine3A::from_scale(Vec3::new(2.0, 0.5, 1.0));
    add(s, ellipsoid, xf, lamp, Some(Vec3::splat(6.0 * scale)));
}

/// A point, a spot, a directional and an area light over the floor, their
/// intensities and radiances `scale` times the base values.
pub fn local_lights(scale: f32) -> Vec<LightDesc> {
    vec![
        LightDesc::Point {
            position: Vec3::new(-2.0, 1.0, 2.0),
            intensity: Vec3::splat(3.0 * scale),
        },
        LightDesc::Spot {
            position: Vec3::new(1.0, -2.0, 2.5),
            direction: Vec3::new(-0.3, 0.6, -1.0),
            intensity: Vec3::new(6.0, 5.0, 4.0) * scale,
            coverage_deg: 40.0,
            falloff_deg: 25.0,
        },
        LightDesc::Directional {
            direction: Vec3::new(0.3, 0.2, -1.0),
            radiance: Vec3::splat(0.5 * scale),
        },
        LightDesc::Area {
            center: Vec3::new(-2.0, -2.0, 2.0),
            edge_u: Vec3::new(1.0, 0.0, 0.0),
            edge_v: Vec3::new(0.0, 1.0, 0.2),
            radiance: Vec3::splat(3.0 * scale),
        },
    ]
}

/// A 16 × 8 lat-long sky, brighter towards −y (so importance sampling
/// matters), `scale` times (0.2, 0.3, 0.4) at its dimmest.
pub fn sky(scale: f32) -> LightDesc {
    let texels = (0..128)
        .map(|i| Vec3::new(0.2, 0.3, 0.4) * scale * (1.0 + (i / 16) as f32 * 0.5))
        .collect();
    LightDesc::Environment {
        image: Arc::new(ImageData {
            path: "sky.hdr".into(),
            width: 16,
            height: 8,
            texels,
            hdr: true,
        }),
        mapping: EnvMapping::LatLong,
        scale: 1.0,
    }
}

/// A 32 × 16 sky in `mapping` whose texels change along both image axes and
/// hold one bright spot, so that a sample's direction, not only its row,
/// decides its radiance; `scale` times (0.2, 0.3, 0.4) at its dimmest.
pub fn patterned_sky(scale: f32, mapping: EnvMapping) -> LightDesc {
    let (w, h) = (32usize, 16usize);
    let texels = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            let spot = if i == 4 * w + 21 { 40.0 } else { 1.0 };
            Vec3::new(0.2 + 0.05 * x, 0.3 + 0.1 * y, 0.4) * scale * spot
        })
        .collect();
    LightDesc::Environment {
        image: Arc::new(ImageData {
            path: "patterned-sky.hdr".into(),
            width: w as u32,
            height: h as u32,
            texels,
            hdr: true,
        }),
        mapping,
        scale: 1.0,
    }
}
