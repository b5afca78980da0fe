//! `<Objects>`: meshes, instances, triangles, spheres and their light variants.
//!
//! ```xml
//! <Objects>
//!   <Mesh id="1" shadingMode="smooth|flat">
//!     <Material>1</Material> <Textures>1 2</Textures> <!-- 2019: <Texture>1</Texture> -->
//!     <Transformations>r1 t1 s2</Transformations> <MotionBlur>0 0 4</MotionBlur>
//!     <Faces>...</Faces>
//!   </Mesh>
//!   <MeshInstance id="2" baseMeshId="1" resetTransform="false"><Material>2</Material>
//!     <Transformations>t3</Transformations></MeshInstance>
//!   <Triangle id="1"><Indices>1 2 3</Indices><Material>1</Material></Triangle>
//!   <Sphere id="1"><Center>5</Center><Radius>0.6</Radius><Material>1</Material></Sphere>
//!   <LightMesh id="1"><Material>1</Material><Radiance>1 1 1</Radiance><Faces>..</Faces></LightMesh>
//!   <LightSphere id="1"><Material>1</Material><Radiance>..</Radiance><Center>..</Center>
//!     <Radius>..</Radius></LightSphere>
//! </Objects>
//! ```
//! `baseMeshId` names a `Mesh`/`LightMesh` id, or else another `MeshInstance`. The
//! instance's transform goes on top of its base's (`M = M_inst · M_base`) unless
//! `resetTransform="true"`; material, textures and emission are its own when
//! given, else the base's. A sphere's `Center` is a vertex id; its transform
//! becomes the instance transform (non-uniform scaling gives an ellipsoid).
//! Shading: `smooth` computes area-weighted vertex normals unless the mesh file
//! has normals; `flat` drops them; no attribute keeps normals a mesh file gives.

use super::Object;
use super::mesh::{VertexPool, read_faces};
use super::read::{Ctx, Result};
use super::textures::TextureTable;
use super::transform::Transforms;
use super::xml::{Node, Pos, tokens};
use crate::geometry::{Instance, Shape, Sphere, TriangleMesh};
use crate::texture::TextureKind;
use glam::{Affine3A, Vec3};
use std::collections::HashMap;

/// What objects need from the rest of the scene.
pub struct ObjectInputs<'a> {
    pub pool: &'a VertexPool,
    pub transforms: &'a Transforms,
    pub materials: &'a HashMap<String, u32>,
    pub textures: &'a TextureTable,
    /// Index of a black material used by emitters that name none.
    pub default_material: u32,
}

/// Objects and the shapes they place.
#[derive(Default)]
pub struct ObjectSet {
    pub shapes: Vec<Shape>,
    pub objects: Vec<Object>,
    /// True when some emitter used the default material.
    pub used_default_material: bool,
}

/// The parts of an object an instance can inherit.
#[derive(Clone)]
struct Resolved {
    shape: u32,
    transform: Affine3A,
    material: u32,
    textures: Vec<u32>,
    emission: Option<Vec3>,
    flat: bool,
}

/// Reads `<Objects>`.
pub fn read_objects(ctx: &mut Ctx<'_>, scene: &Node, inp: &ObjectInputs<'_>) -> Result<ObjectSet> {
    let mut set = ObjectSet::default();
    let Some(list) = scene.child("Objects") else {
        return Ok(set);
    };
    // Pass 1: everything but instances, in document order; instances keep a slot.
    let mut slots: Vec<Option<Object>> = Vec::new();
    let mut meshes: HashMap<String, Resolved> = HashMap::new();
    let mut instance_nodes: HashMap<String, usize> = HashMap::new();
    let mut pending: Vec<(usize, usize)> = Vec::new(); // (slot, child index)
    let mut seen: HashMap<(&str, &str), Pos> = HashMap::new();
    for (ci, node) in list.children.iter().enumerate() {
        check_unique(ctx, node, &mut seen)?;
        match node.name.as_str() {
            "Mesh" | "LightMesh" | "Triangle" | "Sphere" | "LightSphere" => {
                node.mark();
                let (obj, res) = read_object(ctx, node, inp, &mut set)?;
                check_placement(ctx, node, &obj.instance)?;
                if matches!(node.name.as_str(), "Mesh" | "LightMesh") {
                    let id = node.id().unwrap_or_default().to_string();
                    // A Mesh id wins over a LightMesh id when both exist.
                    if node.name == "Mesh" || !meshes.contains_key(&id) {
                        meshes.insert(id, res);
                    }
                }
                slots.push(Some(obj));
            }
            "MeshInstance" => {
                node.mark();
                let id = node.id().unwrap_or_default().to_string();
                instance_nodes.insert(id, ci);
                pending.push((slots.len(), ci));
                slots.push(None);
            }
            _ => {}
        }
    }
    // Pass 2: instances, resolving chains with cycle detection.
    let mut done: HashMap<usize, Resolved> = HashMap::new();
    for (slot, ci) in pending {
        let mut visiting = Vec::new();
        let res = resolve_instance(
            ctx,
            list,
            ci,
            inp,
            &meshes,
            &instance_nodes,
            &mut done,
            &mut visiting,
        )?;
        let node = &list.children[ci];
        let obj = make_object(node, &res, motion(ctx, node)?);
        check_placement(ctx, node, &obj.instance)?;
        slots[slot] = Some(obj);
    }
    set.objects = slots.into_iter().flatten().collect();
    Ok(set)
}

#[allow(clippy::too_many_arguments)]
fn resolve_instance(
    ctx: &mut Ctx<'_>,
    list: &Node,
    ci: usize,
    inp: &ObjectInputs<'_>,
    meshes: &HashMap<String, Resolved>,
    instances: &HashMap<String, usize>,
    done: &mut HashMap<usize, Resolved>,
    visiting: &mut Vec<usize>,
) -> Result<Resolved> {
    if let Some(r) = done.get(&ci) {
        return Ok(r.clone());
    }
    let node = &list.children[ci];
    if visiting.contains(&ci) {
        let chain: Vec<String> = visiting.iter().map(|&i| list.children[i].label()).collect();
        return Err(ctx.err(
            node.pos,
            format!(
                "MeshInstance cycle: {} → {}",
                chain.join(" → "),
                node.label()
            ),
        ));
    }
    visiting.push(ci);
    let base_attr = node
        .attr("baseMeshId")
        .ok_or_else(|| ctx.err(node.pos, format!("{}: missing baseMeshId", node.label())))?;
    let base_id = base_attr.value.trim().to_string();
    let base = if let Some(m) = meshes.get(&base_id) {
        m.clone()
    } else if let Some(&bi) = instances.get(&base_id) {
        resolve_instance(ctx, list, bi, inp, meshes, instances, done, visiting)?
    } else {
        return Err(ctx.err(
            base_attr.pos,
            format!(
                "{}: baseMeshId {base_id}: no Mesh or MeshInstance with that id",
                node.label()
            ),
        ));
    };
    let reset = ctx.attr_bool(node, "resetTransform")?.unwrap_or(false);
    let own = transform(ctx, node, inp)?;
    let transform = if reset { own } else { own * base.transform };
    let material = match node.child("Material") {
        Some(m) => material(ctx, m, inp)?,
        None => base.material,
    };
    let textures = match object_textures(ctx, node, inp)? {
        Some(t) => t,
        None => base.textures.clone(),
    };
    let emission = match node.child("Radiance") {
        Some(r) => Some(ctx.vec3(r)?),
        None => base.emission,
    };
    let res = Resolved {
        shape: base.shape,
        transform,
        material,
        textures,
        emission,
        flat: base.flat,
    };
    visiting.pop();
    done.insert(ci, res.clone());
    Ok(res)
}

fn make_object(node: &Node, r: &Resolved, motion: Vec3) -> Object {
    Object {
        name: node.label(),
        instance: Instance {
            shape: r.shape,
            object_to_world: r.transform,
            motion,
        },
        material: r.material,
        textures: r.textures.clone(),
        emission: r.emission,
        flat_shading: r.flat,
    }
}

/// Refuses a second object of the same kind with the same id (as materials
/// and textures are refused): references by id would be ambiguous.
fn check_unique<'a>(
    ctx: &Ctx<'_>,
    node: &'a Node,
    seen: &mut HashMap<(&'a str, &'a str), Pos>,
) -> Result<()> {
    let Some(id) = node.attrs.iter().find(|a| a.name == "id") else {
        return Ok(());
    };
    let key = (node.name.as_str(), id.value.trim());
    if let Some(first) = seen.insert(key, node.pos) {
        return Err(ctx.err(
            node.pos,
            format!("duplicate {} (first at line {})", node.label(), first.line),
        ));
    }
    Ok(())
}

/// Refuses, at the object's `<Transformations>` (else the object), a placement
/// the renderer cannot use: not finite, or not invertible in `f32` at the start
/// or end of the shutter (a `Scaling` of 1e30 or 1e-30). The same test as the
/// acceleration structures', so `check` refuses what `render` would.
fn check_placement(ctx: &Ctx<'_>, node: &Node, inst: &Instance) -> Result<()> {
    let usable = |m: Affine3A| {
        let det = m.matrix3.determinant();
        m.is_finite() && det.is_finite() && det != 0.0 && m.inverse().is_finite()
    };
    if inst.motion.is_finite() && usable(inst.transform_at(0.0)) && usable(inst.transform_at(1.0)) {
        return Ok(());
    }
    let pos = node.find("Transformations").map_or(node.pos, |t| t.pos);
    Err(ctx.err(
        pos,
        format!(
            "{}: its transformation is not finite and invertible in single precision \
             (a scale too large or too small?)",
            node.label()
        ),
    ))
}

fn transform(ctx: &Ctx<'_>, node: &Node, inp: &ObjectInputs<'_>) -> Result<Affine3A> {
    match node.child("Transformations") {
        Some(t) => inp.transforms.compose(ctx, t),
        None => Ok(Affine3A::IDENTITY),
    }
}

fn motion(ctx: &Ctx<'_>, node: &Node) -> Result<Vec3> {
    Ok(ctx.opt_vec3(node, "MotionBlur")?.unwrap_or(Vec3::ZERO))
}

fn material(ctx: &Ctx<'_>, m: &Node, inp: &ObjectInputs<'_>) -> Result<u32> {
    inp.materials
        .get(m.text())
        .copied()
        .ok_or_else(|| ctx.err_at(m, format!("no Material with id {}", m.text())))
}

/// The object's `Textures` (list of ids) or 2019 `Texture`; `None` when absent.
fn object_textures(ctx: &Ctx<'_>, node: &Node, inp: &ObjectInputs<'_>) -> Result<Option<Vec<u32>>> {
    let mut found = false;
    let mut out = Vec::new();
    for name in ["Textures", "Texture"] {
        for t in node.children_named(name) {
            found = true;
            for id in tokens(t.text()) {
                let idx = inp
                    .textures
                    .by_id
                    .get(id)
                    .ok_or_else(|| ctx.err_at(t, format!("no texture with id {id}")))?;
                for &i in idx {
                    if !out.contains(&i) {
                        out.push(i);
                    }
                }
            }
        }
    }
    Ok(found.then_some(out))
}

fn read_object(
    ctx: &mut Ctx<'_>,
    node: &Node,
    inp: &ObjectInputs<'_>,
    set: &mut ObjectSet,
) -> Result<(Object, Resolved)> {
    let label = node.label();
    let emission = read_emission(ctx, node)?;
    let material = match node.child("Material") {
        Some(m) => material(ctx, m, inp)?,
        None if emission.is_some() => {
            set.used_default_material = true;
            inp.default_material
        }
        None => return Err(ctx.err(node.pos, format!("{label}: missing <Material>"))),
    };
    let textures = object_textures(ctx, node, inp)?.unwrap_or_default();
    let needs_uv = textures.iter().any(|&t| {
        matches!(
            inp.textures.textures[t as usize].kind,
            TextureKind::Image { .. }
        )
    });
    let transform = transform(ctx, node, inp)?;
    let (shape, flat) = match node.name.as_str() {
        "Sphere" | "LightSphere" => (read_sphere(ctx, node, inp)?, false),
        "Triangle" => (read_triangle(ctx, node, inp)?, true),
        _ => read_mesh(ctx, node, inp, needs_uv)?,
    };
    let shape_index = set.shapes.len() as u32;
    set.shapes.push(shape);
    let res = Resolved {
        shape: shape_index,
        transform,
        material,
        textures,
        emission,
        flat,
    };
    let obj = make_object(node, &res, motion(ctx, node)?);
    Ok((obj, res))
}

/// `<Radiance>` of an emitting object (required for `Light*` objects), non-negative.
fn read_emission(ctx: &mut Ctx<'_>, node: &Node) -> Result<Option<Vec3>> {
    let label = node.label();
    Ok(match node.child("Radiance") {
        Some(r) => {
            let e = ctx.vec3(r)?;
            if e.min_element() < 0.0 {
                return Err(ctx.err_at(r, "negative Radiance"));
            }
            Some(e)
        }
        None if node.name.starts_with("Light") => {
            return Err(ctx.err(node.pos, format!("{label}: missing <Radiance>")));
        }
        None => None,
    })
}

/// A `<Sphere>`'s `<Center>` vertex id and positive `<Radius>`.
fn read_sphere(ctx: &mut Ctx<'_>, node: &Node, inp: &ObjectInputs<'_>) -> Result<Shape> {
    let c = ctx.req(node, "Center")?;
    let raw = ctx.ints(c)?;
    let [raw] = raw[..] else {
        return Err(ctx.err_at(c, "Center must be one vertex id"));
    };
    let n = inp.pool.positions.len();
    let i = raw - if inp.pool.zero_based { 0 } else { 1 };
    if i < 0 || i as usize >= n {
        return Err(ctx.err_at(
            c,
            format!("vertex {raw} out of range (VertexData has {n} vertices)"),
        ));
    }
    let r = ctx.req(node, "Radius")?;
    let radius = ctx.f32(r)?;
    if radius <= 0.0 {
        return Err(ctx.err_at(r, "must be positive"));
    }
    Ok(Shape::Sphere(Sphere {
        center: inp.pool.positions[i as usize],
        radius,
    }))
}

/// A `<Triangle>`'s three `<Indices>` (vertex ids, with their texture
/// coordinates when all three have one); always flat-shaded.
fn read_triangle(ctx: &mut Ctx<'_>, node: &Node, inp: &ObjectInputs<'_>) -> Result<Shape> {
    let ind = ctx.req(node, "Indices")?;
    let raw = ctx.ints(ind)?;
    if raw.len() != 3 {
        return Err(ctx.err_at(ind, format!("expected 3 vertex ids, found {}", raw.len())));
    }
    let n = inp.pool.positions.len() as i64;
    let mut mesh = TriangleMesh::default();
    for &r in &raw {
        let i = r - if inp.pool.zero_based { 0 } else { 1 };
        if i < 0 || i >= n {
            return Err(ctx.err_at(
                ind,
                format!("vertex {r} out of range (VertexData has {n} vertices)"),
            ));
        }
        mesh.positions.push(inp.pool.positions[i as usize]);
        if let Some(uv) = inp.pool.uvs.get(i as usize) {
            mesh.uvs.push(*uv);
        }
    }
    if mesh.uvs.len() != 3 {
        mesh.uvs.clear();
    }
    mesh.indices.push([0, 1, 2]);
    Ok(Shape::Mesh(mesh))
}

/// A `<Mesh>`'s faces and its `shadingMode` (smooth, flat; default: smooth
/// when the mesh file carries normals): the shape and whether it is flat-shaded.
fn read_mesh(
    ctx: &mut Ctx<'_>,
    node: &Node,
    inp: &ObjectInputs<'_>,
    needs_uv: bool,
) -> Result<(Shape, bool)> {
    let label = node.label();
    let mut flat = false;
    let mut mesh = read_faces(ctx, node, inp.pool, needs_uv)?;
    match node.attr("shadingMode") {
        None => flat = mesh.normals.is_empty(),
        Some(a) => match a.value.trim().to_ascii_lowercase().as_str() {
            "smooth" => {
                if mesh.normals.is_empty() {
                    mesh.compute_vertex_normals();
                }
            }
            "flat" => {
                mesh.normals.clear();
                flat = true;
            }
            other => {
                return Err(ctx.err(
                    a.pos,
                    format!("{label}: shadingMode {other:?} (expected smooth or flat)"),
                ));
            }
        },
    }
    Ok((Shape::Mesh(mesh), flat))
}
