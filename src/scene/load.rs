//! Scene loading entry point: XML → nodes ([`super::xml`]) → typed scene
//! (`super::build`), or a bare `.obj`/`.ply` mesh framed by `super::bare`.
//! See `../shared/scene-format.md` for the format.

use super::error::Location;
use super::read::Ctx;
use super::xml::Document;
use super::{Scene, SceneError, Warning};
use std::path::Path;

/// Largest scene file accepted, in bytes.
pub const MAX_SCENE_BYTES: u64 = 1 << 30;

#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Treat warnings (unread elements/attributes) as errors.
    pub strict: bool,
    /// Bytes the scene's decoded images may take in all (`--max-memory`;
    /// `None`: [`memory::default_limit`](crate::memory::default_limit)).
    pub max_memory: Option<u64>,
}

/// A loaded scene and the warnings the loader collected.
#[derive(Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub warnings: Vec<Warning>,
}

/// Loads a scene file (CENG795 XML, or a bare `.obj`/`.ply` mesh framed with a
/// default camera and light). Never panics on bad input: every problem is a
/// [`SceneError`] naming file, line, column and element. With
/// `options.strict`, the first warning becomes the error.
pub fn load(path: &Path, options: &LoadOptions) -> Result<LoadedScene, SceneError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let loaded = match ext.as_str() {
        "obj" | "ply" => super::bare::load_bare(path)?,
        _ => {
            let src = read_text(path)?;
            load_str_with(path, &src, options)?
        }
    };
    if options.strict
        && let Some(w) = loaded.warnings.first()
    {
        let more = loaded.warnings.len() - 1;
        let suffix = if more > 0 {
            format!(" (and {more} more warnings)")
        } else {
            String::new()
        };
        return Err(SceneError {
            location: w.location.clone(),
            message: format!("{} [strict]{suffix}", w.message),
        });
    }
    Ok(loaded)
}

/// Loads a scene from XML text; `path` locates messages and relative assets.
pub fn load_str(path: &Path, src: &str) -> Result<LoadedScene, SceneError> {
    load_str_with(path, src, &LoadOptions::default())
}

/// [`load_str`] with `options.max_memory` bounding the decoded images
/// (`options.strict` is [`load`]'s).
fn load_str_with(path: &Path, src: &str, options: &LoadOptions) -> Result<LoadedScene, SceneError> {
    let doc = Document::parse(path, src)?;
    let mut ctx = Ctx::new(&doc);
    ctx.image_budget = options
        .max_memory
        .unwrap_or_else(crate::memory::default_limit);
    let scene = super::build::build(&mut ctx, &doc)?;
    super::validate::validate(&scene).map_err(|message| SceneError {
        location: whole_file(path),
        message,
    })?;
    let mut warnings = ctx.warnings;
    warnings.extend(doc.unread());
    warnings.sort_by_key(|w| (w.location.line, w.location.column));
    Ok(LoadedScene { scene, warnings })
}

/// A location naming only the file.
pub(crate) fn whole_file(path: &Path) -> Location {
    Location {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
    }
}

fn read_text(path: &Path) -> Result<String, SceneError> {
    let err = |message: String| SceneError {
        location: whole_file(path),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot open scene file: {e}")))?;
    if !meta.is_file() {
        return Err(err("not a file".into()));
    }
    if meta.len() > MAX_SCENE_BYTES {
        return Err(err(format!(
            "scene file is larger than {MAX_SCENE_BYTES} bytes"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read scene file: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        let off = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..off].iter().filter(|&&b| b == b'\n').count() as u32 + 1;
        SceneError {
            location: Location {
                file: path.to_path_buf(),
                line,
                column: 0,
            },
            message: "scene file is not valid UTF-8".into(),
        }
    })
}
