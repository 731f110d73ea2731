//! `screenflow export`: the files open in the viewers' own readers (OVITO's Python module for the
//! LAMMPS dump and the deck's VTP sequence; PyVista's PVD reader and VTK's XML readers for the
//! ParaView collection) and hold what the states table holds; the deck is the scene's, at its
//! place in each frame; a clump is its spheres; a run without states says how to get them.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::clump_screen::duckdb_rows;
use crate::common::{python, repo, scratch, screenflow, stderr};

/// The smoke scene for 1 s with states every 0.25 s (velocity and size): four frames.
fn sphere_run() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let run = scratch("export-spheres").join("run");
        let out = screenflow(&[
            "simulate",
            "scenes/smoke.yaml",
            "--out",
            run.to_str().unwrap(),
            "--quiet",
            "--set",
            "time.duration_s=1.0",
            "--set",
            "outputs.states={interval_s: 0.25, columns: [velocity, size]}",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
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
    let frames = seen["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4, "samples at 0.25, 0.5, 0.75, 1.0 s");
    assert_eq!(seen["deck_frames"], 4);
    for (n, frame) in frames.iter().enumerate() {
        let t = 0.25 * (n + 1) as f64;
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

/// ParaView's collection: four time values (the samples' simulated times), each with the
/// particles (one vertex each, radius, class, id and velocity arrays, the states' positions)
/// and the deck, whose top face has one boundary loop per opening of the scene plus the outer
/// one, the area of the deck less its openings, and lies where the vibration has moved it.
#[test]
fn paraview_reads_the_collection_and_the_deck() {
    let run = sphere_run();
    let dir = export(run, "paraview", &["--every", "2"]);
    let seen = read("paraview", &dir);
    // (a sample's time is its step times dt: 0.75 s is 0.7500000000000001)
    let times = numbers(&seen["times"]);
    assert!(times.len() == 2 && (times[0] - 0.25).abs() < 1e-12 && (times[1] - 0.75).abs() < 1e-12, "{times:?}");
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
    for (k, t) in [0.25, 0.75].into_iter().enumerate() {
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
    let out = screenflow(&[
        "simulate",
        "scenes/open-area-7x7-clumps.yaml",
        "--out",
        run.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.duration_s=0.1",
        "--set",
        "outputs.states={interval_s: 0.1, columns: [size]}",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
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
    let out = screenflow(&[
        "simulate",
        "scenes/smoke.yaml",
        "--out",
        run.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.duration_s=0.05",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = screenflow(&["export", run.to_str().unwrap(), "--to", "paraview"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(message.contains("no sampled states") && message.contains("outputs.states.interval_s"), "{message}");
}
