//! All integration tests in one binary (one link of polars).

mod common;
mod metrics;
