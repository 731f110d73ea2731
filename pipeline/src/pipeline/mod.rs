pub fn touch() -> polars::prelude::DataFrame { polars::prelude::DataFrame::empty() }
