//! Output files: 8-bit PNG, PPM and JPEG, linear float EXR and Radiance HDR.
//!
//! Every file is written whole or not at all: the bytes go to a hidden
//! temporary file `.NAME.tmp-PID-N` in the destination folder, which is
//! renamed over the final name only after it was written and flushed. The
//! files of one image (an EXR and its PNG) are staged together: none is
//! renamed before all are complete, so a failure leaves all the old files
//! (no new EXR beside an old PNG). On any error the temporaries are removed;
//! live temporaries are listed process-wide so that an interrupted process
//! can remove them with [`remove_temporaries`].
//!
//! Where files go is decided before rendering by [`plan_output`]
//! ([`OutputPolicy`]): names cannot escape `--out`, absolute names need
//! consent, unknown extensions become PNG with a warning, and the folder must
//! exist and be writable.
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
use std::sync::Mutex;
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
    // (`error`, not `source`: the message already includes it, and a source
    // would make `{:#}` print it twice.)
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: io::Error },
    #[error("{}: {message}", path.display())]
    Refused { path: PathBuf, message: String },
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

/// How image names map to files, decided by the command line.
#[derive(Clone, Copy, Debug, Default)]
pub struct OutputPolicy<'a> {
    /// `--out`: every file lands inside this folder; names with folders that
    /// leave it (absolute, `..`) keep only their file name, with a warning.
    /// `None`: names are relative to the current folder.
    pub out_dir: Option<&'a Path>,
    /// Without `out_dir`, accept absolute image names (else refused).
    pub allow_absolute: bool,
}

/// Where one image goes: its folder and main file name, and every file that
/// writing it creates (the main file and a companion PNG for .exr/.hdr/.ppm).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputTarget {
    pub dir: PathBuf,
    /// The main file's name inside `dir`, with a supported extension.
    pub name: String,
    pub files: Vec<PathBuf>,
}

/// Decides where `image_name` is written under `policy`, before anything is
/// rendered: refuses names that would leave `--out` or are absolute without
/// consent, replaces an unknown or missing extension by `.png`, and checks
/// that the folder exists and accepts new files (by creating and removing a
/// temporary file). Warnings for changed names go to `warnings`.
pub fn plan_output(
    image_name: &str,
    policy: &OutputPolicy<'_>,
    warnings: &mut Vec<String>,
) -> Result<OutputTarget, OutputError> {
    let refuse = |message: String| OutputError::Refused {
        path: PathBuf::from(image_name),
        message,
    };
    let name = Path::new(image_name);
    let mut path = match policy.out_dir {
        Some(out) if leaves_folder(name) => {
            let file = name
                .file_name()
                .ok_or_else(|| refuse("an image name needs a file name".into()))?;
            let inside = out.join(file);
            warnings.push(format!(
                "{image_name}: image name leaves --out {}; writing {} instead",
                out.display(),
                inside.display()
            ));
            inside
        }
        Some(out) => out.join(name),
        None if name.is_absolute() && !policy.allow_absolute => {
            return Err(refuse(
                "absolute image name refused: render with --out DIR, or --allow-absolute-output"
                    .into(),
            ));
        }
        None => name.to_path_buf(),
    };
    if path.file_name().is_none() {
        return Err(refuse("an image name needs a file name".into()));
    }
    let format = match OutputFormat::from_name(&path) {
        Ok(f) => f,
        Err(_) => {
            let png = path.with_extension("png");
            warnings.push(format!(
                "{image_name}: unknown image format (use .png, .ppm, .jpg, .exr or .hdr); writing PNG {}",
                png.display()
            ));
            path = png;
            OutputFormat::Png
        }
    };
    let mut files = vec![path.clone()];
    if matches!(
        format,
        OutputFormat::Exr | OutputFormat::Hdr | OutputFormat::Ppm
    ) {
        files.push(path.with_extension("png"));
    }
    let dir = parent_folder(&path).to_path_buf();
    check_folder(&dir, &path)?;
    for f in &files {
        if f.is_dir() {
            return Err(OutputError::Refused {
                path: f.clone(),
                message: "a folder has this name".into(),
            });
        }
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(OutputTarget { dir, name, files })
}

/// True when `name` is absolute or climbs with `..` (it could leave a folder).
fn leaves_folder(name: &Path) -> bool {
    use std::path::Component;
    name.components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
}

/// Checks that `dir` is a folder where a file beside `path` can be created.
fn check_folder(dir: &Path, path: &Path) -> Result<(), OutputError> {
    let problem = match fs::metadata(dir) {
        Err(_) => Some("output folder does not exist"),
        Ok(m) if !m.is_dir() => Some("output folder is not a folder"),
        Ok(_) => None,
    };
    if let Some(message) = problem {
        return Err(OutputError::Refused {
            path: dir.to_path_buf(),
            message: message.into(),
        });
    }
    // Dropped at once: the probe file is removed again.
    let _probe = Staged::create(temp_path(path), path).map_err(|error| OutputError::Io {
        path: dir.to_path_buf(),
        error,
    })?;
    Ok(())
}

/// Writes the image for `image_name` (resolved against `out_dir`; folders are not
/// created) and returns the files written. `pixels` is linear radiance,
/// row-major from the top-left, `width × height` of them. All files of the
/// image are staged first and renamed only when every one is complete: on an
/// error none of the destinations has changed.
pub fn write_image(
    out_dir: &Path,
    image_name: &str,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    tonemap: Option<&Tonemap>,
) -> Result<Vec<PathBuf>, OutputError> {
    write_image_with(
        out_dir,
        image_name,
        width,
        height,
        pixels,
        tonemap,
        &ImageExtras::default(),
    )
}

/// What an image's files carry beyond its pixels.
#[derive(Clone, Debug, Default)]
pub struct ImageExtras<'a> {
    /// Text for the EXR header's `ember` attribute (ignored by other formats).
    pub exr_note: Option<&'a str>,
    /// Files written with the image, in the same all-or-nothing set and renamed
    /// before it (e.g. a render state beside its EXR): path and bytes.
    pub companions: Vec<(PathBuf, &'a [u8])>,
}

/// The name of the EXR header attribute [`ImageExtras::exr_note`] fills.
pub const EXR_NOTE_ATTRIBUTE: &str = "ember";

/// [`write_image`] with `extras`: the companions are staged first, then the
/// image's own files, and all are renamed only when every one is complete.
pub fn write_image_with(
    out_dir: &Path,
    image_name: &str,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    tonemap: Option<&Tonemap>,
    extras: &ImageExtras<'_>,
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
    let png = path.with_extension("png");
    let mut staged = Vec::new();
    for (companion, bytes) in &extras.companions {
        staged.push(stage(companion, |file| {
            file.write_all(bytes).map_err(|e| e.to_string())
        })?);
    }
    staged.extend(match format {
        OutputFormat::Png => vec![stage_png(&path, width, height, &to_ldr(pixels, tonemap))?],
        OutputFormat::Jpeg => vec![stage_jpeg(&path, width, height, &to_ldr(pixels, tonemap))?],
        OutputFormat::Ppm => {
            // The 2024 text asks for PNG files while its example names a .ppm:
            // write both, the same pixels.
            let ldr = to_ldr(pixels, tonemap);
            let ppm = stage_ppm(&path, width, height, &ldr)?;
            vec![ppm, stage_png(&png, width, height, &ldr)?]
        }
        OutputFormat::Exr | OutputFormat::Hdr => {
            let hdr = if format == OutputFormat::Exr {
                stage_exr(&path, width, height, pixels, extras.exr_note)?
            } else {
                stage_hdr(&path, width, height, pixels)?
            };
            let tm = tonemap.unwrap_or(&DEFAULT_TONEMAP);
            vec![
                hdr,
                stage_png(&png, width, height, &to_ldr(pixels, Some(tm)))?,
            ]
        }
    });
    commit_all(staged)
}

/// Renames every staged file to its destination, after checking that none of
/// the renames can fail for a reason known in advance (a folder in the way);
/// returns the destinations.
fn commit_all(staged: Vec<Staged>) -> Result<Vec<PathBuf>, OutputError> {
    for s in &staged {
        if s.dest.is_dir() {
            return Err(OutputError::Io {
                path: s.dest.clone(),
                error: io::Error::new(io::ErrorKind::IsADirectory, "a folder has this name"),
            });
        }
    }
    let mut written = Vec::with_capacity(staged.len());
    for s in staged {
        written.push(s.commit()?);
    }
    Ok(written)
}

/// Writes 8-bit RGB (`width × height × 3` bytes, row-major) as a PNG, atomically.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    stage_png(path, width, height, rgb)?.commit().map(drop)
}

fn stage_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<Staged, OutputError> {
    check_rgb_len(width, height, rgb)?;
    stage(path, |file| {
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
    stage_ppm(path, width, height, rgb)?.commit().map(drop)
}

fn stage_ppm(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<Staged, OutputError> {
    check_rgb_len(width, height, rgb)?;
    stage(path, |file| {
        let mut w = BufWriter::new(file);
        write!(w, "P6\n{width} {height}\n255\n").map_err(|e| e.to_string())?;
        w.write_all(rgb).map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())
    })
}

/// Writes 8-bit RGB as a JPEG (quality 95), atomically.
pub fn write_jpeg(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    stage_jpeg(path, width, height, rgb)?.commit().map(drop)
}

fn stage_jpeg(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<Staged, OutputError> {
    check_rgb_len(width, height, rgb)?;
    stage(path, |file| {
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
    stage_exr(path, width, height, pixels, None)?
        .commit()
        .map(drop)
}

/// Stages a 32-bit float RGB EXR; `note` goes into the header's
/// [`EXR_NOTE_ATTRIBUTE`]. (One text attribute keeps the file bytes
/// reproducible: the EXR writer orders several custom attributes by a
/// randomly seeded hash.)
fn stage_exr(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    note: Option<&str>,
) -> Result<Staged, OutputError> {
    use exr::prelude::{AttributeValue, Image, SpecificChannels, Text, WritableImage};
    stage(path, |file| {
        let w = width as usize;
        let channels = SpecificChannels::rgb(|exr::math::Vec2(x, y)| {
            let p: Vec3 = pixels[y * w + x];
            (p.x, p.y, p.z)
        });
        let mut image = Image::from_channels((w, height as usize), channels);
        if let Some(note) = note {
            let text = Text::new_or_none(note).ok_or("the note is not Latin-1 text")?;
            image
                .layer_data
                .attributes
                .other
                .insert(Text::from(EXR_NOTE_ATTRIBUTE), AttributeValue::Text(text));
        }
        // Chunks compressed on several threads land in the file in the order
        // they finish; one thread writes the same bytes every time.
        write_exr_to(file, |w| image.write().non_parallel().to_buffered(w))
    })
}

/// Runs the EXR writer `write` on `file`'s handle, buffered (never by name,
/// see `Staged::create`).
fn write_exr_to(
    file: &mut fs::File,
    write: impl FnOnce(&mut BufWriter<&mut fs::File>) -> exr::error::UnitResult,
) -> Result<(), String> {
    let mut buffered = BufWriter::new(file);
    write(&mut buffered).map_err(|e| e.to_string())?;
    buffered.flush().map_err(|e| e.to_string())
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
    use exr::prelude::{Image, SpecificChannels, WritableImage, f16};
    let half = |x: f32| {
        if x.is_nan() {
            f16::ZERO
        } else {
            f16::from_f32(x.clamp(-65504.0, 65504.0))
        }
    };
    stage(path, |file| {
        let w = width as usize;
        let channels = SpecificChannels::rgb(|exr::math::Vec2(x, y)| {
            let p: Vec3 = pixels[y * w + x];
            (half(p.x), half(p.y), half(p.z))
        });
        // One thread, for reproducible bytes (see `stage_exr`).
        let image = Image::from_channels((w, height as usize), channels);
        write_exr_to(file, |w| image.write().non_parallel().to_buffered(w))
    })?
    .commit()
    .map(drop)
}

/// Writes linear RGB as a Radiance `.hdr` (RGBE), atomically.
pub fn write_hdr(path: &Path, width: u32, height: u32, pixels: &[Vec3]) -> Result<(), OutputError> {
    stage_hdr(path, width, height, pixels)?.commit().map(drop)
}

fn stage_hdr(path: &Path, width: u32, height: u32, pixels: &[Vec3]) -> Result<Staged, OutputError> {
    let data: Vec<image::Rgb<f32>> = pixels
        .iter()
        .map(|p| image::Rgb(p.max(Vec3::ZERO).to_array()))
        .collect();
    stage(path, |file| {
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

/// Temporary files written and not yet renamed or removed, process-wide.
static LIVE_TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves the list itself intact.
    LIVE_TEMPORARIES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Removes every temporary output file this process has created and not yet
/// renamed (the `.NAME.tmp-PID-N` files), and returns how many it removed.
/// For exit paths that skip destructors: a signal handler's cleanup (call it
/// from the thread that handles the signal, not inside an async-signal
/// handler: it takes a lock) or `std::process::exit`. Any write still in
/// progress then fails cleanly, since its file is gone.
pub fn remove_temporaries() -> usize {
    remove_temporaries_where(|_| true)
}

/// Removes every live temporary file and exits with `code`, holding the list's
/// lock until the process is gone. Temporary files are created only under that
/// lock (`Staged::create`) and written only through their handles, so none can
/// appear or reappear after the removal: writers still running write into
/// unlinked files. For a second Ctrl-C (`job::signals`), which must exit at once.
pub fn remove_temporaries_and_exit(code: i32) -> ! {
    let list = live();
    for p in list.iter() {
        let _ = fs::remove_file(p);
    }
    tell!("interrupted again: exiting now");
    std::process::exit(code)
}

/// [`remove_temporaries`] for the live files that `pick` selects.
fn remove_temporaries_where(pick: impl Fn(&Path) -> bool) -> usize {
    let picked: Vec<PathBuf> = {
        let mut list = live();
        let (picked, kept) = std::mem::take(&mut *list)
            .into_iter()
            .partition(|p| pick(p));
        *list = kept;
        picked
    };
    picked.iter().filter(|p| fs::remove_file(p).is_ok()).count()
}

/// The temporary files that are live now (for tests and diagnostics).
pub fn live_temporaries() -> Vec<PathBuf> {
    live().clone()
}

/// A complete file under a temporary name, waiting to be renamed to `dest`;
/// dropped without [`commit`](Self::commit), it is removed.
struct Staged {
    tmp: PathBuf,
    dest: PathBuf,
}

impl Staged {
    /// Creates the new, empty file `tmp` and registers it as live, both while
    /// holding the registry's lock: [`remove_temporaries_and_exit`] takes that
    /// lock for good, so no file can appear after its removal pass. Everything
    /// written afterwards goes through the returned handle, never by name, so
    /// a file removed by an exit path stays removed.
    fn create(tmp: PathBuf, dest: &Path) -> std::io::Result<(Self, fs::File)> {
        let mut list = live();
        let file = fs::File::create_new(&tmp)?;
        list.push(tmp.clone());
        let staged = Staged {
            tmp,
            dest: dest.to_path_buf(),
        };
        Ok((staged, file))
    }

    /// Renames the file to its destination.
    fn commit(self) -> Result<PathBuf, OutputError> {
        fs::rename(&self.tmp, &self.dest).map_err(|error| OutputError::Io {
            path: self.dest.clone(),
            error,
        })?;
        forget(&self.tmp);
        Ok(self.dest.clone())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        // After a commit the name is no longer live and this does nothing.
        if forget(&self.tmp) {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Takes `tmp` off the live list; false when it was not on it.
fn forget(tmp: &Path) -> bool {
    let mut list = live();
    match list.iter().position(|p| p == tmp) {
        Some(i) => {
            list.swap_remove(i);
            true
        }
        None => false,
    }
}

/// Creates a temporary file beside `path` and lets `write` fill it.
fn stage(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> Result<(), String>,
) -> Result<Staged, OutputError> {
    let dir = parent_folder(path);
    if !dir.is_dir() {
        return Err(OutputError::Refused {
            path: path.to_path_buf(),
            message: "output folder does not exist".into(),
        });
    }
    let encode = |message| OutputError::Encode {
        path: path.to_path_buf(),
        message,
    };
    let (staged, mut file) =
        Staged::create(temp_path(path), path).map_err(|e| encode(e.to_string()))?;
    write(&mut file).map_err(encode)?;
    file.sync_all().map_err(|e| encode(e.to_string()))?;
    Ok(staged)
}

/// The folder a file goes to (`.` for a bare name).
fn parent_folder(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ember-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn files_in(dir: &Path) -> usize {
        fs::read_dir(dir).unwrap().count()
    }

    /// Every EXR writer gives the same bytes for the same pixels: with
    /// chunks compressed in parallel, their order in the file varied.
    #[test]
    fn exr_bytes_are_reproducible() {
        let dir = scratch("exr-bytes");
        let (w, h) = (192u32, 160u32);
        let mut rng = crate::math::Rng::new(7, 0);
        let pixels: Vec<Vec3> = (0..w * h)
            .map(|_| Vec3::new(rng.next_f32(), rng.next_f32() * 9.0, rng.next_f32()))
            .collect();
        type Writer = fn(&Path, u32, u32, &[Vec3]) -> Result<(), OutputError>;
        for (name, write) in [("full", write_exr as Writer), ("half", write_exr_half)] {
            let path = dir.join(format!("{name}.exr"));
            write(&path, w, h, &pixels).unwrap();
            let first = fs::read(&path).unwrap();
            for _ in 0..4 {
                write(&path, w, h, &pixels).unwrap();
                assert!(fs::read(&path).unwrap() == first, "{name}: bytes differ");
            }
        }
    }

    #[test]
    fn a_failing_second_file_removes_the_first_one_staged() {
        let dir = scratch("pair");
        fs::write(dir.join("a.exr"), "old").unwrap();
        let first = stage(&dir.join("a.exr"), |f| {
            f.write_all(b"new").map_err(|e| e.to_string())
        });
        let first = first.unwrap();
        assert_eq!(files_in(&dir), 2, "the staged temporary exists");
        let second = stage(&dir.join("a.png"), |_| Err("disk full".into()));
        assert!(second.is_err());
        drop(first); // what `write_image`'s `?` does
        assert_eq!(fs::read(dir.join("a.exr")).unwrap(), b"old");
        assert_eq!(files_in(&dir), 1);
    }

    #[test]
    fn remove_temporaries_deletes_live_files_and_the_write_then_fails_cleanly() {
        let dir = scratch("interrupt");
        let staged = stage(&dir.join("b.png"), |_| Ok(())).unwrap();
        assert!(staged.tmp.exists());
        assert!(live_temporaries().contains(&staged.tmp));
        // (Only this test's folder: other tests write files in parallel.)
        assert_eq!(remove_temporaries_where(|p| p.starts_with(&dir)), 1);
        assert!(!staged.tmp.exists());
        assert!(staged.commit().is_err());
        assert_eq!(files_in(&dir), 0);
    }

    #[test]
    fn planning_changes_names_only_with_a_warning() {
        let dir = scratch("plan");
        let policy = OutputPolicy {
            out_dir: Some(&dir),
            allow_absolute: false,
        };
        let mut w = Vec::new();
        let t = plan_output("x.exr", &policy, &mut w).unwrap();
        assert_eq!((t.name.as_str(), t.files.len(), w.len()), ("x.exr", 2, 0));
        let t = plan_output("/etc/bunny", &policy, &mut w).unwrap();
        assert_eq!(
            (t.dir.as_path(), t.name.as_str()),
            (dir.as_path(), "bunny.png")
        );
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(plan_output("..", &policy, &mut w).is_err());
        let none = OutputPolicy::default();
        assert!(plan_output("/tmp/x.png", &none, &mut w).is_err());
        assert_eq!(files_in(&dir), 0, "the writability probe is removed");
    }
}
