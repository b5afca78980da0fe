//! Transformations, instances, spheres, index rules and mesh files.

mod common;
use common::*;
use ember::geometry::Shape;
use ember::scene::{LoadOptions, load};
use glam::{Vec2, Vec3};

fn transforms(defs: &str) -> String {
    format!("<Transformations>{defs}</Transformations>")
}

const TRS: &str = r#"<Translation id="1">1 2 3</Translation>
    <Scaling id="2">2 3 4</Scaling>
    <Rotation id="1">90 0 0 1</Rotation>
    <Composite id="1">1 0 0 5  0 1 0 0  0 0 1 0  0 0 0 1</Composite>"#;

#[test]
fn transformation_list_applies_left_to_right() {
    let objects = r#"<Mesh id="1"><Material>1</Material><Transformations>r1 t1 s2</Transformations><Faces>1 2 3</Faces></Mesh>"#;
    let l = load_ok(&scene_with(&transforms(TRS), objects));
    let m = l.scene.objects[0].instance.object_to_world;
    // (1,0,0): rotate 90° about z → (0,1,0); translate → (1,3,3); scale → (2,9,12).
    let p = m.transform_point3(Vec3::X);
    assert!(approx(p, Vec3::new(2.0, 9.0, 12.0)), "{p}");
}

#[test]
fn composite_is_row_major() {
    let objects = r#"<Mesh id="1"><Material>1</Material><Transformations>c1</Transformations><Faces>1 2 3</Faces></Mesh>"#;
    let l = load_ok(&scene_with(&transforms(TRS), objects));
    let p = l.scene.objects[0]
        .instance
        .object_to_world
        .transform_point3(Vec3::ZERO);
    assert!(approx(p, Vec3::new(5.0, 0.0, 0.0)), "{p}");
}

#[test]
fn instances_compose_on_their_base_unless_reset() {
    let objects = r#"<Mesh id="1"><Material>1</Material><Transformations>t1</Transformations><Faces>1 2 3</Faces></Mesh>
        <MeshInstance id="2" baseMeshId="1"><Transformations>s2</Transformations></MeshInstance>
        <MeshInstance id="3" baseMeshId="1" resetTransform="true"><Transformations>s2</Transformations></MeshInstance>
        <MeshInstance id="4" baseMeshId="2" resetTransform="false"><Transformations>c1</Transformations></MeshInstance>"#;
    let l = load_ok(&scene_with(&transforms(TRS), objects));
    let o = &l.scene.objects;
    assert_eq!(o.len(), 4);
    assert!(
        o.iter().all(|x| x.instance.shape == 0),
        "instances share the base shape"
    );
    assert_eq!(l.scene.shapes.len(), 1);
    let at = |i: usize| o[i].instance.object_to_world.transform_point3(Vec3::ZERO);
    assert!(approx(at(0), Vec3::new(1.0, 2.0, 3.0)));
    assert!(approx(at(1), Vec3::new(2.0, 6.0, 12.0)), "S2·T1: {}", at(1));
    assert!(approx(at(2), Vec3::ZERO), "reset drops the base's T1");
    assert!(
        approx(at(3), Vec3::new(7.0, 6.0, 12.0)),
        "C1·S2·T1 through a chain: {}",
        at(3)
    );
    assert_eq!(o[1].material, o[0].material, "material inherited");
}

#[test]
fn instance_cycles_and_dangling_bases_are_errors() {
    let cycle = r#"<MeshInstance id="1" baseMeshId="2"/><MeshInstance id="2" baseMeshId="1"/>"#;
    let e = load_err(&scene_with("", cycle));
    assert!(e.message.contains("cycle"), "{e}");
    assert!(e.location.line > 0);
    let dangling = r#"<MeshInstance id="1" baseMeshId="7"><Material>1</Material></MeshInstance>"#;
    let e = load_err(&scene_with("", dangling));
    assert!(e.message.contains("baseMeshId 7"), "{e}");
}

#[test]
fn sphere_center_is_a_vertex_and_scaling_makes_an_ellipsoid() {
    let objects = r#"<Sphere id="1"><Material>1</Material><Center>3</Center><Radius>0.5</Radius>
        <Transformations>s2</Transformations><MotionBlur>0 0 4</MotionBlur></Sphere>"#;
    let l = load_ok(&scene_with(&transforms(TRS), objects));
    let Shape::Sphere(s) = l.scene.shapes[0] else {
        panic!("not a sphere")
    };
    assert_eq!(s.center, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(s.radius, 0.5);
    let o = &l.scene.objects[0];
    let axes = o.instance.object_to_world.matrix3;
    assert!(approx(
        Vec3::new(axes.x_axis.x, axes.y_axis.y, axes.z_axis.z),
        Vec3::new(2.0, 3.0, 4.0)
    ));
    assert_eq!(o.instance.motion, Vec3::new(0.0, 0.0, 4.0));
}

#[test]
fn offsets_zero_based_indexing_and_compaction() {
    // vertexOffset -1 with 1-based indices: "2 3 4" names vertices 1 2 3 (0-based 0 1 2).
    let objects =
        r#"<Mesh id="1"><Material>1</Material><Faces vertexOffset="-1">2 3 4</Faces></Mesh>"#;
    let l = load_ok(&scene_with("", objects));
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert_eq!(
        m.positions,
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)]
    );
    assert_eq!(m.indices, vec![[0, 1, 2]]);

    let zb = scene_with(
        "<ZeroBasedIndexing>true</ZeroBasedIndexing>",
        r#"<Mesh id="1"><Material>1</Material><Faces>3 2 1</Faces></Mesh>"#,
    );
    let l = load_ok(&zb);
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert_eq!(m.positions.len(), 3, "only referenced vertices are kept");
    assert_eq!(m.positions[0], Vec3::new(0.0, 1.0, 0.0));
}

#[test]
fn texcoords_follow_texture_offset() {
    let extra = r#"<TexCoordData>9 9  0 0  1 0  1 1  0 1</TexCoordData>
      <Textures><Texture id="1"><ImageName>checkerboard</ImageName></Texture></Textures>"#;
    let objects = r#"<Mesh id="1"><Material>1</Material><Textures>1</Textures><Faces textureOffset="1">1 2 3</Faces></Mesh>"#;
    let l = load_ok(&scene_with(extra, objects));
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert_eq!(m.uvs, vec![Vec2::ZERO, Vec2::X, Vec2::ONE]);
    assert_eq!(l.scene.objects[0].textures, vec![0]);
}

#[test]
fn smooth_shading_computes_normals_flat_drops_them() {
    let smooth = r#"<Mesh id="1" shadingMode="smooth"><Material>1</Material><Faces>1 2 3 1 3 4</Faces></Mesh>"#;
    let l = load_ok(&scene_with("", smooth));
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert_eq!(m.normals.len(), 4);
    assert!(approx(m.normals[0], Vec3::Z));
    assert!(!l.scene.objects[0].flat_shading);
    let l = load_ok(&scene_with("", ONE_MESH));
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert!(m.normals.is_empty() && l.scene.objects[0].flat_shading);
}

#[test]
fn triangle_element_and_light_objects() {
    let objects = r#"<Triangle id="1"><Indices>1 2 3</Indices><Material>1</Material></Triangle>
        <LightMesh id="1"><Material>1</Material><Radiance>5 5 5</Radiance><Faces>1 3 4</Faces></LightMesh>
        <LightSphere id="1"><Radiance>1 2 3</Radiance><Center>1</Center><Radius>1</Radius></LightSphere>"#;
    let l = load_ok(&scene_with("", objects));
    let s = &l.scene;
    assert_eq!(s.objects.len(), 3);
    assert_eq!(s.triangle_count(), 2);
    assert_eq!(s.objects[0].emission, None);
    assert_eq!(s.objects[1].emission, Some(Vec3::splat(5.0)));
    assert_eq!(s.objects[2].emission, Some(Vec3::new(1.0, 2.0, 3.0)));
    // The light sphere names no material: it gets an appended black one.
    assert_eq!(s.objects[2].material as usize, s.materials.len() - 1);
}

fn binary_file(count: i32, values: &[[u8; 4]]) -> Vec<u8> {
    let mut v = count.to_le_bytes().to_vec();
    for x in values {
        v.extend(x);
    }
    v
}

#[test]
fn course_binary_files_for_vertices_and_faces() {
    let verts: Vec<[u8; 4]> = [0.0f32, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0, 0.0]
        .iter()
        .map(|f| f.to_le_bytes())
        .collect();
    let faces: Vec<[u8; 4]> = [0i32, 1, 2].iter().map(|i| i.to_le_bytes()).collect();
    let xml = scene_with(
        "",
        r#"<Mesh id="1"><Material>1</Material><Faces binaryFile="f.bin"/></Mesh>"#,
    )
    .replace(
        "<VertexData>",
        r#"<VertexData binaryFile="v.bin"/><Unused>"#,
    )
    .replace(
        "</VertexData>",
        "</Unused><ZeroBasedIndexing>true</ZeroBasedIndexing>",
    );
    let p = write_scene(
        &xml,
        &[
            ("v.bin", &binary_file(3, &verts)),
            ("f.bin", &binary_file(1, &faces)),
        ],
    );
    let l = load(&p, &LoadOptions::default()).unwrap();
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert_eq!(m.positions[1], Vec3::new(2.0, 0.0, 0.0));
    assert!(l.warnings.iter().any(|w| w.message.contains("<Unused>")));

    let short = write_scene(
        &xml,
        &[
            ("v.bin", &binary_file(4, &verts)),
            ("f.bin", &binary_file(1, &faces)),
        ],
    );
    let e = load(&short, &LoadOptions::default()).unwrap_err();
    assert!(
        e.message.contains("v.bin") && e.message.contains("claims"),
        "{e}"
    );
}

#[test]
fn ply_and_obj_mesh_files() {
    let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n";
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    let objects = r#"<Mesh id="1" shadingMode="smooth"><Material>1</Material><Faces plyFile="m/quad.ply"/></Mesh>
      <Mesh id="2"><Material>1</Material><Faces plyFile="m/quad.obj"/></Mesh>"#;
    let p = write_scene(
        &scene_with("", objects),
        &[
            ("m/quad.ply", ply.as_bytes()),
            ("m/quad.obj", obj.as_bytes()),
        ],
    );
    let l = load(&p, &LoadOptions::default()).unwrap();
    for s in &l.scene.shapes {
        let Shape::Mesh(m) = s else { panic!() };
        assert_eq!(m.indices.len(), 2, "quad split in two");
        assert_eq!(m.positions.len(), 4);
    }
    let Shape::Mesh(m) = &l.scene.shapes[0] else {
        panic!()
    };
    assert_eq!(m.normals.len(), 4, "PLY normals kept");
}

#[test]
fn bare_mesh_files_are_framed() {
    let obj = "v 0 0 0\nv 10 0 0\nv 10 10 0\nf 1 2 3\n";
    let d = temp_dir();
    let p = d.join("tri.obj");
    std::fs::write(&p, obj).unwrap();
    let l = load(&p, &LoadOptions::default()).unwrap();
    let s = &l.scene;
    assert_eq!(s.cameras.len(), 1);
    assert_eq!(s.lights.len(), 1);
    assert!(s.ambient_light.max_element() > 0.0);
    let c = &s.cameras[0];
    // The camera looks at the box centre from outside the box.
    let to_center = (Vec3::new(5.0, 5.0, 0.0) - c.position).normalize();
    assert!(to_center.dot(c.gaze) > 0.999);
    assert!(c.position.z > 7.0);
}

#[test]
fn windows_separators_and_relative_paths_resolve_against_the_scene_folder() {
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let objects =
        r#"<Mesh id="1"><Material>1</Material><Faces plyFile="..\shared\tri.ply"/></Mesh>"#;
    let d = temp_dir();
    std::fs::create_dir_all(d.join("scenes")).unwrap();
    std::fs::create_dir_all(d.join("shared")).unwrap();
    std::fs::write(d.join("shared/tri.ply"), ply).unwrap();
    let p = d.join("scenes/s.xml");
    std::fs::write(&p, scene_with("", objects)).unwrap();
    let l = load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(l.scene.triangle_count(), 1);
    // Run from elsewhere: the path must not depend on the working directory.
    assert!(std::env::current_dir().unwrap() != d.join("scenes"));
}

/// 1-based line of the `n`-th (0-based) occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str, n: usize) -> usize {
    let at = text.match_indices(needle).nth(n).unwrap().0;
    text[..at].matches('\n').count() + 1
}

/// A 2018 file defines `<Rotation id="1">` twice and refers to `r1` and `r2`:
/// read by place in the list (the course's parsers index the list), with a
/// warning naming both lines.
#[test]
fn a_repeated_rotation_id_is_read_by_place_with_a_warning() {
    let defs = r#"<Rotation id="1">90 0 0 1</Rotation>
    <Rotation id="1">90 1 0 0</Rotation>
    <Rotation id="3">180 0 1 0</Rotation>"#;
    let objects = r#"<Mesh id="1"><Material>1</Material><Transformations>r1</Transformations><Faces>1 2 3</Faces></Mesh>
        <Mesh id="2"><Material>1</Material><Transformations>r2</Transformations><Faces>1 2 3</Faces></Mesh>
        <Mesh id="3"><Material>1</Material><Transformations>r3</Transformations><Faces>1 2 3</Faces></Mesh>"#;
    let xml = scene_with(&transforms(defs), objects);
    let l = load_ok(&xml);
    let image = |i: usize, p: Vec3| {
        l.scene.objects[i]
            .instance
            .object_to_world
            .transform_point3(p)
    };
    // r1: 90° about z takes x to y; r2: 90° about x takes y to z; r3: 180° about y.
    assert!(approx(image(0, Vec3::X), Vec3::Y), "{}", image(0, Vec3::X));
    assert!(approx(image(1, Vec3::Y), Vec3::Z), "{}", image(1, Vec3::Y));
    assert!(approx(image(2, Vec3::X), -Vec3::X), "{}", image(2, Vec3::X));
    let (first, second) = (line_of(&xml, "<Rotation", 0), line_of(&xml, "<Rotation", 1));
    let w = l
        .warnings
        .iter()
        .find(|w| w.message.contains("defined again"))
        .expect("a warning for the repeated id");
    assert!(
        w.message.contains(&format!("lines {first} and {second}"))
            && w.message.contains("Rotation 2"),
        "{}",
        w.message
    );
}

/// Where the ids are not the elements' places, reading by place would change
/// what the other ids mean: a repeated id stays an error naming both lines.
#[test]
fn a_repeated_id_whose_list_is_not_positional_is_an_error() {
    let defs = r#"<Rotation id="1">90 0 0 1</Rotation>
    <Rotation id="1">90 1 0 0</Rotation>
    <Rotation id="2">180 0 1 0</Rotation>"#;
    let objects = r#"<Mesh id="1"><Material>1</Material><Transformations>r2</Transformations><Faces>1 2 3</Faces></Mesh>"#;
    let xml = scene_with(&transforms(defs), objects);
    let e = load_err(&xml).to_string();
    let (first, second) = (line_of(&xml, "<Rotation", 0), line_of(&xml, "<Rotation", 1));
    assert!(
        e.contains("duplicate Rotation 1") && e.contains(&format!("lines {first} and {second}")),
        "{e}"
    );
    assert!(
        e.contains(&format!(":{second}:")),
        "located at the repeat: {e}"
    );
}
