//! Reading the particles a scene starts from: CSV (plain or zstd-compressed) or Parquet.
//!
//! Columns: `x_m, y_m, z_m, radius_m` required; `id` (or `particle_id`, as in a run's
//! states), `vx_m_s, vy_m_s, vz_m_s` and
//! `wx_rad_s, wy_rad_s, wz_rad_s` optional (ids default to 1..N, velocities to zero).
//! A Parquet file with a `template` column is a charge of clumps, as a clump run's
//! final_states: then `size_class` and `qx, qy, qz, qw` are required too, and every row is a
//! clump (its `radius_m`, the bounding radius, is not used: the template gives the spheres).
//! Errors name the line (CSV) or row (Parquet) and the column.

use std::collections::HashSet;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use arrow_array::{
    Array, Float32Array, Float64Array, Int16Array, Int32Array, Int64Array, RecordBatch, UInt16Array, UInt32Array,
    UInt64Array,
};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::scene::model::ParticleTable;

const REQUIRED: [&str; 4] = ["x_m", "y_m", "z_m", "radius_m"];
const VELOCITY: [&str; 3] = ["vx_m_s", "vy_m_s", "vz_m_s"];
const SPIN: [&str; 3] = ["wx_rad_s", "wy_rad_s", "wz_rad_s"];
/// Refuse files with more particles than this: far more than any scene of the study holds.
const MAX_PARTICLES: usize = 50_000_000;

/// Reads a particle file; the error says what is wrong and where, for the scene's
/// `particles.file` error.
pub fn read(path: &Path) -> Result<ParticleTable, String> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let table = if name.ends_with(".parquet") {
        read_parquet(path)?
    } else if name.ends_with(".csv.zst") {
        let file = File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        let decoder = zstd::Decoder::new(file).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        read_csv(BufReader::new(decoder))?
    } else if name.ends_with(".csv") {
        let file = File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        read_csv(BufReader::new(file))?
    } else {
        return Err("expected a .csv, .csv.zst or .parquet file".to_string());
    };
    check(&table)?;
    Ok(table)
}

fn read_csv<R: Read>(reader: BufReader<R>) -> Result<ParticleTable, String> {
    let mut lines = reader.lines();
    let header = match lines.next() {
        Some(Ok(h)) => h,
        Some(Err(e)) => return Err(format!("cannot read the header: {e}")),
        None => return Err("the file is empty: expected a header line".to_string()),
    };
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let find = |name: &str| columns.iter().position(|c| c == name);
    if find("template").is_some() {
        return Err(
            "line 1: a charge of clumps (column template) is read from a Parquet file, as a clump run's final_states"
                .to_string(),
        );
    }
    let mut required = [0usize; 4];
    for (slot, name) in required.iter_mut().zip(REQUIRED) {
        *slot = find(name).ok_or_else(|| format!("line 1: missing column {name} (have: {})", columns.join(", ")))?;
    }
    let id_col = find("id").or_else(|| find("particle_id"));
    let optional = |names: [&str; 3]| -> Result<Option<[usize; 3]>, String> {
        let found: Vec<Option<usize>> = names.iter().map(|n| find(n)).collect();
        match (found[0], found[1], found[2]) {
            (Some(a), Some(b), Some(c)) => Ok(Some([a, b, c])),
            (None, None, None) => Ok(None),
            _ => Err(format!("line 1: expected all or none of {}", names.join(", "))),
        }
    };
    let vel_cols = optional(VELOCITY)?;
    let spin_cols = optional(SPIN)?;

    let mut table = ParticleTable::default();
    for (i, line) in lines.enumerate() {
        let line_no = i + 2;
        let line = line.map_err(|e| format!("line {line_no}: {e}"))?;
        if line.trim().is_empty() {
            continue;
        }
        if table.radius_m.len() >= MAX_PARTICLES {
            return Err(format!("more than {MAX_PARTICLES} particles"));
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            return Err(format!(
                "line {line_no}: {} fields, expected {} as in the header",
                fields.len(),
                columns.len()
            ));
        }
        let number = |col: usize| -> Result<f64, String> {
            fields[col]
                .parse::<f64>()
                .map_err(|_| format!("line {line_no}, column {}: `{}` is not a number", columns[col], fields[col]))
        };
        table.position_m.push([number(required[0])?, number(required[1])?, number(required[2])?]);
        table.radius_m.push(number(required[3])?);
        if let Some(col) = id_col {
            let id = fields[col]
                .parse::<u64>()
                .map_err(|_| format!("line {line_no}, column id: `{}` is not a non-negative integer", fields[col]))?;
            table.id.push(id);
        }
        let triple = |cols: Option<[usize; 3]>| -> Result<[f64; 3], String> {
            match cols {
                Some(c) => Ok([number(c[0])?, number(c[1])?, number(c[2])?]),
                None => Ok([0.0; 3]),
            }
        };
        table.velocity_m_s.push(triple(vel_cols)?);
        table.angular_velocity_rad_s.push(triple(spin_cols)?);
    }
    if id_col.is_none() {
        table.id = (1..=table.radius_m.len() as u64).collect();
    }
    Ok(table)
}

fn read_parquet(path: &Path) -> Result<ParticleTable, String> {
    let file = File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.build())
        .map_err(|e| format!("not a readable Parquet file: {e}"))?;
    let mut table = ParticleTable::default();
    let mut has_id = false;
    for batch in reader {
        let batch = batch.map_err(|e| format!("cannot read a row group: {e}"))?;
        let base = table.radius_m.len();
        if base + batch.num_rows() > MAX_PARTICLES {
            return Err(format!("more than {MAX_PARTICLES} particles"));
        }
        let col = |name: &str| float_column(&batch, name, base);
        let (x, y, z, r) = (
            col("x_m")?.ok_or("missing column x_m")?,
            col("y_m")?.ok_or("missing column y_m")?,
            col("z_m")?.ok_or("missing column z_m")?,
            col("radius_m")?.ok_or("missing column radius_m")?,
        );
        let triple = |names: [&str; 3]| -> Result<Option<[Vec<f64>; 3]>, String> {
            match (col(names[0])?, col(names[1])?, col(names[2])?) {
                (Some(a), Some(b), Some(c)) => Ok(Some([a, b, c])),
                (None, None, None) => Ok(None),
                _ => Err(format!("expected all or none of {}", names.join(", "))),
            }
        };
        let vel = triple(VELOCITY)?;
        let spin = triple(SPIN)?;
        for row in 0..batch.num_rows() {
            table.position_m.push([x[row], y[row], z[row]]);
            table.radius_m.push(r[row]);
            table.velocity_m_s.push(vel.as_ref().map_or([0.0; 3], |v| [v[0][row], v[1][row], v[2][row]]));
            table.angular_velocity_rad_s.push(spin.as_ref().map_or([0.0; 3], |w| [w[0][row], w[1][row], w[2][row]]));
        }
        if let Some(ids) = id_column(&batch, base)? {
            has_id = true;
            table.id.extend(ids);
        }
        let clump = batch.column_by_name("template").is_some();
        let clumps_so_far = !table.template.is_empty();
        if base > 0 && clump != clumps_so_far {
            return Err(format!("column template is missing from some row groups (rows from {base})"));
        }
        if clump {
            let ints = |name: &str| -> Result<Vec<u16>, String> {
                let values = integer_column(&batch, name, base)?
                    .ok_or_else(|| format!("a charge of clumps (column template) needs column {name}"))?;
                values
                    .into_iter()
                    .map(|v| {
                        u16::try_from(v)
                            .map_err(|_| format!("column {name} has {v} (rows from {base}), expected 0 to 65535"))
                    })
                    .collect()
            };
            table.template.extend(ints("template")?);
            table.size_class.extend(ints("size_class")?);
            let (Some(qx), Some(qy), Some(qz), Some(qw)) = (col("qx")?, col("qy")?, col("qz")?, col("qw")?) else {
                return Err("a charge of clumps (column template) needs columns qx, qy, qz, qw".to_string());
            };
            table.orientation.extend((0..batch.num_rows()).map(|row| [qx[row], qy[row], qz[row], qw[row]]));
        }
    }
    if !has_id {
        table.id = (1..=table.radius_m.len() as u64).collect();
    } else if table.id.len() != table.radius_m.len() {
        return Err("column id is missing from some row groups".to_string());
    }
    Ok(table)
}

fn float_column(batch: &RecordBatch, name: &str, base: usize) -> Result<Option<Vec<f64>>, String> {
    let Some(array) = batch.column_by_name(name) else { return Ok(None) };
    if array.null_count() > 0 {
        return Err(format!("column {name} has nulls (rows from {base})"));
    }
    if let Some(a) = array.as_any().downcast_ref::<Float64Array>() {
        Ok(Some(a.values().to_vec()))
    } else if let Some(a) = array.as_any().downcast_ref::<Float32Array>() {
        Ok(Some(a.values().iter().map(|v| f64::from(*v)).collect()))
    } else {
        Err(format!("column {name} is {}, expected a floating-point column", array.data_type()))
    }
}

fn id_column(batch: &RecordBatch, base: usize) -> Result<Option<Vec<u64>>, String> {
    let name = if batch.column_by_name("id").is_some() { "id" } else { "particle_id" };
    integer_values(batch, name, "id", base)
}

/// An integer column's values (any integer type, no nulls, none negative).
fn integer_column(batch: &RecordBatch, name: &str, base: usize) -> Result<Option<Vec<u64>>, String> {
    integer_values(batch, name, name, base)
}

/// The values of column `name` (`shown` in errors).
fn integer_values(batch: &RecordBatch, name: &str, shown: &str, base: usize) -> Result<Option<Vec<u64>>, String> {
    let Some(array) = batch.column_by_name(name) else {
        return Ok(None);
    };
    if array.null_count() > 0 {
        return Err(format!("column {shown} has nulls (rows from {base})"));
    }
    let any = array.as_any();
    let negative = || format!("column {shown} has a negative value (rows from {base})");
    let signed = |v: &[i64]| v.iter().map(|v| u64::try_from(*v).map_err(|_| negative())).collect::<Result<_, _>>();
    if let Some(a) = any.downcast_ref::<UInt64Array>() {
        Ok(Some(a.values().to_vec()))
    } else if let Some(a) = any.downcast_ref::<UInt32Array>() {
        Ok(Some(a.values().iter().map(|v| u64::from(*v)).collect()))
    } else if let Some(a) = any.downcast_ref::<UInt16Array>() {
        Ok(Some(a.values().iter().map(|v| u64::from(*v)).collect()))
    } else if let Some(a) = any.downcast_ref::<Int64Array>() {
        signed(a.values()).map(Some)
    } else if let Some(a) = any.downcast_ref::<Int32Array>() {
        signed(&a.values().iter().map(|v| i64::from(*v)).collect::<Vec<_>>()).map(Some)
    } else if let Some(a) = any.downcast_ref::<Int16Array>() {
        signed(&a.values().iter().map(|v| i64::from(*v)).collect::<Vec<_>>()).map(Some)
    } else {
        Err(format!("column {shown} is {}, expected an integer column", array.data_type()))
    }
}

/// Physical sanity: finite numbers, positive radii, unique ids, at least one particle.
fn check(table: &ParticleTable) -> Result<(), String> {
    if table.radius_m.is_empty() {
        return Err("the file holds no particles".to_string());
    }
    for (row, (p, r)) in table.position_m.iter().zip(&table.radius_m).enumerate() {
        if !(r.is_finite() && *r > 0.0) {
            return Err(format!("particle {} (row {}): radius_m = {r}, expected > 0", table.id[row], row + 1));
        }
        if !p.iter().all(|c| c.is_finite()) {
            return Err(format!("particle {} (row {}): position {p:?} is not finite", table.id[row], row + 1));
        }
        if let Some(q) = table.orientation.get(row) {
            let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            if !(norm.is_finite() && (norm - 1.0).abs() < 1e-6) {
                return Err(format!(
                    "particle {} (row {}): orientation (qx, qy, qz, qw) = {q:?} is not a unit quaternion",
                    table.id[row],
                    row + 1
                ));
            }
        }
        let v = table.velocity_m_s[row];
        let w = table.angular_velocity_rad_s[row];
        if !v.iter().chain(&w).all(|c| c.is_finite()) {
            return Err(format!("particle {} (row {}): velocity is not finite", table.id[row], row + 1));
        }
    }
    let mut seen = HashSet::with_capacity(table.id.len());
    for id in &table.id {
        if !seen.insert(*id) {
            return Err(format!("particle id {id} appears twice"));
        }
    }
    Ok(())
}
