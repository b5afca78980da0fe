//! Image lookups: nearest, bilinear and trilinear (mip-mapped) filtering.
//!
//! Conventions (the course's): texture coordinate `(u, v)` maps to the continuous
//! texel position `(x, y) = (u·W, v·H)` with `v = 0` at the top row; texel `(i, j)`
//! sits at integer position `(i, j)`. Nearest rounds, bilinear interpolates the four
//! texels around `(x, y)`. `u` repeats (spheres wrap around their seam) unless
//! the texture asks for [`Wrap::Clamp`]; `v` always repeats the edge texel.
//! Values are the file's own (0–255 for 8-bit images).

use super::{ImageData, TexelSlice, Wrap};
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::sync::{Arc, OnceLock, RwLock};

/// One level of an image pyramid, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct Level<'a> {
    pub width: u32,
    pub height: u32,
    pub texels: TexelSlice<'a>,
    /// How `u` outside the image is read (`v` always clamps).
    pub wrap: Wrap,
}

impl<'a> Level<'a> {
    /// Level 0: the image itself. `None` for an empty or inconsistent image.
    pub fn of(image: &'a ImageData) -> Option<Self> {
        let n = image.width as usize * image.height as usize;
        (n > 0 && image.texels.len() >= n).then_some(Level {
            width: image.width,
            height: image.height,
            texels: image.texels.as_slice(),
            wrap: Wrap::Repeat,
        })
    }

    /// This level read with `wrap` in `u`.
    pub fn with_wrap(self, wrap: Wrap) -> Self {
        Level { wrap, ..self }
    }

    /// Texel `(i, j)` with `i` wrapped (or clamped, [`Wrap::Clamp`]) and `j`
    /// clamped to the image.
    #[inline]
    pub fn texel(&self, i: i64, j: i64) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let i = match self.wrap {
            // Lookups stay within a texel of the image, so the division is rarely needed.
            Wrap::Repeat if (0..w).contains(&i) => i,
            Wrap::Repeat if (w..2 * w).contains(&i) => i - w,
            Wrap::Repeat => i.rem_euclid(w),
            Wrap::Clamp => i.clamp(0, w - 1),
        };
        let j = j.clamp(0, h - 1);
        self.texels.at((j * w + i) as usize)
    }

    /// The texel nearest to `uv`.
    pub fn nearest(&self, uv: Vec2) -> Vec3 {
        let (x, y) = self.position(uv);
        self.texel(x.round() as i64, y.round() as i64)
    }

    /// Bilinear interpolation at `uv`; equals the texel at texel positions.
    pub fn bilinear(&self, uv: Vec2) -> Vec3 {
        let (x, y) = self.position(uv);
        let (x0, y0) = (x.floor(), y.floor());
        let (dx, dy) = ((x - x0) as f32, (y - y0) as f32);
        let (i, j) = (x0 as i64, y0 as i64);
        let top = self.texel(i, j) * (1.0 - dx) + self.texel(i + 1, j) * dx;
        let bottom = self.texel(i, j + 1) * (1.0 - dx) + self.texel(i + 1, j + 1) * dx;
        top * (1.0 - dy) + bottom * dy
    }

    /// Continuous texel position; f64 so large `u` keep sub-texel precision.
    /// Non-finite coordinates map to texel (0, 0).
    #[inline]
    fn position(&self, uv: Vec2) -> (f64, f64) {
        let u = if uv.x.is_finite() { uv.x as f64 } else { 0.0 };
        let v = if uv.y.is_finite() { uv.y as f64 } else { 0.0 };
        // Keep u in one period (or the image) so the integer conversion never
        // saturates.
        let u = match self.wrap {
            Wrap::Repeat => u.rem_euclid(1.0),
            Wrap::Clamp => u.clamp(0.0, 1.0),
        };
        (
            u * self.width as f64,
            v.clamp(-1.0, 2.0) * self.height as f64,
        )
    }
}

/// The levels 1.. of an image pyramid (level 0 is the image itself): each level
/// halves the previous one (rounding up), averaging 2×2 blocks (edge texels repeat
/// for odd sizes), down to 1×1.
#[derive(Debug)]
pub struct MipChain {
    image: Arc<ImageData>,
    /// Width, height and texels (three floats each) of each level.
    levels: Vec<(u32, u32, Vec<f32>)>,
}

impl MipChain {
    /// Builds the pyramid of `image` (empty for an empty image).
    pub fn build(image: Arc<ImageData>) -> Self {
        let mut levels: Vec<(u32, u32, Vec<f32>)> = Vec::new();
        if let Some(l0) = Level::of(&image) {
            let (mut w, mut h) = (l0.width, l0.height);
            let mut prev: Vec<Vec3> = (0..(w * h) as usize).map(|i| l0.texels.at(i)).collect();
            while w > 1 || h > 1 {
                let (nw, nh) = (w.div_ceil(2), h.div_ceil(2));
                let at = |i: u32, j: u32| prev[(j.min(h - 1) * w + i.min(w - 1)) as usize];
                let mut next = Vec::with_capacity((nw * nh) as usize);
                for j in 0..nh {
                    for i in 0..nw {
                        let s = at(2 * i, 2 * j)
                            + at(2 * i + 1, 2 * j)
                            + at(2 * i, 2 * j + 1)
                            + at(2 * i + 1, 2 * j + 1);
                        next.push(s * 0.25);
                    }
                }
                levels.push((nw, nh, next.iter().flat_map(|t| t.to_array()).collect()));
                prev = next;
                (w, h) = (nw, nh);
            }
        }
        MipChain { image, levels }
    }

    /// Number of levels including level 0 (0 for an empty image).
    pub fn level_count(&self) -> usize {
        if Level::of(&self.image).is_some() {
            self.levels.len() + 1
        } else {
            0
        }
    }

    /// Level `k` (0 = the image); `None` past the end or for an empty image.
    pub fn level(&self, k: usize) -> Option<Level<'_>> {
        if k == 0 {
            return Level::of(&self.image);
        }
        self.levels.get(k - 1).map(|(w, h, t)| Level {
            width: *w,
            height: *h,
            texels: TexelSlice::Floats(t),
            wrap: Wrap::Repeat,
        })
    }

    /// Trilinear lookup: bilinear in the two levels around
    /// `log2(footprint · max(W, H))`, blended linearly. `footprint` is the width of
    /// the lookup's footprint in texture coordinates (1 = the whole image);
    /// zero or negative means level 0. `wrap` says how `u` outside the image is read.
    pub fn trilinear(&self, uv: Vec2, footprint: f32, wrap: Wrap) -> Vec3 {
        let n = self.level_count();
        if n == 0 {
            return Vec3::ZERO;
        }
        let size = self.image.width.max(self.image.height) as f32;
        let lod = if footprint > 0.0 && footprint.is_finite() {
            (footprint * size).log2().clamp(0.0, (n - 1) as f32)
        } else {
            0.0
        };
        let k = lod.floor() as usize;
        let t = lod - k as f32;
        let a = self
            .level(k)
            .map_or(Vec3::ZERO, |l| l.with_wrap(wrap).bilinear(uv));
        if t == 0.0 || k + 1 >= n {
            return a;
        }
        let b = self
            .level(k + 1)
            .map_or(Vec3::ZERO, |l| l.with_wrap(wrap).bilinear(uv));
        a * (1.0 - t) + b * t
    }
}

type Cache = RwLock<HashMap<usize, Arc<MipChain>>>;

/// The shared pyramid of `image`, built on first use and kept for the rest of the
/// process (the cache holds the image alive, so its address is never reused).
pub fn mip_chain(image: &Arc<ImageData>) -> Arc<MipChain> {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let key = Arc::as_ptr(image) as usize;
    if let Some(c) = cache.read().ok().and_then(|m| m.get(&key).cloned()) {
        return c;
    }
    let built = Arc::new(MipChain::build(image.clone()));
    match cache.write() {
        Ok(mut m) => m.entry(key).or_insert(built).clone(),
        Err(_) => built,
    }
}
