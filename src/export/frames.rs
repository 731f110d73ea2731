//! A run's sampled states as frames of spheres: one per sampled time in a range, a clump as its
//! template's spheres at the body's pose, with what the scene says of the deck.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use polars::prelude::*;
use serde_json::Value;

use crate::deck::DeckFrame;
use crate::error::{Error, InputError, RunError};
use crate::scene::model::Deck;

/// Which samples: a time range (inclusive, s) and every N-th sample in it.
#[derive(Debug, Clone)]
pub struct Range {
    pub from_s: Option<f64>,
    pub to_s: Option<f64>,
    pub every: u64,
}

/// The spheres of one sampled time, in the states table's frame.
#[derive(Debug, Clone, Default)]
pub struct Frame {
    pub time_s: f64,
    pub step: u64,
    /// One per sphere: a clump's spheres each have their own id (body id x 1000 + index).
    pub id: Vec<u64>,
    /// The particle (for a clump: the body) each sphere belongs to.
    pub body: Vec<u64>,
    pub size_class: Vec<u16>,
    pub radius_m: Vec<f64>,
    pub position_m: Vec<[f64; 3]>,
    pub velocity_m_s: Option<Vec<[f64; 3]>>,
    /// The body's orientation, x, y, z, w (clump runs only).
    pub orientation: Option<Vec<[f64; 4]>>,
}

/// A clump template as the run resolved it: its spheres in the body frame, [x, y, z, r], m.
type Template = Vec<[f64; 4]>;

/// What the frames need of the run's scene (its manifest.json).
pub struct RunScene {
    pub manifest: PathBuf,
    pub name: String,
    pub dt_s: f64,
    pub deck: Option<Deck>,
    /// Unit stroke direction (world), amplitude (m), frequency (Hz), phase (rad).
    vibration: Option<(DVec3, f64, f64, f64)>,
    /// Per class, its templates (empty for spheres).
    templates: Vec<Vec<Template>>,
    /// Sieve size of each class, mm.
    pub class_sizes_mm: Vec<f64>,
    /// How often the states were sampled, s.
    pub states_interval_s: Option<f64>,
}

impl RunScene {
    /// The scene of the run in `run_dir`, from its manifest.
    pub fn read(run_dir: &Path) -> Result<RunScene, Error> {
        let path = run_dir.join("manifest.json");
        let manifest: Value = std::fs::read_to_string(&path)
            .map_err(|e| InputError::new(&path, "", format!("cannot read the run's manifest: {e}")))
            .and_then(|text| {
                serde_json::from_str(&text).map_err(|e| InputError::new(&path, "", format!("not JSON: {e}")))
            })?;
        let scene =
            manifest.get("scene").ok_or_else(|| InputError::new(&path, "scene", "the manifest has no scene"))?;
        let bad = |key: &str, why: String| -> Error { InputError::new(&path, format!("scene.{key}"), why).into() };
        let dt_s = scene
            .get("dt_s")
            .and_then(Value::as_f64)
            .filter(|d| *d > 0.0)
            .ok_or_else(|| bad("dt_s", "expected a time step".into()))?;
        let deck = match scene.get("deck") {
            Some(d) => Some(serde_json::from_value::<Deck>(d.clone()).map_err(|e| bad("deck", e.to_string()))?),
            None => None,
        };
        let vibration = scene.get("vibration").map(|v| {
            let num = |k: &str| v.get(k).and_then(Value::as_f64).unwrap_or(0.0);
            let d: [f64; 3] = serde_json::from_value(v["direction_world"].clone()).unwrap_or([0.0; 3]);
            (DVec3::from(d), num("amplitude_m"), num("frequency_hz"), num("phase_rad"))
        });
        let classes = scene.pointer("/feed/classes").and_then(Value::as_array).cloned().unwrap_or_default();
        let templates = classes
            .iter()
            .map(|c| {
                c.get("clumps").and_then(Value::as_array).map_or(Vec::new(), |clumps| {
                    clumps
                        .iter()
                        .map(|k| serde_json::from_value::<Template>(k["spheres_m"].clone()).unwrap_or_default())
                        .collect()
                })
            })
            .collect();
        let class_sizes_mm = classes.iter().map(|c| c["size_m"].as_f64().unwrap_or(f64::NAN) * 1e3).collect();
        let name = scene.get("name").and_then(Value::as_str).unwrap_or("").to_string();
        let states_interval_s = scene.pointer("/outputs/states/interval_s").and_then(Value::as_f64);
        Ok(RunScene { manifest: path, name, dt_s, deck, vibration, templates, class_sizes_mm, states_interval_s })
    }

    /// The deck's displacement from its mean position at time `t`, deck frame, m.
    pub fn deck_displacement(&self, t: f64) -> DVec3 {
        match (&self.vibration, &self.deck) {
            (Some((direction, amplitude, frequency, phase)), Some(deck)) => {
                let world = *direction * amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin();
                DeckFrame::new(deck.incline_rad).to_deck(world)
            }
            _ => DVec3::ZERO,
        }
    }
}

/// Calls `f(n, frame)` for the n-th frame of `range` in the run's states, in time order; returns
/// how many there were. A run without states, or without their size columns, is refused with
/// the override that asks for them (exit 2); a range with no sample, too.
pub fn for_each(
    run_dir: &Path,
    scene: &RunScene,
    range: &Range,
    mut f: impl FnMut(usize, &Frame) -> Result<(), Error>,
) -> Result<usize, Error> {
    let manifest = &scene.manifest;
    let source = crate::pipeline::inputs::open_run_table(manifest, run_dir, "states")?.ok_or_else(|| {
        InputError::new(
            manifest,
            "scene.outputs.states",
            "the run has no sampled states to draw\nhint: run the scene with states, e.g. `screenflow simulate \
             SCENE --out DIR --set 'outputs.states={interval_s: 0.02, columns: [velocity, size]}'` \
             (outputs.states.interval_s sets how often)",
        )
    })?;
    let names: Vec<String> = source.schema.iter_names().map(|n| n.to_string()).collect();
    let has = |n: &str| names.iter().any(|m| m == n);
    if !has("radius_m") {
        return Err(InputError::new(
            manifest,
            "scene.outputs.states.columns",
            "the states have no radius and size class to draw the particles with\nhint: run the scene with \
             `--set 'outputs.states.columns=[velocity, size]'`",
        )
        .into());
    }
    if range.every == 0 {
        return Err(Error::Refused("--every takes a number of samples >= 1".into()));
    }
    let mut lf = source.scan().map_err(|e| polars_error(run_dir, e))?;
    if let Some(t0) = range.from_s {
        lf = lf.filter(col("time_s").gt_eq(lit(t0)));
    }
    if let Some(t1) = range.to_s {
        lf = lf.filter(col("time_s").lt_eq(lit(t1)));
    }
    let table =
        lf.sort(["time_s", "particle_id"], Default::default()).collect().map_err(|e| polars_error(run_dir, e))?;
    let get = |name: &str| column_f64(&table, name).map_err(|e| polars_error(run_dir, e));
    let times = get("time_s")?;
    let mut samples = times.clone();
    samples.dedup();
    let kept: Vec<f64> = samples.iter().copied().step_by(range.every as usize).collect();
    if kept.is_empty() {
        return Err(Error::Refused(format!(
            "{}: no sampled state in the time range asked for ({} to {} s)",
            run_dir.display(),
            range.from_s.map_or("the start".into(), |t| t.to_string()),
            range.to_s.map_or("the end".into(), |t| t.to_string()),
        )));
    }
    let ids: Vec<u64> = table
        .column("particle_id")
        .and_then(|c| c.cast(&DataType::UInt64))
        .and_then(|c| Ok(c.u64()?.into_no_null_iter().collect()))
        .map_err(|e| polars_error(run_dir, e))?;
    let (x, y, z, radius, class) = (get("x_m")?, get("y_m")?, get("z_m")?, get("radius_m")?, get("size_class")?);
    let velocity = if has("vx_m_s") { Some((get("vx_m_s")?, get("vy_m_s")?, get("vz_m_s")?)) } else { None };
    let orientation = if has("qx") { Some((get("qx")?, get("qy")?, get("qz")?, get("qw")?)) } else { None };
    let template = if has("template") { Some(get("template")?) } else { None };
    if orientation.is_some() && template.is_none() {
        return Err(Error::Refused(format!(
            "{}: a clump run whose states have no template column (written before it existed): its clumps cannot \
             be drawn as their spheres; run it again with this version",
            run_dir.display()
        )));
    }
    let mut row = 0;
    for (n, &t) in kept.iter().enumerate() {
        while row < times.len() && times[row] < t {
            row += 1;
        }
        let mut frame = Frame {
            time_s: t,
            step: (t / scene.dt_s).round() as u64,
            velocity_m_s: velocity.as_ref().map(|_| Vec::new()),
            orientation: orientation.as_ref().map(|_| Vec::new()),
            ..Frame::default()
        };
        while row < times.len() && times[row] == t {
            let i = row;
            row += 1;
            let centre = DVec3::new(x[i], y[i], z[i]);
            let v = velocity.as_ref().map(|(a, b, c)| [a[i], b[i], c[i]]);
            let q = orientation.as_ref().map(|(a, b, c, d)| [a[i], b[i], c[i], d[i]]);
            let k = class[i] as u16;
            let clump = template.as_ref().map(|tt| tt[i]).filter(|t| t.is_finite());
            let spheres = match (clump, q) {
                (Some(t), Some(q)) => {
                    let Some(spheres) = scene.templates.get(k as usize).and_then(|c| c.get(t as usize)) else {
                        return Err(Error::Refused(format!(
                            "{}: particle {} has class {k} and template {t}, which the run's scene does not have",
                            run_dir.display(),
                            ids[i]
                        )));
                    };
                    let rotation = DQuat::from_xyzw(q[0], q[1], q[2], q[3]);
                    spheres.iter().map(|s| (centre + rotation * DVec3::new(s[0], s[1], s[2]), s[3])).collect()
                }
                _ => vec![(centre, radius[i])],
            };
            for (j, (p, r)) in spheres.into_iter().enumerate() {
                frame.id.push(if clump.is_some() { ids[i] * 1000 + j as u64 } else { ids[i] });
                frame.body.push(ids[i]);
                frame.size_class.push(k);
                frame.radius_m.push(r);
                frame.position_m.push(p.to_array());
                if let (Some(list), Some(v)) = (frame.velocity_m_s.as_mut(), v) {
                    list.push(v);
                }
                if let (Some(list), Some(q)) = (frame.orientation.as_mut(), q) {
                    list.push(q);
                }
            }
        }
        f(n, &frame)?;
    }
    Ok(kept.len())
}

fn column_f64(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    let c = df.column(name)?.cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn polars_error(run_dir: &Path, e: PolarsError) -> Error {
    Error::from(RunError::Read { path: run_dir.join("states"), cause: e.to_string() })
}
