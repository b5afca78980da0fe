//! The rendering loop: rayon over tiles, deterministic per-pixel streams.
//!
//! Each pixel draws every random number it uses from its own PCG32 stream,
//! `Rng::for_pixel(seed, x, y, width)`: first the stratified film positions,
//! lens positions and shutter times of all its samples (the latter two
//! shuffled against the first), then whatever the integrator asks for. Tiles accumulate into
//! private [`FilmTile`]s that are merged in tile order, so the image is
//! bit-identical for the same seed whatever the number of threads.
//!
//! Counters: integrators count every ray they trace (camera ray included) in
//! `RenderStats::rays`; the loop counts the samples it drops because their
//! radiance is NaN or infinite (the pixel averages the remaining ones).

use crate::camera::{Camera, CameraDesc, CameraError, CameraSample, stratified_samples};
use crate::film::{self, Film, FilmTile, Filter, OutputError};
use crate::geometry::Ray;
use crate::integrator::{Integrator, RenderContext, RenderStats};
use crate::light::{Emitter, LightSet};
use crate::math::{Rng, is_finite3};
use crate::scene::Scene;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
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
    pub seconds: f64,
    pub stats: RenderStats,
    /// Traversal backend name (`embree`, `bvh`, `brute`).
    pub backend: &'static str,
    pub tonemap: Option<film::Tonemap>,
}

impl RenderedImage {
    /// `rendered NAME WxH spp=N seconds=S msamples_per_s=X rays=R mrays_per_s=Y backend=B`:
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
        if self.stats.nonfinite_samples > 0 {
            line += &format!(" nonfinite_samples={}", self.stats.nonfinite_samples);
        }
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

/// Renders `camera` of `ctx.scene` with `integrator`.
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
    let tiles = film.tiles(TILE_SIZE);

    let threads = options
        .threads
        .filter(|&n| n > 0)
        .unwrap_or_else(rayon::current_num_threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RenderError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;

    let bar = if options.progress && std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(tiles.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:32}] {pos}/{len} tiles, {elapsed} elapsed, ETA {eta}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(camera.image_name.clone());
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };

    let results: Vec<(FilmTile, RenderStats)> = pool.install(|| {
        tiles
            .par_iter()
            .map(|&rect| {
                let mut tile = film.tile(rect);
                let stats = render_tile(ctx, &cam, integrator, options.seed, spp, &mut tile);
                bar.inc(1);
                (tile, stats)
            })
            .collect()
    });
    bar.finish_and_clear();

    let mut stats = RenderStats::default();
    for (tile, s) in &results {
        film.merge(tile);
        stats.rays += s.rays;
        stats.nonfinite_samples += s.nonfinite_samples;
        stats.camera_back_faces += s.camera_back_faces;
    }
    let image = RenderedImage {
        name: camera.image_name.clone(),
        width: cam.width,
        height: cam.height,
        pixels: film.resolve(),
        spp,
        seconds: start.elapsed().as_secs_f64(),
        stats,
        backend: ctx.accel.name(),
        tonemap: camera.tonemap,
    };
    if options.report {
        // A closed stderr must not end the render (issue 10).
        let mut err = std::io::stderr();
        let _ = writeln!(err, "{}", image.summary());
        if let Some(w) = image.back_face_warning() {
            let _ = writeln!(err, "warning: {w}");
        }
    }
    Ok(image)
}

/// Camera samples handed to the integrator at once: whole pixels are gathered
/// until at least this many rays are pending, so that a pixel's (or a few
/// neighbouring pixels') rays can be traced as coherent packets.
const BATCH_RAYS: usize = 64;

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

/// Renders every pixel of `tile.rect`. Each pixel's stream draws its camera
/// samples and one seed per sample; each sample's path then has a stream of
/// its own, so the image depends neither on the thread count nor on how the
/// integrator batches rays.
fn render_tile(
    ctx: &RenderContext<'_>,
    cam: &Camera,
    integrator: &dyn Integrator,
    seed: u64,
    spp: u32,
    tile: &mut FilmTile,
) -> RenderStats {
    let mut stats = RenderStats::default();
    let n = spp as usize;
    let (mut film_samples, mut lens_samples) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut times = Vec::with_capacity(n);
    let mut batch = SampleBatch::default();
    let rect = tile.rect;
    for y in rect.y0..rect.y1 {
        for x in rect.x0..rect.x1 {
            let mut rng = Rng::for_pixel(seed, x, y, cam.width);
            stratified_samples(spp, &mut rng, &mut film_samples);
            // Lens positions and shutter times are stratified too, and shuffled
            // so that they are not correlated with the film positions.
            if spp == 1 {
                // (A single film sample is the pixel centre; the lens still needs a random point.)
                lens_samples.clear();
                lens_samples.push(rng.next_2d());
            } else {
                stratified_samples(spp, &mut rng, &mut lens_samples);
                shuffle(&mut lens_samples, &mut rng);
            }
            times.clear();
            times.extend(
                (0..spp).map(|i| ((i as f32 + rng.next_f32()) / spp as f32).min(ONE_MINUS_EPS)),
            );
            shuffle(&mut times, &mut rng);
            let path_seed = (rng.next_u32() as u64) << 32 | rng.next_u32() as u64;
            let pixel = Vec2::new(x as f32, y as f32);
            for (i, ((&film, &lens), &time)) in film_samples
                .iter()
                .zip(&lens_samples)
                .zip(&times)
                .enumerate()
            {
                let sample = CameraSample { film, lens, time };
                batch.rays.push(cam.generate_ray(x, y, &sample));
                batch.rngs.push(Rng::new(path_seed, i as u64));
                batch.film.push(pixel + film);
            }
            if batch.rays.len() >= BATCH_RAYS {
                batch.flush(ctx, integrator, tile, &mut stats);
            }
        }
    }
    batch.flush(ctx, integrator, tile, &mut stats);
    stats
}

/// The largest `f32` below 1.
const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;

/// Fisher–Yates shuffle driven by the pixel's stream.
fn shuffle<T>(v: &mut [T], rng: &mut Rng) {
    for i in (1..v.len()).rev() {
        let j = ((rng.next_u32() as u64 * (i as u64 + 1)) >> 32) as usize;
        v.swap(i, j);
    }
}
