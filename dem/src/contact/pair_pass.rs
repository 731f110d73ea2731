//! The pair pass: the contact forces of the listed pairs of one group, added straight into
//! their two particles (forces and torques), with the pairs' tangential and rolling histories.
//!
//! A group is run in batches: first a cheap distance pass that stages the touching pairs as
//! columns (no unpredictable branch), then the contact law on those only. Groups of one phase
//! touch disjoint particles ([`crate::neighbor::blocks`]), so they may run on several threads
//! at once ([`crate::parallel::run_evaluation`]).

use glam::DVec3;

use crate::contact::lanes::{Real, V3};
use crate::contact::{self, Coeffs, ROLL_EPSD2};
use crate::neighbor::{Pair, PairConst};
use crate::parallel::SendPtr;

// SAFETY: shared between the threads of one evaluation; all writes are disjoint (see run_group).
unsafe impl Sync for PairPass<'_> {}

/// Everything the pair kernel reads, and raw pointers to what it writes.
pub(crate) struct PairPass<'a> {
    pub(crate) x: &'a [DVec3],
    pub(crate) v: *mut DVec3,
    pub(crate) w: *mut DVec3,
    pub(crate) rad: &'a [f64],
    pub(crate) coeffs: &'a [contact::PairCoeffs],
    pub(crate) shifts: &'a [DVec3; 9],
    pub(crate) dt: f64,
    pub(crate) force: SendPtr<DVec3>,
    pub(crate) torque: SendPtr<DVec3>,
    pub(crate) pairs: &'a [Pair],
    pub(crate) consts: &'a [PairConst],
    pub(crate) shear: SendPtr<DVec3>,
    pub(crate) roll: SendPtr<DVec3>,
    pub(crate) has_hist: SendPtr<u8>,
    pub(crate) group_start: &'a [usize],
}

/// (no unpredictable branch), then the contact law on those only.
const BATCH: usize = 64;

/// Touching pairs of a batch, staged as columns.
struct Stage {
    k: [u32; BATCH],
    dx: [f64; BATCH],
    dy: [f64; BATCH],
    dz: [f64; BATCH],
    rsq: [f64; BATCH],
}

impl PairPass<'_> {
    /// Forces of the pairs of group `g`, added straight into their particles.
    ///
    /// # Safety
    /// No other thread may at the same time run a group sharing a particle or a pair with `g`
    /// (guaranteed for groups of one phase, see `neighbor::blocks`); all pair indices are
    /// < the particle count (the list is rebuilt whenever it changes).
    #[inline(never)]
    pub(crate) unsafe fn run_group<const F: bool, const R: u8, const C: bool>(&self, g: usize) {
        let (s, e) = (self.group_start[g], self.group_start[g + 1]);
        let mut st = Stage { k: [0; BATCH], dx: [0.0; BATCH], dy: [0.0; BATCH], dz: [0.0; BATCH], rsq: [0.0; BATCH] };
        let mut base = s;
        while base < e {
            let m = BATCH.min(e - base);
            let nt = unsafe { self.distance_range::<F, R>(base, base + m, &mut st) };
            for t in 0..nt {
                unsafe { self.contact_one::<F, R, C>(&st, t) };
            }
            base += m;
        }
    }

    /// Distance test of pairs `from..to` (at most [`BATCH`]), staging the touching ones;
    /// returns how many. Resets the history of pairs that separated. Every pair is written to
    /// the next free slot and the count moves on only if it touches: no branch to mispredict.
    #[inline(always)]
    unsafe fn distance_range<const F: bool, const R: u8>(&self, from: usize, to: usize, st: &mut Stage) -> usize {
        let (x, rad) = (self.x, self.rad);
        let mut nt = 0;
        for k in from..to {
            unsafe {
                let pr = self.pairs.get_unchecked(k);
                let (a, b) = (pr.a as usize, pr.b as usize);
                let d = *x.get_unchecked(a) - *x.get_unchecked(b) + *self.shifts.get_unchecked(pr.shift as usize);
                let radsum = *rad.get_unchecked(a) + *rad.get_unchecked(b);
                let rsq = d.length_squared();
                let touch = rsq < radsum * radsum;
                *st.k.get_unchecked_mut(nt) = k as u32;
                *st.dx.get_unchecked_mut(nt) = d.x;
                *st.dy.get_unchecked_mut(nt) = d.y;
                *st.dz.get_unchecked_mut(nt) = d.z;
                *st.rsq.get_unchecked_mut(nt) = rsq;
                nt += touch as usize;
                self.history_flag::<F, R>(k, touch);
            }
        }
        nt
    }

    /// History of pairs that separated is reset; pairs that stay apart (has_hist = 0) cost one
    /// byte, not a 48-byte read-modify-write.
    #[inline(always)]
    unsafe fn history_flag<const F: bool, const R: u8>(&self, k: usize, touch: bool) {
        if F || R == ROLL_EPSD2 {
            unsafe {
                let hh = &mut *self.has_hist.0.add(k);
                if !touch && *hh != 0 {
                    *self.shear.0.add(k) = DVec3::ZERO;
                    *self.roll.0.add(k) = DVec3::ZERO;
                    *hh = 0;
                } else if touch {
                    *hh = 1;
                }
            }
        }
    }

    /// Staged touching pair `t`.
    #[inline(always)]
    unsafe fn contact_one<const F: bool, const R: u8, const C: bool>(&self, st: &Stage, t: usize) {
        unsafe {
            let k = *st.k.get_unchecked(t) as usize;
            let pr = self.pairs.get_unchecked(k);
            let pc = self.consts.get_unchecked(k);
            let (a, b) = (pr.a as usize, pr.b as usize);
            let d = V3::new(*st.dx.get_unchecked(t), *st.dy.get_unchecked(t), *st.dz.get_unchecked(t));
            let r = st.rsq.get_unchecked(t).sqrt();
            let (ra, rb) = (*self.rad.get_unchecked(a), *self.rad.get_unchecked(b));
            let en = d.scale(1.0f64.div(r));
            let delta = ra + rb - r;
            let sh = &mut *self.shear.0.add(k);
            let ro = &mut *self.roll.0.add(k);
            let (mut shv, mut rov) = (V3::from_d(*sh), V3::from_d(*ro));
            let pf = contact::pair_contact::<f64, F, R, C>(
                &Coeffs::of(self.coeffs.get_unchecked(pc.coeff as usize)),
                en,
                delta,
                ra,
                rb,
                pc.r_eff,
                pc.m_eff,
                V3::from_d(*self.v.add(a)) - V3::from_d(*self.v.add(b)),
                V3::from_d(*self.w.add(a)),
                V3::from_d(*self.w.add(b)),
                self.dt,
                &mut shv,
                &mut rov,
            );
            if F {
                *sh = shv.to_d();
            }
            if R == ROLL_EPSD2 {
                *ro = rov.to_d();
            }
            let (f, ti, tj) = (pf.force.to_d(), pf.torque_i.to_d(), pf.torque_j.to_d());
            *self.force.0.add(a) += f;
            *self.force.0.add(b) -= f;
            *self.torque.0.add(a) += ti;
            *self.torque.0.add(b) += tj;
        }
    }
}
