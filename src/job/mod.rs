//! Render jobs: progressive passes under a time budget, checkpoints,
//! interruption and resume, shards, and the exact merge of parts.
//!
//! A job renders a range of sample indices `[a, b)` of every pixel (see
//! [`crate::render`]: sample `i` is a pure function of the seed, the pixel and
//! `i`) into a fixed-point [`crate::film::Film`], whose sums add exactly. So a
//! render split into passes, shards or interrupted-and-resumed runs adds up to
//! the same bits as one uninterrupted run.
//!
//! - [`state`]: the render state (sums, sample ranges, what must match to go on) and its sidecar file.
//! - [`hash`]: the hash of a scene file and the assets it names.
//! - [`ranges`]: sample-index ranges, shards `K/N`.
//! - [`passes`]: the pass planner (growing passes, time budget, checkpoint interval).
//! - [`signals`]: SIGINT/SIGTERM → a stop flag; a second signal exits at once.
//! - [`run`]: one run: passes until done, out of time or stopped, with checkpoints.
//! - [`merge`]: combining parts, with its refusals.

pub mod cli;
pub mod exr;
pub mod hash;
pub mod merge;
pub mod passes;
pub mod ranges;
pub mod run;
pub mod signals;
pub mod state;

/// Parses a duration: `90s`, `2m`, `1.5h`, `500ms` or a bare number of seconds.
pub fn parse_duration(text: &str) -> Result<std::time::Duration, String> {
    let t = text.trim();
    let (number, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 60.0)
    } else if let Some(n) = t.strip_suffix('h') {
        (n, 3600.0)
    } else {
        (t, 1.0)
    };
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a duration (e.g. 90s, 2m, 1h)"))?;
    let seconds = value * scale;
    if !seconds.is_finite() || seconds <= 0.0 || seconds > 1e9 {
        return Err(format!("`{text}`: a duration must be positive and finite"));
    }
    Ok(std::time::Duration::from_secs_f64(seconds))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn durations_parse_with_units_and_refuse_nonsense() {
        assert_eq!(parse_duration("90s"), Ok(Duration::from_secs(90)));
        assert_eq!(parse_duration("2m"), Ok(Duration::from_secs(120)));
        assert_eq!(parse_duration("1.5h"), Ok(Duration::from_secs(5400)));
        assert_eq!(parse_duration("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("3"), Ok(Duration::from_secs(3)));
        for bad in ["", "s", "-1s", "0", "abc", "nan", "1e99h"] {
            assert!(parse_duration(bad).is_err(), "{bad}");
        }
    }
}
