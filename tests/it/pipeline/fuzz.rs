//! Bad pipeline input, systematically: random mutations of the good pipelines (the mutations of
//! the scene fuzzer: values replaced by extreme numbers and wrong types, lines deleted,
//! duplicated or indented, truncation, stray bytes, deep nesting, huge arrays) are planned or
//! refused with an input error, never a panic; truncated, foreign and random-byte Parquet files
//! in place of the events are refused with an error (exit 1 or 2) that names the file, never a
//! panic.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use proptest::prelude::*;
use screenflow::error::Error;

use crate::fuzz_scenes::{apply, cases, mutation};
use crate::pipeline::common::*;

fn good_pipelines() -> Vec<(PathBuf, String)> {
    ["pipelines/metrics.yaml", "tests/pipelines/good/fixed_window.yaml", "tests/pipelines/good/diagnostics_sql.yaml"]
        .iter()
        .map(|p| {
            let path = crate_dir().join(p);
            let text = std::fs::read_to_string(&path).unwrap();
            (path, text)
        })
        .collect()
}

/// A small synthetic run (two classes, 4 s), made once per test binary.
fn run_dir() -> PathBuf {
    static RUN: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let run = scratch("fuzz-pipelines-run").join("run");
        let mut b = RunBuilder::new(&[5.0, 20.0]);
        b.simulated_time_s = 4.0;
        for j in 0..160u32 {
            let t = f64::from(j) / 40.0;
            let fate = if j % 3 == 0 { Fate::Discharge } else { Fate::Pass };
            b.particle(0, 1e-3, t, Some(t + 0.01), fate, t + 0.3);
            b.particle(1, 2e-3, t, Some(t + 0.01), Fate::Discharge, t + 0.5);
        }
        b.write(&run, 2);
        run
    })
    .clone()
}

fn run_catching(file: &Path, run: &Path, out: &Path, explain: bool) -> Result<Result<(), Error>, String> {
    catch_unwind(AssertUnwindSafe(|| screenflow::pipeline::run(file, run, Some(out), &[], explain).map(|_| ())))
        .map_err(|p| {
            p.downcast_ref::<String>().cloned().or(p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(200), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_pipelines_plan_or_give_input_errors(which in 0..3usize, ms in prop::collection::vec(mutation(), 1..4)) {
        let pipelines = good_pipelines();
        let (path, text) = &pipelines[which];
        let mutated = ms.iter().fold(text.clone(), |t, m| apply(&t, m));
        let dir = scratch("fuzz-pipelines-case");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join(path.file_name().unwrap());
        std::fs::write(&file, &mutated).unwrap();
        match run_catching(&file, &run_dir(), &dir.join("out"), true) {
            Err(panic) => prop_assert!(false, "panicked: {panic}\n--- pipeline ---\n{mutated}"),
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                prop_assert_eq!(e.exit_code(), 2, "not an input error: {}", e);
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }
}

/// Damaged events: each part truncated at several lengths, a foreign Parquet file (another
/// schema), random bytes, an empty file. metrics.yaml refuses each with a message naming the
/// file or the column; nothing panics.
#[test]
fn truncated_and_foreign_parquet_files_are_refused() {
    let good = run_dir();
    let part = std::fs::read(good.join("events/part-00000.parquet")).unwrap();
    let mut damaged: Vec<(String, Vec<u8>)> = Vec::new();
    for cut in [0, 4, 8, 100, part.len() / 3, part.len() / 2, part.len() - 9, part.len() - 4, part.len() - 1] {
        damaged.push((format!("truncated at {cut} of {} bytes", part.len()), part[..cut].to_vec()));
    }
    let mut flipped = part.clone();
    for i in (64..flipped.len() - 64).step_by(97) {
        flipped[i] ^= 0x5a;
    }
    damaged.push(("bytes flipped inside".into(), flipped));
    let mut noise = Vec::with_capacity(4096);
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..4096 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        noise.push(x as u8);
    }
    damaged.push(("random bytes".into(), noise.clone()));
    let mut framed = b"PAR1".to_vec();
    framed.extend_from_slice(&noise);
    framed.extend_from_slice(b"PAR1");
    damaged.push(("random bytes between Parquet magics".into(), framed));
    damaged.push(("a foreign table".into(), foreign_parquet()));

    for (k, (what, bytes)) in damaged.iter().enumerate() {
        let run = scratch("fuzz-parquet").join(format!("run-{k}"));
        let _ = std::fs::remove_dir_all(&run);
        std::fs::create_dir_all(run.join("events")).unwrap();
        std::fs::copy(good.join("manifest.json"), run.join("manifest.json")).unwrap();
        std::fs::copy(good.join("events/part-00001.parquet"), run.join("events/part-00001.parquet")).unwrap();
        std::fs::write(run.join("events/part-00000.parquet"), bytes).unwrap();
        match run_catching(&metrics_yaml(), &run, &run.join("metrics"), false) {
            Err(panic) => panic!("{what}: panicked: {panic}"),
            Ok(Ok(())) => panic!("{what}: the pipeline accepted a damaged events table"),
            Ok(Err(e)) => {
                let msg = e.to_string();
                assert!(matches!(e.exit_code(), 1 | 2), "{what}: exit {}: {msg}", e.exit_code());
                assert!(msg.contains("part-00000.parquet") || msg.contains("column"), "{what}: {msg}");
            }
        }
    }
}

/// A valid Parquet file of another table (two columns, neither of the events).
fn foreign_parquet() -> Vec<u8> {
    use polars::prelude::*;
    let mut df = df!("a" => [1i64, 2, 3], "b" => ["x", "y", "z"]).unwrap();
    let mut bytes = Vec::new();
    ParquetWriter::new(&mut bytes).finish(&mut df).unwrap();
    bytes
}
