//! Applying a texture at a hit according to its decal mode, including normal
//! mapping (`replace_normal`) and bump mapping (`bump_normal`).

use super::{DecalMode, Texture, TextureKind};
use crate::geometry::SurfaceInteraction;
use glam::{Affine3A, Vec2, Vec3, Vec3A};

/// The shading inputs textures may change at one hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shade {
    pub kd: Vec3,
    pub ks: Vec3,
    pub ambient: Vec3,
    /// Set by `replace_all`: the texture colour is the pixel's value, no lighting.
    pub replace_all: Option<Vec3>,
}

/// Applies `texture` at `si`; `object_to_world` is the object's transform at the
/// ray's time (bump mapping works in object space); `footprint` is the width in
/// world units of the surface patch one lookup stands for (trilinear mip level;
/// 0 = finest level).
/// - `replace_kd`: kd = texture value; `blend_kd`: kd = (kd + value) / 2;
/// - `replace_ks`: ks = value; `replace_all`: kd = ks = ambient = value and the
///   value is reported in `replace_all` (no shading);
/// - `replace_normal`: `si.ns` from the tangent-space normal map, see [`normal_map`];
/// - `bump_normal`: `si.ns` perturbed by the height field, see [`bump`];
/// - `replace_background`: nothing at a hit (the background uses it).
pub fn apply(
    texture: &Texture,
    si: &mut SurfaceInteraction,
    shade: &mut Shade,
    object_to_world: &Affine3A,
    footprint: f32,
) {
    let value = || lookup(texture, si, footprint);
    match texture.decal {
        DecalMode::ReplaceKd | DecalMode::BlendKd => {
            shade.kd = decal_kd(texture.decal, shade.kd, value());
        }
        DecalMode::ReplaceKs => shade.ks = value(),
        DecalMode::ReplaceAll => {
            let c = value();
            shade.kd = c;
            shade.ks = c;
            shade.ambient = c;
            shade.replace_all = Some(c);
        }
        DecalMode::ReplaceNormal => {
            let n = normal_map(texture, si);
            set_shading_normal(si, n);
        }
        DecalMode::BumpNormal => {
            let n = bump(texture, si, object_to_world);
            set_shading_normal(si, n);
        }
        DecalMode::ReplaceBackground => {}
    }
}

/// The diffuse coefficient after a `replace_kd` or `blend_kd` texture whose
/// value at the hit is `value`; `kd` unchanged for every other mode.
#[inline]
pub fn decal_kd(mode: DecalMode, kd: Vec3, value: Vec3) -> Vec3 {
    match mode {
        DecalMode::ReplaceKd => value,
        DecalMode::BlendKd => 0.5 * (kd + value),
        _ => kd,
    }
}

/// True for the modes that change only the diffuse coefficient at a hit
/// (`replace_kd`, `blend_kd`) or nothing there (`replace_background`).
pub fn changes_only_kd(mode: DecalMode) -> bool {
    matches!(
        mode,
        DecalMode::ReplaceKd | DecalMode::BlendKd | DecalMode::ReplaceBackground
    )
}

/// The texture's value at `si` for a surface footprint of `footprint` world units:
/// for images, converted to texels through |∂p/∂u|, |∂p/∂v| (the larger of the two
/// texel counts decides the mip level).
pub fn lookup(texture: &Texture, si: &SurfaceInteraction, footprint: f32) -> Vec3 {
    let fp = match &texture.kind {
        TextureKind::Image { image, .. } if footprint > 0.0 => {
            let (w, h) = (image.width as f32, image.height as f32);
            let tu = footprint / si.dpdu.length() * w;
            let tv = footprint / si.dpdv.length() * h;
            let texels = tu.max(tv);
            if texels.is_finite() {
                texels / w.max(h).max(1.0)
            } else {
                0.0
            }
        }
        _ => 0.0,
    };
    texture.eval_footprint(si.uv, si.p_object, fp)
}

/// Accepts a new shading normal if it is finite and on the geometric normal's side.
fn set_shading_normal(si: &mut SurfaceInteraction, n: Vec3) {
    if let Some(n) = n.try_normalize()
        && n.dot(si.ng) > 0.0
    {
        si.ns = n;
    }
}

/// Unit tangents (T, B) along ∂p/∂u and ∂p/∂v, made orthogonal to `n`.
fn tangents(si: &SurfaceInteraction, n: Vec3) -> (Vec3, Vec3) {
    let fallback = crate::math::Frame::from_normal(n);
    let t = (si.dpdu - n * n.dot(si.dpdu))
        .try_normalize()
        .unwrap_or(fallback.s);
    let b = si.dpdv - n * n.dot(si.dpdv);
    let b = (b - t * t.dot(b))
        .try_normalize()
        .unwrap_or_else(|| n.cross(t).normalize_or(fallback.t));
    (t, b)
}

/// Normal mapping: the texel (after the normalizer, in [0, 1]) becomes the
/// tangent-space normal `2c − 1`, expressed in the TBN frame with T along ∂p/∂u,
/// B along ∂p/∂v and N the current shading normal.
pub fn normal_map(texture: &Texture, si: &SurfaceInteraction) -> Vec3 {
    let c = texture.eval(si.uv, si.p_object);
    let nt = 2.0 * c - Vec3::ONE;
    let n = si.ns;
    let (t, b) = tangents(si, n);
    let w = t * nt.x + b * nt.y + n * nt.z;
    w.try_normalize().unwrap_or(n)
}

/// Bump mapping, returning the perturbed (not yet accepted) shading normal.
///
/// The surface is displaced along its normal by `k·h` object-space units (k = bump
/// factor), and the normal of the displaced surface is taken, all in object space
/// (so the strength does not change when an object is scaled), then carried back to
/// world space as a normal (inverse transpose).
///
/// Images (the course's convention, matched against its references): heights
/// h = mean(R, G, B) of the texel values on the file's own scale (0–255 for 8-bit
/// images; the normalizer is not applied), derivatives *per texel step* from
/// central differences one texel either side, Δh_u = (h(u + 1/W) − h(u − 1/W)) / 2
/// (which also damps texel-scale noise such as JPEG grain), likewise Δh_v with
/// 1/H; the displaced object-space tangents q_u = ∂p/∂u + k Δh_u n,
/// q_v = ∂p/∂v + k Δh_v n give n' = q_u × q_v (on the side of n).
///
/// Procedural textures (Perlin, checkerboard): heights h(p) of the object-space
/// point, gradient g by central differences, n' = n − k(g − (g·n) n).
pub fn bump(texture: &Texture, si: &SurfaceInteraction, object_to_world: &Affine3A) -> Vec3 {
    let k = texture.bump_factor;
    let m = object_to_world.matrix3;
    if !(m.determinant().abs() > 1e-30) {
        return si.ns;
    }
    let to_object = m.inverse();
    // Normals map to object space with Mᵀ and back with M⁻ᵀ.
    let Some(n) = Vec3::from(m.transpose() * Vec3A::from(si.ns)).try_normalize() else {
        return si.ns;
    };
    let bumped = match &texture.kind {
        TextureKind::Image { image, .. } => {
            let (w, h) = (image.width.max(1) as f32, image.height.max(1) as f32);
            let hd = |d: Vec2| {
                texture.raw_height(si.uv + d, si.p_object)
                    - texture.raw_height(si.uv - d, si.p_object)
            };
            // Per texel, not per unit of u: the strength does not grow with the
            // image's resolution.
            let dhdu = hd(Vec2::new(1.0 / w, 0.0)) * 0.5;
            let dhdv = hd(Vec2::new(0.0, 1.0 / h)) * 0.5;
            let dpdu = Vec3::from(to_object * Vec3A::from(si.dpdu));
            let dpdv = Vec3::from(to_object * Vec3A::from(si.dpdv));
            let qu = dpdu + k * dhdu * n;
            let qv = dpdv + k * dhdv * n;
            let c = qu.cross(qv);
            // Orient like n; a degenerate frame leaves the normal alone.
            let base = dpdu.cross(dpdv);
            if !(base.length_squared() > 0.0) || !c.is_finite() {
                n
            } else if base.dot(n) < 0.0 {
                -c
            } else {
                c
            }
        }
        TextureKind::Perlin { scale, .. } | TextureKind::Checkerboard { scale, .. } => {
            let eps = 1e-3 / scale.abs().max(1e-3);
            let p = si.p_object;
            let hd = |d: Vec3| texture.height(si.uv, p + d) - texture.height(si.uv, p - d);
            let g =
                Vec3::new(hd(Vec3::X * eps), hd(Vec3::Y * eps), hd(Vec3::Z * eps)) / (2.0 * eps);
            n - k * (g - n * g.dot(n))
        }
    };
    let world = Vec3::from(to_object.transpose() * Vec3A::from(bumped));
    world.try_normalize().unwrap_or(si.ns)
}
