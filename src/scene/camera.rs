//! `<Camera>`: both the plain (`NearPlane`) and the look-at (`FovY`) forms, plus
//! each camera's tone mapping and renderer.
//!
//! ```xml
//! <Camera id="1" type="lookAt" handedness="right">
//!   <Position>0 0 10</Position>
//!   <GazePoint>0 0 0</GazePoint>          <!-- or <Gaze>0 0 -1</Gaze> -->
//!   <Up>0 1 0</Up>
//!   <FovY>45</FovY>                        <!-- or <NearPlane>l r b t</NearPlane> -->
//!   <NearDistance>1</NearDistance>
//!   <ImageResolution>800 600</ImageResolution>
//!   <NumSamples>16</NumSamples>
//!   <ImageName>out.png</ImageName>
//!   <FocusDistance>10</FocusDistance> <ApertureSize>0.5</ApertureSize>
//!   <Tonemap><TMO>Photographic</TMO><TMOOptions>0.18 1</TMOOptions>
//!            <Saturation>1</Saturation><Gamma>2.2</Gamma></Tonemap>
//!   <Renderer>PathTracing</Renderer>
//!   <RendererParams>NextEventEstimation ImportanceSampling</RendererParams>
//! </Camera>
//! ```
//! The resulting gaze is unit length and `up` is made orthogonal to it.
//! Caps: resolution at most [`MAX_RESOLUTION`] per side, samples at most [`MAX_SAMPLES`].

use super::read::{Ctx, Result};
use super::xml::{Node, tokens};
use crate::camera::CameraDesc;
use crate::camera::{IntegratorDesc, PathTracingParams};
use crate::film::{Gamma, Tonemap};
use glam::Vec3;

/// Largest accepted image side, in pixels.
pub const MAX_RESOLUTION: u32 = 32768;
/// Largest accepted `NumSamples`.
pub const MAX_SAMPLES: u32 = 1 << 20;

/// Reads one `<Camera>`. `scene_integrator` is the 2018 scene-level
/// `Integrator`/`IntegratorParams`, used when the camera has no `Renderer`.
pub fn read_camera(
    ctx: &mut Ctx<'_>,
    node: &Node,
    scene_integrator: Option<IntegratorDesc>,
    index: usize,
) -> Result<CameraDesc> {
    let id = node
        .id()
        .map_or_else(|| (index + 1).to_string(), str::to_string);
    let left_handed = read_handedness(ctx, node, &id)?;
    let position = read_position(ctx, node, &id)?;
    let (gaze, up) = read_orientation(ctx, node, &id, position)?;
    let (width, height) = read_resolution(ctx, node)?;
    let nd_node = ctx.req(node, "NearDistance")?;
    let near_distance = ctx.f32(nd_node)?;
    if near_distance <= 0.0 {
        return Err(ctx.err_at(nd_node, "NearDistance must be positive"));
    }
    let near_plane = read_near_plane(ctx, node, &id, near_distance, width, height)?;
    let samples = read_samples(ctx, node)?;
    let image_name = read_image_name(ctx, node, &id)?;
    let (aperture_size, focus_distance) = read_lens(ctx, node, &id, near_distance)?;
    let tonemap = read_tonemap(ctx, node)?;
    let integrator = match node.child("Renderer") {
        Some(r) => read_renderer(ctx, r, node.find("RendererParams"))?,
        None => scene_integrator.unwrap_or_default(),
    };

    Ok(CameraDesc {
        id,
        position,
        gaze,
        up,
        near_plane,
        near_distance,
        width,
        height,
        samples,
        image_name,
        left_handed,
        aperture_size,
        focus_distance,
        tonemap,
        integrator,
    })
}

/// `type` (`simple` or `lookat`; others warn and read as simple) and
/// `handedness` (`right`, the default, or `left`): whether the camera is left-handed.
fn read_handedness(ctx: &mut Ctx<'_>, node: &Node, id: &str) -> Result<bool> {
    let kind = node
        .attr_str("type")
        .unwrap_or("simple")
        .to_ascii_lowercase();
    let left_handed = match node.attr("handedness") {
        None => false,
        Some(a) => match a.value.trim().to_ascii_lowercase().as_str() {
            "left" => true,
            "right" => false,
            other => {
                return Err(ctx.err(
                    a.pos,
                    format!("Camera {id}: handedness must be left or right, found {other:?}"),
                ));
            }
        },
    };
    if !matches!(kind.as_str(), "simple" | "lookat") {
        let pos = node.attr("type").map_or(node.pos, |a| a.pos);
        ctx.warn(
            pos,
            format!("Camera {id}: unknown type {kind:?}, read as simple"),
        );
    }
    Ok(left_handed)
}

/// `<Position>`: 3 numbers (2 are read with z = 0, with a warning).
fn read_position(ctx: &mut Ctx<'_>, node: &Node, id: &str) -> Result<Vec3> {
    let pos_node = ctx.req(node, "Position")?;
    let p = ctx.floats(pos_node)?;
    let position = match p.len() {
        3 => Vec3::new(p[0], p[1], p[2]),
        2 => {
            ctx.warn(
                pos_node.text_pos,
                format!("Camera {id}: 2-number Position, taking z = 0"),
            );
            Vec3::new(p[0], p[1], 0.0)
        }
        n => return Err(ctx.err_at(pos_node, format!("expected 3 numbers, found {n}"))),
    };

    Ok(position)
}

/// `<Gaze>` or `<GazePoint>`, and `<Up>` made orthogonal to the gaze: both unit vectors.
fn read_orientation(
    ctx: &mut Ctx<'_>,
    node: &Node,
    id: &str,
    position: Vec3,
) -> Result<(Vec3, Vec3)> {
    let gaze = if let Some(g) = node.child("GazePoint") {
        ctx.vec3(g)? - position
    } else if let Some(g) = node.child("Gaze") {
        ctx.vec3(g)?
    } else {
        return Err(ctx.err(
            node.pos,
            format!("Camera {id}: missing <Gaze> or <GazePoint>"),
        ));
    };
    let gaze = gaze.try_normalize().ok_or_else(|| {
        ctx.err(
            node.pos,
            format!("Camera {id}: gaze is zero (GazePoint equals Position?)"),
        )
    })?;
    let up_node = ctx.req(node, "Up")?;
    let up_raw = ctx.vec3(up_node)?;
    let up = (up_raw - gaze * up_raw.dot(gaze))
        .try_normalize()
        .ok_or_else(|| ctx.err_at(up_node, "Up is zero or parallel to the gaze"))?;

    Ok((gaze, up))
}

/// `<ImageResolution>`: width and height, each in `1..=MAX_RESOLUTION`.
fn read_resolution(ctx: &mut Ctx<'_>, node: &Node) -> Result<(u32, u32)> {
    let res_node = ctx.req(node, "ImageResolution")?;
    let res = ctx.ints(res_node)?;
    let [w, h] = res[..] else {
        return Err(ctx.err_at(
            res_node,
            format!("expected 2 integers, found {}", res.len()),
        ));
    };
    let in_range = |v: i64| (1..=MAX_RESOLUTION as i64).contains(&v);
    if !in_range(w) || !in_range(h) {
        return Err(ctx.err_at(
            res_node,
            format!("resolution {w}×{h} outside 1..={MAX_RESOLUTION}"),
        ));
    }
    Ok((w as u32, h as u32))
}

/// `<NearPlane>` (left right bottom top) or, for look-at cameras, `<FovY>`
/// (degrees) with the aspect of the image.
fn read_near_plane(
    ctx: &mut Ctx<'_>,
    node: &Node,
    id: &str,
    near_distance: f32,
    width: u32,
    height: u32,
) -> Result<[f32; 4]> {
    let near_plane = if let Some(np) = node.child("NearPlane") {
        let v = ctx.floats(np)?;
        if v.len() == 5 {
            ctx.warn(
                np.text_pos,
                format!("Camera {id}: 5-number NearPlane, ignoring the fifth"),
            );
        } else if v.len() != 4 {
            return Err(ctx.err_at(
                np,
                format!(
                    "expected 4 numbers (left right bottom top), found {}",
                    v.len()
                ),
            ));
        }
        if v[0] == v[1] || v[2] == v[3] {
            return Err(ctx.err_at(np, "near plane has zero width or height"));
        }
        if let Some(f) = node.child("FovY") {
            ctx.warn(
                f.pos,
                format!("Camera {id}: both NearPlane and FovY; using NearPlane"),
            );
        }
        [v[0], v[1], v[2], v[3]]
    } else if let Some(f) = node.child("FovY") {
        let fovy = ctx.f32(f)?;
        if !(fovy > 0.0 && fovy < 180.0) {
            return Err(ctx.err_at(f, "FovY must be in (0, 180) degrees"));
        }
        let top = near_distance * (fovy.to_radians() * 0.5).tan();
        let right = top * width as f32 / height as f32;
        [-right, right, -top, top]
    } else {
        return Err(ctx.err(
            node.pos,
            format!("Camera {id}: missing <NearPlane> or <FovY>"),
        ));
    };

    Ok(near_plane)
}

/// `<NumSamples>`: 1 when absent, else in `1..=MAX_SAMPLES`.
fn read_samples(ctx: &mut Ctx<'_>, node: &Node) -> Result<u32> {
    Ok(match node.child("NumSamples") {
        None => 1,
        Some(n) => {
            let s = ctx.u32(n)?;
            if s == 0 || s > MAX_SAMPLES {
                return Err(ctx.err_at(n, format!("{s} outside 1..={MAX_SAMPLES}")));
            }
            s
        }
    })
}

/// `<ImageName>`; without one, `camera_ID.png` with a warning.
fn read_image_name(ctx: &mut Ctx<'_>, node: &Node, id: &str) -> Result<String> {
    Ok(match node.child("ImageName") {
        Some(n) if !n.text().is_empty() => n.text().to_string(),
        Some(n) => return Err(ctx.err_at(n, "empty ImageName")),
        None => {
            ctx.warn(
                node.pos,
                format!("Camera {id}: no ImageName, writing camera_{id}.png"),
            );
            format!("camera_{id}.png")
        }
    })
}

/// `<ApertureSize>` (0 = pinhole) and `<FocusDistance>` (default: the near distance).
fn read_lens(ctx: &mut Ctx<'_>, node: &Node, id: &str, near_distance: f32) -> Result<(f32, f32)> {
    let focus_distance = ctx.opt_f32(node, "FocusDistance")?;
    let aperture_size = ctx.opt_f32(node, "ApertureSize")?.unwrap_or(0.0);
    if aperture_size < 0.0 {
        return Err(ctx.err(node.pos, format!("Camera {id}: negative ApertureSize")));
    }
    let focus_distance = match focus_distance {
        Some(f) if f <= 0.0 => {
            return Err(ctx.err(
                node.pos,
                format!("Camera {id}: FocusDistance must be positive"),
            ));
        }
        Some(f) => f,
        None => near_distance,
    };

    Ok((aperture_size, focus_distance))
}

/// `<Tonemap>` and the 2018 sibling `<GammaCorrection>`. Defaults: key 0.18,
/// burn 1 %, saturation 1, gamma 2.2.
fn read_tonemap(ctx: &mut Ctx<'_>, cam: &Node) -> Result<Option<Tonemap>> {
    let separate_gamma = cam
        .child("GammaCorrection")
        .map(|g| read_gamma(ctx, g))
        .transpose()?;
    let Some(t) = cam.child("Tonemap") else {
        if let Some(g) = cam.child("GammaCorrection") {
            ctx.warn(g.pos, "GammaCorrection without Tonemap is ignored");
        }
        return Ok(None);
    };
    if let Some(tmo) = t.child("TMO")
        && !tmo.text().eq_ignore_ascii_case("photographic")
    {
        ctx.warn(
            tmo.text_pos,
            format!("unknown TMO {:?}, using Photographic", tmo.text()),
        );
    }
    let (mut key, mut burn_percent) = (0.18, 1.0);
    if let Some(o) = t.child("TMOOptions") {
        let v = ctx.floats(o)?;
        match v[..] {
            [k, b] | [k, b, ..] => {
                key = k;
                burn_percent = b;
            }
            [k] => key = k,
            [] => {}
        }
        if v.len() > 2 {
            ctx.warn(o.text_pos, "TMOOptions: extra numbers ignored");
        }
        if key <= 0.0 || !(0.0..=100.0).contains(&burn_percent) {
            return Err(ctx.err_at(
                o,
                "key must be positive and burn-out percentage in [0, 100]",
            ));
        }
    }
    let saturation = ctx.opt_f32(t, "Saturation")?.unwrap_or(1.0);
    let gamma = match t.child("Gamma") {
        Some(g) => read_gamma(ctx, g)?,
        None => separate_gamma.unwrap_or(Gamma::Power(2.2)),
    };
    Ok(Some(Tonemap {
        key,
        burn_percent,
        saturation,
        gamma,
    }))
}

fn read_gamma(ctx: &Ctx<'_>, g: &Node) -> Result<Gamma> {
    if g.text().eq_ignore_ascii_case("srgb") {
        return Ok(Gamma::Srgb);
    }
    let v = ctx.f32(g)?;
    if v <= 0.0 {
        return Err(ctx.err_at(g, "gamma must be positive"));
    }
    Ok(Gamma::Power(v))
}

/// The 2018 scene-level `<Integrator>` and its `<IntegratorParams>`. The 2018
/// path tracer "first run\[s\] the direct illumination computation" at every
/// vertex and then follows one random ray (the seed's post for
/// `cornellbox_path_*_100`), so next-event estimation (with MIS) is always on,
/// whatever the parameter list names; `ImportanceSampling` still picks cosine
/// over uniform directions.
pub fn read_scene_integrator(
    ctx: &mut Ctx<'_>,
    integrator: &Node,
    params: Option<&Node>,
) -> Result<IntegratorDesc> {
    Ok(match read_renderer(ctx, integrator, params)? {
        IntegratorDesc::PathTracing(p) => IntegratorDesc::PathTracing(PathTracingParams {
            next_event_estimation: true,
            ..p
        }),
        classic => classic,
    })
}

/// `<Renderer>` and its `<RendererParams>` (the 2019 and later dialect).
pub fn read_renderer(
    ctx: &mut Ctx<'_>,
    renderer: &Node,
    params: Option<&Node>,
) -> Result<IntegratorDesc> {
    match renderer.text() {
        "PathTracing" | "pathtracing" | "PathTracer" => {}
        other => {
            ctx.warn(
                renderer.text_pos,
                format!("renderer {other:?} is not supported; using the classic ray tracer"),
            );
            // The parameters of an unknown renderer are not ours to read.
            return Ok(IntegratorDesc::Classic);
        }
    }
    let mut p = PathTracingParams::default();
    if let Some(params) = params {
        params.mark();
        for word in tokens(params.text()) {
            match word {
                "ImportanceSampling" => p.importance_sampling = true,
                "NextEventEstimation" => p.next_event_estimation = true,
                "RussianRoulette" => p.russian_roulette = true,
                other => ctx.warn(
                    params.text_pos,
                    format!("unknown renderer parameter {other:?} ignored"),
                ),
            }
        }
    }
    Ok(IntegratorDesc::PathTracing(p))
}
