//! Textures: images, Perlin noise and checkerboards, as plain descriptions plus
//! their evaluation. Values are returned already divided by the `normalizer`.

// `!(x > 0.0)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod decal;
pub mod image;
pub mod perlin;
#[cfg(test)]
mod tests;

use glam::{Vec2, Vec3};
use std::path::PathBuf;
use std::sync::Arc;

/// A decoded image, row-major from the top-left texel. `texels` hold the file's
/// own values: 0–255 for 8-bit images, linear floats for EXR/HDR.
#[derive(Clone, Debug)]
pub struct ImageData {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    pub texels: Texels,
    /// True for float formats (EXR, HDR).
    pub hdr: bool,
}

/// An image's texels, row-major, in the narrowest form that holds the file's
/// values exactly. Reading one gives the same `Vec3` either way.
#[derive(Clone, Debug, PartialEq)]
pub enum Texels {
    /// 8-bit images: R, G, B bytes (0–255) per texel. A quarter of the
    /// memory of floats, so more of a large texture stays in cache: Veach
    /// Ajar's five JPEGs take 29 MB instead of 117 MB.
    Bytes(Vec<u8>),
    /// Everything else (EXR, HDR, 16-bit images scaled to 0–255): R, G, B
    /// floats per texel. Flat floats rather than `Vec3`s, so that a buffer
    /// made for a file's declared size is zeroed lazily by the system and a
    /// header that lies about the size costs no memory until texels arrive.
    Floats(Vec<f32>),
}

impl From<Vec<Vec3>> for Texels {
    fn from(texels: Vec<Vec3>) -> Self {
        texels.into_iter().collect()
    }
}

impl FromIterator<Vec3> for Texels {
    fn from_iter<I: IntoIterator<Item = Vec3>>(iter: I) -> Self {
        Texels::Floats(iter.into_iter().flat_map(|t| t.to_array()).collect())
    }
}

impl Texels {
    /// The whole image as a slice of texels.
    #[inline]
    pub fn as_slice(&self) -> TexelSlice<'_> {
        match self {
            Texels::Bytes(b) => TexelSlice::Bytes(b),
            Texels::Floats(f) => TexelSlice::Floats(f),
        }
    }

    /// Number of texels.
    #[inline]
    pub fn len(&self) -> usize {
        self.as_slice().len()
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Texel `i`, `None` past the end.
    #[inline]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        self.as_slice().get(i)
    }

    /// Every texel in order.
    pub fn iter(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.as_slice().iter()
    }

    /// Bytes held (for memory figures).
    pub fn bytes(&self) -> usize {
        match self {
            Texels::Bytes(b) => b.len(),
            Texels::Floats(f) => std::mem::size_of_val(&f[..]),
        }
    }
}

/// Borrowed [`Texels`] (of an image or of one mip level).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TexelSlice<'a> {
    /// Three bytes a texel.
    Bytes(&'a [u8]),
    /// Three floats a texel.
    Floats(&'a [f32]),
}

impl<'a> TexelSlice<'a> {
    /// Number of texels.
    #[inline]
    pub fn len(&self) -> usize {
        match self {
            TexelSlice::Bytes(b) => b.len() / 3,
            TexelSlice::Floats(f) => f.len() / 3,
        }
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Texel `i`, `None` past the end.
    #[inline]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        (i < self.len()).then(|| self.at(i))
    }

    /// Every texel in order.
    pub fn iter(self) -> impl Iterator<Item = Vec3> + 'a {
        (0..self.len()).map(move |i| self.at(i))
    }

    /// Texel `i`; panics past the end (callers check `len` once, up front).
    #[inline]
    pub fn at(&self, i: usize) -> Vec3 {
        match self {
            TexelSlice::Bytes(b) => {
                let t = &b[3 * i..3 * i + 3];
                Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32)
            }
            TexelSlice::Floats(f) => {
                let t = &f[3 * i..3 * i + 3];
                Vec3::new(t[0], t[1], t[2])
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    Nearest,
    #[default]
    Bilinear,
    Trilinear,
}

/// How Perlin noise in [−1, 1] is mapped to [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NoiseConversion {
    /// `(n + 1) / 2` (the 2019 `patch` appearance, the 2022 `linear` conversion).
    #[default]
    Linear,
    /// `|n|` (`vein`, `absval`).
    AbsoluteValue,
}

/// How a texture changes the shading it is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecalMode {
    ReplaceKd,
    BlendKd,
    ReplaceKs,
    ReplaceAll,
    ReplaceNormal,
    BumpNormal,
    ReplaceBackground,
}

/// How an image texture reads `u` outside `[0, 1]` (2019 `<Appearance>`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// The image tiles (the default; spheres wrap around their seam).
    #[default]
    Repeat,
    /// The edge texels extend outwards, and bilinear filtering does not blend
    /// across the seam.
    Clamp,
}

#[derive(Clone, Debug)]
pub enum TextureKind {
    Image {
        image: Arc<ImageData>,
        interpolation: Interpolation,
        wrap: Wrap,
    },
    /// Perlin noise at `p · scale`, where `p` is the object-space hit point.
    Perlin {
        scale: f32,
        conversion: NoiseConversion,
        octaves: u32,
    },
    /// The course's 3D checkerboard: `((p + offset) · scale)` cells.
    Checkerboard {
        scale: f32,
        offset: f32,
        black: Vec3,
        white: Vec3,
    },
}

/// A texture as the scene describes it.
#[derive(Clone, Debug)]
pub struct Texture {
    pub kind: TextureKind,
    pub decal: DecalMode,
    /// Texel values are divided by this (default 255 for images, 1 otherwise).
    pub normalizer: f32,
    /// Bump height scale (`BumpFactor`, 2019 `bumpmapMultiplier`; default 1).
    pub bump_factor: f32,
    /// Convert texel values from sRGB/gamma 2.2 to linear before use.
    pub degamma: bool,
}

impl Texture {
    /// `kind` applied as `decal`, with the defaults the format gives when a
    /// texture says nothing more: normalizer 1, bump factor 1, linear texels.
    pub fn new(kind: TextureKind, decal: DecalMode) -> Self {
        Texture {
            kind,
            decal,
            normalizer: 1.0,
            bump_factor: 1.0,
            degamma: false,
        }
    }

    /// The texture's value at texture coordinate `uv` (images) or object-space
    /// point `p` (procedural), divided by the normalizer (then degammaed when
    /// `degamma` is set). Trilinear images are read at level 0 here; see
    /// [`eval_footprint`](Self::eval_footprint).
    pub fn eval(&self, uv: Vec2, p: Vec3) -> Vec3 {
        self.eval_footprint(uv, p, 0.0)
    }

    /// Like [`eval`](Self::eval), with the lookup's footprint width in texture
    /// coordinates (1 = the whole image) choosing the mip level of trilinear images.
    pub fn eval_footprint(&self, uv: Vec2, p: Vec3, footprint: f32) -> Vec3 {
        let raw = self.raw(uv, p, footprint);
        self.finish(raw)
    }

    /// Grey height (mean of R, G, B after the normalizer, no degamma) for bump
    /// mapping.
    pub fn height(&self, uv: Vec2, p: Vec3) -> f32 {
        let c = self.raw(uv, p, 0.0) / self.normalizer_or_one();
        let h = (c.x + c.y + c.z) / 3.0;
        if h.is_finite() { h } else { 0.0 }
    }

    /// Grey height (mean of R, G, B) on the texture's own scale: before the
    /// normalizer and without degamma (0–255 for 8-bit images). Image bump maps
    /// use this (see [`decal::bump`]).
    pub fn raw_height(&self, uv: Vec2, p: Vec3) -> f32 {
        let c = self.raw(uv, p, 0.0);
        let h = (c.x + c.y + c.z) / 3.0;
        if h.is_finite() { h } else { 0.0 }
    }

    /// The unfiltered value before the normalizer.
    fn raw(&self, uv: Vec2, p: Vec3, footprint: f32) -> Vec3 {
        match &self.kind {
            TextureKind::Image {
                image: img,
                interpolation,
                wrap,
            } => {
                let Some(level) = image::Level::of(img) else {
                    return Vec3::ZERO;
                };
                let level = level.with_wrap(*wrap);
                match interpolation {
                    Interpolation::Nearest => level.nearest(uv),
                    Interpolation::Bilinear => level.bilinear(uv),
                    Interpolation::Trilinear if footprint > 0.0 => {
                        image::mip_chain(img).trilinear(uv, footprint, *wrap)
                    }
                    Interpolation::Trilinear => level.bilinear(uv),
                }
            }
            TextureKind::Perlin {
                scale,
                conversion,
                octaves,
            } => Vec3::splat(perlin::value(p * *scale, *octaves, *conversion)),
            TextureKind::Checkerboard {
                scale,
                offset,
                black,
                white,
            } => checkerboard(p, *scale, *offset, *black, *white),
        }
    }

    fn normalizer_or_one(&self) -> f32 {
        if self.normalizer > 0.0 && self.normalizer.is_finite() {
            self.normalizer
        } else {
            1.0
        }
    }

    fn finish(&self, raw: Vec3) -> Vec3 {
        let mut c = raw / self.normalizer_or_one();
        if self.degamma {
            c = c.max(Vec3::ZERO).powf(2.2);
        }
        if c.is_finite() { c } else { Vec3::ZERO }
    }
}

/// The course's 3D checkerboard (2019 pseudo-code): with C-style truncation,
/// `x = (int)((p.x + offset)·scale) % 2` (likewise y, z), black when
/// `(x != y) != z`, else white.
pub fn checkerboard(p: Vec3, scale: f32, offset: f32, black: Vec3, white: Vec3) -> Vec3 {
    // `as i64` truncates towards zero like C's (int) cast (and saturates).
    let odd = |c: f32| ((c + offset) * scale) as i64 % 2 != 0;
    let (x, y, z) = (odd(p.x), odd(p.y), odd(p.z));
    if (x != y) != z { black } else { white }
}
