//! Output files: 8-bit PNG, PPM and JPEG, linear float EXR and Radiance HDR.
//!
//! Every file is written whole or not at all: the bytes go to a hidden
//! temporary file in the destination folder, which is renamed over the final
//! name only after it was written and flushed. On any error the temporary file
//! is removed and the destination is untouched.
//!
//! What an `ImageName` produces (course 2019 hw5, 2022 hw5):
//! - `name.png`: tonemapped with the camera's `<Tonemap>`, else the radiance
//!   values clamped to `[0, 255]` and truncated (no gamma); `name.jpg` the same
//!   pixels; `name.ppm` (binary P6, what the 2019 hw0 and 2024 hw1 scenes
//!   name) the same pixels plus `name.png` beside it (the 2024 text asks for
//!   PNG output while its example names a .ppm);
//! - `name.exr` / `name.hdr`: the linear radiance, no clamping or gamma, plus the
//!   tonemapped `name.png` beside it (with [`DEFAULT_TONEMAP`] when the camera
//!   has no `<Tonemap>`).

use super::tonemap::to_ldr;
use super::{Gamma, Tonemap};
use glam::Vec3;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The tone mapping of the PNG that accompanies an HDR output when the camera gives none.
pub const DEFAULT_TONEMAP: Tonemap = Tonemap {
    key: 0.18,
    burn_percent: 1.0,
    saturation: 1.0,
    gamma: Gamma::Power(2.2),
};

/// Errors while writing output images.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{}: unsupported output format (use .png, .ppm, .jpg, .exr or .hdr)", .0.display())]
    UnsupportedFormat(PathBuf),
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("{}: {message}", path.display())]
    Encode { path: PathBuf, message: String },
    #[error("image buffer holds {got} pixels, {width}×{height} needs {want}", want = (*.width as usize) * (*.height as usize))]
    Size { width: u32, height: u32, got: usize },
}

/// The file formats Ember writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    Png,
    /// Binary PPM (P6), 8 bits per channel.
    Ppm,
    Jpeg,
    Exr,
    Hdr,
}

impl OutputFormat {
    /// The format of an image name, by its extension (case-insensitive).
    pub fn from_name(name: &Path) -> Result<Self, OutputError> {
        let ext = name
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(OutputFormat::Png),
            Some("ppm") => Ok(OutputFormat::Ppm),
            Some("jpg" | "jpeg") => Ok(OutputFormat::Jpeg),
            Some("exr") => Ok(OutputFormat::Exr),
            Some("hdr") => Ok(OutputFormat::Hdr),
            _ => Err(OutputError::UnsupportedFormat(name.to_path_buf())),
        }
    }
}

/// Writes the image for `image_name` (resolved against `out_dir`; folders are not
/// created) and returns the files written. `pixels` is linear radiance,
/// row-major from the top-left, `width × height` of them.
pub fn write_image(
    out_dir: &Path,
    image_name: &str,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    tonemap: Option<&Tonemap>,
) -> Result<Vec<PathBuf>, OutputError> {
    if pixels.len() != width as usize * height as usize {
        return Err(OutputError::Size {
            width,
            height,
            got: pixels.len(),
        });
    }
    let path = out_dir.join(image_name);
    let format = OutputFormat::from_name(&path)?;
    let mut written = Vec::new();
    match format {
        OutputFormat::Png => {
            write_png(&path, width, height, &to_ldr(pixels, tonemap))?;
        }
        OutputFormat::Ppm => {
            // The 2024 text asks for PNG files while its example names a .ppm:
            // write both, the same pixels.
            let ldr = to_ldr(pixels, tonemap);
            write_ppm(&path, width, height, &ldr)?;
            written.push(path.clone());
            let png = path.with_extension("png");
            write_png(&png, width, height, &ldr)?;
            written.push(png);
            return Ok(written);
        }
        OutputFormat::Jpeg => {
            write_jpeg(&path, width, height, &to_ldr(pixels, tonemap))?;
        }
        OutputFormat::Exr | OutputFormat::Hdr => {
            if format == OutputFormat::Exr {
                write_exr(&path, width, height, pixels)?;
            } else {
                write_hdr(&path, width, height, pixels)?;
            }
            written.push(path.clone());
            let png = path.with_extension("png");
            let tm = tonemap.unwrap_or(&DEFAULT_TONEMAP);
            write_png(&png, width, height, &to_ldr(pixels, Some(tm)))?;
            written.push(png);
            return Ok(written);
        }
    }
    written.push(path);
    Ok(written)
}

/// Writes 8-bit RGB (`width × height × 3` bytes, row-major) as a PNG, atomically.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    check_rgb_len(width, height, rgb)?;
    atomic_write(path, |file| {
        let mut w = BufWriter::new(file);
        let encoder = image::codecs::png::PngEncoder::new(&mut w);
        image::ImageEncoder::write_image(
            encoder,
            rgb,
            width,
            height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())
    })
}

/// Writes 8-bit RGB (`width × height × 3` bytes, row-major) as a binary PPM
/// (P6, maxval 255), atomically.
pub fn write_ppm(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    check_rgb_len(width, height, rgb)?;
    atomic_write(path, |file| {
        let mut w = BufWriter::new(file);
        write!(w, "P6\n{width} {height}\n255\n").map_err(|e| e.to_string())?;
        w.write_all(rgb).map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())
    })
}

/// Writes 8-bit RGB as a JPEG (quality 95), atomically.
pub fn write_jpeg(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    check_rgb_len(width, height, rgb)?;
    atomic_write(path, |file| {
        let mut w = BufWriter::new(file);
        let encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut w, 95);
        image::ImageEncoder::write_image(
            encoder,
            rgb,
            width,
            height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())
    })
}

fn check_rgb_len(width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    if rgb.len() != width as usize * height as usize * 3 {
        return Err(OutputError::Size {
            width,
            height,
            got: rgb.len() / 3,
        });
    }
    Ok(())
}

/// Writes linear RGB as a 32-bit float EXR (no clamping, no gamma), atomically.
pub fn write_exr(path: &Path, width: u32, height: u32, pixels: &[Vec3]) -> Result<(), OutputError> {
    atomic_write_path(path, |tmp| {
        let w = width as usize;
        exr::prelude::write_rgb_file(tmp, w, height as usize, |x, y| {
            let p = pixels[y * w + x];
            (p.x, p.y, p.z)
        })
        .map_err(|e| e.to_string())
    })
}

/// Writes linear RGB as a 16-bit half-float EXR, atomically: half the size of
/// [`write_exr`], ~3 significant digits; values beyond the half range (65504)
/// are clamped to it, NaN becomes 0.
pub fn write_exr_half(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[Vec3],
) -> Result<(), OutputError> {
    use exr::prelude::f16;
    let half = |x: f32| {
        if x.is_nan() {
            f16::ZERO
        } else {
            f16::from_f32(x.clamp(-65504.0, 65504.0))
        }
    };
    atomic_write_path(path, |tmp| {
        let w = width as usize;
        exr::prelude::write_rgb_file(tmp, w, height as usize, |x, y| {
            let p = pixels[y * w + x];
            (half(p.x), half(p.y), half(p.z))
        })
        .map_err(|e| e.to_string())
    })
}

/// Writes linear RGB as a Radiance `.hdr` (RGBE), atomically.
pub fn write_hdr(path: &Path, width: u32, height: u32, pixels: &[Vec3]) -> Result<(), OutputError> {
    let data: Vec<image::Rgb<f32>> = pixels
        .iter()
        .map(|p| image::Rgb(p.max(Vec3::ZERO).to_array()))
        .collect();
    atomic_write(path, |file| {
        let mut w = BufWriter::new(file);
        image::codecs::hdr::HdrEncoder::new(&mut w)
            .encode(&data, width as usize, height as usize)
            .map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())
    })
}

/// A fresh temporary name beside `path`: `.NAME.tmp-PID-N`.
fn temp_path(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Creates a temporary file beside `path`, lets `write` fill it, then renames it to `path`.
pub(crate) fn atomic_write(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> Result<(), String>,
) -> Result<(), OutputError> {
    atomic_write_path(path, |tmp| {
        let mut file = fs::File::create_new(tmp).map_err(|e| e.to_string())?;
        write(&mut file)?;
        file.sync_all().map_err(|e| e.to_string())
    })
}

/// Lets `write` create and fill the temporary file at the given path, then renames it.
pub(crate) fn atomic_write_path(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(OutputError::Io {
            path: path.to_path_buf(),
            source: io::Error::new(io::ErrorKind::NotFound, "output folder does not exist"),
        });
    }
    let tmp = temp_path(path);
    let result = write(&tmp).map_err(|message| OutputError::Encode {
        path: path.to_path_buf(),
        message,
    });
    let result = result.and_then(|()| {
        fs::rename(&tmp, path).map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
