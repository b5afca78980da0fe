//! Which scene objects the SIMD kernel shades, and the few numbers it needs
//! of each, looked up once per render instead of once per hit.
//!
//! The kernel covers the common case of the benchmark and course scenes: a
//! still (untransformed, or placed by one fixed transform), flat-shaded,
//! untextured triangle mesh with a plain material
//! (a smooth BRDF, no specular lobe, not a dielectric), emissive or not.
//! Diffuse-only materials are evaluated and sampled lane-wise; glossy ones
//! (every BRDF of the course) by their scalar model per lane. Every other
//! object is shaded by the scalar per-vertex steps, which are the
//! specification the kernel is tested against.

use crate::bsdf::{BrdfKind, SmoothBrdf};
use crate::geometry::Shape;
use crate::light::{Light, LightSet};
use crate::material::MaterialKind;
use crate::scene::Scene;
use glam::{Affine3A, Vec3};

/// An object the kernel can shade.
#[derive(Clone, Copy, Debug)]
pub struct FastObject {
    /// Index into `Scene::shapes` (a triangle mesh).
    pub shape: u32,
    /// The object-to-world transform of a placed mesh (`None`: the mesh is in
    /// world space already); the gather moves a hit triangle's corners with it.
    pub to_world: Option<Affine3A>,
    /// `to_world` mirrors (negative determinant), so moved corners wind the
    /// other way: the gather swaps two of them (and their barycentrics) to keep
    /// the winding normal on the side of the reference's transformed normal.
    pub mirrored: bool,
    /// The smooth part's model (what glossy lanes evaluate and sample).
    pub smooth: SmoothBrdf,
    /// The smooth part is diffuse only: `f·cos θi` with the constant `f`
    /// below, evaluated lane-wise.
    pub diffuse_only: bool,
    /// The diffuse BRDF's constant value (kd, or kd/π, as the model has it).
    pub f: Vec3,
    /// The specular coefficient (which picks the sampling strategy).
    pub ks: Vec3,
    /// `kd + ks` of the material (the course roulette's reflectance).
    pub reflectance: Vec3,
    /// The smooth part is non-zero (light samples and BSDF samples exist).
    pub has_smooth: bool,
    /// The object's mesh light, if it emits.
    pub emitter: Option<FastEmitter>,
}

/// The emission of a mesh-light object, for emitter hits.
#[derive(Clone, Copy, Debug)]
pub struct FastEmitter {
    pub radiance: Vec3,
    pub two_sided: bool,
    /// `1 / area` of the whole light (its area pdf).
    pub inv_area: f32,
    /// Probability that light sampling picks this light.
    pub pmf: f32,
}

/// Per scene object: `Some` where the kernel shades its hits.
#[derive(Clone, Debug, Default)]
pub struct FastScene {
    objects: Vec<Option<FastObject>>,
}

impl FastScene {
    /// The table for `scene` lit by `lights`.
    pub fn new(scene: &Scene, lights: &LightSet) -> Self {
        let objects = (0..scene.objects.len())
            .map(|i| fast_object(scene, lights, i))
            .collect();
        FastScene { objects }
    }

    /// Object `object` if the kernel shades it.
    #[inline]
    pub fn object(&self, object: u32) -> Option<&FastObject> {
        self.objects.get(object as usize)?.as_ref()
    }

    /// True when no object qualifies (the kernel is never worth calling).
    pub fn is_empty(&self) -> bool {
        self.objects.iter().all(Option::is_none)
    }
}

/// Object `index` of `scene` as the kernel sees it, or `None` when any of its
/// features needs the scalar steps.
fn fast_object(scene: &Scene, lights: &LightSet, index: usize) -> Option<FastObject> {
    let object = &scene.objects[index];
    let instance = &object.instance;
    if instance.motion != Vec3::ZERO || !object.textures.is_empty() {
        return None;
    }
    let to_world = (!instance.is_identity()).then_some(instance.object_to_world);
    let Shape::Mesh(mesh) = scene.shapes.get(object.instance.shape as usize)? else {
        return None;
    };
    let has_vertex_normals = !mesh.normals.is_empty() && mesh.normals.len() == mesh.positions.len();
    if has_vertex_normals && !object.flat_shading {
        return None;
    }
    let material = scene.materials.get(object.material as usize)?;
    if material.kind != MaterialKind::Plain {
        return None;
    }
    let smooth = SmoothBrdf::for_material(
        material.diffuse,
        material.specular,
        material.brdf,
        material.phong_exponent,
        material.refraction_index,
        material.absorption_index,
    );
    let diffuse_only = material.specular == Vec3::ZERO && smooth.kind != BrdfKind::TorranceSparrow;
    // With no glossy part f·cos θ = f_d · cos θ: evaluating at normal incidence
    // (cos θ = 1) reads f_d off the model itself, whichever convention it has.
    let f = smooth.eval_cos(Vec3::Z, Vec3::Z);
    let emitter = match lights.light_of_object(index as u32) {
        None => None,
        Some(light) => Some(fast_emitter(lights, light)?),
    };
    Some(FastObject {
        shape: instance.shape,
        to_world,
        mirrored: to_world.is_some_and(|xf| xf.matrix3.determinant() < 0.0),
        smooth,
        diffuse_only,
        f,
        ks: material.specular,
        reflectance: material.diffuse + material.specular,
        has_smooth: material.diffuse != Vec3::ZERO || material.specular != Vec3::ZERO,
        emitter,
    })
}

/// The emitter data of mesh light `light`; `None` for any other kind.
fn fast_emitter(lights: &LightSet, light: usize) -> Option<FastEmitter> {
    let Some(Light::Mesh { light: mesh, .. }) = lights.get(light) else {
        return None;
    };
    Some(FastEmitter {
        radiance: mesh.radiance,
        two_sided: mesh.two_sided,
        inv_area: 1.0 / mesh.area,
        pmf: lights.pmf(light),
    })
}
