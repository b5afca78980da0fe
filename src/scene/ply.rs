//! A PLY reader for triangle meshes: ASCII and binary (little and big endian).
//!
//! Reads `vertex` positions `x y z`, optional normals `nx ny nz` and texture
//! coordinates (`u v`, `s t` or `texture_u texture_v`), and the `face` list
//! (`vertex_indices` or `vertex_index`, any integer count and index types).
//! Polygons with more than three corners are fan-triangulated. Other elements
//! and properties are skipped. Counts from the header are checked against the
//! file length before anything is allocated; every index is checked.

use glam::{Vec2, Vec3};

/// A mesh as a PLY file holds it; every index is `< positions.len()`.
#[derive(Clone, Debug, Default)]
pub struct PlyMesh {
    pub positions: Vec<Vec3>,
    /// Empty, or one per vertex.
    pub normals: Vec<Vec3>,
    /// Empty, or one per vertex.
    pub uvs: Vec<Vec2>,
    pub triangles: Vec<[u32; 3]>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Clone, Debug)]
enum PropKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    kind: PropKind,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// Reads values one by one, from ASCII tokens or binary data.
enum Source<'a> {
    Ascii {
        tokens: std::str::SplitAsciiWhitespace<'a>,
    },
    Binary {
        data: &'a [u8],
        pos: usize,
        big: bool,
    },
}

impl Source<'_> {
    fn remaining_hint(&self) -> usize {
        match self {
            // Each ASCII value takes at least 2 bytes ("0 "), checked on the whole body.
            Source::Ascii { .. } => usize::MAX,
            Source::Binary { data, pos, .. } => data.len() - pos,
        }
    }

    fn read(&mut self, ty: Scalar) -> Result<f64, String> {
        match self {
            Source::Ascii { tokens } => {
                let t = tokens
                    .next()
                    .ok_or("file ends before the header's counts are reached")?;
                t.parse::<f64>().map_err(|_| format!("bad number {t:?}"))
            }
            Source::Binary { data, pos, big } => {
                let n = ty.size();
                let bytes = data
                    .get(*pos..*pos + n)
                    .ok_or("file is shorter than its header claims")?;
                *pos += n;
                let mut b = [0u8; 8];
                b[..n].copy_from_slice(bytes);
                if *big {
                    b[..n].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => b[0] as i8 as f64,
                    Scalar::U8 => b[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(b),
                })
            }
        }
    }
}

/// Largest polygon accepted (corner count of one face).
const MAX_POLYGON: usize = 1 << 16;

/// Parses a whole PLY file. Errors are plain messages (the caller names the file).
pub fn parse(bytes: &[u8]) -> Result<PlyMesh, String> {
    let (format, elements, body_start) = parse_header(bytes)?;
    let body = &bytes[body_start..];
    let mut src = match format {
        Format::Ascii => {
            let text = std::str::from_utf8(body).map_err(|_| "ASCII body is not valid text")?;
            // Each value needs at least one byte and one separator.
            let min_values: usize = elements
                .iter()
                .map(|e| e.count.saturating_mul(e.props.len()))
                .fold(0usize, usize::saturating_add);
            if min_values > text.len().div_ceil(2) + 1 {
                return Err(format!(
                    "header claims {min_values} values but the body has only {} bytes",
                    text.len()
                ));
            }
            Source::Ascii {
                tokens: text.split_ascii_whitespace(),
            }
        }
        Format::LittleEndian | Format::BigEndian => {
            let min_bytes: usize = elements
                .iter()
                .map(|e| {
                    let per: usize = e
                        .props
                        .iter()
                        .map(|p| match p.kind {
                            PropKind::Scalar(s) => s.size(),
                            PropKind::List { count, .. } => count.size(),
                        })
                        .sum();
                    e.count.saturating_mul(per)
                })
                .fold(0usize, usize::saturating_add);
            if min_bytes > body.len() {
                return Err(format!(
                    "file is shorter than its header claims ({} body bytes, at least {min_bytes} needed)",
                    body.len()
                ));
            }
            Source::Binary {
                data: body,
                pos: 0,
                big: format == Format::BigEndian,
            }
        }
    };

    let mut mesh = PlyMesh::default();
    for el in &elements {
        match el.name.as_str() {
            "vertex" => read_vertices(&mut src, el, &mut mesh)?,
            "face" => read_faces(&mut src, el, &mut mesh)?,
            _ => skip_element(&mut src, el)?,
        }
    }
    let n = mesh.positions.len();
    let out_of_range = mesh
        .triangles
        .iter()
        .enumerate()
        .find_map(|(k, t)| t.iter().find(|&&i| i as usize >= n).map(|&i| (k, i)));
    if let Some((k, bad)) = out_of_range {
        return Err(format!(
            "element face: triangle {k} has vertex index {bad}, out of range ({n} vertices)"
        ));
    }
    Ok(mesh)
}

fn parse_header(bytes: &[u8]) -> Result<(Format, Vec<Element>, usize), String> {
    if !bytes.starts_with(b"ply") {
        return Err("not a PLY file (no 'ply' magic)".into());
    }
    let mut pos = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut line_no = 0;
    loop {
        let rest = &bytes[pos..];
        let nl = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or("header has no end_header line")?;
        let line = std::str::from_utf8(&rest[..nl])
            .map_err(|_| format!("header line {} is not text", line_no + 1))?
            .trim();
        pos += nl + 1;
        line_no += 1;
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        let bad = || format!("header line {line_no}: cannot read {line:?}");
        match words.as_slice() {
            ["ply"] if line_no == 1 => {}
            _ if line_no == 1 => return Err("not a PLY file (no 'ply' magic)".into()),
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, _version] => {
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::LittleEndian,
                    "binary_big_endian" => Format::BigEndian,
                    _ => return Err(format!("header line {line_no}: unknown format {f:?}")),
                })
            }
            ["element", name, count] => elements.push(Element {
                name: (*name).to_string(),
                count: count.parse().map_err(|_| bad())?,
                props: Vec::new(),
            }),
            ["property", "list", c, i, name] => {
                let kind = PropKind::List {
                    count: Scalar::parse(c).ok_or_else(bad)?,
                    item: Scalar::parse(i).ok_or_else(bad)?,
                };
                elements.last_mut().ok_or_else(bad)?.props.push(Property {
                    name: (*name).to_string(),
                    kind,
                });
            }
            ["property", ty, name] => {
                let kind = PropKind::Scalar(Scalar::parse(ty).ok_or_else(bad)?);
                elements.last_mut().ok_or_else(bad)?.props.push(Property {
                    name: (*name).to_string(),
                    kind,
                });
            }
            ["end_header"] => break,
            _ => return Err(bad()),
        }
    }
    let format = format.ok_or("header has no format line")?;
    Ok((format, elements, pos))
}

fn find(el: &Element, names: &[&str]) -> Option<usize> {
    el.props
        .iter()
        .position(|p| names.contains(&p.name.as_str()))
}

fn read_vertices(src: &mut Source<'_>, el: &Element, mesh: &mut PlyMesh) -> Result<(), String> {
    let (Some(x), Some(y), Some(z)) = (find(el, &["x"]), find(el, &["y"]), find(el, &["z"])) else {
        return Err("vertex element lacks x, y or z".into());
    };
    let normal = match (find(el, &["nx"]), find(el, &["ny"]), find(el, &["nz"])) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let uv = match (
        find(el, &["u", "s", "texture_u", "texture_s"]),
        find(el, &["v", "t", "texture_v", "texture_t"]),
    ) {
        (Some(a), Some(b)) => Some([a, b]),
        _ => None,
    };
    let cap = el.count.min(src.remaining_hint());
    mesh.positions = Vec::with_capacity(cap);
    if normal.is_some() {
        mesh.normals = Vec::with_capacity(cap);
    }
    if uv.is_some() {
        mesh.uvs = Vec::with_capacity(cap);
    }
    let mut vals = vec![0f64; el.props.len()];
    for vi in 0..el.count {
        for (k, p) in el.props.iter().enumerate() {
            vals[k] = match p.kind {
                PropKind::Scalar(s) => src.read(s)?,
                PropKind::List { count, item } => {
                    skip_list(src, count, item)?;
                    0.0
                }
            };
        }
        let p = Vec3::new(vals[x] as f32, vals[y] as f32, vals[z] as f32);
        if !p.is_finite() {
            return Err(format!("vertex {vi} has a non-finite coordinate"));
        }
        mesh.positions.push(p);
        if let Some([a, b, c]) = normal {
            let n = Vec3::new(vals[a] as f32, vals[b] as f32, vals[c] as f32);
            mesh.normals.push(n.try_normalize().unwrap_or(Vec3::ZERO));
        }
        if let Some([a, b]) = uv {
            let t = Vec2::new(vals[a] as f32, vals[b] as f32);
            if !t.is_finite() {
                return Err(format!("vertex {vi} has a non-finite texture coordinate"));
            }
            mesh.uvs.push(t);
        }
    }
    // Normals that were all zero or non-finite are worthless: compute them instead.
    if mesh.normals.contains(&Vec3::ZERO) {
        mesh.normals.clear();
    }
    Ok(())
}

fn list_len(src: &mut Source<'_>, count: Scalar) -> Result<usize, String> {
    let n = src.read(count)?;
    if !(0.0..=MAX_POLYGON as f64).contains(&n) || n.fract() != 0.0 {
        return Err(format!("bad list length {n}"));
    }
    Ok(n as usize)
}

fn skip_list(src: &mut Source<'_>, count: Scalar, item: Scalar) -> Result<(), String> {
    for _ in 0..list_len(src, count)? {
        src.read(item)?;
    }
    Ok(())
}

fn read_faces(src: &mut Source<'_>, el: &Element, mesh: &mut PlyMesh) -> Result<(), String> {
    let idx =
        find(el, &["vertex_indices", "vertex_index"]).ok_or("face element lacks vertex_indices")?;
    mesh.triangles = Vec::with_capacity(el.count.min(src.remaining_hint()));
    let mut poly: Vec<u32> = Vec::new();
    for fi in 0..el.count {
        for (k, p) in el.props.iter().enumerate() {
            match p.kind {
                PropKind::Scalar(s) => {
                    src.read(s)?;
                }
                PropKind::List { count, item } if k == idx => {
                    poly.clear();
                    for _ in 0..list_len(src, count)? {
                        let v = src.read(item)?;
                        if v < 0.0 || v.fract() != 0.0 || v > u32::MAX as f64 {
                            return Err(format!("face {fi}: bad vertex index {v}"));
                        }
                        poly.push(v as u32);
                    }
                }
                PropKind::List { count, item } => skip_list(src, count, item)?,
            }
        }
        if poly.len() < 3 {
            return Err(format!(
                "face {fi} has {} corners (need at least 3)",
                poly.len()
            ));
        }
        for k in 1..poly.len() - 1 {
            mesh.triangles.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    Ok(())
}

fn skip_element(src: &mut Source<'_>, el: &Element) -> Result<(), String> {
    if el.props.is_empty() {
        return Ok(()); // nothing to read, however large the count
    }
    for _ in 0..el.count {
        for p in &el.props {
            match p.kind {
                PropKind::Scalar(s) => {
                    src.read(s)?;
                }
                PropKind::List { count, item } => skip_list(src, count, item)?,
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII_QUAD: &str = "ply\nformat ascii 1.0\ncomment hi\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\nelement face 1\nproperty list uint8 int32 vertex_index\nend_header\n0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n4 0 1 2 3\n";

    #[test]
    fn ascii_quad_is_fan_triangulated_with_st() {
        let m = parse(ASCII_QUAD.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.uvs[2], Vec2::new(1.0, 1.0));
        assert!(m.normals.is_empty());
    }

    #[test]
    fn texture_u_names_other_elements_and_extra_list_properties() {
        let src = "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty float texture_u\nproperty float texture_v\nelement face 1\nproperty uchar flags\nproperty list uchar uint vertex_indices\nproperty list uchar float texcoord\nelement edge 1\nproperty int a\nproperty int b\nend_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n7 3 2 1 0 2 0.5 0.5\n0 1\n";
        let m = parse(src.as_bytes()).unwrap();
        assert_eq!(m.triangles, vec![[2, 1, 0]]);
        assert_eq!(m.uvs[2], Vec2::new(0.0, 1.0));
        let two_corners = src.replace("7 3 2 1 0", "7 2 2 1");
        assert!(parse(two_corners.as_bytes()).is_err());
    }

    fn binary(big: bool, truncate: usize) -> Vec<u8> {
        let fmt = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut out = format!(
            "ply\nformat {fmt} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
        )
        .into_bytes();
        let f = |v: f32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        for p in [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]] {
            for c in p {
                out.extend(f(c));
            }
            for c in [0.0, 0.0, 1.0] {
                out.extend(f(c));
            }
        }
        out.push(3);
        for i in [0u32, 1, 2] {
            out.extend(if big {
                i.to_be_bytes()
            } else {
                i.to_le_bytes()
            });
        }
        out.truncate(out.len() - truncate);
        out
    }

    #[test]
    fn binary_both_endians_agree() {
        for big in [false, true] {
            let m = parse(&binary(big, 0)).unwrap();
            assert_eq!(m.positions[2], Vec3::new(0.0, 3.0, 0.0), "big={big}");
            assert_eq!(m.normals[1], Vec3::Z);
            assert_eq!(m.triangles, vec![[0, 1, 2]]);
        }
    }

    #[test]
    fn short_or_lying_files_are_errors() {
        assert!(parse(&binary(false, 1)).unwrap_err().contains("shorter"));
        let huge = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        assert!(parse(huge.as_bytes()).unwrap_err().contains("shorter"));
        let bad_index = ASCII_QUAD.replace("4 0 1 2 3", "3 0 1 9");
        assert!(
            parse(bad_index.as_bytes())
                .unwrap_err()
                .contains("out of range")
        );
        assert!(parse(b"plx\n").is_err());
        assert!(parse(b"ply\nformat ascii 1.0\n").is_err());
    }
}
