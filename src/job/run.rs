//! One run of a render job: passes over a sample range until it is done, the
//! time budget is spent or a signal stops it, with checkpoints between passes.

use super::passes::{Limits, Progress, next_pass};
use super::signals::Interrupt;
use super::state::RenderState;
use crate::integrator::RenderStats;
use crate::render::{SampleJob, TILE_SIZE, progress_bar};
use std::time::{Duration, Instant};

/// How a run ended.
#[derive(Clone, Debug, Default)]
pub struct RunOutcome {
    /// Passes completed.
    pub passes: u32,
    /// Wall-clock seconds of the run (passes and checkpoints).
    pub seconds: f64,
    /// Counters of the completed passes.
    pub stats: RenderStats,
    /// True when a signal stopped it (the pass in flight is dropped whole).
    pub interrupted: bool,
}

/// What steers a run besides its samples.
#[derive(Clone, Copy, Debug)]
pub struct Control<'a> {
    pub limits: Limits,
    pub interrupt: &'a Interrupt,
    /// Draw a progress bar (only ever on a terminal).
    pub show_progress: bool,
}

/// Renders sample indices `samples` of every pixel into `state`, pass by
/// pass ([`next_pass`]). After a pass, when `limits.checkpoint` has passed since
/// the last one, `checkpoint` is called with the state so far. Only whole passes
/// enter the state, so it always holds exactly the ranges in `state.done`.
pub fn run(
    job: &SampleJob<'_>,
    pool: &rayon::ThreadPool,
    state: &mut RenderState,
    samples: std::ops::Range<u32>,
    control: &Control<'_>,
    checkpoint: &mut dyn FnMut(&RenderState),
) -> RunOutcome {
    let Control {
        limits,
        interrupt,
        show_progress,
    } = *control;
    let limits = &limits;
    let start = Instant::now();
    let tiles = state.film.tiles(TILE_SIZE).len() as u64;
    let (first, end) = (samples.start, samples.end);
    let bounded = end < u32::MAX;
    let len = if bounded {
        (end - first) as u64 * tiles
    } else {
        limits.budget.map_or(1, |b| b.as_millis() as u64)
    };
    let bar = progress_bar(
        show_progress,
        len,
        "{msg} [{bar:32}] {percent}%, {elapsed} elapsed, ETA {eta}",
    );
    let mut outcome = RunOutcome::default();
    let mut progress = Progress {
        at: first,
        ..Progress::default()
    };
    let mut last_checkpoint = Instant::now();
    while let Some(range) = next_pass(&progress, end, limits) {
        if interrupt.stopped() {
            outcome.interrupted = true;
            break;
        }
        bar.set_message(format!(
            "{} pass {} ({} spp so far)",
            state.meta.image,
            outcome.passes + 1,
            state.done.count()
        ));
        let n = (range.end - range.start) as u64;
        let pass_start = Instant::now();
        let on_tile = || {
            if bounded {
                bar.inc(n);
            } else {
                bar.set_position(start.elapsed().as_millis() as u64);
            }
        };
        let Some(stats) = job.render(
            range.clone(),
            &mut state.film,
            pool,
            interrupt.flag(),
            &on_tile,
        ) else {
            outcome.interrupted = true;
            break;
        };
        progress.pass_seconds += pass_start.elapsed().as_secs_f64();
        progress.at = range.end;
        progress.taken += range.end - range.start;
        progress.elapsed = start.elapsed().as_secs_f64();
        state.done.insert(range);
        state.nonfinite_samples += stats.nonfinite_samples;
        outcome.stats += stats;
        outcome.passes += 1;
        let due = limits.checkpoint.is_some_and(|every| {
            last_checkpoint.elapsed() >= every.saturating_sub(Duration::from_millis(1))
        });
        if due && progress.at < end {
            checkpoint(state);
            last_checkpoint = Instant::now();
            progress.elapsed = start.elapsed().as_secs_f64();
        }
    }
    bar.finish_and_clear();
    state.partial = outcome.interrupted;
    if !bounded || state.target == u32::MAX {
        state.target = state.done.end();
    }
    outcome.seconds = start.elapsed().as_secs_f64();
    outcome
}
