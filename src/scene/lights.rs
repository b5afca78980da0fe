//! `<Lights>`: ambient, point, spot, directional, area and environment lights.
//!
//! ```xml
//! <Lights>
//!   <AmbientLight>25 25 25</AmbientLight>                      <!-- summed -->
//!   <PointLight id="1"><Position>0 5 0</Position><Intensity>1e5 1e5 1e5</Intensity></PointLight>
//!   <SpotLight id="1"><Position>..</Position><Direction>..</Direction><Intensity>..</Intensity>
//!     <CoverageAngle>10</CoverageAngle><FalloffAngle>8</FalloffAngle></SpotLight>
//!   <DirectionalLight id="1"><Direction>1 -0.8 -1</Direction><Radiance>200 200 200</Radiance></DirectionalLight>
//!   <AreaLight id="1"><Position>0 9.8 2</Position><Normal>0 -1 0</Normal><Size>3</Size>
//!     <Radiance>1.5e5 1.5e5 1.5e5</Radiance></AreaLight>
//!   <AreaLight id="2"><Position>..</Position><EdgeVector1>..</EdgeVector1>
//!     <EdgeVector2>..</EdgeVector2><Intensity>..</Intensity></AreaLight>      <!-- 2017–18 -->
//!   <SphericalDirectionalLight id="1" type="latlong|probe">
//!     <ImageId>1</ImageId> <!-- or <EnvMapName>env.exr</EnvMapName> --></SphericalDirectionalLight>
//! </Lights>
//! ```
//! Spot angles are the cone's full apex angles (the 2022 text divides them by
//! two); [`LightDesc::Spot`] stores half-angles. Area lights of the `Normal`/
//! `Size` form are squares of side `Size` centred at `Position`; the edge
//! directions are an arbitrary orthonormal pair around the normal. No collected
//! file uses the `EdgeVector` form; `Position` is read as a *corner* there (the
//! parallelogram spans `Position + a·EdgeVector1 + b·EdgeVector2`, a, b ∈ [0, 1]).

use super::images::ImageCache;
use super::read::{Ctx, Result};
use super::xml::Node;
use crate::light::{EnvMapping, LightDesc};
use crate::math::Frame;
use crate::texture::ImageData;
use glam::Vec3;
use std::collections::HashMap;
use std::sync::Arc;

/// Reads `<Lights>`: (sum of ambient lights, other lights).
pub fn read_lights(
    ctx: &mut Ctx<'_>,
    scene: &Node,
    images: &HashMap<String, Arc<ImageData>>,
    cache: &mut ImageCache,
) -> Result<(Vec3, Vec<LightDesc>)> {
    let mut ambient = Vec3::ZERO;
    let mut lights = Vec::new();
    let Some(list) = scene.child("Lights") else {
        return Ok((ambient, lights));
    };
    for node in &list.children {
        let light = match node.name.as_str() {
            "AmbientLight" => {
                let a = ctx.vec3(node.mark())?;
                nonneg(ctx, node, a)?;
                ambient += a;
                continue;
            }
            "PointLight" => {
                node.mark();
                LightDesc::Point {
                    position: ctx.vec3(ctx.req(node, "Position")?)?,
                    intensity: nonneg(ctx, node, ctx.vec3(ctx.req(node, "Intensity")?)?)?,
                }
            }
            "SpotLight" => {
                node.mark();
                let coverage = ctx.f32(ctx.req(node, "CoverageAngle")?)?;
                let falloff = ctx.f32(ctx.req(node, "FalloffAngle")?)?;
                if !(0.0..=360.0).contains(&coverage) || !(0.0..=coverage).contains(&falloff) {
                    return Err(ctx.err(
                        node.pos,
                        format!(
                            "{}: need 0 ≤ FalloffAngle ≤ CoverageAngle ≤ 360",
                            node.label()
                        ),
                    ));
                }
                LightDesc::Spot {
                    position: ctx.vec3(ctx.req(node, "Position")?)?,
                    direction: unit(ctx, node, "Direction")?,
                    intensity: nonneg(ctx, node, ctx.vec3(ctx.req(node, "Intensity")?)?)?,
                    coverage_deg: coverage * 0.5,
                    falloff_deg: falloff * 0.5,
                }
            }
            "DirectionalLight" => {
                node.mark();
                LightDesc::Directional {
                    direction: unit(ctx, node, "Direction")?,
                    radiance: nonneg(ctx, node, ctx.vec3(ctx.req(node, "Radiance")?)?)?,
                }
            }
            "AreaLight" => area(ctx, node.mark())?,
            "SphericalDirectionalLight" => environment(ctx, node.mark(), images, cache)?,
            _ => continue, // unread: reported as a warning
        };
        lights.push(light);
    }
    Ok((ambient, lights))
}

fn nonneg(ctx: &Ctx<'_>, node: &Node, v: Vec3) -> Result<Vec3> {
    if v.min_element() < 0.0 {
        return Err(ctx.err(node.pos, format!("{}: negative light power", node.label())));
    }
    Ok(v)
}

fn unit(ctx: &Ctx<'_>, node: &Node, name: &str) -> Result<Vec3> {
    let n = ctx.req(node, name)?;
    ctx.vec3(n)?
        .try_normalize()
        .ok_or_else(|| ctx.err_at(n, format!("{name} is zero")))
}

fn area(ctx: &Ctx<'_>, node: &Node) -> Result<LightDesc> {
    let position = ctx.vec3(ctx.req(node, "Position")?)?;
    if node.find("EdgeVector1").is_some() || node.find("EdgeVector2").is_some() {
        let e1 = ctx.vec3(ctx.req(node, "EdgeVector1")?)?;
        let e2 = ctx.vec3(ctx.req(node, "EdgeVector2")?)?;
        if e1.cross(e2).length_squared() == 0.0 {
            return Err(ctx.err(
                node.pos,
                format!("{}: edge vectors are parallel or zero", node.label()),
            ));
        }
        let radiance = match node.child("Radiance") {
            Some(r) => ctx.vec3(r)?,
            None => ctx.vec3(ctx.req(node, "Intensity")?)?,
        };
        return Ok(LightDesc::Area {
            center: position + 0.5 * (e1 + e2),
            edge_u: e1,
            edge_v: e2,
            radiance: nonneg(ctx, node, radiance)?,
        });
    }
    let normal = unit(ctx, node, "Normal")?;
    let size_node = ctx.req(node, "Size")?;
    let size = ctx.f32(size_node)?;
    if size <= 0.0 {
        return Err(ctx.err_at(size_node, "Size must be positive"));
    }
    let frame = Frame::from_normal(normal);
    let radiance = match node.child("Radiance") {
        Some(r) => ctx.vec3(r)?,
        None => ctx.vec3(ctx.req(node, "Intensity")?)?,
    };
    Ok(LightDesc::Area {
        center: position,
        edge_u: frame.s * size,
        edge_v: frame.t * size,
        radiance: nonneg(ctx, node, radiance)?,
    })
}

fn environment(
    ctx: &mut Ctx<'_>,
    node: &Node,
    images: &HashMap<String, Arc<ImageData>>,
    cache: &mut ImageCache,
) -> Result<LightDesc> {
    let mapping = match node.attr("type") {
        None => EnvMapping::LatLong,
        Some(a) => match a.value.trim().to_ascii_lowercase().as_str() {
            "latlong" | "lat-long" | "spherical" | "" => EnvMapping::LatLong,
            "probe" => EnvMapping::Probe,
            other => {
                return Err(ctx.err(
                    a.pos,
                    format!("{}: unknown environment type {other:?}", node.label()),
                ));
            }
        },
    };
    let image = if let Some(id) = node.child("ImageId") {
        images
            .get(id.text())
            .ok_or_else(|| ctx.err_at(id, format!("no Image with id {}", id.text())))?
            .clone()
    } else {
        let name = ctx.req(node, "EnvMapName")?;
        let path = ctx.existing_file(name.text_pos, &node.label(), name.text())?;
        cache.load(ctx, name, &path)?
    };
    let bad = image
        .texels
        .iter()
        .filter(|t| !t.is_finite() || t.min_element() < 0.0)
        .count();
    if bad > 0 {
        ctx.warn(
            node.pos,
            format!(
                "{}: {bad} texel(s) of {} are NaN, infinite or negative; they emit nothing",
                node.label(),
                image.path.display()
            ),
        );
    }
    // The light keeps its own copy of the texels and tables for sampling them.
    let texels = image.width as u64 * image.height as u64;
    cache
        .reserve(
            texels.saturating_mul(crate::light::environment::PEAK_BYTES_PER_TEXEL),
            &format!(
                "the environment light of {} ({}×{})",
                image.path.display(),
                image.width,
                image.height
            ),
        )
        .map_err(|m| ctx.err_at(node, m))?;
    // 8-bit environment maps are brought to [0, 1]; float maps are radiance as stored.
    let scale = if image.hdr { 1.0 } else { 1.0 / 255.0 };
    let scale = scale * ctx.opt_f32(node, "Scale")?.unwrap_or(1.0);
    Ok(LightDesc::Environment {
        image,
        mapping,
        scale,
    })
}
