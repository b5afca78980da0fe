//! Discrete and piecewise-constant distributions for light and environment sampling.

use crate::math::lanes::{F32s, LANES};
use glam::Vec2;

/// Piecewise-constant density on [0, 1) with one bin per input weight.
/// Negative or non-finite weights count as zero; an all-zero input becomes uniform.
///
/// Sampling inverts the CDF. A guide table (the cutpoint method) narrows the
/// search to the bins of one of `2^k ≤ n` equal cells of `u`, so that a
/// sample usually costs one or two probes rather than `log₂ n` dependent,
/// mispredicted ones; it finds the same bin a binary search over the whole
/// CDF finds, so samples are unchanged to the bit.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    func: Vec<f32>,
    cdf: Vec<f32>,
    integral: f32,
    /// `guide[g]` = the bin a whole-CDF search finds for `u = g / cells`,
    /// for `g` in `0..=cells` (`cells = guide.len() − 1`, a power of two).
    guide: Vec<u32>,
}

impl Distribution1D {
    pub fn new(weights: &[f32]) -> Self {
        assert!(!weights.is_empty(), "Distribution1D needs at least one bin");
        let n = weights.len();
        let mut func: Vec<f32> = weights
            .iter()
            .map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 })
            .collect();
        let mut cdf = vec![0.0f32; n + 1];
        let mut acc = 0.0f64;
        for i in 0..n {
            acc += func[i] as f64 / n as f64;
            cdf[i + 1] = acc as f32;
        }
        let mut integral = acc as f32;
        if integral.is_nan() || integral <= 0.0 {
            func.iter_mut().for_each(|f| *f = 1.0);
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f32 / n as f32;
            }
            integral = 1.0;
        } else {
            for c in cdf.iter_mut() {
                *c /= integral;
            }
        }
        cdf[n] = 1.0;
        let guide = guide_table(&cdf);
        Distribution1D {
            func,
            cdf,
            integral,
            guide,
        }
    }

    pub fn len(&self) -> usize {
        self.func.len()
    }

    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// Integral of the (cleaned) weights over [0, 1): the mean weight.
    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// Bin index for `u` in [0, 1): the largest `i < n` with `cdf[i] ≤ u`,
    /// then past any zero-weight bins. The guide table brackets it; any `u`,
    /// NaN and out-of-range ones included, gives what [`search`] over the
    /// whole CDF gives.
    fn find(&self, u: f32) -> usize {
        let (lo, hi) = self.bracket(u);
        self.skip_zero_bins(search(&self.cdf, u, lo, hi))
    }

    /// The guide table's bracket `lo..hi` for `u`: `search` over it finds
    /// what it finds over the whole CDF.
    #[inline(always)]
    fn bracket(&self, u: f32) -> (usize, usize) {
        if !(u >= 0.0) {
            // The whole-CDF search stops at bin 0 for these (no `cdf[i] ≤ u`).
            return (0, 1);
        }
        let n = self.func.len();
        let cells = self.guide.len() - 1;
        // `cells` is a power of two, so `u · cells` is exact and the cell's
        // start `g / cells` is at most `u`: its bin is a lower bound, the next
        // cell's start's bin an upper one (the CDF is monotone; `u ≥ 1` is
        // clamped into the last cell, whose upper bound is bin `n − 1`).
        let g = ((u * cells as f32) as usize).min(cells - 1);
        let (lo, hi) = (self.guide[g] as usize, self.guide[g + 1] as usize);
        (lo, (hi + 1).min(n))
    }

    /// `i`, or the first bin after it with a nonzero weight (the last bin if none).
    fn skip_zero_bins(&self, mut i: usize) -> usize {
        while i + 1 < self.func.len() && self.func[i] == 0.0 {
            i += 1;
        }
        i
    }

    /// Continuous sample: `(x in [0,1), pdf(x), bin)`; the pdf is with respect to x.
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        self.continuous_in(self.find(u), u)
    }

    /// [`sample_continuous`](Self::sample_continuous) for each lane, to the
    /// bit: `(x, pdf, bin)`.
    #[inline(always)]
    pub fn sample_continuous_lanes(&self, u: F32s) -> (F32s, F32s, [u32; LANES]) {
        continuous_lanes(&[self; LANES], u)
    }

    /// The continuous sample of `u` in bin `i` (`find(u)`).
    #[inline(always)]
    fn continuous_in(&self, i: usize, u: f32) -> (f32, f32, usize) {
        let width = self.cdf[i + 1] - self.cdf[i];
        let du = if width > 0.0 {
            ((u - self.cdf[i]) / width).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let n = self.func.len() as f32;
        let x = ((i as f32 + du) / n).min(1.0 - f32::EPSILON);
        (x, self.func[i] / self.integral, i)
    }

    /// Discrete sample: `(bin, probability of that bin)`.
    pub fn sample_discrete(&self, u: f32) -> (usize, f32) {
        let i = self.find(u);
        (i, self.pmf(i))
    }

    /// Probability of picking bin `i` with `sample_discrete`.
    pub fn pmf(&self, i: usize) -> f32 {
        self.func[i] / (self.integral * self.func.len() as f32)
    }

    /// Density of `sample_continuous` at x in [0, 1).
    pub fn pdf(&self, x: f32) -> f32 {
        let n = self.func.len();
        let i = ((x * n as f32) as usize).min(n - 1);
        self.func[i] / self.integral
    }
}

/// `dists[k].sample_continuous(u[k])` for each lane `k`, to the bit.
///
/// The lanes search in lock step, one probe each per pass, so that their
/// loads (each lane's table may be a different one, and out of cache) are
/// in flight together rather than one lane's after another's.
#[inline(always)]
fn continuous_lanes(dists: &[&Distribution1D; LANES], u: F32s) -> (F32s, F32s, [u32; LANES]) {
    let mut lo = [0usize; LANES];
    let mut hi = [0usize; LANES];
    for k in 0..LANES {
        (lo[k], hi[k]) = dists[k].bracket(u.0[k]);
    }
    let mut open = true;
    while open {
        open = false;
        for k in 0..LANES {
            open |= search_step(&dists[k].cdf, u.0[k], &mut lo[k], &mut hi[k]);
        }
    }
    let (mut x, mut pdf, mut bin) = (F32s::splat(0.0), F32s::splat(0.0), [0u32; LANES]);
    for k in 0..LANES {
        let i = dists[k].skip_zero_bins(lo[k]);
        let (xk, pk, ik) = dists[k].continuous_in(i, u.0[k]);
        (x.0[k], pdf.0[k], bin[k]) = (xk, pk, ik as u32);
    }
    (x, pdf, bin)
}

/// The largest `i` in `lo..hi` with `cdf[i] ≤ u`, or `lo` if none, by
/// binary search; `cdf` must be non-decreasing.
fn search(cdf: &[f32], u: f32, mut lo: usize, mut hi: usize) -> usize {
    while search_step(cdf, u, &mut lo, &mut hi) {}
    lo
}

/// One halving of [`search`]'s bracket `lo..hi`; false (and nothing done)
/// once it holds one bin. The lock-step lanes take the same steps.
#[inline(always)]
fn search_step(cdf: &[f32], u: f32, lo: &mut usize, hi: &mut usize) -> bool {
    if *lo + 1 >= *hi {
        return false;
    }
    let mid = (*lo + *hi) / 2;
    if cdf[mid] <= u {
        *lo = mid
    } else {
        *hi = mid
    }
    true
}

/// The guide table of a CDF of `n + 1` entries: for the largest power of
/// two `2^k ≤ n` as the number of cells (about two bins a cell, and no more
/// memory than the CDF), the whole-CDF search's bin at each cell boundary
/// `g / 2^k`, `g = 0..=2^k`.
fn guide_table(cdf: &[f32]) -> Vec<u32> {
    let n = cdf.len() - 1;
    let cells = 1usize << (usize::BITS - 1 - n.leading_zeros());
    // One merge-like pass: the bins found at increasing boundaries increase.
    let mut guide = Vec::with_capacity(cells + 1);
    let mut i = 0usize;
    for g in 0..=cells {
        let u = g as f32 / cells as f32;
        while i + 1 < n && cdf[i + 1] <= u {
            i += 1;
        }
        guide.push(i as u32);
    }
    guide
}

/// Piecewise-constant density on [0,1)² from a row-major `width × height` grid
/// (row = v, column = u): a marginal over rows, a conditional per row.
#[derive(Clone, Debug)]
pub struct Distribution2D {
    conditional: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        assert_eq!(weights.len(), width * height);
        let conditional: Vec<Distribution1D> = (0..height)
            .map(|y| Distribution1D::new(&weights[y * width..(y + 1) * width]))
            .collect();
        let row_weights: Vec<f32> = conditional
            .iter()
            .enumerate()
            .map(|(y, c)| {
                if weights[y * width..(y + 1) * width].iter().any(|w| *w > 0.0) {
                    c.integral()
                } else {
                    0.0
                }
            })
            .collect();
        Distribution2D {
            conditional,
            marginal: Distribution1D::new(&row_weights),
        }
    }

    /// Sample `(uv, pdf(uv))`, the pdf with respect to area in [0,1)².
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (v, pdf_v, row) = self.marginal.sample_continuous(u.y);
        let (uu, pdf_u, _) = self.conditional[row].sample_continuous(u.x);
        (Vec2::new(uu, v), pdf_v * pdf_u)
    }

    /// [`sample`](Self::sample) for each lane, `u = (ux, uy)`, to the bit:
    /// `(u, v, pdf)`.
    #[inline(always)]
    pub fn sample_lanes(&self, ux: F32s, uy: F32s) -> (F32s, F32s, F32s) {
        let (v, pdf_v, rows) = self.marginal.sample_continuous_lanes(uy);
        // Rows are bins of the marginal, which has one per conditional.
        let rows = rows.map(|r| &self.conditional[(r as usize).min(self.conditional.len() - 1)]);
        let (u, pdf_u, _) = continuous_lanes(&rows, ux);
        (u, v, pdf_v * pdf_u)
    }

    /// Density of `sample` at `uv`.
    pub fn pdf(&self, uv: Vec2) -> f32 {
        let h = self.conditional.len();
        let row = ((uv.y * h as f32) as usize).min(h - 1);
        self.marginal.pdf(uv.y) * self.conditional[row].pdf(uv.x)
    }
}

/// Walker/Vose alias table: O(1) discrete sampling proportional to weights.
#[derive(Clone, Debug)]
pub struct AliasTable {
    prob: Vec<f32>,
    alias: Vec<u32>,
    pmf: Vec<f32>,
}

impl AliasTable {
    /// Weights must be finite and non-negative with a positive sum; otherwise uniform.
    pub fn new(weights: &[f32]) -> Self {
        assert!(!weights.is_empty(), "AliasTable needs at least one weight");
        let n = weights.len();
        let clean: Vec<f64> = weights
            .iter()
            .map(|&w| {
                if w.is_finite() && w > 0.0 {
                    w as f64
                } else {
                    0.0
                }
            })
            .collect();
        let sum: f64 = clean.iter().sum();
        let pmf: Vec<f64> = if sum > 0.0 {
            clean.iter().map(|w| w / sum).collect()
        } else {
            vec![1.0 / n as f64; n]
        };
        let mut scaled: Vec<f64> = pmf.iter().map(|p| p * n as f64).collect();
        let mut prob = vec![1.0f32; n];
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
            prob[s] = scaled[s] as f32;
            alias[s] = l as u32;
            scaled[l] -= 1.0 - scaled[s];
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        AliasTable {
            prob,
            alias,
            pmf: pmf.iter().map(|&p| p as f32).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.prob.len()
    }

    pub fn is_empty(&self) -> bool {
        self.prob.is_empty()
    }

    /// Picks an index for `u` in [0, 1); returns `(index, pmf(index))`.
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32) {
        let n = self.prob.len();
        let scaled = u * n as f32;
        let i = (scaled as usize).min(n - 1);
        let frac = scaled - i as f32;
        let j = if frac < self.prob[i] {
            i
        } else {
            self.alias[i] as usize
        };
        (j, self.pmf[j])
    }

    pub fn pmf(&self, i: usize) -> f32 {
        self.pmf[i]
    }

    /// [`sample`](Self::sample) for each of 16 lanes: `(indices, pmfs)`, bit
    /// for bit the scalar picks. The same formulas run lane-wise in separate
    /// passes (cells, table lookups), so that for small tables they compile
    /// to vector compares and selects rather than sixteen scalar picks (the
    /// vectorizer emits no gathers for the larger ones, which are read entry
    /// by entry).
    #[inline(always)]
    pub fn sample_lanes(&self, u: F32s) -> ([u32; LANES], F32s) {
        let Some(tables) = self.lane_tables() else {
            return self.sample_lanes_scalar(u);
        };
        let (cell, scaled) = tables.cells(u);
        let prob = tables.lookup(tables.prob, &cell);
        let alias = tables.aliases(&cell);
        let mut index = [0u32; LANES];
        for k in 0..LANES {
            let frac = scaled[k] - cell[k] as f32;
            index[k] = if frac < prob[k] { cell[k] } else { alias[k] };
        }
        let pmf = F32s(tables.lookup(tables.pmf, &index));
        (index, pmf)
    }

    /// [`sample_remapped`](Self::sample_remapped) for each of 16 lanes:
    /// `(indices, remapped numbers)`, bit for bit the scalar picks (as
    /// [`sample_lanes`](Self::sample_lanes)).
    #[inline(always)]
    pub fn sample_remapped_lanes(&self, u: F32s) -> ([u32; LANES], F32s) {
        let Some(tables) = self.lane_tables() else {
            return self.sample_remapped_lanes_scalar(u);
        };
        let (cell, scaled) = tables.cells(u);
        let prob = tables.lookup(tables.prob, &cell);
        let alias = tables.aliases(&cell);
        let mut index = [0u32; LANES];
        let mut remapped = F32s::splat(0.0);
        for k in 0..LANES {
            let frac = (scaled[k] - cell[k] as f32).clamp(0.0, 1.0);
            let p = prob[k];
            let (j, r) = if frac < p {
                (cell[k], frac / p)
            } else {
                (alias[k], (frac - p) / (1.0 - p))
            };
            index[k] = j;
            remapped.0[k] = if r.is_finite() {
                r.clamp(0.0, 1.0 - f32::EPSILON)
            } else {
                0.5
            };
        }
        (index, remapped)
    }

    /// The tables as equal-length slices with 32-bit indices, for the lane
    /// picks; `None` for a table too long for 32-bit indices.
    #[inline(always)]
    fn lane_tables(&self) -> Option<LaneTables<'_>> {
        let n = self.prob.len();
        if n == 0 || n > u32::MAX as usize || self.alias.len() < n || self.pmf.len() < n {
            return None;
        }
        Some(LaneTables {
            prob: &self.prob[..n],
            alias: &self.alias[..n],
            pmf: &self.pmf[..n],
            last: (n - 1) as u32,
        })
    }

    fn sample_lanes_scalar(&self, u: F32s) -> ([u32; LANES], F32s) {
        let mut index = [0u32; LANES];
        let mut pmf = F32s::splat(0.0);
        for ((j, p), &u) in index.iter_mut().zip(&mut pmf.0).zip(&u.0) {
            let (i, q) = self.sample(u);
            (*j, *p) = (i as u32, q);
        }
        (index, pmf)
    }

    fn sample_remapped_lanes_scalar(&self, u: F32s) -> ([u32; LANES], F32s) {
        let mut index = [0u32; LANES];
        let mut remapped = F32s::splat(0.0);
        for ((j, r), &u) in index.iter_mut().zip(&mut remapped.0).zip(&u.0) {
            let (i, _, q) = self.sample_remapped(u);
            (*j, *r) = (i as u32, q);
        }
        (index, remapped)
    }

    /// Like [`sample`](Self::sample), and also returns `u` remapped to a fresh
    /// uniform number in [0, 1) (independent of the pick), so one random number
    /// can choose an index and then drive a continuous sample.
    #[inline]
    pub fn sample_remapped(&self, u: f32) -> (usize, f32, f32) {
        let n = self.prob.len();
        let scaled = u * n as f32;
        let i = (scaled as usize).min(n - 1);
        let frac = (scaled - i as f32).clamp(0.0, 1.0);
        let p = self.prob[i];
        let (j, r) = if frac < p {
            (i, frac / p)
        } else {
            (self.alias[i] as usize, (frac - p) / (1.0 - p))
        };
        let r = if r.is_finite() {
            r.clamp(0.0, 1.0 - f32::EPSILON)
        } else {
            0.5
        };
        (j, self.pmf[j], r)
    }
}

/// An [`AliasTable`]'s three tables, of one length `last + 1 ≥ 1`.
struct LaneTables<'a> {
    prob: &'a [f32],
    alias: &'a [u32],
    pmf: &'a [f32],
    last: u32,
}

// Indexed loops over the lanes are the form the vectorizer reads best.
#[allow(clippy::needless_range_loop)]
impl LaneTables<'_> {
    /// Each lane's cell `min(⌊u·n⌋, n − 1)` (saturating, NaN to 0, as the
    /// scalar `as usize`) and `u·n`.
    #[inline(always)]
    fn cells(&self, u: F32s) -> ([u32; LANES], [f32; LANES]) {
        let n = self.prob.len() as f32;
        let mut scaled = [0f32; LANES];
        for k in 0..LANES {
            scaled[k] = u.0[k] * n;
        }
        let mut cell = [0u32; LANES];
        if self.prob.len() <= SELECT_LOOKUP_MAX {
            // The same cell found in floats (exact: n − 1 < 2²⁴), then matched
            // to its index: the saturating float-to-integer cast does not
            // vectorize. Negative and NaN go to 0, as the cast sends them.
            let top = self.last as f32;
            let mut floor = [0f32; LANES];
            for k in 0..LANES {
                let x = if scaled[k] >= 0.0 { scaled[k] } else { 0.0 };
                floor[k] = x.min(top).floor();
            }
            for j in 1..=self.last {
                for k in 0..LANES {
                    cell[k] = if floor[k] == j as f32 { j } else { cell[k] };
                }
            }
        } else {
            for k in 0..LANES {
                // `as u32` saturates as `as usize` does, and the cell is
                // clamped below 2³² either way: both give the scalar's cell.
                cell[k] = (scaled[k] as u32).min(self.last);
            }
        }
        (cell, scaled)
    }

    /// `table[cell[k]]` for every lane (cells are at most `last`, and
    /// `table` has `last + 1` entries). Small tables are read by compares and
    /// selects, which vectorize; larger ones entry by entry.
    #[inline(always)]
    fn lookup<T: Copy + Default>(&self, table: &[T], cell: &[u32; LANES]) -> [T; LANES] {
        let mut r = [table.first().copied().unwrap_or_default(); LANES];
        if table.len() <= SELECT_LOOKUP_MAX {
            for (j, &t) in (0u32..).zip(table).skip(1) {
                for k in 0..LANES {
                    r[k] = if cell[k] == j { t } else { r[k] };
                }
            }
        } else {
            for k in 0..LANES {
                r[k] = table[(cell[k] as usize).min(table.len() - 1)];
            }
        }
        r
    }

    /// The aliases of the lanes' cells (clamped into the table: aliases always are).
    #[inline(always)]
    fn aliases(&self, cell: &[u32; LANES]) -> [u32; LANES] {
        self.lookup(self.alias, cell).map(|a| a.min(self.last))
    }
}

/// Tables of at most this many entries are read lane-wise by selects
/// ([`LaneTables::lookup`]): one compare and blend per entry beats sixteen
/// scalar loads where the vectorizer emits no gathers.
const SELECT_LOOKUP_MAX: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rng;

    /// The lane-wise picks give exactly the scalar picks, lane by lane.
    #[test]
    fn lane_picks_equal_scalar_picks() {
        let tables = [
            AliasTable::new(&[1.0, 0.0, 3.0, 6.0, 0.5, 2.5, 1e-8]),
            AliasTable::new(&[2.0]),
            AliasTable::new(&[1.0, 3.0]),
            AliasTable::new(&[0.0, 0.0, 0.0]),
            AliasTable::new(&[1e30, 1e-30, f32::NAN, 5.0, 1.0]),
            // Longer than the select lookup takes: read entry by entry.
            AliasTable::new(&(0..21).map(|i| ((i * 7) % 5) as f32).collect::<Vec<_>>()),
            AliasTable::new(&[1.0; 9]),
        ];
        let mut rng = Rng::new(4, 9);
        for (round, t) in (0..2500).zip(tables.iter().cycle()) {
            let mut u = F32s::splat(0.0);
            for l in 0..LANES {
                u.0[l] = rng.next_f32();
            }
            u.0[0] = 0.0;
            u.0[1] = 1.0 - f32::EPSILON / 2.0;
            // Numbers a caller should never pass still pick as the scalar code does.
            if round % 3 == 0 {
                u.0[2] = f32::NAN;
                u.0[3] = 1.0;
                u.0[4] = -0.25;
                u.0[5] = 7.5;
                u.0[6] = f32::INFINITY;
                u.0[7] = -f32::INFINITY;
                u.0[8] = 1e20;
            }
            let (idx, pmf) = t.sample_lanes(u);
            let (ridx, r) = t.sample_remapped_lanes(u);
            let (scalar_idx, _) = t.sample_lanes_scalar(u);
            for l in 0..LANES {
                let (j, p) = t.sample(u.0[l]);
                assert_eq!((idx[l] as usize, pmf.0[l].to_bits()), (j, p.to_bits()));
                let (j, _, q) = t.sample_remapped(u.0[l]);
                assert_eq!((ridx[l] as usize, r.0[l].to_bits()), (j, q.to_bits()));
                assert_eq!(scalar_idx[l] as usize, t.sample(u.0[l]).0);
            }
        }
    }

    #[test]
    fn alias_table_matches_weights() {
        let w = [1.0, 0.0, 3.0, 6.0];
        let t = AliasTable::new(&w);
        let mut counts = [0usize; 4];
        let mut rng = Rng::new(1, 2);
        let n = 200_000;
        for _ in 0..n {
            let (i, p) = t.sample(rng.next_f32());
            assert!((p - w[i] / 10.0).abs() < 1e-6);
            counts[i] += 1;
        }
        assert_eq!(counts[1], 0);
        for i in 0..4 {
            assert!((counts[i] as f32 / n as f32 - w[i] / 10.0).abs() < 0.005);
        }
    }

    /// The guide table finds the bins a binary search over the whole CDF
    /// finds, for peaked, sparse, tiny and uniform distributions, at random
    /// numbers, cell boundaries, CDF values and out-of-range numbers; the
    /// lane-wise samples are the scalar ones to the bit.
    #[test]
    #[allow(clippy::needless_range_loop)] // k indexes four lane arrays
    fn guided_search_finds_the_whole_cdf_searchs_bins() {
        let mut rng = Rng::new(7, 3);
        let mut dists = vec![
            vec![1.0],
            vec![0.0, 0.0, 5.0],
            vec![5.0, 0.0, 0.0],
            vec![0.0; 7],
            vec![1e-30, 1.0, 1e-30, 0.0, 1e-45],
        ];
        for n in [2usize, 3, 17, 64, 100, 1000, 1025] {
            // A sun: one bin holds nearly everything, many cells fall in it.
            let mut sun: Vec<f32> = (0..n).map(|_| rng.next_f32() * 1e-3).collect();
            sun[n / 3] = 1e6;
            dists.push(sun);
            // Sparse: mostly zero bins.
            dists.push(
                (0..n)
                    .map(|_| {
                        let x = rng.next_f32();
                        if x < 0.8 { 0.0 } else { x }
                    })
                    .collect(),
            );
            dists.push((0..n).map(|_| rng.next_f32()).collect());
        }
        for w in &dists {
            let d = Distribution1D::new(w);
            let whole = |u: f32| d.skip_zero_bins(search(&d.cdf, u, 0, d.len()));
            let cells = (d.guide.len() - 1) as f32;
            let mut us: Vec<f32> = (0..2000).map(|_| rng.next_f32()).collect();
            us.extend(d.cdf.iter().flat_map(|&c| [c, c.next_up(), c.next_down()]));
            us.extend((0..=cells as usize).map(|g| g as f32 / cells));
            us.extend([0.0, -0.0, 1.0 - f32::EPSILON / 2.0, 1.0, 7.5, f32::INFINITY]);
            us.extend([-1e-30, -1.0, f32::NEG_INFINITY, f32::NAN]);
            for u in &us {
                assert_eq!(d.find(*u), whole(*u), "u = {u:e}, weights {w:?}");
            }
            for chunk in us.chunks(LANES) {
                let mut u = F32s::splat(0.5);
                u.0[..chunk.len()].copy_from_slice(chunk);
                let (x, pdf, bin) = d.sample_continuous_lanes(u);
                for k in 0..LANES {
                    let (sx, spdf, sbin) = d.sample_continuous(u.0[k]);
                    assert_eq!(
                        (x.0[k].to_bits(), pdf.0[k].to_bits(), bin[k] as usize),
                        (sx.to_bits(), spdf.to_bits(), sbin),
                        "u = {:e}",
                        u.0[k]
                    );
                }
            }
        }
    }

    #[test]
    fn distribution1d_pdf_integrates_and_matches() {
        let d = Distribution1D::new(&[0.0, 2.0, 1.0, 0.0, 5.0]);
        let mut rng = Rng::new(4, 4);
        for _ in 0..10_000 {
            let (x, pdf, i) = d.sample_continuous(rng.next_f32());
            assert!(pdf > 0.0 && (d.pdf(x) - pdf).abs() < 1e-5, "x={x} i={i}");
        }
        let integral: f32 = (0..1000)
            .map(|k| d.pdf((k as f32 + 0.5) / 1000.0) / 1000.0)
            .sum();
        assert!((integral - 1.0).abs() < 1e-3);
    }

    #[test]
    fn distribution2d_consistent() {
        let w: Vec<f32> = (0..12).map(|i| (i % 5) as f32).collect();
        let d = Distribution2D::new(&w, 4, 3);
        let mut rng = Rng::new(5, 5);
        for _ in 0..10_000 {
            let (uv, pdf) = d.sample(rng.next_2d());
            assert!(pdf > 0.0 && (d.pdf(uv) - pdf).abs() < 1e-4 * pdf.max(1.0));
        }
        // The lane-wise samples are the scalar ones to the bit.
        for _ in 0..500 {
            let (mut ux, mut uy) = (F32s::splat(0.0), F32s::splat(0.0));
            for k in 0..LANES {
                (ux.0[k], uy.0[k]) = (rng.next_f32(), rng.next_f32());
            }
            let (u, v, pdf) = d.sample_lanes(ux, uy);
            for k in 0..LANES {
                let (uv, p) = d.sample(Vec2::new(ux.0[k], uy.0[k]));
                let lane = (u.0[k].to_bits(), v.0[k].to_bits(), pdf.0[k].to_bits());
                assert_eq!(lane, (uv.x.to_bits(), uv.y.to_bits(), p.to_bits()));
            }
        }
    }
}

#[cfg(test)]
mod remap_tests {
    use super::*;
    use crate::math::Rng;

    /// `sample_remapped` picks like `sample` and returns a uniform remainder.
    #[test]
    fn alias_remap_is_uniform_and_picks_by_weight() {
        let w = [0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.125, 0.125];
        let sum: f32 = w.iter().sum();
        let t = AliasTable::new(&w);
        let mut rng = Rng::new(8, 1);
        let n = 400_000;
        let mut counts = [0usize; 10];
        let mut hist = [0usize; 10];
        for _ in 0..n {
            let u = rng.next_f32();
            let (i, p, r) = t.sample_remapped(u);
            assert_eq!((i, p), t.sample(u));
            counts[i] += 1;
            hist[((r * 10.0) as usize).min(9)] += 1;
        }
        for i in 0..10 {
            let f = counts[i] as f32 / n as f32;
            assert!((f - w[i] / sum).abs() < 0.004, "{i}: {f} vs {}", w[i] / sum);
            assert!((hist[i] as f32 / n as f32 - 0.1).abs() < 0.004, "{hist:?}");
        }
    }
}
