//! Typed getters over the XML tree: numbers, vectors, booleans and required
//! children, each failing with a located [`SceneError`]. Reading a child marks
//! it, so what is left unread can be reported.

use super::error::{SceneError, Warning};
use super::xml::{Document, Node, Pos, tokens};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The state of one scene file being read.
pub struct Ctx<'d> {
    pub doc: &'d Document,
    /// The scene file's folder: relative asset paths resolve against it.
    pub dir: PathBuf,
    pub warnings: Vec<Warning>,
    /// Bytes the scene's decoded images may take in all.
    pub image_budget: u64,
}

pub type Result<T> = std::result::Result<T, SceneError>;

impl<'d> Ctx<'d> {
    pub fn new(doc: &'d Document) -> Self {
        let dir = doc.file.parent().map(Path::to_path_buf).unwrap_or_default();
        Ctx {
            doc,
            dir,
            warnings: Vec::new(),
            image_budget: crate::memory::default_limit(),
        }
    }

    /// An error located at `pos`.
    pub fn err(&self, pos: Pos, message: impl Into<String>) -> SceneError {
        self.doc.error(pos, message)
    }

    /// An error about `node`'s content, prefixed with the element label.
    pub fn err_at(&self, node: &Node, message: impl std::fmt::Display) -> SceneError {
        self.err(node.text_pos, format!("{}: {message}", node.full_label()))
    }

    pub fn warn(&mut self, pos: Pos, message: impl Into<String>) {
        self.warnings.push(Warning {
            location: self.doc.loc(pos),
            message: message.into(),
        });
    }

    /// Child `name` of `parent`, which must exist.
    pub fn req<'n>(&self, parent: &'n Node, name: &str) -> Result<&'n Node> {
        parent
            .child(name)
            .ok_or_else(|| self.err(parent.pos, format!("{}: missing <{name}>", parent.label())))
    }

    /// All numbers in `node`'s text (finite floats; commas allowed as separators).
    pub fn floats(&self, node: &Node) -> Result<Vec<f32>> {
        tokens(node.text())
            .map(|t| parse_f32(t).ok_or_else(|| self.err_at(node, format!("bad number {t:?}"))))
            .collect()
    }

    /// Exactly `n` numbers.
    pub fn floats_n(&self, node: &Node, n: usize) -> Result<Vec<f32>> {
        let v = self.floats(node)?;
        if v.len() != n {
            return Err(self.err_at(node, format!("expected {n} numbers, found {}", v.len())));
        }
        Ok(v)
    }

    pub fn f32(&self, node: &Node) -> Result<f32> {
        Ok(self.floats_n(node, 1)?[0])
    }

    pub fn vec3(&self, node: &Node) -> Result<Vec3> {
        let v = self.floats_n(node, 3)?;
        Ok(Vec3::new(v[0], v[1], v[2]))
    }

    /// Integers (signed) in `node`'s text.
    pub fn ints(&self, node: &Node) -> Result<Vec<i64>> {
        tokens(node.text())
            .map(|t| parse_int(t).ok_or_else(|| self.err_at(node, format!("bad integer {t:?}"))))
            .collect()
    }

    /// A single non-negative integer.
    pub fn u32(&self, node: &Node) -> Result<u32> {
        let v = self.ints(node)?;
        match v.as_slice() {
            [x] if (0..=u32::MAX as i64).contains(x) => Ok(*x as u32),
            [x] => Err(self.err_at(node, format!("{x} is out of range"))),
            _ => Err(self.err_at(node, format!("expected one integer, found {}", v.len()))),
        }
    }

    /// `true`/`false` (also `1`/`0`, `yes`/`no`), case-insensitive.
    pub fn bool_text(&self, pos: Pos, what: &str, s: &str) -> Result<bool> {
        parse_bool(s)
            .ok_or_else(|| self.err(pos, format!("{what}: expected true or false, found {s:?}")))
    }

    pub fn bool(&self, node: &Node) -> Result<bool> {
        self.bool_text(node.text_pos, &node.label(), node.text())
    }

    /// Optional boolean attribute.
    pub fn attr_bool(&self, node: &Node, name: &str) -> Result<Option<bool>> {
        match node.attr(name) {
            None => Ok(None),
            Some(a) => self
                .bool_text(a.pos, &format!("{} {name}", node.label()), a.value.trim())
                .map(Some),
        }
    }

    /// Optional numeric attribute.
    pub fn attr_f32(&self, node: &Node, name: &str) -> Result<Option<f32>> {
        match node.attr(name) {
            None => Ok(None),
            Some(a) => parse_f32(a.value.trim()).map(Some).ok_or_else(|| {
                self.err(
                    a.pos,
                    format!("{} {name}: bad number {:?}", node.label(), a.value),
                )
            }),
        }
    }

    /// Optional integer attribute (may be negative).
    pub fn attr_int(&self, node: &Node, name: &str) -> Result<Option<i64>> {
        match node.attr(name) {
            None => Ok(None),
            Some(a) => parse_int(a.value.trim()).map(Some).ok_or_else(|| {
                self.err(
                    a.pos,
                    format!("{} {name}: bad integer {:?}", node.label(), a.value),
                )
            }),
        }
    }

    /// Optional child read as one number.
    pub fn opt_f32(&self, parent: &Node, name: &str) -> Result<Option<f32>> {
        parent.child(name).map(|n| self.f32(n)).transpose()
    }

    pub fn opt_vec3(&self, parent: &Node, name: &str) -> Result<Option<Vec3>> {
        parent.child(name).map(|n| self.vec3(n)).transpose()
    }

    /// Resolves a path written in the scene against the scene's folder.
    pub fn path(&self, written: &str) -> PathBuf {
        let p = Path::new(written.trim());
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }

    /// Resolves an asset path and checks that the file exists. A path written
    /// with Windows separators (`textures\\a.jpg`) is retried with `/`.
    pub fn existing_file(&self, pos: Pos, what: &str, written: &str) -> Result<PathBuf> {
        let p = self.path(written);
        let alt = self.path(&written.replace('\\', "/"));
        if p.is_file() {
            Ok(p)
        } else if alt.is_file() {
            Ok(alt)
        } else {
            let problem = not_a_file(&p).unwrap_or("not found");
            Err(self.err(pos, format!("{what}: file {} {problem}", p.display())))
        }
    }
}

/// Why `p` cannot be read as an asset file, or `None` for a regular file.
/// Looks at the metadata only: a FIFO is never opened (which would block).
pub fn not_a_file(p: &Path) -> Option<&'static str> {
    match std::fs::metadata(p) {
        Ok(m) if m.is_file() => None,
        Ok(m) if m.is_dir() => Some("is a folder, not a file"),
        Ok(_) => Some("is not a regular file (a FIFO, socket or device)"),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Some("not found"),
        Err(_) => Some("cannot be read (permission denied?)"),
    }
}

/// A finite `f32` in any form Rust accepts (`1e+05`, `-0.000000`, `7.7898e-009`).
pub fn parse_f32(t: &str) -> Option<f32> {
    let v: f32 = t.trim().parse().ok()?;
    v.is_finite().then_some(v)
}

/// An integer, also written as a float with no fraction (`3.0`).
pub fn parse_int(t: &str) -> Option<i64> {
    let t = t.trim();
    if let Ok(v) = t.parse::<i64>() {
        return Some(v);
    }
    let f: f64 = t.parse().ok()?;
    (f.is_finite() && f.fract() == 0.0 && f.abs() < 9.0e15).then_some(f as i64)
}

pub fn parse_bool(s: &str) -> Option<bool> {
    match s.trim().to_ascii_lowercase().as_str() {
        "true" | "1" | "yes" => Some(true),
        "false" | "0" | "no" => Some(false),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_real_file_spellings() {
        assert_eq!(parse_f32("1e+05"), Some(1e5));
        assert_eq!(parse_f32("-0.000000"), Some(-0.0));
        assert_eq!(parse_f32("7.7898e-009"), Some(7.7898e-9));
        assert_eq!(parse_f32("nan"), None);
        assert_eq!(parse_f32("inf"), None);
        assert_eq!(parse_f32("1e39"), None);
        assert_eq!(parse_f32("1.2.3"), None);
        assert_eq!(parse_int("-3"), Some(-3));
        assert_eq!(parse_int("4.0"), Some(4));
        assert_eq!(parse_int("4.5"), None);
        let t: Vec<_> = tokens("1, 2,3\t4\r\n5").collect();
        assert_eq!(t, ["1", "2", "3", "4", "5"]);
    }
}
