//! All integration tests in one binary (one link of polars).

mod common;
mod metrics;
mod bad_pipelines;
mod duckdb;
mod cli;
mod elsewhere;
mod schema;
