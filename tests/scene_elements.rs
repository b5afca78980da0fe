//! Cameras, tone mapping, renderers, lights, materials, textures, warnings and
//! the lexical tolerance of the loader, each on a small inline scene.

mod common;
use common::*;
use ember::film::Gamma;
use ember::integrator::IntegratorDesc;
use ember::light::{EnvMapping, LightDesc};
use ember::material::MaterialKind;
use ember::scene::{LoadOptions, load};
use ember::texture::{DecalMode, NoiseConversion, TextureKind, Wrap};
use glam::Vec3;
use std::sync::Arc;

fn camera_scene(camera: &str, top: &str) -> String {
    let base = scene_with(top, ONE_MESH);
    let start = base.find("<Cameras>").unwrap();
    let end = base.find("</Cameras>").unwrap() + "</Cameras>".len();
    format!(
        "{}<Cameras>{camera}</Cameras>{}",
        &base[..start],
        &base[end..]
    )
}

#[test]
fn look_at_camera_derives_near_plane_from_fovy_and_aspect() {
    let cam = r#"<Camera id="7" type="lookAt" handedness="left">
        <Position>0 0 10</Position><GazePoint>0 0 0</GazePoint><Up>0 1 0.5</Up>
        <FovY>90</FovY><NearDistance>2</NearDistance>
        <ImageResolution>200 100</ImageResolution><NumSamples>4</NumSamples>
        <ImageName>a.exr</ImageName><FocusDistance>8</FocusDistance><ApertureSize>0.5</ApertureSize></Camera>"#;
    let l = load_ok(&camera_scene(cam, ""));
    let c = &l.scene.cameras[0];
    assert_eq!(c.id, "7");
    assert!(approx(c.gaze, -Vec3::Z));
    assert!(
        approx(c.up, Vec3::Y),
        "up made orthogonal to the gaze: {}",
        c.up
    );
    // top = 2·tan(45°) = 2, right = top·200/100 = 4.
    let np = c.near_plane;
    assert!(
        (np[0] + 4.0).abs() < 1e-5 && (np[1] - 4.0).abs() < 1e-5,
        "{np:?}"
    );
    assert!(
        (np[2] + 2.0).abs() < 1e-5 && (np[3] - 2.0).abs() < 1e-5,
        "{np:?}"
    );
    assert!(c.left_handed);
    assert_eq!((c.width, c.height, c.samples), (200, 100, 4));
    assert_eq!((c.focus_distance, c.aperture_size), (8.0, 0.5));
    assert_eq!(c.integrator, IntegratorDesc::Classic);
}

#[test]
fn old_camera_quirks_warn_but_load() {
    // 2017: a bare <Camera> under <Scene>, 2-number Position, 5-number NearPlane.
    let xml = scene_with("", ONE_MESH).replace(
        "<Cameras>",
        r#"<Camera><Position>1 2</Position><Gaze>0 0 -2</Gaze><Up>0 1 0</Up>
           <NearPlane>-1 1 -1 1 9</NearPlane><NearDistance>1</NearDistance>
           <ImageResolution>8 8</ImageResolution><ImageName>b.png</ImageName></Camera><Cameras>"#,
    );
    let l = load_ok(&xml);
    assert_eq!(l.scene.cameras.len(), 2, "multiple cameras, both dialects");
    let c = &l.scene.cameras[1];
    assert_eq!(c.position, Vec3::new(1.0, 2.0, 0.0));
    assert_eq!(c.near_plane, [-1.0, 1.0, -1.0, 1.0]);
    assert!(l.warnings.iter().any(|w| w.message.contains("2-number")));
    assert!(l.warnings.iter().any(|w| w.message.contains("5-number")));
}

#[test]
fn tonemap_gamma_and_renderers() {
    let cam = r#"<Camera id="1"><Position>0 0 1</Position><Gaze>0 0 -1</Gaze><Up>0 1 0</Up>
        <NearPlane>-1 1 -1 1</NearPlane><NearDistance>1</NearDistance><ImageResolution>4 4</ImageResolution>
        <ImageName>x.exr</ImageName>
        <Tonemap><TMO>Photographic</TMO><TMOOptions>0.36 2.5</TMOOptions><Saturation>0.8</Saturation></Tonemap>
        <GammaCorrection>sRGB</GammaCorrection>
        <Renderer>PathTracing</Renderer><RendererParams>NextEventEstimation RussianRoulette</RendererParams></Camera>
      <Camera id="2"><Position>0 0 1</Position><Gaze>0 0 -1</Gaze><Up>0 1 0</Up>
        <NearPlane>-1 1 -1 1</NearPlane><NearDistance>1</NearDistance><ImageResolution>4 4</ImageResolution>
        <ImageName>y.png</ImageName><Tonemap><TMOOptions>0.18 1</TMOOptions><Gamma>2.2</Gamma></Tonemap></Camera>"#;
    let l = load_ok(&camera_scene(
        cam,
        "<Integrator>PathTracing</Integrator><IntegratorParams>ImportanceSampling</IntegratorParams>",
    ));
    let [a, b] = &l.scene.cameras[..] else {
        panic!()
    };
    let t = a.tonemap.unwrap();
    assert_eq!(
        (t.key, t.burn_percent, t.saturation, t.gamma),
        (0.36, 2.5, 0.8, Gamma::Srgb)
    );
    let IntegratorDesc::PathTracing(p) = a.integrator else {
        panic!()
    };
    assert!(p.next_event_estimation && p.russian_roulette && !p.importance_sampling);
    assert_eq!(b.tonemap.unwrap().gamma, Gamma::Power(2.2));
    // Camera 2 has no Renderer: the 2018 scene-level Integrator applies, and
    // the 2018 path tracer always estimates direct light (NEE on).
    let IntegratorDesc::PathTracing(p) = b.integrator else {
        panic!("{:?}", b.integrator)
    };
    assert!(p.importance_sampling && p.next_event_estimation && !p.russian_roulette);
}

#[test]
fn lights_of_every_kind() {
    let lights = r#"<Lights>
        <AmbientLight>1 2 3</AmbientLight><AmbientLight>1 1 1</AmbientLight>
        <PointLight id="1"><Position>0 5 0</Position><Intensity>10 10 10</Intensity></PointLight>
        <SpotLight id="1"><Position>0 0 0</Position><Direction>0 -2 0</Direction>
          <Intensity>1 1 1</Intensity><CoverageAngle>40</CoverageAngle><FalloffAngle>20</FalloffAngle></SpotLight>
        <DirectionalLight id="1"><Direction>0 0 -3</Direction><Radiance>7 7 7</Radiance></DirectionalLight>
        <AreaLight id="1"><Position>0 9 0</Position><Normal>0 -1 0</Normal><Size>3</Size><Radiance>5 5 5</Radiance></AreaLight>
        <AreaLight id="2"><Position>1 1 1</Position><EdgeVector1>2 0 0</EdgeVector1><EdgeVector2>0 0 4</EdgeVector2>
          <Intensity>1 1 1</Intensity></AreaLight>
      </Lights>"#;
    let l = load_ok(&scene_with(lights, ONE_MESH));
    let s = &l.scene;
    assert_eq!(s.ambient_light, Vec3::new(2.0, 3.0, 4.0));
    assert_eq!(s.lights.len(), 5);
    let LightDesc::Spot {
        direction,
        coverage_deg,
        falloff_deg,
        ..
    } = s.lights[1]
    else {
        panic!()
    };
    assert!(approx(direction, -Vec3::Y));
    assert_eq!(
        (coverage_deg, falloff_deg),
        (20.0, 10.0),
        "full angles halved"
    );
    let LightDesc::Directional { direction, .. } = s.lights[2] else {
        panic!()
    };
    assert!(approx(direction, -Vec3::Z));
    let LightDesc::Area {
        center,
        edge_u,
        edge_v,
        ..
    } = s.lights[3]
    else {
        panic!()
    };
    assert_eq!(center, Vec3::new(0.0, 9.0, 0.0));
    assert!((edge_u.length() - 3.0).abs() < 1e-5 && (edge_v.length() - 3.0).abs() < 1e-5);
    assert!(
        edge_u.dot(Vec3::Y).abs() < 1e-5
            && edge_v.dot(Vec3::Y).abs() < 1e-5
            && edge_u.dot(edge_v).abs() < 1e-5
    );
    let LightDesc::Area { center, .. } = s.lights[4] else {
        panic!()
    };
    assert_eq!(
        center,
        Vec3::new(2.0, 1.0, 3.0),
        "EdgeVector form: Position is a corner"
    );
}

fn tiny_png() -> Vec<u8> {
    let mut img = image::RgbImage::new(2, 2);
    img.put_pixel(1, 0, image::Rgb([255, 128, 0]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

#[test]
fn textures_in_both_dialects_share_decoded_images() {
    let extra = r#"<Textures>
        <Images><Image id="1">t/a.png</Image></Images>
        <TextureMap id="1" type="image"><ImageId>1</ImageId><DecalMode>bump_normal</DecalMode>
          <BumpFactor>3</BumpFactor><Interpolation>nearest</Interpolation></TextureMap>
        <TextureMap id="2" type="perlin"><NoiseConversion>absval</NoiseConversion><NoiseScale>10</NoiseScale></TextureMap>
        <TextureMap id="3" type="checkerboard"><Scale>2</Scale><Offset>0.5</Offset>
          <BlackColor>0 0 0</BlackColor><WhiteColor>1 1 1</WhiteColor><DecalMode>replace_kd</DecalMode></TextureMap>
        <Texture id="4" bumpmap="true" bumpmapMultiplier="2"><ImageName>t/a.png</ImageName>
          <DecalMode>blend_kd</DecalMode><Normalizer>100</Normalizer><Appearance>clamp</Appearance></Texture>
        <Texture id="5"><ImageName>perlin</ImageName><Appearance>vein</Appearance><ScalingFactor>3</ScalingFactor></Texture>
      </Textures>
      <BackgroundTexture>t/a.png</BackgroundTexture>
      <TexCoordData>0 0 1 0 1 1 0 1</TexCoordData>"#;
    let objects = r#"<Mesh id="1"><Material>1</Material><Textures>1 2 3</Textures><Faces>1 2 3</Faces></Mesh>
        <Mesh id="2"><Material>1</Material><Texture>4</Texture><Faces>1 2 3</Faces></Mesh>"#;
    let p = write_scene(&scene_with(extra, objects), &[("t/a.png", &tiny_png())]);
    let l = load(&p, &LoadOptions::default()).unwrap();
    let t = &l.scene.textures;
    assert_eq!(
        t.len(),
        7,
        "3 maps + bump texture as two + perlin + background"
    );
    let TextureKind::Image { image, .. } = &t[0].kind else {
        panic!()
    };
    assert_eq!((image.width, image.height), (2, 2));
    assert_eq!(image.texels.get(1), Some(Vec3::new(255.0, 128.0, 0.0)));
    // An 8-bit file keeps its bytes: three per texel.
    assert!(matches!(image.texels, ember::texture::Texels::Bytes(_)));
    assert_eq!(image.texels.bytes(), 4 * 3);
    assert_eq!(
        (t[0].decal, t[0].bump_factor, t[0].normalizer),
        (DecalMode::BumpNormal, 3.0, 255.0)
    );
    let TextureKind::Perlin {
        scale, conversion, ..
    } = t[1].kind
    else {
        panic!()
    };
    assert_eq!((scale, conversion), (10.0, NoiseConversion::AbsoluteValue));
    assert!(matches!(
        t[2].kind,
        TextureKind::Checkerboard {
            scale: 2.0,
            offset: 0.5,
            ..
        }
    ));
    assert_eq!(
        (t[3].decal, t[4].decal),
        (DecalMode::BlendKd, DecalMode::BumpNormal)
    );
    assert_eq!((t[3].normalizer, t[4].bump_factor), (100.0, 2.0));
    let wraps: Vec<_> = [0, 3, 4, 6]
        .iter()
        .map(|&i| match &t[i].kind {
            TextureKind::Image { wrap, .. } => *wrap,
            _ => panic!(),
        })
        .collect();
    assert_eq!(
        wraps,
        [Wrap::Repeat, Wrap::Clamp, Wrap::Clamp, Wrap::Clamp],
        "2019 Appearance clamp; the background never tiles"
    );
    assert_eq!(
        l.scene.objects[1].textures,
        vec![3, 4],
        "old bump texture gives both"
    );
    let TextureKind::Perlin { conversion, .. } = t[5].kind else {
        panic!()
    };
    assert_eq!(conversion, NoiseConversion::AbsoluteValue);
    assert_eq!(l.scene.background_texture, Some(6));
    let images: Vec<_> = [0, 3, 6]
        .iter()
        .map(|&i| match &t[i].kind {
            TextureKind::Image { image, .. } => image.clone(),
            _ => panic!(),
        })
        .collect();
    assert!(
        Arc::ptr_eq(&images[0], &images[1]) && Arc::ptr_eq(&images[0], &images[2]),
        "decoded once"
    );
}

#[test]
fn environment_light_from_image_id_or_path() {
    let extra = r#"<Textures><Images><Image id="1">env.png</Image></Images></Textures>
      <Lights><SphericalDirectionalLight id="1" type="probe"><ImageId>1</ImageId></SphericalDirectionalLight>
      <SphericalDirectionalLight id="2"><EnvMapName>env.png</EnvMapName></SphericalDirectionalLight></Lights>"#;
    let p = write_scene(&scene_with(extra, ONE_MESH), &[("env.png", &tiny_png())]);
    let l = load(&p, &LoadOptions::default()).unwrap();
    let LightDesc::Environment { mapping, scale, .. } = &l.scene.lights[0] else {
        panic!()
    };
    assert_eq!((*mapping, *scale), (EnvMapping::Probe, 1.0 / 255.0));
    let LightDesc::Environment { mapping, .. } = &l.scene.lights[1] else {
        panic!()
    };
    assert_eq!(*mapping, EnvMapping::LatLong);
}

#[test]
fn materials_in_both_dialects() {
    let extra = r#"<BRDFs><TorranceSparrow id="1" kdfresnel="true"><Exponent>50</Exponent>
        <RefractiveIndex>1.5</RefractiveIndex></TorranceSparrow></BRDFs>"#;
    let xml = scene_with(extra, ONE_MESH).replace(
        "</Materials>",
        r#"<Material id="2" type="conductor" BRDF="1" degamma="true"><DiffuseReflectance>0.5 1 0</DiffuseReflectance>
             <RefractionIndex>0.135</RefractionIndex><AbsorptionIndex>3.9</AbsorptionIndex><Roughness>0.1</Roughness></Material>
           <Material id="3"><Transparency>0.99 0.99 0.99</Transparency><RefractionIndex>1.5</RefractionIndex></Material>
           <Material id="4"><MirrorReflectance>1 1 1</MirrorReflectance></Material>
           <Material id="5" type="dielectric"><AbsorptionCoefficient>0.1 0 0.1</AbsorptionCoefficient></Material>
         </Materials>"#,
    );
    let l = load_ok(&xml);
    let m = &l.scene.materials;
    assert_eq!(m[0].kind, MaterialKind::Plain);
    assert_eq!(m[1].kind, MaterialKind::Conductor);
    assert!(
        (m[1].diffuse.x - 0.5f32.powf(2.2)).abs() < 1e-6 && m[1].diffuse.y == 1.0,
        "degamma"
    );
    let brdf = m[1].brdf.unwrap();
    assert!(brdf.kd_fresnel && brdf.refractive_index == Some(1.5) && brdf.exponent == 50.0);
    assert_eq!((m[1].absorption_index, m[1].roughness), (3.9, 0.1));
    assert_eq!(m[2].kind, MaterialKind::Dielectric);
    assert_eq!(m[3].kind, MaterialKind::Mirror);
    assert_eq!(m[4].absorption_coefficient, Vec3::new(0.1, 0.0, 0.1));
}

#[test]
fn unread_elements_warn_with_location_and_strict_fails() {
    let xml = scene_with(
        "<ClampSamples>10</ClampSamples>",
        r#"<Mesh id="1" colour="red"><Material>1</Material><Faces>1 2 3</Faces></Mesh>"#,
    );
    let l = load_ok(&xml);
    let w: Vec<String> = l.warnings.iter().map(|w| w.to_string()).collect();
    let clamp = w
        .iter()
        .find(|m| m.contains("<ClampSamples>"))
        .expect("ClampSamples warned");
    let line = xml
        .lines()
        .position(|l| l.contains("<ClampSamples>"))
        .unwrap()
        + 1;
    assert!(clamp.contains(&format!("scene.xml:{line}:1:")), "{clamp}");
    assert!(w.iter().any(|m| m.contains("colour")), "{w:?}");
    let p = write_scene(&xml, &[]);
    let e = load(
        &p,
        &LoadOptions {
            strict: true,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.message.contains("strict"), "{e}");
}

#[test]
fn lexical_tolerance() {
    let mut xml = String::from("\u{feff}<?xml version=\"1.0\"?>\r\n<!-- header -->\r\n");
    xml.push_str(
        &scene_with(
            "<BackgroundColor>1e+01,\t-0.000000 , 7.7898e-009</BackgroundColor><ShadowRayEpsilon>1e-3</ShadowRayEpsilon>",
            r#"<Mesh id = "1"><Material> 1 </Material><Faces>1 2 <!-- split --> 3
                </Faces></Mesh><TexCoordData/>"#,
        )
        .replace('\n', "\r\n"),
    );
    let l = load_ok(&xml);
    assert_eq!(l.scene.background, Vec3::new(10.0, 0.0, 7.7898e-9));
    assert_eq!(l.scene.triangle_count(), 1);
    assert_eq!(l.scene.shadow_ray_epsilon, 1e-3);
}

#[test]
fn errors_name_file_line_column_and_element() {
    let xml = scene_with(
        "",
        r#"<Mesh id="3"><Material>1</Material><Faces>1 2 120</Faces></Mesh>"#,
    );
    let e = load_err(&xml);
    let s = e.to_string();
    assert!(
        s.contains("scene.xml:")
            && s.contains("Mesh 3")
            && s.contains("120")
            && s.contains("4 vertices"),
        "{s}"
    );
    let line = xml
        .lines()
        .position(|l| l.contains("Mesh id=\"3\""))
        .unwrap() as u32
        + 1;
    assert_eq!(e.location.line, line, "{s}");
    assert!(e.location.column > 1);
}

#[test]
fn scene_level_settings_and_defaults() {
    let l = load_ok(&scene_with("", ONE_MESH));
    let s = &l.scene;
    assert_eq!(s.max_recursion_depth, ember::scene::DEFAULT_MAX_DEPTH);
    assert_eq!(s.shadow_ray_epsilon, ember::scene::DEFAULT_SHADOW_EPSILON);
    assert_eq!(
        s.intersection_test_epsilon,
        ember::scene::DEFAULT_INTERSECTION_EPSILON
    );
    assert!(!s.backface_culling);
    assert_eq!(s.cameras[0].samples, 1);
    let top = "<MaxRecursionDepth>3</MaxRecursionDepth><BackfaceCulling>true</BackfaceCulling>
        <IntersectionTestEpsilon>1e-2</IntersectionTestEpsilon><BackgroundColor>1 2 3</BackgroundColor>";
    let l = load_ok(&scene_with(top, ONE_MESH));
    let s = &l.scene;
    assert_eq!((s.max_recursion_depth, s.backface_culling), (3, true));
    assert_eq!(
        (s.intersection_test_epsilon, s.background),
        (1e-2, Vec3::new(1.0, 2.0, 3.0))
    );
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
}

#[test]
fn summary_lists_cameras_geometry_and_lights() {
    let lights = r#"<Lights><AmbientLight>1 1 1</AmbientLight>
        <PointLight id="1"><Position>0 5 0</Position><Intensity>10 10 10</Intensity></PointLight></Lights>"#;
    let objects = format!(
        "{ONE_MESH}<MeshInstance id=\"2\" baseMeshId=\"1\"/><Sphere id=\"1\"><Material>1</Material><Center>1</Center><Radius>1</Radius></Sphere>"
    );
    let l = load_ok(&scene_with(lights, &objects));
    let s = ember::scene::summary(&l);
    for needle in [
        "40×30",
        "1 spp",
        "classic",
        "objects: 3",
        "2 meshes, 1 spheres",
        "1 extra instances",
        "triangles: 4 in the world, 2 stored",
        "1 point",
        "materials: 1",
    ] {
        assert!(s.contains(needle), "{needle:?} missing from:\n{s}");
    }
}
