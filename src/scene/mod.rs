//! The plain scene description that the loader produces and the renderer reads.
//! Nothing here knows about XML; every index is valid (the loader checks them).
//!
//! Loading ([`load()`]) runs in two stages: [`xml`] turns the file into a node tree
//! that remembers line and column of every element, attribute and text run;
//! `build` and its element modules (`camera`, `lights`, `materials`, `textures`,
//! `transform`, `mesh`, `objects`) read that tree through typed getters that
//! mark what they read. Whatever nobody read becomes a [`Warning`] with its
//! location (an error with `LoadOptions::strict`). `validate` re-checks every
//! invariant of [`Scene`] before it is returned. Mesh files go through [`ply`],
//! [`mesh`] (the course's binary layouts, OBJ via `tobj`); images through
//! [`images`], each file decoded once per scene and shared by `Arc`.
//!
//! Units and conventions: world space, linear RGB as written in the file
//! (`BackgroundColor`, intensities and radiances keep the file's scale, typically
//! 0–255 for the classic scenes); reflectances already degammaed where the
//! material asks; angles converted where noted (spot lights store half-angles).

mod bare;
mod build;
mod camera;
pub mod error;
pub mod images;
mod lights;
pub mod load;
mod materials;
pub mod mesh;
mod objects;
pub mod ply;
mod read;
mod summary;
mod textures;
mod transform;
mod validate;
pub mod xml;

pub use build::{DEFAULT_INTERSECTION_EPSILON, DEFAULT_MAX_DEPTH, DEFAULT_SHADOW_EPSILON};
pub use camera::MAX_SAMPLES;
pub use error::{SceneError, Warning};
pub use load::{LoadOptions, LoadedScene, load, load_str};
pub use summary::summary;

use crate::camera::CameraDesc;
use crate::geometry::{Instance, Shape};
use crate::light::LightDesc;
use crate::material::Material;
use crate::texture::Texture;
use glam::Vec3;
use std::path::PathBuf;

/// A scene object: a shape placed in the world with a material.
#[derive(Clone, Debug)]
pub struct Object {
    /// Element and id as written, e.g. `Mesh 3`, `LightSphere 1`, for messages.
    pub name: String,
    pub instance: Instance,
    /// Index into `Scene::materials`.
    pub material: u32,
    /// Indices into `Scene::textures`, in the order the object lists them.
    pub textures: Vec<u32>,
    /// Emitted radiance (LightMesh, LightSphere, any object with `Radiance`).
    pub emission: Option<Vec3>,
    /// Use flat (geometric) normals even if the shape has vertex normals.
    pub flat_shading: bool,
}

/// Everything the renderer needs; world space, linear RGB.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The scene file (paths in it were resolved against its folder).
    pub source: PathBuf,
    pub background: Vec3,
    /// Index into `textures` of a `replace_background` texture, if any.
    pub background_texture: Option<u32>,
    /// `MaxRecursionDepth` (default 6 where the file has none).
    pub max_recursion_depth: u32,
    pub shadow_ray_epsilon: f32,
    pub intersection_test_epsilon: f32,
    pub backface_culling: bool,
    pub cameras: Vec<CameraDesc>,
    /// Sum of the `AmbientLight`s.
    pub ambient_light: Vec3,
    pub lights: Vec<LightDesc>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub shapes: Vec<Shape>,
    /// Object `i` is instance `i` of the accelerator (`Hit::object == i`).
    pub objects: Vec<Object>,
}

impl Scene {
    /// The instance list in object order, as the accelerators take it.
    pub fn instances(&self) -> Vec<Instance> {
        self.objects.iter().map(|o| o.instance).collect()
    }

    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .map(|o| match &self.shapes[o.instance.shape as usize] {
                Shape::Mesh(m) => m.indices.len(),
                Shape::Sphere(_) => 0,
            })
            .sum()
    }
}
