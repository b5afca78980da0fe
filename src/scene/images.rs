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

/// Bytes a decoded image may come to keep per texel besides its texels: its
/// mip levels (floats; together at most a third of the texel count, 12 bytes
/// each), built when a trilinear texture first reads it.
const MIP_BYTES_PER_TEXEL: u64 = 4;

/// Decoded images by canonical path, within a memory budget: each file's
/// decoding is estimated from its header before anything is allocated, and
/// refused when it would not fit in what the images decoded so far left.
pub struct ImageCache {
    map: HashMap<PathBuf, Arc<ImageData>>,
    /// Bytes the images may take in all (the command's `--max-memory`).
    budget: u64,
    /// Bytes the decoded images keep (texels and mip levels).
    used: u64,
}

impl Default for ImageCache {
    /// A cache with the default memory limit as its budget.
    fn default() -> Self {
        Self::with_budget(crate::memory::default_limit())
    }
}

impl ImageCache {
    /// An empty cache whose images may take `budget` bytes in all.
    pub fn with_budget(budget: u64) -> Self {
        ImageCache {
            map: HashMap::new(),
            budget,
            used: 0,
        }
    }

    /// The decoded image at `path`, decoding it on first use. Errors are plain
    /// messages; the caller adds the scene location.
    pub fn get(&mut self, path: &Path) -> Result<Arc<ImageData>, String> {
        let key = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if let Some(img) = self.map.get(&key) {
            return Ok(img.clone());
        }
        let img = Arc::new(decode(path, self.budget.saturating_sub(self.used))?);
        self.used = self.used.saturating_add(kept_bytes(&img));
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

    /// Sets aside `bytes` of the budget for a structure built from an image
    /// (`what`, e.g. an environment light's tables), refusing it when the
    /// images and what was set aside before leave less.
    pub fn reserve(&mut self, bytes: u64, what: &str) -> Result<(), String> {
        let left = self.budget.saturating_sub(self.used);
        if bytes > left {
            return Err(format!(
                "{what} needs about {}, and the memory limit leaves {} (--max-memory)",
                crate::memory::format_bytes(bytes),
                crate::memory::format_bytes(left)
            ));
        }
        self.used += bytes;
        Ok(())
    }

    /// Number of distinct files decoded.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}

/// Bytes `image` keeps: its texels and, at most, its mip levels.
fn kept_bytes(image: &ImageData) -> u64 {
    let texels = image.width as u64 * image.height as u64;
    (image.texels.bytes() as u64).saturating_add(texels.saturating_mul(MIP_BYTES_PER_TEXEL))
}

/// Refuses an image of `w × h` texels whose decoding needs `need` bytes
/// (estimated from its header) when only `budget` are left.
fn check_budget(path: &Path, (w, h): (u32, u32), need: u64, budget: u64) -> Result<(), String> {
    if need <= budget {
        return Ok(());
    }
    Err(format!(
        "image {} ({w}×{h}) needs about {} to decode, and the memory limit leaves {} for images (--max-memory)",
        path.display(),
        crate::memory::format_bytes(need),
        crate::memory::format_bytes(budget)
    ))
}

/// Decoded bytes any image file may come to without question (the image
/// decoder's own default cap).
const DECODE_CAP: u64 = 512 << 20;

/// Decoded bytes per byte of file beyond [`DECODE_CAP`]: deflate (PNG) packs
/// at most 1032 bytes into one and JPEG needs a few bits for every 8×8
/// block, so a complete file is never short of this; a truncated one
/// claiming a huge image would otherwise be decoded, its missing part as
/// grey, for tens of seconds.
const DECODED_BYTES_PER_FILE_BYTE: u64 = 1024;

/// Refuses a file of `w × h` texels decoding to `decoded` bytes when the
/// file is far too short to hold them ([`DECODED_BYTES_PER_FILE_BYTE`]).
fn check_plausible(path: &Path, (w, h): (u32, u32), decoded: u64) -> Result<(), String> {
    let file = std::fs::metadata(path).map_or(0, |m| m.len());
    let cap = DECODE_CAP.max(file.saturating_mul(DECODED_BYTES_PER_FILE_BYTE));
    if decoded <= cap {
        return Ok(());
    }
    Err(format!(
        "image {} claims {w}×{h} texels ({} decoded) but the file holds only {}: truncated or not an image",
        path.display(),
        crate::memory::format_bytes(decoded),
        crate::memory::format_bytes(file)
    ))
}

/// Decodes one image file, choosing the decoder by extension, with `budget`
/// bytes left for it: a file whose header promises more than that is
/// refused before its texels are allocated (a few hundred bytes of EXR
/// header can claim 2^30 texels).
pub fn decode(path: &Path, budget: u64) -> Result<ImageData, String> {
    if let Some(problem) = super::read::not_a_file(path) {
        return Err(format!("image file {} {problem}", path.display()));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext == "exr" {
        decode_exr(path, budget)
    } else {
        decode_with_image(path, budget)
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

fn decode_with_image(path: &Path, budget: u64) -> Result<ImageData, String> {
    use image::ImageDecoder as _;
    let mut reader = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| format!("cannot read image {}: {e}", path.display()))?;
    // The budget, not the decoder's default 512 MiB, bounds its allocations.
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(budget);
    reader.limits(limits);
    let cannot = |e: image::ImageError| format!("cannot decode image {}: {e}", path.display());
    let decoder = reader.into_decoder().map_err(cannot)?;
    let (w, h) = decoder.dimensions();
    check_size(path, w, h)?;
    // The decoder's buffer, then per texel the conversion to RGB, the
    // texels kept (the RGB bytes themselves for 8-bit files, floats
    // otherwise) and the mip levels.
    let per_texel: u64 =
        match decoder.color_type().bytes_per_pixel() / decoder.color_type().channel_count() {
            1 => 3,
            2 => 6 + 12,
            _ => 12 + 12,
        } + MIP_BYTES_PER_TEXEL;
    let need = decoder
        .total_bytes()
        .saturating_add((w as u64 * h as u64).saturating_mul(per_texel));
    check_budget(path, (w, h), need, budget)?;
    check_plausible(path, (w, h), decoder.total_bytes())?;
    let img = image::DynamicImage::from_decoder(decoder).map_err(cannot)?;
    let hdr = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let texels = if hdr {
        let rgb = img.into_rgb32f();
        Texels::Floats(rgb.into_raw())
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
            rgb.pixels()
                .map(|p| Vec3::new(p.0[0] as f32, p.0[1] as f32, p.0[2] as f32) / 257.0)
                .collect()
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

fn decode_exr(path: &Path, budget: u64) -> Result<ImageData, String> {
    use exr::prelude::*;
    // The largest layer the header declares: the one read is no larger.
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| format!("cannot decode EXR {}: {e}", path.display()))?;
    let (w, h) = meta
        .headers
        .iter()
        .map(|h| h.layer_size)
        .max_by_key(|s| s.0 as u64 * s.1 as u64)
        .map_or((0, 0), |s| (s.0, s.1));
    let (w, h) = (
        u32::try_from(w).unwrap_or(u32::MAX),
        u32::try_from(h).unwrap_or(u32::MAX),
    );
    check_size(path, w, h)?;
    // Float texels and their mip levels.
    let need = (w as u64 * h as u64).saturating_mul(12 + MIP_BYTES_PER_TEXEL);
    check_budget(path, (w, h), need, budget)?;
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
            // Zeroed floats come from the system untouched (`calloc`): a
            // header that lies about the size costs no memory until the
            // decoder finds the texels missing.
            (size.0, vec![0.0f32; 3 * n])
        },
        |px: &mut (usize, Vec<f32>), pos: Vec2<usize>, (r, g, b, _a): (f32, f32, f32, f32)| {
            let (w, data) = px;
            let at = 3 * (pos.1 * *w + pos.0);
            if let Some(t) = data.get_mut(at..at + 3) {
                t.copy_from_slice(&[r, g, b]);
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
