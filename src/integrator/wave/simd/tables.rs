//! Which scene objects the SIMD kernel shades, and the few numbers it needs
//! of each, looked up once per render instead of once per hit.
//!
//! The kernel covers the common cases of the benchmark and course scenes:
//! still objects that are either a flat-shaded triangle mesh
//! (untransformed, or placed by one fixed transform) or an untransformed
//! sphere, with a plain material (a smooth BRDF), a perfect mirror or a
//! perfect dielectric (roughness 0; the latter with or without Beer
//! absorption), emissive (mesh lights) or not; meshes may be textured by
//! textures that change only kd (`replace_kd`, `blend_kd`), which the gather
//! evaluates per hit (`KdTerms`). Diffuse-only materials are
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
        /// Where the mesh's world-space corners start in
        /// `FastScene::corners`, when they were stored (within
        /// `CORNER_BUDGET` (2^21)); otherwise the gather reads them from the mesh.
        stored: Option<StoredCorners>,
    },
    /// A sphere in world space (its object is untransformed).
    Sphere { center: Vec3, radius: f32 },
}

/// Triangles whose world-space corners a render stores for the gather (36
/// bytes each: 72 MiB at most). A hit's corners are then one load away
/// instead of four dependent ones (object, shape, index triple, positions);
/// meshes beyond the budget keep the lookup, so a huge scene costs no more
/// memory than before.
pub const CORNER_BUDGET: usize = 1 << 21;

/// A mesh object's triangles in `FastScene::corners`: `count` entries from `start`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StoredCorners {
    pub start: u32,
    pub count: u32,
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
    /// The object has textures, all of which change only its diffuse
    /// coefficient (`decal::changes_only_kd`): the gather evaluates them per
    /// hit and replaces what `kd` decides ([`KdTerms`]) lane by lane.
    pub textured: bool,
}

/// What the kernel reads of a smooth model that depends on its diffuse
/// coefficient: the same numbers for an object's own `kd` (in the table) and
/// for a textured hit's (in the gather).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdTerms {
    /// `f·cos θi` at normal incidence: the diffuse-only model's constant `f`.
    pub f: Vec3,
    /// `kd + ks` (the course roulette's reflectance).
    pub reflectance: Vec3,
    /// `kd` or `ks` is non-zero (`Bsdf::has_smooth`).
    pub has_smooth: bool,
    /// The smooth part's weight against the specular branches.
    pub smooth_weight: f32,
}

impl KdTerms {
    pub fn of(smooth: &SmoothBrdf) -> Self {
        // With no glossy part f·cos θ = f_d · cos θ: evaluating at normal
        // incidence (cos θ = 1) reads f_d off the model itself, whichever
        // convention it has.
        let has_smooth = smooth.kd != Vec3::ZERO || smooth.ks != Vec3::ZERO;
        KdTerms {
            f: smooth.eval_cos(Vec3::Z, Vec3::Z),
            reflectance: smooth.kd + smooth.ks,
            has_smooth,
            smooth_weight: crate::bsdf::smooth_pick_weight(smooth, has_smooth),
        }
    }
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

/// How the wave routes a hit on an object: to the scalar steps, or to the
/// kernel as a plain mesh or as a special object
/// ([`FastObject::is_special`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FastKind {
    Scalar,
    Plain,
    Special,
}

/// Per scene object: `Some` where the kernel shades its hits.
#[derive(Clone, Debug, Default)]
pub struct FastScene {
    objects: Vec<Option<FastObject>>,
    /// Each object's [`FastKind`], one byte apiece: the wave sorts every hit
    /// by it, and reading it from the 240-byte objects cost 3 % of the bench
    /// box's time (interleaved pairs, 1 thread).
    kinds: Vec<FastKind>,
    /// World-space corners of the meshes' triangles, as the gather uses them
    /// (moved by the object's transform, two swapped where it mirrors).
    corners: Vec<[Vec3; 3]>,
}

impl FastScene {
    /// The table for `scene` lit by `lights`, storing the corners of up to
    /// `CORNER_BUDGET` (2^21) triangles.
    pub fn new(scene: &Scene, lights: &LightSet) -> Self {
        Self::with_corner_budget(scene, lights, CORNER_BUDGET)
    }

    /// [`new`](Self::new) storing the corners of at most `budget` triangles
    /// (0: every mesh hit looks its corners up, as tests of that path want).
    /// Objects are stored whole, in scene order, while they fit.
    pub fn with_corner_budget(scene: &Scene, lights: &LightSet, budget: usize) -> Self {
        let mut corners = Vec::new();
        let objects = (0..scene.objects.len())
            .map(|i| {
                let mut object = fast_object(scene, lights, i)?;
                store_corners(scene, &mut object.shape, &mut corners, budget);
                Some(object)
            })
            .collect::<Vec<_>>();
        let kinds = objects
            .iter()
            .map(|o| match o {
                None => FastKind::Scalar,
                Some(o) if o.is_special() => FastKind::Special,
                Some(_) => FastKind::Plain,
            })
            .collect();
        FastScene {
            objects,
            kinds,
            corners,
        }
    }

    /// At most the bytes [`new`](Self::new) allocates for `scene`: its
    /// stored corners (36 bytes a triangle, within `CORNER_BUDGET`) and one
    /// entry per object, for the memory estimate made before rendering.
    pub fn bytes_bound(scene: &Scene) -> u64 {
        let triangles: u64 = scene
            .objects
            .iter()
            .filter_map(|o| match scene.shapes.get(o.instance.shape as usize) {
                Some(Shape::Mesh(mesh)) => Some(mesh.indices.len() as u64),
                _ => None,
            })
            .fold(0u64, u64::saturating_add);
        let corners = triangles.min(CORNER_BUDGET as u64) * std::mem::size_of::<[Vec3; 3]>() as u64;
        let objects = (scene.objects.len() as u64)
            .saturating_mul(std::mem::size_of::<Option<FastObject>>() as u64);
        corners.saturating_add(objects)
    }

    /// Triangles whose corners are stored.
    pub fn stored_triangles(&self) -> usize {
        self.corners.len()
    }

    /// Where hits on object `object` go ([`FastKind::Scalar`] for an id out
    /// of range): the same answer as [`object`](Self::object) and
    /// [`FastObject::is_special`].
    #[inline]
    pub(crate) fn kind(&self, object: u32) -> FastKind {
        self.kinds
            .get(object as usize)
            .copied()
            .unwrap_or(FastKind::Scalar)
    }

    /// Object `object` if the kernel shades it.
    #[inline]
    pub fn object(&self, object: u32) -> Option<&FastObject> {
        self.objects.get(object as usize)?.as_ref()
    }

    /// The world-space corners of triangle `prim` of a mesh stored at
    /// `stored`; `None` for a primitive out of its range.
    #[inline]
    pub fn stored_corners(&self, stored: StoredCorners, prim: u32) -> Option<[Vec3; 3]> {
        if prim >= stored.count {
            return None;
        }
        self.corners
            .get(stored.start as usize + prim as usize)
            .copied()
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
    if instance.motion != Vec3::ZERO {
        return None;
    }
    // Textures that change only kd are evaluated per hit by the gather; the
    // scalar steps skip ids with no texture, and so does the gather.
    let textured = !object.textures.is_empty();
    let kd_only = object.textures.iter().all(|&t| {
        scene
            .textures
            .get(t as usize)
            .is_none_or(|t| crate::texture::decal::changes_only_kd(t.decal))
    });
    if !kd_only {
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
                stored: None,
            }
        }
        Shape::Sphere(sphere) if to_world.is_none() && !textured => FastShape::Sphere {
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
    let terms = KdTerms::of(&smooth);
    let emitter = match lights.light_of_object(index as u32) {
        None => None,
        Some(light) => Some(fast_emitter(lights, light)?),
    };
    if textured && emitter.is_some() {
        return None;
    }
    Some(FastObject {
        shape,
        specular,
        smooth_weight: terms.smooth_weight,
        smooth,
        diffuse_only,
        f: terms.f,
        ks: material.specular,
        reflectance: terms.reflectance,
        has_smooth: terms.has_smooth,
        emitter,
        textured,
    })
}

/// Appends the world-space corners of `shape`'s triangles to `corners` and
/// records where they are, if the mesh fits in what is left of `budget`.
fn store_corners(
    scene: &Scene,
    shape: &mut FastShape,
    corners: &mut Vec<[Vec3; 3]>,
    budget: usize,
) {
    let FastShape::Mesh {
        shape: index,
        to_world,
        mirrored,
        stored,
    } = shape
    else {
        return;
    };
    let Some(Shape::Mesh(mesh)) = scene.shapes.get(*index as usize) else {
        return;
    };
    let count = mesh.indices.len();
    let (Ok(start), Ok(count32)) = (u32::try_from(corners.len()), u32::try_from(count)) else {
        return;
    };
    if count > budget.saturating_sub(corners.len()) {
        return;
    }
    corners.reserve_exact(count);
    for prim in 0..count32 {
        let Some((_, c)) = mesh.hit_triangle(prim) else {
            return;
        };
        corners.push(world_corners(c, *to_world, *mirrored));
    }
    *stored = Some(StoredCorners {
        start,
        count: count32,
    });
}

/// A mesh triangle's object-space corners `c` in world space: moved by
/// `to_world`, with two swapped where it mirrors (the gather swaps the hit's
/// barycentrics to match).
#[inline]
pub fn world_corners(c: [Vec3; 3], to_world: Option<Affine3A>, mirrored: bool) -> [Vec3; 3] {
    let Some(xf) = to_world else {
        return c;
    };
    let mut c = c.map(|p| xf.transform_point3(p));
    if mirrored {
        c.swap(1, 2);
    }
    c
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
