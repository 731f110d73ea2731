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
