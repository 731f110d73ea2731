//! Scene overrides (`--set KEY=VALUE`): each changes exactly what it says in the resolved
//! scene, the fidelity knobs among them; a bad one exits 2 naming its key; a run records them
//! and resumes with them.

use std::collections::BTreeSet;

use screenflow::scene::overrides;

use crate::common::{repo, scratch, screenflow, stderr};

/// Every leaf of a JSON value as `path = value`.
fn leaves(prefix: &str, v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => m.iter().for_each(|(k, v)| leaves(&format!("{prefix}.{k}"), v, out)),
        serde_json::Value::Array(a) => {
            a.iter().enumerate().for_each(|(i, v)| leaves(&format!("{prefix}[{i}]"), v, out))
        }
        leaf => {
            out.insert(format!("{prefix} = {leaf}"));
        }
    }
}

/// The resolved scene's leaf paths that differ between the smoke scene and the smoke scene with
/// `sets`, without the record of the overrides itself; indices of sequences shown as `[*]`.
fn changed(sets: &[&str]) -> BTreeSet<String> {
    let path = repo().join("scenes/smoke.yaml");
    let parsed: Vec<_> = sets.iter().map(|s| overrides::parse(s).unwrap()).collect();
    let (with, _) = screenflow::scene::load_with(&path, &parsed).unwrap();
    assert_eq!(with.overrides, sets.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    let (without, _) = screenflow::scene::load_with(&path, &[]).unwrap();
    let (mut a, mut b) = (BTreeSet::new(), BTreeSet::new());
    leaves("", &serde_json::to_value(&with).unwrap(), &mut a);
    leaves("", &serde_json::to_value(&without).unwrap(), &mut b);
    let star = |s: &String| {
        let key = s.split(" = ").next().unwrap().to_string();
        let mut out = String::new();
        let mut in_index = false;
        for ch in key.chars() {
            match ch {
                '[' => {
                    in_index = true;
                    out.push_str("[*]");
                }
                ']' => in_index = false,
                c if !in_index => out.push(c),
                _ => {}
            }
        }
        out
    };
    a.symmetric_difference(&b).map(star).filter(|k| !k.starts_with(".overrides")).collect()
}

fn set_of(keys: &[&str]) -> BTreeSet<String> {
    keys.iter().map(|k| k.to_string()).collect()
}

#[test]
fn each_override_changes_exactly_what_it_says() {
    assert_eq!(changed(&["deck.thickness_mm=6"]), set_of(&[".deck.thickness_m"]));
    assert_eq!(changed(&["deck.apertures.taper_deg=5"]), set_of(&[".deck.panels[*].taper_rad"]));
    // the feed runs to the end of the run unless the scene stops it
    assert_eq!(changed(&["time.duration_s=1"]), set_of(&[".duration_s", ".steps", ".feed.stop_s"]));
    assert_eq!(
        changed(&["time.dt_s=null", "time.dt_rayleigh_fraction=0.08"]),
        // the fidelity section appears in the resolved scene when a shortcut is taken
        set_of(&[".dt_s", ".steps", ".fidelity.dt_rayleigh_fraction", ".fidelity.youngs_modulus_scale"])
    );
    assert_eq!(
        changed(&["fidelity.youngs_modulus_scale=0.5"]),
        set_of(&[
            ".fidelity.youngs_modulus_scale",
            ".fidelity.dt_rayleigh_fraction",
            ".materials[*].youngs_modulus_pa",
            ".materials[*].shear_modulus_pa",
            ".interactions[*].effective_youngs_pa",
            ".interactions[*].effective_shear_pa",
        ])
    );
    // the values: half the modulus, and dt = 0.08 of the smallest Rayleigh time (57.94 us for
    // the 2.8 mm class of rock, E = 5e7 Pa, nu = 0.45, rho = 2700)
    let path = repo().join("scenes/smoke.yaml");
    let knobs: Vec<_> = ["fidelity.youngs_modulus_scale=0.5", "time.dt_s=null", "time.dt_rayleigh_fraction=0.08"]
        .iter()
        .map(|s| overrides::parse(s).unwrap())
        .collect();
    let (scene, _) = screenflow::scene::load_with(&path, &knobs).unwrap();
    let rock = scene.materials.iter().find(|m| m.name == "rock").unwrap();
    assert!((rock.youngs_modulus_pa - 2.5e7).abs() < 1e-6);
    // Rayleigh time scales as 1 / sqrt(E): 57.94 us sqrt(2)
    let expected = 0.08 * 57.94e-6 * 2f64.sqrt();
    assert!((scene.dt_s - expected).abs() < 1e-3 * expected, "dt {}", scene.dt_s);
}

#[test]
fn a_bad_override_exits_2_naming_its_key() {
    for (set, words) in [
        ("deck.bogus=1", "deck.bogus: unknown field `bogus`"),
        ("deck.thickness_mm=thick", "deck.thickness_mm"),
        ("deck.thickness_mm=-2", "deck.thickness_mm = -2"),
        ("feed.classes[20].size_mm=3", "feed.classes[20].size_mm"),
        ("fidelity.youngs_modulus_scale=3", "fidelity.youngs_modulus_scale = 3"),
        ("time.dt_rayleigh_fraction=0.1", "not both"),
        ("time.dt_s", "expected KEY=VALUE"),
    ] {
        for command in ["check", "simulate"] {
            let run = scratch("overrides-bad");
            let mut args = vec![command, "scenes/smoke.yaml", "--set", set];
            if command == "simulate" {
                args.extend(["--out", run.to_str().unwrap(), "--overwrite"]);
            }
            let out = screenflow(&args);
            assert_eq!(out.status.code(), Some(2), "{command} --set {set}: {}", stderr(&out));
            assert!(stderr(&out).contains(words), "{command} --set {set}: {}", stderr(&out));
        }
    }
}

/// A run with overrides: the manifest's scene has them applied and lists them, and the run
/// resumes from its checkpoint with them (the checkpoint keeps the effective scene).
#[test]
fn a_run_records_its_overrides_and_resumes_with_them() {
    let run = scratch("overrides-run");
    let sets = ["time.duration_s=0.06", "deck.thickness_mm=3", "outputs.checkpoint.interval_s=0.02"];
    let mut args = vec!["simulate", "tests/scenes/good/small-screen.yaml", "--out", run.to_str().unwrap(), "--quiet"];
    for s in &sets {
        args.extend(["--set", s]);
    }
    let out = screenflow(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["scene"]["overrides"], serde_json::json!(sets));
    assert!((manifest["scene"]["deck"]["thickness_m"].as_f64().unwrap() - 0.003).abs() < 1e-12);
    let complete = crate::resume::tables(&run);
    // killed at its second checkpoint and resumed: the same run
    let killed = scratch("overrides-killed");
    let mut args: Vec<String> =
        ["simulate", "tests/scenes/good/small-screen.yaml", "--out", killed.to_str().unwrap(), "--quiet"]
            .iter()
            .map(|s| s.to_string())
            .collect();
    for s in &sets {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_screenflow"))
        .args(&args)
        .current_dir(repo())
        .env("SCREENFLOW_FAULT", "checkpoint-rename:3")
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(0), "the fault fired");
    let out = crate::resume::resume(&killed, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(crate::resume::tables(&killed), complete);
}

/// The shape knob: `fidelity.max_clump_spheres=N` cuts every template of the study's clump scene
/// to its N largest spheres, and changes nothing but the clumps (their spheres and what follows
/// from them: scale to the sieve size, volume, mass, inertia, bounding radius; the class's
/// largest radius, particle mass and particles a second) and the fidelity record. With N = 1 every clump is one sphere of the class's size
/// (its sieve size is its diameter); N at least the largest template's 8 changes nothing.
#[test]
fn the_shape_knob_keeps_the_largest_spheres() {
    let path = repo().join("scenes/open-area-7x7-clumps.yaml");
    let load = |sets: &[&str]| {
        let parsed: Vec<_> = sets.iter().map(|s| overrides::parse(s).unwrap()).collect();
        screenflow::scene::load_with(&path, &parsed).unwrap().0
    };
    let full = load(&[]);
    let value = |s: &screenflow::scene::Scene| serde_json::to_value(s).unwrap();
    for n in [1usize, 3] {
        let set = format!("fidelity.max_clump_spheres={n}");
        let cut = load(&[&set]);
        assert_eq!(cut.fidelity.max_clump_spheres, Some(n as u32));
        let (feed, full_feed) = (cut.feed.as_ref().unwrap(), full.feed.as_ref().unwrap());
        for (class, full_class) in feed.classes.iter().zip(&full_feed.classes) {
            for (clump, full_clump) in class.clumps.iter().zip(&full_class.clumps) {
                assert_eq!(clump.template, full_clump.template);
                assert_eq!(clump.spheres_m.len(), n.min(full_clump.spheres_m.len()), "{set}: {}", clump.template);
                // the kept radii are the n largest, in template units (metres over the scale)
                let mut radii: Vec<f64> = full_clump.spheres_m.iter().map(|s| s[3] / full_clump.scale).collect();
                radii.sort_by(|a, b| b.total_cmp(a));
                let mut kept: Vec<f64> = clump.spheres_m.iter().map(|s| s[3] / clump.scale).collect();
                kept.sort_by(|a, b| b.total_cmp(a));
                for (k, r) in kept.iter().zip(&radii) {
                    assert!((k - r).abs() <= 1e-12 * r, "{set}: {} radius {k} against {r}", clump.template);
                }
                if n == 1 {
                    let r = clump.spheres_m[0][3];
                    assert!((2.0 * r - class.size_m).abs() <= 1e-12 * class.size_m, "one sphere of the class size");
                    assert!(clump.spheres_m[0][..3].iter().all(|x| x.abs() < 1e-15), "centred on its mass");
                }
            }
        }
        // everything else of the resolved scene is the same
        let (mut a, mut b) = (value(&cut), value(&full));
        for v in [&mut a, &mut b] {
            for c in v["feed"]["classes"].as_array_mut().unwrap() {
                for key in ["clumps", "radius_m", "particle_mass_kg", "particles_per_s"] {
                    c[key] = serde_json::Value::Null;
                }
            }
            v["fidelity"] = serde_json::Value::Null;
            v["overrides"] = serde_json::Value::Null;
        }
        assert_eq!(a, b, "{set} changed more than the clumps");
    }
    assert_eq!(value(&load(&["fidelity.max_clump_spheres=8"]))["feed"], value(&full)["feed"]);
    let out = screenflow(&["check", path.to_str().unwrap(), "--set", "fidelity.max_clump_spheres=0"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("fidelity.max_clump_spheres"), "{}", stderr(&out));
}

/// The width knob: `fidelity.strip_pitches=3` on the smoke scene (2 x 2 panels of 150 mm, 7 x 7
/// openings each: pitch 150 / 7 mm) changes the deck across, the periodic interval, the feed's
/// rates and box across, and nothing else: one panel across, 3 pitches = 64.29 mm wide, the
/// openings' first centre half a pitch in, no side walls; periodic y over [0, 64.29 mm]; every
/// rate times 64.29 / 300. Too narrow a strip, a strip of a scene without a deck, and 0 are
/// refused naming the key.
#[test]
fn the_width_knob_cuts_a_periodic_strip() {
    assert_eq!(
        changed(&["fidelity.strip_pitches=3"]),
        set_of(&[
            ".deck.panels_across",
            ".deck.panel_width_m",
            // 2 panels instead of 4: every key of the two left out differs
            ".deck.panels[*].count_across",
            ".deck.panels[*].shape",
            ".deck.panels[*].opening_along_m",
            ".deck.panels[*].opening_across_m",
            ".deck.panels[*].count_along",
            ".deck.panels[*].pitch_along_m",
            ".deck.panels[*].pitch_across_m",
            ".deck.panels[*].first_centre_along_m",
            ".deck.panels[*].first_centre_across_m",
            ".deck.panels[*].taper_rad",
            ".deck.side_wall_height_m",
            ".deck.periodic_across",
            // the periodic and fidelity sections appear, with their other keys null
            ".periodic.x_m",
            ".periodic.y_m[*]",
            ".fidelity.dt_rayleigh_fraction",
            ".feed.mass_rate_kg_s",
            ".feed.classes[*].particles_per_s",
            ".feed.box_min_m[*]",
            ".feed.box_max_m[*]",
            ".fidelity.strip.pitches",
            ".fidelity.strip.width_m",
            ".fidelity.strip.full_width_m",
            ".fidelity.strip.feed_share",
            ".fidelity.youngs_modulus_scale",
        ])
    );
    let path = repo().join("scenes/smoke.yaml");
    let load = |sets: &[&str]| {
        let parsed: Vec<_> = sets.iter().map(|s| overrides::parse(s).unwrap()).collect();
        screenflow::scene::load_with(&path, &parsed).unwrap().0
    };
    let (full, strip) = (load(&[]), load(&["fidelity.strip_pitches=3"]));
    let pitch = 0.150 / 7.0;
    let (deck, full_deck) = (strip.deck.as_ref().unwrap(), full.deck.as_ref().unwrap());
    assert_eq!((deck.panels_across, deck.panels.len(), deck.side_wall_height_m), (1, 2, 0.0));
    assert!(deck.periodic_across && (deck.width_m() - 3.0 * pitch).abs() < 1e-15);
    for (l, full_l) in deck.panels.iter().zip(&full_deck.panels) {
        assert_eq!((l.count_across, l.count_along), (3, 7));
        assert_eq!((l.pitch_across_m, l.first_centre_across_m), (full_l.pitch_across_m, full_l.first_centre_across_m));
    }
    assert_eq!(strip.periodic.y_m, Some([0.0, 3.0 * pitch]));
    let (feed, full_feed) = (strip.feed.as_ref().unwrap(), full.feed.as_ref().unwrap());
    let share = 3.0 * pitch / 0.300;
    assert!((feed.mass_rate_kg_s - share * 2000.0 / 3600.0).abs() < 1e-15);
    for (c, full_c) in feed.classes.iter().zip(&full_feed.classes) {
        assert!((c.particles_per_s - share * full_c.particles_per_s).abs() < 1e-12 * full_c.particles_per_s);
    }
    assert_eq!((feed.box_min_m[1], feed.box_max_m[1]), (0.0, 3.0 * pitch));
    assert_eq!((feed.box_min_m[0], feed.box_max_m[2]), (full_feed.box_min_m[0], full_feed.box_max_m[2]));
    for (set, words) in [
        ("fidelity.strip_pitches=2", "at least 3 pitches"),
        ("fidelity.strip_pitches=0", "fidelity.strip_pitches = 0"),
        ("periodic.y_m=[0, 0.1]", "remove `periodic.y_m`"),
    ] {
        let out = screenflow(&["check", "scenes/smoke.yaml", "--set", "fidelity.strip_pitches=3", "--set", set]);
        assert_eq!(out.status.code(), Some(2), "{set}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("fidelity.strip_pitches") && stderr(&out).contains(words),
            "{set}: {}",
            stderr(&out)
        );
    }
    let out = screenflow(&["check", "scenes/bench-bed-small.yaml", "--set", "fidelity.strip_pitches=3"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("fidelity.strip_pitches = 3: a strip is cut from a deck"), "{}", stderr(&out));
}

/// A charge on a strip: a strip run's final state starts a run of the same strip, and the
/// study's batch charge, spread over the full 300 mm deck, is refused on a strip of 5 pitches
/// (107 mm) naming a particle outside it.
#[test]
fn a_charge_on_a_strip_lies_across_it() {
    let out = screenflow(&["check", "scenes/batch-charge.yaml", "--set", "fidelity.strip_pitches=5"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("particles.file") && stderr(&out).contains("outside the strip of 5 pitches (0 to 107.1"),
        "{}",
        stderr(&out)
    );
    let dir = scratch("strip-charge");
    let run = dir.join("run");
    let strip = ["--set", "fidelity.strip_pitches=3"];
    let out = screenflow(
        &[
            &["simulate", "scenes/smoke.yaml", "--out", run.to_str().unwrap(), "--quiet"][..],
            &strip,
            &["--set", "time.duration_s=0.5"],
        ]
        .concat(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let bed = dir.join("bed.parquet");
    crate::common::make_steady_bed(&run, &bed);
    let charge = format!("particles={{file: {}, material: rock}}", bed.display());
    let out = screenflow(&[&["check", "scenes/smoke.yaml"][..], &strip, &["--set", &charge]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}
