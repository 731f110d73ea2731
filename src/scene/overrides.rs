//! Scene overrides: `--set KEY=VALUE` on top of a scene file, for `simulate` and `check`, and
//! for the runs of a ladder or a study.
//!
//! KEY is the YAML path of the scene key (`time.dt_s`, `deck.apertures.taper_deg`,
//! `feed.classes[2].mass_percent`, `materials.rock.youngs_modulus_pa`); VALUE is YAML (`4e-6`,
//! `true`, `[0, 0, -0.5]`, `{count: {along: 5, across: 5}}`, `null` to remove an optional key).
//! Missing mappings on the way are created, so an optional section can be set key by key. The
//! scene with its overrides is then read and validated exactly as a file would be: an unknown
//! key or a value out of range is refused with its YAML path (exit 2).
//!
//! The effective scene text is the file as a YAML flow document (JSON, which is YAML) after a
//! comment naming the file and the overrides; a run keeps it in its checkpoints, and the resolved
//! scene lists the overrides (`overrides`, in the manifest and every Parquet file).

use std::path::Path;

use serde_json::Value;

use crate::error::InputError;

/// One `KEY=VALUE`, split and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub key: String,
    pub value: Value,
    /// As given, for the record.
    pub text: String,
}

/// A path segment: a mapping key, or an index into a sequence.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

fn refuse(arg: &str, why: impl Into<String>) -> InputError {
    InputError::new(Path::new("--set"), "", format!("`{arg}`: {}", why.into()))
}

/// Parses `KEY=VALUE` (VALUE read as YAML).
pub fn parse(arg: &str) -> Result<Override, InputError> {
    let Some((key, value)) = arg.split_once('=') else {
        return Err(refuse(arg, "expected KEY=VALUE, KEY a scene key such as time.dt_s"));
    };
    let key = key.trim();
    segments(key).map_err(|why| refuse(arg, why))?;
    let text = format!("{key}={}", value.trim());
    let value: Value = crate::yaml::parse(Path::new("--set"), value)
        .map_err(|e| refuse(arg, format!("the value is not YAML: {}", e.message)))?;
    Ok(Override { key: key.to_string(), value, text })
}

fn segments(key: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    if key.is_empty() {
        return Err("the key is empty".into());
    }
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() && out.is_empty() {
            return Err(format!("`{part}` does not start with a key"));
        }
        if !name.is_empty() {
            out.push(Segment::Key(name.to_string()));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let Some(close) = stripped.find(']') else { return Err(format!("unclosed `[` in `{part}`")) };
            let index = stripped[..close].parse().map_err(|_| format!("`[{}]` is not an index", &stripped[..close]))?;
            out.push(Segment::Index(index));
            rest = &stripped[close + 1..];
        }
        if !rest.is_empty() {
            return Err(format!("`{rest}` after an index in `{part}`"));
        }
    }
    Ok(out)
}

/// Applies the overrides, in order, to the scene document `doc`.
pub fn apply(doc: &mut Value, overrides: &[Override]) -> Result<(), InputError> {
    for o in overrides {
        let path = segments(&o.key).expect("checked by parse");
        let mut node = &mut *doc;
        let fail = |why: String| InputError::new(Path::new("--set"), o.key.clone(), why);
        for (i, seg) in path.iter().enumerate() {
            let last = i + 1 == path.len();
            match seg {
                Segment::Key(k) => {
                    if node.is_null() {
                        *node = Value::Object(Default::default());
                    }
                    let Value::Object(map) = node else {
                        return Err(fail(format!("`{k}`: its parent is not a mapping in the scene")));
                    };
                    if last {
                        if o.value.is_null() {
                            map.remove(k);
                        } else {
                            map.insert(k.clone(), o.value.clone());
                        }
                        break;
                    }
                    node = map.entry(k.clone()).or_insert(Value::Null);
                }
                Segment::Index(n) => {
                    let Value::Array(items) = node else {
                        return Err(fail(format!("`[{n}]`: its parent is not a sequence in the scene")));
                    };
                    let len = items.len();
                    let Some(item) = items.get_mut(*n) else {
                        return Err(fail(format!("`[{n}]`: the sequence has {len} items")));
                    };
                    if last {
                        *item = o.value.clone();
                        break;
                    }
                    node = item;
                }
            }
        }
    }
    Ok(())
}

/// The scene text of `file` with `overrides` applied: the effective document to parse.
pub fn effective_text(file: &Path, text: &str, overrides: &[Override]) -> Result<String, InputError> {
    let mut doc: Value = crate::yaml::parse(file, text)?;
    apply(&mut doc, overrides)?;
    let sets: Vec<&str> = overrides.iter().map(|o| o.text.as_str()).collect();
    let header = serde_json::json!({"file": file.display().to_string(), "set": sets});
    let body = serde_json::to_string_pretty(&doc).expect("a JSON value serializes");
    Ok(format!("{EFFECTIVE_MARKER}{header}\n{body}\n"))
}

/// The first line of an effective text: this marker, then a JSON object naming the file and the
/// overrides (JSON: a value with a newline or a quote stays on the line).
pub const EFFECTIVE_MARKER: &str = "# screenflow effective scene: ";

/// The overrides named by an effective text's first line; None for any other text.
pub fn of_effective_text(text: &str) -> Option<Vec<String>> {
    let header: Value = serde_json::from_str(text.lines().next()?.strip_prefix(EFFECTIVE_MARKER)?).ok()?;
    header.get("set")?.as_array()?.iter().map(|s| s.as_str().map(str::to_string)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_indices_and_yaml_values() {
        let o = parse("feed.classes[2].mass_percent=20").unwrap();
        assert_eq!(o.key, "feed.classes[2].mass_percent");
        assert_eq!(o.value, serde_json::json!(20));
        let o = parse("deck.apertures.layout={count: {along: 5, across: 5}}").unwrap();
        assert_eq!(o.value, serde_json::json!({"count": {"along": 5, "across": 5}}));
        let mut doc = serde_json::json!({"feed": {"classes": [{"a": 1}, {"a": 2}, {"mass_percent": 10}]}});
        apply(
            &mut doc,
            &[parse("feed.classes[2].mass_percent=20").unwrap(), parse("outputs.states.interval_s=0.01").unwrap()],
        )
        .unwrap();
        assert_eq!(doc["feed"]["classes"][2]["mass_percent"], 20);
        assert_eq!(doc["outputs"]["states"]["interval_s"], 0.01);
        apply(&mut doc, &[parse("outputs.states=null").unwrap()]).unwrap();
        assert!(doc["outputs"].get("states").is_none());
    }

    #[test]
    fn malformed_overrides_say_why() {
        for (arg, words) in [
            ("time.dt_s", "expected KEY=VALUE"),
            ("=3", "the key is empty"),
            ("feed.classes[x].size_mm=3", "not an index"),
            ("feed.classes[1.size_mm=3", "unclosed"),
            ("time.dt_s=[1, 2", "not YAML"),
        ] {
            let e = parse(arg).unwrap_err();
            assert!(e.to_string().contains(words), "{arg}: {e}");
        }
        let mut doc = serde_json::json!({"feed": {"classes": [1]}, "seed": 3});
        let e = apply(&mut doc, &[parse("feed.classes[4].size_mm=3").unwrap()]).unwrap_err();
        assert!(e.to_string().contains("has 1 items"), "{e}");
        let e = apply(&mut doc, &[parse("seed.value=3").unwrap()]).unwrap_err();
        assert!(e.to_string().contains("not a mapping"), "{e}");
    }

    /// The effective text names its overrides on its first line, whatever they hold (a newline,
    /// a quote, ` --set `); a scene whose own first comment mentions `--set` is no effective text.
    #[test]
    fn the_effective_text_names_its_overrides_and_nothing_else_does() {
        let sets = [parse("name='a\nb'").unwrap(), parse("seed=3").unwrap(), parse("x.note=\"y --set z=1\"").unwrap()];
        let text = effective_text(Path::new("s.yaml"), "name: s\nseed: 1\nx: {note: n}\n", &sets).unwrap();
        let named = of_effective_text(&text).unwrap();
        assert_eq!(named, sets.iter().map(|o| o.text.clone()).collect::<Vec<_>>());
        assert_eq!(of_effective_text("# run with: screenflow simulate s.yaml --set seed=2\nseed: 1\n"), None);
    }
}
