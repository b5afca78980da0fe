//! The pass planner: how many samples per pixel the next pass takes.
//!
//! Passes grow geometrically (1, 1, 2, 4, … samples per pixel: each pass as
//! many as all before it in this run), so the overhead per pass stays small
//! while the first images come fast. A pass never goes past the run's last
//! sample index, never overruns the time budget (predicted from the seconds
//! per sample of the passes so far) and never takes longer than the checkpoint
//! interval, so checkpoints come on time.

use std::ops::Range;
use std::time::Duration;

/// What limits a run besides its sample range.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limits {
    /// Stop before a pass that would end after this much time since the run started.
    pub budget: Option<Duration>,
    /// Write the image at least this often (passes are cut to fit).
    pub checkpoint: Option<Duration>,
}

/// Progress of a run so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Progress {
    /// Next sample index to take.
    pub at: u32,
    /// Samples per pixel this run has taken.
    pub taken: u32,
    /// Seconds spent in the passes of this run.
    pub pass_seconds: f64,
    /// Seconds since the run started (passes plus checkpoints and the rest).
    pub elapsed: f64,
}

/// The next pass's sample range, or `None` when the run is over: `end` reached,
/// or the next single sample would overrun the budget.
pub fn next_pass(progress: &Progress, end: u32, limits: &Limits) -> Option<Range<u32>> {
    if progress.at >= end {
        return None;
    }
    let mut size = progress.taken.max(1).min(end - progress.at);
    if progress.taken > 0 {
        let per_sample = progress.pass_seconds / progress.taken as f64;
        let fit = |seconds: f64| {
            if per_sample > 0.0 {
                (seconds / per_sample).floor().min(u32::MAX as f64) as u32
            } else {
                u32::MAX
            }
        };
        if let Some(budget) = limits.budget {
            let left = budget.as_secs_f64() - progress.elapsed;
            let n = if left > 0.0 { fit(left) } else { 0 };
            if n == 0 {
                return None;
            }
            size = size.min(n);
        }
        if let Some(every) = limits.checkpoint {
            size = size.min(fit(every.as_secs_f64()).max(1));
        }
    }
    Some(progress.at..progress.at + size)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sizes(end: u32, per_sample: f64, limits: Limits) -> Vec<u32> {
        let mut p = Progress::default();
        let mut out = Vec::new();
        while let Some(r) = next_pass(&p, end, &limits) {
            let n = r.end - r.start;
            out.push(n);
            p.at = r.end;
            p.taken += n;
            p.pass_seconds += n as f64 * per_sample;
            p.elapsed = p.pass_seconds;
        }
        out
    }

    #[test]
    fn passes_double_and_stop_at_the_end() {
        assert_eq!(sizes(16, 1.0, Limits::default()), [1, 1, 2, 4, 8]);
        assert_eq!(sizes(10, 1.0, Limits::default()), [1, 1, 2, 4, 2]);
        assert_eq!(sizes(1, 1.0, Limits::default()), [1]);
        assert!(sizes(0, 1.0, Limits::default()).is_empty());
    }

    #[test]
    fn budget_stops_on_a_whole_pass_and_checkpoints_cut_passes() {
        let budget = Limits {
            budget: Some(Duration::from_secs(10)),
            checkpoint: None,
        };
        // 1 s a sample: 1+1+2+4 = 8 s, then 2 more fit, then none.
        assert_eq!(sizes(u32::MAX, 1.0, budget), [1, 1, 2, 4, 2]);
        // The spp bound comes first.
        assert_eq!(sizes(3, 1.0, budget), [1, 1, 1]);
        let every = Limits {
            budget: None,
            checkpoint: Some(Duration::from_secs(3)),
        };
        assert_eq!(sizes(12, 1.0, every), [1, 1, 2, 3, 3, 2]);
    }
}
