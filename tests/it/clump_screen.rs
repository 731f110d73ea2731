//! Clumps on the screen: the sieve size decides passage, a clump is one particle in the
//! events, the states carry its orientation, and its run is the same on 1 and 2 threads and
//! after a kill and resume.

use std::path::Path;

use crate::common::{repo, scratch, screenflow, stderr};
use crate::simulate::rows_bitwise;
use crate::writer::read_all;

/// The rows of a DuckDB query over the run (RUN in the query), each as its fields joined by spaces.
pub(crate) fn duckdb_rows(run: &Path, query: &str) -> Vec<String> {
    let sql = query.replace("RUN", &run.display().to_string());
    let script = format!("import duckdb\nfor r in duckdb.sql(\"\"\"{sql}\"\"\").fetchall(): print(*r)");
    let out = std::process::Command::new(crate::common::python()).args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).lines().map(str::to_string).collect()
}

fn duckdb_counts(run: &Path, query: &str) -> Vec<(String, i64)> {
    duckdb_rows(run, query)
        .iter()
        .map(|l| {
            let (k, v) = l.rsplit_once(' ').unwrap();
            (k.to_string(), v.parse().unwrap())
        })
        .collect()
}

fn count(counts: &[(String, i64)], key: &str) -> i64 {
    counts.iter().find(|(k, _)| k == key).map_or(0, |(_, v)| *v)
}

/// The small clump screen's scene text, its template paths made absolute (for a copy written
/// elsewhere).
fn clump_screen_text() -> String {
    std::fs::read_to_string(repo().join("tests/scenes/good/clump-screen.yaml"))
        .unwrap()
        .replace("../../../scenes/", &format!("{}/scenes/", repo().display()))
}

fn simulate(scene: &Path, run: &Path, threads: &str) {
    let _ = std::fs::remove_dir_all(run);
    let out = screenflow(&[
        "simulate",
        scene.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--threads",
        threads,
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

/// Clumps of the three bundled templates in random orientations on a static level deck of
/// 10 mm square apertures (tests/scenes/good/clump-drop.yaml, 0.6 s): with a sieve size of 11 mm
/// none passes in over a hundred drops; scaled to 7 mm, some do (a 7 mm sphere would pass
/// with probability (1 - 0.7)^2 = 9 % per presentation; irregular ones need a good orientation).
#[test]
fn the_sieve_size_decides_whether_a_clump_can_pass() {
    let dir = scratch("clump-sieve");
    let text = std::fs::read_to_string(repo().join("tests/scenes/good/clump-drop.yaml"))
        .unwrap()
        .replace("../../../scenes/", &format!("{}/scenes/", repo().display()));
    for (size, passes) in [(11, false), (7, true)] {
        let scene = dir.join(format!("drop-{size}.yaml"));
        std::fs::write(&scene, text.replace("size_mm: 11,", &format!("size_mm: {size},"))).unwrap();
        let run = dir.join(format!("run-{size}"));
        simulate(&scene, &run, "1");
        let c = duckdb_counts(&run, "select event, count(*) from read_parquet('RUN/events/*.parquet') group by all");
        assert!(count(&c, "feed") >= 100 && count(&c, "deck_contact") >= 80, "{size} mm: {c:?}");
        if passes {
            assert!(count(&c, "pass") >= 1, "{size} mm clumps pass 10 mm apertures in some drops: {c:?}");
        } else {
            assert_eq!(count(&c, "pass"), 0, "{size} mm clumps never pass 10 mm apertures: {c:?}");
        }
    }
}

/// The small screen fed with 20 mm clumps and 6 mm spheres: one feed event per particle (a
/// clump is one particle, not its spheres), at most one terminal event, the balance closes, the
/// final states carry unit quaternions for the clumps and the identity for the spheres; 1 and 2
/// threads give the same bits.
#[test]
fn a_clump_screen_run_accounts_for_every_clump_once() {
    let scene = repo().join("tests/scenes/good/clump-screen.yaml");
    let one = scratch("clump-screen-1");
    let two = scratch("clump-screen-2");
    simulate(&scene, &one, "1");
    simulate(&scene, &two, "2");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["mass_balance_closes"], true);
    // every stream on schedule: the schedule rounds down, a due particle may wait one step
    for f in m["feed_streams"].as_array().expect("feed streams in the manifest") {
        let (scheduled, fed) = (f["scheduled_count"].as_u64().unwrap(), f["fed_count"].as_u64().unwrap());
        assert!(fed <= scheduled && fed + 1 >= scheduled, "stream behind schedule: {f}");
    }
    assert_eq!(m["feed_streams"].as_array().unwrap().len(), 3, "two templates and one sphere class");
    assert!(m["sphere_steps"].as_u64().unwrap() > m["particle_steps"].as_u64().unwrap(), "clumps have several spheres");
    let feeds = duckdb_rows(
        &one,
        "select count(*) = count(distinct particle_id) from read_parquet('RUN/events/*.parquet') where event = 'feed'",
    );
    assert_eq!(feeds, vec!["True"], "one feed event per particle");
    let fed = duckdb_counts(
        &one,
        "select size_class, count(*) from read_parquet('RUN/events/*.parquet') where event = 'feed' group by all",
    );
    assert!(count(&fed, "0") >= 3 && count(&fed, "1") >= 100, "clumps and spheres were fed: {fed:?}");
    assert_eq!(fed.iter().map(|x| x.1).sum::<i64>() as u64, m["mass_balance"]["fed_count"].as_u64().unwrap());
    let terminal = duckdb_rows(
        &one,
        "select max(n) from (select count(*) n from read_parquet('RUN/events/*.parquet') where event in ('pass', 'discharge', 'lost') group by particle_id)",
    );
    assert_eq!(terminal, vec!["1"]);
    // `size_mm` is the sieve size, the class size, for a clump as for a sphere (Equation 1 cuts
    // by it): not the clump's bounding diameter (22 to 33 mm for these 20 mm clumps)
    let sizes = duckdb_rows(
        &one,
        "select size_class, min(size_mm), max(size_mm) from read_parquet('RUN/events/*.parquet') group by all order by all",
    );
    assert_eq!(sizes, vec!["0 20.0 20.0", "1 6.0 6.0"], "every event carries its class size");
    // unit quaternions (to 1e-12) for the clumps, the identity for the spheres
    let q = duckdb_rows(
        &one,
        "select size_class, max(abs(qx*qx + qy*qy + qz*qz + qw*qw - 1)) < 1e-12, min(qw) = 1 from read_parquet('RUN/final_states/*.parquet') group by all order by all",
    );
    assert_eq!(q, vec!["0 True False", "1 True True"]);
    for table in ["events", "final_states"] {
        let (a, b) = (rows_bitwise(&read_all(&one.join(table))), rows_bitwise(&read_all(&two.join(table))));
        assert_eq!(a, b, "{table} differ between 1 and 2 threads");
    }
}

/// A clump across a strip's periodic sides: its spheres and its centre are wrapped into the
/// period each on its own, so a sphere can sit a period (90 mm: 3 pitches of 30 mm) from its
/// centre; the states still give the clump's bounding radius, one of the two templates' (11.0 and
/// 16.5 mm at this sieve size, to 0.1 um: a turn keeps distances to 1e-15 m), not the period plus
/// a radius. States every 10 ms
/// over 1 s at 3 t/h: hundreds of clump samples, some within a bounding radius of a side
/// (checked, so that the test can fail).
#[test]
fn a_clump_across_periodic_sides_keeps_its_radius_in_the_states() {
    let dir = scratch("clump-periodic");
    let text = clump_screen_text()
        .replace("duration_s: 0.5", "duration_s: 1.0")
        .replace("mass_rate_t_h: 1", "mass_rate_t_h: 3")
        .replace(
            "outputs:\n",
            "fidelity: {strip_pitches: 3}\noutputs:\n  states: {interval_s: 0.01, columns: [size]}\n",
        );
    let (scene, run) = (dir.join("strip.yaml"), dir.join("run"));
    std::fs::write(&scene, text).unwrap();
    simulate(&scene, &run, "2");
    let row = duckdb_rows(
        &run,
        "select count(*), count(distinct round(radius_m * 1e7)), max(radius_m), \
         count(*) filter (where y_m < 0.0166 or y_m > 0.09 - 0.0166) \
         from read_parquet('RUN/states/*.parquet') where size_class = 0",
    )[0]
    .split(' ')
    .map(|v| v.parse::<f64>().unwrap())
    .collect::<Vec<_>>();
    assert!(row[0] >= 200.0, "{} clump samples: too few to test", row[0]);
    assert!(row[3] >= 20.0, "{} clump samples near a periodic side: too few to test", row[3]);
    assert_eq!(row[1], 2.0, "a clump's radius is one of its two templates' bounding radii");
    assert!((row[2] - 0.016518).abs() < 1e-6, "the largest radius in the states is {} m", row[2]);
}

/// A feed box too small for the rate (a 35 mm cube at 20 t/h: about one 20 mm clump at a time)
/// falls behind schedule: the run still completes, the manifest shows the streams behind and
/// stderr warns, naming the class and template.
#[test]
fn a_feed_box_without_room_warns_and_reports_the_shortfall() {
    let dir = scratch("clump-crowded");
    let text = clump_screen_text()
        .replace("duration_s: 0.5", "duration_s: 0.2")
        .replace("mass_rate_t_h: 1", "mass_rate_t_h: 20")
        .replace("x_mm: [10, 60]", "x_mm: [10, 45]")
        .replace("y_mm: [10, 140]", "y_mm: [10, 45]")
        .replace("z_mm: [20, 80]", "z_mm: [20, 55]");
    let scene = dir.join("crowded.yaml");
    std::fs::write(&scene, text).unwrap();
    let run = dir.join("run");
    let out = screenflow(&["simulate", scene.to_str().unwrap(), "--out", run.to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    let streams = m["feed_streams"].as_array().unwrap();
    let flat = streams.iter().find(|f| f["template"] == "rock-flat").expect("the flat template's stream");
    let (scheduled, fed) = (flat["scheduled_count"].as_u64().unwrap(), flat["fed_count"].as_u64().unwrap());
    // 20 t/h x 40 % x 50 % over 0.2 s = 0.222 kg of 20 mm flat clumps (about 20 g each): ~11
    assert!(scheduled >= 8 && fed * 2 < scheduled, "the flat clumps must fall behind: {flat}");
    let err = stderr(&out);
    assert!(
        err.contains("warning: the feed box had no room for part of the 20 mm class (rock-flat)"),
        "no warning on stderr: {err}"
    );
}

/// A clump run killed inside a checkpoint write and resumed gives the uninterrupted run's events
/// and final states bit for bit (the checkpoint holds the bodies: orientation, angular momentum).
#[test]
fn a_killed_clump_run_resumes_to_the_same_run() {
    let dir = scratch("clump-resume");
    let text = clump_screen_text();
    let plain = dir.join("plain.yaml");
    std::fs::write(&plain, &text).unwrap();
    let checkpointed = dir.join("checkpointed.yaml");
    std::fs::write(&checkpointed, format!("{text}  checkpoint: {{interval_s: 0.05}}\n")).unwrap();
    let reference = dir.join("reference");
    simulate(&plain, &reference, "1");

    let run = dir.join("run");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_screenflow"))
        .args(["simulate", checkpointed.to_str().unwrap(), "--out", run.to_str().unwrap(), "--quiet"])
        .env("SCREENFLOW_FAULT", "checkpoint-write:6")
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("fault injected"), "{}", stderr(&out));
    let out = screenflow(&["simulate", "--resume", run.to_str().unwrap(), "--quiet", "--threads", "2"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for table in ["events", "final_states"] {
        let (a, b) = (rows_bitwise(&read_all(&reference.join(table))), rows_bitwise(&read_all(&run.join(table))));
        assert_eq!(a.len(), b.len(), "{table}");
        assert!(a == b, "{table}: the resumed clump run differs from the uninterrupted one");
    }
}

/// A clump run's final state is a particle file a run can start from (the steady beds of the
/// benchmarks): clumps on a deck inclined by 10 degrees for 0.3 s, their final_states written
/// as a bed by scripts/make-steady-bed.py, then a run from that bed. At t = 0 its states are
/// the final ones to the rounding of the turn between the deck's frame and the world's (1e-12
/// of a coordinate, 1e-9 of an orientation's component for the quaternion product), the same
/// templates and classes, and each body's feed event has the mass its template gives (the first
/// run's feed event of that id, exactly).
#[test]
fn a_clump_runs_final_state_is_a_charge_to_start_from() {
    let dir = scratch("clump-bed");
    let text = std::fs::read_to_string(repo().join("tests/scenes/good/clump-drop.yaml"))
        .unwrap()
        .replace("../../../scenes/", &format!("{}/scenes/", repo().display()))
        .replace("incline_deg: 0", "incline_deg: 10");
    let first = dir.join("first.yaml");
    std::fs::write(&first, text.replace("duration_s: 0.6", "duration_s: 0.3")).unwrap();
    let (run_a, run_b) = (dir.join("a"), dir.join("b"));
    simulate(&first, &run_a, "2");
    let bed = dir.join("bed.parquet");
    crate::common::make_steady_bed(&run_a, &bed);
    let second = dir.join("second.yaml");
    let states = "  states: {interval_s: 0.001, columns: [velocity, angular_velocity, size, orientation]}\n";
    std::fs::write(
        &second,
        text.replace("duration_s: 0.6", "duration_s: 0.002").replace(
            "outputs:\n",
            &format!("particles: {{file: {}, material: rock}}\noutputs:\n{states}", bed.display()),
        ),
    )
    .unwrap();
    simulate(&second, &run_b, "1");

    let bodies: i64 =
        duckdb_rows(&run_a, "SELECT count(*) FROM read_parquet('RUN/final_states/*.parquet')")[0].parse().unwrap();
    assert!(bodies > 20, "{bodies} clumps on the deck at 0.3 s: too few to test");
    let joined = "FROM read_parquet('RUN/final_states/*.parquet') a JOIN read_parquet('OTHER/states/*.parquet') b \
                  ON a.particle_id = b.particle_id AND b.time_s = 0";
    let row = duckdb_rows(
        &run_a,
        &format!(
            "SELECT count(*), max(greatest(abs(a.x_m - b.x_m), abs(a.y_m - b.y_m), abs(a.z_m - b.z_m))), \
             max(greatest(abs(a.vx_m_s - b.vx_m_s), abs(a.vy_m_s - b.vy_m_s), abs(a.vz_m_s - b.vz_m_s), \
                          abs(a.wx_rad_s - b.wx_rad_s), abs(a.wy_rad_s - b.wy_rad_s), abs(a.wz_rad_s - b.wz_rad_s))), \
             max(least(greatest(abs(a.qx - b.qx), abs(a.qy - b.qy), abs(a.qz - b.qz), abs(a.qw - b.qw)), \
                       greatest(abs(a.qx + b.qx), abs(a.qy + b.qy), abs(a.qz + b.qz), abs(a.qw + b.qw)))), \
             sum(CASE WHEN a.template = b.template AND a.size_class = b.size_class THEN 0 ELSE 1 END) {joined}"
        )
        .replace("OTHER", &run_b.display().to_string()),
    )[0]
    .split(' ')
    .map(|v| v.parse::<f64>().unwrap())
    .collect::<Vec<_>>();
    assert_eq!(row[0] as i64, bodies, "every body of the bed is in the new run's first states");
    assert!(row[1] < 1e-12, "positions differ by {} m", row[1]);
    assert!(row[2] < 1e-9, "velocities or spins differ by {}", row[2]);
    assert!(row[3] < 1e-9, "orientations differ by {} (q and -q are the same turn)", row[3]);
    assert_eq!(row[4], 0.0, "templates or classes differ");
    let masses = duckdb_rows(
        &run_b,
        &format!(
            "SELECT count(*), sum(CASE WHEN a.mass_kg = b.mass_kg THEN 0 ELSE 1 END) \
             FROM read_parquet('RUN/events/*.parquet') b JOIN read_parquet('{}/events/*.parquet') a \
             ON a.particle_id = b.particle_id AND a.event = 'feed' AND b.event = 'feed' AND b.time_s = 0",
            run_a.display()
        ),
    );
    assert_eq!(masses, vec![format!("{bodies} 0")], "one feed event a body, with its template's mass");

    // a template the class does not have is refused, naming the particle and the file's key
    let script = format!(
        "import pyarrow as pa, pyarrow.compute as pc, pyarrow.parquet as pq\n\
         t = pq.read_table('{0}')\n\
         i = t.schema.get_field_index('template')\n\
         t = t.set_column(i, 'template', pc.add(t.column(i), pa.scalar(9, t.schema.field(i).type)))\n\
         pq.write_table(t, '{0}', compression='zstd')",
        bed.display()
    );
    let out = std::process::Command::new(crate::common::python()).args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let refused = screenflow(&["check", second.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    let err = stderr(&refused);
    assert!(err.contains("particles.file") && err.contains("has 3 templates"), "{err}");
}
