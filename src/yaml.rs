//! Reading YAML inputs (scenes, pipelines) with the user's coordinates kept.
//!
//! Two passes over the same text: a typed pass (serde-saphyr wrapped in serde_path_to_error, so a
//! type error names its YAML path as well as its line and column), and a location index that
//! maps every YAML path to the line and column of its node, so that the validation stage, which
//! runs on typed values, can point at the value it rejects.

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, DeserializeOwned, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::Spanned;

use crate::error::InputError;

/// Inputs larger than this are refused before parsing: no scene or pipeline comes near it, and
/// it bounds the memory a hostile file can make us use.
const MAX_INPUT_BYTES: usize = 4 << 20;

/// Parses `text` into `T`, turning any syntax or type error into an [`InputError`] with the
/// file, line, column and YAML path.
pub fn parse<T: DeserializeOwned>(file: &Path, text: &str) -> Result<T, InputError> {
    if text.len() > MAX_INPUT_BYTES {
        return Err(InputError::new(
            file,
            "",
            format!("the file is {} bytes; at most {MAX_INPUT_BYTES} are accepted", text.len()),
        ));
    }
    let mut yaml_path = String::new();
    let result = serde_saphyr::with_deserializer_from_str(text, |de| {
        let mut track = serde_path_to_error::Track::new();
        let tracked = serde_path_to_error::Deserializer::new(de, &mut track);
        let value = T::deserialize(tracked);
        if value.is_err() {
            yaml_path = track.path().to_string();
        }
        value
    });
    result.map_err(|err| {
        let location = err.location().map(|l| (l.line(), l.column())).filter(|l| l.0 > 0);
        // serde_path_to_error writes `?` for a segment it could not name (a syntax error).
        let path = yaml_path.split('.').take_while(|s| *s != "?" && !s.is_empty()).collect::<Vec<_>>().join(".");
        let message = saphyr_message(&err);
        if message.starts_with(BESIDE_A_KIND) {
            if let Some(e) = key_beside_kind(file, text, &path) {
                return e;
            }
        }
        InputError::new(file, path, message).at(location)
    })
}

/// What serde says of a mapping that holds a kind's tag and another key
/// (`layout: {count: {...}, bogus_mm: 1}`): it names neither the key nor its place.
const BESIDE_A_KIND: &str = "expected end of mapping after enum variant value";

/// The error for a key beside the tag of a kind (an externally tagged enum) at `kind_path`
/// (`deck.apertures.layout.count`): the key named, at its own line and column.
fn key_beside_kind(file: &Path, text: &str, kind_path: &str) -> Option<InputError> {
    let cut = kind_path.rfind('.')?;
    let (parent, kind) = (&kind_path[..cut], &kind_path[cut + 1..]);
    let index = LocationIndex::build(text);
    let (key, location) = index.keys_of(parent).into_iter().find(|(k, _)| k != kind)?;
    let name = parent.rsplit(['.', '[']).next().unwrap_or(parent);
    Some(
        InputError::new(
            file,
            format!("{parent}.{key}"),
            format!(
                "unknown key `{key}` beside `{kind}`: `{name}` takes one key, its kind (here `{kind}`), with the \
                 kind's settings inside it"
            ),
        )
        .at(Some(location)),
    )
}

/// The error's own words, without the source snippet (our message carries line and column).
fn saphyr_message(err: &serde_saphyr::Error) -> String {
    let rendered = err.without_snippet().to_string();
    // serde-saphyr ends its messages with " at line L column C"; we print the location first.
    let trimmed = match rendered.rfind(" at line ") {
        Some(cut) => &rendered[..cut],
        None => rendered.as_str(),
    };
    trimmed.trim().to_string()
}

/// YAML path of every node of a document, with its line and column.
#[derive(Debug, Default, Clone)]
pub struct LocationIndex {
    by_path: HashMap<String, (u64, u64)>,
}

impl LocationIndex {
    /// Builds the index; a document that cannot be read gives an empty index (the typed pass
    /// reports the problem).
    pub fn build(text: &str) -> Self {
        let mut index = LocationIndex::default();
        if text.len() > MAX_INPUT_BYTES {
            return index;
        }
        // Non-finite numbers must reach the index too: the validator reports them by path.
        let mut options = serde_saphyr::Options::default();
        options.non_finite_float_policy = serde_saphyr::options::NonFiniteFloatPolicy::PassThrough;
        if let Ok(root) = serde_saphyr::from_str_with_options::<Spanned<Node>>(text, options) {
            index.insert(String::new(), &root);
        }
        index
    }

    fn insert(&mut self, path: String, node: &Spanned<Node>) {
        let location = (node.referenced.line(), node.referenced.column());
        if location.0 > 0 {
            self.by_path.insert(path.clone(), location);
        }
        match &node.value {
            Node::Map(entries) => {
                for (key, child) in entries {
                    let child_path = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
                    self.insert(child_path, child);
                }
            }
            Node::Seq(items) => {
                for (i, child) in items.iter().enumerate() {
                    self.insert(format!("{path}[{i}]"), child);
                }
            }
            Node::Leaf => {}
        }
    }

    /// The keys of the mapping at `yaml_path` with their locations, in the order of the file.
    pub fn keys_of(&self, yaml_path: &str) -> Vec<(String, (u64, u64))> {
        let prefix = if yaml_path.is_empty() { String::new() } else { format!("{yaml_path}.") };
        let mut keys: Vec<(String, (u64, u64))> = self
            .by_path
            .iter()
            .filter_map(|(p, l)| {
                p.strip_prefix(&prefix)
                    .filter(|k| !k.is_empty() && !k.contains(['.', '[']))
                    .map(|k| (k.to_string(), *l))
            })
            .collect();
        keys.sort_by_key(|(_, l)| *l);
        keys
    }

    /// Line and column of the node at `yaml_path`, or of its nearest ancestor that exists.
    pub fn locate(&self, yaml_path: &str) -> Option<(u64, u64)> {
        let mut path = yaml_path;
        loop {
            if let Some(location) = self.by_path.get(path) {
                return Some(*location);
            }
            let cut = path.rfind(['.', '['])?;
            path = &path[..cut];
        }
    }
}

/// A YAML node reduced to its shape; only the locations matter.
#[derive(Debug)]
enum Node {
    Map(Vec<(String, Spanned<Node>)>),
    Seq(Vec<Spanned<Node>>),
    Leaf,
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(NodeVisitor)
    }
}

struct NodeVisitor;

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = Node;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any YAML node")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let mut entries = Vec::new();
        while let Some(key) = map.next_key::<Key>()? {
            entries.push((key.0, map.next_value::<Spanned<Node>>()?));
        }
        Ok(Node::Map(entries))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<Spanned<Node>>()? {
            items.push(item);
        }
        Ok(Node::Seq(items))
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_i128<E: de::Error>(self, _: i128) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_u128<E: de::Error>(self, _: u128) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_bytes<E: de::Error>(self, _: &[u8]) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_unit<E: de::Error>(self) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_none<E: de::Error>(self) -> Result<Node, E> {
        Ok(Node::Leaf)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        Node::deserialize(d)
    }
}

/// A mapping key of any scalar type, as text.
struct Key(String);

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl<'de> Visitor<'de> for KeyVisitor {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping key")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_unit<E: de::Error>(self) -> Result<Key, E> {
                Ok(Key("~".to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Key, A::Error> {
                while map.next_entry::<de::IgnoredAny, de::IgnoredAny>()?.is_some() {}
                Ok(Key("{..}".to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Key, A::Error> {
                while seq.next_element::<de::IgnoredAny>()?.is_some() {}
                Ok(Key("[..]".to_string()))
            }
        }
        deserializer.deserialize_any(KeyVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_nested_keys_and_sequence_items() {
        let text = "a:\n  b: 1\n  list:\n    - x: 2\n    - x: 3\n";
        let index = LocationIndex::build(text);
        assert_eq!(index.locate("a.b"), Some((2, 6)));
        assert_eq!(index.locate("a.list[1].x"), Some((5, 10)));
        // a missing key falls back to its nearest ancestor
        assert_eq!(index.locate("a.list[1].y"), index.locate("a.list[1]"));
    }
}
