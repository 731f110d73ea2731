//! The checked-in JSON Schema of pipeline files is the one the code generates.

use crate::pipeline::common::*;

#[test]
fn pipeline_schema_matches_the_checked_in_copy() {
    let generated = screenflow::pipeline::spec::json_schema();
    let path = crate_dir().join("schemas/pipeline.schema.json");
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    if generated != checked_in && std::env::var_os("SCREENFLOW_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    assert!(
        generated == checked_in,
        "{} is out of date: regenerate it with `cargo run -- schema pipeline > schemas/pipeline.schema.json` (or SCREENFLOW_BLESS=1 cargo test)",
        path.display()
    );
}

#[test]
fn schema_names_every_step_kind_and_figure() {
    let schema: serde_json::Value = serde_json::from_str(&screenflow::pipeline::spec::json_schema()).unwrap();
    let text = schema.to_string();
    for kind in [
        "steady_state",
        "fates",
        "partition",
        "efficiency",
        "cut_points",
        "residence_time",
        "sql",
        "partition_curve",
        "mass_rates",
    ] {
        assert!(text.contains(&format!("\"{kind}\"")), "{kind} is in the schema");
    }
    assert_eq!(schema["additionalProperties"], false, "unknown top-level keys are refused");
}
