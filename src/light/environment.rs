//! The environment light (`SphericalDirectionalLight`): an image at infinity in
//! lat-long or light-probe mapping, importance sampled by texel luminance.
//!
//! Radiance is looked up at the nearest texel, and the sampling density is
//! piecewise constant over the same texels, so `le` and `pdf` agree texel by texel.
//! Lat-long (the course's mapping): θ = acos(y), φ = atan2(z, x), u = (π − φ)/2π,
//! v = θ/π; `dω = 2π² sin θ du dv`, so `pdf_ω = p(u, v) / (2π² sin θ)`.
//! Probe (Debevec angular map): image `(x, y) ∈ [−1, 1]²` (y up), `r = |(x, y)|`,
//! direction `(x/r · sin πr, y/r · sin πr, cos πr)`; `dω = 4π sin(πr)/r du dv`.

use super::{EnvMapping, LightSample, LightSource};
use crate::math::lanes::{F32s, LANES, Mask, V3s};
use crate::math::{Distribution2D, PI, luminance};
use crate::texture::ImageData;
use glam::{Vec2, Vec3};

/// Bytes an environment light keeps per texel of its image: its radiance copy
/// (12) and its distribution's weights, CDF and guide table (4 each).
pub const KEPT_BYTES_PER_TEXEL: u64 = 24;

/// Bytes an environment light needs per texel at its peak, while it builds its
/// distribution: what it keeps and the weights it starts from (4).
pub const PEAK_BYTES_PER_TEXEL: u64 = KEPT_BYTES_PER_TEXEL + 4;

/// An environment light; radiances are the image's texel values × `scale`.
/// The scene loader folds the 1/255 of 8-bit images into `scale`
/// (`scene::lights`), so it is applied exactly once.
#[derive(Clone, Debug)]
pub struct EnvironmentLight {
    width: usize,
    height: usize,
    texels: Vec<Vec3>,
    mapping: EnvMapping,
    dist: Distribution2D,
    /// Solid-angle average of the radiance (luminance), for the light sampler.
    pub mean_luminance: f32,
}

impl EnvironmentLight {
    /// `None` for an empty or malformed image.
    pub fn new(image: &ImageData, mapping: EnvMapping, scale: f32) -> Option<Self> {
        let (width, height) = (image.width as usize, image.height as usize);
        if width == 0 || height == 0 || image.texels.len() != width * height {
            return None;
        }
        let texels: Vec<Vec3> = image
            .texels
            .iter()
            .map(|t| {
                let v = t * scale;
                if v.is_finite() {
                    v.max(Vec3::ZERO)
                } else {
                    Vec3::ZERO
                }
            })
            .collect();
        // Weights: luminance × the solid angle of each texel (up to a constant).
        let mut weights = vec![0f32; width * height];
        let mut flux = 0f64;
        let mut solid = 0f64;
        for y in 0..height {
            for x in 0..width {
                let uv = Vec2::new(
                    (x as f32 + 0.5) / width as f32,
                    (y as f32 + 0.5) / height as f32,
                );
                let j = jacobian(mapping, uv);
                let l = luminance(texels[y * width + x]);
                weights[y * width + x] = l * j;
                flux += (l * j) as f64;
                solid += j as f64;
            }
        }
        let mean_luminance = if solid > 0.0 {
            (flux / solid) as f32
        } else {
            0.0
        };
        Some(EnvironmentLight {
            width,
            height,
            texels,
            mapping,
            dist: Distribution2D::new(&weights, width, height),
            mean_luminance,
        })
    }

    fn texel(&self, uv: Vec2) -> Vec3 {
        let x = ((uv.x * self.width as f32) as isize).rem_euclid(self.width as isize) as usize;
        let y = ((uv.y * self.height as f32).max(0.0) as usize).min(self.height - 1);
        self.texels[y * self.width + x]
    }

    /// Radiance arriving from world direction `w` (unit, pointing away from the scene).
    pub fn radiance(&self, w: Vec3) -> Vec3 {
        self.locate(w).map_or(Vec3::ZERO, |p| self.radiance_at(&p))
    }

    /// Where direction `w` falls on the map; `None` for a zero or non-finite
    /// `w`, or one off a probe's disk (radiance and pdf zero). An escaping
    /// path needs both the radiance and, for its MIS weight, the pdf of one
    /// direction: locating it once saves the second `acos`/`atan2`.
    pub fn locate(&self, w: Vec3) -> Option<EnvPoint> {
        Some(EnvPoint {
            uv: dir_to_uv(self.mapping, w)?,
            w,
        })
    }

    /// [`radiance`](Self::radiance) of the located direction, to the bit.
    pub fn radiance_at(&self, p: &EnvPoint) -> Vec3 {
        self.texel(p.uv)
    }

    /// [`pdf`](Self::pdf) of the located direction, to the bit.
    pub fn pdf_at(&self, p: &EnvPoint) -> f32 {
        let j = jacobian_dir(self.mapping, p.w.normalize());
        if !(j > 1e-7) {
            return 0.0;
        }
        self.dist
            .pdf(p.uv.clamp(Vec2::ZERO, Vec2::splat(1.0 - f32::EPSILON)))
            / j
    }

    /// Importance-sampled direction: `(w, radiance, solid-angle pdf)`.
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, Vec3, f32)> {
        let (uv, pdf_uv) = self.dist.sample(u);
        let w = uv_to_dir(self.mapping, uv)?;
        let j = jacobian_dir(self.mapping, w);
        if !(j > 1e-7) || !(pdf_uv > 0.0) {
            return None;
        }
        let pdf = pdf_uv / j;
        pdf.is_finite().then(|| (w, self.texel(uv), pdf))
    }

    /// [`sample`](Self::sample) for each lane, `(u.x, u.y)` = `(ux, uy)`:
    /// the same point of the image ([`Distribution2D::sample_lanes`] gives
    /// the scalar ones to the bit); a lat-long map's direction from the
    /// lanes' polynomial sine and cosine (so rounding differs from
    /// `sample`'s), a probe's by the scalar formulas per lane. `ok`: the
    /// lanes of `mask` with a sample of nonzero radiance and finite positive
    /// pdf.
    ///
    /// Every lane's table and texel reads are independent of the others', so
    /// their cache misses overlap: in the scalar sample, one search's
    /// dependent misses after another's are most of the cost.
    #[inline(always)]
    pub fn sample_lanes(&self, ux: F32s, uy: F32s, mask: Mask) -> EnvSampleLanes {
        let (u, v, pdf_uv) = self.dist.sample_lanes(ux, uy);
        let mut li = V3s::splat(0.0);
        for k in 0..LANES {
            li.set_lane(k, self.texel(Vec2::new(u.0[k], v.0[k])));
        }
        let (wi, jac, mapped) = match self.mapping {
            EnvMapping::LatLong => {
                let (st, ct) = (v * PI).sin_cos();
                let (sp, cp) = (F32s::splat(PI) - u * (2.0 * PI)).sin_cos();
                let wi = V3s {
                    x: st * cp,
                    y: ct,
                    z: st * sp,
                };
                let jac = (wi.x * wi.x + wi.z * wi.z).sqrt() * (2.0 * PI * PI);
                (wi, jac, mask)
            }
            EnvMapping::Probe => {
                let (mut wi, mut jac, mut mapped) = (V3s::splat(0.0), F32s::splat(0.0), mask);
                for k in mask.lanes() {
                    match uv_to_dir(self.mapping, Vec2::new(u.0[k], v.0[k])) {
                        Some(d) => {
                            wi.set_lane(k, d);
                            jac.0[k] = jacobian_dir(self.mapping, d);
                        }
                        None => mapped.set(k, false),
                    }
                }
                (wi, jac, mapped)
            }
        };
        let zero = F32s::splat(0.0);
        let pdf = pdf_uv / jac;
        let black = li.x.eq(zero) & li.y.eq(zero) & li.z.eq(zero);
        let ok = mapped & jac.gt(F32s::splat(1e-7)) & pdf_uv.gt(zero) & pdf.is_finite() & !black;
        EnvSampleLanes { wi, li, pdf, ok }
    }

    /// Solid-angle pdf of `sample` producing `w`.
    pub fn pdf(&self, w: Vec3) -> f32 {
        self.locate(w).map_or(0.0, |p| self.pdf_at(&p))
    }
}

/// A direction located on an environment map ([`EnvironmentLight::locate`]).
#[derive(Clone, Copy, Debug)]
pub struct EnvPoint {
    /// Image coordinates in `[0, 1]²` (before `pdf`'s clamp).
    uv: Vec2,
    /// The direction as given (not normalized).
    w: Vec3,
}

/// One environment light sample per lane ([`EnvironmentLight::sample_lanes`]).
pub struct EnvSampleLanes {
    /// Unit directions towards the light.
    pub wi: V3s,
    /// Radiance arriving along `wi`.
    pub li: V3s,
    /// Solid-angle densities.
    pub pdf: F32s,
    /// Lanes with a usable sample.
    pub ok: Mask,
}

impl LightSource for EnvironmentLight {
    /// [`EnvironmentLight::sample`]; `None` for a black texel.
    fn sample_li(&self, _p: Vec3, u: Vec2) -> Option<LightSample> {
        let (wi, li, pdf) = self.sample(u)?;
        (li != Vec3::ZERO).then_some(LightSample {
            wi,
            distance: f32::INFINITY,
            li,
            pdf,
            delta: false,
        })
    }

    /// [`EnvironmentLight::pdf`] of the direction `p_light − p_ref`.
    fn pdf_li(&self, p_ref: Vec3, p_light: Vec3, _n_light: Vec3) -> f32 {
        self.pdf(p_light - p_ref)
    }

    /// [`EnvironmentLight::radiance`] along the escaping direction `dir`.
    fn le(&self, dir: Vec3, _front_face: bool) -> Vec3 {
        self.radiance(dir)
    }

    /// Flux into a sphere of radius `scene_radius`: `π · 4π r² · mean L`.
    fn power(&self, scene_radius: f32) -> f32 {
        4.0 * PI * PI * scene_radius * scene_radius * self.mean_luminance
    }

    fn is_delta(&self) -> bool {
        false
    }

    fn can_be_hit(&self) -> bool {
        true
    }
}

/// `dω / (du dv)` at image coordinate `uv` (zero outside the mapped domain).
pub fn jacobian(mapping: EnvMapping, uv: Vec2) -> f32 {
    match mapping {
        EnvMapping::LatLong => 2.0 * PI * PI * (PI * uv.y).sin().max(0.0),
        EnvMapping::Probe => {
            let (x, y) = (2.0 * uv.x - 1.0, 1.0 - 2.0 * uv.y);
            let r = (x * x + y * y).sqrt();
            if r > 1.0 {
                0.0
            } else if r < 1e-6 {
                4.0 * PI * PI
            } else {
                4.0 * PI * (PI * r).sin().max(0.0) / r
            }
        }
    }
}

/// `dω / (du dv)` at the unit direction `w`, computed from `w` itself (sin θ from
/// its components) so that `sample` and `pdf` agree to rounding even near the poles.
pub fn jacobian_dir(mapping: EnvMapping, w: Vec3) -> f32 {
    match mapping {
        EnvMapping::LatLong => 2.0 * PI * PI * (w.x * w.x + w.z * w.z).sqrt(),
        EnvMapping::Probe => {
            let s = (w.x * w.x + w.y * w.y).sqrt();
            let a = w.z.clamp(-1.0, 1.0).acos();
            if a < 1e-6 {
                4.0 * PI * PI
            } else {
                4.0 * PI * PI * s / a
            }
        }
    }
}

/// Image coordinate of world direction `w` (normalised here); `None` if not finite.
pub fn dir_to_uv(mapping: EnvMapping, w: Vec3) -> Option<Vec2> {
    let w = w.try_normalize()?;
    Some(match mapping {
        EnvMapping::LatLong => {
            let theta = w.y.clamp(-1.0, 1.0).acos();
            let phi = w.z.atan2(w.x);
            let mut u = (PI - phi) / (2.0 * PI);
            if u >= 1.0 {
                u -= 1.0;
            }
            Vec2::new(u.max(0.0), theta / PI)
        }
        EnvMapping::Probe => {
            let s = (w.x * w.x + w.y * w.y).sqrt();
            let r = if s > 1e-9 {
                w.z.clamp(-1.0, 1.0).acos() / (PI * s)
            } else {
                0.0
            };
            let (x, y) = (w.x * r, w.y * r);
            Vec2::new(0.5 * (x + 1.0), 0.5 * (1.0 - y))
        }
    })
}

/// World direction of image coordinate `uv`; `None` outside the probe's disk.
pub fn uv_to_dir(mapping: EnvMapping, uv: Vec2) -> Option<Vec3> {
    match mapping {
        EnvMapping::LatLong => {
            let theta = PI * uv.y;
            let phi = PI - 2.0 * PI * uv.x;
            let st = theta.sin();
            Some(Vec3::new(st * phi.cos(), theta.cos(), st * phi.sin()))
        }
        EnvMapping::Probe => {
            let (x, y) = (2.0 * uv.x - 1.0, 1.0 - 2.0 * uv.y);
            let r = (x * x + y * y).sqrt();
            if r > 1.0 {
                return None;
            }
            if r < 1e-9 {
                return Some(Vec3::Z);
            }
            let s = (PI * r).sin() / r;
            Some(Vec3::new(x * s, y * s, (PI * r).cos()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mappings_round_trip() {
        let mut rng = crate::math::Rng::new(11, 0);
        for mapping in [EnvMapping::LatLong, EnvMapping::Probe] {
            for _ in 0..10_000 {
                let w = crate::math::warp::uniform_sphere(rng.next_2d());
                let uv = dir_to_uv(mapping, w).unwrap();
                assert!((0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y));
                let back = uv_to_dir(mapping, uv).unwrap();
                assert!((back - w).length() < 2e-3, "{mapping:?} {w:?} {back:?}");
            }
        }
    }

    #[test]
    fn latlong_matches_the_course_formula() {
        // +x: φ = 0 → u = 1/2; +y: θ = 0 → v = 0; +z: φ = π/2 → u = 1/4.
        let uv = dir_to_uv(EnvMapping::LatLong, Vec3::X).unwrap();
        assert!((uv - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!(dir_to_uv(EnvMapping::LatLong, Vec3::Y).unwrap().y.abs() < 1e-6);
        let uv = dir_to_uv(EnvMapping::LatLong, Vec3::Z).unwrap();
        assert!((uv.x - 0.25).abs() < 1e-6);
        let uv = dir_to_uv(EnvMapping::LatLong, -Vec3::X).unwrap();
        assert!(uv.x < 1e-6 || uv.x > 1.0 - 1e-6);
    }

    #[test]
    fn jacobians_integrate_to_the_sphere() {
        for mapping in [EnvMapping::LatLong, EnvMapping::Probe] {
            let n = 800;
            let mut acc = 0f64;
            for i in 0..n {
                for j in 0..n {
                    let uv = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                    acc += jacobian(mapping, uv) as f64;
                }
            }
            let total = acc / (n * n) as f64;
            assert!(
                (total - 4.0 * std::f64::consts::PI).abs() < 0.02,
                "{mapping:?}: {total}"
            );
        }
    }
}
