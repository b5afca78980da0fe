//! The render state: per-pixel fixed-point sums, the sample ranges done, and
//! everything that must match for a render to be continued or merged.
//!
//! It lives in a sidecar file beside the image, `IMAGE.ember` (`out.exr` →
//! `out.exr.ember`), rather than in EXR channels: the sums are 128-bit
//! integers, which EXR (f16, f32 and u32 channels) could only hold split into
//! 16 u32 channels per pixel that every viewer would show; a sidecar keeps the
//! image an ordinary image and the state one checksummed unit. Format: a text
//! header of `key=value` lines (`EMBER-STATE 1` first, `end` last), then the
//! sums (width × height × 4 little-endian `i128`: weighted R, G, B, weight, in
//! multiples of 2^-32), then an 8-byte checksum of all that precedes it. 64
//! bytes a pixel: 59 MB for 1280×720, 530 MB for 3840×2160.
//! Written atomically (temporary file, then rename).

use super::hash::{Hasher, hash_bytes};
use super::ranges::RangeSet;
use crate::film::{Film, Filter, Gamma, PixelSums, Tonemap};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The first line of every state file.
const MAGIC: &str = "EMBER-STATE 1";

/// What two states must share to be continued or merged. Each field is
/// compared as text, so a refusal can say what differs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobMeta {
    /// Ember's version (`CARGO_PKG_VERSION`).
    pub version: String,
    /// [`super::hash::scene_hash`] of the scene and its assets, hex.
    pub scene_hash: String,
    /// Camera id.
    pub camera: String,
    /// The camera's image name.
    pub image: String,
    pub seed: u64,
    pub width: u32,
    pub height: u32,
    /// Reconstruction filter ([`filter_text`]).
    pub filter: String,
    /// Integrator, backend and option text that changes the image (built by the CLI).
    pub options: String,
}

impl JobMeta {
    fn fields(&self) -> Vec<(&'static str, String)> {
        vec![
            ("version", self.version.clone()),
            ("scene_hash", self.scene_hash.clone()),
            ("camera", self.camera.clone()),
            ("image", self.image.clone()),
            ("seed", self.seed.to_string()),
            ("width", self.width.to_string()),
            ("height", self.height.to_string()),
            ("filter", self.filter.clone()),
            ("options", self.options.clone()),
        ]
    }

    /// The fields that differ, as `name: A vs B` (empty when they match).
    pub fn differences(&self, other: &JobMeta) -> Vec<String> {
        self.fields()
            .into_iter()
            .zip(other.fields())
            .filter(|(a, b)| a.1 != b.1)
            .map(|(a, b)| {
                let what = if a.0 == "scene_hash" {
                    "scene or its assets"
                } else {
                    a.0
                };
                format!("{what}: {} vs {}", a.1, b.1)
            })
            .collect()
    }
}

/// A filter as text, exact (float bits in hex).
pub fn filter_text(filter: Filter) -> String {
    match filter {
        Filter::Box => "box".into(),
        Filter::Gaussian { radius, sigma } => {
            format!("gaussian:{:08x}:{:08x}", radius.to_bits(), sigma.to_bits())
        }
    }
}

fn parse_filter(text: &str) -> Option<Filter> {
    if text == "box" {
        return Some(Filter::Box);
    }
    let mut parts = text.strip_prefix("gaussian:")?.split(':');
    let mut next = || {
        u32::from_str_radix(parts.next()?, 16)
            .ok()
            .map(f32::from_bits)
    };
    Some(Filter::Gaussian {
        radius: next()?,
        sigma: next()?,
    })
}

/// A render state: the film and what it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderState {
    pub meta: JobMeta,
    /// The sample indices every pixel of `film` holds.
    pub done: RangeSet,
    /// One past the last sample index this job aims at (a resume goes on to it).
    pub target: u32,
    /// True when the render stopped before `target` (interrupted).
    pub partial: bool,
    /// Samples dropped because their radiance was not finite.
    pub nonfinite_samples: u64,
    /// The camera's tone mapping (for the PNG beside an EXR; not compared).
    pub tonemap: Option<Tonemap>,
    pub film: Film,
}

/// A tone mapping as text, exact (float bits in hex).
fn tonemap_text(t: Option<&Tonemap>) -> String {
    let Some(t) = t else {
        return "none".into();
    };
    let gamma = match t.gamma {
        Gamma::Srgb => "srgb".to_string(),
        Gamma::Power(g) => format!("{:08x}", g.to_bits()),
    };
    format!(
        "{:08x}:{:08x}:{:08x}:{gamma}",
        t.key.to_bits(),
        t.burn_percent.to_bits(),
        t.saturation.to_bits()
    )
}

fn parse_tonemap(text: &str) -> Option<Option<Tonemap>> {
    if text == "none" {
        return Some(None);
    }
    let parts: Vec<&str> = text.split(':').collect();
    let [k, b, s, g] = parts[..] else {
        return None;
    };
    let f = |x: &str| u32::from_str_radix(x, 16).ok().map(f32::from_bits);
    let gamma = if g == "srgb" {
        Gamma::Srgb
    } else {
        Gamma::Power(f(g)?)
    };
    Some(Some(Tonemap {
        key: f(k)?,
        burn_percent: f(b)?,
        saturation: f(s)?,
        gamma,
    }))
}

/// Errors reading a state file; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    #[error("{}: cannot read the render state: {source} (is it an Ember render? its state lives in {})", path.display(), sidecar.display())]
    Io {
        path: PathBuf,
        sidecar: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a valid Ember render state: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
}

/// The sidecar file holding the state of `image`: `image` + `.ember`.
pub fn sidecar_path(image: &Path) -> PathBuf {
    let mut name = image.as_os_str().to_owned();
    name.push(".ember");
    PathBuf::from(name)
}

impl RenderState {
    /// The state as bytes (header, sums, checksum).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut header = format!("{MAGIC}\n");
        for (k, v) in self.meta.fields() {
            let _ = writeln!(header, "{k}={}", v.replace('\n', " "));
        }
        let _ = writeln!(header, "done={}", self.done);
        let _ = writeln!(header, "target={}", self.target);
        let _ = writeln!(header, "partial={}", self.partial as u8);
        let _ = writeln!(header, "nonfinite_samples={}", self.nonfinite_samples);
        let _ = writeln!(header, "tonemap={}", tonemap_text(self.tonemap.as_ref()));
        header.push_str("end\n");
        let mut out = Vec::with_capacity(header.len() + self.film.sums().len() * 64 + 8);
        out.extend_from_slice(header.as_bytes());
        for s in self.film.sums() {
            for v in s {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        let sum = hash_bytes(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Parses [`to_bytes`](Self::to_bytes) output; `path` names the file in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, StateError> {
        let corrupt = |message: String| StateError::Corrupt {
            path: path.to_path_buf(),
            message,
        };
        if !bytes.starts_with(MAGIC.as_bytes()) {
            return Err(corrupt("it does not start with `EMBER-STATE 1`".into()));
        }
        let end = find(bytes, b"\nend\n").ok_or_else(|| corrupt("its header has no end".into()))?;
        let body_at = end + 5;
        let header = std::str::from_utf8(&bytes[..end])
            .map_err(|_| corrupt("its header is not UTF-8".into()))?;
        let mut map = BTreeMap::new();
        for line in header.lines().skip(1) {
            let (k, v) = line
                .split_once('=')
                .ok_or_else(|| corrupt(format!("bad header line `{line}`")))?;
            map.insert(k, v);
        }
        let get = |k: &str| {
            map.get(k)
                .copied()
                .ok_or_else(|| corrupt(format!("its header lacks `{k}`")))
        };
        let num = |k: &str| -> Result<u64, StateError> {
            get(k)?
                .parse()
                .map_err(|_| corrupt(format!("`{k}` is not a number")))
        };
        let meta = JobMeta {
            version: get("version")?.into(),
            scene_hash: get("scene_hash")?.into(),
            camera: get("camera")?.into(),
            image: get("image")?.into(),
            seed: num("seed")?,
            width: u32::try_from(num("width")?).map_err(|_| corrupt("bad width".into()))?,
            height: u32::try_from(num("height")?).map_err(|_| corrupt("bad height".into()))?,
            filter: get("filter")?.into(),
            options: get("options")?.into(),
        };
        let filter = parse_filter(&meta.filter)
            .ok_or_else(|| corrupt(format!("unknown filter `{}`", meta.filter)))?;
        let done = RangeSet::parse(get("done")?).map_err(corrupt)?;
        let target = u32::try_from(num("target")?).map_err(|_| corrupt("bad target".into()))?;
        let pixels = meta.width as u64 * meta.height as u64;
        let want = body_at as u64 + pixels * 64 + 8;
        if bytes.len() as u64 != want {
            return Err(corrupt(format!(
                "{} bytes where a {}x{} state has {want} (truncated?)",
                bytes.len(),
                meta.width,
                meta.height
            )));
        }
        let (data, check) = bytes.split_at(bytes.len() - 8);
        let mut h = Hasher::default();
        h.update(data);
        if h.finish().to_le_bytes() != check {
            return Err(corrupt("its checksum does not match (damaged file)".into()));
        }
        let sums: Vec<PixelSums> = data[body_at..]
            .chunks_exact(64)
            .map(|px| {
                let mut s = [0i128; 4];
                for (k, v) in px.chunks_exact(16).enumerate() {
                    s[k] = i128::from_le_bytes(v.try_into().unwrap_or([0; 16]));
                }
                s
            })
            .collect();
        let film = Film::from_sums(meta.width, meta.height, filter, sums)
            .map_err(|e| corrupt(e.to_string()))?;
        Ok(RenderState {
            meta,
            done,
            target,
            partial: num("partial")? != 0,
            nonfinite_samples: num("nonfinite_samples")?,
            tonemap: parse_tonemap(get("tonemap")?)
                .ok_or_else(|| corrupt("bad `tonemap`".into()))?,
            film,
        })
    }

    /// Reads the state of `image` from its sidecar.
    pub fn read_for_image(image: &Path) -> Result<Self, StateError> {
        let sidecar = sidecar_path(image);
        let bytes = std::fs::read(&sidecar).map_err(|source| StateError::Io {
            path: image.to_path_buf(),
            sidecar: sidecar.clone(),
            source,
        })?;
        Self::from_bytes(&bytes, &sidecar)
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec2, Vec3};

    pub(crate) fn sample_state() -> RenderState {
        let mut film = Film::new(3, 2, Filter::GAUSSIAN);
        film.add_sample(Vec2::new(1.2, 0.4), Vec3::new(1.0, 2.0, 1e6));
        let mut done = RangeSet::new();
        done.insert(0..4);
        RenderState {
            meta: JobMeta {
                version: "0.1.0".into(),
                scene_hash: "abc".into(),
                camera: "cam".into(),
                image: "out.exr".into(),
                seed: 3,
                width: 3,
                height: 2,
                filter: filter_text(Filter::GAUSSIAN),
                options: "integrator=path".into(),
            },
            done,
            target: 8,
            partial: true,
            nonfinite_samples: 2,
            tonemap: Some(crate::film::output::DEFAULT_TONEMAP),
            film,
        }
    }

    #[test]
    fn state_round_trips_and_detects_damage() {
        let s = sample_state();
        let bytes = s.to_bytes();
        let p = Path::new("x.ember");
        assert_eq!(RenderState::from_bytes(&bytes, p).unwrap(), s);
        let truncated = RenderState::from_bytes(&bytes[..bytes.len() - 1], p).unwrap_err();
        assert!(truncated.to_string().contains("truncated"), "{truncated}");
        let mut flipped = bytes.clone();
        let n = flipped.len();
        flipped[n - 20] ^= 4;
        let e = RenderState::from_bytes(&flipped, p).unwrap_err();
        assert!(e.to_string().contains("checksum"), "{e}");
        let e = RenderState::from_bytes(b"\x76\x2f\x31\x01 EXR", p).unwrap_err();
        assert!(e.to_string().contains("x.ember"), "{e}");
    }

    #[test]
    fn differences_name_the_fields() {
        let a = sample_state().meta;
        let mut b = a.clone();
        b.seed = 4;
        b.scene_hash = "def".into();
        let d = a.differences(&b);
        assert_eq!(d.len(), 2);
        assert!(d[0].starts_with("scene or its assets"), "{d:?}");
        assert_eq!(d[1], "seed: 3 vs 4");
        assert_eq!(
            parse_filter(&filter_text(Filter::GAUSSIAN)),
            Some(Filter::GAUSSIAN)
        );
    }
}
