//! `ember render model.obj`: a bare mesh file framed so it can be looked at.
//!
//! The mesh gets a grey diffuse material and smooth normals (its own if the
//! file has them); a 800×600 camera looks at the bounding-box centre from the
//! +z side at a distance that fits the box into a 45° vertical field of view;
//! a point light sits above the camera, and a little ambient light fills in.

use super::error::SceneError;
use super::load::{LoadedScene, whole_file};
use super::mesh::{read_obj, read_ply};
use super::{Object, Scene};
use crate::camera::CameraDesc;
use crate::camera::IntegratorDesc;
use crate::geometry::{Instance, Shape};
use crate::light::LightDesc;
use crate::material::Material;
use glam::{Affine3A, Vec3};
use std::path::Path;

/// Loads an `.obj` or `.ply` file as a whole scene.
pub fn load_bare(path: &Path) -> Result<LoadedScene, SceneError> {
    let err = |m: String| SceneError {
        location: whole_file(path),
        message: m,
    };
    if let Some(problem) = super::read::not_a_file(path) {
        return Err(err(format!("file {problem}")));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let mut mesh = if ext == "obj" {
        read_obj(path)
    } else {
        read_ply(path)
    }
    .map_err(err)?;
    if mesh.indices.is_empty() {
        return Err(err("mesh has no triangles".into()));
    }
    if mesh.normals.is_empty() {
        mesh.compute_vertex_normals();
    }
    let (lo, hi) = mesh.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    let fovy: f32 = 45.0;
    let distance = radius / (fovy.to_radians() * 0.5).sin() * 1.1;
    let position = center + Vec3::Z * distance;
    let (width, height) = (800u32, 600u32);
    let near = (distance - radius).max(distance * 1e-3).min(1.0);
    let top = near * (fovy.to_radians() * 0.5).tan();
    let right = top * width as f32 / height as f32;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
    let camera = CameraDesc {
        id: "1".into(),
        position,
        gaze: -Vec3::Z,
        up: Vec3::Y,
        near_plane: [-right, right, -top, top],
        near_distance: near,
        width,
        height,
        samples: 1,
        image_name: format!("{stem}.png"),
        left_handed: false,
        aperture_size: 0.0,
        focus_distance: distance,
        tonemap: None,
        integrator: IntegratorDesc::Classic,
    };
    // Intensity chosen so the box centre receives irradiance ~ 200 (a mid-grey).
    let light_pos = position + Vec3::Y * radius * 1.5;
    let intensity = Vec3::splat(200.0 * (light_pos - center).length_squared());
    let material = Material {
        ambient: Vec3::splat(1.0),
        diffuse: Vec3::splat(0.7),
        specular: Vec3::splat(0.1),
        phong_exponent: 20.0,
        refraction_index: 1.0,
        ..Default::default()
    };
    let scene = Scene {
        source: path.to_path_buf(),
        background: Vec3::ZERO,
        background_texture: None,
        max_recursion_depth: super::build::DEFAULT_MAX_DEPTH,
        shadow_ray_epsilon: radius * 1e-4,
        intersection_test_epsilon: super::build::DEFAULT_INTERSECTION_EPSILON,
        backface_culling: false,
        cameras: vec![camera],
        ambient_light: Vec3::splat(20.0),
        lights: vec![LightDesc::Point {
            position: light_pos,
            intensity,
        }],
        materials: vec![material],
        textures: Vec::new(),
        shapes: vec![Shape::Mesh(mesh)],
        objects: vec![Object {
            name: format!("Mesh {stem}"),
            instance: Instance {
                shape: 0,
                object_to_world: Affine3A::IDENTITY,
                motion: Vec3::ZERO,
            },
            material: 0,
            textures: Vec::new(),
            emission: None,
            flat_shading: false,
        }],
    };
    super::validate::validate(&scene).map_err(err)?;
    Ok(LoadedScene {
        scene,
        warnings: Vec::new(),
    })
}
