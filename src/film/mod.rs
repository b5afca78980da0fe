//! The image being rendered, tone mapping and output files.
//!
//! - [`accumulate`]: per-pixel weighted sums of radiance samples (box or Gaussian filter).
//! - [`tonemap`]: the Photographic TMO, saturation, clamping and gamma → 8-bit.
//! - [`output`]: PNG / EXR / HDR files, each written atomically.
//!
//! A camera's `<Tonemap>` (2019 hw5, 2022 hw5):
//!
//! ```xml
//! <Tonemap>
//!     <TMO>Photographic</TMO>
//!     <TMOOptions>0.18 1</TMOOptions> <!-- key, burn-out percent -->
//!     <Saturation>1.0</Saturation>
//!     <Gamma>2.2</Gamma>               <!-- or sRGB -->
//! </Tonemap>
//! ```

pub mod accumulate;
pub mod output;
pub mod tonemap;

pub use accumulate::{Film, FilmTile, Filter, PixelSums};
pub use output::{OutputError, write_image};

/// Display gamma applied after tone mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gamma {
    Power(f32),
    Srgb,
}

impl Gamma {
    /// Encodes a linear display value `x` in `[0, 1]` (clamped first) to `[0, 1]`:
    /// `x^(1/g)` for a power gamma (`g ≤ 0` or non-finite behaves as 1), the
    /// piecewise IEC 61966-2-1 curve for sRGB.
    pub fn encode(self, x: f32) -> f32 {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        match self {
            Gamma::Power(g) if g.is_finite() && g > 0.0 && g != 1.0 => x.powf(1.0 / g),
            Gamma::Power(_) => x,
            Gamma::Srgb => {
                if x <= 0.003_130_8 {
                    12.92 * x
                } else {
                    1.055 * x.powf(1.0 / 2.4) - 0.055
                }
            }
        }
    }
}

/// A camera's `<Tonemap>`: the Photographic TMO (global Reinhard).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tonemap {
    /// Key value `a` (TMOOptions first number, typically 0.18).
    pub key: f32,
    /// Percentage of the brightest pixels that burn out (TMOOptions second number).
    pub burn_percent: f32,
    pub saturation: f32,
    pub gamma: Gamma,
}
