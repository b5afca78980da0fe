//! `LightSet`: every light of a scene in world space, with a power-proportional
//! light sampler and the object → light map used when a ray hits an emitter.

use super::area::AreaLight;
use super::environment::EnvironmentLight;
use super::mesh::MeshLight;
use super::point::{DirectionalLight, PointLight};
use super::sampler::LightSampler;
use super::sphere::SphereLight;
use super::spot::SpotLight;
use super::{Emitter, LightDesc, LightSample, MESH_LIGHTS_TWO_SIDED, area_to_solid_angle};
use crate::geometry::Shape;
use glam::{Vec2, Vec3};

/// One light, world space.
#[derive(Clone, Debug)]
pub enum Light {
    Point(PointLight),
    Spot(SpotLight),
    Directional(DirectionalLight),
    Area(AreaLight),
    /// An emissive mesh object (`object` = scene object index).
    Mesh {
        light: MeshLight,
        object: u32,
    },
    /// An emissive sphere or ellipsoid object.
    Sphere {
        light: SphereLight,
        object: u32,
    },
    Environment(EnvironmentLight),
}

impl Light {
    /// Point, spot and directional lights: no MIS, never hit by a ray.
    pub fn is_delta(&self) -> bool {
        matches!(
            self,
            Light::Point(_) | Light::Spot(_) | Light::Directional(_)
        )
    }

    /// Approximate emitted flux (luminance), for the light sampler.
    fn power(&self, scene_radius: f32) -> f32 {
        match self {
            Light::Point(l) => l.power(),
            Light::Spot(l) => l.power(),
            Light::Directional(l) => l.power(scene_radius),
            Light::Area(l) => l.power(),
            Light::Mesh { light, .. } => light.power(),
            Light::Sphere { light, .. } => light.power(),
            Light::Environment(l) => l.power(scene_radius),
        }
    }
}

/// All lights of a scene, ready for sampling. Built once per render; immutable
/// and shared between threads.
#[derive(Clone, Debug)]
pub struct LightSet {
    lights: Vec<Light>,
    sampler: Option<LightSampler>,
    /// Indexed by scene object: its light, or `u32::MAX`.
    object_lights: Vec<u32>,
    env: Option<usize>,
    scene_radius: f32,
}

impl LightSet {
    /// Builds the lights from the scene's descriptions and its emissive objects.
    /// The scene-size proxy for directional and environment light power is the
    /// bounding sphere of the other lights (see [`LightSet::with_bounds`]).
    /// Degenerate lights (zero area, zero direction, empty image) are skipped.
    pub fn new(descs: &[LightDesc], emitters: &[Emitter<'_>]) -> Self {
        Self::with_bounds(descs, emitters, None)
    }

    /// Like [`new`](Self::new), with the world-space bounding box `(min, max)` of
    /// the scene: its bounding-sphere radius scales the power of directional and
    /// environment lights in the light sampler.
    pub fn with_bounds(
        descs: &[LightDesc],
        emitters: &[Emitter<'_>],
        bounds: Option<(Vec3, Vec3)>,
    ) -> Self {
        let mut extent = Extent::default();
        let mut lights: Vec<Light> = descs
            .iter()
            .filter_map(|d| light_of_desc(d, &mut extent))
            .collect();
        let mut object_lights = Vec::new();
        for e in emitters {
            if let Some(light) = light_of_emitter(e, &mut extent) {
                let o = e.object as usize;
                if object_lights.len() <= o {
                    object_lights.resize(o + 1, u32::MAX);
                }
                object_lights[o] = lights.len() as u32;
                lights.push(light);
            }
        }
        let (lo, hi) = bounds.unwrap_or((extent.lo, extent.hi));
        let r = 0.5 * (hi - lo).length();
        let scene_radius = if r.is_finite() && r > 0.0 { r } else { 1.0 };
        let powers: Vec<f32> = lights.iter().map(|l| l.power(scene_radius)).collect();
        let env = lights
            .iter()
            .position(|l| matches!(l, Light::Environment(_)));
        LightSet {
            sampler: LightSampler::new(&powers),
            lights,
            object_lights,
            env,
            scene_radius,
        }
    }

    /// Number of lights (object lights included).
    pub fn len(&self) -> usize {
        self.lights.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Light `i`.
    pub fn light(&self, i: usize) -> &Light {
        &self.lights[i]
    }

    /// The scene-size proxy (world units) used for directional/environment power.
    pub fn scene_radius(&self) -> f32 {
        self.scene_radius
    }

    /// Samples light `light` as seen from world point `p`. `None` when the sample
    /// carries no light (outside a spot cone, back face of a one-sided mesh light,
    /// degenerate geometry) or `light` is out of range.
    pub fn sample_li(&self, light: usize, p: Vec3, u: Vec2) -> Option<LightSample> {
        let area = |s: super::ShapeSample, radiance: Vec3| LightSample {
            wi: s.wi,
            distance: s.distance,
            li: radiance,
            pdf: s.pdf,
            delta: false,
        };
        match self.lights.get(light)? {
            Light::Point(l) => l.sample(p),
            Light::Spot(l) => l.sample(p),
            Light::Directional(l) => l.sample(),
            Light::Area(l) => Some(area(l.sample(p, u)?, l.radiance)),
            Light::Mesh { light, .. } => {
                let s = light.sample(p, u)?;
                if !light.two_sided && s.n.dot(s.wi) >= 0.0 {
                    return None;
                }
                Some(area(s, light.radiance))
            }
            Light::Sphere { light, .. } => Some(area(light.sample(p, u)?, light.radiance)),
            Light::Environment(l) => {
                let (wi, li, pdf) = l.sample(u)?;
                (li != Vec3::ZERO).then_some(LightSample {
                    wi,
                    distance: f32::INFINITY,
                    li,
                    pdf,
                    delta: false,
                })
            }
        }
    }

    /// Picks one light proportionally to power with `u_pick`, then samples it:
    /// `(light index, pmf of that pick, sample)`.
    pub fn sample_one(&self, p: Vec3, u_pick: f32, u: Vec2) -> Option<(usize, f32, LightSample)> {
        let (i, pmf) = self.sampler.as_ref()?.sample(u_pick);
        let s = self.sample_li(i, p, u)?;
        Some((i, pmf, s))
    }

    /// True when a ray can reach `light` by itself (mesh and sphere lights are
    /// scene objects, the environment is what escaping rays see), so that BSDF
    /// sampling competes with light sampling for it; false for point, spot and
    /// directional lights and for `AreaLight`s, which are not scene geometry.
    pub fn can_be_hit(&self, light: usize) -> bool {
        matches!(
            self.lights.get(light),
            Some(Light::Mesh { .. } | Light::Sphere { .. } | Light::Environment(_))
        )
    }

    /// Probability that `sample_one` picks `light`.
    pub fn pmf(&self, light: usize) -> f32 {
        self.sampler.as_ref().map_or(0.0, |s| s.pmf(light))
    }

    /// The light index of an emissive scene object.
    pub fn light_of_object(&self, object: u32) -> Option<usize> {
        match self.object_lights.get(object as usize) {
            Some(&i) if i != u32::MAX => Some(i as usize),
            _ => None,
        }
    }

    /// The scene object of object light `light` (mesh and sphere lights).
    pub fn object_of_light(&self, light: usize) -> Option<u32> {
        match self.lights.get(light) {
            Some(Light::Mesh { object, .. } | Light::Sphere { object, .. }) => Some(*object),
            _ => None,
        }
    }

    /// Radiance that object light `light` emits from a surface point seen on its
    /// front (`front_face`, the side of the geometric normal) or back. Zero for
    /// lights that are not scene objects.
    pub fn object_le(&self, light: usize, front_face: bool) -> Vec3 {
        match self.lights.get(light) {
            Some(Light::Mesh { light, .. }) if light.two_sided || front_face => light.radiance,
            Some(Light::Sphere { light, .. }) => light.radiance,
            _ => Vec3::ZERO,
        }
    }

    /// Solid-angle pdf with which `sample_li(light, p_ref, ·)` produces the direction
    /// towards `p_light` (world point on the light, unit normal `n_light` there;
    /// either orientation). For the environment, `p_light − p_ref` is the direction.
    /// Zero for delta lights.
    pub fn pdf_li(&self, light: usize, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32 {
        match self.lights.get(light) {
            Some(Light::Area(l)) => l.pdf(p_ref, p_light, n_light),
            Some(Light::Mesh { light, .. }) => {
                area_to_solid_angle(1.0 / light.area, p_ref, p_light, n_light)
            }
            Some(Light::Sphere { light, .. }) => light.pdf(p_ref, p_light),
            Some(Light::Environment(l)) => l.pdf(p_light - p_ref),
            _ => 0.0,
        }
    }

    /// Index of the environment light, if any.
    pub fn environment(&self) -> Option<usize> {
        self.env
    }

    /// Radiance arriving along world direction `-dir` from the environment (ray
    /// direction `dir` escaping the scene); zero without an environment light.
    pub fn environment_le(&self, dir: Vec3) -> Vec3 {
        match self.env.map(|i| &self.lights[i]) {
            Some(Light::Environment(l)) => l.le(dir),
            _ => Vec3::ZERO,
        }
    }

    /// Solid-angle pdf with which the environment light samples direction `dir`
    /// (zero without one).
    pub fn environment_pdf(&self, dir: Vec3) -> f32 {
        match self.env.map(|i| &self.lights[i]) {
            Some(Light::Environment(l)) => l.pdf(dir),
            _ => 0.0,
        }
    }
}

/// The box around every light's position, grown as the lights are built (the
/// scene radius of infinitely distant lights' power when no bounds are given).
struct Extent {
    lo: Vec3,
    hi: Vec3,
}

impl Default for Extent {
    fn default() -> Self {
        Extent {
            lo: Vec3::splat(f32::INFINITY),
            hi: Vec3::splat(f32::NEG_INFINITY),
        }
    }
}

impl Extent {
    /// Includes `p` (non-finite points are ignored).
    fn grow(&mut self, p: Vec3) {
        if p.is_finite() {
            self.lo = self.lo.min(p);
            self.hi = self.hi.max(p);
        }
    }
}

/// The light a scene's light description makes, or `None` when it emits
/// nothing or is degenerate (each light's constructor says when).
fn light_of_desc(d: &LightDesc, extent: &mut Extent) -> Option<Light> {
    match d {
        LightDesc::Point {
            position,
            intensity,
        } => {
            extent.grow(*position);
            Some(Light::Point(PointLight {
                position: *position,
                intensity: *intensity,
            }))
        }
        LightDesc::Spot {
            position,
            direction,
            intensity,
            coverage_deg,
            falloff_deg,
        } => {
            extent.grow(*position);
            SpotLight::new(
                *position,
                *direction,
                *intensity,
                *coverage_deg,
                *falloff_deg,
            )
            .map(Light::Spot)
        }
        LightDesc::Directional {
            direction,
            radiance,
        } => DirectionalLight::new(*direction, *radiance).map(Light::Directional),
        LightDesc::Area {
            center,
            edge_u,
            edge_v,
            radiance,
        } => {
            extent.grow(*center + 0.5 * (*edge_u + *edge_v));
            extent.grow(*center - 0.5 * (*edge_u + *edge_v));
            AreaLight::new(*center, *edge_u, *edge_v, *radiance).map(Light::Area)
        }
        LightDesc::Environment {
            image,
            mapping,
            scale,
        } => EnvironmentLight::new(image, *mapping, *scale).map(Light::Environment),
    }
}

/// The light an emitting object makes (a mesh light or a sphere/ellipsoid
/// light), or `None` for zero or non-finite radiance and degenerate shapes.
fn light_of_emitter(e: &Emitter<'_>, extent: &mut Extent) -> Option<Light> {
    if e.radiance == Vec3::ZERO || !e.radiance.is_finite() {
        return None;
    }
    match e.shape {
        Shape::Mesh(m) => {
            let light = MeshLight::new(
                m,
                &e.instance.object_to_world,
                e.radiance,
                MESH_LIGHTS_TWO_SIDED,
            )?;
            for i in 0..light.triangle_count() {
                light.triangle(i).0.into_iter().for_each(|p| extent.grow(p));
            }
            Some(Light::Mesh {
                light,
                object: e.object,
            })
        }
        Shape::Sphere(s) => {
            let light =
                SphereLight::new(s.center, s.radius, e.instance.object_to_world, e.radiance)?;
            let c = e.instance.object_to_world.transform_point3(s.center);
            let r = (light.area / (4.0 * crate::math::PI)).sqrt();
            extent.grow(c - Vec3::splat(r));
            extent.grow(c + Vec3::splat(r));
            Some(Light::Sphere {
                light,
                object: e.object,
            })
        }
    }
}
