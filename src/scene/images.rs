//! Decoding image files into [`ImageData`], each file once per scene.
//!
//! PNG and JPEG (8-bit: texels 0–255; 16-bit PNG is scaled to 0–255 too) and
//! Radiance HDR through `image`, OpenEXR through `exr` (linear floats, RGB of the
//! first layer that has R, G and B). Images larger than [`MAX_IMAGE_SIDE`] per
//! side are refused.

use super::error::SceneError;
use super::read::Ctx;
use super::xml::Node;
use crate::texture::{ImageData, Texels};
use glam::Vec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Largest accepted image width or height.
pub const MAX_IMAGE_SIDE: u32 = 32768;

/// Decoded images by canonical path.
#[derive(Default)]
pub struct ImageCache {
    map: HashMap<PathBuf, Arc<ImageData>>,
}

impl ImageCache {
    /// The decoded image at `path`, decoding it on first use. Errors are plain
    /// messages; the caller adds the scene location.
    pub fn get(&mut self, path: &Path) -> Result<Arc<ImageData>, String> {
        let key = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if let Some(img) = self.map.get(&key) {
            return Ok(img.clone());
        }
        let img = Arc::new(decode(path)?);
        self.map.insert(key, img.clone());
        Ok(img)
    }

    /// Like [`get`](Self::get), for the scene builders: errors are located at
    /// `node`, and a warning (at `node`, once per file) flags a JPEG that
    /// seems truncated, which the decoder would otherwise fill with grey in
    /// silence.
    pub fn load(
        &mut self,
        ctx: &mut Ctx<'_>,
        node: &Node,
        path: &Path,
    ) -> Result<Arc<ImageData>, SceneError> {
        let first = !self
            .map
            .contains_key(&path.canonicalize().unwrap_or_else(|_| path.to_path_buf()));
        let img = self.get(path).map_err(|m| ctx.err_at(node, m))?;
        if first && looks_truncated_jpeg(path) {
            ctx.warn(
                node.text_pos,
                format!(
                    "{}: JPEG {} has no end-of-image marker (truncated?); missing parts decode as grey",
                    node.full_label(),
                    path.display()
                ),
            );
        }
        Ok(img)
    }

    /// Number of distinct files decoded.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}

/// Decodes one image file, choosing the decoder by extension.
pub fn decode(path: &Path) -> Result<ImageData, String> {
    if let Some(problem) = super::read::not_a_file(path) {
        return Err(format!("image file {} {problem}", path.display()));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext == "exr" {
        decode_exr(path)
    } else {
        decode_with_image(path)
    }
}

/// True for a `.jpg`/`.jpeg` file whose last bytes (after trailing zero or
/// whitespace padding) are not the end-of-image marker `FF D9`.
fn looks_truncated_jpeg(path: &Path) -> bool {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("jpg" | "jpeg")) {
        return false;
    }
    let Ok(bytes) = std::fs::read(path) else {
        return false;
    };
    let end = bytes
        .iter()
        .rposition(|&b| !matches!(b, 0 | b' ' | b'\n' | b'\r' | b'\t'))
        .map_or(0, |i| i + 1);
    !bytes[..end].ends_with(&[0xFF, 0xD9])
}

fn check_size(path: &Path, w: u32, h: u32) -> Result<(), String> {
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(format!(
            "image {} has unusable size {w}×{h} (1..={MAX_IMAGE_SIDE} per side)",
            path.display()
        ));
    }
    Ok(())
}

fn decode_with_image(path: &Path) -> Result<ImageData, String> {
    let reader = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| format!("cannot read image {}: {e}", path.display()))?;
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| format!("cannot decode image {}: {e}", path.display()))?;
    check_size(path, w, h)?;
    let img = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| format!("cannot read image {}: {e}", path.display()))?
        .decode()
        .map_err(|e| format!("cannot decode image {}: {e}", path.display()))?;
    let hdr = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let texels = if hdr {
        let rgb = img.into_rgb32f();
        Texels::Floats(rgb.pixels().map(|p| Vec3::from(p.0)).collect())
    } else {
        let is16 = matches!(
            img,
            image::DynamicImage::ImageLuma16(_)
                | image::DynamicImage::ImageLumaA16(_)
                | image::DynamicImage::ImageRgb16(_)
                | image::DynamicImage::ImageRgba16(_)
        );
        if is16 {
            let rgb = img.into_rgb16();
            Texels::Floats(
                rgb.pixels()
                    .map(|p| Vec3::new(p.0[0] as f32, p.0[1] as f32, p.0[2] as f32) / 257.0)
                    .collect(),
            )
        } else {
            Texels::Bytes(img.into_rgb8().into_raw())
        }
    };
    Ok(ImageData {
        path: path.to_path_buf(),
        width: w,
        height: h,
        texels,
        hdr,
    })
}

fn decode_exr(path: &Path) -> Result<ImageData, String> {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |size: Vec2<usize>, _: &RgbaChannels| {
            // Refuse to allocate for absurd headers; check_size reports them below.
            let side = MAX_IMAGE_SIDE as usize;
            let n = if size.0 <= side && size.1 <= side {
                size.0 * size.1
            } else {
                0
            };
            (size.0, vec![glam::Vec3::ZERO; n])
        },
        |px: &mut (usize, Vec<glam::Vec3>),
         pos: Vec2<usize>,
         (r, g, b, _a): (f32, f32, f32, f32)| {
            let (w, data) = px;
            if let Some(t) = data.get_mut(pos.1 * *w + pos.0) {
                *t = glam::Vec3::new(r, g, b);
            }
        },
    )
    .map_err(|e| format!("cannot decode EXR {}: {e}", path.display()))?;
    let size = image.layer_data.size;
    let (w, h) = (size.0 as u32, size.1 as u32);
    check_size(path, w, h)?;
    let texels = Texels::Floats(image.layer_data.channel_data.pixels.1);
    Ok(ImageData {
        path: path.to_path_buf(),
        width: w,
        height: h,
        texels,
        hdr: true,
    })
}
