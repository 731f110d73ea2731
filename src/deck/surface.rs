//! The deck as a surface for viewers: the plate's top and bottom faces between the openings,
//! the openings' walls, the discharge end, the side walls and the back wall, as quadrilaterals
//! in the deck frame at its mean position (x along the flow from the feed end, y across, z
//! normal to the deck, the top face at z = 0), the same solid the contacts see
//! ([`crate::deck::Plate`]).
//!
//! A face with openings is cut along every opening's edges into a grid of rectangles, and the
//! rectangles outside every opening are its quadrilaterals: each opening is then a hole bounded
//! by one loop of edges, as a viewer shows it. A tapered opening is wider at the bottom face by
//! thickness x tan(taper) on every side; a sheet (thickness 0) is its top face alone. A strip
//! with periodic sides has no side walls.

use std::collections::HashMap;

use super::Deck;

/// Which part of the deck a quadrilateral belongs to (the `surface` array of a VTP).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Part {
    TopFace = 0,
    BottomFace = 1,
    OpeningWall = 2,
    DischargeEnd = 3,
    SideWall = 4,
    BackWall = 5,
}

/// Quadrilaterals with shared corner points, deck frame, m.
#[derive(Debug, Clone, Default)]
pub struct Surface {
    pub points: Vec<[f64; 3]>,
    /// Four point indices per quadrilateral, counter-clockwise seen from outside the solid.
    pub quads: Vec<[u32; 4]>,
    pub parts: Vec<Part>,
    /// Points by position to the nanometre: neighbouring quadrilaterals share their corners,
    /// so a viewer sees one connected surface and each opening as one loop of boundary edges.
    index: HashMap<[i64; 3], u32>,
}

impl Surface {
    fn quad(&mut self, corners: [[f64; 3]; 4], part: Part) {
        let q = corners.map(|c| {
            let key = c.map(|v| (v * 1e9).round() as i64);
            *self.index.entry(key).or_insert_with(|| {
                self.points.push(c);
                (self.points.len() - 1) as u32
            })
        });
        self.quads.push(q);
        self.parts.push(part);
    }

    /// Area of the quadrilaterals of `part`, m² (each is a planar parallelogram or trapezoid:
    /// half the cross product of its diagonals).
    pub fn area_m2(&self, part: Part) -> f64 {
        let p = |i: u32| glam::DVec3::from(self.points[i as usize]);
        self.quads
            .iter()
            .zip(&self.parts)
            .filter(|(_, k)| **k == part)
            .map(|(q, _)| 0.5 * (p(q[2]) - p(q[0])).cross(p(q[3]) - p(q[1])).length())
            .sum()
    }
}

/// An opening's rectangle in deck coordinates at one face: [x0, x1] x [y0, y1].
type Rect = [f64; 4];

/// The surface of `deck`.
pub fn surface(deck: &Deck) -> Surface {
    let mut s = Surface::default();
    let (t, l, w) = (deck.thickness_m, deck.length_m(), deck.width_m());
    for along in 0..deck.panels_along {
        for across in 0..deck.panels_across {
            let lattice = deck.panel(along, across);
            let (x0, y0) = (f64::from(along) * deck.panel_length_m, f64::from(across) * deck.panel_width_m);
            let panel = [x0, x0 + deck.panel_length_m, y0, y0 + deck.panel_width_m];
            let widening = lattice.bottom_widening_m(t);
            let mut top = Vec::new();
            let mut bottom = Vec::new();
            for i in 0..lattice.count_along {
                for j in 0..lattice.count_across {
                    let cx = x0 + lattice.first_centre_along_m + f64::from(i) * lattice.pitch_along_m;
                    let cy = y0 + lattice.first_centre_across_m + f64::from(j) * lattice.pitch_across_m;
                    let (a, c) = (0.5 * lattice.opening_along_m, 0.5 * lattice.opening_across_m);
                    top.push([cx - a, cx + a, cy - c, cy + c]);
                    bottom.push([cx - a - widening, cx + a + widening, cy - c - widening, cy + c + widening]);
                }
            }
            face_with_openings(&mut s, panel, &top, 0.0, true);
            if t > 0.0 {
                face_with_openings(&mut s, panel, &bottom, -t, false);
                for (o, b) in top.iter().zip(&bottom) {
                    opening_walls(&mut s, o, b, t);
                }
            }
        }
    }
    if t > 0.0 {
        s.quad([[l, 0.0, -t], [l, w, -t], [l, w, 0.0], [l, 0.0, 0.0]], Part::DischargeEnd);
    }
    let back = deck.back_wall_height_m;
    s.quad([[0.0, 0.0, -t], [0.0, 0.0, back], [0.0, w, back], [0.0, w, -t]], Part::BackWall);
    if !deck.periodic_across {
        let h = deck.side_wall_height_m;
        s.quad([[0.0, 0.0, -t], [l, 0.0, -t], [l, 0.0, h], [0.0, 0.0, h]], Part::SideWall);
        s.quad([[0.0, w, -t], [0.0, w, h], [l, w, h], [l, w, -t]], Part::SideWall);
    }
    s
}

/// The rectangles of `panel` at height `z` outside every opening, facing up (`up`) or down.
fn face_with_openings(s: &mut Surface, panel: Rect, openings: &[Rect], z: f64, up: bool) {
    let cuts = |lo: f64, hi: f64, edges: &mut dyn Iterator<Item = f64>| {
        let mut c: Vec<f64> = std::iter::once(lo).chain(edges.filter(|e| *e > lo && *e < hi)).chain([hi]).collect();
        c.sort_by(f64::total_cmp);
        c.dedup();
        c
    };
    let xs = cuts(panel[0], panel[1], &mut openings.iter().flat_map(|o| [o[0], o[1]]));
    let ys = cuts(panel[2], panel[3], &mut openings.iter().flat_map(|o| [o[2], o[3]]));
    let part = if up { Part::TopFace } else { Part::BottomFace };
    for x in xs.windows(2) {
        for y in ys.windows(2) {
            let (mx, my) = (0.5 * (x[0] + x[1]), 0.5 * (y[0] + y[1]));
            if openings.iter().any(|o| mx > o[0] && mx < o[1] && my > o[2] && my < o[3]) {
                continue;
            }
            let (a, b, c, d) = ([x[0], y[0], z], [x[1], y[0], z], [x[1], y[1], z], [x[0], y[1], z]);
            s.quad(if up { [a, b, c, d] } else { [a, d, c, b] }, part);
        }
    }
}

/// The four walls of an opening, from its rectangle at the top face to the one at the bottom.
fn opening_walls(s: &mut Surface, top: &Rect, bottom: &Rect, t: f64) {
    let corner = |r: &Rect, i: usize, z: f64| match i {
        0 => [r[0], r[2], z],
        1 => [r[1], r[2], z],
        2 => [r[1], r[3], z],
        _ => [r[0], r[3], z],
    };
    // each wall faces into the opening: seen from inside it, top edge then bottom edge
    for i in 0..4 {
        let k = (i + 1) % 4;
        s.quad(
            [corner(top, i, 0.0), corner(bottom, i, -t), corner(bottom, k, -t), corner(top, k, 0.0)],
            Part::OpeningWall,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::ApertureLattice;
    use crate::deck::ApertureShape;

    fn deck(thickness_m: f64, taper_deg: f64) -> Deck {
        let mut lattice =
            ApertureLattice::from_count(ApertureShape::Square, (0.010, 0.010), (0.150, 0.150), (7, 7), None).unwrap();
        lattice.taper_rad = taper_deg.to_radians();
        Deck {
            material: 0,
            incline_rad: 0.0,
            panels_along: 2,
            panels_across: 2,
            panel_length_m: 0.150,
            panel_width_m: 0.150,
            thickness_m,
            panels: vec![lattice; 4],
            side_wall_height_m: 0.2,
            back_wall_height_m: 0.2,
            periodic_across: false,
        }
    }

    /// The top face is the deck less its openings (4 x 49 of 10 x 10 mm: 0.09 - 0.0196 m²),
    /// the bottom face the same less the tapered openings' widening, the walls of a straight
    /// opening 4 x 10 mm x 10 mm, and a tapered wall's a trapezoid of slant height t / cos(taper).
    #[test]
    fn the_faces_are_the_deck_less_its_openings() {
        let s = surface(&deck(0.010, 0.0));
        let openings = 196.0 * 1e-4;
        assert!((s.area_m2(Part::TopFace) - (0.09 - openings)).abs() < 1e-12);
        assert!((s.area_m2(Part::BottomFace) - (0.09 - openings)).abs() < 1e-12);
        assert!((s.area_m2(Part::OpeningWall) - 196.0 * 4.0 * 0.010 * 0.010).abs() < 1e-12);
        assert!((s.area_m2(Part::SideWall) - 2.0 * 0.3 * 0.21).abs() < 1e-12);
        let tapered = surface(&deck(0.010, 5.0));
        let k = 0.010 * 5f64.to_radians().tan();
        let bottom_openings = 196.0 * (0.010 + 2.0 * k).powi(2);
        assert!((tapered.area_m2(Part::BottomFace) - (0.09 - bottom_openings)).abs() < 1e-12);
        let wall = 0.5 * (0.010 + 0.010 + 2.0 * k) * 0.010 / 5f64.to_radians().cos();
        assert!((tapered.area_m2(Part::OpeningWall) - 196.0 * 4.0 * wall).abs() < 1e-12);
        let sheet = surface(&deck(0.0, 0.0));
        assert!(sheet.parts.iter().all(|p| matches!(p, Part::TopFace | Part::SideWall | Part::BackWall)));
        assert!((sheet.area_m2(Part::TopFace) - (0.09 - openings)).abs() < 1e-12);
    }
}
