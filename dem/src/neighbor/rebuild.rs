//! The neighbour rebuild of a world: positions wrapped into the periodic box, the particles
//! binned (spheres in the multi-level grid, or search units with bodies), sorted by (x-slab
//! block, level, cell) so that blocks are contiguous index ranges, every index-keyed state
//! permuted with them (pair and wall histories, body members, the bodies themselves), and the
//! half pair list built grouped by block with the contact histories carried over; and the pairs
//! of particles added between steps listed without a rebuild (`Neighbors::list_added`).

use glam::DVec3;

use crate::body::{BodySet, NO_BODY};
use crate::neighbor::pair_list::BuildInput;
use crate::neighbor::{Blocks, BodyUnits, Carried, MultiLevelGrid, PairList, Periodicity, Units};
use crate::parallel::PCHUNK;
use crate::particle::ParticleSet;
use crate::wall::pass::ChunkScratch;

/// Pairs of added particles the far group takes before a rebuild is cheaper (see
/// `World::list_added`), at the least.
const MIN_FAR_LIMIT: usize = 4096;

/// What a build reads of the world's settings.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BuildSettings {
    pub(crate) periodic: Periodicity,
    pub(crate) skin: f64,
    pub(crate) sort_particles: bool,
    pub(crate) n_materials: usize,
    pub(crate) dt: f64,
}

/// Steps a sphere's own half skin is sized for at its speed at the build.
const SKIN_STEPS: f64 = 60.0;

/// What the grid and the list's cut take as a particle's radius: its radius plus what its own
/// half skin `h` adds to half the skin (exactly the radius for `h` = skin / 2).
#[inline]
pub(crate) fn reach_of(radius: f64, h: f64, skin: f64) -> f64 {
    radius + (h - 0.5 * skin)
}

/// The largest bounding radius of a search unit: a free sphere's radius, a body's largest
/// `|arm| + r` over its members.
fn bounding_radius_max(p: &ParticleSet, b: &BodySet) -> f64 {
    let free = p.radius.iter().zip(&p.body).filter(|&(_, &k)| k == NO_BODY).fold(0.0f64, |m, (&r, _)| m.max(r));
    b.member.iter().zip(&b.arm).fold(free, |m, (&i, a)| m.max(a.length() + p.radius[i as usize]))
}

/// The neighbour state of a world: the list and what it was built from.
#[derive(Default)]
pub(crate) struct Neighbors {
    pub(crate) grid: MultiLevelGrid,
    /// The search units of a world with bodies (unused without).
    pub(crate) units: Units,
    pub(crate) list: PairList,
    pub(crate) x_build: Vec<DVec3>,
    /// Each particle's own half skin, m: it may move that far from `x_build` before a rebuild.
    pub(crate) half_skin: Vec<f64>,
    /// radius + half skin - skin / 2: what the grid and the list's cut use as its radius.
    pub(crate) reach: Vec<f64>,
    pub(crate) perm: Vec<u32>,
    pub(crate) inv: Vec<u32>,
    perm2: Vec<u32>,
    pub(crate) blocks: Blocks,
    pub(crate) block_of: Vec<u16>,
    pub(crate) carried: Vec<Carried>,
    /// The list matches the particles (no move by hand, no change it could not take, since the
    /// last build).
    pub(crate) valid: bool,
    pub(crate) builds: u64,
}

impl Neighbors {
    /// Rebuilds the list over the particles (and bodies) as they stand; `scratch` (one per
    /// chunk of particles, at least as many as there are chunks) holds the wall histories,
    /// permuted with the particles.
    pub(crate) fn rebuild(
        &mut self,
        s: BuildSettings,
        particles: &mut ParticleSet,
        bodies: &mut BodySet,
        scratch: &mut [ChunkScratch],
    ) {
        let nb = self;
        if nb.valid {
            nb.list.extract_history(&mut nb.carried);
        }
        let per = s.periodic;
        for x in &mut particles.position {
            *x = per.wrap(*x);
        }
        for x in &mut bodies.position {
            *x = per.wrap(*x);
        }
        let n = particles.len();
        let skin = s.skin;
        // Blocks at least one typical interaction range wide (the 90th percentile radius): pairs
        // of the few larger spheres that reach past the next block go to the (serial) far group.
        let r_typ = {
            let mut r: Vec<f64> = particles.radius.clone();
            if r.is_empty() {
                0.0
            } else {
                let k = (r.len() * 9 / 10).min(r.len() - 1);
                *r.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
            }
        };
        nb.blocks = Blocks::plan(&particles.position, 2.0 * r_typ + skin, &per);
        let has_bodies = !bodies.is_empty();
        // A sphere's own half skin from its speed at the build (a sub-sphere's: its body's
        // velocity at it, which the turning adds to): at least half the skin, at most the skin.
        // The few fast spheres (thrown, falling) list a little farther instead of making every
        // sphere rebuild every few dozen steps. Across a periodic axis of length L a pair's reach
        // stays under L / 2 (one image of it within reach), which the world's box promises for
        // half skins of skin / 2 (L >= 2 (2 R_max + skin), R_max the largest sphere or body's
        // bounding radius).
        nb.half_skin.clear();
        let h0 = 0.5 * skin;
        let r_max = if has_bodies {
            bounding_radius_max(particles, bodies)
        } else {
            particles.radius.iter().fold(0.0f64, |m, &r| m.max(r))
        };
        let h_max = [per.x, per.y]
            .into_iter()
            .flatten()
            .fold(skin, |h, (lo, hi)| h.min(0.25 * (hi - lo) - r_max - 1e-9 * (hi - lo)))
            .max(h0);
        let fast = |v: &DVec3| (v.length() * s.dt * SKIN_STEPS).clamp(h0, h_max);
        nb.half_skin.extend(particles.velocity.iter().map(fast));
        nb.reach.clear();
        nb.reach.extend(particles.radius.iter().zip(&nb.half_skin).map(|(&r, &h)| reach_of(r, h, skin)));
        if has_bodies {
            let (p, b) = (&particles, &bodies);
            let from = BodyUnits {
                pos: &p.position,
                reach: &nb.reach,
                body_of: &p.body,
                centre: &b.position,
                member_start: &b.member_start,
                member: &b.member,
                arm: &b.arm,
            };
            nb.units.gather(&from, skin, &per);
        } else {
            nb.grid.bin(&particles.position, &nb.reach, skin, &per, &mut nb.perm);
        }
        nb.block_of.clear();
        nb.block_of.extend(particles.position.iter().map(|&x| nb.blocks.block_of(x)));
        if s.sort_particles && has_bodies {
            // By unit (block of its centre, then unit cell): a body's sub-spheres together.
            nb.units.particle_order(&nb.blocks, &mut nb.perm2);
            nb.perm.clone_from(&nb.perm2);
        } else if s.sort_particles {
            // Final order: by block, then (level, cell) as binned — stable counting sort of the
            // grid order by block. Blocks become contiguous index ranges.
            let nbk = nb.blocks.n;
            let mut start = vec![0usize; nbk + 1];
            for &b in &nb.block_of {
                start[b as usize + 1] += 1;
            }
            for k in 0..nbk {
                start[k + 1] += start[k];
            }
            nb.perm2.clear();
            nb.perm2.resize(n, 0);
            for &old in &nb.perm {
                let b = nb.block_of[old as usize] as usize;
                nb.perm2[start[b]] = old;
                start[b] += 1;
            }
        }
        if s.sort_particles {
            nb.inv.resize(n, 0);
            for (k, &p) in nb.perm2.iter().enumerate() {
                nb.inv[p as usize] = k as u32;
            }
            let identity = nb.perm2.iter().enumerate().all(|(k, &p)| k as u32 == p);
            if !identity {
                particles.permute(&nb.perm2);
                let bo: Vec<u16> = nb.perm2.iter().map(|&o| nb.block_of[o as usize]).collect();
                nb.block_of = bo;
                let h: Vec<f64> = nb.perm2.iter().map(|&o| nb.half_skin[o as usize]).collect();
                nb.half_skin = h;
                let reach: Vec<f64> = nb.perm2.iter().map(|&o| nb.reach[o as usize]).collect();
                nb.reach = reach;
                for c in &mut nb.carried {
                    c.a = nb.inv[c.a as usize];
                    c.b = nb.inv[c.b as usize];
                }
                for m in &mut bodies.member {
                    *m = nb.inv[*m as usize];
                }
                if has_bodies {
                    // The bodies follow their sub-spheres (the particle order keeps a body's
                    // members together): both body passes then stream through memory instead
                    // of jumping to each body's spheres (they took a third of a clump run).
                    let b = &bodies;
                    let mut order: Vec<u32> = (0..b.len() as u32).collect();
                    order.sort_unstable_by_key(|&k| b.member[b.member_start[k as usize] as usize]);
                    if order.iter().enumerate().any(|(k, &b)| k as u32 != b) {
                        let new_of = bodies.permute(&order);
                        for body in &mut particles.body {
                            if *body != NO_BODY {
                                *body = new_of[*body as usize];
                            }
                        }
                    }
                }
                let mut wh = Vec::new();
                for sc in scratch.iter_mut() {
                    wh.append(&mut sc.hist);
                }
                for w in &mut wh {
                    w.particle = nb.inv[w.particle as usize];
                }
                wh.sort_unstable_by_key(|w| (w.wall, w.particle, w.feature));
                for w in wh {
                    scratch[w.particle as usize / PCHUNK].hist.push(w);
                }
            }
            if has_bodies {
                nb.units.remap(&nb.inv);
            } else {
                nb.grid.remap(&nb.inv);
            }
        } else {
            nb.inv.clear();
            nb.inv.extend(0..n as u32);
            if !has_bodies {
                nb.grid.remap(&nb.inv);
            }
        }
        let p = &*particles;
        let inp = BuildInput {
            pos: &p.position,
            radius: &p.radius,
            reach: &nb.reach,
            inv_mass: &p.inv_mass,
            id: &p.id,
            material: &p.material,
            n_materials: s.n_materials,
            block: &nb.block_of,
            units: has_bodies.then_some(&nb.units),
        };
        nb.list.build(&nb.grid, &inp, skin, &per, &nb.blocks);
        nb.list.attach_history(&nb.carried, n);
        nb.carried.clear();
        nb.x_build.clear();
        nb.x_build.extend_from_slice(&p.position);
        nb.valid = true;
        nb.builds += 1;
    }

    /// Lists the pairs of the particles from `first` on, just added, in the far group of the
    /// current list, so that adding a few particles costs no rebuild; once the far group holds
    /// an eighth of the pairs (it runs on one thread), or for a centre far outside the periodic
    /// box, the list is rebuilt instead. (Each added particle is tested against every other: adding
    /// many at once to a stepping world costs their number times the world's.)
    pub(crate) fn list_added(&mut self, s: BuildSettings, particles: &ParticleSet, first: usize) {
        let nb = self;
        if !nb.valid {
            return;
        }
        // the search tries the images one period away, which covers a centre up to half a period
        // outside the box (the others were wrapped into it at the build); one farther out is
        // wrapped by a rebuild first
        let per = s.periodic;
        let far_out =
            |x: f64, axis: Option<(f64, f64)>| axis.is_some_and(|(lo, hi)| (x - 0.5 * (lo + hi)).abs() > hi - lo);
        let outside = particles.position[first..].iter().any(|x| far_out(x.x, per.x) || far_out(x.y, per.y));
        if outside || nb.list.far_pairs() > (nb.list.pairs.len() / 8).max(MIN_FAR_LIMIT) {
            nb.invalidate();
            return;
        }
        let p = particles;
        for (&x, &r) in p.position[first..].iter().zip(&p.radius[first..]) {
            nb.x_build.push(x);
            nb.block_of.push(nb.blocks.block_of(x));
            nb.half_skin.push(0.5 * s.skin);
            nb.reach.push(reach_of(r, 0.5 * s.skin, s.skin));
        }
        let inp = BuildInput {
            pos: &nb.x_build,
            radius: &p.radius,
            reach: &nb.reach,
            inv_mass: &p.inv_mass,
            id: &p.id,
            material: &p.material,
            n_materials: s.n_materials,
            block: &nb.block_of,
            units: None,
        };
        nb.list.add_to_far_group(&inp, first..p.len(), s.skin, &s.periodic, &p.body);
    }

    /// Marks the list stale (it is rebuilt before the next force evaluation); the contact
    /// histories are kept aside to be carried into the new list.
    pub(crate) fn invalidate(&mut self) {
        if self.valid {
            self.list.extract_history(&mut self.carried);
            self.valid = false;
        }
    }
}
