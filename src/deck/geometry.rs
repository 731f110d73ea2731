//! The deck's geometry as a scene resolves it (sizes in m, angles in rad), and its frame.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::ApertureLattice;

/// The deck as a scene resolves it: panels, their lattices, plate and walls. It is part of the
/// resolved scene (and of a run's manifest, read back by `export` to draw the deck).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Deck {
    /// Index of the deck's material in the scene's materials.
    pub material: usize,
    pub incline_rad: f64,
    pub panels_along: u32,
    pub panels_across: u32,
    pub panel_length_m: f64,
    pub panel_width_m: f64,
    pub thickness_m: f64,
    /// Lattice of every panel, `along * panels_across + across`.
    pub panels: Vec<ApertureLattice>,
    /// 0 when the sides are periodic.
    pub side_wall_height_m: f64,
    pub back_wall_height_m: f64,
    /// A strip with periodic sides (`fidelity.strip_pitches`): no side walls, and across the
    /// flow the deck repeats with its width as period.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub periodic_across: bool,
}

impl Deck {
    /// The deck frame at the deck's mean position.
    pub fn frame(&self) -> DeckFrame {
        DeckFrame::new(self.incline_rad)
    }
    /// How far the plate moves from its mean position along each deck axis when it vibrates
    /// with `amplitude_m` along the unit world direction `direction_world`: it moves by
    /// A d sin(w t + phase), so at most A |d_k| per axis, m.
    pub fn stroke_m(&self, direction_world: DVec3, amplitude_m: f64) -> DVec3 {
        self.frame().to_deck(direction_world).abs() * amplitude_m
    }
    pub fn length_m(&self) -> f64 {
        f64::from(self.panels_along) * self.panel_length_m
    }
    pub fn width_m(&self) -> f64 {
        f64::from(self.panels_across) * self.panel_width_m
    }
    pub fn panel(&self, along: u32, across: u32) -> &ApertureLattice {
        &self.panels[(along * self.panels_across + across) as usize]
    }
    pub fn aperture_count(&self) -> u64 {
        self.panels.iter().map(ApertureLattice::aperture_count).sum()
    }
    /// Open area as a fraction of the deck surface.
    pub fn open_area_fraction(&self) -> f64 {
        let open: f64 = self.panels.iter().map(ApertureLattice::open_area_m2).sum();
        open / (self.length_m() * self.width_m())
    }
    /// Smallest opening dimension over all panels (the aperture width of the screen), m.
    pub fn smallest_opening_m(&self) -> f64 {
        self.panels.iter().map(|p| p.opening_along_m.min(p.opening_across_m)).fold(f64::INFINITY, f64::min)
    }
}

/// The deck frame in the world, at the deck's mean position.
#[derive(Debug, Clone, Copy)]
pub struct DeckFrame {
    pub ex: DVec3,
    pub ey: DVec3,
    pub ez: DVec3,
}

impl DeckFrame {
    pub fn new(incline_rad: f64) -> Self {
        let (s, c) = incline_rad.sin_cos();
        DeckFrame { ex: DVec3::new(c, 0.0, -s), ey: DVec3::Y, ez: DVec3::new(s, 0.0, c) }
    }
    /// World point to deck coordinates.
    #[inline]
    pub fn to_deck(&self, p: DVec3) -> DVec3 {
        DVec3::new(p.dot(self.ex), p.dot(self.ey), p.dot(self.ez))
    }
    /// Deck coordinates (or a deck-frame vector) to the world.
    #[inline]
    pub fn to_world(&self, d: DVec3) -> DVec3 {
        self.ex * d.x + self.ey * d.y + self.ez * d.z
    }
}
