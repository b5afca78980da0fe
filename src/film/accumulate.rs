//! Per-pixel accumulation of radiance samples through a reconstruction filter.
//!
//! Positions are continuous image coordinates in pixels: `(0, 0)` is the
//! top-left corner of the image, pixel `(i, j)` covers `[i, i+1) × [j, j+1)` and
//! its centre is `(i + 0.5, j + 0.5)`. A pixel's value is `Σ w·L / Σ w` over the
//! samples within the filter's reach of its centre; a pixel no sample reached is
//! black. Sums are kept in fixed point (integers, see [`to_fixed`]), so tiles,
//! passes and shards can be added in any order and give the same bits.

use glam::{Vec2, Vec3};

/// The reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Filter {
    /// Every sample counts for the pixel it falls in, with weight 1 (the course's average).
    #[default]
    Box,
    /// Separable truncated Gaussian `g(dx)·g(dy)`, `g(d) = e^(−d²/2σ²) − e^(−r²/2σ²)`
    /// for `|d| < radius` (pixels), so samples also reach neighbouring pixels.
    Gaussian { radius: f32, sigma: f32 },
}

impl Filter {
    /// The Gaussian most renderers default to: radius 1.5 px, σ = 0.5 px.
    pub const GAUSSIAN: Filter = Filter::Gaussian {
        radius: 1.5,
        sigma: 0.5,
    };

    /// How many whole pixels beyond its own a sample can reach.
    pub fn margin(&self) -> u32 {
        match *self {
            Filter::Box => 0,
            Filter::Gaussian { radius, .. } => (radius - 0.5).max(0.0).ceil() as u32,
        }
    }

    /// Weight of a sample at offset `d` (pixels) from a pixel centre.
    pub fn weight(&self, d: Vec2) -> f32 {
        match *self {
            Filter::Box => {
                if d.x.abs() <= 0.5 && d.y.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Filter::Gaussian { radius, sigma } => {
                let g = |x: f32| {
                    if x.abs() >= radius {
                        0.0
                    } else {
                        let k = -0.5 / (sigma * sigma);
                        ((k * x * x).exp() - (k * radius * radius).exp()).max(0.0)
                    }
                };
                g(d.x) * g(d.y)
            }
        }
    }
}

/// A rectangle of pixels `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Rect {
    /// Columns covered.
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }
    /// Rows covered.
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }
}

/// Fixed-point scale of the sums: values are stored as integer multiples of `2^-32`.
pub const FIXED_SCALE: f64 = (1u64 << 32) as f64;

/// Largest magnitude a sample's weighted radiance (or weight) may have; larger
/// values are clamped to it before conversion, so that no sum can overflow
/// (`2^48 · 2^32 = 2^80` per sample leaves room for `2^47` samples per pixel).
pub const FIXED_LIMIT: f32 = (1u64 << 48) as f32;

/// Converts `v` to fixed point (multiples of `2^-32`, rounded to nearest, clamped
/// to `±FIXED_LIMIT`; NaN counts as 0). Exact function of the bits of `v`.
#[inline]
pub fn to_fixed(v: f32) -> i128 {
    let v = if v.is_nan() {
        0.0
    } else {
        v.clamp(-FIXED_LIMIT, FIXED_LIMIT)
    };
    // f32 × 2^32 is exact in f64; the rounding is the only step and is deterministic.
    let x = v as f64 * FIXED_SCALE;
    // Below 2^52, adding ±0.5 is exact (x has at most 24 significant bits,
    // and sums below 2^52 keep every half), so truncating the sum rounds ties
    // away from zero exactly as `x.round()` does; from 2^52 to 2^63 x is an
    // integer already. Both give the same integer as `x.round() as i128`
    // without the libm call and the software i128 conversion.
    if x.abs() < 4.503_599_627_370_496e15 {
        (x + 0.5f64.copysign(x)) as i64 as i128
    } else if x.abs() < 9.223_372_036_854_775e18 {
        x as i64 as i128
    } else {
        x.round() as i128
    }
}

/// One pixel's fixed-point sums: weighted red, green, blue and the weight sum,
/// each an integer multiple of `2^-32`. Integer addition is associative, so the
/// sums do not depend on the order samples, tiles, passes or shards are added in.
pub type PixelSums = [i128; 4];

/// Weighted sums for a rectangle of pixels, filled by one thread.
#[derive(Clone, Debug)]
pub struct FilmTile {
    /// The pixels whose samples this tile takes.
    pub rect: Rect,
    /// The pixels its samples may reach (`rect` grown by the filter margin, clipped).
    bounds: Rect,
    filter: Filter,
    sums: Vec<PixelSums>,
}

/// Adds `w·l` and `w` to a pixel's sums.
#[inline]
fn splat(sums: &mut PixelSums, l: Vec3, w: f32) {
    sums[0] += to_fixed(l.x * w);
    sums[1] += to_fixed(l.y * w);
    sums[2] += to_fixed(l.z * w);
    sums[3] += to_fixed(w);
}

impl FilmTile {
    /// Adds radiance `l` sampled at continuous image position `pos`.
    /// Non-finite radiance must be filtered out by the caller.
    pub fn add_sample(&mut self, pos: Vec2, l: Vec3) {
        let b = self.bounds;
        let bw = b.width() as usize;
        if self.filter == Filter::Box {
            let x = (pos.x.floor() as i64).clamp(b.x0 as i64, b.x1 as i64 - 1) as u32;
            let y = (pos.y.floor() as i64).clamp(b.y0 as i64, b.y1 as i64 - 1) as u32;
            let i = (y - b.y0) as usize * bw + (x - b.x0) as usize;
            splat(&mut self.sums[i], l, 1.0);
            return;
        }
        let m = self.filter.margin() as i64 + 1;
        let (cx, cy) = (pos.x.floor() as i64, pos.y.floor() as i64);
        for y in (cy - m).max(b.y0 as i64)..(cy + m + 1).min(b.y1 as i64) {
            for x in (cx - m).max(b.x0 as i64)..(cx + m + 1).min(b.x1 as i64) {
                let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w = self.filter.weight(pos - centre);
                if w > 0.0 {
                    let i = (y as u32 - b.y0) as usize * bw + (x as u32 - b.x0) as usize;
                    splat(&mut self.sums[i], l, w);
                }
            }
        }
    }
}

/// Why two films cannot be added.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilmMismatch {
    #[error("resolution {0}x{1} differs from {2}x{3}")]
    Size(u32, u32, u32, u32),
    #[error("the reconstruction filters differ")]
    Filter,
    #[error("{got} pixel sums given, {want} needed")]
    Length { got: usize, want: usize },
}

/// The whole image's weighted sums, in fixed point ([`PixelSums`]): 64 bytes a pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    filter: Filter,
    sums: Vec<PixelSums>,
}

impl Film {
    /// An all-black film of `width × height` pixels reconstructing with `filter`.
    pub fn new(width: u32, height: u32, filter: Filter) -> Self {
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            filter,
            sums: vec![[0; 4]; n],
        }
    }

    /// A film holding the given sums (row-major, `width × height` of them).
    pub fn from_sums(
        width: u32,
        height: u32,
        filter: Filter,
        sums: Vec<PixelSums>,
    ) -> Result<Self, FilmMismatch> {
        let want = width as usize * height as usize;
        if sums.len() != want {
            return Err(FilmMismatch::Length {
                got: sums.len(),
                want,
            });
        }
        Ok(Film {
            width,
            height,
            filter,
            sums,
        })
    }

    /// The per-pixel sums, row-major from the top-left pixel.
    pub fn sums(&self) -> &[PixelSums] {
        &self.sums
    }

    /// The reconstruction filter.
    pub fn filter(&self) -> Filter {
        self.filter
    }

    /// Adds every pixel sum of `other` (same size and filter): exact, so films
    /// may be added in any order and give the same bits.
    pub fn add(&mut self, other: &Film) -> Result<(), FilmMismatch> {
        if (self.width, self.height) != (other.width, other.height) {
            return Err(FilmMismatch::Size(
                other.width,
                other.height,
                self.width,
                self.height,
            ));
        }
        if self.filter != other.filter {
            return Err(FilmMismatch::Filter);
        }
        for (a, b) in self.sums.iter_mut().zip(&other.sums) {
            for k in 0..4 {
                a[k] += b[k];
            }
        }
        Ok(())
    }

    /// The image cut into tiles of `size × size` pixels (smaller at the right and
    /// bottom edges), row by row from the top left.
    pub fn tiles(&self, size: u32) -> Vec<Rect> {
        let size = size.max(1);
        let mut out = Vec::new();
        for y0 in (0..self.height).step_by(size as usize) {
            for x0 in (0..self.width).step_by(size as usize) {
                out.push(Rect {
                    x0,
                    y0,
                    x1: (x0 + size).min(self.width),
                    y1: (y0 + size).min(self.height),
                });
            }
        }
        out
    }

    /// An empty tile taking the samples of the pixels in `rect` (clipped to the image).
    pub fn tile(&self, rect: Rect) -> FilmTile {
        let rect = Rect {
            x0: rect.x0.min(self.width),
            y0: rect.y0.min(self.height),
            x1: rect.x1.min(self.width),
            y1: rect.y1.min(self.height),
        };
        let m = self.filter.margin();
        let bounds = Rect {
            x0: rect.x0.saturating_sub(m),
            y0: rect.y0.saturating_sub(m),
            x1: (rect.x1 + m).min(self.width),
            y1: (rect.y1 + m).min(self.height),
        };
        let n = bounds.width() as usize * bounds.height() as usize;
        FilmTile {
            rect,
            bounds,
            filter: self.filter,
            sums: vec![[0; 4]; n],
        }
    }

    /// Adds a finished tile's sums (exact: tiles may be merged in any order).
    pub fn merge(&mut self, tile: &FilmTile) {
        let b = tile.bounds;
        for y in b.y0..b.y1 {
            for x in b.x0..b.x1 {
                let t = (y - b.y0) as usize * b.width() as usize + (x - b.x0) as usize;
                let f = y as usize * self.width as usize + x as usize;
                for k in 0..4 {
                    self.sums[f][k] += tile.sums[t][k];
                }
            }
        }
    }

    /// Adds one sample directly (single-threaded use and tests).
    pub fn add_sample(&mut self, pos: Vec2, l: Vec3) {
        let mut tile = self.tile(Rect {
            x0: (pos.x.max(0.0) as u32).min(self.width.saturating_sub(1)),
            y0: (pos.y.max(0.0) as u32).min(self.height.saturating_sub(1)),
            x1: (pos.x.max(0.0) as u32 + 1).min(self.width),
            y1: (pos.y.max(0.0) as u32 + 1).min(self.height),
        });
        tile.add_sample(pos, l);
        self.merge(&tile);
    }

    /// The filtered image, row-major from the top-left pixel (linear radiance):
    /// each pixel is its weighted sum over its weight sum, divided in `f64`.
    pub fn resolve(&self) -> Vec<Vec3> {
        self.sums
            .iter()
            .map(|s| {
                if s[3] > 0 {
                    let w = s[3] as f64;
                    let c = |k: usize| (s[k] as f64 / w) as f32;
                    Vec3::new(c(0), c(1), c(2))
                } else {
                    Vec3::ZERO
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_filter_averages_samples_in_their_pixel() {
        let mut film = Film::new(3, 2, Filter::Box);
        film.add_sample(Vec2::new(1.2, 0.7), Vec3::splat(2.0));
        film.add_sample(Vec2::new(1.9, 0.1), Vec3::new(4.0, 0.0, 0.0));
        film.add_sample(Vec2::new(2.5, 1.5), Vec3::ONE);
        let img = film.resolve();
        assert_eq!(img[1], Vec3::new(3.0, 1.0, 1.0));
        assert_eq!(img[5], Vec3::ONE);
        assert_eq!(img[0], Vec3::ZERO);
        assert_eq!(img[4], Vec3::ZERO);
    }

    #[test]
    fn sums_are_exact_in_any_order() {
        let mut rng = crate::math::Rng::new(9, 1);
        let samples: Vec<(Vec2, Vec3)> = (0..200)
            .map(|_| {
                let p = rng.next_2d() * Vec2::new(4.0, 3.0);
                let l = Vec3::new(rng.next_f32() * 1e4, rng.next_f32() * 1e-4, rng.next_f32());
                (p, l)
            })
            .collect();
        let run = |order: &mut dyn Iterator<Item = &(Vec2, Vec3)>| {
            let mut film = Film::new(4, 3, Filter::GAUSSIAN);
            for &(p, l) in order {
                film.add_sample(p, l);
            }
            film
        };
        let forward = run(&mut samples.iter());
        let backward = run(&mut samples.iter().rev());
        // f32 sums would differ in their last bits here; fixed-point ones cannot.
        assert_eq!(forward, backward);
        let (a, b) = samples.split_at(77);
        let mut split = run(&mut b.iter());
        split.add(&run(&mut a.iter())).unwrap();
        assert_eq!(split, forward);
        assert!(split.add(&Film::new(3, 3, Filter::GAUSSIAN)).is_err());
        assert!(split.add(&Film::new(4, 3, Filter::Box)).is_err());
    }

    #[test]
    fn fixed_point_conversion_is_clamped_and_rounds_to_nearest() {
        assert_eq!(to_fixed(1.0), 1 << 32);
        assert_eq!(to_fixed(-0.5), -(1 << 31));
        assert_eq!(to_fixed(f32::NAN), 0);
        assert_eq!(to_fixed(f32::INFINITY), 1i128 << 80);
        assert_eq!(to_fixed(1e-10), 0);
        assert_eq!(to_fixed(3e-10), 1);
        // Both conversion paths agree with the exact rounding, up to the limit.
        for v in [
            1.5f32,
            -2.5,
            123456.78,
            -2147483648.0,
            2147483648.0,
            3.0e9,
            -3.0e13,
            2.8e14,
        ] {
            assert_eq!(to_fixed(v), (v as f64 * FIXED_SCALE).round() as i128, "{v}");
        }
        // Every path, its boundaries and the ties: a spread of bit patterns
        // over all exponents, both signs, and exact halves of 2^-32.
        let exact =
            |v: f32| (v.clamp(-FIXED_LIMIT, FIXED_LIMIT) as f64 * FIXED_SCALE).round() as i128;
        let mut bits = 0x9E37_79B9u32;
        for _ in 0..200_000 {
            bits = bits.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
            let v = f32::from_bits(bits);
            if v.is_finite() {
                assert_eq!(to_fixed(v), exact(v), "{v:e} ({bits:#x})");
            }
        }
        for m in 0..5000u32 {
            for sign in [1.0f32, -1.0] {
                let tie = sign * (2 * m + 1) as f32 * (-33f32).exp2();
                assert_eq!(to_fixed(tie), exact(tie), "{tie:e}");
                for edge in [2f32.powi(20), 2f32.powi(31)] {
                    let v = sign * f32::from_bits(edge.to_bits() - 2500 + m);
                    assert_eq!(to_fixed(v), exact(v), "{v:e}");
                }
            }
        }
    }

    #[test]
    fn tiles_cover_the_image_once() {
        let film = Film::new(37, 20, Filter::Box);
        let tiles = film.tiles(16);
        assert_eq!(tiles.len(), 3 * 2);
        let area: u32 = tiles.iter().map(|r| r.width() * r.height()).sum();
        assert_eq!(area, 37 * 20);
        assert_eq!(
            tiles[2],
            Rect {
                x0: 32,
                y0: 0,
                x1: 37,
                y1: 16
            }
        );
    }

    #[test]
    fn gaussian_reaches_neighbours_across_tiles() {
        let mut film = Film::new(4, 1, Filter::GAUSSIAN);
        // A sample at the left edge of pixel 2, taken by the tile of pixels 2..4.
        let mut tile = film.tile(Rect {
            x0: 2,
            y0: 0,
            x1: 4,
            y1: 1,
        });
        tile.add_sample(Vec2::new(2.05, 0.5), Vec3::ONE);
        film.merge(&tile);
        let mut other = film.tile(Rect {
            x0: 0,
            y0: 0,
            x1: 2,
            y1: 1,
        });
        other.add_sample(Vec2::new(1.5, 0.5), Vec3::splat(3.0));
        film.merge(&other);
        let img = film.resolve();
        // Pixel 1 mixes both samples; its own (centred) sample dominates.
        assert!(img[1].x > 2.0 && img[1].x < 3.0, "{}", img[1]);
        // Pixel 3 only sees the first sample.
        assert!((img[3].x - 1.0).abs() < 1e-6 || img[3].x == 0.0);
        assert!(img[2].x > 1.0 && img[2].x < 3.0, "{}", img[2]);
        // Weights fall with distance and vanish at the radius.
        let f = Filter::GAUSSIAN;
        assert!(f.weight(Vec2::ZERO) > f.weight(Vec2::new(0.5, 0.0)));
        assert_eq!(f.weight(Vec2::new(1.5, 0.0)), 0.0);
        assert_eq!(f.margin(), 1);
    }

    #[test]
    fn gaussian_preserves_a_constant_image_at_the_edges_too() {
        let mut film = Film::new(5, 3, Filter::GAUSSIAN);
        let mut rng = crate::math::Rng::new(2, 2);
        for tile_rect in film.tiles(2) {
            let mut tile = film.tile(tile_rect);
            for y in tile_rect.y0..tile_rect.y1 {
                for x in tile_rect.x0..tile_rect.x1 {
                    for _ in 0..8 {
                        let p = Vec2::new(x as f32, y as f32) + rng.next_2d();
                        tile.add_sample(p, Vec3::new(2.0, 3.0, 4.0));
                    }
                }
            }
            film.merge(&tile);
        }
        for p in film.resolve() {
            assert!(
                (p - Vec3::new(2.0, 3.0, 4.0)).abs().max_element() < 1e-5,
                "{p}"
            );
        }
    }
}
