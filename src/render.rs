//! The rendering loop: rayon over tiles, deterministic per-pixel streams.
//!
//! Sample `i` of pixel `(x, y)` is a pure function of `(seed, x, y, i)`
//! ([`camera_sample`]): its film position is point `i` of an Owen-scrambled
//! (0,2)-sequence (Sobol dimensions 0 and 1) of the pixel, so every power-of-two
//! prefix of a pixel's samples is stratified; lens position and shutter time come
//! from independently scrambled and shuffled sequences, drawn only when the camera
//! has an aperture and an object moves ([`SampledDims`]); the path draws from its
//! own PCG32 stream `Rng::new(hash(seed, x, y), i)`. Sample 0 of every pixel is
//! the pixel centre, so a 1-spp render traces rays through pixel centres as the
//! course asks (whatever the spp, nothing needs to know it in advance). Any range
//! of sample indices can therefore be rendered on its own ([`SampleJob::render`]):
//! passes, shards and resumed renders are ranges `[a, b)`. Tiles accumulate into
//! private [`FilmTile`]s whose fixed-point sums add exactly, so the image is
//! bit-identical for the same seed whatever the number of threads, passes or shards.
//!
//! Counters: integrators count every ray they trace (camera ray included) in
//! `RenderStats::rays`; the loop counts the samples it drops because their
//! radiance is NaN or infinite (the pixel averages the remaining ones).

use crate::camera::{Camera, CameraDesc, CameraError, CameraSample};
use crate::film::{self, Film, FilmTile, Filter, OutputError};
use crate::geometry::Ray;
use crate::integrator::{Integrator, RenderContext, RenderStats};
use crate::light::{Emitter, LightSet};
use crate::math::rng::splitmix64;
use crate::math::{Rng, is_finite3, sobol};
use crate::scene::Scene;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Side of the square tiles the image is cut into, in pixels.
pub const TILE_SIZE: u32 = 16;

/// How to render (independent of the scene).
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Worker threads; `None` or `Some(0)` = all cores.
    pub threads: Option<usize>,
    /// Seed of every pixel's random stream.
    pub seed: u64,
    /// Samples per pixel instead of the camera's `NumSamples`.
    pub spp: Option<u32>,
    /// Pixel reconstruction filter (box by default, like the course).
    pub filter: Filter,
    /// Show a progress bar (only ever drawn when stderr is a terminal).
    pub progress: bool,
    /// Also print the `rendered …` summary line ([`RenderedImage::summary`]) on
    /// stderr when done (off by default: the CLI prints it on stdout).
    pub report: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            threads: None,
            seed: 0,
            spp: None,
            filter: Filter::Box,
            progress: true,
            report: false,
        }
    }
}

/// Errors that stop a camera from being rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Camera(#[from] CameraError),
    #[error("cannot start {threads} render threads: {message}")]
    ThreadPool { threads: usize, message: String },
}

/// A finished image: linear radiance, row-major from the top-left pixel.
#[derive(Clone, Debug)]
pub struct RenderedImage {
    /// The camera's `ImageName`.
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
    /// Samples per pixel actually taken.
    pub spp: u32,
    /// Progressive passes the samples were taken in (1 for [`render_camera`]).
    pub passes: u32,
    /// True when the render was interrupted before its target.
    pub partial: bool,
    pub seconds: f64,
    pub stats: RenderStats,
    /// Traversal backend name (`embree`, `bvh`, `brute`).
    pub backend: &'static str,
    /// How the backend's batches went to it ([`Accel::packets`](crate::accel::Accel::packets)).
    pub packets: Option<&'static str>,
    pub tonemap: Option<film::Tonemap>,
}

impl RenderedImage {
    /// `rendered NAME WxH spp=N seconds=S msamples_per_s=X rays=R mrays_per_s=Y backend=B passes=P`
    /// (then ` partial` when interrupted, ` nonfinite_samples=K` when some were
    /// dropped, ` simd_vertices=V scalar_vertices=S` when the path tracer's SIMD
    /// kernel shaded V vertices and its scalar steps S,
    /// then ` isa=I`, the instruction set level of the build, see [`crate::isa`]):
    /// wall-clock render seconds (no parsing, building or writing), samples
    /// (pixels × spp) and traced rays (camera, bounce and shadow rays) per second.
    pub fn summary(&self) -> String {
        let samples = self.width as f64 * self.height as f64 * self.spp as f64;
        let per_second = |n: f64| {
            if self.seconds > 0.0 {
                n / self.seconds / 1e6
            } else {
                0.0
            }
        };
        let mut line = format!(
            "rendered {} {}x{} spp={} seconds={:.3} msamples_per_s={:.3} rays={} mrays_per_s={:.3} backend={}",
            self.name,
            self.width,
            self.height,
            self.spp,
            self.seconds,
            per_second(samples),
            self.stats.rays,
            per_second(self.stats.rays as f64),
            self.backend
        );
        if let Some(p) = self.packets {
            line += &format!(" packets={p}");
        }
        line += &format!(" passes={}", self.passes);
        if self.partial {
            line += " partial";
        }
        if self.stats.nonfinite_samples > 0 {
            line += &format!(" nonfinite_samples={}", self.stats.nonfinite_samples);
        }
        if self.stats.simd_vertices > 0 {
            line += &format!(" simd_vertices={}", self.stats.simd_vertices);
            line += &format!(" scalar_vertices={}", self.stats.scalar_vertices);
        }
        line += &format!(" isa={}", crate::isa::build_name());
        line
    }

    /// A hint when most camera rays saw the back of a triangle first (culling
    /// off): the scene probably puts the camera outside a closed box and
    /// expects back faces to be culled.
    pub fn back_face_warning(&self) -> Option<String> {
        let samples = self.width as u64 * self.height as u64 * self.spp as u64;
        (self.stats.camera_back_faces * 2 > samples).then(|| {
            format!(
                "{}: {:.0} % of camera rays see the back of a triangle first; \
                 if the camera looks into a closed box, render with --cull-backfaces",
                self.name,
                100.0 * self.stats.camera_back_faces as f64 / samples as f64
            )
        })
    }

    /// Writes the output file(s) for the image name into `out_dir`.
    pub fn write(&self, out_dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
        film::write_image(
            out_dir,
            &self.name,
            self.width,
            self.height,
            &self.pixels,
            self.tonemap.as_ref(),
        )
    }
}

/// The light list of `scene`: its light descriptions plus one emitter for every
/// object with an `emission` (object index = `Hit::object`).
pub fn scene_lights(scene: &Scene) -> LightSet {
    let emitters: Vec<Emitter<'_>> = scene
        .objects
        .iter()
        .enumerate()
        .filter_map(|(i, o)| {
            let radiance = o.emission?;
            let shape = scene.shapes.get(o.instance.shape as usize)?;
            Some(Emitter {
                object: i as u32,
                shape,
                instance: &o.instance,
                radiance,
            })
        })
        .collect();
    LightSet::new(&scene.lights, &emitters)
}

/// A rayon pool of `threads` workers (`None` or `Some(0)`: all cores).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, RenderError> {
    let threads = threads
        .filter(|&n| n > 0)
        .unwrap_or_else(rayon::current_num_threads);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RenderError::ThreadPool {
            threads,
            message: e.to_string(),
        })
}

/// A progress bar on stderr when `show` and stderr is a terminal, else hidden.
pub fn progress_bar(show: bool, len: u64, template: &str) -> indicatif::ProgressBar {
    if !show || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Renders `camera` of `ctx.scene` with `integrator`: samples `0..spp` of every pixel, in one pass.
pub fn render_camera(
    ctx: &RenderContext<'_>,
    camera: &CameraDesc,
    integrator: &dyn Integrator,
    options: &RenderOptions,
) -> Result<RenderedImage, RenderError> {
    let cam = Camera::new(camera)?;
    let spp = options.spp.unwrap_or(camera.samples).max(1);
    let start = Instant::now();
    let mut film = Film::new(cam.width, cam.height, options.filter);
    let pool = thread_pool(options.threads)?;
    let bar = progress_bar(
        options.progress,
        film.tiles(TILE_SIZE).len() as u64,
        "{msg} [{bar:32}] {pos}/{len} tiles, {elapsed} elapsed, ETA {eta}",
    );
    bar.set_message(camera.image_name.clone());
    let never = AtomicBool::new(false);
    let job = SampleJob {
        ctx,
        cam: &cam,
        integrator,
        seed: options.seed,
    };
    let stats = job
        .render(0..spp, &mut film, &pool, &never, &|| bar.inc(1))
        .unwrap_or_default();
    bar.finish_and_clear();
    let image = RenderedImage {
        name: camera.image_name.clone(),
        width: cam.width,
        height: cam.height,
        pixels: film.resolve(),
        spp,
        passes: 1,
        partial: false,
        seconds: start.elapsed().as_secs_f64(),
        stats,
        backend: ctx.accel.name(),
        packets: ctx.accel.packets(),
        tonemap: camera.tonemap,
    };
    if options.report {
        tell!("{}", image.summary());
        if let Some(w) = image.back_face_warning() {
            tell!("warning: {w}");
        }
    }
    Ok(image)
}

/// What a range of samples is rendered with: the scene, camera, integrator and seed.
pub struct SampleJob<'a> {
    pub ctx: &'a RenderContext<'a>,
    pub cam: &'a Camera,
    pub integrator: &'a dyn Integrator,
    pub seed: u64,
}

impl SampleJob<'_> {
    /// Adds samples `samples` (indices `[a, b)`) of every pixel to `film`, tile by
    /// tile on `pool`, calling `on_tile` after each tile. Returns `None`, leaving
    /// `film` untouched, when `stop` is raised before the range is done (checked
    /// before every pixel, so a stop takes effect within one pixel's samples).
    pub fn render(
        &self,
        samples: Range<u32>,
        film: &mut Film,
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        on_tile: &(dyn Fn() + Sync),
    ) -> Option<RenderStats> {
        let tiles = film.tiles(TILE_SIZE);
        // Once per range, not per tile: it looks at every object.
        let dims = SampledDims::of(self.cam, self.ctx.scene);
        let results: Option<Vec<(FilmTile, RenderStats)>> = pool.install(|| {
            tiles
                .par_iter()
                .map(|&rect| {
                    let mut tile = film.tile(rect);
                    let stats = render_tile(self, dims, samples.clone(), &mut tile, stop)?;
                    on_tile();
                    Some((tile, stats))
                })
                .collect()
        });
        let results = results.filter(|_| !stop.load(Ordering::Relaxed))?;
        let mut stats = RenderStats::default();
        for (tile, s) in &results {
            film.merge(tile);
            stats += *s;
        }
        Some(stats)
    }
}

/// Camera samples handed to the integrator at once: whole pixels are gathered
/// until at least this many rays are pending, so that a pixel's (or a few
/// neighbouring pixels') rays can be traced as coherent packets, and the path
/// tracer's waves ([`WAVE`](crate::integrator::wave::WAVE)) run full.
const BATCH_RAYS: usize = crate::memory::BATCH_SAMPLES as usize;

/// Samples waiting for the integrator: rays, their random streams and film positions.
#[derive(Default)]
struct SampleBatch {
    rays: Vec<Ray>,
    rngs: Vec<Rng>,
    film: Vec<Vec2>,
    radiance: Vec<Vec3>,
}

impl SampleBatch {
    /// Traces the pending samples and splats them into `tile`.
    fn flush(
        &mut self,
        ctx: &RenderContext<'_>,
        integrator: &dyn Integrator,
        tile: &mut FilmTile,
        stats: &mut RenderStats,
    ) {
        self.radiance.clear();
        self.radiance.resize(self.rays.len(), Vec3::ZERO);
        integrator.li_batch(ctx, &self.rays, &mut self.rngs, stats, &mut self.radiance);
        for (&p, &l) in self.film.iter().zip(&self.radiance) {
            if is_finite3(l) {
                tile.add_sample(p, l);
            } else {
                stats.nonfinite_samples += 1;
            }
        }
        self.rays.clear();
        self.rngs.clear();
        self.film.clear();
    }
}

/// The per-pixel hash every stream and scramble of pixel `(x, y)` derives from.
fn pixel_hash(seed: u64, x: u32, y: u32) -> u64 {
    splitmix64(seed ^ splitmix64((y as u64) << 32 | x as u64))
}

/// The hash's `k`-th derived 32-bit seed (`k` picks a purpose).
fn sub_seed(h: u64, k: u64) -> u32 {
    splitmix64(h ^ k.wrapping_mul(0xA24B_AED4_963E_E407)) as u32
}

/// Camera sample `i` of the pixel with hash `h` and the seed of its path's stream:
/// the film offset is point `i` of the pixel's scrambled (0,2)-sequence (point 0
/// is the centre), lens and time come from independent shuffled sequences.
pub fn camera_sample(h: u64, i: u32) -> (CameraSample, u64) {
    camera_sample_of(h, i, SampledDims::ALL)
}

/// Which of a camera sample's optional dimensions a render uses. The lens and
/// shutter sequences are independent of the film position and of the path's
/// stream, so leaving out one nobody reads changes no other number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampledDims {
    /// The lens position (thin-lens cameras).
    pub lens: bool,
    /// The shutter time (scenes with moving objects).
    pub time: bool,
}

impl SampledDims {
    /// Every dimension.
    pub const ALL: SampledDims = SampledDims {
        lens: true,
        time: true,
    };

    /// What rendering `cam` over `scene` reads: the lens only with an
    /// aperture, the time only when some object moves.
    pub fn of(cam: &Camera, scene: &Scene) -> Self {
        SampledDims {
            lens: cam.has_lens(),
            time: scene
                .objects
                .iter()
                .any(|o| o.instance.motion != Vec3::ZERO),
        }
    }
}

/// [`camera_sample`] with only the dimensions `dims` drawn; the others take
/// [`CameraSample::CENTER`]'s values (lens centre, time 0).
pub fn camera_sample_of(h: u64, i: u32, dims: SampledDims) -> (CameraSample, u64) {
    let film = sobol::centred_point(i, [sub_seed(h, 0), sub_seed(h, 1)]);
    let lens = if dims.lens {
        sobol::shuffled_point(i, [sub_seed(h, 2), sub_seed(h, 3), sub_seed(h, 4)])
    } else {
        CameraSample::CENTER.lens
    };
    let time = if dims.time {
        sobol::shuffled_1d(i, [sub_seed(h, 5), sub_seed(h, 6)])
    } else {
        CameraSample::CENTER.time
    };
    let path_seed = splitmix64(h ^ 0x5851_F42D_4C95_7F2D);
    (CameraSample { film, lens, time }, path_seed)
}

/// Renders samples `samples` of every pixel of `tile.rect`, drawing the camera
/// dimensions `dims`; `None` when `stop` was raised. Every sample's path has a stream of its own, so the image depends
/// neither on the thread count nor on how the integrator batches rays.
fn render_tile(
    job: &SampleJob<'_>,
    dims: SampledDims,
    samples: Range<u32>,
    tile: &mut FilmTile,
    stop: &AtomicBool,
) -> Option<RenderStats> {
    let mut stats = RenderStats::default();
    let mut batch = SampleBatch::default();
    let rect = tile.rect;
    for y in rect.y0..rect.y1 {
        for x in rect.x0..rect.x1 {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            let h = pixel_hash(job.seed, x, y);
            let pixel = Vec2::new(x as f32, y as f32);
            for i in samples.clone() {
                let (sample, path_seed) = camera_sample_of(h, i, dims);
                batch.rays.push(job.cam.generate_ray(x, y, &sample));
                batch.rngs.push(Rng::new(path_seed, i as u64));
                batch.film.push(pixel + sample.film);
            }
            if batch.rays.len() >= BATCH_RAYS {
                batch.flush(job.ctx, job.integrator, tile, &mut stats);
            }
        }
    }
    batch.flush(job.ctx, job.integrator, tile, &mut stats);
    Some(stats)
}
