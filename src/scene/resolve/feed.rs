//! The feed of a scene and a charge on its deck: size classes, their clump templates measured
//! and scaled, the feed box and rate; the charge's particles put in the classes.

use super::*;

/// A template read and measured once, in its own units: scaled per class later.
struct MeasuredTemplate {
    template: Template,
    mass: MassProperties,
    sieve: f64,
}

/// Reads, generates and measures every template of `feed.templates`, each cut to its
/// `max_spheres` largest spheres when the scene asks (`fidelity.max_clump_spheres`).
fn resolve_templates(c: &mut Checker, f: &RawFeed, max_spheres: Option<usize>) -> BTreeMap<String, MeasuredTemplate> {
    let mut out = BTreeMap::new();
    for (name, raw) in f.templates.iter().flatten() {
        let path = format!("feed.templates.{name}");
        let given = [raw.file.is_some(), raw.spheres.is_some(), raw.generate.is_some()].iter().filter(|x| **x).count();
        if given != 1 {
            c.fail_here(&path, "expected exactly one of `file`, `spheres` and `generate`");
            continue;
        }
        let scale = match raw.scale {
            Some(s) => c.positive(&format!("{path}.scale"), s, "a scale factor"),
            None => 1.0,
        };
        let made = if let Some(file) = &raw.file {
            let full = c.file.parent().unwrap_or(Path::new(".")).join(file);
            Template::read(&full, scale).map_err(|e| (format!("{path}.file"), e))
        } else if let Some(spheres) = &raw.spheres {
            let centres = spheres.iter().map(|s| glam::DVec3::new(s[0], s[1], s[2]) * scale).collect();
            let radii = spheres.iter().map(|s| s[3] * scale).collect();
            Template::new(name.clone(), centres, radii).map_err(|e| (format!("{path}.spheres"), e))
        } else {
            let g = raw.generate.as_ref().expect("one of the three is given");
            if g.spheres > MAX_GENERATED_SPHERES {
                c.fail(&format!("{path}.generate.spheres"), g.spheres, format!("at most {MAX_GENERATED_SPHERES}"));
                continue;
            }
            let shape = RockShape {
                spheres: g.spheres,
                elongation: g.elongation,
                flatness: g.flatness,
                min_radius: g.min_radius.unwrap_or(crate::clump::generate::DEFAULT_MIN_RADIUS),
            };
            crate::clump::generate::rock(name, shape, g.seed)
                .map(|t| t.scaled(scale))
                .map_err(|e| (format!("{path}.generate"), e))
        };
        let made = made.map(|t| match max_spheres {
            Some(n) => t.largest(n),
            None => t,
        });
        match made {
            Ok(template) => {
                let mass = mass_properties(&template);
                let sieve = sieve_size(&template);
                out.insert(name.clone(), MeasuredTemplate { template, mass, sieve });
            }
            Err((key, problem)) => c.fail_here(&key, problem),
        }
    }
    out
}

/// The templates of a clump class, scaled so that each one's sieve size is the class size.
fn class_clumps(
    c: &mut Checker,
    path: &str,
    class: &RawSizeClass,
    templates: &BTreeMap<String, MeasuredTemplate>,
    size_m: f64,
    density: f64,
    class_rate_kg_s: f64,
) -> Vec<ClassClump> {
    let Some(shares) = class.templates.as_ref().filter(|t| !t.is_empty()) else {
        c.fail_here(
            &format!("{path}.templates"),
            "a clump class names its templates and their mass shares, e.g. {rock-a: 0.6, rock-b: 0.4}",
        );
        return Vec::new();
    };
    let total: f64 = shares.values().sum();
    if !((total - 1.0).abs() <= 1e-6) {
        c.fail(&format!("{path}.templates"), total, "expected mass shares summing to 1");
    }
    let mut out = Vec::new();
    for (name, &share) in shares {
        let key = format!("{path}.templates.{name}");
        let share = c.in_range(&key, share, 0.0, 1.0, "a mass share");
        let Some(t) = templates.get(name) else {
            let known: Vec<&str> = templates.keys().map(String::as_str).collect();
            c.fail(&key, name, format!("no such template in feed.templates (there are: {})", known.join(", ")));
            continue;
        };
        let s = size_m / t.sieve;
        let m = &t.mass;
        let mass_kg = density * m.volume * s.powi(3);
        let axes = m.principal_axes;
        let spheres_m = t
            .template
            .centres
            .iter()
            .zip(&t.template.radii)
            .map(|(centre, r)| {
                let b = axes.transpose() * (*centre - m.centre_of_mass) * s;
                [b.x, b.y, b.z, r * s]
            })
            .collect();
        let inertia = m.principal_moments_per_density * density * s.powi(5);
        out.push(ClassClump {
            template: name.clone(),
            mass_share: share,
            scale: s,
            volume_m3: m.volume * s.powi(3),
            mass_kg,
            principal_inertia_kg_m2: inertia.to_array(),
            spheres_m,
            bounding_radius_m: m.bounding_radius * s,
            equivalent_radius_m: m.equivalent_radius * s,
            particles_per_s: class_rate_kg_s * share / mass_kg,
        });
    }
    out
}

pub(super) fn resolve_feed(
    c: &mut Checker,
    f: &RawFeed,
    names: &[String],
    materials: &[Material],
    deck: Option<&Deck>,
    duration_s: f64,
    max_clump_spheres: Option<usize>,
) -> Feed {
    let material = c.material("feed.material", &f.material, names);
    let density = materials.get(material).and_then(|m| m.density_kg_m3).unwrap_or(f64::NAN);
    let rate = c.positive("feed.mass_rate_t_h", f.mass_rate_t_h, "a feed rate") * 1000.0 / 3600.0;
    if f.classes.is_empty() {
        c.fail_here("feed.classes", "expected at least one size class");
    }
    let templates = resolve_templates(c, f, max_clump_spheres);
    let mut total_percent = 0.0;
    let mut sizes_seen: Vec<f64> = Vec::new();
    let classes: Vec<SizeClass> = f
        .classes
        .iter()
        .enumerate()
        .map(|(i, class)| {
            let path = format!("feed.classes[{i}]");
            let size = c.positive(&format!("{path}.size_mm"), class.size_mm, "a particle size") * MM;
            if sizes_seen.contains(&size) {
                c.fail(&format!("{path}.size_mm"), class.size_mm, "this size class is given twice");
            }
            sizes_seen.push(size);
            let percent =
                c.in_range(&format!("{path}.mass_percent"), class.mass_percent, 0.0, 100.0, "a mass percentage");
            total_percent += percent;
            let class_rate = rate * percent / 100.0;
            if class.shape == ParticleShape::Clump {
                let clumps = class_clumps(c, &path, class, &templates, size, density, class_rate);
                let per_s: f64 = clumps.iter().map(|k| k.particles_per_s).sum();
                return SizeClass {
                    size_m: size,
                    mass_fraction: percent / 100.0,
                    shape: class.shape,
                    radius_m: clumps.iter().map(|k| k.bounding_radius_m).fold(0.0, f64::max),
                    particle_mass_kg: if per_s > 0.0 { class_rate / per_s } else { f64::NAN },
                    particles_per_s: per_s,
                    clumps,
                };
            }
            if class.templates.is_some() {
                c.fail_here(&format!("{path}.templates"), "templates are for `shape: clump`; a sphere has none");
            }
            let radius = 0.5 * size;
            let particle_mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
            SizeClass {
                size_m: size,
                mass_fraction: percent / 100.0,
                shape: class.shape,
                radius_m: radius,
                particle_mass_kg: particle_mass,
                particles_per_s: class_rate / particle_mass,
                clumps: Vec::new(),
            }
        })
        .collect();
    if total_percent.is_finite() && (total_percent - 100.0).abs() > MASS_PERCENT_TOLERANCE && !f.classes.is_empty() {
        c.fail(
            "feed.classes",
            format!("{total_percent} % in all"),
            format!("expected mass_percent summing to 100 (within {MASS_PERCENT_TOLERANCE})"),
        );
    }

    let x = c.interval("feed.box.x_mm", f.feed_box.x_mm, "mm along the flow");
    let y = c.interval("feed.box.y_mm", f.feed_box.y_mm, "mm across the deck");
    let z = c.interval("feed.box.z_mm", f.feed_box.z_mm, "mm above the deck");
    let box_min = [x[0] * MM, y[0] * MM, z[0] * MM];
    let box_max = [x[1] * MM, y[1] * MM, z[1] * MM];
    let largest = classes.iter().map(|k| k.size_m).fold(0.0, f64::max);
    // (a deck with no panels is reported on its own; its zero size would only repeat it here)
    if let Some(deck) = deck.filter(|d| d.length_m() > 0.0 && d.width_m() > 0.0) {
        let (length, width) = (deck.length_m(), deck.width_m());
        if box_min[0] < 0.0 || box_max[0] > length {
            c.fail(
                "feed.box.x_mm",
                format!("{x:?}"),
                format!("expected the feed box over the deck, within [0, {}] mm", length / MM),
            );
        }
        if box_min[1] < 0.0 || box_max[1] > width {
            c.fail(
                "feed.box.y_mm",
                format!("{y:?}"),
                format!("expected the feed box within the deck width [0, {}] mm", width / MM),
            );
        }
        if box_min[2] < 0.5 * largest {
            c.fail(
                "feed.box.z_mm",
                format!("{z:?}"),
                format!(
                    "expected the box to start at least half the largest size ({} mm) above the deck",
                    0.5 * largest / MM
                ),
            );
        }
        let room = [box_max[0] - box_min[0], box_max[1] - box_min[1], box_max[2] - box_min[2]];
        if room.iter().any(|r| *r < largest) && c.problems.is_empty() {
            c.fail(
                "feed.box",
                format!("{} x {} x {} mm", room[0] / MM, room[1] / MM, room[2] / MM),
                format!("expected every side at least the largest particle size ({} mm)", largest / MM),
            );
        }
    }
    let initial_velocity = c.vector("feed.initial_velocity_m_s", f.initial_velocity_m_s);
    let stop_s = match f.stop_s {
        Some(s) => c.non_negative("feed.stop_s", s, "a stop time"),
        None => duration_s,
    };
    Feed {
        material,
        mass_rate_kg_s: rate,
        classes,
        box_min_m: box_min,
        box_max_m: box_max,
        initial_velocity_m_s: initial_velocity,
        stop_s,
    }
}

/// How far a charged particle's diameter may be from its class's sieve size, m: files carry
/// sizes written in decimal.
const CLASS_SIZE_TOLERANCE_M: f64 = 1e-6;

/// A charge on a deck: every particle in the size class of its diameter, from the feed's classes
/// or the charge's own `size_classes_mm`.
pub(super) fn charge_classes(
    c: &mut Checker,
    mut p: InitialParticles,
    raw: &crate::scene::raw::RawParticlesFile,
    feed: Option<&Feed>,
) -> InitialParticles {
    let sizes_m: Vec<f64> = match (feed, &raw.size_classes_mm) {
        (Some(_), Some(_)) => {
            c.fail_here(
                "particles.size_classes_mm",
                "the scene has a feed: its classes are the charge's, remove this key",
            );
            return p;
        }
        (Some(f), None) => {
            let clump_feed = f.classes.iter().any(|k| !k.clumps.is_empty());
            if !p.data.template.is_empty() {
                return clump_charge(c, p, raw, f);
            }
            if clump_feed {
                c.fail_here("particles.file", "a charge of spheres cannot join a feed of clumps");
                return p;
            }
            f.classes.iter().map(|k| k.size_m).collect()
        }
        _ if !p.data.template.is_empty() => {
            c.fail_here(
                "particles.file",
                "a charge of clumps takes its templates from the feed's classes: add a `feed` of clumps",
            );
            return p;
        }
        (None, Some(sizes)) => {
            for (i, &s) in sizes.iter().enumerate() {
                c.positive(&format!("particles.size_classes_mm[{i}]"), s, "a sieve size");
            }
            sizes.iter().map(|s| s * MM).collect()
        }
        (None, None) => {
            c.fail_here(
                "particles",
                "a charge on a deck needs size classes: add `size_classes_mm` (or a feed, whose classes it takes)",
            );
            return p;
        }
    };
    let mut classes = Vec::with_capacity(p.count);
    for (row, &r) in p.data.radius_m.iter().enumerate() {
        let class = sizes_m.iter().position(|&s| (2.0 * r - s).abs() <= CLASS_SIZE_TOLERANCE_M);
        match class {
            Some(k) => classes.push(k as u16),
            None => {
                let known: Vec<String> = sizes_m.iter().map(|s| format!("{}", s / MM)).collect();
                c.fail(
                    "particles.file",
                    &raw.file,
                    format!(
                        "particle {} (row {}) has diameter {} mm: expected one of the size classes ({} mm)",
                        p.data.id[row],
                        row + 1,
                        2.0 * r / MM,
                        known.join(", ")
                    ),
                );
                return p;
            }
        }
    }
    p.class_sizes_m = sizes_m;
    p.classes = Some(classes);
    p
}

/// A charge of clumps: each row names its class and its template among the class's clumps.
fn clump_charge(
    c: &mut Checker,
    mut p: InitialParticles,
    raw: &crate::scene::raw::RawParticlesFile,
    feed: &Feed,
) -> InitialParticles {
    for (row, (&class, &template)) in p.data.size_class.iter().zip(&p.data.template).enumerate() {
        let known = feed.classes.get(class as usize).map(|k| k.clumps.len());
        let why = match known {
            None => Some(format!("size_class {class}: the feed has {} classes", feed.classes.len())),
            Some(0) => Some(format!("size_class {class} is a class of spheres in the feed")),
            Some(n) if template as usize >= n => {
                Some(format!("template {template}: its class {class} has {n} templates"))
            }
            Some(_) => None,
        };
        if let Some(why) = why {
            c.fail("particles.file", &raw.file, format!("particle {} (row {}): {why}", p.data.id[row], row + 1));
            return p;
        }
    }
    p.class_sizes_m = feed.classes.iter().map(|k| k.size_m).collect();
    p.classes = Some(p.data.size_class.clone());
    p
}
