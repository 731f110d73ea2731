//! Event tables made elsewhere: written by polars (plain strings, no dictionary, no screenflow
//! metadata, extra and missing optional columns) with a minimal manifest that has no deck:
//! metrics.yaml runs with `--set cut_size_mm`, and refuses without it (exit 2).

use polars::prelude::*;

use crate::pipeline::common::*;

#[test]
fn metrics_run_on_events_written_by_another_tool() {
    let dir = scratch("elsewhere");
    let run = dir.join("run");
    std::fs::create_dir_all(run.join("events")).unwrap();
    // Two classes (5 and 20 mm, 1 g each), 40 particles a second for 12 s; 30 % of the fines
    // are discharged, all of the coarse; residence 0.3 s (pass) and 0.8 s (discharge).
    let (mut t, mut ev, mut id, mut class, mut size, mut mass) = (vec![], vec![], vec![], vec![], vec![], vec![]);
    let mut push = |time: f64, e: &str, p: u64, c: u16| {
        t.push(time);
        ev.push(e.to_string());
        id.push(p);
        class.push(c);
        size.push(if c == 0 { 5.0 } else { 20.0 });
        mass.push(1e-3);
    };
    let mut p = 0u64;
    for j in 0..480u64 {
        let feed = (j as f64 + 0.5) / 40.0;
        for c in 0..2u16 {
            let discharged = c == 1 || j % 10 < 3;
            push(feed, "feed", p, c);
            push(feed + 0.05, "deck_contact", p, c);
            push(feed + 0.05 + if discharged { 0.8 } else { 0.3 }, if discharged { "discharge" } else { "pass" }, p, c);
            p += 1;
        }
    }
    let mut df = df!("time_s" => t, "event" => ev, "particle_id" => id, "size_class" => class, "size_mm" => size, "mass_kg" => mass)
        .unwrap()
        .sort(["time_s"], Default::default())
        .unwrap();
    let file = std::fs::File::create(run.join("events/part-00000.parquet")).unwrap();
    ParquetWriter::new(file).finish(&mut df).unwrap();
    std::fs::write(
        run.join("manifest.json"),
        r#"{"scene": {"feed": {"classes": [{"size_m": 0.005}, {"size_m": 0.02}], "stop_s": 12.0}}, "simulated_time_s": 13.0}"#,
    )
    .unwrap();

    let out = dir.join("metrics");
    let err = run_pipeline(&metrics_yaml(), &run, &out, &[]).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("has no deck"), "{err}");

    // noise_sigmas 0: a periodic stream, no counting noise (see metrics.rs).
    run_pipeline(
        &metrics_yaml(),
        &run,
        &out,
        &[("cut_size_mm", "10"), ("holdup_tolerance", "0.01"), ("noise_sigmas", "0")],
    )
    .unwrap();
    let s = read_json(&out.join("summary.json"));
    // f = 0.5; oversize per cycle of 10: 3 fine + 10 coarse -> c = 10/13;
    // E = (10/13 - 1/2) / ((10/13)(1/2)) = (7/26) / (10/26) = 0.7 = 7 fines passed of 10.
    assert_close(s["efficiency"].as_f64().unwrap(), 0.7, 1e-12, "E");
    assert_close(s["undersize_recovery"].as_f64().unwrap(), 0.7, 1e-12, "R_u");
    assert_close(s["classes"][0]["partition_oversize"].as_f64().unwrap(), 0.3, 1e-12, "P fine");
    assert_close(s["classes"][0]["mean_residence_pass_s"].as_f64().unwrap(), 0.3, 1e-9, "residence");
    assert_eq!(s["cut_size_mm"], 10.0);
}
