//! The aperture lattice of one deck panel: where its openings are, from the scene's layout.
//!
//! Panel-local coordinates: `u` along the flow from the panel's upstream edge, `v` across from
//! its edge at the smaller y. Openings are axis-aligned rectangles of `opening_u x opening_v`
//! centred at `first_u + i pitch_u, first_v + j pitch_v`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The shape of an aperture (a scene's `deck.apertures.shape`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ApertureShape {
    Square,
    Rectangular,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApertureLattice {
    pub shape: ApertureShape,
    /// Size of an opening along the flow, m.
    pub opening_along_m: f64,
    /// Size of an opening across the flow, m.
    pub opening_across_m: f64,
    pub count_along: u32,
    pub count_across: u32,
    /// Centre-to-centre spacing, m (the panel length when there is one opening).
    pub pitch_along_m: f64,
    pub pitch_across_m: f64,
    /// Centre of the first opening from the panel's upstream edge / its low-y edge, m.
    pub first_centre_along_m: f64,
    pub first_centre_across_m: f64,
    /// Relief angle of the aperture walls from the deck normal (0: straight walls), rad.
    pub taper_rad: f64,
}

/// How a lattice fails to fit its panel, for the scene validator to report.
#[derive(Debug, Clone, PartialEq)]
pub enum LatticeProblem {
    /// The openings are larger than the panel (or the panel minus its margins).
    DoesNotFit { direction: &'static str },
    /// Neighbouring openings touch or overlap: pitch <= opening.
    Overlapping { direction: &'static str, pitch_m: f64, opening_m: f64 },
}

impl ApertureLattice {
    /// Lattice of `count` openings per direction. Without a margin each opening sits centred in
    /// a cell of panel/count; with one, the outermost openings sit `margin` from the edges.
    pub fn from_count(
        shape: ApertureShape,
        opening: (f64, f64),
        panel: (f64, f64),
        count: (u32, u32),
        margin_m: Option<f64>,
    ) -> Result<Self, LatticeProblem> {
        let along = Axis::from_count(opening.0, panel.0, count.0, margin_m, "along")?;
        let across = Axis::from_count(opening.1, panel.1, count.1, margin_m, "across")?;
        Ok(Self::from_axes(shape, opening, along, across))
    }

    /// Lattice with a given pitch: as many openings as fit inside the margins, centred.
    pub fn from_pitch(
        shape: ApertureShape,
        opening: (f64, f64),
        panel: (f64, f64),
        pitch: (f64, f64),
        margin_m: f64,
    ) -> Result<Self, LatticeProblem> {
        let along = Axis::from_pitch(opening.0, panel.0, pitch.0, margin_m, "along")?;
        let across = Axis::from_pitch(opening.1, panel.1, pitch.1, margin_m, "across")?;
        Ok(Self::from_axes(shape, opening, along, across))
    }

    fn from_axes(shape: ApertureShape, opening: (f64, f64), along: Axis, across: Axis) -> Self {
        ApertureLattice {
            shape,
            opening_along_m: opening.0,
            opening_across_m: opening.1,
            count_along: along.count,
            count_across: across.count,
            pitch_along_m: along.pitch,
            pitch_across_m: across.pitch,
            first_centre_along_m: along.first,
            first_centre_across_m: across.first,
            taper_rad: 0.0,
        }
    }

    pub fn aperture_count(&self) -> u64 {
        u64::from(self.count_along) * u64::from(self.count_across)
    }

    /// Open area of the panel's openings, m2.
    pub fn open_area_m2(&self) -> f64 {
        self.aperture_count() as f64 * self.opening_along_m * self.opening_across_m
    }

    /// Smallest solid land between neighbouring openings or between an opening and the panel
    /// edge, m (the panel dimensions are needed for the edge).
    pub fn smallest_land_m(&self, panel_length_m: f64, panel_width_m: f64) -> f64 {
        let edge_along = self.first_centre_along_m - 0.5 * self.opening_along_m;
        let last_along = self.first_centre_along_m
            + f64::from(self.count_along - 1) * self.pitch_along_m
            + 0.5 * self.opening_along_m;
        let edge_across = self.first_centre_across_m - 0.5 * self.opening_across_m;
        let last_across = self.first_centre_across_m
            + f64::from(self.count_across - 1) * self.pitch_across_m
            + 0.5 * self.opening_across_m;
        let mut land = edge_along.min(panel_length_m - last_along).min(edge_across).min(panel_width_m - last_across);
        if self.count_along > 1 {
            land = land.min(self.pitch_along_m - self.opening_along_m);
        }
        if self.count_across > 1 {
            land = land.min(self.pitch_across_m - self.opening_across_m);
        }
        land
    }

    /// How much each opening's edge recedes at the bottom face of a plate `thickness_m` thick, m.
    pub fn bottom_widening_m(&self, thickness_m: f64) -> f64 {
        thickness_m * self.taper_rad.tan()
    }

    /// [`ApertureLattice::smallest_land_m`] at the bottom face, where tapered openings are wider.
    pub fn smallest_bottom_land_m(&self, panel_length_m: f64, panel_width_m: f64, thickness_m: f64) -> f64 {
        let w = 2.0 * self.bottom_widening_m(thickness_m);
        let bottom = ApertureLattice {
            opening_along_m: self.opening_along_m + w,
            opening_across_m: self.opening_across_m + w,
            ..self.clone()
        };
        bottom.smallest_land_m(panel_length_m, panel_width_m)
    }
}

/// One direction of the lattice.
struct Axis {
    count: u32,
    pitch: f64,
    first: f64,
}

/// Relative slack in the fit checks, so that a layout that fits exactly on paper is not
/// refused for a rounding error in mm-to-m conversion.
const FIT_SLACK: f64 = 1e-9;

impl Axis {
    fn from_count(
        opening: f64,
        panel: f64,
        count: u32,
        margin: Option<f64>,
        direction: &'static str,
    ) -> Result<Axis, LatticeProblem> {
        let axis = match margin {
            None => {
                let pitch = panel / f64::from(count);
                Axis { count, pitch, first: 0.5 * pitch }
            }
            Some(_) if count == 1 => Axis { count, pitch: panel, first: 0.5 * panel },
            Some(margin) => {
                let pitch = (panel - 2.0 * margin - opening) / f64::from(count - 1);
                Axis { count, pitch, first: margin + 0.5 * opening }
            }
        };
        axis.check(opening, panel, margin.unwrap_or(0.0), direction)
    }

    fn from_pitch(
        opening: f64,
        panel: f64,
        pitch: f64,
        margin: f64,
        direction: &'static str,
    ) -> Result<Axis, LatticeProblem> {
        let room = panel - 2.0 * margin - opening;
        if room < -FIT_SLACK * panel {
            return Err(LatticeProblem::DoesNotFit { direction });
        }
        let count = (room.max(0.0) / pitch * (1.0 + FIT_SLACK)).floor() as u32 + 1;
        let first = 0.5 * (panel - f64::from(count - 1) * pitch);
        Axis { count, pitch, first }.check(opening, panel, margin, direction)
    }

    fn check(self, opening: f64, panel: f64, margin: f64, direction: &'static str) -> Result<Axis, LatticeProblem> {
        if self.count > 1 && self.pitch <= opening * (1.0 + FIT_SLACK) {
            return Err(LatticeProblem::Overlapping { direction, pitch_m: self.pitch, opening_m: opening });
        }
        let low_edge = self.first - 0.5 * opening;
        let high_edge = self.first + f64::from(self.count - 1) * self.pitch + 0.5 * opening;
        if low_edge < margin - FIT_SLACK * panel || high_edge > panel - margin + FIT_SLACK * panel {
            return Err(LatticeProblem::DoesNotFit { direction });
        }
        if low_edge < 0.0 || high_edge > panel {
            return Err(LatticeProblem::DoesNotFit { direction });
        }
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The study's open-area series: 10 mm squares, 7x7, 6x6 and 5x5 per 150 mm panel.
    #[test]
    fn open_area_of_the_study_series() {
        for (n, expected_percent) in [(7, 21.78), (6, 16.00), (5, 11.11)] {
            let lattice =
                ApertureLattice::from_count(ApertureShape::Square, (0.010, 0.010), (0.150, 0.150), (n, n), None)
                    .unwrap();
            let percent = 100.0 * lattice.open_area_m2() / (0.150 * 0.150);
            // the study prints two decimals: 49/225 = 21.777..., 36/225 = 16, 25/225 = 11.111...
            assert!((percent - expected_percent).abs() < 0.005, "{n}x{n}: {percent}");
        }
    }

    #[test]
    fn pitch_layout_centres_what_fits() {
        // 150 mm panel, 10 mm openings at 30 mm pitch: floor(140/30)+1 = 5 openings spanning
        // 4*30 = 120 mm between centres, so the first centre is at (150-120)/2 = 15 mm.
        let lattice =
            ApertureLattice::from_pitch(ApertureShape::Square, (0.010, 0.010), (0.150, 0.150), (0.030, 0.030), 0.0)
                .unwrap();
        assert_eq!(lattice.count_along, 5);
        assert!((lattice.first_centre_along_m - 0.015).abs() < 1e-12);
        assert!((lattice.smallest_land_m(0.150, 0.150) - 0.010).abs() < 1e-12);
    }

    #[test]
    fn overlapping_and_oversized_openings_are_refused() {
        let overlap = ApertureLattice::from_count(ApertureShape::Square, (0.030, 0.030), (0.150, 0.150), (6, 6), None);
        assert!(matches!(overlap, Err(LatticeProblem::Overlapping { .. })));
        let too_big =
            ApertureLattice::from_pitch(ApertureShape::Square, (0.200, 0.010), (0.150, 0.150), (0.3, 0.03), 0.0);
        assert!(matches!(too_big, Err(LatticeProblem::DoesNotFit { direction: "along" })));
    }
}
