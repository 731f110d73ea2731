//! The perforated deck plate as exact geometry: contacts of a sphere with the top and bottom
//! faces between apertures, the aperture walls, and the aperture rims (the convex edges where
//! a wall meets a face); plus the side walls and the back wall.
//!
//! Deck frame: x along the deck from the feed end, y across from the side wall at y = 0, z
//! normal to the deck, up; the top face is z = 0 and the plate fills -thickness <= z <= 0
//! over 0 <= x <= length, 0 <= y <= width, less the aperture prisms.
//!
//! Each feature of the solid owns the region of space whose closest point of the solid lies in
//! the feature's interior (its Voronoi region), so a sphere is never counted twice where
//! features meet, and the normal and overlap are continuous as it rolls from a face over a rim
//! into an aperture: at the boundary of two regions both give the same closest point. The hole
//! corners need no feature of their own: with rectangular holes, the closest point of the solid
//! to any centre is on a face or in the interior of a rim (the corner is only ever a limit).
//! Concave lines (hole corners seen from inside, the back and side walls meeting the top face)
//! give one contact per face, as a sphere in such a corner touches both faces.
//! Apertures near the sphere are found in constant time from the lattice indices.
//!
//! Profiles: a plate of thickness 0 is a sheet (faces and one rim per hole edge, no walls). A
//! tapered hole keeps its opening at the top face and widens downward by tan(taper) per unit of
//! depth on every side: its walls lean outward, the top rims are sharper than a right angle and
//! the bottom rims blunter. In the plane normal to a hole edge the plate's section is the convex
//! set {-t <= z <= 0, n <= z tan(taper)} (n the distance into the hole from the top rim), so a
//! centre in the hole has one closest point on each side's rim-wall-rim chain: the top rim, the
//! wall's face or the bottom rim, found by projecting onto the wall's line and clamping.

use dem::rounding::{ceil, floor};
use glam::DVec3;

use super::Deck;
use crate::deck::ApertureLattice;

/// One contact of a sphere with the deck, in the deck frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateContact {
    /// Stable key of the feature, distinct among the contacts of one sphere.
    pub feature: u64,
    /// Unit normal from the deck into the sphere.
    pub normal: DVec3,
    /// Overlap, > 0.
    pub overlap: f64,
    /// Closest point of the deck's surface.
    pub point: DVec3,
}

/// Kinds of features, the top byte of a feature key.
mod kind {
    pub const TOP_FACE: u64 = 1;
    pub const BOTTOM_FACE: u64 = 2;
    pub const SIDE_WALL_LOW_Y: u64 = 3;
    pub const SIDE_WALL_HIGH_Y: u64 = 4;
    pub const BACK_WALL: u64 = 5;
    pub const HOLE_WALL: u64 = 6;
    pub const TOP_RIM: u64 = 7;
    pub const BOTTOM_RIM: u64 = 8;
    pub const END_FACE: u64 = 9;
    pub const END_TOP_RIM: u64 = 10;
    pub const END_BOTTOM_RIM: u64 = 11;
}

fn key(kind: u64, hole: u64, side: u64) -> u64 {
    kind << 56 | hole << 3 | side
}

/// An aperture in deck coordinates: its opening at the top face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hole {
    /// Unique index over the deck (panel-major, then along, then across).
    pub index: u64,
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
    /// tan(taper): how far each edge recedes per unit of depth below the top face.
    pub widening: f64,
}

impl Hole {
    fn contains_xy(&self, x: f64, y: f64) -> bool {
        x > self.x0 && x < self.x1 && y > self.y0 && y < self.y1
    }

    /// Whether (x, y) is inside the opening at `depth` below the top face.
    fn contains_at(&self, x: f64, y: f64, depth: f64) -> bool {
        let w = self.widening * depth;
        x > self.x0 - w && x < self.x1 + w && y > self.y0 - w && y < self.y1 + w
    }
}

/// The deck's solid: plate with apertures, side walls, back wall.
#[derive(Debug, Clone)]
pub struct Plate {
    pub length_m: f64,
    pub width_m: f64,
    pub thickness_m: f64,
    pub side_wall_height_m: f64,
    pub back_wall_height_m: f64,
    panel_length_m: f64,
    panel_width_m: f64,
    panels_along: u32,
    panels_across: u32,
    panels: Vec<ApertureLattice>,
    /// tan(taper) of each panel's openings ([`Hole::widening`]).
    widening: Vec<f64>,
    /// First global hole index of each panel.
    panel_first_hole: Vec<u64>,
    /// The most any opening widens at the bottom face, m (0 without taper).
    max_bottom_widening_m: f64,
    /// No side walls, and the plate repeats across with period `width_m` (a strip).
    periodic_across: bool,
}

impl Plate {
    pub fn new(deck: &Deck) -> Plate {
        let mut panel_first_hole = Vec::with_capacity(deck.panels.len());
        let mut next = 0;
        for p in &deck.panels {
            panel_first_hole.push(next);
            next += p.aperture_count();
        }
        Plate {
            length_m: deck.length_m(),
            width_m: deck.width_m(),
            thickness_m: deck.thickness_m,
            side_wall_height_m: deck.side_wall_height_m,
            back_wall_height_m: deck.back_wall_height_m,
            panel_length_m: deck.panel_length_m,
            panel_width_m: deck.panel_width_m,
            panels_along: deck.panels_along,
            panels_across: deck.panels_across,
            panels: deck.panels.clone(),
            widening: deck.panels.iter().map(|p| p.taper_rad.tan()).collect(),
            panel_first_hole,
            max_bottom_widening_m: deck
                .panels
                .iter()
                .map(|p| p.bottom_widening_m(deck.thickness_m))
                .fold(0.0, f64::max),
            periodic_across: deck.periodic_across,
        }
    }

    /// How far to move a centre across so that it lies over the strip [0, width) the plate's
    /// features are found in (0 without periodic sides: the plate is where it is).
    #[inline]
    fn periodic_shift(&self, y: f64) -> f64 {
        if self.periodic_across { floor(y / self.width_m) * self.width_m } else { 0.0 }
    }

    /// Calls `f` for every aperture whose rectangle meets [x_lo, x_hi] x [y_lo, y_hi].
    pub fn holes_near(&self, x_lo: f64, x_hi: f64, y_lo: f64, y_hi: f64, mut f: impl FnMut(Hole)) {
        let pi_lo = (floor(x_lo / self.panel_length_m).max(0.0)) as i64;
        let pi_hi = (floor(x_hi / self.panel_length_m) as i64).min(i64::from(self.panels_along) - 1);
        let pj_lo = (floor(y_lo / self.panel_width_m).max(0.0)) as i64;
        let pj_hi = (floor(y_hi / self.panel_width_m) as i64).min(i64::from(self.panels_across) - 1);
        for pi in pi_lo..=pi_hi {
            for pj in pj_lo..=pj_hi {
                let panel = (pi as u32 * self.panels_across + pj as u32) as usize;
                let lattice = &self.panels[panel];
                let ox = pi as f64 * self.panel_length_m;
                let oy = pj as f64 * self.panel_width_m;
                let (ha, hc) = (0.5 * lattice.opening_along_m, 0.5 * lattice.opening_across_m);
                let range = |lo: f64, hi: f64, first: f64, pitch: f64, half: f64, n: u32| {
                    // centres c_k = first + k pitch; the opening [c_k - half, c_k + half] meets [lo, hi]
                    let k_lo = ceil((lo - half - first) / pitch).max(0.0) as i64;
                    let k_hi = (floor((hi + half - first) / pitch) as i64).min(i64::from(n) - 1);
                    k_lo..=k_hi
                };
                for a in range(
                    x_lo - ox,
                    x_hi - ox,
                    lattice.first_centre_along_m,
                    lattice.pitch_along_m,
                    ha,
                    lattice.count_along,
                ) {
                    for b in range(
                        y_lo - oy,
                        y_hi - oy,
                        lattice.first_centre_across_m,
                        lattice.pitch_across_m,
                        hc,
                        lattice.count_across,
                    ) {
                        let cx = ox + lattice.first_centre_along_m + a as f64 * lattice.pitch_along_m;
                        let cy = oy + lattice.first_centre_across_m + b as f64 * lattice.pitch_across_m;
                        f(Hole {
                            index: self.panel_first_hole[panel] + a as u64 * u64::from(lattice.count_across) + b as u64,
                            x0: cx - ha,
                            x1: cx + ha,
                            y0: cy - hc,
                            y1: cy + hc,
                            widening: self.widening[panel],
                        });
                    }
                }
            }
        }
    }

    /// Whether a feature key is part of the plate (faces, aperture walls, rims), not a wall.
    pub fn is_plate_feature(feature: u64) -> bool {
        matches!(
            feature >> 56,
            kind::TOP_FACE
                | kind::BOTTOM_FACE
                | kind::HOLE_WALL
                | kind::TOP_RIM
                | kind::BOTTOM_RIM
                | kind::END_FACE
                | kind::END_TOP_RIM
                | kind::END_BOTTOM_RIM
        )
    }

    /// The aperture whose opening contains (x, y), if any.
    pub fn hole_at(&self, x: f64, y: f64) -> Option<Hole> {
        let mut found = None;
        self.holes_near(x, x, y, y, |h| {
            if h.contains_xy(x, y) {
                found = Some(h);
            }
        });
        found
    }

    /// The aperture whose opening level with `c` contains it: the top opening above the plate,
    /// the bottom one below it, the opening at the centre's depth in between.
    pub fn hole_around(&self, c: DVec3) -> Option<Hole> {
        if self.max_bottom_widening_m == 0.0 {
            return self.hole_at(c.x, c.y);
        }
        let depth = (-c.z).clamp(0.0, self.thickness_m);
        let w = self.max_bottom_widening_m;
        let mut found = None;
        // the search rectangle reaches every hole whose bottom opening holds the point
        self.holes_near(c.x - w, c.x + w, c.y - w, c.y + w, |h| {
            if h.contains_at(c.x, c.y, depth) {
                found = Some(h);
            }
        });
        found
    }

    fn on_plate_xy(&self, x: f64, y: f64) -> bool {
        x >= 0.0 && x <= self.length_m && y >= 0.0 && y <= self.width_m
    }

    /// True when [`Plate::contacts`] of the sphere `c`, `r` finds nothing, by the same
    /// comparisons: clear of the plate's faces and holes (`near_plate` is false) and of every
    /// wall. Most spheres of a bed are (above the plate, away from the walls): the deck wall
    /// asks this first and skips the contact search.
    #[inline]
    pub fn clear_of(&self, c: DVec3, r: f64) -> bool {
        // (asked for every sphere near the deck every step: the walled deck does no more)
        let c = if self.periodic_across { c - DVec3::Y * self.periodic_shift(c.y) } else { c };
        let t = self.thickness_m;
        let near_plate = c.z < r && c.z > -t - r;
        let side_span =
            !self.periodic_across && c.x >= 0.0 && c.x <= self.length_m && c.z > -t && c.z < self.side_wall_height_m;
        let low_y = c.y >= 0.0 && c.y < r;
        let high_y = c.y <= self.width_m && self.width_m - c.y < r;
        let back =
            c.y >= 0.0 && c.y <= self.width_m && c.z > -t && c.z < self.back_wall_height_m && c.x >= 0.0 && c.x < r;
        !near_plate && !(side_span && (low_y || high_y)) && !back
    }

    /// Whether a sphere of radius `r` centred within `m` of `c` can touch the plate or a wall:
    /// only near the plate's slab, beside a side wall below its top, or before the back wall
    /// below its top (the regions [`Plate::contacts`] looks in, grown by `m`, their extents
    /// along the walls left out). Across a periodic strip the answer does not depend on y.
    pub fn may_touch(&self, c: DVec3, r: f64, m: f64) -> bool {
        let (t, reach) = (self.thickness_m, r + m);
        let plate = c.z < reach && c.z > -t - reach;
        let beside_walls = c.z > -t - m;
        let sides = !self.periodic_across
            && beside_walls
            && c.z < self.side_wall_height_m + m
            && (c.y < reach || c.y > self.width_m - reach);
        let back = beside_walls && c.z < self.back_wall_height_m + m && c.x < reach;
        plate || sides || back
    }

    /// Appends the contacts of the sphere (`c`, `r`) to `out`, in increasing feature key. Across
    /// a periodic strip, the contacts of the centre's image over the strip, moved back to it: a
    /// feature keeps its key on either side of the period's boundary.
    pub fn contacts(&self, c: DVec3, r: f64, out: &mut Vec<PlateContact>) {
        let shift = self.periodic_shift(c.y);
        let start = out.len();
        self.contacts_over_strip(c - DVec3::Y * shift, r, out);
        if shift != 0.0 {
            for k in &mut out[start..] {
                k.point.y += shift;
            }
        }
    }

    /// [`Plate::contacts`] of a centre over the plate's outline across (any centre, without
    /// periodic sides).
    fn contacts_over_strip(&self, c: DVec3, r: f64, out: &mut Vec<PlateContact>) {
        let start = out.len();
        let t = self.thickness_m;
        // Quick reject: the sphere is far from the plate and from the walls.
        let near_plate = c.z < r && c.z > -t - r;
        if near_plate {
            let hole_under = self.hole_around(c);
            // Faces: the projection of the centre must fall on solid plate.
            if self.on_plate_xy(c.x, c.y) && hole_under.is_none() {
                if c.z >= 0.0 && c.z < r {
                    out.push(PlateContact {
                        feature: key(kind::TOP_FACE, 0, 0),
                        normal: DVec3::Z,
                        overlap: r - c.z,
                        point: DVec3::new(c.x, c.y, 0.0),
                    });
                } else if c.z <= -t && c.z > -t - r {
                    out.push(PlateContact {
                        feature: key(kind::BOTTOM_FACE, 0, 0),
                        normal: DVec3::NEG_Z,
                        overlap: r - (-t - c.z),
                        point: DVec3::new(c.x, c.y, -t),
                    });
                }
            }
            // Walls and rims of the hole the centre is in (only that hole's walls face the
            // centre: any other hole's wall has the centre behind it).
            if let Some(h) = hole_under {
                self.hole_contacts(h, c, r, out);
            }
        }
        self.wall_contacts(c, r, out);
        if near_plate {
            self.end_contacts(c, r, out);
        }
        out[start..].sort_by_key(|k| k.feature);
    }

    /// The discharge end, for a centre past it: the end face (x = length, between the faces) and
    /// the edges that bound it above and below (one edge for a sheet). Without it a particle
    /// beside the end would be inside the plate when the plate moves forward by its stroke, and
    /// meet a face from inside, a full radius deep.
    fn end_contacts(&self, c: DVec3, r: f64, out: &mut Vec<PlateContact>) {
        let (t, l) = (self.thickness_m, self.length_m);
        if !(c.x > l && c.x < l + r && c.y >= 0.0 && c.y <= self.width_m) {
            return;
        }
        let point = DVec3::new(l, c.y, c.z.clamp(-t, 0.0));
        let d = c - point;
        let dist = d.length();
        if dist < r && dist > 0.0 {
            let feature = if c.z > 0.0 || (t == 0.0 && c.z < 0.0) {
                kind::END_TOP_RIM
            } else if c.z < -t {
                kind::END_BOTTOM_RIM
            } else {
                kind::END_FACE
            };
            out.push(PlateContact { feature: key(feature, 0, 0), normal: d / dist, overlap: r - dist, point });
        }
    }

    /// Contacts with the four walls and eight rims of the hole around the centre. Per side, in
    /// the plane normal to its edge: `n` the distance into the hole from the top rim's line,
    /// `z` the height; the side's chain runs from the top rim (0, 0) down the wall to the bottom
    /// rim (-k t, -t), k = tan(taper). Along the edge the closest point keeps the centre's
    /// coordinate within the face's extent at its depth (the extent grows with the taper; a
    /// straight hole never clamps a centre that is inside it).
    fn hole_contacts(&self, h: Hole, c: DVec3, r: f64, out: &mut Vec<PlateContact>) {
        let t = self.thickness_m;
        let k = h.widening;
        let norm = (1.0 + k * k).sqrt();
        let wall_length = t * norm;
        // per side: (n, coordinate along the edge, the edge's extent at the top)
        let sides = [
            (c.x - h.x0, c.y, (h.y0, h.y1)),
            (h.x1 - c.x, c.y, (h.y0, h.y1)),
            (c.y - h.y0, c.x, (h.x0, h.x1)),
            (h.y1 - c.y, c.x, (h.x0, h.x1)),
        ];
        for (side, (n, along, (lo, hi))) in sides.into_iter().enumerate() {
            if n >= r {
                continue; // every point of the chain has n <= 0: out of reach
            }
            // distance down the wall's line from the top rim, and off it into the hole
            let down = (-k * n - c.z) / norm;
            let (kind, n_q, z_q) = if down <= 0.0 {
                (kind::TOP_RIM, 0.0, 0.0)
            } else if down >= wall_length {
                // a sheet's rim is one edge, above and below: one key, so a sphere passing
                // through keeps its contact history
                (if t == 0.0 { kind::TOP_RIM } else { kind::BOTTOM_RIM }, -k * t, -t)
            } else {
                (kind::HOLE_WALL, -k * down / norm, -down / norm)
            };
            let spread = -k * z_q;
            let a_q = along.clamp(lo - spread, hi + spread);
            let point = match side {
                0 => DVec3::new(h.x0 + n_q, a_q, z_q),
                1 => DVec3::new(h.x1 - n_q, a_q, z_q),
                2 => DVec3::new(a_q, h.y0 + n_q, z_q),
                _ => DVec3::new(a_q, h.y1 - n_q, z_q),
            };
            let d = c - point;
            let dist = d.length();
            if dist < r && dist > 0.0 {
                out.push(PlateContact {
                    feature: key(kind, h.index, side as u64),
                    normal: d / dist,
                    overlap: r - dist,
                    point,
                });
            }
        }
    }

    /// Side walls (planes y = 0 and y = width, up to their height) and the back wall (x = 0).
    fn wall_contacts(&self, c: DVec3, r: f64, out: &mut Vec<PlateContact>) {
        let t = self.thickness_m;
        let along = c.x >= 0.0 && c.x <= self.length_m;
        let side_span = !self.periodic_across && c.z > -t && c.z < self.side_wall_height_m;
        if along && side_span {
            if c.y >= 0.0 && c.y < r {
                out.push(PlateContact {
                    feature: key(kind::SIDE_WALL_LOW_Y, 0, 0),
                    normal: DVec3::Y,
                    overlap: r - c.y,
                    point: DVec3::new(c.x, 0.0, c.z),
                });
            }
            if c.y <= self.width_m && self.width_m - c.y < r {
                out.push(PlateContact {
                    feature: key(kind::SIDE_WALL_HIGH_Y, 0, 0),
                    normal: DVec3::NEG_Y,
                    overlap: r - (self.width_m - c.y),
                    point: DVec3::new(c.x, self.width_m, c.z),
                });
            }
        }
        let across = c.y >= 0.0 && c.y <= self.width_m;
        if across && c.z > -t && c.z < self.back_wall_height_m && c.x >= 0.0 && c.x < r {
            out.push(PlateContact {
                feature: key(kind::BACK_WALL, 0, 0),
                normal: DVec3::X,
                overlap: r - c.x,
                point: DVec3::new(0.0, c.y, c.z),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::ApertureShape;

    /// One 150 x 150 mm panel, 10 mm thick, 5 x 5 square 10 mm holes (pitch 30 mm, first centre
    /// at 15 mm): hole (0,0) spans x, y in [10, 20] mm.
    fn plate() -> Plate {
        profiled_plate(0.010, 0.0)
    }

    fn profiled_plate(thickness_m: f64, taper_deg: f64) -> Plate {
        let mut lattice =
            ApertureLattice::from_count(ApertureShape::Square, (0.010, 0.010), (0.150, 0.150), (5, 5), None).unwrap();
        lattice.taper_rad = taper_deg.to_radians();
        let deck = Deck {
            material: 0,
            incline_rad: 0.0,
            panels_along: 2,
            panels_across: 1,
            panel_length_m: 0.150,
            panel_width_m: 0.150,
            thickness_m,
            panels: vec![lattice.clone(), lattice],
            side_wall_height_m: 0.1,
            back_wall_height_m: 0.1,
            periodic_across: false,
        };
        Plate::new(&deck)
    }

    /// [`plate`] as a strip of its 5 pitches across with periodic sides (30 mm pitch, 150 mm).
    fn periodic_plate() -> Plate {
        Plate { periodic_across: true, side_wall_height_m: 0.0, ..plate() }
    }

    /// Across periodic sides the plate repeats: a sphere and its image one period away touch
    /// the same features (same keys, same overlaps and normals, points one period apart); a
    /// sphere over the period's boundary rests on the top face there, with no side wall, and a
    /// sphere in the last hole seen through the boundary meets that hole's wall.
    #[test]
    fn a_periodic_strip_repeats_across() {
        let (p, w) = (periodic_plate(), 0.150);
        let probes = [
            DVec3::new(0.040, 0.0005, 0.003), // on the top face over the boundary (land 10 mm wide)
            DVec3::new(0.040, 0.1498, 0.003), // the same from the other side
            DVec3::new(0.045, 0.137, -0.004), // in hole (1, 4), beside its wall at y = 140 mm
            DVec3::new(0.0025, 0.149, 0.002), // in the corner of the back wall and the top face
        ];
        for c in probes {
            let here = contacts(&p, c, 0.004);
            assert!(!here.is_empty(), "{c}");
            assert!(here.iter().all(|k| !matches!(k.feature >> 56, kind::SIDE_WALL_LOW_Y | kind::SIDE_WALL_HIGH_Y)));
            for images in [-2.0, -1.0, 1.0, 3.0] {
                let shifted = c + DVec3::Y * (images * w);
                let there = contacts(&p, shifted, 0.004);
                assert_eq!(here.len(), there.len(), "{c} and {shifted}");
                for (a, b) in here.iter().zip(&there) {
                    assert_eq!(a.feature, b.feature);
                    assert!((a.overlap - b.overlap).abs() < 1e-12 && (a.normal - b.normal).length() < 1e-12);
                    assert!((b.point - a.point - DVec3::Y * (images * w)).length() < 1e-12);
                }
            }
        }
        // the wall of hole (1, 4) reached from y = 137 mm: its opening spans [130, 140] mm
        let wall = contacts(&p, DVec3::new(0.045, 0.137 - w, -0.004), 0.004);
        let wall = wall.iter().find(|k| k.feature >> 56 == kind::HOLE_WALL).expect("the hole's wall");
        assert!((wall.overlap - 0.001).abs() < 1e-12 && (wall.point.y - (0.140 - w)).abs() < 1e-12);
        // the walled plate has side walls at both probes over the boundary
        let walled = contacts(&plate(), DVec3::new(0.040, 0.0005, 0.003), 0.004);
        assert!(walled.iter().any(|k| k.feature >> 56 == kind::SIDE_WALL_LOW_Y));
        assert!(periodic_plate().clear_of(DVec3::new(0.040, 0.0005, 0.02), 0.004));
        assert!(!plate().clear_of(DVec3::new(0.040, 0.0005, 0.02), 0.004));
    }

    fn contacts(p: &Plate, c: DVec3, r: f64) -> Vec<PlateContact> {
        let mut out = Vec::new();
        p.contacts(c, r, &mut out);
        out
    }

    /// The discharge end (x = 300 mm) of a 10 mm plate and of a sheet: beside the end face a
    /// sphere is pushed along +x by its overlap; over the end the overlap goes on continuously
    /// from the top face to the top edge (and from the bottom face to the bottom edge); past
    /// the end by more than the radius nothing touches.
    #[test]
    fn the_discharge_end_is_a_face_with_two_edges() {
        let r = 0.002;
        for t in [0.010, 0.0] {
            let p = profiled_plate(t, 0.0);
            let beside = contacts(&p, DVec3::new(0.3 + 0.5 * r, 0.075, -0.5 * t), r);
            assert_eq!(beside.len(), 1, "{beside:?}");
            assert!((beside[0].overlap - 0.5 * r).abs() < 1e-15 && (beside[0].normal - DVec3::X).length() < 1e-12);
            for z in [0.5 * r, -t - 0.5 * r] {
                let before = contacts(&p, DVec3::new(0.3 - 1e-9, 0.075, z), r);
                let after = contacts(&p, DVec3::new(0.3 + 1e-9, 0.075, z), r);
                assert_eq!((before.len(), after.len()), (1, 1), "thickness {t}, z {z}: {before:?} {after:?}");
                assert!((before[0].overlap - after[0].overlap).abs() < 1e-8, "{before:?} {after:?}");
                assert!(Plate::is_plate_feature(after[0].feature));
            }
            assert!(contacts(&p, DVec3::new(0.3 + 1.01 * r, 0.075, -0.5 * t), r).is_empty());
        }
    }

    /// Spheres of four radii on a 4 mm lattice through the holes, over the plate and beyond every
    /// wall and edge: x in [-20, 320] mm, y in [-20, 172] mm, z in [-30, 130] mm.
    fn lattice_of_spheres() -> impl Iterator<Item = (DVec3, f64)> {
        [0.002, 0.004, 0.009, 0.03].into_iter().flat_map(|r| {
            (0..=85).flat_map(move |i| {
                (0..=48).flat_map(move |j| {
                    (0..=40).map(move |k| {
                        let at = |n: i32, from: f64| from + 0.004 * f64::from(n);
                        (DVec3::new(at(i, -0.020), at(j, -0.020), at(k, -0.030)), r)
                    })
                })
            })
        })
    }

    /// `clear_of` is only a shortcut: wherever it says clear, the full search finds nothing
    /// (a lattice of centres through the holes, over the plate, beyond every wall and edge, four
    /// radii); and it does clear the spheres that float above the plate away from the walls.
    #[test]
    fn clear_of_never_hides_a_contact() {
        let p = plate();
        let (mut clear, mut touching, mut total) = (0, 0, 0);
        for (c, r) in lattice_of_spheres() {
            let found = contacts(&p, c, r);
            total += 1;
            touching += usize::from(!found.is_empty());
            if p.clear_of(c, r) {
                clear += 1;
                assert!(found.is_empty(), "clear_of({c}, {r}) but {found:?}");
            }
        }
        assert!(touching > 10_000, "the lattice touches the plate and walls ({touching})");
        assert!(clear > total / 2, "{clear} of {total} cleared");
        assert!(p.clear_of(DVec3::new(0.1, 0.075, 0.05), 0.005));
        assert!(!p.clear_of(DVec3::new(0.1, 0.075, 0.004), 0.005), "on the plate");
        assert!(!p.clear_of(DVec3::new(0.1, 0.003, 0.05), 0.005), "at a side wall");
        assert!(!p.clear_of(DVec3::new(0.003, 0.075, 0.05), 0.005), "at the back wall");
    }

    /// `may_touch` is conservative: wherever it says no, no sphere centred within the margin
    /// finds a contact (the lattice of spheres, each centre moved by the margin along the 26
    /// directions of a cube and not at all); and it does leave out the
    /// spheres above the bed's reach, away from the walls.
    #[test]
    fn may_touch_never_hides_a_contact() {
        let p = plate();
        let m = 0.0015;
        let (mut skipped, mut total) = (0, 0);
        let mut moves = vec![DVec3::ZERO];
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if (dx, dy, dz) != (0, 0, 0) {
                        moves.push(DVec3::new(dx as f64, dy as f64, dz as f64).normalize() * m);
                    }
                }
            }
        }
        for (c, r) in lattice_of_spheres() {
            total += 1;
            if p.may_touch(c, r, m) {
                continue;
            }
            skipped += 1;
            for d in &moves {
                let found = contacts(&p, c + *d, r);
                assert!(found.is_empty(), "may_touch({c}, {r}, {m}) is false but at {}: {found:?}", c + *d);
            }
        }
        assert!(skipped > total / 3, "{skipped} of {total} left out");
        assert!(!p.may_touch(DVec3::new(0.1, 0.075, 0.05), 0.005, m), "above the plate, clear of the walls");
        assert!(p.may_touch(DVec3::new(0.1, 0.075, 0.0064), 0.005, m), "within the margin of the plate");
        assert!(p.may_touch(DVec3::new(0.1, 0.0064, 0.05), 0.005, m), "within the margin of a side wall");
        assert!(p.may_touch(DVec3::new(0.0064, 0.075, 0.05), 0.005, m), "within the margin of the back wall");
    }

    #[test]
    fn sphere_on_land_touches_the_top_face_only() {
        let p = plate();
        // land at x = 25 mm (between holes 0 and 1 along), y = 25 mm
        let k = contacts(&p, DVec3::new(0.025, 0.025, 0.0019), 0.002);
        assert_eq!(k.len(), 1);
        assert_eq!(k[0].normal, DVec3::Z);
        assert!((k[0].overlap - 1e-4).abs() < 1e-15);
    }

    #[test]
    fn sphere_larger_than_the_hole_rests_on_its_four_rims() {
        let p = plate();
        // centre above the middle of hole (0,0) at (15, 15) mm; radius 6 mm > half-opening 5 mm.
        // Each rim is 5 mm away horizontally; at height h the distance is sqrt(25 + h^2) mm.
        let h = 3.2e-3;
        let k = contacts(&p, DVec3::new(0.015, 0.015, h), 0.006);
        assert_eq!(k.len(), 4, "{k:?}");
        let expected = 0.006 - (0.005f64.powi(2) + h * h).sqrt();
        for c in &k {
            assert!((c.overlap - expected).abs() < 1e-15);
            assert!((c.normal.z - h / (0.005f64.powi(2) + h * h).sqrt()).abs() < 1e-12);
        }
        // equal and opposite horizontal components: the sum of normals is vertical
        let sum: DVec3 = k.iter().map(|c| c.normal).sum();
        assert!(sum.x.abs() < 1e-12 && sum.y.abs() < 1e-12);
    }

    #[test]
    fn small_sphere_over_the_hole_centre_touches_nothing() {
        let p = plate();
        assert!(contacts(&p, DVec3::new(0.015, 0.015, 0.001), 0.004).is_empty());
        // and inside the hole, level with its walls
        assert!(contacts(&p, DVec3::new(0.015, 0.015, -0.005), 0.004).is_empty());
    }

    /// A sphere pressed onto the deck and moved across a rim: the contact force (overlap along
    /// the normal) is continuous, with one contact at every position.
    #[test]
    fn overlap_and_normal_are_continuous_over_a_rim() {
        let p = plate();
        let (r, z) = (0.002, 0.0018);
        let mut previous: Option<PlateContact> = None;
        // from the land at x = 5 mm over the rim at x = 10 mm into hole (0,0), at y = 15 mm
        for i in 0..=2000 {
            let x = 0.005 + i as f64 * 2.5e-6;
            let k = contacts(&p, DVec3::new(x, 0.015, z), r);
            if x < 0.010 + (r * r - z * z).sqrt() - 1e-9 {
                assert_eq!(k.len(), 1, "x = {x}: {k:?}");
            }
            if let (Some(prev), Some(now)) = (previous, k.first()) {
                let jump = (now.normal * now.overlap - prev.normal * prev.overlap).length();
                // the force direction turns smoothly: a step of 2.5 um moves the vector by at
                // most ~2.5 um (1.4e-6 at the rim, where both regions agree)
                assert!(jump < 3e-6, "x = {x}: jump {jump}");
            }
            previous = k.first().copied();
        }
    }

    #[test]
    fn sphere_in_a_hole_corner_touches_both_walls() {
        let p = plate();
        // level with the walls, 1 mm from x0 and 1.5 mm from y0 of hole (0,0), r = 2 mm
        let k = contacts(&p, DVec3::new(0.011, 0.0115, -0.004), 0.002);
        assert_eq!(k.len(), 2, "{k:?}");
        assert_eq!(k[0].normal, DVec3::X);
        assert!((k[0].overlap - 0.001).abs() < 1e-15);
        assert_eq!(k[1].normal, DVec3::Y);
        assert!((k[1].overlap - 0.0005).abs() < 1e-15);
    }

    #[test]
    fn holes_across_a_panel_joint_are_found_and_indexed_uniquely() {
        let p = plate();
        let mut seen = Vec::new();
        // the footprint around the joint at x = 150 mm reaches hole 4 (along) of panel 0 and
        // hole 0 of panel 1: x in [130, 140] and [160, 170] mm
        p.holes_near(0.135, 0.165, 0.012, 0.018, |h| seen.push(h));
        assert_eq!(seen.len(), 2, "{seen:?}");
        assert!((seen[0].x0 - 0.130).abs() < 1e-12 && (seen[1].x0 - 0.160).abs() < 1e-12);
        assert_eq!(seen[0].index, 4 * 5);
        assert_eq!(seen[1].index, 25);
        assert!(p.hole_at(0.165, 0.015).is_some());
        assert!(p.hole_at(0.150, 0.015).is_none());
    }

    #[test]
    fn side_and_back_walls_bound_the_deck() {
        let p = plate();
        // near the back wall (x = 0) and the side wall at y = width = 150 mm, above the deck
        let k = contacts(&p, DVec3::new(0.0015, 0.1495, 0.05), 0.002);
        assert_eq!(k.len(), 2, "{k:?}");
        assert_eq!(k[0].normal, DVec3::NEG_Y);
        assert_eq!(k[1].normal, DVec3::X);
    }

    /// The plate's surface near hole (0, 0) as points: the top face, the four walls, the bottom
    /// face, every `step` (the closest point of the solid to a centre is within step / sqrt 2 of
    /// one of them).
    fn surface_samples(p: &Plate, step: f64) -> Vec<DVec3> {
        let t = p.thickness_m;
        let k = p.panels[0].taper_rad.tan();
        let (x0, x1, y0, y1) = (0.010, 0.020, 0.010, 0.020);
        let n = (0.030 / step) as i32;
        let mut out = Vec::new();
        let grid = |i: i32| i as f64 * step;
        for i in 0..=n {
            for j in 0..=n {
                let (x, y) = (grid(i), grid(j));
                if !(x > x0 && x < x1 && y > y0 && y < y1) {
                    out.push(DVec3::new(x, y, 0.0));
                }
                let w = k * t;
                if !(x > x0 - w && x < x1 + w && y > y0 - w && y < y1 + w) {
                    out.push(DVec3::new(x, y, -t));
                }
            }
        }
        let depths = (t / step).ceil() as i32;
        for m in 0..=depths {
            let s = t * m as f64 / depths.max(1) as f64;
            let w = k * s;
            let along = ((x1 - x0 + 2.0 * w) / step).ceil() as i32;
            for a in 0..=along {
                let u = -w + (x1 - x0 + 2.0 * w) * a as f64 / along as f64;
                out.push(DVec3::new(x0 - w, y0 + u, -s));
                out.push(DVec3::new(x1 + w, y0 + u, -s));
                out.push(DVec3::new(x0 + u, y0 - w, -s));
                out.push(DVec3::new(x0 + u, y1 + w, -s));
            }
        }
        out
    }

    /// Against brute force: for centres in and around hole (0, 0) of a tapered plate (and a
    /// straight one, and a sheet), the deepest contact is at the distance of the closest point
    /// of the sampled surface (to within the sampling error), and a centre that finds no contact
    /// is at least its radius from every sample. A wrong Voronoi region (a wall taken for a rim,
    /// a bottom face where the tapered opening is) fails this.
    #[test]
    fn contacts_find_the_closest_point_of_a_tapered_plate() {
        let step = 1e-4;
        let mut rng = 12345u64;
        let mut uniform = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for (t, taper) in [(0.010, 10.0), (0.010, 0.0), (0.0, 0.0), (0.006, 25.0)] {
            let p = profiled_plate(t, taper);
            let samples = surface_samples(&p, step);
            let (mut checked, mut touching) = (0, 0);
            while checked < 400 {
                let c = DVec3::new(
                    0.006 + 0.018 * uniform(),
                    0.006 + 0.018 * uniform(),
                    -t - 0.004 + (t + 0.008) * uniform(),
                );
                // only centres outside the solid: in the hole's column, or above/below the plate
                let inside_solid = c.z < 0.0 && c.z > -t && p.hole_around(c).is_none();
                if inside_solid {
                    continue;
                }
                checked += 1;
                let r = 0.003;
                let nearest = samples.iter().map(|q| (c - *q).length()).fold(f64::INFINITY, f64::min);
                let found = contacts(&p, c, r);
                let deepest = found.iter().map(|k| r - k.overlap).fold(f64::INFINITY, f64::min);
                if found.is_empty() {
                    assert!(
                        nearest > r - step,
                        "t {t}, taper {taper}: {c:?} has the surface at {nearest} but no contact"
                    );
                } else {
                    touching += 1;
                    assert!(
                        (deepest - nearest).abs() < step,
                        "t {t}, taper {taper}: {c:?} deepest {deepest} vs {nearest}"
                    );
                    for k in &found {
                        assert!((k.normal.length() - 1.0).abs() < 1e-12);
                        assert!(((c - k.point).length() - (r - k.overlap)).abs() < 1e-12);
                    }
                }
            }
            assert!(touching > 100, "t {t}, taper {taper}: {touching} of {checked} touch");
        }
    }

    /// A sphere pressed against a tapered wall and moved down it, from above the top rim to below
    /// the bottom rim at a fixed distance from the top rim's line: the contact vector (normal
    /// times overlap) never jumps, and on the wall the overlap is r - (n + k |z|) / sqrt(1 + k^2).
    #[test]
    fn overlap_and_normal_are_continuous_down_a_tapered_wall() {
        let p = profiled_plate(0.010, 5.0);
        let k = 5f64.to_radians().tan();
        let (r, n) = (0.004, 0.0015);
        let mut previous: Option<DVec3> = None;
        for i in 0..=4000 {
            let z = 0.003 - i as f64 * 5e-6; // down to -17 mm
            let c = DVec3::new(0.010 + n, 0.015, z);
            let found = contacts(&p, c, r);
            let wall: Vec<_> = found.iter().filter(|c| c.feature >> 56 != kind::TOP_FACE).collect();
            assert!(wall.len() <= 1, "z = {z}: {found:?}");
            let now = wall.first().map_or(DVec3::ZERO, |c| c.normal * c.overlap);
            if let Some(prev) = previous {
                assert!((now - prev).length() < 1e-5, "z = {z}: jump {}", (now - prev).length());
            }
            if z < -0.001 && z > -0.009 {
                let expected = r - (n - k * z) / (1.0 + k * k).sqrt();
                assert_eq!(wall.len(), usize::from(expected > 0.0), "z = {z}");
                if let Some(c) = wall.first() {
                    assert_eq!(c.feature >> 56, kind::HOLE_WALL);
                    assert!((c.overlap - expected).abs() < 1e-12, "z = {z}: {} vs {expected}", c.overlap);
                }
            }
            previous = Some(now);
        }
    }
}
