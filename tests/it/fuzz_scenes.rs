//! Random mutations of the good scenes never panic: they resolve or give input errors.

use proptest::prelude::*;
use screenflow::error::Error;

use crate::common::repo;

fn good_scenes() -> Vec<(std::path::PathBuf, String)> {
    [
        "scenes/pilot-90cm.yaml",
        "scenes/slot-ar2-perp.yaml",
        "tests/scenes/good/small-screen.yaml",
        "tests/scenes/good/walls-and-file.yaml",
    ]
    .iter()
    .map(|p| {
        let path = repo().join(p);
        let text = std::fs::read_to_string(&path).unwrap();
        (path, text)
    })
    .collect()
}

const REPLACEMENTS: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    ".nan",
    ".inf",
    "-.inf",
    "~",
    "[]",
    "{}",
    "[1, 2, 3]",
    "\"text\"",
    "true",
    "18446744073709551616",
    "-0",
    "{a: {b: {c: {d: [[[[1]]]]}}}}",
    "&a [*a]",
    "*nowhere",
];

/// One mutation of a line-based YAML text.
#[derive(Debug, Clone)]
pub enum Mutation {
    ReplaceValue {
        line: usize,
        with: usize,
    },
    DeleteLine {
        line: usize,
    },
    DuplicateLine {
        line: usize,
    },
    Indent {
        line: usize,
        by: usize,
    },
    Truncate {
        at: usize,
    },
    InsertByte {
        at: usize,
        byte: u8,
    },
    /// A value replaced by `depth` nested flow sequences.
    DeepNesting {
        line: usize,
        depth: usize,
    },
    /// A value replaced by a flow sequence of `len` numbers.
    HugeArray {
        line: usize,
        len: usize,
    },
}

pub fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0..REPLACEMENTS.len()).prop_map(|(line, with)| Mutation::ReplaceValue { line, with }),
        any::<usize>().prop_map(|line| Mutation::DeleteLine { line }),
        any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        (any::<usize>(), 1..5usize).prop_map(|(line, by)| Mutation::Indent { line, by }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::InsertByte { at, byte }),
        (any::<usize>(), prop_oneof![Just(100usize), Just(5_000), Just(100_000)])
            .prop_map(|(line, depth)| Mutation::DeepNesting { line, depth }),
        (any::<usize>(), prop_oneof![Just(1_000usize), Just(200_000)])
            .prop_map(|(line, len)| Mutation::HugeArray { line, len }),
    ]
}

pub fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    match m {
        Mutation::ReplaceValue { line, with } => {
            let l = &mut lines[line % n];
            if let Some(colon) = l.find(": ") {
                l.truncate(colon + 2);
                l.push_str(REPLACEMENTS[*with]);
            }
        }
        Mutation::DeleteLine { line } => {
            lines.remove(line % n);
        }
        Mutation::DuplicateLine { line } => {
            let l = lines[line % n].clone();
            lines.insert(line % n, l);
        }
        Mutation::Indent { line, by } => {
            let l = &mut lines[line % n];
            *l = format!("{}{l}", " ".repeat(*by));
        }
        Mutation::Truncate { at } => {
            let joined = lines.join("\n");
            let cut = at % (joined.len() + 1);
            let cut = (0..=cut).rev().find(|c| joined.is_char_boundary(*c)).unwrap_or(0);
            return joined[..cut].to_string();
        }
        Mutation::DeepNesting { line, depth } => {
            let l = &mut lines[line % n];
            if let Some(colon) = l.find(": ") {
                l.truncate(colon + 2);
                l.push_str(&"[".repeat(*depth));
                l.push_str(&"]".repeat(*depth));
            }
        }
        Mutation::HugeArray { line, len } => {
            let l = &mut lines[line % n];
            if let Some(colon) = l.find(": ") {
                l.truncate(colon + 2);
                l.push('[');
                l.push_str(&vec!["1.5"; *len].join(", "));
                l.push(']');
            }
        }
        Mutation::InsertByte { at, byte } => {
            let mut bytes = lines.join("\n").into_bytes();
            let at = at % (bytes.len() + 1);
            bytes.insert(at, *byte);
            return String::from_utf8_lossy(&bytes).to_string();
        }
    }
    lines.join("\n")
}

/// Cases per fuzz test: 300 in CI; `SCREENFLOW_FUZZ_CASES=100000` for a long run outside it.
pub fn cases(default: u32) -> u32 {
    std::env::var("SCREENFLOW_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(300), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenes_resolve_or_give_input_errors(which in 0..4usize, ms in prop::collection::vec(mutation(), 1..4)) {
        let scenes = good_scenes();
        let (path, text) = &scenes[which];
        let mutated = ms.iter().fold(text.clone(), |t, m| apply(&t, m));
        match screenflow::scene::parse(path, &mutated) {
            Ok(scene) => {
                // a scene that resolves also reports and serializes without trouble
                let report = screenflow::scene::check::report(&scene);
                let _ = serde_json::to_string(&report).unwrap();
                let _ = serde_json::to_string(&scene).unwrap();
            }
            Err(Error::Input(e)) => prop_assert!(!e.message.is_empty()),
            Err(Error::Inputs(list)) => prop_assert!(!list.is_empty()),
            Err(other) => prop_assert!(false, "not an input error: {other}"),
        }
    }
}
