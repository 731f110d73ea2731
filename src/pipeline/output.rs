//! Writing tables: Parquet (zstd), CSV, JSON; each file appears only when complete (written
//! under a temporary name, then renamed), like the run's own tables.

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::error::{Error, RunError};
use polars::prelude::*;

use super::spec::TableFormat;

/// Writes `df` as `dir/<name>.<ext>`; Parquet files carry `metadata` as key-value metadata
/// (the step's name, kind and settings, so a table says how it was made).
pub fn write_table(
    df: &DataFrame,
    dir: &Path,
    name: &str,
    format: TableFormat,
    metadata: &[(String, String)],
) -> Result<PathBuf, Error> {
    let path = dir.join(format!("{name}.{}", format.extension()));
    let temporary = dir.join(format!(".{name}.{}.tmp", format.extension()));
    let file = File::create(&temporary).map_err(|e| Error::io(format!("cannot create {}", temporary.display()), e))?;
    let mut df = df.clone();
    let written = match format {
        TableFormat::Parquet => ParquetWriter::new(file)
            .with_compression(ParquetCompression::Zstd(None))
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(metadata.to_vec())))
            .finish(&mut df)
            .map(|_| ()),
        TableFormat::Csv => CsvWriter::new(file).include_header(true).finish(&mut df),
        TableFormat::Json => JsonWriter::new(file).with_json_format(JsonFormat::Json).finish(&mut df),
    };
    written.map_err(|e| RunError::write(&path, e))?;
    std::fs::rename(&temporary, &path)
        .map_err(|e| Error::io(format!("cannot rename {} to {}", temporary.display(), path.display()), e))?;
    Ok(path)
}

/// Writes text (summary.json) atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let temporary = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&temporary, text).map_err(|e| Error::io(format!("cannot write {}", temporary.display()), e))?;
    std::fs::rename(&temporary, path).map_err(|e| Error::io(format!("cannot write {}", path.display()), e))
}
