//! Stage two of loading: the node tree of a CENG795 scene → [`Scene`].
//!
//! Top-level elements read here (the rest live in their own modules):
//! ```xml
//! <Scene>
//!   <MaxRecursionDepth>6</MaxRecursionDepth>          <!-- default 6 -->
//!   <BackgroundColor>0 0 0</BackgroundColor>          <!-- default 0 0 0 -->
//!   <ShadowRayEpsilon>1e-3</ShadowRayEpsilon>         <!-- default 1e-3 -->
//!   <IntersectionTestEpsilon>1e-6</IntersectionTestEpsilon> <!-- default 1e-6 -->
//!   <ZeroBasedIndexing>true</ZeroBasedIndexing>       <!-- default false -->
//!   <BackfaceCulling>true</BackfaceCulling>           <!-- default false -->
//!   <Integrator>PathTracing</Integrator>              <!-- 2018: for all cameras, NEE always on -->
//!   <IntegratorParams>ImportanceSampling</IntegratorParams>
//! </Scene>
//! ```

use super::Scene;
use super::camera::read_camera;
use super::images::ImageCache;
use super::lights::read_lights;
use super::materials::{read_brdfs, read_materials};
use super::mesh::VertexPool;
use super::objects::{ObjectInputs, read_objects};
use super::read::{Ctx, Result};
use super::textures::TextureTable;
use super::transform::Transforms;
use super::xml::Document;
use crate::material::Material;
use glam::Vec3;

/// Default `ShadowRayEpsilon` (world units).
pub const DEFAULT_SHADOW_EPSILON: f32 = 1e-3;
/// Default `IntersectionTestEpsilon` (world units).
pub const DEFAULT_INTERSECTION_EPSILON: f32 = 1e-6;
/// Default `MaxRecursionDepth`.
pub const DEFAULT_MAX_DEPTH: u32 = 6;
/// Largest accepted `MaxRecursionDepth`.
pub const MAX_DEPTH: u32 = 10_000;

/// Builds the scene from a parsed document; warnings go to `ctx.warnings`.
pub fn build(ctx: &mut Ctx<'_>, doc: &Document) -> Result<Scene> {
    let root = &doc.root;
    if root.name != "Scene" {
        return Err(ctx.err(
            root.pos,
            format!("root element is <{}>, expected <Scene>", root.name),
        ));
    }
    let max_recursion_depth = match root.child("MaxRecursionDepth") {
        None => DEFAULT_MAX_DEPTH,
        Some(n) => {
            let d = ctx.u32(n)?;
            if d > MAX_DEPTH {
                return Err(ctx.err_at(n, format!("MaxRecursionDepth {d} exceeds {MAX_DEPTH}")));
            }
            d
        }
    };
    let background = ctx.opt_vec3(root, "BackgroundColor")?.unwrap_or(Vec3::ZERO);
    let eps = |ctx: &Ctx<'_>, name: &str, default: f32| -> Result<f32> {
        let v = ctx.opt_f32(root, name)?.unwrap_or(default);
        if v < 0.0 {
            return Err(ctx.err(root.pos, format!("negative {name}")));
        }
        Ok(v)
    };
    let shadow_ray_epsilon = eps(ctx, "ShadowRayEpsilon", DEFAULT_SHADOW_EPSILON)?;
    let intersection_test_epsilon =
        eps(ctx, "IntersectionTestEpsilon", DEFAULT_INTERSECTION_EPSILON)?;
    let zero_based = root
        .child("ZeroBasedIndexing")
        .map(|n| ctx.bool(n))
        .transpose()?
        .unwrap_or(false);
    let backface_culling = root
        .child("BackfaceCulling")
        .map(|n| ctx.bool(n))
        .transpose()?
        .unwrap_or(false);

    let scene_integrator = match root.child("Integrator") {
        Some(i) => Some(super::camera::read_scene_integrator(
            ctx,
            i,
            root.find("IntegratorParams"),
        )?),
        None => None,
    };
    let mut cameras = Vec::new();
    let mut camera_nodes: Vec<&super::xml::Node> = Vec::new();
    if let Some(list) = root.child("Cameras") {
        camera_nodes.extend(list.children_named("Camera"));
    }
    camera_nodes.extend(root.children_named("Camera"));
    for (i, node) in camera_nodes.into_iter().enumerate() {
        cameras.push(read_camera(ctx, node, scene_integrator, i)?);
    }
    if cameras.is_empty() {
        ctx.warn(root.pos, "the scene has no camera");
    }

    let mut cache = ImageCache::with_budget(ctx.image_budget);
    let textures = TextureTable::read(ctx, root, &mut cache)?;
    let (ambient_light, lights) = read_lights(ctx, root, &textures.images, &mut cache)?;
    let brdfs = read_brdfs(ctx, root)?;
    let (mut materials, material_ids) = read_materials(ctx, root, &brdfs)?;
    let transforms = Transforms::read(ctx, root)?;
    let pool = VertexPool::read(ctx, root, zero_based)?;
    let inputs = ObjectInputs {
        pool: &pool,
        transforms: &transforms,
        materials: &material_ids,
        textures: &textures,
        default_material: materials.len() as u32,
    };
    let set = read_objects(ctx, root, &inputs)?;
    if set.used_default_material {
        materials.push(Material::default());
    }
    if set.objects.is_empty() {
        ctx.warn(root.pos, "the scene has no objects");
    }

    Ok(Scene {
        source: doc.file.clone(),
        background,
        background_texture: textures.background,
        max_recursion_depth,
        shadow_ray_epsilon,
        intersection_test_epsilon,
        backface_culling,
        cameras,
        ambient_light,
        lights,
        materials,
        textures: textures.textures,
        shapes: set.shapes,
        objects: set.objects,
    })
}
