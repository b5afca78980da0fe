//! Combining render states (shards, or runs over other sample ranges) into one.

use super::state::RenderState;

/// Why parts cannot be merged; each names the part by its position and name.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("nothing to merge")]
    Empty,
    #[error("{part} is from a different render than {first}: {}", differences.join("; "))]
    Mismatch {
        part: String,
        first: String,
        differences: Vec<String>,
    },
    #[error("{part} overlaps the parts before it: samples {start}..{end} are in both")]
    Overlap { part: String, start: u32, end: u32 },
    #[error("the parts leave samples {} of every pixel missing (add the missing parts, or pass --allow-partial)", gaps.join(", "))]
    Gaps { gaps: Vec<String> },
}

/// Adds `parts` (named by `names`, for messages) into one state. Refuses parts
/// of another render (scene, options, version, …), overlapping sample ranges,
/// and gaps in `0..end` unless `allow_partial`. The sums are integers, so the
/// result is the same bits in any order of the parts.
pub fn merge(
    parts: &[RenderState],
    names: &[String],
    allow_partial: bool,
) -> Result<RenderState, MergeError> {
    merge_owned(parts.to_vec(), names, allow_partial)
}

/// [`merge`], consuming the parts (no copy of the first part's sums).
pub fn merge_owned(
    parts: Vec<RenderState>,
    names: &[String],
    allow_partial: bool,
) -> Result<RenderState, MergeError> {
    let name = |i: usize| names.get(i).cloned().unwrap_or_else(|| format!("part {i}"));
    let mut parts = parts.into_iter();
    let mut out = parts.next().ok_or(MergeError::Empty)?;
    for (i, part) in parts.enumerate().map(|(i, p)| (i + 1, p)) {
        let differences = out.meta.differences(&part.meta);
        if !differences.is_empty() {
            return Err(MergeError::Mismatch {
                part: name(i),
                first: name(0),
                differences,
            });
        }
        if let Some(r) = out.done.overlap(&part.done) {
            return Err(MergeError::Overlap {
                part: name(i),
                start: r.start,
                end: r.end,
            });
        }
        out.film.add(&part.film).map_err(|e| MergeError::Mismatch {
            part: name(i),
            first: name(0),
            differences: vec![e.to_string()],
        })?;
        for r in part.done.ranges() {
            out.done.insert(r.clone());
        }
        out.nonfinite_samples += part.nonfinite_samples;
    }
    let gaps = out.done.gaps();
    if !gaps.is_empty() && !allow_partial {
        return Err(MergeError::Gaps {
            gaps: gaps
                .iter()
                .map(|g| format!("{}..{}", g.start, g.end))
                .collect(),
        });
    }
    out.target = out.done.end();
    out.partial = !gaps.is_empty();
    Ok(out)
}
