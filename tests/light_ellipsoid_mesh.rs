//! The ellipsoid light settled by a second estimator: the 2019 direct-lighting
//! box `cornellbox_jaroslav_glossy_area_ellipsoid` (a `LightSphere` of radius
//! 0.2 under `s1 t1`, scaling 5 1 1) against the same scene with the sphere
//! replaced by a finely tessellated `LightMesh` of the same shape, material,
//! radiance and transformations. The sphere light samples the ellipsoid by its
//! own warp; the mesh light samples triangles by area: two samplers, one
//! emitter, so their images must agree within noise. Uses
//! `../shared/scenes/course-2019`; skips with a message where it is absent, and
//! fails under `CI=true` where `../shared` is present but the scene is not.

mod common;

use ember::accel::{self, Backend};
use ember::camera::Camera;
use ember::compare::{RgbImage, compare, read_image};
use ember::integrator::RenderContext;
use ember::integrator::whitted::Whitted;
use ember::render::{RenderOptions, render_camera, scene_lights};
use ember::scene::{LoadOptions, Scene, load};
use std::fmt::Write as _;

const SCENE: &str = "course-2019/hw6/directLighting/cornellbox_jaroslav_glossy_area_ellipsoid.xml";
/// Render size divisor: 512² → 64².
const SHRINK: usize = 8;
const SPP: u32 = 256;

/// A `LightMesh` approximating the sphere of `radius` around the origin by a
/// latitude–longitude grid (`rings` × `segments` quads, the poles as fans),
/// triangles wound counter-clockwise seen from outside. Returns the vertex
/// lines to append to `VertexData` and the `<LightMesh>` element, whose faces
/// index from `first_vertex` (1-based) on.
fn tessellated_sphere_light(
    radius: f64,
    rings: usize,
    segments: usize,
    first_vertex: usize,
    inner: &str,
) -> (String, String) {
    let mut vertices = String::new();
    let index = |ring: usize, seg: usize| first_vertex + 2 + (ring - 1) * segments + seg % segments;
    // The poles, then rings 1..rings-1 from the north.
    writeln!(vertices, "0 0 {radius}").unwrap();
    writeln!(vertices, "0 0 {}", -radius).unwrap();
    for ring in 1..rings {
        let theta = std::f64::consts::PI * ring as f64 / rings as f64;
        for seg in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * seg as f64 / segments as f64;
            let (x, y, z) = (
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            writeln!(vertices, "{} {} {}", radius * x, radius * y, radius * z).unwrap();
        }
    }
    let (north, south) = (first_vertex, first_vertex + 1);
    let mut faces = String::new();
    for seg in 0..segments {
        writeln!(faces, "{north} {} {}", index(1, seg), index(1, seg + 1)).unwrap();
        let last = rings - 1;
        writeln!(
            faces,
            "{south} {} {}",
            index(last, seg + 1),
            index(last, seg)
        )
        .unwrap();
        for ring in 1..last {
            let (a, b) = (index(ring, seg), index(ring, seg + 1));
            let (c, d) = (index(ring + 1, seg), index(ring + 1, seg + 1));
            writeln!(faces, "{a} {c} {d}\n{a} {d} {b}").unwrap();
        }
    }
    let mesh = format!("<LightMesh id=\"1\">{inner}<Faces>{faces}</Faces></LightMesh>");
    (vertices, mesh)
}

/// The scene text with its `LightSphere` replaced by [`tessellated_sphere_light`].
fn with_mesh_light(xml: &str) -> String {
    let start = xml
        .find("<LightSphere")
        .expect("the scene has a LightSphere");
    let end = xml.find("</LightSphere>").unwrap() + "</LightSphere>".len();
    let sphere = &xml[start..end];
    let child = |name: &str| {
        let open = format!("<{name}>");
        let a = sphere.find(&open).unwrap() + open.len();
        let b = sphere.find(&format!("</{name}>")).unwrap();
        sphere[a..b].trim().to_string()
    };
    assert_eq!(
        child("Center"),
        "11",
        "the light sits on vertex 11, the origin"
    );
    let radius: f64 = child("Radius").parse().unwrap();
    let inner = format!(
        "<Material>{}</Material><Radiance>{}</Radiance><Transformations>{}</Transformations>",
        child("Material"),
        child("Radiance"),
        child("Transformations")
    );
    let vd_end = xml.find("</VertexData>").unwrap();
    let vd_start = xml.find("<VertexData>").unwrap() + "<VertexData>".len();
    let existing = xml[vd_start..vd_end].split_whitespace().count() / 3;
    let (vertices, mesh) = tessellated_sphere_light(radius, 96, 192, existing + 1, &inner);
    format!(
        "{}{vertices}{}{mesh}{}",
        &xml[..vd_end],
        &xml[vd_end..start],
        &xml[end..]
    )
}

fn render(scene: &Scene) -> RgbImage {
    let accel = accel::build(Backend::Bvh, &scene.shapes, &scene.instances()).unwrap();
    let lights = scene_lights(scene);
    let ctx = RenderContext::new(scene, accel.as_ref(), &lights);
    let mut cam = scene.cameras[0].clone();
    cam.width /= SHRINK as u32;
    cam.height /= SHRINK as u32;
    let integrator = Whitted::new(Some(Camera::new(&cam).unwrap()));
    let options = RenderOptions {
        spp: Some(SPP),
        seed: 3,
        progress: false,
        report: false,
        ..Default::default()
    };
    let image = render_camera(&ctx, &cam, &integrator, &options).unwrap();
    RgbImage {
        width: cam.width as usize,
        height: cam.height as usize,
        pixels: image.pixels,
    }
}

fn shrink(img: &RgbImage, k: usize) -> RgbImage {
    let (w, h) = (img.width / k, img.height / k);
    let mut pixels = vec![glam::Vec3::ZERO; w * h];
    for (i, p) in pixels.iter_mut().enumerate() {
        let (x, y) = (i % w, i / w);
        for dy in 0..k {
            for dx in 0..k {
                *p += img.pixels[(y * k + dy) * img.width + x * k + dx];
            }
        }
        *p /= (k * k) as f32;
    }
    RgbImage {
        width: w,
        height: h,
        pixels,
    }
}

/// Loads scene text (the scene has no external files, so any folder will do).
fn load_text(xml: &str) -> Scene {
    let path =
        std::env::temp_dir().join(format!("ember-ellipsoid-mesh-{}.xml", std::process::id()));
    std::fs::write(&path, xml).unwrap();
    let loaded = load(&path, &LoadOptions::default());
    let _ = std::fs::remove_file(&path);
    loaded.unwrap().scene
}

#[test]
fn ellipsoid_light_agrees_with_its_tessellated_mesh_light() {
    let Some(path) = common::shared::scene(SCENE) else {
        return;
    };
    let xml = std::fs::read_to_string(&path).unwrap();
    let ellipsoid_scene = load(&path, &LoadOptions::default()).unwrap().scene;
    let mesh_scene = load_text(&with_mesh_light(&xml));
    assert_eq!(mesh_scene.objects.len(), ellipsoid_scene.objects.len());
    let ellipsoid = render(&ellipsoid_scene);
    let mesh = render(&mesh_scene);
    let reference = shrink(&read_image(&path.with_extension("exr")).unwrap(), SHRINK);
    let c = compare(&ellipsoid, &mesh, 8).unwrap();
    let e_ref = compare(&ellipsoid, &reference, 8).unwrap();
    let m_ref = compare(&mesh, &reference, 8).unwrap();
    eprintln!(
        "ellipsoid / mesh: lum_ratio {:.4} block_mre {:.4}; against the official image: \
         ellipsoid {:.4} (block_mre {:.4}), mesh {:.4} (block_mre {:.4})",
        c.lum_ratio,
        c.block_mre,
        e_ref.lum_ratio,
        e_ref.block_mre,
        m_ref.lum_ratio,
        m_ref.block_mre
    );
    assert!(
        (c.lum_ratio - 1.0).abs() < 0.02,
        "lum_ratio {}",
        c.lum_ratio
    );
    assert!(c.block_mre < 0.03, "block_mre {}", c.block_mre);
}
