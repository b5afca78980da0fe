//! A one-screen description of a loaded scene, for `ember check`.

use super::LoadedScene;
use crate::camera::IntegratorDesc;
use crate::geometry::Shape;
use crate::light::LightDesc;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Cameras (resolution, spp, integrator), geometry counts, lights by kind,
/// materials, textures and the number of warnings.
pub fn summary(loaded: &LoadedScene) -> String {
    let s = &loaded.scene;
    let mut out = String::new();
    let _ = writeln!(out, "scene {}", s.source.display());
    for c in &s.cameras {
        let integ = match c.integrator {
            IntegratorDesc::Classic => "classic ray tracing".to_string(),
            IntegratorDesc::PathTracing(p) => {
                let mut v = vec!["path tracing"];
                if p.importance_sampling {
                    v.push("importance sampling");
                }
                if p.next_event_estimation {
                    v.push("NEE");
                }
                if p.russian_roulette {
                    v.push("Russian roulette");
                }
                v.join(", ")
            }
        };
        let dof = if c.aperture_size > 0.0 {
            format!(", thin lens {} at {}", c.aperture_size, c.focus_distance)
        } else {
            String::new()
        };
        let tm = if c.tonemap.is_some() {
            ", tonemapped"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  camera {}: {}×{}, {} spp, {integ}{dof}{tm} → {}",
            c.id, c.width, c.height, c.samples, c.image_name
        );
    }
    let (mut meshes, mut spheres, mut instanced, mut emitters, mut moving) = (0, 0, 0, 0, 0);
    let mut shape_users = vec![0usize; s.shapes.len()];
    for o in &s.objects {
        shape_users[o.instance.shape as usize] += 1;
        match s.shapes[o.instance.shape as usize] {
            Shape::Mesh(_) => meshes += 1,
            Shape::Sphere(_) => spheres += 1,
        }
        emitters += o.emission.is_some() as usize;
        moving += (o.instance.motion != glam::Vec3::ZERO) as usize;
    }
    for u in &shape_users {
        if *u > 1 {
            instanced += u - 1;
        }
    }
    let unique_tris: usize = s
        .shapes
        .iter()
        .map(|sh| {
            if let Shape::Mesh(m) = sh {
                m.indices.len()
            } else {
                0
            }
        })
        .sum();
    let _ = writeln!(
        out,
        "  objects: {} ({meshes} meshes, {spheres} spheres; {instanced} extra instances, {emitters} emissive, {moving} moving)",
        s.objects.len()
    );
    let _ = writeln!(
        out,
        "  triangles: {} in the world, {unique_tris} stored",
        s.triangle_count()
    );
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for l in &s.lights {
        let k = match l {
            LightDesc::Point { .. } => "point",
            LightDesc::Spot { .. } => "spot",
            LightDesc::Directional { .. } => "directional",
            LightDesc::Area { .. } => "area",
            LightDesc::Environment { .. } => "environment",
        };
        *kinds.entry(k).or_default() += 1;
    }
    let lights: Vec<String> = kinds.iter().map(|(k, n)| format!("{n} {k}")).collect();
    let _ = writeln!(
        out,
        "  lights: {} (ambient {:?}){}",
        if lights.is_empty() {
            "none".to_string()
        } else {
            lights.join(", ")
        },
        s.ambient_light.to_array(),
        if emitters > 0 {
            format!(" + {emitters} emissive objects")
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        out,
        "  materials: {}, textures: {}",
        s.materials.len(),
        s.textures.len()
    );
    let _ = writeln!(
        out,
        "  max depth {}, shadow ε {}, intersection ε {}{}",
        s.max_recursion_depth,
        s.shadow_ray_epsilon,
        s.intersection_test_epsilon,
        if s.backface_culling {
            ", backface culling"
        } else {
            ""
        }
    );
    let _ = writeln!(out, "  warnings: {}", loaded.warnings.len());
    out
}
