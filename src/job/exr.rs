//! The EXR a job writes: linear RGB (as [`crate::film::output::write_exr`]) plus
//! one header attribute, `ember`, that says what the image holds, e.g.
//! `partial=1 samples=0-37 state=out.exr.ember version=0.1.0`. A single text
//! attribute keeps the file bytes reproducible (the EXR writer orders several
//! custom attributes by a randomly seeded hash).

use crate::film::OutputError;
use crate::film::output::{DEFAULT_TONEMAP, atomic_write_path, write_png};
use crate::film::tonemap::to_ldr;
use crate::film::{self, Tonemap};
use exr::prelude::{AttributeValue, Image, SpecificChannels, Text, WritableImage};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The name of the header attribute.
pub const ATTRIBUTE: &str = "ember";

/// Writes `pixels` to `out_dir/name` like [`film::write_image`]; an `.exr`
/// name gets the `ember` header attribute `note` (its PNG beside it as usual).
pub fn write_image_with_note(
    out_dir: &Path,
    name: &str,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    tonemap: Option<&Tonemap>,
    note: &str,
) -> Result<Vec<PathBuf>, OutputError> {
    let path = out_dir.join(name);
    let is_exr = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if !is_exr || pixels.len() != width as usize * height as usize {
        return film::write_image(out_dir, name, width, height, pixels, tonemap);
    }
    write_exr_with_note(&path, width, height, pixels, note)?;
    let png = path.with_extension("png");
    let ldr = to_ldr(pixels, Some(tonemap.unwrap_or(&DEFAULT_TONEMAP)));
    write_png(&png, width, height, &ldr)?;
    Ok(vec![path, png])
}

/// Writes linear RGB as a 32-bit float EXR with the `ember` attribute, atomically.
pub fn write_exr_with_note(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    note: &str,
) -> Result<(), OutputError> {
    let w = width as usize;
    atomic_write_path(path, |tmp| {
        let channels = SpecificChannels::rgb(|exr::math::Vec2(x, y)| {
            let p: Vec3 = pixels[y * w + x];
            (p.x, p.y, p.z)
        });
        let mut image = Image::from_channels((w, height as usize), channels);
        let text = Text::new_or_none(note).ok_or("the note is not Latin-1 text")?;
        image
            .layer_data
            .attributes
            .other
            .insert(Text::from(ATTRIBUTE), AttributeValue::Text(text));
        image.write().to_file(tmp).map_err(|e| e.to_string())
    })
}

/// The `ember` attribute of an EXR file, if it has one.
pub fn read_note(path: &Path) -> Result<Option<String>, String> {
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| e.to_string())?;
    Ok(meta.headers.iter().find_map(
        |h| match h.own_attributes.other.get(&Text::from(ATTRIBUTE)) {
            Some(AttributeValue::Text(t)) => Some(t.to_string()),
            _ => None,
        },
    ))
}
