//! Verlet half pair list with per-pair contact history.
//!
//! Pairs are generated in a fixed order (by sorted index of the searching particle, then
//! level and cell order), in parallel chunks concatenated in chunk order, so the list is the
//! same on any number of threads. Each pair is stored with the smaller id first.
//! Per pair: indices, image shift code, R*, m* (precomputed at build, m* = 1/(1/m_a + 1/m_b)
//! so a fixed partner gives m* = m_other), and the index of the material pair constants.

use glam::DVec3;
use rayon::prelude::*;

use super::{MultiLevelGrid, Periodicity};

/// One listed pair. `d = x[a] − x[b] + shift[shift_code]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Pair {
    /// First particle (smaller id).
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Effective radius R*.
    pub r_eff: f64,
    /// Effective mass m*.
    pub m_eff: f64,
    /// Index into the material table's pair constants.
    pub coeff: u32,
    /// Image shift code (see [`Periodicity::shift_table`]).
    pub shift: u8,
}

/// History of a contact in transit between two lists (indices in the new numbering).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Carried {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Tangential displacement.
    pub shear: DVec3,
    /// Rolling (EPSD2) torque.
    pub roll: DVec3,
}

/// The pair list and its history columns.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    /// Pairs.
    pub pairs: Vec<Pair>,
    /// Tangential history per pair (zero when not in contact).
    pub shear: Vec<DVec3>,
    /// Rolling history per pair.
    pub roll: Vec<DVec3>,
    /// Incidence lists for the deterministic parallel gather: particle p's contributions are
    /// `inc[inc_start[p]..inc_start[p+1]]`, each `(k << 1) | (p is b)`, in increasing pair k.
    pub inc_start: Vec<u32>,
    /// See `inc_start`.
    pub inc: Vec<u32>,
    chunk_out: Vec<Vec<Pair>>,
}

/// Particle columns the builder needs (sorted order).
pub struct BuildInput<'a> {
    /// Positions (wrapped).
    pub pos: &'a [DVec3],
    /// Radii.
    pub radius: &'a [f64],
    /// Inverse masses.
    pub inv_mass: &'a [f64],
    /// Ids.
    pub id: &'a [u64],
    /// Materials.
    pub material: &'a [u16],
    /// Number of materials (pair constant index = mi * n + mj).
    pub n_materials: usize,
}

const BUILD_CHUNK: usize = 1024;

impl PairList {
    /// Build the pairs within `R_a + R_b + skin`.
    pub fn build(&mut self, grid: &MultiLevelGrid, inp: &BuildInput<'_>, skin: f64, per: &Periodicity) {
        let n = inp.pos.len();
        let shifts = per.shift_table();
        let nchunks = n.div_ceil(BUILD_CHUNK);
        self.chunk_out.resize_with(nchunks, Vec::new);
        self.chunk_out.par_iter_mut().enumerate().for_each(|(ci, out)| {
            out.clear();
            let end = ((ci + 1) * BUILD_CHUNK).min(n);
            for p in ci * BUILD_CHUNK..end {
                let xp = inp.pos[p];
                let rp = inp.radius[p];
                grid.for_candidates(p, xp, rp, skin, |q, code| {
                    let d = xp - inp.pos[q] + shifts[code as usize];
                    let cut = rp + inp.radius[q] + skin;
                    if d.length_squared() < cut * cut {
                        let (a, b, code) = if inp.id[p] < inp.id[q] { (p, q, code) } else { (q, p, 8 - code) };
                        let (ra, rb) = (inp.radius[a], inp.radius[b]);
                        out.push(Pair {
                            a: a as u32,
                            b: b as u32,
                            r_eff: ra * rb / (ra + rb),
                            m_eff: 1.0 / (inp.inv_mass[a] + inp.inv_mass[b]),
                            coeff: (inp.material[a] as usize * inp.n_materials + inp.material[b] as usize) as u32,
                            shift: code,
                        });
                    }
                });
            }
        });
        self.pairs.clear();
        for c in &self.chunk_out {
            self.pairs.extend_from_slice(c);
        }
        self.shear.clear();
        self.shear.resize(self.pairs.len(), DVec3::ZERO);
        self.roll.clear();
        self.roll.resize(self.pairs.len(), DVec3::ZERO);
        self.inc_start.clear();
        self.inc.clear();
    }

    /// Pairs with a non-zero history, in the current numbering.
    pub fn extract_history(&self, out: &mut Vec<Carried>) {
        out.clear();
        for (k, p) in self.pairs.iter().enumerate() {
            let (s, r) = (self.shear[k], self.roll[k]);
            if s != DVec3::ZERO || r != DVec3::ZERO {
                out.push(Carried { a: p.a, b: p.b, shear: s, roll: r });
            }
        }
    }

    /// Put carried histories back on the matching pairs of a freshly built list
    /// (`n` particles). Contacts whose pair is no longer listed are dropped (they had separated).
    pub fn attach_history(&mut self, carried: &[Carried], n: usize) {
        if carried.is_empty() {
            return;
        }
        // Bucket the carried contacts by a (counting sort, stable).
        let mut start = vec![0u32; n + 1];
        for c in carried {
            start[c.a as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut bucket = vec![0u32; carried.len()];
        for (k, c) in carried.iter().enumerate() {
            bucket[fill[c.a as usize] as usize] = k as u32;
            fill[c.a as usize] += 1;
        }
        for (k, p) in self.pairs.iter().enumerate() {
            let (s, e) = (start[p.a as usize] as usize, start[p.a as usize + 1] as usize);
            for &ci in &bucket[s..e] {
                let c = &carried[ci as usize];
                if c.b == p.b {
                    self.shear[k] = c.shear;
                    self.roll[k] = c.roll;
                    break;
                }
            }
        }
    }

    /// Build the incidence lists used by the parallel gather.
    pub fn build_incidence(&mut self, n: usize) {
        self.inc_start.clear();
        self.inc_start.resize(n + 1, 0);
        for p in &self.pairs {
            self.inc_start[p.a as usize + 1] += 1;
            self.inc_start[p.b as usize + 1] += 1;
        }
        for i in 0..n {
            self.inc_start[i + 1] += self.inc_start[i];
        }
        self.inc.clear();
        self.inc.resize(2 * self.pairs.len(), 0);
        let mut fill: Vec<u32> = self.inc_start[..n].to_vec();
        for (k, p) in self.pairs.iter().enumerate() {
            let k = k as u32;
            self.inc[fill[p.a as usize] as usize] = k << 1;
            fill[p.a as usize] += 1;
            self.inc[fill[p.b as usize] as usize] = (k << 1) | 1;
            fill[p.b as usize] += 1;
        }
    }
}
