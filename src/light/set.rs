//! `LightSet`: every light of a scene in world space, with a power-proportional
//! light sampler and the object → light map used when a ray hits an emitter.

use super::area::AreaLight;
use super::environment::EnvironmentLight;
use super::mesh::MeshLight;
use super::point::{DirectionalLight, PointLight};
use super::sampler::LightSampler;
use super::sphere::SphereLight;
use super::spot::SpotLight;
use super::{Emitter, LightDesc, LightSample, LightSource, MESH_LIGHTS_TWO_SIDED};
use crate::geometry::Shape;
use crate::math::lanes::{F32s, LANES};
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

/// `each_light!(light, l => expr)`: `expr` with `l` bound to the light inside
/// whichever variant `light` is (the one place that lists every kind).
macro_rules! each_light {
    ($light:expr, $l:ident => $e:expr) => {
        match $light {
            Light::Point($l) => $e,
            Light::Spot($l) => $e,
            Light::Directional($l) => $e,
            Light::Area($l) => $e,
            Light::Mesh { light: $l, .. } => $e,
            Light::Sphere { light: $l, .. } => $e,
            Light::Environment($l) => $e,
        }
    };
}

impl LightSource for Light {
    fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        each_light!(self, l => l.sample_li(p, u))
    }

    fn pdf_li(&self, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32 {
        each_light!(self, l => l.pdf_li(p_ref, p_light, n_light))
    }

    fn le(&self, dir: Vec3, front_face: bool) -> Vec3 {
        each_light!(self, l => l.le(dir, front_face))
    }

    fn power(&self, scene_radius: f32) -> f32 {
        each_light!(self, l => l.power(scene_radius))
    }

    fn is_delta(&self) -> bool {
        each_light!(self, l => l.is_delta())
    }

    fn can_be_hit(&self) -> bool {
        each_light!(self, l => l.can_be_hit())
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

    /// [`LightSource::sample_li`] of light `light` as seen from world point `p`;
    /// `None` also when `light` is out of range.
    pub fn sample_li(&self, light: usize, p: Vec3, u: Vec2) -> Option<LightSample> {
        self.lights.get(light)?.sample_li(p, u)
    }

    /// The light [`sample_one`](Self::sample_one) picks with `u_pick`, and the pmf of that pick.
    pub fn pick(&self, u_pick: f32) -> Option<(usize, f32)> {
        Some(self.sampler.as_ref()?.sample(u_pick))
    }

    /// [`pick`](Self::pick) for each of 16 lanes: `(lights, pmfs)`.
    #[inline(always)]
    pub fn pick_lanes(&self, u_pick: F32s) -> Option<([u32; LANES], F32s)> {
        Some(self.sampler.as_ref()?.sample_lanes(u_pick))
    }

    /// Picks one light proportionally to power with `u_pick`, then samples it:
    /// `(light index, pmf of that pick, sample)`.
    pub fn sample_one(&self, p: Vec3, u_pick: f32, u: Vec2) -> Option<(usize, f32, LightSample)> {
        let (i, pmf) = self.sampler.as_ref()?.sample(u_pick);
        let s = self.sample_li(i, p, u)?;
        Some((i, pmf, s))
    }

    /// [`LightSource::can_be_hit`] of light `light` (false out of range).
    pub fn can_be_hit(&self, light: usize) -> bool {
        self.lights.get(light).is_some_and(|l| l.can_be_hit())
    }

    /// Light `light` (`None` out of range).
    pub fn get(&self, light: usize) -> Option<&Light> {
        self.lights.get(light)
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

    /// Radiance that object light `light` sends back along a ray of direction
    /// `dir` hitting it on its front (`front_face`, the side of the geometric
    /// normal) or back ([`LightSource::le`]). Zero for lights that are not
    /// scene objects.
    pub fn object_le(&self, light: usize, dir: Vec3, front_face: bool) -> Vec3 {
        match self.lights.get(light) {
            Some(l @ (Light::Mesh { .. } | Light::Sphere { .. })) => l.le(dir, front_face),
            _ => Vec3::ZERO,
        }
    }

    /// [`LightSource::pdf_li`] of light `light` (zero out of range).
    pub fn pdf_li(&self, light: usize, p_ref: Vec3, p_light: Vec3, n_light: Vec3) -> f32 {
        self.lights
            .get(light)
            .map_or(0.0, |l| l.pdf_li(p_ref, p_light, n_light))
    }

    /// Index of the environment light, if any.
    pub fn environment(&self) -> Option<usize> {
        self.env
    }

    /// The environment light, if any: its index and itself.
    pub fn environment_light(&self) -> Option<(usize, &EnvironmentLight)> {
        let i = self.env?;
        match &self.lights[i] {
            Light::Environment(env) => Some((i, env)),
            _ => None,
        }
    }

    /// Radiance arriving along world direction `-dir` from the environment (ray
    /// direction `dir` escaping the scene); zero without an environment light.
    pub fn environment_le(&self, dir: Vec3) -> Vec3 {
        self.env
            .map_or(Vec3::ZERO, |i| self.lights[i].le(dir, true))
    }

    /// Solid-angle pdf with which the environment light samples direction `dir`
    /// (zero without one).
    pub fn environment_pdf(&self, dir: Vec3) -> f32 {
        self.env
            .map_or(0.0, |i| self.lights[i].pdf_li(Vec3::ZERO, dir, Vec3::ZERO))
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
