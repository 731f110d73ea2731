//! Loader for particle beds in CSV:
//! `id,x_m,y_m,z_m,radius_m[,vx_m_s,vy_m_s,vz_m_s[,wx_rad_s,wy_rad_s,wz_rad_s]]`
//! (the format of the dense-bed packings, scenes/data/bed-*.csv.zst uncompressed). Columns are found by their
//! header names, in any order; the velocity columns are optional (missing = 0).
//! Errors name the file, the line (1-based) and the column.

use std::fmt;
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::ParticleInit;

/// A CSV error with the place it happened.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    /// File that failed.
    pub file: PathBuf,
    /// 1-based line (0 when the file could not be read at all).
    pub line: usize,
    /// Column name, if the error is about one column.
    pub column: Option<String>,
    /// What went wrong and what was expected.
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if let Some(c) = &self.column {
            write!(f, ": column `{c}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for CsvError {}

const REQUIRED: [&str; 5] = ["id", "x_m", "y_m", "z_m", "radius_m"];
const OPTIONAL: [&str; 6] = ["vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s"];

/// Read a particle CSV file; all particles get material `material`.
pub fn load_particles_csv(path: impl AsRef<Path>, material: u16) -> Result<Vec<ParticleInit>, CsvError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| CsvError {
        file: path.to_path_buf(),
        line: 0,
        column: None,
        message: format!("cannot read file: {e}"),
    })?;
    parse_particles_csv(&text, path, material)
}

/// Parse particle CSV text; `file` is only used in error messages.
pub fn parse_particles_csv(text: &str, file: &Path, material: u16) -> Result<Vec<ParticleInit>, CsvError> {
    let err = |line: usize, column: Option<&str>, message: String| CsvError {
        file: file.to_path_buf(),
        line,
        column: column.map(str::to_string),
        message,
    };
    let mut lines = text.lines().enumerate();
    let header = loop {
        match lines.next() {
            None => return Err(err(1, None, "empty file: expected a header line".into())),
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((i, l)) => break (i + 1, l),
        }
    };
    let names: Vec<&str> = header.1.split(',').map(str::trim).collect();
    let find = |name: &str| names.iter().position(|n| *n == name);
    let mut req = [0usize; 5];
    for (k, name) in REQUIRED.iter().enumerate() {
        req[k] = find(name)
            .ok_or_else(|| err(header.0, Some(name), format!("missing required column; header has {:?}", names)))?;
    }
    let opt: Vec<Option<usize>> = OPTIONAL.iter().map(|n| find(n)).collect();
    for (k, n) in names.iter().enumerate() {
        if !REQUIRED.contains(n) && !OPTIONAL.contains(n) {
            return Err(err(header.0, Some(n), format!("unknown column {} (position {})", n, k + 1)));
        }
    }
    let mut out = Vec::new();
    let mut fields: Vec<&str> = Vec::with_capacity(names.len());
    let mut seen = std::collections::HashSet::new();
    for (i, l) in lines {
        let line = i + 1;
        if l.trim().is_empty() {
            continue;
        }
        fields.clear();
        fields.extend(l.split(',').map(str::trim));
        if fields.len() != names.len() {
            return Err(err(line, None, format!("expected {} fields, found {}", names.len(), fields.len())));
        }
        let num = |col: usize| -> Result<f64, CsvError> {
            let v: f64 = fields[col]
                .parse()
                .map_err(|_| err(line, Some(names[col]), format!("expected a number, found `{}`", fields[col])))?;
            if !v.is_finite() {
                return Err(err(line, Some(names[col]), format!("expected a finite number, found `{}`", fields[col])));
            }
            Ok(v)
        };
        let id: u64 = fields[req[0]].parse().map_err(|_| {
            err(line, Some("id"), format!("expected an unsigned integer id, found `{}`", fields[req[0]]))
        })?;
        if !seen.insert(id) {
            return Err(err(line, Some("id"), format!("duplicate id {id}")));
        }
        let position = DVec3::new(num(req[1])?, num(req[2])?, num(req[3])?);
        let radius = num(req[4])?;
        if radius <= 0.0 {
            return Err(err(line, Some("radius_m"), format!("expected a positive radius, found {radius}")));
        }
        let o = |k: usize| -> Result<f64, CsvError> { opt[k].map(num).unwrap_or(Ok(0.0)) };
        let velocity = DVec3::new(o(0)?, o(1)?, o(2)?);
        let omega = DVec3::new(o(3)?, o(4)?, o(5)?);
        out.push(ParticleInit { id, position, velocity, omega, radius, material });
    }
    Ok(out)
}
