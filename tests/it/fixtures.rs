//! Every scene under scenes/ and tests/scenes/good/ is accepted; every file under
//! tests/scenes/bad/ is refused with exit code 2 and the message its `# expect:` lines state.

use crate::common::{repo, screenflow, stderr};

fn yaml_files(dir: &str) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(repo().join(dir))
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .map(|p| p.strip_prefix(repo()).unwrap().to_string_lossy().to_string())
        .collect();
    files.sort();
    files
}

#[test]
fn every_bundled_and_good_scene_passes_check() {
    let files: Vec<String> = yaml_files("scenes").into_iter().chain(yaml_files("tests/scenes/good")).collect();
    // the study's 13 scenes, 3 bench beds, and the good fixtures
    assert!(files.len() >= 18, "{files:?}");
    for file in files {
        let out = screenflow(&["check", &file]);
        assert_eq!(out.status.code(), Some(0), "{file}: {}", stderr(&out));
    }
}

#[test]
fn every_bad_scene_fails_with_its_stated_error() {
    let files = yaml_files("tests/scenes/bad");
    assert!(files.len() >= 25, "one bad file per rule, at least 25: {}", files.len());
    for file in files {
        let text = std::fs::read_to_string(repo().join(&file)).unwrap();
        let expected: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("# expect: ")).collect();
        assert!(!expected.is_empty(), "{file} states no expected error");
        let out = screenflow(&["check", &file]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{file}: exit {:?}\n{err}", out.status.code());
        assert!(err.contains(&file), "{file}: the message names the file:\n{err}");
        for e in expected {
            assert!(err.contains(e), "{file}: expected `{e}` in:\n{err}");
        }
        assert!(!err.contains("panicked"), "{file}: {err}");
    }
}

#[test]
fn a_missing_scene_file_is_bad_input() {
    let out = screenflow(&["check", "scenes/no-such-scene.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("scenes/no-such-scene.yaml: cannot read the scene file"), "{}", stderr(&out));
}

/// A key no mapping of a scene has.
const BOGUS_KEY: &str = "bogus_key_mm";

/// The JSON pointer of every mapping in `v` (JSON is YAML: the copies are parsed as scenes).
fn mapping_pointers(v: &serde_json::Value, pointer: String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(map) => {
            out.push(pointer.clone());
            for (k, child) in map {
                mapping_pointers(child, format!("{pointer}/{k}"), out);
            }
        }
        serde_json::Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                mapping_pointers(child, format!("{pointer}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// An unknown key in any mapping of any bundled scene is refused (exit 2) with the key named:
/// in a struct, in a name-keyed map, and beside the tag of a kind
/// (`layout: {count: {...}, bogus_key_mm: 1}`), where serde alone names neither.
#[test]
fn an_unknown_key_in_any_mapping_of_a_bundled_scene_is_named() {
    let mut mappings = 0;
    for file in yaml_files("scenes") {
        let path = repo().join(&file);
        let text = std::fs::read_to_string(&path).unwrap();
        let doc: serde_json::Value = serde_saphyr::from_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        let mut pointers = Vec::new();
        mapping_pointers(&doc, String::new(), &mut pointers);
        for pointer in pointers {
            let mut copy = doc.clone();
            let map = copy.pointer_mut(&pointer).and_then(|m| m.as_object_mut()).unwrap();
            map.insert(BOGUS_KEY.into(), serde_json::json!(1));
            let err = match screenflow::scene::parse(&path, &copy.to_string()) {
                Ok(_) => panic!("{file}: a key `{BOGUS_KEY}` at `{pointer}` was accepted"),
                Err(e) => e,
            };
            let message = err.to_string();
            assert_eq!(err.exit_code(), 2, "{file} at `{pointer}`: {message}");
            assert!(message.contains(BOGUS_KEY), "{file}: the key at `{pointer}` is not named: {message}");
            mappings += 1;
        }
    }
    // 32 scenes of a dozen or more mappings each
    assert!(mappings > 32 * 12, "{mappings}");
}

/// The bundled study and ladders plan (every scene they name loads, every point passes the
/// time-step check): `study plan` lists the surface study's twelve runs, and `ladder
/// --report-only` writes one row per point of each ladder, simulating nothing.
#[test]
fn the_bundled_study_and_ladders_plan() {
    let out = crate::common::scratch("bundled-studies");
    let surface =
        screenflow(&["study", "plan", "studies/surface.yaml", "--out", out.join("surface").to_str().unwrap()]);
    assert_eq!(surface.status.code(), Some(0), "{}", stderr(&surface));
    assert!(String::from_utf8_lossy(&surface.stdout).starts_with("12 runs (12 variants x 1 seed(s))"));
    for (ladder, points) in [("error-vs-runtime", 27), ("error-vs-runtime-clumps", 6)] {
        let dir = out.join(ladder);
        let file = format!("studies/{ladder}.yaml");
        let report = screenflow(&["ladder", &file, "--out", dir.to_str().unwrap(), "--report-only", "--quiet"]);
        assert_eq!(report.status.code(), Some(0), "{ladder}: {}", stderr(&report));
        let rows = crate::clump_screen::duckdb_rows(&dir, "SELECT count(*) FROM 'RUN/report.parquet'");
        assert_eq!(rows, vec![points.to_string()], "{ladder}: one row per point");
        assert!(!dir.join("knob=reference").exists(), "{ladder}: --report-only simulated");
    }
}
