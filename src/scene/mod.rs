//! Scene files: raw YAML types, their resolution into a validated SI scene, and the JSON Schema.

pub mod model;
pub mod particles_file;
pub mod raw;
pub mod resolve;

use std::path::Path;

pub use model::Scene;

use crate::error::{Error, InputError};
use crate::yaml::{self, LocationIndex};

/// Reads, parses and resolves a scene file. Every problem is an input error (exit 2).
pub fn load(path: &Path) -> Result<Scene, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new(path, "", format!("cannot read the scene file: {e}")))?;
    parse(path, &text)
}

/// Parses and resolves scene text read from `path` (used for relative paths and messages).
pub fn parse(path: &Path, text: &str) -> Result<Scene, Error> {
    let raw: raw::RawScene = yaml::parse(path, text)?;
    let index = LocationIndex::build(text);
    resolve::resolve(&raw, path, &index).map_err(Error::Inputs)
}

/// The JSON Schema of scene files, generated from the raw types.
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(raw::RawScene);
    let mut text = serde_json::to_string_pretty(&schema).expect("a schema serializes");
    text.push('\n');
    text
}
