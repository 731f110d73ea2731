//! Multi-level cell grid for polydisperse spheres, after Ogarko & Luding (2012), "A fast
//! multilevel algorithm for contact detection of arbitrarily polydisperse objects",
//! Comput. Phys. Commun. 183:931–936.
//!
//! Level k has cells of size `h_k = (d_min + skin) 2^k`, the last one `d_max + skin`; a
//! sphere lives in the finest level whose cells fit `2R + skin`. A sphere searches its own
//! level (half: only partners of larger index) and all **coarser** levels, over the cells
//! covering `x ± (R + R_max(level) + skin)`; since cells of a coarser level are at least as
//! large as that extent, each search visits at most 3×3×3 cells, and a cross-level pair is
//! found exactly once, from its smaller sphere. With a 10:1 size ratio the small spheres
//! never scan the large cells' worth of small cells, which is what makes a single grid sized by
//! the largest sphere slow.
//!
//! Binning sorts particles by (level, cell) with a stable counting sort; the world applies
//! that permutation to the particle columns (spatial sorting for cache locality), so cell
//! contents are contiguous index ranges.

use glam::DVec3;

use super::Periodicity;
use crate::rounding::floor;

/// One level of the grid (cells index the particles after the sort permutation).
#[derive(Clone, Debug, Default)]
pub struct GridLevel {
    /// Cell size per axis.
    pub h: DVec3,
    /// 1 / h.
    pub inv_h: DVec3,
    /// Grid origin.
    pub origin: DVec3,
    /// Cells per axis.
    pub n: [i64; 3],
    /// Axis periodic?
    pub periodic: [bool; 3],
    /// Largest radius in the level.
    pub r_max: f64,
    /// First particle (sorted index) of the level.
    pub first: u32,
    /// One past the last particle.
    pub end: u32,
    /// Prefix sums: particles of cell c are `cell_start[c]..cell_start[c+1]` (sorted indices).
    pub cell_start: Vec<u32>,
}

/// The grid levels and the binning of the particles.
#[derive(Clone, Debug, Default)]
pub struct MultiLevelGrid {
    /// Levels, finest first.
    pub levels: Vec<GridLevel>,
    /// Level of each particle, by particle index.
    pub level_of: Vec<u8>,
    /// Particle index of each cell slot (identity once the particles are sorted).
    pub order: Vec<u32>,
    cell_of: Vec<u32>,
    level_tmp: Vec<u8>,
}

/// Nominal cell sizes: `(d_min + skin) 2^k` below `d_max + skin`, then `d_max + skin`.
pub fn level_sizes(r_min: f64, r_max: f64, skin: f64) -> Vec<f64> {
    let hmax = 2.0 * r_max + skin;
    let mut h = Vec::new();
    let mut x = 2.0 * r_min + skin;
    while x < hmax * (1.0 - 1e-9) && h.len() < 15 {
        h.push(x);
        x *= 2.0;
    }
    h.push(hmax);
    h
}

impl MultiLevelGrid {
    /// Bin the particles; writes the sorting permutation (`perm[k]` = old index of new index k).
    /// Positions must already be wrapped into the periodic box.
    pub fn bin(&mut self, pos: &[DVec3], radius: &[f64], skin: f64, per: &Periodicity, perm: &mut Vec<u32>) {
        let n = pos.len();
        perm.clear();
        self.levels.clear();
        self.level_of.clear();
        if n == 0 {
            self.order.clear();
            self.level_tmp.clear();
            return;
        }
        let (mut rmin, mut rmax) = (f64::INFINITY, 0.0f64);
        for &r in radius {
            rmin = rmin.min(r);
            rmax = rmax.max(r);
        }
        let sizes = level_sizes(rmin, rmax, skin);
        self.level_tmp.clear();
        self.level_tmp.extend(radius.iter().map(|&r| {
            let need = 2.0 * r + skin;
            sizes.iter().position(|&h| h >= need * (1.0 - 1e-12)).unwrap_or(sizes.len() - 1) as u8
        }));
        self.cell_of.resize(n, 0);
        let mut first = 0u32;
        for (lev, &hnom) in sizes.iter().enumerate() {
            let members = || (0..n).filter(|&i| self.level_tmp[i] as usize == lev);
            let count = members().count();
            if count == 0 {
                continue;
            }
            let mut lo = DVec3::splat(f64::INFINITY);
            let mut hi = DVec3::splat(f64::NEG_INFINITY);
            let mut r_max = 0.0f64;
            for i in members() {
                lo = lo.min(pos[i]);
                hi = hi.max(pos[i]);
                r_max = r_max.max(radius[i]);
            }
            let mut hn = hnom;
            let cap = (8 * count).max(4096) as i64;
            let mut g = loop {
                let mut g = GridLevel { r_max, first, end: first + count as u32, ..Default::default() };
                for a in 0..3 {
                    if let Some((plo, phi)) = per.range(a) {
                        let l = phi - plo;
                        let m = ((l / hn).floor() as i64).max(1);
                        g.n[a] = m;
                        g.h[a] = l / m as f64;
                        g.origin[a] = plo;
                        g.periodic[a] = true;
                    } else {
                        g.h[a] = hn;
                        g.origin[a] = lo[a];
                        g.n[a] = (((hi[a] - lo[a]) / hn).floor() as i64 + 1).max(1);
                    }
                }
                if g.n[0] * g.n[1] * g.n[2] <= cap {
                    break g;
                }
                hn *= 1.26;
            };
            g.inv_h = DVec3::ONE / g.h;
            let ncell = (g.n[0] * g.n[1] * g.n[2]) as usize;
            g.cell_start = vec![0u32; ncell + 1];
            for i in members() {
                let c = g.cell_index(pos[i]);
                self.cell_of[i] = c as u32;
                g.cell_start[c + 1] += 1;
            }
            let mut acc = first;
            for c in 0..ncell {
                let k = g.cell_start[c + 1];
                g.cell_start[c] = acc;
                acc += k;
            }
            g.cell_start[ncell] = acc;
            // Stable counting sort into perm.
            perm.resize(first as usize + count, 0);
            let mut fill: Vec<u32> = g.cell_start[..ncell].to_vec();
            for i in members() {
                let c = self.cell_of[i] as usize;
                perm[fill[c] as usize] = i as u32;
                fill[c] += 1;
            }
            while self.levels.len() < lev {
                // keep level indices aligned with `sizes` (empty levels)
                self.levels.push(GridLevel { first, end: first, ..Default::default() });
            }
            self.levels.push(g);
            first += count as u32;
        }
        self.level_of.clear();
        self.level_of.extend_from_slice(&self.level_tmp);
        self.order.clear();
        self.order.extend_from_slice(perm);
    }

    /// The caller has reordered the particles: old index `o` is now `inv[o]` (indices of the
    /// last [`Self::bin`] are old indices).
    pub fn remap(&mut self, inv: &[u32]) {
        for o in self.order.iter_mut() {
            *o = inv[*o as usize];
        }
        self.level_of.resize(self.level_tmp.len(), 0);
        for (old, &l) in self.level_tmp.iter().enumerate() {
            self.level_of[inv[old] as usize] = l;
        }
    }

    /// Visit the candidates of particle `p` (position `x`, radius `r`): calls
    /// `f(q, shift_code)` for each particle `q` of the same level with `q > p` and every
    /// particle of a coarser level in the cells covering `x ± (r + R_max + skin)`.
    /// `shift_code` follows [`Periodicity::shift_table`] for `d = x_p − x_q + shift`.
    #[inline]
    pub fn for_candidates(&self, p: usize, x: DVec3, r: f64, skin: f64, mut f: impl FnMut(usize, u8)) {
        let lp = self.level_of[p] as usize;
        for (lev, g) in self.levels.iter().enumerate().skip(lp) {
            if g.first == g.end {
                continue;
            }
            let e = r + g.r_max + skin;
            let mut lo = [0i64; 3];
            let mut hi = [0i64; 3];
            for a in 0..3 {
                let l = floor((x[a] - e - g.origin[a]) * g.inv_h[a]);
                let h = floor((x[a] + e - g.origin[a]) * g.inv_h[a]);
                if g.periodic[a] {
                    // an extent beyond the box or not finite (only from corrupt input: a sane
                    // search covers at most three cells) visits every cell once
                    (lo[a], hi[a]) = if h - l < (g.n[a] + 2) as f64 { (l as i64, h as i64) } else { (0, g.n[a] - 1) };
                } else {
                    lo[a] = (l as i64).max(0);
                    hi[a] = (h as i64).min(g.n[a] - 1);
                }
            }
            let same = lev == lp;
            for iz in lo[2]..=hi[2] {
                let cz = iz; // z is never periodic
                for iy in lo[1]..=hi[1] {
                    let (cy, sy) = if g.periodic[1] { (iy.rem_euclid(g.n[1]), iy.div_euclid(g.n[1])) } else { (iy, 0) };
                    for ix in lo[0]..=hi[0] {
                        let (cx, sx) =
                            if g.periodic[0] { (ix.rem_euclid(g.n[0]), ix.div_euclid(g.n[0])) } else { (ix, 0) };
                        // q's image sits at x_q + s L, so d = x_p − x_q − s L: shift = −s.
                        let code = ((1 - sx) + 3 * (1 - sy)) as u8;
                        let c = ((cz * g.n[1] + cy) * g.n[0] + cx) as usize;
                        let (s, t) = (g.cell_start[c] as usize, g.cell_start[c + 1] as usize);
                        for &q in &self.order[s..t] {
                            let q = q as usize;
                            if !same || q > p {
                                f(q, code);
                            }
                        }
                    }
                }
            }
        }
    }
}

impl GridLevel {
    #[inline]
    fn cell_index(&self, x: DVec3) -> usize {
        let mut c = [0i64; 3];
        for a in 0..3 {
            c[a] = (floor((x[a] - self.origin[a]) * self.inv_h[a]) as i64).clamp(0, self.n[a] - 1);
        }
        ((c[2] * self.n[1] + c[1]) * self.n[0] + c[0]) as usize
    }
}
