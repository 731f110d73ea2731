//! Fates on the screen, judged against the moving deck: a particle resting on a vibrating deck
//! never passes, whatever the plate's thickness; the fines' partition is continuous in the
//! thickness (the old criterion, the deck at its mean position, jumped between 1 and 3 mm); a
//! charge placed on the deck (a batch test) gets its feed events, its fates, its passage curve,
//! and the same bits after a kill and resume and on two threads.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::clump_screen::duckdb_rows;
use crate::common::{repo, scratch, screenflow, stderr};

/// The study's rock and deck, contact model, incline and vibration (4 mm at 25 Hz along 95
/// degrees: 3.86 mm normal to the deck at its peak), on `along x across` panels of 150 mm,
/// `thickness_mm` thick, with square apertures; `rest` adds the scene's own sections.
fn scene(name: &str, along: u32, across: u32, thickness_mm: f64, apertures: &str, rest: &str) -> String {
    let wall = repo().join("scenes/open-area-7x7.yaml");
    let base = std::fs::read_to_string(wall).unwrap();
    // the study's materials, contact and interactions, as the bundled scene has them
    let start = base.find("materials:").unwrap();
    let end = base.find("deck:").unwrap();
    format!(
        "name: {name}\nseed: 5\nthreads: 1\n{}{}deck:\n  material: polyurethane\n  incline_deg: 10\n  \
         panels_along: {along}\n  panels_across: {across}\n  panel_length_mm: 150\n  panel_width_mm: 150\n  \
         thickness_mm: {thickness_mm}\n  apertures:\n{apertures}\n  side_walls: {{height_mm: 150}}\n  \
         back_wall: {{height_mm: 150}}\nvibration: {{amplitude_mm: 4.0, frequency_hz: 25, angle_deg: 95}}\n{rest}",
        "time: {dt_s: 5.0e-6, duration_s: DURATION}\n",
        &base[start..end]
    )
}

/// Writes a charge file (deck frame, at rest) and returns its name.
fn charge(dir: &Path, spheres: &[(f64, f64, f64, f64)]) -> String {
    let mut csv = String::from("x_m,y_m,z_m,radius_m\n");
    for (x, y, z, r) in spheres {
        let _ = writeln!(csv, "{x},{y},{z},{r}");
    }
    std::fs::write(dir.join("charge.csv"), csv).unwrap();
    "charge.csv".to_string()
}

fn run_scene(dir: &Path, text: &str, extra: &[&str]) -> PathBuf {
    let path = dir.join("scene.yaml");
    std::fs::write(&path, text).unwrap();
    let run = dir.join("run");
    let mut args = vec!["simulate", path.to_str().unwrap(), "--out", run.to_str().unwrap(), "--quiet", "--overwrite"];
    args.extend_from_slice(extra);
    let out = screenflow(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    run
}

fn count(run: &Path, query: &str) -> i64 {
    duckdb_rows(run, query)[0].trim().parse().unwrap()
}

/// Twenty 2.8 mm spheres lie on a deck whose 1 mm apertures they cannot pass, the deck at the
/// bottom of its stroke (phase -90 degrees: 3.86 mm below its mean position), for 0.4 s (10
/// periods, Gamma 9.87: they fly and land at every phase of the plate). None may pass, on a
/// sheet, a 0.5 mm and a 10 mm plate. On the two thin decks their centres are below the
/// underside of the plate at its mean position (the states say so): the old criterion passed
/// them.
#[test]
fn a_particle_resting_on_a_vibrating_deck_never_passes() {
    for thickness in [0.0, 0.5, 10.0] {
        let dir = scratch(&format!("fates-resting-{thickness}"));
        let r = 1.4e-3;
        // resting on the plate at its lowest: 4 mm x sin(105 degrees) below the mean position
        let z = -0.004 * 105f64.to_radians().sin() + r - 1e-6;
        let spheres: Vec<_> =
            (0..20).map(|i| (0.2 + 0.01 * f64::from(i), 0.03 + 0.004 * f64::from(i % 5), z, r)).collect();
        let file = charge(&dir, &spheres);
        let apertures = "    shape: square\n    width_mm: 1\n    layout:\n      count: {along: 5, across: 5}";
        let rest = format!(
            "particles: {{file: {file}, material: rock, size_classes_mm: [2.8]}}\n\
             outputs: {{events: true, states: {{interval_s: 0.0005}}}}\n"
        );
        let text = scene("resting", 4, 1, thickness, apertures, &rest)
            .replace("DURATION", "0.4")
            .replace("angle_deg: 95}", "angle_deg: 95, phase_deg: -90}");
        let run = run_scene(&dir, &text, &[]);
        let events =
            |kind: &str| count(&run, &format!("SELECT count(*) FROM 'RUN/events/*.parquet' WHERE event = '{kind}'"));
        assert_eq!(events("feed"), 20, "thickness {thickness}: the charge is fed at t = 0");
        assert_eq!(events("pass"), 0, "thickness {thickness}: a particle on the plate passed");
        assert_eq!(events("lost") + events("discharge"), 0, "thickness {thickness}");
        assert!(events("deck_contact") == 20, "thickness {thickness}: every sphere touched the plate");
        let lowest: f64 = duckdb_rows(&run, "SELECT min(z_m) FROM 'RUN/states/*.parquet'")[0].trim().parse().unwrap();
        let below_mean_underside = lowest < -thickness * 1e-3;
        assert_eq!(below_mean_underside, thickness < 1.0, "thickness {thickness}: lowest centre {lowest} m");
    }
}

/// The open-area deck (7 x 7 apertures of 10 mm per panel) cut to 2 x 1 panels, fed the
/// study's size distribution at 1.25 t/h (the 2.5 t/h of the full width) for 1.5 s; the
/// partition to oversize of the 2.8 and 4.7 mm classes over [0.5, 1.5) s on decks of 0, 0.5,
/// 1 and 3 mm. They agree within 3 standard errors of the difference (binomial, by count: the
/// partition of about 900 and 260 particles, se 0.016 and 0.031). With the old criterion the
/// 0.5 and 1 mm decks passed nearly every fine particle (partition about 0.01).
#[test]
fn the_fines_partition_is_continuous_in_the_deck_thickness() {
    let results: Vec<(f64, Vec<(f64, f64, f64)>)> = std::thread::scope(|s| {
        let handles: Vec<_> = [0.0, 0.5, 1.0, 3.0]
            .into_iter()
            .map(|thickness| {
                s.spawn(move || {
                    let dir = scratch(&format!("fates-continuity-{thickness}"));
                    let apertures = "    shape: square\n    width_mm: 10\n    layout:\n      count: {along: 7, across: 7}";
                    let feed = "feed:\n  material: rock\n  mass_rate_t_h: 1.25\n  classes:\n\
                        \x20   - {size_mm: 26.6, mass_percent: 10, shape: sphere}\n\
                        \x20   - {size_mm: 20.6, mass_percent: 10, shape: sphere}\n\
                        \x20   - {size_mm: 15.7, mass_percent: 20, shape: sphere}\n\
                        \x20   - {size_mm: 12.1, mass_percent: 8, shape: sphere}\n\
                        \x20   - {size_mm: 9.5, mass_percent: 14, shape: sphere}\n\
                        \x20   - {size_mm: 6.7, mass_percent: 14, shape: sphere}\n\
                        \x20   - {size_mm: 4.7, mass_percent: 14, shape: sphere}\n\
                        \x20   - {size_mm: 2.8, mass_percent: 10, shape: sphere}\n\
                        \x20 box: {x_mm: [20, 140], y_mm: [15, 135], z_mm: [80, 250]}\n\
                        \x20 initial_velocity_m_s: [0.0, 0.0, -0.5]\noutputs: {events: true}\n";
                    let text = scene("continuity", 2, 1, thickness, apertures, feed).replace("DURATION", "1.5");
                    let run = run_scene(&dir, &text, &[]);
                    let rows = duckdb_rows(
                        &run,
                        "SELECT size_mm, sum((event = 'discharge')::INT), sum((event = 'pass')::INT) \
                         FROM 'RUN/events/*.parquet' WHERE time_s >= 0.5 AND size_mm < 5 AND event IN ('pass', 'discharge') \
                         GROUP BY size_mm ORDER BY size_mm",
                    );
                    let partition = rows
                        .iter()
                        .map(|l| {
                            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                            let n = v[1] + v[2];
                            let p = v[1] / n;
                            (v[0], p, (p * (1.0 - p) / n).sqrt())
                        })
                        .collect();
                    (thickness, partition)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (t, p) in &results {
        eprintln!("thickness {t} mm: {p:?}");
        assert_eq!(p.len(), 2, "both fine classes reported: {p:?}");
        for (size, value, se) in p {
            assert!(*value > 0.1 && *se < 0.05, "{t} mm, {size} mm: partition {value} +- {se}");
        }
    }
    for a in &results {
        for b in &results {
            for (pa, pb) in a.1.iter().zip(&b.1) {
                let se = (pa.2 * pa.2 + pb.2 * pb.2).sqrt();
                assert!(
                    (pa.1 - pb.1).abs() < 3.0 * se,
                    "{} mm class: {} mm gives {:.3}, {} mm gives {:.3} (se of the difference {se:.3})",
                    pa.0,
                    a.0,
                    pa.1,
                    b.0,
                    pb.1
                );
            }
        }
    }
}

/// A small charge on the pilot deck (10.5 mm apertures): 400 spheres of four classes in a
/// lattice over the first panel, at rest, for 0.6 s with a checkpoint every 0.1 s.
fn batch_scene(dir: &Path) -> String {
    let sizes = [0.0266, 0.0095, 0.0047, 0.0028];
    let mut spheres = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..4 {
                let size = sizes[(i + j + k) % 4];
                spheres.push((
                    0.02 + 0.03 * f64::from(i as u32),
                    0.02 + 0.028 * f64::from(j as u32),
                    0.016 + 0.03 * k as f64,
                    size / 2.0,
                ));
            }
        }
    }
    let file = charge(dir, &spheres);
    let apertures = "    shape: square\n    width_mm: 10.5\n    layout:\n      count: {along: 7, across: 7}";
    let rest = format!(
        "particles: {{file: {file}, material: rock, size_classes_mm: [26.6, 9.5, 4.7, 2.8]}}\n\
         outputs: {{events: true, diagnostics: {{interval_s: 0.05}}, checkpoint: {{interval_s: 0.1}}}}\n"
    );
    scene("batch", 6, 2, 10.0, apertures, &rest).replace("DURATION", "0.6")
}

/// The batch test: every charged particle is fed once at t = 0 and has at most one terminal
/// event, the others are in the final state; the balance closes exactly; the passage curve of
/// each class never falls and ends at the class's passed mass in the events; and the run is the
/// same bits on two threads and after a kill at a checkpoint and a resume.
#[test]
fn a_charge_on_the_deck_is_screened_as_a_batch() {
    let dir = scratch("fates-batch");
    let text = batch_scene(&dir);
    let run = run_scene(&dir, &text, &[]);
    let one = |q: &str| count(&run, q);
    assert_eq!(one("SELECT count(*) FROM 'RUN/events/*.parquet' WHERE event = 'feed' AND time_s = 0"), 400);
    assert_eq!(one("SELECT count(*) FROM 'RUN/events/*.parquet' WHERE event = 'feed'"), 400);
    let terminal = one("SELECT count(*) FROM 'RUN/events/*.parquet' WHERE event IN ('pass', 'discharge', 'lost')");
    let distinct = one(
        "SELECT count(DISTINCT particle_id) FROM 'RUN/events/*.parquet' WHERE event IN ('pass', 'discharge', 'lost')",
    );
    assert_eq!(terminal, distinct, "one terminal event per particle");
    let staying = one("SELECT count(*) FROM 'RUN/final_states/*.parquet'");
    assert_eq!(terminal + staying, 400, "every charged particle has a fate or stays");
    let overlap = one("SELECT count(*) FROM 'RUN/final_states/*.parquet' WHERE particle_id IN \
         (SELECT particle_id FROM 'RUN/events/*.parquet' WHERE event IN ('pass', 'discharge', 'lost'))");
    assert_eq!(overlap, 0);
    let passed = one("SELECT count(*) FROM 'RUN/events/*.parquet' WHERE event = 'pass'");
    assert!(passed > 20, "fines passed in 0.6 s: {passed}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["mass_balance_closes"], true);
    assert_eq!(m["mass_balance"]["fed_count"], 400);

    // the passage curve
    let out = screenflow(&["pipeline", "pipelines/batch.yaml", "--run", run.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let falls = duckdb_rows(
        &run,
        "SELECT count(*) FROM (SELECT passed_mass_kg - lag(passed_mass_kg) OVER (PARTITION BY size_class ORDER BY time_s) AS step \
         FROM 'RUN/metrics/passage.parquet') WHERE step < 0",
    );
    assert_eq!(falls[0].trim(), "0", "the cumulative passage never falls");
    let ends = duckdb_rows(
        &run,
        "WITH last AS (SELECT size_class, arg_max(passed_mass_kg, time_s) AS curve, max(time_s) AS t FROM 'RUN/metrics/passage.parquet' GROUP BY size_class), \
         ev AS (SELECT size_class, sum(mass_kg) AS passed FROM 'RUN/events/*.parquet' WHERE event = 'pass' GROUP BY size_class) \
         SELECT last.size_class, last.t, curve, coalesce(passed, 0) FROM last LEFT JOIN ev USING (size_class) ORDER BY 1",
    );
    assert_eq!(ends.len(), 4, "{ends:?}");
    for row in &ends {
        let v: Vec<f64> = row.split_whitespace().map(|x| x.parse().unwrap()).collect();
        assert!((v[1] - 0.6).abs() < 1e-9, "the curve ends at the run's end: {row}");
        assert!((v[2] - v[3]).abs() <= 1e-12 * v[3].max(1e-12), "class {}: curve ends at {} of {}", v[0], v[2], v[3]);
    }
    let rates = duckdb_rows(
        &run,
        "SELECT size_mm, passed_count, rate_constant_1_s FROM 'RUN/metrics/passage_rates.parquet' ORDER BY size_mm",
    );
    let k: Vec<f64> = rates.iter().map(|r| r.split_whitespace().nth(2).unwrap().parse().unwrap_or(0.0)).collect();
    assert!(k[0] > 0.0 && k[0] > k[2], "the fines pass faster than near-mesh: {rates:?}");

    // two threads, and a kill at the third checkpoint then a resume
    let reference = crate::resume::tables(&run);
    let two = dir.join("two-threads");
    std::fs::create_dir_all(&two).unwrap();
    std::fs::copy(dir.join("charge.csv"), two.join("charge.csv")).unwrap();
    let run2 = run_scene(&two, &text, &["--threads", "2"]);
    assert_eq!(crate::resume::tables(&run2), reference, "1 and 2 threads");
    let killed = dir.join("killed");
    let out = crate::resume::simulate(&dir.join("scene.yaml"), &killed, Some("checkpoint-rename:3"));
    assert_ne!(out.status.code(), Some(0), "the fault fired: {}", stderr(&out));
    let out = crate::resume::resume(&killed, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(crate::resume::tables(&killed), reference, "killed and resumed");
}

/// The bundled batch scene resolves, and its charge is the study's distribution: 2 kg, with
/// each class's mass share within one particle of the feed's.
#[test]
fn the_bundled_batch_charge_is_the_study_feed() {
    let scene = screenflow::scene::load(&repo().join("scenes/batch-charge.yaml")).unwrap();
    let p = scene.particles.as_ref().unwrap();
    let classes = p.classes.as_ref().unwrap();
    let shares = [10.0, 10.0, 20.0, 8.0, 14.0, 14.0, 14.0, 10.0];
    let mut mass = [0.0; 8];
    for (i, r) in p.data.radius_m.iter().enumerate() {
        mass[classes[i] as usize] += 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    }
    let total: f64 = mass.iter().sum();
    assert!((total - 2.0).abs() < 0.02, "{total} kg");
    for (k, m) in mass.iter().enumerate() {
        let one = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * (p.class_sizes_m[k] / 2.0).powi(3);
        assert!((m - 2.0 * shares[k] / 100.0).abs() <= one, "class {k}: {m} kg");
    }
}
