//! `<Transformations>`: named translations, scalings, rotations and composite
//! matrices, and the objects' reference lists that compose them.
//!
//! ```xml
//! <Transformations>
//!   <Translation id="1">0 0 -160</Translation>
//!   <Scaling id="1">2 2 2</Scaling>
//!   <Rotation id="1">90 0 1 0</Rotation>           <!-- degrees, axis (CCW) -->
//!   <Composite id="1">1 0 0 2  0 1 0 0  0 0 1 0  0 0 0 1</Composite> <!-- row-major -->
//! </Transformations>
//! <Mesh ...><Transformations>r1 t1 s1</Transformations></Mesh>
//! ```
//! A list applies left to right: `r1 t1 s1` is `M = S1 · T1 · R1` (the point is
//! first rotated, then translated, then scaled). Each kind numbers its own ids.

use super::read::{Ctx, Result};
use super::xml::{Node, tokens};
use glam::{Affine3A, Mat4, Vec3};
use std::collections::{BTreeMap, HashMap};

/// The scene's named transformations, keyed by (kind letter, id).
#[derive(Default)]
pub struct Transforms {
    map: HashMap<(char, String), Affine3A>,
}

impl Transforms {
    /// Reads the top-level `<Transformations>` element, if any.
    ///
    /// Ids are unique per kind. A kind whose list repeats an id (a 2018 file
    /// defines `<Rotation id="1">` twice) is read as the course's index-based
    /// parsers read every list, `rN` being the N-th element of its kind, with a
    /// warning naming both lines; but only where that reading agrees with the
    /// ids for every other element (each one's id is its place in the list),
    /// since elsewhere the author's intent is unknowable: a duplicate there is
    /// an error.
    pub fn read(ctx: &mut Ctx<'_>, scene: &Node) -> Result<Transforms> {
        let mut t = Transforms::default();
        let Some(list) = scene.child("Transformations") else {
            return Ok(t);
        };
        let mut kinds: BTreeMap<char, Vec<Entry<'_>>> = BTreeMap::new();
        for node in &list.children {
            let letter = match node.name.as_str() {
                "Translation" => 't',
                "Scaling" => 's',
                "Rotation" => 'r',
                "Composite" => 'c',
                _ => continue, // left unread: reported as a warning
            };
            node.mark();
            let id = node
                .id()
                .ok_or_else(|| ctx.err(node.pos, format!("<{}> without id", node.name)))?
                .to_string();
            let matrix = read_step(ctx, node, letter)?;
            kinds
                .entry(letter)
                .or_default()
                .push(Entry { node, id, matrix });
        }
        for (letter, entries) in kinds {
            for (key, matrix) in resolve_ids(ctx, &entries)? {
                t.map.insert((letter, key), matrix);
            }
        }
        Ok(t)
    }

    /// Composes an object's `<Transformations>` list (`"r1 t1 s2"` → S2·T1·R1).
    pub fn compose(&self, ctx: &Ctx<'_>, node: &Node) -> Result<Affine3A> {
        let mut m = Affine3A::IDENTITY;
        for tok in tokens(node.text()) {
            let mut chars = tok.chars();
            let letter = chars.next().map(|c| c.to_ascii_lowercase()).unwrap_or(' ');
            let id = chars.as_str();
            if !matches!(letter, 't' | 's' | 'r' | 'c') || id.is_empty() {
                return Err(ctx.err_at(
                    node,
                    format!(
                        "bad transformation reference {tok:?} (expected t, s, r or c and an id)"
                    ),
                ));
            }
            let step = self.map.get(&(letter, id.to_string())).ok_or_else(|| {
                let kind = match letter {
                    't' => "Translation",
                    's' => "Scaling",
                    'r' => "Rotation",
                    _ => "Composite",
                };
                ctx.err_at(node, format!("{tok}: no {kind} with id {id}"))
            })?;
            m = *step * m;
        }
        Ok(m)
    }
}

/// One element of a `<Transformations>` kind, in file order.
struct Entry<'n> {
    node: &'n Node,
    id: String,
    matrix: Affine3A,
}

/// One kind's `(id, matrix)` pairs: by id when the ids are unique, else by
/// place in the list where that is what the ids mean (see [`Transforms::read`]).
fn resolve_ids(ctx: &mut Ctx<'_>, entries: &[Entry<'_>]) -> Result<Vec<(String, Affine3A)>> {
    let mut first: HashMap<&str, &Node> = HashMap::new();
    let mut repeats = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        if let Some(earlier) = first.get(e.id.as_str()) {
            repeats.push((i, *earlier));
        } else {
            first.insert(&e.id, e.node);
        }
    }
    if repeats.is_empty() {
        return Ok(entries.iter().map(|e| (e.id.clone(), e.matrix)).collect());
    }
    let positional = entries.iter().enumerate().all(|(i, e)| {
        e.id.trim().parse::<usize>() == Ok(i + 1) || repeats.iter().any(|&(r, _)| r == i)
    });
    for &(i, earlier) in &repeats {
        let e = &entries[i];
        let lines = format!("lines {} and {}", earlier.pos.line, e.node.pos.line);
        if !positional {
            return Err(ctx.err(
                e.node.pos,
                format!(
                    "duplicate {} ({lines}); the other ids of the list are not its \
                     places, so it cannot be read by position either",
                    e.node.label()
                ),
            ));
        }
        ctx.warn(
            e.node.pos,
            format!(
                "{} is defined again ({lines}); read by place in the list, as the \
                 course's index-based parsers do: the second is {} {}",
                e.node.label(),
                e.node.name,
                i + 1
            ),
        );
    }
    Ok(entries
        .iter()
        .enumerate()
        .map(|(i, e)| ((i + 1).to_string(), e.matrix))
        .collect())
}

/// The matrix of one `<Translation>`, `<Scaling>`, `<Rotation>` or `<Composite>`.
fn read_step(ctx: &Ctx<'_>, node: &Node, letter: char) -> Result<Affine3A> {
    Ok(match letter {
        't' => Affine3A::from_translation(ctx.vec3(node)?),
        's' => {
            let s = ctx.vec3(node)?;
            if s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
                return Err(ctx.err_at(node, "scaling by zero makes the object vanish"));
            }
            Affine3A::from_scale(s)
        }
        'r' => {
            let v = ctx.floats_n(node, 4)?;
            let axis = Vec3::new(v[1], v[2], v[3]);
            let axis = axis
                .try_normalize()
                .ok_or_else(|| ctx.err_at(node, "rotation axis is zero"))?;
            Affine3A::from_axis_angle(axis, v[0].to_radians())
        }
        _ => composite(ctx, node)?,
    })
}

/// 16 numbers, row-major; the last row must be `0 0 0 1` (affine).
fn composite(ctx: &Ctx<'_>, node: &Node) -> Result<Affine3A> {
    let v = ctx.floats_n(node, 16)?;
    let rows: [[f32; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| v[r * 4 + c]));
    let last = rows[3];
    if last[0].abs() > 1e-6
        || last[1].abs() > 1e-6
        || last[2].abs() > 1e-6
        || (last[3] - 1.0).abs() > 1e-6
    {
        return Err(ctx.err_at(
            node,
            "last row must be 0 0 0 1 (projective matrices are not supported)",
        ));
    }
    let m = Mat4::from_cols_array_2d(&rows).transpose();
    let a = Affine3A::from_mat4(m);
    if a.matrix3.determinant().abs() < 1e-20 {
        return Err(ctx.err_at(node, "matrix is singular"));
    }
    Ok(a)
}
