//! The deck of a scene: panels, their aperture lattices (count or pitch, margins, taper) and
//! walls, each rule checked with its YAML path.

use super::*;

pub(super) fn resolve_deck(c: &mut Checker, d: &RawDeck, names: &[String]) -> Deck {
    let material = c.material("deck.material", &d.material, names);
    let incline = c.in_range("deck.incline_deg", d.incline_deg, 0.0, 60.0, "an incline in degrees");
    for (path, n) in [("deck.panels_along", d.panels_along), ("deck.panels_across", d.panels_across)] {
        if n == 0 || n > 10_000 {
            c.fail(path, n, "expected 1 to 10000 panels");
        }
    }
    let length = c.positive("deck.panel_length_mm", d.panel_length_mm, "a panel length") * MM;
    let width = c.positive("deck.panel_width_mm", d.panel_width_mm, "a panel width") * MM;
    let thickness = c.non_negative("deck.thickness_mm", d.thickness_mm, "a panel thickness (0: a sheet)") * MM;
    let side = c.positive("deck.side_walls.height_mm", d.side_walls.height_mm, "a wall height") * MM;
    let back = c.positive("deck.back_wall.height_mm", d.back_wall.height_mm, "a wall height") * MM;

    let panel_count = (d.panels_along.min(10_000) * d.panels_across.min(10_000)) as usize;
    let default = resolve_apertures(c, "deck.apertures", &d.apertures, (length, width), thickness);
    let mut panels = vec![default; panel_count];
    for (i, o) in d.panel_overrides.iter().flatten().enumerate() {
        let path = format!("deck.panel_overrides[{i}]");
        if o.along >= d.panels_along {
            c.fail(
                &format!("{path}.along"),
                o.along,
                format!("expected a panel index below panels_along = {}", d.panels_along),
            );
            continue;
        }
        if o.across >= d.panels_across {
            c.fail(
                &format!("{path}.across"),
                o.across,
                format!("expected a panel index below panels_across = {}", d.panels_across),
            );
            continue;
        }
        let lattice = resolve_apertures(c, &format!("{path}.apertures"), &o.apertures, (length, width), thickness);
        panels[(o.along * d.panels_across + o.across) as usize] = lattice;
    }
    Deck {
        material,
        incline_rad: incline.to_radians(),
        panels_along: d.panels_along,
        panels_across: d.panels_across,
        panel_length_m: length,
        panel_width_m: width,
        thickness_m: thickness,
        panels,
        side_wall_height_m: side,
        back_wall_height_m: back,
        periodic_across: false,
    }
}

fn resolve_apertures(
    c: &mut Checker,
    path: &str,
    a: &RawApertures,
    panel: (f64, f64),
    thickness_m: f64,
) -> ApertureLattice {
    let width = c.positive(&format!("{path}.width_mm"), a.width_mm, "an aperture width") * MM;
    let opening = match a.shape {
        ApertureShape::Square => {
            if let Some(length) = a.length_mm {
                c.fail(
                    &format!("{path}.length_mm"),
                    length,
                    "square apertures take only width_mm; use shape: rectangular",
                );
            }
            if a.orientation.is_some() {
                c.fail_here(&format!("{path}.orientation"), "square apertures have no orientation");
            }
            (width, width)
        }
        ApertureShape::Rectangular => {
            let length = match a.length_mm {
                Some(l) => c.positive(&format!("{path}.length_mm"), l, "an aperture length") * MM,
                None => {
                    c.fail_here(path, "rectangular apertures need length_mm (the long side)");
                    width
                }
            };
            if length < width {
                c.fail(
                    &format!("{path}.length_mm"),
                    length / MM,
                    format!("expected the long side, at least width_mm = {}", width / MM),
                );
            }
            match a.orientation {
                Some(ApertureOrientation::AlongFlow) => (length, width),
                Some(ApertureOrientation::AcrossFlow) => (width, length),
                None => {
                    c.fail_here(path, "rectangular apertures need orientation: along_flow or across_flow");
                    (length, width)
                }
            }
        }
    };
    let placeholder = ApertureLattice::from_count(a.shape, (0.0, 0.0), (1.0, 1.0), (1, 1), None)
        .expect("a point opening fits a unit panel");
    if !(opening.0.is_finite() && opening.1.is_finite() && panel.0.is_finite() && panel.1.is_finite()) {
        return placeholder;
    }
    let layout_path = format!("{path}.layout");
    let result = match &a.layout {
        RawLayout::Count(n) => {
            let mut ok = true;
            for (key, count) in [("along", n.along), ("across", n.across)] {
                if count == 0 || count > 100_000 {
                    c.fail(&format!("{layout_path}.count.{key}"), count, "expected 1 to 100000 apertures");
                    ok = false;
                }
            }
            let margin =
                n.margin_mm.map(|m| c.non_negative(&format!("{layout_path}.count.margin_mm"), m, "a margin") * MM);
            if !ok || margin.is_some_and(f64::is_nan) {
                return placeholder;
            }
            ApertureLattice::from_count(a.shape, opening, panel, (n.along, n.across), margin)
        }
        RawLayout::Pitch(p) => {
            let along = c.positive(&format!("{layout_path}.pitch.along_mm"), p.along_mm, "a pitch") * MM;
            let across = c.positive(&format!("{layout_path}.pitch.across_mm"), p.across_mm, "a pitch") * MM;
            let margin = p
                .margin_mm
                .map(|m| c.non_negative(&format!("{layout_path}.pitch.margin_mm"), m, "a margin") * MM)
                .unwrap_or(0.0);
            if along.is_nan() || across.is_nan() || margin.is_nan() {
                return placeholder;
            }
            ApertureLattice::from_pitch(a.shape, opening, panel, (along, across), margin)
        }
    };
    match result {
        Ok(lattice) => with_taper(c, path, a, lattice, panel, thickness_m),
        Err(LatticeProblem::DoesNotFit { direction }) => {
            let (size, panel_size) = if direction == "along" { (opening.0, panel.0) } else { (opening.1, panel.1) };
            c.fail(
                path,
                format!("{} mm {direction} the flow", size / MM),
                format!("the apertures do not fit in the {} mm panel (with its margins)", panel_size / MM),
            );
            placeholder
        }
        Err(LatticeProblem::Overlapping { direction, pitch_m, opening_m }) => {
            c.fail(
                &layout_path,
                format!("pitch {:.3} mm {direction} the flow", pitch_m / MM),
                format!(
                    "neighbouring apertures touch or overlap: expected a pitch larger than the {} mm opening",
                    opening_m / MM
                ),
            );
            placeholder
        }
    }
}

/// The lattice with the taper of `a`: the tapered openings must stay apart and inside the panel
/// at the bottom face, and a sheet has no walls to taper.
fn with_taper(
    c: &mut Checker,
    path: &str,
    a: &RawApertures,
    mut lattice: ApertureLattice,
    panel: (f64, f64),
    thickness_m: f64,
) -> ApertureLattice {
    let Some(taper) = a.taper_deg else { return lattice };
    let key = format!("{path}.taper_deg");
    let taper = c.in_range(&key, taper, 0.0, 30.0, "a relief angle in degrees");
    if taper.is_nan() || thickness_m.is_nan() {
        return lattice;
    }
    if thickness_m == 0.0 && taper > 0.0 {
        c.fail(&key, taper, "a sheet deck (thickness_mm: 0) has no aperture walls to taper");
        return lattice;
    }
    lattice.taper_rad = taper.to_radians();
    let land = lattice.smallest_bottom_land_m(panel.0, panel.1, thickness_m);
    if land <= 0.0 {
        // the largest angle that keeps a land at the bottom, by bisection
        let (mut lo, mut hi) = (0.0f64, taper.to_radians());
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            let trial = ApertureLattice { taper_rad: mid, ..lattice.clone() };
            if trial.smallest_bottom_land_m(panel.0, panel.1, thickness_m) > 0.0 { lo = mid } else { hi = mid }
        }
        let largest = lo.to_degrees();
        c.fail(
            &key,
            taper,
            format!(
                "the openings widen by {:.2} mm a side at the bottom face and touch each other or the panel edge: \
                 expected at most {largest:.2} degrees for this thickness and lattice",
                lattice.bottom_widening_m(thickness_m) / MM
            ),
        );
        lattice.taper_rad = 0.0;
    }
    lattice
}
