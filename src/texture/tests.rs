//! Texture tests: image filtering conventions, mip-maps, procedural patterns,
//! decal modes, normal and bump mapping.

use super::decal::{self, Shade};
use super::image::{Level, MipChain};
use super::*;
use crate::geometry::SurfaceInteraction;
use glam::Affine3A;

/// A `w × h` image whose texel (i, j) is (i, j, 100 + i + 10 j).
fn ramp_image(w: u32, h: u32) -> Arc<ImageData> {
    let texels = (0..h)
        .flat_map(|j| {
            (0..w).map(move |i| Vec3::new(i as f32, j as f32, 100.0 + (i + 10 * j) as f32))
        })
        .collect();
    Arc::new(ImageData {
        path: PathBuf::from("ramp"),
        width: w,
        height: h,
        texels,
        hdr: false,
    })
}

fn image_texture(img: Arc<ImageData>, interpolation: Interpolation, decal: DecalMode) -> Texture {
    let kind = TextureKind::Image {
        image: img,
        interpolation,
        wrap: Wrap::Repeat,
    };
    Texture::new(kind, decal)
}

#[test]
fn bilinear_at_texel_positions_equals_texels() {
    let img = ramp_image(5, 4);
    let l = Level::of(&img).unwrap();
    for j in 0..4 {
        for i in 0..5 {
            let uv = Vec2::new(i as f32 / 5.0, j as f32 / 4.0);
            let expect = img.texels.get((j * 5 + i) as usize).unwrap();
            assert!((l.bilinear(uv) - expect).length() < 1e-3, "({i},{j})");
            assert_eq!(l.nearest(uv), expect);
        }
    }
    // Halfway between texels (1, 2) and (2, 2): the average.
    let mid = l.bilinear(Vec2::new(1.5 / 5.0, 2.0 / 4.0));
    assert!((mid - Vec3::new(1.5, 2.0, 121.5)).length() < 1e-3, "{mid}");
}

#[test]
fn v_zero_is_the_top_row_and_u_repeats() {
    let img = ramp_image(4, 3);
    let l = Level::of(&img).unwrap();
    assert_eq!(l.nearest(Vec2::new(0.0, 0.0)).y, 0.0); // top row j = 0
    assert_eq!(l.nearest(Vec2::new(0.0, 0.99)).y, 2.0); // bottom row
    assert_eq!(
        l.nearest(Vec2::new(1.25, 0.0)),
        l.nearest(Vec2::new(0.25, 0.0))
    );
    assert_eq!(
        l.nearest(Vec2::new(-0.75, 0.0)),
        l.nearest(Vec2::new(0.25, 0.0))
    );
    // Past the last column bilinear wraps to column 0; below the last row it clamps.
    let seam = l.bilinear(Vec2::new(3.5 / 4.0, 0.0));
    assert!((seam.x - 1.5).abs() < 1e-3, "{seam}"); // (3 + 0) / 2
    assert_eq!(l.bilinear(Vec2::new(0.0, 1.5)).y, 2.0);
    // Garbage coordinates do not panic.
    let _ = l.bilinear(Vec2::new(f32::NAN, f32::INFINITY));
    let _ = l.nearest(Vec2::new(1e30, -1e30));
}

#[test]
fn clamped_u_extends_the_edge_columns() {
    let img = ramp_image(4, 3);
    let l = Level::of(&img).unwrap().with_wrap(Wrap::Clamp);
    // Inside the image nothing changes.
    let repeat = Level::of(&img).unwrap();
    assert_eq!(
        l.nearest(Vec2::new(0.3, 0.5)),
        repeat.nearest(Vec2::new(0.3, 0.5))
    );
    // Outside, the edge column: no tiling.
    assert_eq!(l.nearest(Vec2::new(1.25, 0.0)).x, 3.0);
    assert_eq!(l.nearest(Vec2::new(-0.75, 0.0)).x, 0.0);
    // Bilinear does not blend across the seam (repeat gives (3 + 0) / 2).
    let edge = l.bilinear(Vec2::new(3.5 / 4.0, 0.0));
    assert!((edge.x - 3.0).abs() < 1e-3, "{edge}");
    let _ = l.bilinear(Vec2::new(f32::NAN, f32::INFINITY));
    let _ = l.nearest(Vec2::new(1e30, -1e30));
    // Through a texture and its mip chain too.
    let chain = MipChain::build(img.clone());
    let far = Vec2::new(5.2, 0.5);
    assert_eq!(
        chain.trilinear(far, 0.0, Wrap::Clamp),
        l.bilinear(Vec2::new(1.0, 0.5))
    );
    let mut t = image_texture(img, Interpolation::Nearest, DecalMode::ReplaceKd);
    assert_eq!(t.eval(Vec2::new(1.25, 0.0), Vec3::ZERO).x, 1.0); // tiles: column 1
    if let TextureKind::Image { wrap, .. } = &mut t.kind {
        *wrap = Wrap::Clamp;
    }
    assert_eq!(t.eval(Vec2::new(1.25, 0.0), Vec3::ZERO).x, 3.0);
}

/// The same 8-bit image kept as bytes and as floats.
fn byte_and_float_images(w: u32, h: u32) -> (Arc<ImageData>, Arc<ImageData>) {
    let bytes: Vec<u8> = (0..w * h * 3).map(|k| (k * 37 % 256) as u8).collect();
    let floats: Vec<Vec3> = bytes
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
        .collect();
    let image = |texels: Texels| {
        Arc::new(ImageData {
            path: PathBuf::from("bytes"),
            width: w,
            height: h,
            texels,
            hdr: false,
        })
    };
    (image(Texels::Bytes(bytes)), image(floats.into()))
}

#[test]
fn byte_texels_read_as_the_floats_they_stand_for() {
    let (b, f) = byte_and_float_images(7, 5);
    assert_eq!(b.texels.len(), 35);
    assert_eq!(b.texels.bytes() * 4, f.texels.bytes());
    assert!(b.texels.iter().eq(f.texels.iter()));
    assert_eq!(b.texels.get(35), None);
    let us = [
        0.0, 0.07, 0.5, 0.93, 0.999, 1.0, 1.3, 1.99, 2.5, -0.01, -0.6, -1.5, 37.2, 1e6, -1e6,
    ];
    let vs = [0.0, 0.31, 0.5, 0.99, 1.0, -0.2, 1.4];
    for wrap in [Wrap::Repeat, Wrap::Clamp] {
        let (lb, lf) = (
            Level::of(&b).unwrap().with_wrap(wrap),
            Level::of(&f).unwrap().with_wrap(wrap),
        );
        for &u in &us {
            for &v in &vs {
                let uv = Vec2::new(u, v);
                assert_eq!(lb.bilinear(uv), lf.bilinear(uv), "{wrap:?} {uv}");
                assert_eq!(lb.nearest(uv), lf.nearest(uv), "{wrap:?} {uv}");
            }
        }
        // Texel indices a lookup can ask for, near and far outside the image.
        for i in [-15, -8, -7, -6, -1, 0, 3, 6, 7, 8, 13, 14, 15, 1000] {
            for j in [-1, 0, 2, 4, 5, 9] {
                assert_eq!(lb.texel(i, j), lf.texel(i, j), "{wrap:?} ({i}, {j})");
            }
        }
    }
    // Repeat takes every index modulo the width; the fast paths must agree.
    let l = Level::of(&f).unwrap();
    for i in -30..30i64 {
        assert_eq!(l.texel(i, 1), l.texel(i.rem_euclid(7), 1), "{i}");
    }
    let (mb, mf) = (MipChain::build(b), MipChain::build(f));
    for k in 0..mf.level_count() {
        let (lb, lf) = (mb.level(k).unwrap(), mf.level(k).unwrap());
        assert!(lb.texels.iter().eq(lf.texels.iter()), "level {k}");
    }
}

#[test]
fn mip_level_zero_is_the_image_and_levels_preserve_the_mean() {
    let img = ramp_image(8, 4);
    let chain = MipChain::build(img.clone());
    assert_eq!(chain.level_count(), 4); // 8×4, 4×2, 2×1, 1×1
    let l0 = chain.level(0).unwrap();
    assert_eq!(l0.texels, img.texels.as_slice());
    let mean = |l: Level<'_>| l.texels.iter().sum::<Vec3>() / l.texels.len() as f32;
    let m0 = mean(l0);
    for k in 1..4 {
        let l = chain.level(k).unwrap();
        assert!((mean(l) - m0).length() < 1e-3, "level {k}");
    }
    let top = chain.level(3).unwrap();
    assert_eq!((top.width, top.height), (1, 1));
    // Footprint 0 reads level 0; a whole-image footprint reads the 1×1 level.
    let uv = Vec2::new(0.3, 0.6);
    assert_eq!(chain.trilinear(uv, 0.0, Wrap::Repeat), l0.bilinear(uv));
    assert!((chain.trilinear(uv, 1.0, Wrap::Repeat) - m0).length() < 1e-3);
    // Between levels it blends.
    let half = chain.trilinear(uv, 1.5 / 8.0, Wrap::Repeat);
    let a = chain.level(0).unwrap().bilinear(uv);
    let b = chain.level(1).unwrap().bilinear(uv);
    let t = (1.5f32).log2();
    assert!((half - (a * (1.0 - t) + b * t)).length() < 1e-3);
}

#[test]
fn mip_chain_handles_odd_sizes_and_is_shared() {
    let img = ramp_image(5, 3);
    let chain = MipChain::build(img.clone());
    assert_eq!(chain.level_count(), 4); // 5×3, 3×2, 2×1, 1×1
    let a = image::mip_chain(&img);
    let b = image::mip_chain(&img);
    assert!(Arc::ptr_eq(&a, &b));
    let empty = Arc::new(ImageData {
        path: PathBuf::new(),
        width: 0,
        height: 0,
        texels: Texels::Floats(vec![]),
        hdr: false,
    });
    assert_eq!(MipChain::build(empty.clone()).level_count(), 0);
    let t = image_texture(empty, Interpolation::Trilinear, DecalMode::ReplaceKd);
    assert_eq!(t.eval_footprint(Vec2::ZERO, Vec3::ZERO, 0.5), Vec3::ZERO);
}

#[test]
fn normalizer_and_degamma() {
    let mut t = image_texture(
        ramp_image(4, 4),
        Interpolation::Nearest,
        DecalMode::ReplaceKd,
    );
    t.normalizer = 255.0;
    let c = t.eval(Vec2::new(0.5, 0.25), Vec3::ZERO); // texel (2, 1) = (2, 1, 112)
    assert!((c - Vec3::new(2.0, 1.0, 112.0) / 255.0).length() < 1e-6);
    t.degamma = true;
    let d = t.eval(Vec2::new(0.5, 0.25), Vec3::ZERO);
    assert!((d.z - (112.0f32 / 255.0).powf(2.2)).abs() < 1e-6);
}

#[test]
fn checkerboard_follows_the_course_pseudocode() {
    let (black, white) = (Vec3::ZERO, Vec3::ONE);
    let c = |p: Vec3| checkerboard(p, 1.0, 0.0, black, white);
    // Cell (0,0,0): x = y = z = even → (false != false) != false = false → white.
    assert_eq!(c(Vec3::new(0.5, 0.5, 0.5)), white);
    // One odd coordinate → black; two odd → white; three → black.
    assert_eq!(c(Vec3::new(1.5, 0.5, 0.5)), black);
    assert_eq!(c(Vec3::new(1.5, 1.5, 0.5)), white);
    assert_eq!(c(Vec3::new(1.5, 1.5, 1.5)), black);
    // C truncation: (int)(-0.5) = 0, so the cells at 0 are two units wide.
    assert_eq!(c(Vec3::new(-0.5, 0.5, 0.5)), white);
    assert_eq!(c(Vec3::new(-1.5, 0.5, 0.5)), black);
    // Offset and scale: (p + offset) · scale.
    let s = |p: Vec3| checkerboard(p, 0.1, 5.0, black, white);
    assert_eq!(s(Vec3::new(4.0, 0.0, 0.0)), white); // 0.9 → 0
    assert_eq!(s(Vec3::new(6.0, 0.0, 0.0)), black); // 1.1 → 1
}

#[test]
fn perlin_texture_converts_and_scales() {
    let noise = TextureKind::Perlin {
        scale: 3.0,
        conversion: NoiseConversion::AbsoluteValue,
        octaves: 1,
    };
    let t = Texture::new(noise, DecalMode::ReplaceKd);
    let p = Vec3::new(0.1, 0.2, 0.3);
    let v = t.eval(Vec2::ZERO, p);
    assert!((v.x - perlin::noise(p * 3.0).abs()).abs() < 1e-6);
    assert!(v.x == v.y && v.y == v.z && (0.0..=1.0).contains(&v.x));
}

fn flat_si() -> SurfaceInteraction {
    SurfaceInteraction {
        p: Vec3::ZERO,
        ng: Vec3::Z,
        ns: Vec3::Z,
        uv: Vec2::new(0.5, 0.5),
        p_object: Vec3::new(0.3, 0.4, 0.0),
        dpdu: Vec3::X * 2.0,
        dpdv: Vec3::Y * 3.0,
        wo: Vec3::Z,
        front_face: true,
        t: 1.0,
        object: 0,
        prim: 0,
    }
}

fn shade() -> Shade {
    Shade {
        kd: Vec3::new(0.2, 0.4, 0.6),
        ks: Vec3::splat(0.5),
        ambient: Vec3::splat(0.1),
        replace_all: None,
    }
}

fn constant_image(c: Vec3) -> Arc<ImageData> {
    Arc::new(ImageData {
        path: PathBuf::new(),
        width: 2,
        height: 2,
        texels: vec![c; 4].into(),
        hdr: false,
    })
}

#[test]
fn decal_modes_change_what_they_name() {
    let c = Vec3::new(1.0, 0.0, 0.5);
    let xf = Affine3A::IDENTITY;
    let mut si = flat_si();
    let run = |mode, si: &mut SurfaceInteraction| {
        let mut s = shade();
        decal::apply(
            &image_texture(constant_image(c), Interpolation::Bilinear, mode),
            si,
            &mut s,
            &xf,
            0.0,
        );
        s
    };
    let s = run(DecalMode::ReplaceKd, &mut si);
    assert_eq!((s.kd, s.ks, s.replace_all), (c, shade().ks, None));
    let s = run(DecalMode::BlendKd, &mut si);
    assert_eq!(s.kd, 0.5 * (c + shade().kd));
    let s = run(DecalMode::ReplaceKs, &mut si);
    assert_eq!((s.kd, s.ks), (shade().kd, c));
    let s = run(DecalMode::ReplaceAll, &mut si);
    assert_eq!(s.replace_all, Some(c));
    let s = run(DecalMode::ReplaceBackground, &mut si);
    assert_eq!(s, shade());
    assert_eq!(si.ns, Vec3::Z);
}

#[test]
fn normal_map_identity_and_tilt() {
    let xf = Affine3A::IDENTITY;
    // (0.5, 0.5, 1) encodes the unperturbed normal.
    let mut si = flat_si();
    let mut s = shade();
    decal::apply(
        &image_texture(
            constant_image(Vec3::new(0.5, 0.5, 1.0)),
            Interpolation::Nearest,
            DecalMode::ReplaceNormal,
        ),
        &mut si,
        &mut s,
        &xf,
        0.0,
    );
    assert!((si.ns - Vec3::Z).length() < 1e-6);
    // (1, 0.5, 0.5) tilts fully towards T = ∂p/∂u = +x (then stays above ng).
    let mut si = flat_si();
    decal::apply(
        &image_texture(
            constant_image(Vec3::new(1.0, 0.5, 0.75)),
            Interpolation::Nearest,
            DecalMode::ReplaceNormal,
        ),
        &mut si,
        &mut s,
        &xf,
        0.0,
    );
    let expect = Vec3::new(1.0, 0.0, 0.5).normalize();
    assert!((si.ns - expect).length() < 1e-5, "{}", si.ns);
    assert_eq!(s, shade());
}

#[test]
fn bump_with_constant_height_keeps_the_normal_and_a_ramp_tilts_downhill() {
    let xf = Affine3A::IDENTITY;
    let mut si = flat_si();
    let mut s = shade();
    let flat = image_texture(
        constant_image(Vec3::splat(0.7)),
        Interpolation::Bilinear,
        DecalMode::BumpNormal,
    );
    decal::apply(&flat, &mut si, &mut s, &xf, 0.0);
    assert!((si.ns - Vec3::Z).length() < 1e-6);
    // Height grows with u (texel column i → value i): the normal leans to −x.
    let mut ramp = image_texture(
        ramp_image(8, 8),
        Interpolation::Bilinear,
        DecalMode::BumpNormal,
    );
    ramp.normalizer = 8.0;
    let mut si = flat_si();
    decal::apply(&ramp, &mut si, &mut s, &xf, 0.0);
    assert!(si.ns.x < -0.01 && si.ns.z > 0.0, "{}", si.ns);
    assert!((si.ns.length() - 1.0).abs() < 1e-5);
    // A larger bump factor tilts further.
    ramp.bump_factor = 5.0;
    let mut si2 = flat_si();
    decal::apply(&ramp, &mut si2, &mut s, &xf, 0.0);
    assert!(si2.ns.x < si.ns.x);
}

#[test]
fn procedural_bump_follows_the_noise_gradient_through_the_transform() {
    let noise = TextureKind::Perlin {
        scale: 2.0,
        conversion: NoiseConversion::Linear,
        octaves: 1,
    };
    let tex = Texture {
        bump_factor: 0.2,
        ..Texture::new(noise, DecalMode::BumpNormal)
    };
    let si = flat_si();
    let n = decal::bump(&tex, &si, &Affine3A::IDENTITY);
    // Tilt against the gradient's tangential part.
    let h = |p: Vec3| tex.height(Vec2::ZERO, p);
    let e = 1e-3;
    let gx = (h(si.p_object + Vec3::X * e) - h(si.p_object - Vec3::X * e)) / (2.0 * e);
    let gy = (h(si.p_object + Vec3::Y * e) - h(si.p_object - Vec3::Y * e)) / (2.0 * e);
    assert!((gx.abs() + gy.abs()) > 1e-2, "pick a point with a gradient");
    let expect = Vec3::new(-0.2 * gx, -0.2 * gy, 1.0).normalize();
    assert!((n - expect).length() < 1e-3, "{n} vs {expect}");
    // The bump lives in object space: stretching the object by 2 along x halves
    // the slope along x, a uniform scale changes nothing.
    let n2 = decal::bump(&tex, &si, &Affine3A::from_scale(Vec3::new(2.0, 1.0, 1.0)));
    let expect2 = Vec3::new(-0.1 * gx, -0.2 * gy, 1.0).normalize();
    assert!((n2 - expect2).length() < 1e-3, "{n2} vs {expect2}");
    let n3 = decal::bump(&tex, &si, &Affine3A::from_scale(Vec3::splat(5.0)));
    assert!((n3 - n).length() < 1e-4);
}

#[test]
fn image_bump_is_per_texel_on_the_files_own_scale() {
    // Texel (i, j) has grey (2i + 11j + 100) / 3: one texel step raises the height
    // by 2/3 along u and 11/3 along v, whatever the resolution or normalizer.
    // With ∂p/∂u = 2x, ∂p/∂v = 3y and k = 1: n' ∝ (2, 0, 2/3) × (0, 3, 11/3).
    let expect = Vec3::new(-2.0, -22.0 / 3.0, 6.0).normalize();
    for (size, normalizer) in [(8, 1.0), (64, 1.0), (8, 255.0), (64, 255.0)] {
        let mut tex = image_texture(
            ramp_image(size, size),
            Interpolation::Bilinear,
            DecalMode::BumpNormal,
        );
        tex.normalizer = normalizer;
        let n = decal::bump(&tex, &flat_si(), &Affine3A::IDENTITY);
        assert!(
            (n - expect).length() < 1e-4,
            "{size}² / {normalizer}: {n} vs {expect}"
        );
    }
}
