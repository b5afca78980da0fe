//! Helpers for the tests: write small scenes into fresh temp folders; find the
//! shared course scenes ([`shared`]).
#![allow(dead_code)]

pub mod hand_built;
pub mod shared;

use ember::scene::{LoadOptions, LoadedScene, SceneError, load};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A fresh, empty folder under the system temp dir.
pub fn temp_dir() -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("ember-scene-test-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `files` (name, bytes) and `scene.xml` into a fresh folder; returns the scene path.
pub fn write_scene(xml: &str, files: &[(&str, &[u8])]) -> PathBuf {
    let d = temp_dir();
    for (name, bytes) in files {
        let p = d.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(p, bytes).unwrap();
    }
    let p = d.join("scene.xml");
    std::fs::write(&p, xml).unwrap();
    p
}

pub fn try_load(xml: &str) -> Result<LoadedScene, SceneError> {
    load(&write_scene(xml, &[]), &LoadOptions::default())
}

pub fn load_ok(xml: &str) -> LoadedScene {
    match try_load(xml) {
        Ok(l) => l,
        Err(e) => panic!("scene failed to load: {e}"),
    }
}

pub fn load_err(xml: &str) -> SceneError {
    match try_load(xml) {
        Ok(_) => panic!("scene loaded but should not have"),
        Err(e) => e,
    }
}

/// A minimal valid scene: one camera, one material, 4 vertices, `objects` and
/// `extra` (top-level elements) spliced in.
pub fn scene_with(extra: &str, objects: &str) -> String {
    format!(
        r#"<Scene>
    <Cameras>
        <Camera id="1">
            <Position>0 0 10</Position>
            <Gaze>0 0 -1</Gaze>
            <Up>0 1 0</Up>
            <NearPlane>-1 1 -1 1</NearPlane>
            <NearDistance>1</NearDistance>
            <ImageResolution>40 30</ImageResolution>
            <ImageName>out.png</ImageName>
        </Camera>
    </Cameras>
    <Materials>
        <Material id="1">
            <DiffuseReflectance>0.5 0.5 0.5</DiffuseReflectance>
        </Material>
    </Materials>
    <VertexData>
        0 0 0
        1 0 0
        1 1 0
        0 1 0
    </VertexData>
{extra}
    <Objects>
{objects}
    </Objects>
</Scene>
"#
    )
}

pub const ONE_MESH: &str =
    r#"        <Mesh id="1"><Material>1</Material><Faces>1 2 3 1 3 4</Faces></Mesh>"#;

pub fn approx(a: glam::Vec3, b: glam::Vec3) -> bool {
    (a - b).abs().max_element() < 1e-4
}
