//! Every XML scene under ../shared/scenes loads, or fails with an error that
//! names a missing asset. Skips cleanly when the folder is absent.

use ember::scene::{LoadOptions, load, summary};
use std::path::{Path, PathBuf};

mod common;
use common::shared::{scene, scenes_root as scenes_dir};

fn xml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = rd.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            xml_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "xml") {
            out.push(p);
        }
    }
}

#[test]
fn every_real_scene_loads_or_names_a_missing_asset() {
    let Some(dir) = scenes_dir() else { return };
    let mut files = Vec::new();
    xml_files(&dir, &mut files);
    assert!(
        files.len() > 50,
        "expected the collected scenes, found {}",
        files.len()
    );
    let (mut ok, mut missing, mut failures) = (0, 0, Vec::new());
    for f in &files {
        match load(f, &LoadOptions::default()) {
            Ok(l) => {
                ok += 1;
                assert!(!l.scene.cameras.is_empty(), "{}: no camera", f.display());
                assert!(!l.scene.objects.is_empty(), "{}: no objects", f.display());
                for w in &l.warnings {
                    eprintln!("warning: {w}");
                }
                let s = summary(&l);
                assert!(s.contains("camera"), "{s}");
            }
            Err(e) if e.message.contains("not found") => {
                eprintln!("missing asset: {e}");
                missing += 1;
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    eprintln!(
        "{ok} loaded, {missing} with missing assets, {} failed",
        failures.len()
    );
    assert!(failures.is_empty(), "failures:\n{}", failures.join("\n"));
}

fn load_real(rel: &str) -> Option<ember::scene::LoadedScene> {
    let p = scene(rel)?;
    Some(load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn jaroslav_path_variants_get_their_own_integrators() {
    use ember::integrator::IntegratorDesc;
    let Some(l) = load_real("course-2019/hw6/pathTracing/cornellbox_jaroslav_path_diffuse.xml")
    else {
        return;
    };
    let cams = &l.scene.cameras;
    assert_eq!(cams.len(), 8);
    let mut combos: Vec<(bool, bool, bool)> = cams
        .iter()
        .map(|c| match c.integrator {
            IntegratorDesc::PathTracing(p) => (
                p.importance_sampling,
                p.next_event_estimation,
                p.russian_roulette,
            ),
            IntegratorDesc::Classic => panic!("camera {} is not path traced", c.id),
        })
        .collect();
    combos.sort();
    combos.dedup();
    assert_eq!(combos.len(), 8, "all 8 flag combinations: {combos:?}");
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
}

#[test]
fn seed_2018_ellipsoid_light_and_fovy_camera() {
    use glam::Vec3;
    let Some(l) = load_real("seed-2018-hw7/cornellbox_jaroslav_glossy_area_ellipsoid.xml") else {
        return;
    };
    let s = &l.scene;
    let light = s
        .objects
        .iter()
        .find(|o| o.name == "LightSphere 1")
        .expect("light sphere");
    assert_eq!(light.emission, Some(Vec3::splat(5.831)));
    // "s1 t1": M = T1 · S1, so x is stretched 5× and the centre moved by t1.
    let m = light.instance.object_to_world;
    assert!((m.matrix3.x_axis.x - 5.0).abs() < 1e-5 && (m.matrix3.y_axis.y - 1.0).abs() < 1e-5);
    assert!((m.translation.z - 1.16002).abs() < 1e-5);
    // type="simple" with FovY 45, NearDistance 0.1, 512×512.
    let c = &s.cameras[0];
    let top = 0.1 * 22.5f32.to_radians().tan();
    assert!(
        (c.near_plane[3] - top).abs() < 1e-6 && (c.near_plane[1] - top).abs() < 1e-6,
        "{:?}",
        c.near_plane
    );
}

#[test]
fn veach_ajar_instances_share_meshes_and_reset_transforms() {
    let Some(l) = load_real("course-2019/hw6/veach-ajar/scene.xml") else {
        return;
    };
    let s = &l.scene;
    let pots: Vec<_> = s
        .objects
        .iter()
        .filter(|o| o.name.starts_with("MeshInstance"))
        .collect();
    assert_eq!(pots.len(), 4);
    let base = s.objects.iter().find(|o| o.name == "Mesh 1").unwrap();
    assert_eq!(pots[0].instance.shape, base.instance.shape);
    // resetTransform="true" with c2: the instance's own composite, translation (-1.95645, 0.648205, -2.67687).
    let t = pots[0].instance.object_to_world.translation;
    assert!(
        (t.x + 1.95645).abs() < 1e-4
            && (t.y - 0.648205).abs() < 1e-4
            && (t.z + 2.67687).abs() < 1e-4,
        "{t}"
    );
    assert!(s.triangle_count() > 300_000);
}
