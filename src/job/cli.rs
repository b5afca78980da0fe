//! The job side of `ember render` (`--time`, `--checkpoint`, `--resume`,
//! `--shard`) and `ember merge`.

use super::hash::scene_hash;
use super::merge;
use super::passes::Limits;
use super::ranges::{RangeSet, Shard};
use super::run::{Control, RunOutcome, run};
use super::signals::Interrupt;
use super::state::{JobMeta, RenderState, filter_text};
use crate::camera::{Camera, CameraDesc};
use crate::cli::RenderArgs;
use crate::film::{Film, Filter, Tonemap};
use crate::integrator::{Integrator, RenderContext};
use crate::render::{self, RenderedImage, SampleJob};
use anyhow::{Context, bail};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The parsed job flags of `ember render`.
#[derive(Debug)]
pub struct JobArgs {
    limits: Limits,
    shard: Option<Shard>,
    resume: Option<(PathBuf, RenderState)>,
}

impl JobArgs {
    /// Parses the flags and reads the state to resume (before the scene is
    /// loaded, so that a bad file fails fast and nothing is written).
    pub fn parse(args: &RenderArgs) -> anyhow::Result<Self> {
        let duration = |flag: &str, v: &Option<String>| {
            v.as_deref()
                .map(super::parse_duration)
                .transpose()
                .map_err(|e| anyhow::anyhow!("{flag}: {e}"))
        };
        let limits = Limits {
            budget: duration("--time", &args.time)?,
            checkpoint: duration("--checkpoint", &args.checkpoint)?,
        };
        let shard = args
            .shard
            .as_deref()
            .map(Shard::parse)
            .transpose()
            .map_err(anyhow::Error::msg)?;
        let resume = match &args.resume {
            Some(p) => {
                if shard.is_some() {
                    bail!("--resume continues the sample range in its state: drop --shard");
                }
                Some((p.clone(), RenderState::read_for_image(p)?))
            }
            None => None,
        };
        Ok(JobArgs {
            limits,
            shard,
            resume,
        })
    }

    /// The camera to render: `--camera`, else the resumed state's camera, else all (`None`).
    pub fn camera_id(&self, args: &RenderArgs) -> Option<String> {
        args.camera
            .clone()
            .or_else(|| self.resume.as_ref().map(|(_, s)| s.meta.camera.clone()))
    }

    /// Renders `camera` as a job; returns the exit code (0, or 130/143 when interrupted).
    pub fn render_camera(
        &self,
        args: &RenderArgs,
        ctx: &RenderContext<'_>,
        camera: &CameraDesc,
        integrator: &dyn Integrator,
        options: &str,
        interrupt: &Interrupt,
    ) -> anyhow::Result<i32> {
        let cam = Camera::new(camera)?;
        let hash = scene_hash(&args.scene)
            .with_context(|| format!("{}: cannot hash the scene", args.scene.display()))?;
        let meta = JobMeta {
            version: env!("CARGO_PKG_VERSION").into(),
            scene_hash: format!("{hash:016x}"),
            camera: camera.id.clone(),
            image: camera.image_name.clone(),
            seed: args.seed,
            width: cam.width,
            height: cam.height,
            filter: filter_text(Filter::Box),
            options: options.into(),
        };
        let (mut state, samples) = self.start_state(args, camera, meta)?;
        let image_path = args.out.join(&camera.image_name);
        let pool = render::thread_pool(args.threads)?;
        let job = SampleJob {
            ctx,
            cam: &cam,
            integrator,
            seed: args.seed,
        };
        let warned = AtomicBool::new(false);
        let mut checkpoint = |s: &RenderState| {
            if let Err(e) = write_outputs(&args.out, s, camera.tonemap.as_ref())
                && !warned.swap(true, Ordering::Relaxed)
            {
                eprintln!(
                    "warning: checkpoint not written ({e:#}); rendering on, the last good file stays"
                );
            }
        };
        let outcome = run(
            &job,
            &pool,
            &mut state,
            samples,
            &Control {
                limits: self.limits,
                interrupt,
                show_progress: true,
            },
            &mut checkpoint,
        );
        let written = write_outputs(&args.out, &state, camera.tonemap.as_ref())?;
        let image = summary_image(&state, &outcome, ctx.accel.name(), camera.tonemap);
        println!("{}", image.summary());
        if let Some(w) = image.back_face_warning() {
            eprintln!("warning: {w}");
        }
        for path in written {
            println!("wrote {}", path.display());
        }
        if outcome.interrupted {
            eprintln!(
                "interrupted: {} holds the partial render (samples {}); continue with --resume {}",
                image_path.display(),
                state.done,
                image_path.display()
            );
            return Ok(interrupt.exit_code().unwrap_or(130));
        }
        Ok(0)
    }

    /// The state to start from and the sample index to render up to.
    fn start_state(
        &self,
        args: &RenderArgs,
        camera: &CameraDesc,
        meta: JobMeta,
    ) -> anyhow::Result<(RenderState, Range<u32>)> {
        let spp = args.spp.unwrap_or(camera.samples).max(1);
        if let Some((path, state)) = &self.resume {
            let differences = state.meta.differences(&meta);
            if !differences.is_empty() {
                bail!(
                    "{}: cannot resume, the render differs: {} (state vs this command)",
                    path.display(),
                    differences.join("; ")
                );
            }
            let end = match (args.spp, self.limits.budget) {
                (Some(n), _) => n,
                (None, Some(_)) => u32::MAX,
                (None, None) => state.target.max(state.done.end()),
            };
            let mut state = state.clone();
            state.target = end;
            let at = state.done.end();
            if end <= at {
                eprintln!(
                    "{}: already holds samples {}; nothing to add up to {end}",
                    path.display(),
                    state.done
                );
            }
            return Ok((state, at..end.max(at)));
        }
        let range = match self.shard {
            Some(shard) => shard.range(spp),
            None if args.spp.is_none() && self.limits.budget.is_some() => 0..u32::MAX,
            None => 0..spp,
        };
        let state = RenderState {
            film: Film::new(meta.width, meta.height, Filter::Box),
            meta,
            done: RangeSet::new(),
            target: range.end,
            partial: false,
            nonfinite_samples: 0,
            tonemap: camera.tonemap,
        };
        Ok((state, range))
    }
}

/// Writes the sidecar of `state` and then its image (EXR and PNG, or whatever
/// its name says) into `out_dir`, each atomically. The state goes first: when
/// it cannot be written, the image is left as it was too.
pub fn write_outputs(
    out_dir: &Path,
    state: &RenderState,
    tonemap: Option<&Tonemap>,
) -> anyhow::Result<Vec<PathBuf>> {
    let sidecar = state.write_for_image(&out_dir.join(&state.meta.image))?;
    let pixels = state.film.resolve();
    let note = format!(
        "partial={} samples={} state={} version={}",
        state.partial as u8,
        state.done,
        sidecar.file_name().unwrap_or_default().to_string_lossy(),
        state.meta.version
    );
    let mut written = super::exr::write_image_with_note(
        out_dir,
        &state.meta.image,
        state.meta.width,
        state.meta.height,
        &pixels,
        tonemap,
        &note,
    )?;
    written.push(sidecar);
    Ok(written)
}

/// The `rendered …` line's image for a finished run.
fn summary_image(
    state: &RenderState,
    outcome: &RunOutcome,
    backend: &'static str,
    tonemap: Option<Tonemap>,
) -> RenderedImage {
    RenderedImage {
        name: state.meta.image.clone(),
        width: state.meta.width,
        height: state.meta.height,
        pixels: Vec::new(),
        spp: state.done.count().min(u32::MAX as u64) as u32,
        passes: outcome.passes,
        partial: outcome.interrupted,
        seconds: outcome.seconds,
        stats: outcome.stats,
        backend,
        tonemap,
    }
}

/// `ember merge PARTS… -o OUT [--allow-partial]`.
pub fn merge(parts: &[PathBuf], out: &Path, allow_partial: bool) -> anyhow::Result<i32> {
    let start = std::time::Instant::now();
    let states = parts
        .iter()
        .map(|p| RenderState::read_for_image(p))
        .collect::<Result<Vec<_>, _>>()?;
    let names: Vec<String> = parts.iter().map(|p| p.display().to_string()).collect();
    let mut merged = merge::merge_owned(states, &names, allow_partial)?;
    let name = out
        .file_name()
        .ok_or_else(|| anyhow::anyhow!("{}: not a file name", out.display()))?;
    merged.meta.image = name.to_string_lossy().into_owned();
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let tonemap = merged.tonemap;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    let written = write_outputs(dir, &merged, tonemap.as_ref())?;
    println!(
        "merged {} parts into {} {}x{} samples={}{} seconds={:.3}",
        parts.len(),
        merged.meta.image,
        merged.meta.width,
        merged.meta.height,
        merged.done,
        if merged.partial { " partial" } else { "" },
        start.elapsed().as_secs_f64()
    );
    for path in written {
        println!("wrote {}", path.display());
    }
    Ok(0)
}
