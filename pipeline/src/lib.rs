//! screenflow-pipeline: declarative metrics pipelines over screenflow runs (to be merged into
//! screenflow as `src/pipeline/` and the `screenflow pipeline` command).

pub mod pipeline;

pub use pipeline::{Summary, run};
