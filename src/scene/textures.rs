//! `<Textures>` in both dialects, and `<BackgroundTexture>`.
//!
//! 2017–19 form (one element per texture; `ImageName` is a path, `perlin` or
//! `checkerboard`):
//! ```xml
//! <Texture id="1" bumpmap="true" bumpmapMultiplier="2" degamma="true">
//!   <ImageName>textures/earth.jpg</ImageName> <Interpolation>bilinear</Interpolation>
//!   <DecalMode>replace_kd</DecalMode> <Normalizer>255</Normalizer>
//!   <ScalingFactor>1</ScalingFactor> <Appearance>patch|vein|clamp|repeat</Appearance>
//!   <Offset>0</Offset> <BlackColor>0 0 0</BlackColor> <WhiteColor>1 1 1</WhiteColor>
//! </Texture>
//! ```
//! A `bumpmap="true"` texture is applied as usual *and* bumps the normal, so it
//! becomes two [`Texture`]s (its decal, then a `BumpNormal`); objects naming it
//! get both.
//!
//! 2021+ form:
//! ```xml
//! <Images><Image id="1">textures/brick.jpg</Image></Images>
//! <TextureMap id="1" type="image|perlin|checkerboard">
//!   <ImageId>1</ImageId> <DecalMode>bump_normal</DecalMode> <BumpFactor>0.1</BumpFactor>
//!   <Interpolation>nearest|bilinear|trilinear</Interpolation> <Normalizer>255</Normalizer>
//!   <NoiseConversion>linear|absval</NoiseConversion> <NoiseScale>10</NoiseScale>
//!   <Scale>1</Scale> <Offset>0</Offset> <BlackColor>..</BlackColor> <WhiteColor>..</WhiteColor>
//! </TextureMap>
//! ```
//! Normalizer defaults to 255 for 8-bit images and 1 for HDR images and procedurals.

use super::images::ImageCache;
use super::read::{Ctx, Result};
use super::xml::Node;
use crate::texture::{
    DecalMode, ImageData, Interpolation, NoiseConversion, Texture, TextureKind, Wrap,
};
use glam::Vec3;
use std::collections::HashMap;
use std::sync::Arc;

/// Textures read from a scene, with the id → texture-index lookup objects use.
#[derive(Default)]
pub struct TextureTable {
    pub textures: Vec<Texture>,
    /// Texture id → indices into `textures` (two for old bump-mapped textures).
    pub by_id: HashMap<String, Vec<u32>>,
    /// `Images/Image` id → decoded image.
    pub images: HashMap<String, Arc<ImageData>>,
    pub background: Option<u32>,
}

impl TextureTable {
    /// Reads `<Textures>` and `<BackgroundTexture>` of `scene`.
    pub fn read(ctx: &mut Ctx<'_>, scene: &Node, cache: &mut ImageCache) -> Result<TextureTable> {
        let mut t = TextureTable::default();
        if let Some(list) = scene.child("Textures") {
            if let Some(images) = list.child("Images") {
                for img in images.children_named("Image") {
                    let id = img
                        .id()
                        .ok_or_else(|| ctx.err(img.pos, "<Image> without id"))?
                        .to_string();
                    let path = ctx.existing_file(img.text_pos, &img.label(), img.text())?;
                    let data = cache.load(ctx, img, &path)?;
                    if t.images.insert(id, data).is_some() {
                        return Err(ctx.err(img.pos, format!("duplicate {}", img.label())));
                    }
                }
            }
            for node in &list.children {
                let made = match node.name.as_str() {
                    "Texture" => old_form(ctx, node.mark(), cache)?,
                    "TextureMap" => vec![new_form(ctx, node.mark(), &t.images)?],
                    _ => continue,
                };
                let id = node
                    .id()
                    .ok_or_else(|| ctx.err(node.pos, format!("<{}> without id", node.name)))?
                    .to_string();
                let mut indices = Vec::new();
                for tex in made {
                    if tex.decal == DecalMode::ReplaceBackground {
                        t.background = Some(t.textures.len() as u32);
                    }
                    indices.push(t.textures.len() as u32);
                    t.textures.push(tex);
                }
                if t.by_id.insert(id, indices).is_some() {
                    return Err(ctx.err(node.pos, format!("duplicate {}", node.label())));
                }
            }
        }
        if let Some(bg) = scene.child("BackgroundTexture") {
            let path = ctx.existing_file(bg.text_pos, "BackgroundTexture", bg.text())?;
            let image = cache.load(ctx, bg, &path)?;
            let normalizer = if image.hdr { 1.0 } else { 255.0 };
            t.background = Some(t.textures.len() as u32);
            t.textures.push(Texture {
                kind: TextureKind::Image {
                    image,
                    interpolation: Interpolation::Bilinear,
                    // The screen maps onto the image; nothing tiles.
                    wrap: Wrap::Clamp,
                },
                decal: DecalMode::ReplaceBackground,
                normalizer,
                bump_factor: 1.0,
                degamma: false,
            });
        }
        Ok(t)
    }
}

fn decal_mode(ctx: &Ctx<'_>, node: &Node) -> Result<DecalMode> {
    let Some(d) = node.child("DecalMode") else {
        return Ok(DecalMode::ReplaceKd);
    };
    Ok(match d.text().to_ascii_lowercase().as_str() {
        "replace_kd" => DecalMode::ReplaceKd,
        "blend_kd" => DecalMode::BlendKd,
        "replace_ks" => DecalMode::ReplaceKs,
        "replace_all" => DecalMode::ReplaceAll,
        "replace_normal" => DecalMode::ReplaceNormal,
        "bump_normal" => DecalMode::BumpNormal,
        "replace_background" => DecalMode::ReplaceBackground,
        other => return Err(ctx.err_at(d, format!("unknown DecalMode {other:?}"))),
    })
}

fn interpolation(ctx: &Ctx<'_>, node: &Node) -> Result<Interpolation> {
    let Some(i) = node.child("Interpolation") else {
        return Ok(Interpolation::Bilinear);
    };
    Ok(match i.text().to_ascii_lowercase().as_str() {
        "nearest" => Interpolation::Nearest,
        "bilinear" => Interpolation::Bilinear,
        "trilinear" => Interpolation::Trilinear,
        other => return Err(ctx.err_at(i, format!("unknown Interpolation {other:?}"))),
    })
}

fn positive(ctx: &Ctx<'_>, node: &Node, name: &str, default: f32) -> Result<f32> {
    match node.child(name) {
        None => Ok(default),
        Some(n) => {
            let v = ctx.f32(n)?;
            if v > 0.0 {
                Ok(v)
            } else {
                Err(ctx.err_at(n, format!("{name} must be positive")))
            }
        }
    }
}

fn checker(ctx: &Ctx<'_>, node: &Node, scale_name: &str) -> Result<TextureKind> {
    Ok(TextureKind::Checkerboard {
        scale: positive(ctx, node, scale_name, 1.0)?,
        offset: ctx.opt_f32(node, "Offset")?.unwrap_or(0.0),
        black: ctx.opt_vec3(node, "BlackColor")?.unwrap_or(Vec3::ZERO),
        white: ctx.opt_vec3(node, "WhiteColor")?.unwrap_or(Vec3::ONE),
    })
}

/// 2017–19 `<Texture>`.
fn old_form(ctx: &mut Ctx<'_>, node: &Node, cache: &mut ImageCache) -> Result<Vec<Texture>> {
    let name_node = ctx.req(node, "ImageName")?;
    let name = name_node.text();
    let appearance = node
        .child("Appearance")
        .map(|a| (a.text().to_ascii_lowercase(), a.text_pos));
    let (kind, default_norm) = match name.to_ascii_lowercase().as_str() {
        "perlin" => {
            let conversion = match appearance.as_ref().map(|(s, _)| s.as_str()) {
                None | Some("patch") => NoiseConversion::Linear,
                Some("vein") => NoiseConversion::AbsoluteValue,
                Some(other) => {
                    return Err(ctx.err(
                        appearance.as_ref().map_or(node.pos, |a| a.1),
                        format!(
                            "{}: Appearance {other:?} (expected patch or vein)",
                            node.label()
                        ),
                    ));
                }
            };
            let kind = TextureKind::Perlin {
                scale: positive(ctx, node, "ScalingFactor", 1.0)?,
                conversion,
                octaves: 1,
            };
            (kind, 1.0)
        }
        "checkerboard" => (checker(ctx, node, "ScalingFactor")?, 1.0),
        _ => {
            let path = ctx.existing_file(name_node.text_pos, &node.label(), name)?;
            let image = cache.load(ctx, name_node, &path)?;
            let wrap = match &appearance {
                None => Wrap::Repeat,
                Some((a, pos)) => match a.as_str() {
                    "repeat" => Wrap::Repeat,
                    "clamp" => Wrap::Clamp,
                    other => {
                        return Err(ctx.err(
                            *pos,
                            format!(
                                "{}: Appearance {other:?} (expected clamp or repeat)",
                                node.label()
                            ),
                        ));
                    }
                },
            };
            let norm = if image.hdr { 1.0 } else { 255.0 };
            let kind = TextureKind::Image {
                image,
                interpolation: interpolation(ctx, node)?,
                wrap,
            };
            (kind, norm)
        }
    };
    let decal = decal_mode(ctx, node)?;
    let normalizer = positive(ctx, node, "Normalizer", default_norm)?;
    let bump = ctx.attr_bool(node, "bumpmap")?.unwrap_or(false);
    let bump_factor = ctx.attr_f32(node, "bumpmapMultiplier")?.unwrap_or(1.0);
    let degamma = ctx.attr_bool(node, "degamma")?.unwrap_or(false);
    let base = Texture {
        kind,
        decal,
        normalizer,
        bump_factor,
        degamma,
    };
    let mut out = vec![base.clone()];
    if bump && !matches!(decal, DecalMode::BumpNormal | DecalMode::ReplaceNormal) {
        out.push(Texture {
            decal: DecalMode::BumpNormal,
            ..base
        });
    }
    Ok(out)
}

/// 2021+ `<TextureMap>`.
fn new_form(
    ctx: &mut Ctx<'_>,
    node: &Node,
    images: &HashMap<String, Arc<ImageData>>,
) -> Result<Texture> {
    let ty = node
        .attr_str("type")
        .ok_or_else(|| {
            ctx.err(
                node.pos,
                format!("{}: missing type attribute", node.label()),
            )
        })?
        .to_ascii_lowercase();
    let (kind, default_norm) = match ty.as_str() {
        "image" => {
            let id_node = ctx.req(node, "ImageId")?;
            let image = images
                .get(id_node.text())
                .ok_or_else(|| ctx.err_at(id_node, format!("no Image with id {}", id_node.text())))?
                .clone();
            let norm = if image.hdr { 1.0 } else { 255.0 };
            let kind = TextureKind::Image {
                image,
                interpolation: interpolation(ctx, node)?,
                wrap: Wrap::Repeat,
            };
            (kind, norm)
        }
        "perlin" => {
            let conversion = match node.child("NoiseConversion") {
                None => NoiseConversion::Linear,
                Some(c) => match c.text().to_ascii_lowercase().as_str() {
                    "linear" => NoiseConversion::Linear,
                    "absval" => NoiseConversion::AbsoluteValue,
                    other => {
                        return Err(ctx.err_at(c, format!("unknown NoiseConversion {other:?}")));
                    }
                },
            };
            let octaves = match node.child("NumOctaves") {
                None => 1,
                Some(o) => ctx.u32(o)?.clamp(1, 16),
            };
            let kind = TextureKind::Perlin {
                scale: positive(ctx, node, "NoiseScale", 1.0)?,
                conversion,
                octaves,
            };
            (kind, 1.0)
        }
        "checkerboard" => (checker(ctx, node, "Scale")?, 1.0),
        other => {
            let pos = node.attr("type").map_or(node.pos, |a| a.pos);
            return Err(ctx.err(
                pos,
                format!("{}: unsupported texture type {other:?}", node.label()),
            ));
        }
    };
    Ok(Texture {
        kind,
        decal: decal_mode(ctx, node)?,
        normalizer: positive(ctx, node, "Normalizer", default_norm)?,
        bump_factor: ctx.opt_f32(node, "BumpFactor")?.unwrap_or(1.0),
        degamma: ctx.attr_bool(node, "degamma")?.unwrap_or(false),
    })
}
