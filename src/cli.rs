//! The command line: `check`, `crosscheck`, `bench`, `render`, `merge`, `compare`.
//!
//! Exit codes: 0 success, 1 bad input or failed check, 2 usage error (clap).
//! No input may make Ember panic; a panic that slips through is reported as an
//! internal error with exit code 101 by Rust itself, and is a bug.
//!
//! Output and log lines go through `say!` and `tell!`, which ignore write
//! errors: a closed pipe (`ember render … | head -1`) must never end a render.

use crate::accel::{self, Accel, Backend, Traversal};
use crate::bsdf::SamplingStrategy;
use crate::camera::CameraDesc;
use crate::compare;
use crate::diagnostics;
use crate::film::output::{self, OutputPolicy, OutputTarget};
use crate::integrator::backface_probe::{BackfaceChoice, choose_culling};
use crate::integrator::path::{PathOverrides, Roulette};
use crate::integrator::{self, IntegratorChoice, RenderContext};
use crate::memory;
use crate::render;
use crate::scene::MAX_SAMPLES;
use crate::scene::{self, LoadOptions, LoadedScene, Scene};
use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Largest `--max-depth` that truncates paths; `u32::MAX` means never truncate.
const MAX_DEPTH_FLAG: u32 = crate::integrator::path::MAX_BOUNCES;

/// `--max-depth`: 0..=MAX_BOUNCES, or 4294967295 for "never truncate".
fn parse_max_depth(s: &str) -> Result<u32, String> {
    let d: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number"))?;
    if d <= MAX_DEPTH_FLAG || d == u32::MAX {
        Ok(d)
    } else {
        Err(format!(
            "{d} is deeper than the path tracer's cap of {MAX_DEPTH_FLAG} bounces \
             (use 4294967295 for paths that are never truncated)"
        ))
    }
}

/// A bound for `compare`: a finite number ≥ 0 (NaN would never fail).
fn parse_bound(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("{s:?} is not a finite number ≥ 0")),
    }
}

/// `--rays`: at least one.
fn parse_rays(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!("{s:?} is not a whole number ≥ 1")),
    }
}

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
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Trace the same rays through every backend and compare the hits.
    Crosscheck {
        scene: PathBuf,
        #[arg(long, default_value_t = 100_000, value_parser = parse_rays)]
        rays: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Memory limit (e.g. 8G; default: 3/4 of the machine's memory).
        #[arg(long, value_parser = memory::parse_size)]
        max_memory: Option<u64>,
    },
    /// Measure traversal speed in Mrays/s (incoherent and camera rays).
    Bench {
        scene: PathBuf,
        #[arg(long, value_enum)]
        backend: Option<Backend>,
        #[arg(long, default_value_t = 1_000_000, value_parser = parse_rays)]
        rays: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        threads: Option<usize>,
        /// Embree traversal mode.
        #[arg(long, value_enum, default_value_t = Traversal::Fast)]
        traversal: Traversal,
        /// Memory limit (e.g. 8G; default: 3/4 of the machine's memory).
        #[arg(long, value_parser = memory::parse_size)]
        max_memory: Option<u64>,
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
        #[arg(long, value_parser = parse_bound)]
        max_mre: Option<f64>,
        /// Fail when |lum_ratio − 1| exceeds this.
        #[arg(long, value_parser = parse_bound)]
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
    /// Without either flag, a scene that does not ask for culling gets it when
    /// most of a few thousand probe camera rays see a back face first.
    #[arg(long, overrides_with = "no_cull_backfaces")]
    pub cull_backfaces: bool,
    /// Camera rays stop at back faces, even where the scene asks for culling
    /// or the probe would turn it on.
    #[arg(long, overrides_with = "cull_backfaces")]
    pub no_cull_backfaces: bool,
    /// Embree traversal mode: `fast` (default) may let a ray slip through a
    /// shared edge; `robust` is watertight and about 20 % slower.
    #[arg(long, value_enum, default_value_t = Traversal::Fast)]
    pub traversal: Traversal,
    /// Samples per pixel (overrides the camera's NumSamples), 1..=1048576.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SAMPLES as i64))]
    pub spp: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Render only the camera with this id.
    #[arg(long)]
    pub camera: Option<String>,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Memory limit (e.g. 8G; default: 3/4 of the machine's memory).
    #[arg(long, value_parser = memory::parse_size)]
    pub max_memory: Option<u64>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Scale the resolution (e.g. 0.25 for a quick preview).
    #[arg(long)]
    pub scale: Option<f32>,
    /// Path tracer: maximum depth (bounces) instead of the scene's, at most
    /// 1024, or 4294967295 for paths that are never truncated.
    #[arg(long, value_parser = parse_max_depth)]
    pub max_depth: Option<u32>,
    /// Path tracer: force next-event estimation on.
    #[arg(long, conflicts_with = "no_nee")]
    pub nee: bool,
    #[arg(long)]
    pub no_nee: bool,
    /// Path tracer: force Russian roulette on.
    #[arg(long, conflicts_with = "no_rr")]
    pub rr: bool,
    #[arg(long)]
    pub no_rr: bool,
    /// Path tracer: direction sampling strategy.
    #[arg(long, value_enum)]
    pub sampling: Option<SamplingStrategy>,
    /// Path tracer: Russian-roulette rule (default: course, or unbiased when paths
    /// are never truncated, e.g. `--max-depth 4294967295`).
    #[arg(long, value_enum)]
    pub rr_rule: Option<Roulette>,
    /// Render every camera with this integrator instead of the scene's choice.
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorChoice>,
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
    /// Keep the render state (exact per-pixel sums, 64 bytes a pixel) beside
    /// the image, so that it can be resumed or merged later. Implied by --time,
    /// --checkpoint, --shard and --resume; an interrupted render always keeps it.
    #[arg(long)]
    pub keep_state: bool,
}

/// Where images go (`render`, and `check`, which verifies the same).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct OutputArgs {
    /// Output folder: every image lands inside it (names that leave it keep
    /// only their file name). Default: names relative to the current folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Without --out, allow absolute ImageNames (refused by default).
    #[arg(long)]
    pub allow_absolute_output: bool,
}

impl OutputArgs {
    /// The output folder (`.` without `--out`).
    pub fn out_dir(&self) -> &Path {
        self.out.as_deref().unwrap_or(Path::new("."))
    }

    fn policy(&self) -> OutputPolicy<'_> {
        OutputPolicy {
            out_dir: self.out.as_deref(),
            allow_absolute: self.allow_absolute_output,
        }
    }
}

/// Runs the CLI with the process arguments; returns the exit code.
pub fn main() -> i32 {
    run_fastest_build();
    let cli = Cli::parse();
    let code = match run(cli) {
        Ok(code) => code,
        Err(e) => {
            tell!("error: {e:#}");
            1
        }
    };
    // Temporaries of a failed write are removed where they fail; this is the
    // last net before the process exits without running destructors.
    output::remove_temporaries();
    code
}

/// Runs the x86-64-v3 build beside this binary in this process's place when
/// [`crate::isa::choose`] says so (see [`crate::isa`]); returns only when this build
/// renders: by choice, or because the variant could not be started (a warning
/// says why).
fn run_fastest_build() {
    use crate::isa::{self, Choice, Keep, Situation};
    let Ok(exe) = std::env::current_exe() else {
        return;
    };
    let variant = exe.with_file_name(isa::V3_FILE_NAME);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let situation = Situation {
        this_is_v3: isa::compiled_for_v3(),
        cpu_has_v3: isa::cpu_has_v3(),
        pinned: std::env::var_os(isa::PIN_VARIABLE).is_some_and(|v| v == "x86-64"),
        variant_present: variant.is_file(),
        variant_current: matches!(
            (modified(&variant), modified(&exe)),
            (Some(v), Some(this)) if v >= this
        ),
    };
    match isa::choose(situation) {
        Choice::RunVariant => {}
        Choice::This(Keep::VariantOlder) => {
            tell!(
                "note: {} is older than this binary and is not used; tools/build-x86-64-v3.sh rebuilds it",
                variant.display()
            );
            return;
        }
        Choice::This(_) => return,
    }
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        let mut args = std::env::args_os();
        let mut command = std::process::Command::new(&variant);
        if let Some(arg0) = args.next() {
            command.arg0(arg0);
        }
        // `exec` returns only on failure.
        let err = command.args(args).exec();
        tell!(
            "warning: could not run {}: {err}; continuing with the {} build",
            variant.display(),
            isa::build_name()
        );
    }
}

fn run(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Check {
            scene,
            strict,
            output,
        } => check(&scene, strict, &output),
        Command::Crosscheck {
            scene,
            rays,
            seed,
            max_memory,
        } => {
            let need = memory::crosscheck_bytes(rays);
            let limit = max_memory.unwrap_or_else(memory::default_limit);
            memory::ensure_fits(format!("crosscheck --rays {rays}"), need, limit)?;
            crosscheck(&scene, rays, seed, limit.saturating_sub(need))
        }
        Command::Bench {
            scene,
            backend,
            rays,
            seed,
            threads,
            traversal,
            max_memory,
        } => {
            let need = memory::bench_bytes(rays);
            let limit = max_memory.unwrap_or_else(memory::default_limit);
            memory::ensure_fits(format!("bench --rays {rays}"), need, limit)?;
            bench(
                &scene,
                backend,
                traversal,
                rays,
                seed,
                threads,
                limit.saturating_sub(need),
            )
        }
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
    say!("{c}");
    if let Some(path) = diff {
        let rgb = compare::difference_image(&a, &b, 0.5);
        crate::film::output::write_png(path, a.width as u32, a.height as u32, &rgb)?;
    }
    let bad = max_mre.is_some_and(|m| c.block_mre > m)
        || ratio_tol.is_some_and(|t| (c.lum_ratio - 1.0).abs() > t);
    Ok(if bad { 1 } else { 0 })
}

/// Loads a scene, printing warnings; errors carry `FILE:LINE:COL`. Its
/// images may take `max_memory` bytes (`None`: the default limit).
fn load_scene(path: &Path, strict: bool, max_memory: Option<u64>) -> anyhow::Result<LoadedScene> {
    let loaded = scene::load(path, &LoadOptions { strict, max_memory })?;
    for w in &loaded.warnings {
        tell!("warning: {w}");
    }
    Ok(loaded)
}

fn check(path: &Path, strict: bool, output: &OutputArgs) -> anyhow::Result<i32> {
    let loaded = load_scene(path, strict, None)?;
    let cameras: Vec<&CameraDesc> = loaded.scene.cameras.iter().collect();
    plan_outputs(path, &cameras, output, strict)?;
    let _ = write!(std::io::stdout(), "{}", scene::summary(&loaded));
    Ok(0)
}

/// Where every camera's image goes, checked before anything is rendered:
/// refused names, missing or unwritable folders, and two cameras writing the
/// same file are errors; changed names are warnings (errors with `strict`).
fn plan_outputs(
    scene_path: &Path,
    cameras: &[&CameraDesc],
    output: &OutputArgs,
    strict: bool,
) -> anyhow::Result<Vec<OutputTarget>> {
    let policy = output.policy();
    let mut targets: Vec<OutputTarget> = Vec::with_capacity(cameras.len());
    for camera in cameras {
        let mut warnings = Vec::new();
        let target = output::plan_output(&camera.image_name, &policy, &mut warnings)
            .map_err(|e| anyhow::anyhow!("{}: Camera {}: {e}", scene_path.display(), camera.id))?;
        for w in warnings {
            anyhow::ensure!(
                !strict,
                "{}: Camera {}: {w}",
                scene_path.display(),
                camera.id
            );
            tell!(
                "warning: {}: Camera {}: {w}",
                scene_path.display(),
                camera.id
            );
        }
        for (other, earlier) in cameras.iter().zip(&targets) {
            if let Some(f) = target.files.iter().find(|f| earlier.files.contains(f)) {
                anyhow::bail!(
                    "{}: cameras {} and {} both write {}",
                    scene_path.display(),
                    other.id,
                    camera.id,
                    f.display()
                );
            }
        }
        targets.push(target);
    }
    Ok(targets)
}

fn crosscheck(path: &Path, rays: usize, seed: u64, limit: u64) -> anyhow::Result<i32> {
    let loaded = load_scene(path, false, Some(limit))?;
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
    let report = diagnostics::crosscheck::crosscheck(scene, &refs, brute.as_deref(), rays, seed);
    for agreement in &report.per_backend {
        tell!("{agreement}");
    }
    say!("{report}");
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
    limit: u64,
) -> anyhow::Result<i32> {
    let loaded = load_scene(path, false, Some(limit))?;
    let scene = &loaded.scene;
    let backends = match backend {
        Some(b) => vec![b],
        None if cfg!(feature = "embree") => vec![Backend::Embree, Backend::Bvh],
        None => vec![Backend::Bvh],
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    let ray_set = diagnostics::bench::BenchRays::new(scene, rays, seed);
    for b in backends {
        let start = std::time::Instant::now();
        let accel = build_accel(scene, Some(b), traversal)?;
        tell!("built {b} in {:.3} s", start.elapsed().as_secs_f64());
        let report = pool.install(|| diagnostics::bench::bench_rays(accel.as_ref(), &ray_set));
        say!("{report}");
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
    let request = job_request(args);
    let job = crate::job::cli::JobArgs::parse(&request)?;
    let mut loaded = load_scene(&args.scene, args.strict, args.max_memory)?;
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
    let accel = build_accel(&loaded.scene, args.backend, args.traversal)?;
    let culling = choose_culling(
        &loaded.scene,
        accel.as_ref(),
        args.camera.as_deref(),
        backface_choice(args),
    )?;
    loaded.scene.backface_culling = culling.cull;
    if let Some(note) = culling.note {
        tell!("note: {note}");
    }
    let scene = &loaded.scene;
    let wanted = job.camera_id(&request);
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
    std::fs::create_dir_all(args.output.out_dir()).map_err(|e| {
        anyhow::anyhow!(
            "cannot create output folder {}: {e}",
            args.output.out_dir().display()
        )
    })?;
    let targets = plan_outputs(&args.scene, &cameras, &args.output, args.strict)?;
    let limit = args.max_memory.unwrap_or_else(memory::default_limit);
    let threads = args
        .threads
        .filter(|&n| n > 0)
        .unwrap_or_else(rayon::current_num_threads);
    for camera in &cameras {
        let spp = args.spp.unwrap_or(camera.samples).max(1);
        // The film and sample batches, and the SIMD kernel's object table.
        let need = memory::render_bytes(camera.width, camera.height, spp, threads)
            .saturating_add(crate::integrator::wave::FastScene::bytes_bound(scene));
        let what = format!(
            "Camera {} ({}×{}, {spp} spp)",
            camera.id, camera.width, camera.height
        );
        memory::ensure_fits(what, need, limit)
            .map_err(|e| anyhow::anyhow!("{}: {e}", args.scene.display()))?;
    }
    let lights = render::scene_lights(scene);
    let ctx = RenderContext::new(scene, accel.as_ref(), &lights);
    let interrupt = crate::job::signals::Interrupt::install()?;
    let options_text = render_options_text(args, ctx.accel.name(), scene.backface_culling);
    for (camera, target) in cameras.into_iter().zip(&targets) {
        let integrator = integrator::for_camera(
            args.integrator.unwrap_or_default(),
            camera,
            scene.max_recursion_depth,
            &path_overrides(args),
        )?;
        let code = job.render_camera(
            &request,
            &ctx,
            (camera, target),
            integrator.as_ref(),
            &options_text,
            &interrupt,
        )?;
        if code != 0 {
            return Ok(code);
        }
    }
    Ok(0)
}

/// `--cull-backfaces` / `--no-cull-backfaces`, or neither (the probe decides).
fn backface_choice(args: &RenderArgs) -> BackfaceChoice {
    if args.cull_backfaces {
        BackfaceChoice::Cull
    } else if args.no_cull_backfaces {
        BackfaceChoice::Keep
    } else {
        BackfaceChoice::Auto
    }
}

/// The options that change the image, as text for the render state (a resume
/// or merge refuses parts whose text differs). `cull_backfaces` is the choice
/// in force (flag or probe).
fn render_options_text(args: &RenderArgs, backend: &str, cull_backfaces: bool) -> String {
    format!(
        "backend={backend} traversal={:?} cull_backfaces={} scale={:?} integrator={:?} \
         max_depth={:?} nee={:?} rr={:?} sampling={:?} rr_rule={:?}",
        args.traversal,
        cull_backfaces,
        args.scale.map(f32::to_bits),
        args.integrator,
        args.max_depth,
        path_overrides(args).nee,
        path_overrides(args).rr,
        args.sampling,
        args.rr_rule,
    )
}

/// The job side of the render flags.
fn job_request(args: &RenderArgs) -> crate::job::cli::JobRequest {
    crate::job::cli::JobRequest {
        scene: args.scene.clone(),
        camera: args.camera.clone(),
        seed: args.seed,
        threads: args.threads,
        spp: args.spp,
        time: args.time.clone(),
        checkpoint: args.checkpoint.clone(),
        resume: args.resume.clone(),
        shard: args.shard.clone(),
        keep_state: args.keep_state,
    }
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
        sampling: args.sampling,
        roulette: args.rr_rule,
    }
}
