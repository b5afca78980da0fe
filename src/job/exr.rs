//! The EXR header attribute `ember` that a job's image carries (written by
//! [`crate::film::output::write_image_with`]), e.g.
//! `partial=1 samples=0-37 state=out.exr.ember version=0.1.0`: what the image holds.

use crate::film::output::EXR_NOTE_ATTRIBUTE as ATTRIBUTE;
use exr::prelude::{AttributeValue, Text};
use std::path::Path;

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
