//! The job side of `ember render` (`--time`, `--checkpoint`, `--resume`,
//! `--shard`) and `ember merge`.

use super::hash::scene_hash;
use super::merge;
use super::passes::Limits;
use super::ranges::{RangeSet, Shard};
use super::run::{Control, RunOutcome, run};
use super::signals::Interrupt;
use super::state::{JobMeta, RenderState, filter_text, sidecar_path};
use crate::camera::{Camera, CameraDesc};
use crate::film::output::{ImageExtras, OutputTarget};
use crate::film::{self, Film, Filter, Tonemap};
use crate::integrator::{Integrator, RenderContext};
use crate::render::{self, RenderedImage, SampleJob};
use anyhow::{Context, bail};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// What `ember render` asks of a job: its flags as plain data (the CLI fills
/// it; this module never sees the command line's types).
#[derive(Clone, Debug, Default)]
pub struct JobRequest {
    /// The scene file (hashed into the render state).
    pub scene: PathBuf,
    /// `--camera`.
    pub camera: Option<String>,
    pub seed: u64,
    pub threads: Option<usize>,
    /// `--spp`: the sample count to reach.
    pub spp: Option<u32>,
    /// `--time`, `--checkpoint`: durations as typed (`90s`, `2m`).
    pub time: Option<String>,
    pub checkpoint: Option<String>,
    /// `--resume`: the image whose render state to continue.
    pub resume: Option<PathBuf>,
    /// `--shard K/N`.
    pub shard: Option<String>,
    /// `--keep-state`.
    pub keep_state: bool,
}

/// The parsed job flags of `ember render`.
#[derive(Debug)]
pub struct JobArgs {
    limits: Limits,
    shard: Option<Shard>,
    resume: Option<(PathBuf, RenderState)>,
    /// Write the render state beside every image (else only beside partial ones).
    keep_state: bool,
    /// The scene's hash with its assets, taken once for all cameras (reading
    /// every asset again per camera would repeat the largest I/O of a render).
    scene_hash: std::cell::OnceCell<u64>,
}

impl JobArgs {
    /// Parses the flags and reads the state to resume (before the scene is
    /// loaded, so that a bad file fails fast and nothing is written).
    pub fn parse(args: &JobRequest) -> anyhow::Result<Self> {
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
        let keep_state = args.keep_state
            || limits.budget.is_some()
            || limits.checkpoint.is_some()
            || shard.is_some()
            || resume.is_some();
        Ok(JobArgs {
            limits,
            shard,
            resume,
            keep_state,
            scene_hash: std::cell::OnceCell::new(),
        })
    }

    /// The camera to render: `--camera`, else the resumed state's camera, else all (`None`).
    pub fn camera_id(&self, args: &JobRequest) -> Option<String> {
        args.camera
            .clone()
            .or_else(|| self.resume.as_ref().map(|(_, s)| s.meta.camera.clone()))
    }

    /// Renders `camera` as a job into `target` (planned before rendering); returns the
    /// exit code (0, or 130/143 when interrupted).
    pub fn render_camera(
        &self,
        args: &JobRequest,
        ctx: &RenderContext<'_>,
        (camera, target): (&CameraDesc, &OutputTarget),
        integrator: &dyn Integrator,
        options: &str,
        interrupt: &Interrupt,
    ) -> anyhow::Result<i32> {
        let cam = Camera::new(camera)?;
        let hash = match self.scene_hash.get() {
            Some(&h) => h,
            None => {
                let h = scene_hash(&args.scene)
                    .with_context(|| format!("{}: cannot hash the scene", args.scene.display()))?;
                *self.scene_hash.get_or_init(|| h)
            }
        };
        let meta = JobMeta {
            version: env!("CARGO_PKG_VERSION").into(),
            scene_hash: format!("{hash:016x}"),
            camera: camera.id.clone(),
            image: target.name.clone(),
            seed: args.seed,
            width: cam.width,
            height: cam.height,
            filter: filter_text(Filter::Box),
            options: options.into(),
        };
        let (mut state, samples) = self.start_state(args, camera, meta)?;
        let image_path = target.dir.join(&target.name);
        let pool = render::thread_pool(args.threads)?;
        let job = SampleJob {
            ctx,
            cam: &cam,
            integrator,
            seed: args.seed,
        };
        let warned = AtomicBool::new(false);
        let mut checkpoint = |s: &RenderState| {
            if let Err(e) = write_outputs(&target.dir, s, camera.tonemap.as_ref(), self.keep_state)
                && !warned.swap(true, Ordering::Relaxed)
            {
                tell!(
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
        let written = write_outputs(
            &target.dir,
            &state,
            camera.tonemap.as_ref(),
            self.keep_state,
        )?;
        let image = summary_image(&state, &outcome, ctx.accel, camera.tonemap);
        say!("{}", image.summary());
        if let Some(w) = image.back_face_warning() {
            tell!("warning: {w}");
        }
        for path in written {
            say!("wrote {}", path.display());
        }
        if outcome.interrupted {
            tell!(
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
        args: &JobRequest,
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
                tell!(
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

/// Writes `state`'s image (EXR and PNG, or whatever its name says) into
/// `out_dir`, with the state's sidecar beside it when `keep_state` or the
/// render is partial, as one all-or-nothing set
/// ([`film::output::write_image_with`]): the sidecar is renamed first, so an
/// image is never newer than its state. Without a state, a stale sidecar of an
/// earlier render of the same name is removed, so it can never be resumed
/// against the wrong image.
pub fn write_outputs(
    out_dir: &Path,
    state: &RenderState,
    tonemap: Option<&Tonemap>,
    keep_state: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    let sidecar = sidecar_path(&out_dir.join(&state.meta.image));
    let with_state = keep_state || state.partial;
    let bytes = if with_state {
        state.to_bytes()
    } else {
        Vec::new()
    };
    let pixels = state.film.resolve();
    let note = format!(
        "partial={} samples={} state={} version={}",
        state.partial as u8,
        state.done,
        sidecar.file_name().unwrap_or_default().to_string_lossy(),
        state.meta.version
    );
    let extras = ImageExtras {
        exr_note: with_state.then_some(note.as_str()),
        companions: if with_state {
            vec![(sidecar.clone(), bytes.as_slice())]
        } else {
            Vec::new()
        },
    };
    let written = film::output::write_image_with(
        out_dir,
        &state.meta.image,
        state.meta.width,
        state.meta.height,
        &pixels,
        tonemap,
        &extras,
    )?;
    if !with_state && sidecar.is_file() {
        std::fs::remove_file(&sidecar).with_context(|| {
            format!("cannot remove the stale render state {}", sidecar.display())
        })?;
    }
    Ok(written)
}

/// The `rendered …` line's image for a finished run.
fn summary_image(
    state: &RenderState,
    outcome: &RunOutcome,
    accel: &dyn crate::accel::Accel,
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
        backend: accel.name(),
        packets: accel.packets(),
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
    let written = write_outputs(dir, &merged, tonemap.as_ref(), true)?;
    say!(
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
        say!("wrote {}", path.display());
    }
    Ok(0)
}
