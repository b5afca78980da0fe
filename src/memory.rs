//! Memory a command will need, estimated before anything large is allocated,
//! and the limit it must stay under (`--max-memory`, by default a share of the
//! machine's memory). The figures are upper estimates in bytes of the big
//! buffers (film, sample batches, ray sets), not of every small allocation.

use crate::accel::Hit;
use crate::geometry::Ray;
use std::mem::size_of;

/// Share of the machine's memory a command may use by default.
pub const DEFAULT_SHARE: f64 = 0.75;

/// Limit used when the machine's memory cannot be read (no `/proc/meminfo`).
pub const FALLBACK_LIMIT: u64 = 4 << 30;

/// Bytes per pixel of a rendered image: the film's exact fixed-point sums
/// (`film::PixelSums`, 64 bytes), the tiles collected before merging (64),
/// the render state's serialised copy (64), the resolved radiance (12), the
/// 8-bit copy and the encoders' buffers (~20), rounded up.
pub const BYTES_PER_PIXEL: u64 = 256;

/// Bytes per sample of one pixel that a render thread keeps in flight: film,
/// lens and time samples, the ray, its random stream and its radiance.
pub const BYTES_PER_PIXEL_SAMPLE: u64 = 100;

/// Camera samples a render thread gathers before tracing them, at least
/// (whole pixels, so a batch holds up to this many plus a pixel's samples).
pub const BATCH_SAMPLES: u64 = 256;

/// A command that would need more memory than allowed.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("{what} needs about {} but the memory limit is {} (--max-memory)", format_bytes(*.need), format_bytes(*.limit))]
pub struct MemoryError {
    pub what: String,
    pub need: u64,
    pub limit: u64,
}

/// Bytes to render a `width × height` image with `spp` samples per pixel on
/// `threads` threads (saturating, never overflowing).
pub fn render_bytes(width: u32, height: u32, spp: u32, threads: usize) -> u64 {
    let pixels = width as u64 * height as u64;
    let per_thread = (spp as u64)
        .saturating_add(BATCH_SAMPLES)
        .saturating_mul(BYTES_PER_PIXEL_SAMPLE);
    pixels
        .saturating_mul(BYTES_PER_PIXEL)
        .saturating_add(per_thread.saturating_mul(threads.max(1) as u64))
}

/// Bytes for `crosscheck` with `rays` rays: the rays and a hit per ray for the
/// reference and for each of up to two other backends.
pub fn crosscheck_bytes(rays: usize) -> u64 {
    (rays as u64).saturating_mul((size_of::<Ray>() + 3 * size_of::<Option<Hit>>()) as u64)
}

/// Bytes for `bench` with `rays` rays: incoherent and camera ray sets, and
/// the hits or occlusion flags of one pass.
pub fn bench_bytes(rays: usize) -> u64 {
    (rays as u64).saturating_mul((2 * size_of::<Ray>() + 2 * size_of::<Option<Hit>>()) as u64)
}

/// Refuses `need` bytes over `limit`.
pub fn ensure_fits(what: impl Into<String>, need: u64, limit: u64) -> Result<(), MemoryError> {
    if need > limit {
        return Err(MemoryError {
            what: what.into(),
            need,
            limit,
        });
    }
    Ok(())
}

/// The default limit: [`DEFAULT_SHARE`] of the machine's memory, or
/// [`FALLBACK_LIMIT`] where that is unknown.
pub fn default_limit() -> u64 {
    machine_memory().map_or(FALLBACK_LIMIT, |total| {
        (total as f64 * DEFAULT_SHARE) as u64
    })
}

/// Total memory from `/proc/meminfo` (`MemTotal`), in bytes.
pub fn machine_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    mem_total(&info)
}

fn mem_total(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Parses a size: bytes, or a number with `K`, `M`, `G` or `T` (powers of
/// 1024, optionally followed by `B` or `iB`), e.g. `512M`, `1.5G`.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let upper = t.to_ascii_uppercase();
    let digits = upper.trim_end_matches("IB").trim_end_matches('B');
    let (number, unit) = match digits.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => (&digits[..i], c),
        _ => (digits, ' '),
    };
    let shift = match unit {
        ' ' => 0,
        'K' => 10,
        'M' => 20,
        'G' => 30,
        'T' => 40,
        _ => return Err(format!("{s:?}: unknown size unit (use K, M, G or T)")),
    };
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a size (e.g. 8G, 512M, 1000000)"))?;
    let bytes = value * (1u64 << shift) as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("{s:?}: a size must be at least 1 byte"));
    }
    Ok(bytes as u64)
}

/// `12.9 GiB`, `512.0 MiB`, `100 B`.
pub fn format_bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} B");
    }
    let mut v = n as f64 / 1024.0;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    format!("{v:.1} {}", UNITS[unit])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_32k_square_image_is_over_a_16_gib_limit_and_a_course_image_is_not() {
        let huge = render_bytes(32768, 32768, 1, 2);
        assert!(huge > 60 << 30, "{}", format_bytes(huge));
        let e = ensure_fits("render 32768×32768", huge, 16 << 30).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("256.0 GiB") && msg.contains("16.0 GiB"),
            "{msg}"
        );
        assert!(ensure_fits("course", render_bytes(1920, 1080, 100, 2), 1 << 30).is_ok());
        assert_eq!(
            render_bytes(u32::MAX, u32::MAX, u32::MAX, usize::MAX),
            u64::MAX
        );
    }

    #[test]
    fn ray_sets_grow_with_the_ray_count() {
        assert!(crosscheck_bytes(100_000_000) > 3 << 30);
        assert!(bench_bytes(100_000_000_000) > 1 << 40);
        assert!(crosscheck_bytes(100_000) < 100 << 20);
    }

    #[test]
    fn sizes_parse_with_units_and_refuse_nonsense() {
        assert_eq!(parse_size("1000"), Ok(1000));
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_size("2g"), Ok(2 << 30));
        for bad in ["", "0", "-1G", "nan", "inf", "3X", "G"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
        assert_eq!(
            mem_total("MemFree: 1 kB\nMemTotal:  2048 kB\n"),
            Some(2 << 20)
        );
        assert_eq!(mem_total("nothing"), None);
    }
}
