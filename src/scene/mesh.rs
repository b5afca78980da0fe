//! Mesh sources: the global `<VertexData>`/`<TexCoordData>` with inline or
//! `binaryFile` `<Faces>`, PLY files, and Wavefront OBJ files (by extension).
//!
//! ```xml
//! <VertexData binaryFile="vertices.bin"/>            <!-- or inline x y z ... -->
//! <TexCoordData>0 0 1 0 1 1</TexCoordData>           <!-- or binaryFile, or empty -->
//! <Mesh id="1" shadingMode="smooth">
//!   <Faces vertexOffset="-4" textureOffset="0">1 2 3  1 3 4</Faces>
//!   <!-- or <Faces plyFile="m.ply"/>, <Faces plyFile="m.obj"/>, <Faces binaryFile="f.bin"/> -->
//! </Mesh>
//! ```
//! Indices are 1-based unless `ZeroBasedIndexing` is true; `vertexOffset` and
//! `textureOffset` are added to every index first. Binary files are little
//! endian: an int32 count, then count float32 triples (vertices), pairs (uvs) or
//! int32 index triples (faces). Each mesh keeps only the vertices it uses.

use super::ply;
use super::read::{Ctx, Result};
use super::xml::{Attr, Node};
use crate::geometry::TriangleMesh;
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// Largest number of vertices, uvs or triangles accepted from one source.
pub const MAX_ELEMENTS: usize = 1 << 28;

/// Global vertex and texture-coordinate arrays.
#[derive(Default)]
pub struct VertexPool {
    pub positions: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    pub zero_based: bool,
}

impl VertexPool {
    /// Reads `<VertexData>` and `<TexCoordData>`.
    pub fn read(ctx: &Ctx<'_>, scene: &Node, zero_based: bool) -> Result<VertexPool> {
        let mut pool = VertexPool {
            zero_based,
            ..Default::default()
        };
        for node in scene.children_named("VertexData") {
            let flat = floats_inline_or_binary(ctx, node, 3)?;
            pool.positions
                .extend(flat.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
        }
        for node in scene.children_named("TexCoordData") {
            let flat = floats_inline_or_binary(ctx, node, 2)?;
            pool.uvs
                .extend(flat.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
        }
        Ok(pool)
    }

    /// The 0-based global index of a file index after adding `offset`.
    fn resolve(&self, raw: i64, offset: i64) -> i64 {
        raw + offset - if self.zero_based { 0 } else { 1 }
    }
}

fn floats_inline_or_binary(ctx: &Ctx<'_>, node: &Node, arity: usize) -> Result<Vec<f32>> {
    let v = if let Some(a) = node.attr("binaryFile") {
        let path = ctx.existing_file(a.pos, &node.name, &a.value)?;
        read_binary(&path, arity, false)
            .map_err(|m| ctx.err(a.pos, format!("<{}> {}: {m}", node.name, path.display())))?
            .into_iter()
            .map(|x| x.f)
            .collect()
    } else {
        ctx.floats(node)?
    };
    if v.len() % arity != 0 {
        return Err(ctx.err_at(
            node,
            format!("{} numbers is not a multiple of {arity}", v.len()),
        ));
    }
    Ok(v)
}

/// Reads the course's binary layout: int32 count, then `count · arity` 4-byte
/// values (float32, or int32 if `ints`). The count is checked against the file
/// length before allocating.
pub fn read_binary(
    path: &Path,
    arity: usize,
    ints: bool,
) -> std::result::Result<Vec<Word>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
    parse_binary(&bytes, arity, ints)
}

/// A 4-byte value of a binary file.
#[derive(Clone, Copy, Debug)]
pub struct Word {
    pub f: f32,
    pub i: i32,
}

/// See [`read_binary`]; `bytes` is the whole file.
pub fn parse_binary(
    bytes: &[u8],
    arity: usize,
    ints: bool,
) -> std::result::Result<Vec<Word>, String> {
    let head: [u8; 4] = bytes
        .get(..4)
        .and_then(|b| b.try_into().ok())
        .ok_or("file is shorter than its 4-byte count")?;
    let count = i32::from_le_bytes(head);
    if count < 0 {
        return Err(format!("negative count {count}"));
    }
    let count = count as usize;
    let need = count.saturating_mul(arity).saturating_mul(4);
    if need > bytes.len() - 4 {
        return Err(format!(
            "header claims {count} entries ({need} bytes) but only {} bytes follow",
            bytes.len() - 4
        ));
    }
    let mut out = Vec::with_capacity(count * arity);
    for chunk in bytes[4..4 + need].chunks_exact(4) {
        let b = [chunk[0], chunk[1], chunk[2], chunk[3]];
        let f = f32::from_le_bytes(b);
        if !ints && !f.is_finite() {
            return Err(format!("non-finite value at entry {}", out.len() / arity));
        }
        out.push(Word {
            f,
            i: i32::from_le_bytes(b),
        });
    }
    Ok(out)
}

/// Reads a mesh's `<Faces>` into a self-contained triangle mesh (no normals yet).
/// `needs_uv`: the object has textures, so missing texture coordinates are an error.
pub fn read_faces(
    ctx: &mut Ctx<'_>,
    mesh_node: &Node,
    pool: &VertexPool,
    needs_uv: bool,
) -> Result<TriangleMesh> {
    let faces = ctx.req(mesh_node, "Faces")?;
    if let Some(a) = faces.attr("plyFile") {
        return read_mesh_file(ctx, mesh_node, faces, a);
    }
    let voff = ctx.attr_int(faces, "vertexOffset")?.unwrap_or(0);
    let toff = ctx.attr_int(faces, "textureOffset")?.unwrap_or(0);
    let raw = read_face_indices(ctx, mesh_node, faces)?;
    let use_uv = uvs_usable(ctx, mesh_node, faces, pool, &raw, toff, needs_uv)?;
    let mesh = assemble(ctx, mesh_node, faces, pool, &raw, (voff, toff), use_uv)?;
    if mesh.indices.is_empty() {
        ctx.warn(faces.pos, format!("{}: no triangles", mesh_node.label()));
    }
    Ok(mesh)
}

/// `<Faces plyFile="…">`: the whole mesh from a PLY or OBJ file (offsets do not apply).
fn read_mesh_file(
    ctx: &mut Ctx<'_>,
    mesh_node: &Node,
    faces: &Node,
    a: &Attr,
) -> Result<TriangleMesh> {
    let label = mesh_node.label();
    let path = ctx.existing_file(a.pos, &label, &a.value)?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let mesh = if ext == "obj" {
        read_obj(&path)
    } else {
        read_ply(&path)
    };
    let mesh = mesh.map_err(|m| ctx.err(a.pos, format!("{label}: {}: {m}", path.display())))?;
    for off in ["vertexOffset", "textureOffset"] {
        if let Some(o) = faces.attr(off) {
            ctx.warn(o.pos, format!("{label}: {off} ignored for a mesh file"));
        }
    }
    Ok(mesh)
}

/// The raw (1-based, offset-free) vertex ids of inline or `binaryFile` faces,
/// three per triangle.
fn read_face_indices(ctx: &mut Ctx<'_>, mesh_node: &Node, faces: &Node) -> Result<Vec<i64>> {
    let label = mesh_node.label();
    let raw: Vec<i64> = if let Some(a) = faces.attr("binaryFile") {
        let path = ctx.existing_file(a.pos, &label, &a.value)?;
        read_binary(&path, 3, true)
            .map_err(|m| ctx.err(a.pos, format!("{label}: {}: {m}", path.display())))?
            .into_iter()
            .map(|w| w.i as i64)
            .collect()
    } else {
        ctx.ints(faces)?
    };
    if !raw.len().is_multiple_of(3) {
        return Err(ctx.err_at(
            faces,
            format!("{} indices is not a multiple of 3", raw.len()),
        ));
    }
    if raw.len() / 3 > MAX_ELEMENTS {
        return Err(ctx.err(faces.text_pos, format!("{label}: too many triangles")));
    }
    Ok(raw)
}

/// Whether the faces' texture ids (with `textureOffset`) all name a
/// `TexCoordData` entry: an error when textures need them and one is out of
/// range, a warning when textures need them and there are none.
fn uvs_usable(
    ctx: &mut Ctx<'_>,
    mesh_node: &Node,
    faces: &Node,
    pool: &VertexPool,
    raw: &[i64],
    toff: i64,
    needs_uv: bool,
) -> Result<bool> {
    let label = mesh_node.label();
    let nt = pool.uvs.len() as i64;
    let mut use_uv = nt > 0;
    if use_uv {
        let bad = raw
            .iter()
            .map(|&r| pool.resolve(r, toff))
            .find(|&t| t < 0 || t >= nt);
        if let Some(t) = bad {
            if needs_uv {
                return Err(ctx.err_at(
                    faces,
                    format!(
                        "texture index {} out of range (TexCoordData has {nt} coordinates)",
                        t + 1
                    ),
                ));
            }
            use_uv = false;
        }
    } else if needs_uv {
        ctx.warn(
            faces.pos,
            format!("{label}: has textures but the scene has no TexCoordData"),
        );
    }
    Ok(use_uv)
}

/// The triangle mesh of `raw` vertex ids: every distinct (vertex, texture
/// coordinate) pair becomes one vertex of the mesh.
fn assemble(
    ctx: &mut Ctx<'_>,
    mesh_node: &Node,
    faces: &Node,
    pool: &VertexPool,
    raw: &[i64],
    (voff, toff): (i64, i64),
    use_uv: bool,
) -> Result<TriangleMesh> {
    let label = mesh_node.label();
    let nv = pool.positions.len() as i64;
    let mut mesh = TriangleMesh::default();
    let mut remap: HashMap<(u32, u32), u32> = HashMap::new();
    for (k, tri) in raw.chunks_exact(3).enumerate() {
        let mut out = [0u32; 3];
        for (c, &r) in tri.iter().enumerate() {
            let g = pool.resolve(r, voff);
            if g < 0 || g >= nv {
                return Err(ctx.err(
                    faces.text_pos,
                    format!(
                        "{label}: Faces index {r} out of range (VertexData has {nv} vertices; triangle {}, vertexOffset {voff})",
                        k + 1
                    ),
                ));
            }
            let t = if use_uv {
                pool.resolve(r, toff) as u32
            } else {
                0
            };
            let key = (g as u32, t);
            out[c] = *remap.entry(key).or_insert_with(|| {
                mesh.positions.push(pool.positions[g as usize]);
                if use_uv {
                    mesh.uvs.push(pool.uvs[t as usize]);
                }
                (mesh.positions.len() - 1) as u32
            });
        }
        mesh.indices.push(out);
    }
    Ok(mesh)
}

/// A PLY file as a triangle mesh (its normals kept if it has them).
pub fn read_ply(path: &Path) -> std::result::Result<TriangleMesh, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
    let m = ply::parse(&bytes)?;
    Ok(TriangleMesh {
        positions: m.positions,
        indices: m.triangles,
        normals: m.normals,
        uvs: m.uvs,
    })
}

/// A Wavefront OBJ file (all its models merged) as one triangle mesh.
pub fn read_obj(path: &Path) -> std::result::Result<TriangleMesh, String> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _materials) =
        tobj::load_obj(path, &opts).map_err(|e| format!("cannot read OBJ: {e}"))?;
    let mut mesh = TriangleMesh::default();
    let mut all_normals = true;
    let mut all_uvs = true;
    for m in &models {
        let nv = m.mesh.positions.len() / 3;
        all_normals &= m.mesh.normals.len() == nv * 3;
        all_uvs &= m.mesh.texcoords.len() == nv * 2;
    }
    for m in models {
        let base = mesh.positions.len() as u32;
        let nv = m.mesh.positions.len() / 3;
        mesh.positions.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        if all_normals {
            mesh.normals.extend(
                m.mesh
                    .normals
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2]).normalize_or_zero()),
            );
        }
        if all_uvs {
            mesh.uvs.extend(
                m.mesh
                    .texcoords
                    .chunks_exact(2)
                    .map(|c| Vec2::new(c[0], c[1])),
            );
        }
        for t in m.mesh.indices.chunks_exact(3) {
            if t.iter().any(|&i| i as usize >= nv) {
                return Err(format!("index out of range in model {}", m.name));
            }
            mesh.indices.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    if mesh.positions.iter().any(|p| !p.is_finite()) {
        return Err("non-finite vertex coordinate".into());
    }
    if mesh.normals.contains(&Vec3::ZERO) {
        mesh.normals.clear();
    }
    Ok(mesh)
}
