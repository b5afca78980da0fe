//! The command line: `check`, `crosscheck`, `bench`, `render`, `merge`, `compare`.
//!
//! Exit codes: 0 success, 1 bad input or failed check, 2 usage error (clap).
//! No input may make Ember panic; a panic that slips through is reported as an
//! internal error with exit code 101 by Rust itself, and is a bug.

use crate::accel::{self, Accel, Backend, Traversal};
use crate::bsdf::SamplingStrategy;
use crate::camera::{Camera, CameraDesc};
use crate::compare;
use crate::integrator::debug::{Debug, DebugMode};
use crate::integrator::path::{PathOverrides, PathTracer, Roulette};
use crate::integrator::whitted::Whitted;
use crate::integrator::{Integrator, IntegratorDesc, PathTracingParams, RenderContext};
use crate::render;
use crate::scene::{self, LoadOptions, LoadedScene, Scene};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(
    name = "ember",
    version,
    about = "A physically based renderer for CENG795 scenes, on Embree or a pure-Rust BVH"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Load and validate a scene; print a one-screen summary.
    Check {
        scene: PathBuf,
        /// Treat warnings (unread elements or attributes) as errors.
        #[arg(long)]
        strict: bool,
    },
    /// Trace the same rays through every backend and compare the hits.
    Crosscheck {
        scene: PathBuf,
        #[arg(long, default_value_t = 100_000)]
        rays: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Measure traversal speed in Mrays/s (incoherent and camera rays).
    Bench {
        scene: PathBuf,
        #[arg(long, value_enum)]
        backend: Option<Backend>,
        #[arg(long, default_value_t = 1_000_000)]
        rays: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        threads: Option<usize>,
        /// Embree traversal mode.
        #[arg(long, value_enum, default_value_t = Traversal::Fast)]
        traversal: Traversal,
    },
    /// Render every camera of a scene (or one, with --camera).
    Render(RenderArgs),
    /// Add the parts of a split render (shards, or runs over other sample
    /// ranges) into one image, bit-identical to a single run.
    Merge {
        /// The parts' images (each with its `.ember` render state beside it).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// The merged image (its state is written beside it).
        #[arg(short, long)]
        out: PathBuf,
        /// Accept parts that leave sample ranges missing.
        #[arg(long)]
        allow_partial: bool,
    },
    /// Compare a render with a reference by block-averaged relative error
    /// (the figures of shared/tools/imgcmp.py); exit 1 when a bound is exceeded.
    Compare {
        image: PathBuf,
        reference: PathBuf,
        #[arg(long, default_value_t = 16)]
        block: usize,
        #[arg(long)]
        max_mre: Option<f64>,
        /// Fail when |lum_ratio − 1| exceeds this.
        #[arg(long)]
        ratio_tol: Option<f64>,
        /// Write a false-colour difference image here (PNG).
        #[arg(long)]
        diff: Option<PathBuf>,
    },
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    pub scene: PathBuf,
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// Camera rays pass through the back faces of triangles, as if the scene
    /// said `<BackfaceCulling>true</BackfaceCulling>` (the 2018 seed scenes'
    /// renders were made this way: their cameras look into closed boxes).
    #[arg(long)]
    pub cull_backfaces: bool,
    /// Embree traversal mode: `fast` (default) may let a ray slip through a
    /// shared edge; `robust` is watertight and about 20 % slower.
    #[arg(long, value_enum, default_value_t = Traversal::Fast)]
    pub traversal: Traversal,
    /// Samples per pixel (overrides the camera's NumSamples).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Render only the camera with this id.
    #[arg(long)]
    pub camera: Option<String>,
    /// Output folder (default: the current folder).
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Scale the resolution (e.g. 0.25 for a quick preview).
    #[arg(long)]
    pub scale: Option<f32>,
    /// Path tracer: maximum depth (bounces) instead of the scene's.
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// Path tracer: force next-event estimation on.
    #[arg(long, overrides_with = "no_nee")]
    pub nee: bool,
    #[arg(long, overrides_with = "nee")]
    pub no_nee: bool,
    /// Path tracer: force Russian roulette on.
    #[arg(long, overrides_with = "no_rr")]
    pub rr: bool,
    #[arg(long, overrides_with = "rr")]
    pub no_rr: bool,
    /// Path tracer: direction sampling strategy.
    #[arg(long, value_enum)]
    pub sampling: Option<SamplingArg>,
    /// Path tracer: Russian-roulette rule (default: course, or unbiased when paths
    /// are never truncated, e.g. `--max-depth 4294967295`).
    #[arg(long, value_enum)]
    pub rr_rule: Option<RouletteArg>,
    /// Render every camera with this integrator instead of the scene's choice.
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
    /// Treat scene warnings as errors.
    #[arg(long)]
    pub strict: bool,
    /// Time budget per camera (e.g. 90s, 2m): progressive passes, stopping on a
    /// whole pass before the budget would be overrun (with --spp, whichever comes first).
    #[arg(long)]
    pub time: Option<String>,
    /// Write the image (and its render state) at least this often (e.g. 30s).
    #[arg(long)]
    pub checkpoint: Option<String>,
    /// Continue the render whose image (with its `.ember` state beside it) is this file.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Render the K-th (0-based) of N equal sample ranges of every pixel, e.g. 0/4.
    #[arg(long)]
    pub shard: Option<String>,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum SamplingArg {
    Uniform,
    Cosine,
    Brdf,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum RouletteArg {
    /// The course's rule, which the official references follow (biased bright).
    Course,
    /// Unbiased: survive with the path throughput, divide by it.
    Unbiased,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum IntegratorArg {
    /// The scene's choice per camera.
    Scene,
    /// Classic recursive ray tracing.
    Whitted,
    /// Path tracing with the camera's parameters (or defaults).
    Path,
    /// Shading normals as colours.
    Normals,
}

/// Runs the CLI with the process arguments; returns the exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            1
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Check { scene, strict } => check(&scene, strict),
        Command::Crosscheck { scene, rays, seed } => crosscheck(&scene, rays, seed),
        Command::Bench {
            scene,
            backend,
            rays,
            seed,
            threads,
            traversal,
        } => bench(&scene, backend, traversal, rays, seed, threads),
        Command::Render(args) => render(&args),
        Command::Merge {
            parts,
            out,
            allow_partial,
        } => crate::job::cli::merge(&parts, &out, allow_partial),
        Command::Compare {
            image,
            reference,
            block,
            max_mre,
            ratio_tol,
            diff,
        } => compare_images(
            &image,
            &reference,
            block,
            max_mre,
            ratio_tol,
            diff.as_deref(),
        ),
    }
}

fn compare_images(
    image: &Path,
    reference: &Path,
    block: usize,
    max_mre: Option<f64>,
    ratio_tol: Option<f64>,
    diff: Option<&Path>,
) -> anyhow::Result<i32> {
    let a = compare::read_image(image).map_err(anyhow::Error::msg)?;
    let b = compare::read_image(reference).map_err(anyhow::Error::msg)?;
    let c = compare::compare(&a, &b, block).map_err(anyhow::Error::msg)?;
    println!("{c}");
    if let Some(path) = diff {
        let rgb = compare::difference_image(&a, &b, 0.5);
        crate::film::output::write_png(path, a.width as u32, a.height as u32, &rgb)?;
    }
    let bad = max_mre.is_some_and(|m| c.block_mre > m)
        || ratio_tol.is_some_and(|t| (c.lum_ratio - 1.0).abs() > t);
    Ok(if bad { 1 } else { 0 })
}

/// Loads a scene, printing warnings; errors carry `FILE:LINE:COL`.
fn load_scene(path: &Path, strict: bool) -> anyhow::Result<LoadedScene> {
    let loaded = scene::load(path, &LoadOptions { strict })?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    Ok(loaded)
}

fn check(path: &Path, strict: bool) -> anyhow::Result<i32> {
    let loaded = load_scene(path, strict)?;
    print!("{}", scene::summary(&loaded));
    Ok(0)
}

fn crosscheck(path: &Path, rays: usize, seed: u64) -> anyhow::Result<i32> {
    let loaded = load_scene(path, false)?;
    let scene = &loaded.scene;
    let (shapes, instances) = (&scene.shapes, scene.instances());
    let bvh = accel::build(Backend::Bvh, shapes, &instances)?;
    let mut backends: Vec<Box<dyn Accel>> = Vec::new();
    if cfg!(feature = "embree") {
        backends.push(accel::build(Backend::Embree, shapes, &instances)?);
    }
    backends.push(bvh);
    // Brute force is O(rays × primitives): only for small scenes.
    let brute = if scene.triangle_count() + scene.objects.len() <= BRUTE_FORCE_LIMIT {
        Some(accel::build(Backend::Brute, shapes, &instances)?)
    } else {
        None
    };
    let refs: Vec<&dyn Accel> = backends.iter().map(|b| b.as_ref()).collect();
    let report = accel::crosscheck::crosscheck(scene, &refs, brute.as_deref(), rays, seed);
    for agreement in &report.per_backend {
        eprintln!("{agreement}");
    }
    println!("{report}");
    Ok(if report.within_tolerance() { 0 } else { 1 })
}

/// Largest primitive count for which `crosscheck` adds the brute-force reference.
const BRUTE_FORCE_LIMIT: usize = 20_000;

fn bench(
    path: &Path,
    backend: Option<Backend>,
    traversal: Traversal,
    rays: usize,
    seed: u64,
    threads: Option<usize>,
) -> anyhow::Result<i32> {
    let loaded = load_scene(path, false)?;
    let scene = &loaded.scene;
    let backends = match backend {
        Some(b) => vec![b],
        None if cfg!(feature = "embree") => vec![Backend::Embree, Backend::Bvh],
        None => vec![Backend::Bvh],
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    let ray_set = accel::bench::BenchRays::new(scene, rays, seed);
    for b in backends {
        let start = std::time::Instant::now();
        let accel = build_accel(scene, Some(b), traversal)?;
        eprintln!("built {b} in {:.3} s", start.elapsed().as_secs_f64());
        let report = pool.install(|| accel::bench::bench_rays(accel.as_ref(), &ray_set));
        println!("{report}");
    }
    Ok(0)
}

fn build_accel(
    scene: &Scene,
    backend: Option<Backend>,
    traversal: Traversal,
) -> anyhow::Result<Box<dyn Accel>> {
    let backend = backend.unwrap_or_else(Backend::default_available);
    Ok(accel::build_with(
        backend,
        traversal,
        &scene.shapes,
        &scene.instances(),
    )?)
}

fn render(args: &RenderArgs) -> anyhow::Result<i32> {
    let job = crate::job::cli::JobArgs::parse(args)?;
    let mut loaded = load_scene(&args.scene, args.strict)?;
    if let Some(s) = args.scale {
        anyhow::ensure!(
            s > 0.0 && s.is_finite() && s <= 16.0,
            "--scale must be in (0, 16], got {s}"
        );
        for cam in &mut loaded.scene.cameras {
            cam.width = ((cam.width as f32 * s).round() as u32).max(1);
            cam.height = ((cam.height as f32 * s).round() as u32).max(1);
        }
    }
    loaded.scene.backface_culling |= args.cull_backfaces;
    let scene = &loaded.scene;
    let wanted = job.camera_id(args);
    let cameras: Vec<&CameraDesc> = match &wanted {
        Some(id) => {
            let found: Vec<_> = scene.cameras.iter().filter(|c| &c.id == id).collect();
            anyhow::ensure!(
                !found.is_empty(),
                "{}: no camera with id {id}",
                args.scene.display()
            );
            found
        }
        None => scene.cameras.iter().collect(),
    };
    anyhow::ensure!(
        !cameras.is_empty(),
        "{}: the scene has no camera",
        args.scene.display()
    );
    let accel = build_accel(scene, args.backend, args.traversal)?;
    let lights = render::scene_lights(scene);
    let ctx = RenderContext {
        scene,
        accel: accel.as_ref(),
        lights: &lights,
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| anyhow::anyhow!("cannot create output folder {}: {e}", args.out.display()))?;
    let interrupt = crate::job::signals::Interrupt::install(vec![args.out.clone()])?;
    for camera in cameras {
        let integrator = make_integrator(args, camera, scene.max_recursion_depth)?;
        let code = job.render_camera(
            args,
            &ctx,
            camera,
            integrator.as_ref(),
            &render_options_text(args, ctx.accel.name()),
            &interrupt,
        )?;
        if code != 0 {
            return Ok(code);
        }
    }
    Ok(0)
}

/// The options that change the image, as text for the render state (a resume
/// or merge refuses parts whose text differs).
fn render_options_text(args: &RenderArgs, backend: &str) -> String {
    format!(
        "backend={backend} traversal={:?} cull_backfaces={} scale={:?} integrator={:?} \
         max_depth={:?} nee={:?} rr={:?} sampling={:?} rr_rule={:?}",
        args.traversal,
        args.cull_backfaces,
        args.scale.map(f32::to_bits),
        args.integrator,
        args.max_depth,
        path_overrides(args).nee,
        path_overrides(args).rr,
        args.sampling,
        args.rr_rule,
    )
}

/// The path-tracer overrides given on the command line.
fn path_overrides(args: &RenderArgs) -> PathOverrides {
    let flag = |on: bool, off: bool| {
        if on {
            Some(true)
        } else if off {
            Some(false)
        } else {
            None
        }
    };
    PathOverrides {
        max_depth: args.max_depth,
        nee: flag(args.nee, args.no_nee),
        rr: flag(args.rr, args.no_rr),
        sampling: args.sampling.map(|s| match s {
            SamplingArg::Uniform => SamplingStrategy::Uniform,
            SamplingArg::Cosine => SamplingStrategy::Cosine,
            SamplingArg::Brdf => SamplingStrategy::Brdf,
        }),
        roulette: args.rr_rule.map(|r| match r {
            RouletteArg::Course => Roulette::Course,
            RouletteArg::Unbiased => Roulette::Unbiased,
        }),
    }
}

pub(crate) fn make_integrator(
    args: &RenderArgs,
    camera: &CameraDesc,
    scene_depth: u32,
) -> anyhow::Result<Box<dyn Integrator>> {
    let choice = args.integrator.unwrap_or(IntegratorArg::Scene);
    Ok(match (choice, camera.integrator) {
        (IntegratorArg::Normals, _) => Box::new(Debug::new(DebugMode::Normals)),
        (IntegratorArg::Whitted, _) | (IntegratorArg::Scene, IntegratorDesc::Classic) => {
            Box::new(Whitted::new(Some(Camera::new(camera)?)))
        }
        (IntegratorArg::Path, desc)
        | (IntegratorArg::Scene, desc @ IntegratorDesc::PathTracing(_)) => {
            let params = match desc {
                IntegratorDesc::PathTracing(p) => p,
                IntegratorDesc::Classic => PathTracingParams::default(),
            };
            Box::new(PathTracer::new(params, scene_depth, &path_overrides(args)))
        }
    })
}
