//! A one-screen description of a loaded scene, for `ember check`.

use super::LoadedScene;
use super::Scene;
use crate::camera::{CameraDesc, IntegratorDesc};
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
        let _ = writeln!(out, "  {}", camera_line(c));
    }
    let counts = ObjectCounts::of(s);
    let _ = writeln!(
        out,
        "  objects: {} ({} meshes, {} spheres; {} extra instances, {} emissive, {} moving)",
        s.objects.len(),
        counts.meshes,
        counts.spheres,
        counts.instanced,
        counts.emitters,
        counts.moving
    );
    let _ = writeln!(
        out,
        "  triangles: {} in the world, {} stored",
        s.triangle_count(),
        counts.stored_triangles
    );
    let _ = writeln!(out, "  {}", lights_line(s, counts.emitters));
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

/// `camera ID: W×H, N spp, INTEGRATOR[, thin lens A at F][, tonemapped] → IMAGE`.
fn camera_line(c: &CameraDesc) -> String {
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
    format!(
        "camera {}: {}×{}, {} spp, {integ}{dof}{tm} → {}",
        c.id, c.width, c.height, c.samples, c.image_name
    )
}

/// What the objects line reports.
#[derive(Default)]
struct ObjectCounts {
    meshes: usize,
    spheres: usize,
    /// Objects beyond the first that share a shape.
    instanced: usize,
    emitters: usize,
    moving: usize,
    /// Triangles stored once per shape (instancing not multiplied out).
    stored_triangles: usize,
}

impl ObjectCounts {
    fn of(s: &Scene) -> Self {
        let mut counts = ObjectCounts::default();
        let mut shape_users = vec![0usize; s.shapes.len()];
        for o in &s.objects {
            shape_users[o.instance.shape as usize] += 1;
            match s.shapes[o.instance.shape as usize] {
                Shape::Mesh(_) => counts.meshes += 1,
                Shape::Sphere(_) => counts.spheres += 1,
            }
            counts.emitters += o.emission.is_some() as usize;
            counts.moving += (o.instance.motion != glam::Vec3::ZERO) as usize;
        }
        counts.instanced = shape_users.iter().map(|&u| u.saturating_sub(1)).sum();
        counts.stored_triangles = s
            .shapes
            .iter()
            .map(|sh| match sh {
                Shape::Mesh(m) => m.indices.len(),
                Shape::Sphere(_) => 0,
            })
            .sum();
        counts
    }
}

/// `lights: N kind, … (ambient [r, g, b])[ + E emissive objects]`.
fn lights_line(s: &Scene, emitters: usize) -> String {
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
    format!(
        "lights: {} (ambient {:?}){}",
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
    )
}
