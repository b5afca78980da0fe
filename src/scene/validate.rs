//! The last check before a [`Scene`] leaves the loader: every index in range,
//! every number finite, every mesh consistent. The builders already report
//! located errors for bad input; this is the safety net that keeps the
//! renderer's invariants true whatever path built the scene.

use super::Scene;
use crate::geometry::Shape;

/// `Err` names the first object, shape or camera that breaks an invariant.
pub fn validate(scene: &Scene) -> Result<(), String> {
    for (i, shape) in scene.shapes.iter().enumerate() {
        match shape {
            Shape::Mesh(m) => {
                let n = m.positions.len();
                if m.positions.iter().any(|p| !p.is_finite()) {
                    return Err(format!("shape {i}: non-finite vertex"));
                }
                if let Some(t) = m
                    .indices
                    .iter()
                    .find(|t| t.iter().any(|&k| k as usize >= n))
                {
                    return Err(format!(
                        "shape {i}: triangle {t:?} out of range ({n} vertices)"
                    ));
                }
                if !m.normals.is_empty() && m.normals.len() != n {
                    return Err(format!(
                        "shape {i}: {} normals for {n} vertices",
                        m.normals.len()
                    ));
                }
                if !m.uvs.is_empty() && m.uvs.len() != n {
                    return Err(format!("shape {i}: {} uvs for {n} vertices", m.uvs.len()));
                }
                if m.normals
                    .iter()
                    .chain(std::iter::empty())
                    .any(|v| !v.is_finite())
                    || m.uvs.iter().any(|v| !v.is_finite())
                {
                    return Err(format!("shape {i}: non-finite normal or uv"));
                }
            }
            Shape::Sphere(s) => {
                if !(s.center.is_finite() && s.radius > 0.0 && s.radius.is_finite()) {
                    return Err(format!("shape {i}: bad sphere {s:?}"));
                }
            }
        }
    }
    for o in &scene.objects {
        if o.instance.shape as usize >= scene.shapes.len() {
            return Err(format!("{}: shape index out of range", o.name));
        }
        if o.material as usize >= scene.materials.len() {
            return Err(format!("{}: material index out of range", o.name));
        }
        if let Some(t) = o
            .textures
            .iter()
            .find(|&&t| t as usize >= scene.textures.len())
        {
            return Err(format!("{}: texture index {t} out of range", o.name));
        }
        let m = o.instance.object_to_world;
        if !m.is_finite() || !o.instance.motion.is_finite() {
            return Err(format!("{}: non-finite transformation", o.name));
        }
        if m.matrix3.determinant().abs() < 1e-30 || !m.inverse().is_finite() {
            return Err(format!("{}: singular transformation", o.name));
        }
        if o.emission.is_some_and(|e| !e.is_finite()) {
            return Err(format!("{}: non-finite Radiance", o.name));
        }
    }
    if scene
        .background_texture
        .is_some_and(|b| b as usize >= scene.textures.len())
    {
        return Err("background texture index out of range".into());
    }
    for c in &scene.cameras {
        if c.width == 0 || c.height == 0 || c.samples == 0 {
            return Err(format!("Camera {}: zero resolution or samples", c.id));
        }
        let finite = c.position.is_finite()
            && c.gaze.is_finite()
            && c.up.is_finite()
            && c.near_plane.iter().all(|v| v.is_finite());
        if !finite
            || !c.near_distance.is_finite()
            || !c.focus_distance.is_finite()
            || !c.aperture_size.is_finite()
        {
            return Err(format!("Camera {}: non-finite parameter", c.id));
        }
    }
    Ok(())
}
