//! The input rules every backend enforces, in one place: the BVH and brute
//! force apply them so that they accept exactly what Embree accepts, and the
//! Embree wrapper applies them before anything crosses into Embree, which
//! tolerates little (a NaN vertex silently corrupts its BVH, an out-of-range
//! index is a read past the end of a buffer). Every failure names the
//! offending shape or instance.

use crate::accel::AccelError;
use crate::geometry::{Instance, Shape};
use glam::Affine3A;

fn invalid(msg: String) -> AccelError {
    AccelError::InvalidGeometry(msg)
}

/// Checks shape `index`: finite positions, indices below the vertex count and
/// a primitive count Embree can address; finite centre and a finite, strictly
/// positive radius for spheres.
pub fn check_shape(index: usize, shape: &Shape) -> Result<(), AccelError> {
    match shape {
        Shape::Mesh(mesh) => {
            let n = mesh.positions.len();
            if n > u32::MAX as usize || mesh.indices.len() > u32::MAX as usize {
                return Err(invalid(format!("shape {index}: mesh too large for Embree")));
            }
            if let Some(v) = mesh.positions.iter().position(|p| !p.is_finite()) {
                return Err(invalid(format!(
                    "shape {index}: vertex {v} is not finite ({:?})",
                    mesh.positions[v]
                )));
            }
            for (t, tri) in mesh.indices.iter().enumerate() {
                if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                    return Err(invalid(format!(
                        "shape {index}: triangle {t} uses vertex {i}, but the mesh has {n}"
                    )));
                }
            }
            Ok(())
        }
        Shape::Sphere(s) => {
            if !s.center.is_finite() {
                return Err(invalid(format!(
                    "shape {index}: sphere centre {:?} is not finite",
                    s.center
                )));
            }
            if !(s.radius.is_finite() && s.radius > 0.0) {
                return Err(invalid(format!(
                    "shape {index}: sphere radius {} is not finite and positive",
                    s.radius
                )));
            }
            Ok(())
        }
    }
}

/// Checks instance `index`: an id every backend can address, a shape that
/// exists, and a transform at shutter times 0 and 1 that is finite and
/// invertible with a finite inverse (a singular transform squashes the shape
/// flat: an input error, and Embree would invert it).
pub fn check_instance(index: usize, inst: &Instance, shape_count: usize) -> Result<(), AccelError> {
    if index >= u32::MAX as usize {
        return Err(invalid(
            "more instances than geometry ids (2^32 - 1)".into(),
        ));
    }
    if inst.shape as usize >= shape_count {
        return Err(invalid(format!(
            "instance {index}: shape {} does not exist ({shape_count} shapes)",
            inst.shape
        )));
    }
    let usable = |m: Affine3A| {
        let det = m.matrix3.determinant();
        m.is_finite() && det.is_finite() && det != 0.0 && m.inverse().is_finite()
    };
    if !inst.motion.is_finite()
        || !usable(inst.transform_at(0.0))
        || !usable(inst.transform_at(1.0))
    {
        return Err(invalid(format!(
            "instance {index}: transform is not finite and invertible"
        )));
    }
    Ok(())
}
