//! Which scene objects the SIMD kernel shades, and the few numbers it needs
//! of each, looked up once per render instead of once per hit.
//!
//! The kernel covers the common cases of the benchmark and course scenes:
//! still, untextured objects that are either a flat-shaded triangle mesh
//! (untransformed, or placed by one fixed transform) or an untransformed
//! sphere, with a plain material (a smooth BRDF), a perfect mirror or a
//! perfect dielectric (roughness 0; the latter with or without Beer
//! absorption), emissive (mesh lights) or not. Diffuse-only materials are
//! evaluated and sampled lane-wise; glossy ones (every BRDF of the course)
//! by their scalar model per lane; the specular branches lane-wise. Every
//! other object is shaded by the scalar per-vertex steps, which are the
//! specification the kernel is tested against.

use crate::bsdf::{BrdfKind, SmoothBrdf, SpecularLobe};
use crate::geometry::Shape;
use crate::light::{Light, LightSet};
use crate::scene::Scene;
use glam::{Affine3A, Vec3};

/// The geometry of an object the kernel can shade.
#[derive(Clone, Copy, Debug)]
pub enum FastShape {
    /// A flat-shaded triangle mesh.
    Mesh {
        /// Index into `Scene::shapes`.
        shape: u32,
        /// The object-to-world transform of a placed mesh (`None`: the mesh is
        /// in world space already); the gather moves a hit triangle's corners
        /// with it.
        to_world: Option<Affine3A>,
        /// `to_world` mirrors (negative determinant), so moved corners wind
        /// the other way: the gather swaps two of them (and their
        /// barycentrics) to keep the winding normal on the side of the
        /// reference's transformed normal.
        mirrored: bool,
    },
    /// A sphere in world space (its object is untransformed).
    Sphere { center: Vec3, radius: f32 },
}

/// The perfect specular lobe of an object's material, if it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FastSpecular {
    None,
    /// Reflection weighted by `reflectance` (`MirrorReflectance`).
    Mirror {
        reflectance: Vec3,
    },
    /// Fresnel reflection and refraction, `eta` = inside / outside index;
    /// `absorption` is Beer's coefficient per unit distance inside.
    Dielectric {
        eta: f32,
        absorption: Vec3,
    },
}

/// An object the kernel can shade.
#[derive(Clone, Copy, Debug)]
pub struct FastObject {
    pub shape: FastShape,
    /// The specular lobe, chosen against the smooth part by their weights.
    pub specular: FastSpecular,
    /// The smooth part's weight in that choice (`Bsdf::smooth_pick_weight`
    /// on the outside; a dielectric's smooth coat is absent inside).
    pub smooth_weight: f32,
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

impl FastObject {
    /// The object needs the kernel's sphere or specular steps, which lanes
    /// of plain meshes skip when no lane of a call needs them.
    #[inline]
    pub fn is_special(&self) -> bool {
        matches!(self.shape, FastShape::Sphere { .. }) || self.specular != FastSpecular::None
    }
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
    let shape = match scene.shapes.get(object.instance.shape as usize)? {
        Shape::Mesh(mesh) => {
            let has_vertex_normals =
                !mesh.normals.is_empty() && mesh.normals.len() == mesh.positions.len();
            if has_vertex_normals && !object.flat_shading {
                return None;
            }
            FastShape::Mesh {
                shape: instance.shape,
                to_world,
                mirrored: to_world.is_some_and(|xf| xf.matrix3.determinant() < 0.0),
            }
        }
        Shape::Sphere(sphere) if to_world.is_none() => FastShape::Sphere {
            center: sphere.center,
            radius: sphere.radius,
        },
        Shape::Sphere(_) => return None,
    };
    let material = scene.materials.get(object.material as usize)?;
    if material.roughness != 0.0 {
        return None;
    }
    let specular = match material.specular_lobe() {
        None => FastSpecular::None,
        Some(SpecularLobe::Mirror { reflectance }) => FastSpecular::Mirror { reflectance },
        Some(SpecularLobe::Dielectric { eta }) => FastSpecular::Dielectric {
            eta,
            absorption: material.absorption_coefficient,
        },
        Some(SpecularLobe::Conductor { .. }) => return None,
    };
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
    let has_smooth = material.diffuse != Vec3::ZERO || material.specular != Vec3::ZERO;
    let smooth_weight = crate::bsdf::smooth_pick_weight(&smooth, has_smooth);
    let emitter = match lights.light_of_object(index as u32) {
        None => None,
        Some(light) => Some(fast_emitter(lights, light)?),
    };
    Some(FastObject {
        shape,
        specular,
        smooth_weight,
        smooth,
        diffuse_only,
        f,
        ks: material.specular,
        reflectance: material.diffuse + material.specular,
        has_smooth,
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
