//! `screenflow check SCENE [--json]`.

use std::path::Path;

use crate::check;
use crate::error::Error;
use crate::scene;

pub fn run(path: &Path, json: bool) -> Result<(), Error> {
    let scene = scene::load(path)?;
    let report = check::report(&scene);
    if json {
        println!("{}", serde_json::to_string_pretty(&report).expect("a report serializes"));
    } else {
        print!("{}", check::render_text(&report));
    }
    check::require_stable(&report)
}
