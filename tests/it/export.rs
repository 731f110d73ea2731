//! `screenflow export`: the files open in the viewers' own readers (OVITO's Python module for the
//! LAMMPS dump and the deck's VTP sequence; PyVista's PVD reader and VTK's XML readers for the
//! ParaView collection) and hold what the states table holds; the deck is the scene's, at its
//! place in each frame; a clump is its spheres; a run without states says how to get them.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::clump_screen::duckdb_rows;
use crate::common::{python, repo, scratch, screenflow, stderr};

/// Simulates `scene` into `run` with `--set` overrides `sets`.
fn simulate(scene: &str, run: &Path, sets: &[&str]) {
    let mut args = vec!["simulate", scene, "--out", run.to_str().unwrap(), "--quiet"];
    for set in sets {
        args.extend(["--set", set]);
    }
    let out = screenflow(&args);
    assert_eq!(out.status.code(), Some(0), "{scene}: {}", stderr(&out));
}

/// The smoke scene for 2 s with states every 0.5 s (velocity and size): four frames.
fn sphere_run() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let run = scratch("export-spheres").join("run");
        let states = "outputs.states={interval_s: 0.5, columns: [velocity, size]}";
        simulate("scenes/smoke.yaml", &run, &["time.duration_s=2.0", states]);
        run
    })
}

fn export(run: &Path, to: &str, extra: &[&str]) -> PathBuf {
    let dir = run.parent().unwrap().join(format!("export-{to}"));
    let mut args = vec!["export", run.to_str().unwrap(), "--to", to, "--out", dir.to_str().unwrap(), "--quiet"];
    args.extend(extra);
    let out = screenflow(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    dir
}

fn read(viewer: &str, dir: &Path) -> serde_json::Value {
    let out = std::process::Command::new(python())
        .arg(repo().join("tests/interop/read_export.py"))
        .args([viewer, dir.to_str().unwrap()])
        .output()
        .expect("python runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The states at `t`: (particle_id, [x, y, z], radius, size_class), by id.
fn states_at(run: &Path, t: f64) -> Vec<(u64, [f64; 3], f64, u64)> {
    duckdb_rows(
        run,
        &format!(
            "SELECT particle_id, x_m, y_m, z_m, radius_m, size_class FROM read_parquet('RUN/states/*.parquet') \
             WHERE abs(time_s - {t}) < 1e-9 ORDER BY particle_id"
        ),
    )
    .iter()
    .map(|l| {
        let v: Vec<&str> = l.split_whitespace().collect();
        let f = |i: usize| v[i].parse::<f64>().unwrap();
        (v[0].parse().unwrap(), [f(1), f(2), f(3)], f(4), v[5].parse().unwrap())
    })
    .collect()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn triples(v: &serde_json::Value) -> Vec<[f64; 3]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let n = numbers(p);
            [n[0], n[1], n[2]]
        })
        .collect()
}

/// The dump holds 9 decimals of a metre.
const DUMP_ROUNDING_M: f64 = 1e-9;

/// OVITO reads radii in single precision (a relative 6e-8) from the dump's 9 decimals.
fn radius_tolerance(r: f64) -> f64 {
    1e-7 * r + DUMP_ROUNDING_M
}

/// OVITO reads four frames of the dump, each with the states' particles at their positions and
/// radii (by id), the size class + 1 as the type, the simulated time and step; and the deck as a
/// sequence of four meshes.
#[test]
fn ovito_reads_the_dump_as_the_states_say() {
    let run = sphere_run();
    let dir = export(run, "ovito", &[]);
    let seen = read("ovito", &dir);
    // the dump cannot say its frame: README.txt beside it does
    let readme = std::fs::read_to_string(dir.join("README.txt")).unwrap();
    assert!(readme.contains("the deck frame at its mean position") && readme.contains("type (size class + 1)"));
    let frames = seen["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4, "samples at 0.5, 1.0, 1.5, 2.0 s");
    assert_eq!(seen["deck_frames"], 4);
    for (n, frame) in frames.iter().enumerate() {
        let t = 0.5 * (n + 1) as f64;
        assert!((frame["time_s"].as_f64().unwrap() - t).abs() < 1e-9, "{}", frame["time_s"]);
        assert_eq!(frame["timestep"].as_u64(), Some((t / 5e-6).round() as u64));
        let states = states_at(run, t);
        assert!(states.len() > 100, "{t} s: {} particles", states.len());
        assert_eq!(frame["count"].as_u64(), Some(states.len() as u64), "{t} s");
        let ids: Vec<u64> = frame["id"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect();
        let (positions, radii) = (triples(&frame["position"]), numbers(&frame["radius"]));
        let types: Vec<u64> = frame["type"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect();
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.sort_by_key(|&i| ids[i]);
        for (&i, (id, x, r, class)) in order.iter().zip(&states) {
            assert_eq!(ids[i], *id);
            assert_eq!(types[i], class + 1);
            assert!((radii[i] - r).abs() <= radius_tolerance(*r), "{id}: radius {} against {r}", radii[i]);
            for k in 0..3 {
                assert!((positions[i][k] - x[k]).abs() <= DUMP_ROUNDING_M, "{id}: {:?} against {x:?}", positions[i]);
            }
        }
    }
}

/// ParaView's collection, every second sample: two time values (their simulated times), each with the
/// particles (one vertex each, radius, class, id and velocity arrays, the states' positions)
/// and the deck, whose top face has one boundary loop per opening of the scene plus the outer
/// one, the area of the deck less its openings, and lies where the vibration has moved it.
#[test]
fn paraview_reads_the_collection_and_the_deck() {
    let run = sphere_run();
    let dir = export(run, "paraview", &["--every", "2"]);
    let seen = read("paraview", &dir);
    // (a sample's time is its step times dt, 1.5 s to within 1e-16)
    let times = numbers(&seen["times"]);
    assert!(times.len() == 2 && (times[0] - 0.5).abs() < 1e-12 && (times[1] - 1.5).abs() < 1e-12, "{times:?}");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    let check = screenflow(&["check", "scenes/smoke.yaml", "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    let apertures = report["deck"]["aperture_count"].as_u64().unwrap();
    assert_eq!(apertures, 196, "2 x 2 panels of 7 x 7");
    let open = report["deck"]["open_area_percent"].as_f64().unwrap() / 100.0;
    let v = &manifest["scene"]["vibration"];
    let (a, f, phase) =
        (v["amplitude_m"].as_f64().unwrap(), v["frequency_hz"].as_f64().unwrap(), v["phase_rad"].as_f64().unwrap());
    let d = numbers(&v["direction_world"]);
    let incline = manifest["scene"]["deck"]["incline_rad"].as_f64().unwrap();
    for (k, t) in [0.5, 1.5].into_iter().enumerate() {
        let p = &seen["particles"][k];
        let states = states_at(run, t);
        assert_eq!(p["count"].as_u64(), Some(states.len() as u64));
        assert_eq!(p["verts"].as_u64(), Some(states.len() as u64));
        let arrays: Vec<&str> = p["arrays"].as_array().unwrap().iter().map(|s| s.as_str().unwrap()).collect();
        assert_eq!(arrays, ["id", "particle_id", "radius_m", "size_class", "velocity_m_s"]);
        let (positions, radii) = (triples(&p["position"]), numbers(&p["radius"]));
        let ids: Vec<u64> = p["id"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect();
        for (id, x, r, _) in &states {
            let i = ids.iter().position(|j| j == id).unwrap_or_else(|| panic!("{t} s: particle {id} missing"));
            // the VTP carries the shortest round-trip decimal; VTK's ASCII parser reads it back
            // within an ulp or two (1e-17 m here): 1e-15 m
            let close = (0..3).all(|k| (positions[i][k] - x[k]).abs() < 1e-15) && (radii[i] - r).abs() < 1e-15;
            assert!(close, "{t} s: particle {id}: {:?} {} against {x:?} {r}", positions[i], radii[i]);
        }
        let deck = &seen["deck"][k];
        assert_eq!(deck["loops"].as_u64(), Some(apertures + 1), "{t} s: {deck}");
        let area = 0.3 * 0.3 * (1.0 - open);
        assert!((deck["area_m2"].as_f64().unwrap() - area).abs() < 1e-12, "{t} s: {deck} against {area}");
        // the top face at the plate's normal displacement A sin(w t + phase) (d . e_z)
        let dz = a * (2.0 * std::f64::consts::PI * f * t + phase).sin() * (d[0] * incline.sin() + d[2] * incline.cos());
        for key in ["z_min", "z_max"] {
            assert!((deck[key].as_f64().unwrap() - dz).abs() < 1e-12, "{t} s: {key} {} against {dz}", deck[key]);
        }
    }
}

/// A clump run: every clump of the states at 0.1 s is in the dump as its template's spheres,
/// each at the body's position plus its orientation applied to the template's offset (the
/// manifest's scene), with the body's id as the molecule and its own id, and OVITO reads the
/// orientation in x, y, z, w order.
#[test]
fn clumps_are_exported_as_their_spheres() {
    let run = scratch("export-clumps").join("run");
    let states = "outputs.states={interval_s: 0.1, columns: [size]}";
    simulate("scenes/open-area-7x7-clumps.yaml", &run, &["time.duration_s=0.1", states]);
    let dir = export(&run, "ovito", &[]);
    let seen = read("ovito", &dir);
    let frame = &seen["frames"][0];
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    let bodies = duckdb_rows(
        &run,
        "SELECT particle_id, size_class, template, x_m, y_m, z_m, qx, qy, qz, qw FROM \
         read_parquet('RUN/states/*.parquet') WHERE abs(time_s - 0.1) < 1e-9 ORDER BY particle_id",
    );
    assert!(bodies.len() > 50, "{} clumps at 0.1 s", bodies.len());
    let ids: Vec<u64> = frame["id"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect();
    let mols: Vec<u64> = frame["body"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect();
    let positions = triples(&frame["position"]);
    let radii = numbers(&frame["radius"]);
    let orientation: Vec<Vec<f64>> = frame["orientation"].as_array().unwrap().iter().map(numbers).collect();
    let mut spheres = 0;
    for line in &bodies {
        let v: Vec<&str> = line.split_whitespace().collect();
        let f = |i: usize| v[i].parse::<f64>().unwrap();
        let (id, class, template): (u64, usize, usize) =
            (v[0].parse().unwrap(), v[1].parse().unwrap(), v[2].parse().unwrap());
        let centre = glam::DVec3::new(f(3), f(4), f(5));
        let q = glam::DQuat::from_xyzw(f(6), f(7), f(8), f(9));
        let t = &manifest["scene"]["feed"]["classes"][class]["clumps"][template]["spheres_m"];
        for (j, s) in t.as_array().unwrap().iter().enumerate() {
            let s = numbers(s);
            let expected = centre + q * glam::DVec3::new(s[0], s[1], s[2]);
            let i = ids.iter().position(|k| *k == id * 1000 + j as u64).unwrap_or_else(|| panic!("sphere {j} of {id}"));
            assert_eq!(mols[i], id);
            assert!((radii[i] - s[3]).abs() <= radius_tolerance(s[3]));
            for k in 0..3 {
                assert!(
                    (positions[i][k] - expected[k]).abs() <= 2.0 * DUMP_ROUNDING_M,
                    "{id}/{j}: {:?} against {expected}",
                    positions[i]
                );
            }
            // OVITO keeps orientations (and radii) in single precision: 6e-8 of a unit quaternion
            let o = &orientation[i];
            assert!(
                (o[0] - q.x).abs() < 2e-7
                    && (o[1] - q.y).abs() < 2e-7
                    && (o[2] - q.z).abs() < 2e-7
                    && (o[3] - q.w).abs() < 2e-7
            );
            spheres += 1;
        }
    }
    assert_eq!(frame["count"].as_u64(), Some(spheres), "every sphere of every clump, nothing else");
}

#[test]
fn a_run_without_states_says_how_to_ask_for_them() {
    let run = scratch("export-no-states").join("run");
    simulate("scenes/smoke.yaml", &run, &["time.duration_s=0.05"]);
    let out = screenflow(&["export", run.to_str().unwrap(), "--to", "paraview"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(message.contains("no sampled states") && message.contains("outputs.states.interval_s"), "{message}");
}

/// render: the smoke run's bed at 2 s, side view. Every sphere of the sample lies in the picture
/// where the projection puts it, on a drawn pixel; a sphere that no nearer sphere covers shows
/// its own class's colour at its centre; the deck's plate is drawn at its displaced place along
/// the deck's length; every class's colour is in the legend. A sample nobody took is refused.
#[test]
fn render_draws_the_bed_at_two_seconds() {
    use screenflow::export::render::{DECK_COLOUR, Projection, View, class_colour};
    let run = sphere_run();
    let png = run.parent().unwrap().join("bed.png");
    let out = screenflow(&["render", run.to_str().unwrap(), "--at-s", "2", "--out", png.to_str().unwrap(), "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let image = image::open(&png).unwrap().to_rgb8();
    let scene = screenflow::export::RunScene::read(run).unwrap();
    let range = screenflow::export::Range { from_s: Some(1.99), to_s: Some(2.01), every: 1 };
    let mut frame = None;
    screenflow::export::for_each_frame(run, &scene, &range, |_, f| {
        frame = Some(f.clone());
        Ok(())
    })
    .unwrap();
    let frame = frame.unwrap();
    assert!(frame.id.len() > 1000, "{} particles at 2 s", frame.id.len());
    let p = Projection::fit(&scene, &frame, View::Side, 1600);
    assert_eq!(image.dimensions(), p.size);
    // the deck's 300 mm and 30 mm margins fill the width
    assert!((p.scale - 1600.0 / 0.36).abs() < 1e-9);
    let colours: Vec<[u8; 3]> = (0..8)
        .map(|k| {
            let c = class_colour(k);
            [c.0, c.1, c.2]
        })
        .collect();
    let pixel = |(x, y): (i32, i32)| -> Option<[u8; 3]> {
        (x >= 0 && y >= 0 && (x as u32) < p.size.0 && (y as u32) < p.size.1)
            .then(|| image.get_pixel(x as u32, y as u32).0)
    };
    let (mut inside, mut uncovered) = (0, 0);
    for i in 0..frame.id.len() {
        let at = p.pixel(frame.position_m[i]);
        let Some(c) = pixel(at) else { continue };
        inside += 1;
        assert_ne!(c, [255, 255, 255], "sphere {} at {at:?}: background", frame.id[i]);
        // nearer spheres (smaller y) are drawn after it: one whose disc (with its anti-aliased
        // rim) reaches its centre covers it
        let covered = (0..frame.id.len()).any(|j| {
            let q = p.pixel(frame.position_m[j]);
            let r = (frame.radius_m[j] * p.scale).round().max(1.0);
            frame.position_m[j][1] < frame.position_m[i][1]
                && (f64::from(q.0 - at.0).powi(2) + f64::from(q.1 - at.1).powi(2)).sqrt() <= r + 2.0
        });
        if !covered {
            uncovered += 1;
            assert_eq!(
                c, colours[frame.size_class[i] as usize],
                "sphere {} (class {})",
                frame.id[i], frame.size_class[i]
            );
        }
    }
    assert!(inside as f64 >= 0.99 * frame.id.len() as f64, "{inside} of {} spheres inside the picture", frame.id.len());
    assert!(uncovered > 100, "{uncovered} spheres with their own colour on top");
    // the plate: its section's middle row, from the feed end to the discharge end, moved by the
    // deck's displacement; spheres in its openings cover a little of it
    let d = scene.deck_displacement(frame.time_s);
    let deck = [DECK_COLOUR.0, DECK_COLOUR.1, DECK_COLOUR.2];
    let row: Vec<(i32, i32)> = (1..300).map(|k| p.pixel([k as f64 * 1e-3 + d.x, 0.0, -0.005 + d.z])).collect();
    let plate = row.iter().filter(|&&at| pixel(at) == Some(deck)).count();
    assert!(plate as f64 >= 0.8 * row.len() as f64, "{plate} of {} pixels of the plate's row", row.len());
    // the legend shows every class
    let present: std::collections::BTreeSet<[u8; 3]> = image.pixels().map(|px| px.0).collect();
    for c in &colours {
        assert!(present.contains(c), "class colour {c:?} missing");
    }
    let out = screenflow(&["render", run.to_str().unwrap(), "--at-s", "3.3"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("no sampled state in the time range"), "{}", stderr(&out));
}

/// render --movie: the four samples as an MP4 (ffmpeg, installed by .ci/run) of four frames of
/// the picture's size; without ffmpeg on PATH the command says how to get it (exit 2).
#[test]
fn render_makes_a_movie_with_ffmpeg() {
    let run = sphere_run();
    let movie = run.parent().unwrap().join("bed.mp4");
    let out =
        screenflow(&["render", run.to_str().unwrap(), "--movie", "--width", "640", "--out", movie.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let probe = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-show_entries", "stream=nb_read_frames,width", "-of", "csv=p=0"])
        .arg(&movie)
        .output()
        .expect("ffprobe runs (Debian's ffmpeg)");
    assert_eq!(String::from_utf8_lossy(&probe.stdout).trim(), "640,4");
    let without = std::process::Command::new(env!("CARGO_BIN_EXE_screenflow"))
        .args(["render", run.to_str().unwrap(), "--movie", "--out", "/tmp/never.mp4"])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(without.status.code(), Some(2));
    assert!(stderr(&without).contains("hint: install it (Debian: `apt-get install ffmpeg`)"), "{}", stderr(&without));
}

/// `outputs.states` a user can afford: a time range and a region (here the first panel along
/// the flow) write exactly the samples and the particles of a full run of the same scene that
/// fall in them (the same seed: the same particles; what is written changes nothing of the run).
#[test]
fn states_can_be_cut_to_a_time_range_and_a_region() {
    let dir = scratch("export-states-cut");
    let run = |name: &str, states: &str| {
        let run = dir.join(name);
        simulate("scenes/smoke.yaml", &run, &["time.duration_s=1.0", &format!("outputs.states={states}")]);
        run
    };
    let full = run("full", "{interval_s: 0.1, columns: [size]}");
    let cut = run("cut", "{interval_s: 0.1, columns: [size], from_s: 0.5, to_s: 0.8, region: {x_mm: [0, 150]}}");
    let query = "SELECT round(time_s, 6), particle_id, x_m, z_m FROM read_parquet('RUN/states/*.parquet')";
    let all = duckdb_rows(&full, &format!("{query} ORDER BY 1, 2"));
    let kept = duckdb_rows(&cut, &format!("{query} ORDER BY 1, 2"));
    let expected: Vec<&String> = all
        .iter()
        .filter(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            (0.5..=0.8).contains(&v[0]) && (0.0..=0.150).contains(&v[2])
        })
        .collect();
    assert!(expected.len() > 1000, "{} rows", expected.len());
    assert_eq!(kept.iter().collect::<Vec<_>>(), expected);
    let times =
        duckdb_rows(&cut, "SELECT DISTINCT round(time_s, 6) FROM read_parquet('RUN/states/*.parquet') ORDER BY 1");
    assert_eq!(times, ["0.5", "0.6", "0.7", "0.8"]);
}
