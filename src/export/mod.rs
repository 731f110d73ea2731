//! `screenflow export RUN_DIR --to ovito|paraview`: a run's sampled states (`outputs.states`) as
//! the files the field's viewers read, with the deck drawn where it is in each frame.
//!
//! Everything is in the frame of the states table: for a screen, the deck frame at its mean
//! position (x along the flow from the feed end, y across from the side wall, z normal to the
//! deck, up from its top face), metres; the deck's surface is moved by the vibration's
//! displacement at each frame's time, so the particles sit on it. A clump is written as its
//! spheres, each at its place from the body's position and orientation and its template's
//! spheres (the scene in manifest.json), with the body's id.
//!
//! - OVITO: one LAMMPS text dump with every frame (`particles.dump`: id, mol (the body), type
//!   (size class + 1), x y z, radius, velocity, and the body's orientation quaternion in OVITO's
//!   x, y, z, w order for clumps), and the deck as one VTP per frame (`deck/deck_NNNNN.vtp`),
//!   which OVITO opens as a file sequence.
//! - ParaView: one VTP of points per frame (`particles/particles_NNNNN.vtp`, with radius, size
//!   class, id, body and velocity arrays), the deck per frame, and `run.pvd`, the collection
//!   with each frame's simulated time (part 0 the particles, part 1 the deck), so the time
//!   slider runs in simulated seconds.

mod lammps_dump;
mod vtk_xml;

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use polars::prelude::*;
use serde_json::Value;

use crate::deck::surface::{self, Surface};
use crate::error::{Error, InputError};
use crate::scene::model::Deck;
use crate::sim::screen::DeckFrame;

/// The viewer the files are for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Viewer {
    Ovito,
    Paraview,
}

#[derive(Debug, Clone)]
pub struct ExportOptions {
    pub to: Viewer,
    /// First and last simulated time to export, s (inclusive; default: all samples).
    pub from_s: Option<f64>,
    pub to_s: Option<f64>,
    /// Every N-th sample of the range (1: all).
    pub every: u64,
    /// Output directory (default RUN_DIR/export/<viewer>).
    pub out: Option<PathBuf>,
}

/// What an export wrote.
#[derive(Debug, Clone)]
pub struct Exported {
    pub dir: PathBuf,
    pub frames: usize,
    pub spheres: usize,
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

/// What the export needs of the run's scene (manifest.json).
struct RunScene {
    dt_s: f64,
    deck: Option<Deck>,
    /// The deck's displacement from its mean position at time t, deck frame, m.
    vibration: Option<(DVec3, f64, f64, f64)>,
    /// Per class, its templates (empty for spheres).
    templates: Vec<Vec<Template>>,
}

impl RunScene {
    fn deck_displacement(&self, t: f64) -> DVec3 {
        match (&self.vibration, &self.deck) {
            (Some((direction, amplitude, frequency, phase)), Some(deck)) => {
                let world = *direction * amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin();
                DeckFrame::new(deck.incline_rad).to_deck(world)
            }
            _ => DVec3::ZERO,
        }
    }
}

/// Exports the run in `run_dir` for the viewer of `options`.
pub fn export(run_dir: &Path, options: &ExportOptions) -> Result<Exported, Error> {
    let manifest_path = run_dir.join("manifest.json");
    let manifest: Value = std::fs::read_to_string(&manifest_path)
        .map_err(|e| InputError::new(&manifest_path, "", format!("cannot read the run's manifest: {e}")))
        .and_then(|text| {
            serde_json::from_str(&text).map_err(|e| InputError::new(&manifest_path, "", format!("not JSON: {e}")))
        })?;
    let scene = run_scene(&manifest_path, &manifest)?;
    let source = crate::pipeline::inputs::open_run_table(&manifest_path, run_dir, "states")?.ok_or_else(|| {
        InputError::new(
            &manifest_path,
            "scene.outputs.states",
            "the run has no sampled states to export\nhint: run the scene with states, e.g. `screenflow simulate \
             SCENE --out DIR --set outputs.states.interval_s=0.01 --set outputs.states.columns=[velocity,size]`",
        )
    })?;
    let names: Vec<String> = source.schema.iter_names().map(|n| n.to_string()).collect();
    if !names.iter().any(|n| n == "radius_m") {
        return Err(InputError::new(
            &manifest_path,
            "scene.outputs.states.columns",
            "the states have no radius and size class to draw the particles with\nhint: run the scene with \
             `--set outputs.states.columns=[velocity,size]`",
        )
        .into());
    }
    if options.every == 0 {
        return Err(Error::Refused("--every takes a number of samples >= 1".into()));
    }
    let has = |n: &str| names.iter().any(|m| m == n);
    let mut lf = source.scan().map_err(|e| polars_error(run_dir, e))?;
    if let Some(t0) = options.from_s {
        lf = lf.filter(col("time_s").gt_eq(lit(t0)));
    }
    if let Some(t1) = options.to_s {
        lf = lf.filter(col("time_s").lt_eq(lit(t1)));
    }
    let table =
        lf.sort(["time_s", "particle_id"], Default::default()).collect().map_err(|e| polars_error(run_dir, e))?;
    let times = column_f64(&table, "time_s").map_err(|e| polars_error(run_dir, e))?;
    let mut sample_times: Vec<f64> = times.clone();
    sample_times.dedup();
    let kept: Vec<f64> = sample_times.iter().copied().step_by(options.every as usize).collect();
    if kept.is_empty() {
        return Err(Error::Refused(format!(
            "{}: no sampled state in the time range asked for ({} samples in the run's states)",
            run_dir.display(),
            source.parts.len()
        )));
    }
    let get = |name: &str| column_f64(&table, name).map_err(|e| polars_error(run_dir, e));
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

    let out = options.out.clone().unwrap_or_else(|| {
        run_dir.join("export").join(match options.to {
            Viewer::Ovito => "ovito",
            Viewer::Paraview => "paraview",
        })
    });
    let io = |context: String| move |source| Error::Io { context, source };
    std::fs::create_dir_all(out.join("deck")).map_err(io(format!("creating {}", out.display())))?;
    let deck_surface = scene.deck.as_ref().map(surface::surface);
    let mut frames_written = Vec::new();
    let mut spheres = 0;
    let mut dump = match options.to {
        Viewer::Ovito => Some(lammps_dump::Writer::create(&out.join("particles.dump"), scene.deck.as_ref())?),
        Viewer::Paraview => None,
    };
    if options.to == Viewer::Paraview {
        std::fs::create_dir_all(out.join("particles")).map_err(io(format!("creating {}", out.display())))?;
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
            let spheres_of = match (clump, q) {
                (Some(t), Some(q)) => {
                    let Some(spheres) = scene.templates.get(k as usize).and_then(|c| c.get(t as usize)) else {
                        return Err(Error::Refused(format!(
                            "{}: particle {} has class {k} and template {t}, which the run's scene does not have",
                            run_dir.display(),
                            ids[i]
                        )));
                    };
                    let rotation = DQuat::from_xyzw(q[0], q[1], q[2], q[3]);
                    spheres.iter().map(|s| (centre + rotation * DVec3::new(s[0], s[1], s[2]), s[3])).collect::<Vec<_>>()
                }
                _ => vec![(centre, radius[i])],
            };
            let is_clump = spheres_of.len() > 1 || clump.is_some();
            for (j, (p, r)) in spheres_of.into_iter().enumerate() {
                frame.id.push(if is_clump { ids[i] * 1000 + j as u64 } else { ids[i] });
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
        spheres += frame.id.len();
        let deck_file = out.join("deck").join(format!("deck_{n:05}.vtp"));
        if let Some(s) = &deck_surface {
            let moved = moved(s, scene.deck_displacement(t));
            vtk_xml::write_surface(&deck_file, &moved, t)?;
        }
        match options.to {
            Viewer::Ovito => dump.as_mut().expect("an OVITO export has its dump").frame(&frame)?,
            Viewer::Paraview => {
                vtk_xml::write_points(&out.join("particles").join(format!("particles_{n:05}.vtp")), &frame)?;
            }
        }
        frames_written.push((t, n));
    }
    if let Some(d) = dump {
        d.finish()?;
    }
    if options.to == Viewer::Paraview {
        vtk_xml::write_collection(&out.join("run.pvd"), &frames_written, deck_surface.is_some())?;
    }
    Ok(Exported { dir: out, frames: frames_written.len(), spheres })
}

/// The surface moved by `d`.
fn moved(s: &Surface, d: DVec3) -> Surface {
    let mut m = s.clone();
    for p in &mut m.points {
        *p = (DVec3::from(*p) + d).to_array();
    }
    m
}

fn run_scene(path: &Path, manifest: &Value) -> Result<RunScene, Error> {
    let scene = manifest.get("scene").ok_or_else(|| InputError::new(path, "scene", "the manifest has no scene"))?;
    let bad = |key: &str, why: String| -> Error { InputError::new(path, format!("scene.{key}"), why).into() };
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
        let d = v.get("direction_world").and_then(Value::as_array).map_or(DVec3::ZERO, |a| {
            DVec3::new(
                a.first().and_then(Value::as_f64).unwrap_or(0.0),
                a.get(1).and_then(Value::as_f64).unwrap_or(0.0),
                a.get(2).and_then(Value::as_f64).unwrap_or(0.0),
            )
        });
        (d, num("amplitude_m"), num("frequency_hz"), num("phase_rad"))
    });
    let templates = scene
        .pointer("/feed/classes")
        .and_then(Value::as_array)
        .map(|classes| {
            classes
                .iter()
                .map(|c| {
                    c.get("clumps").and_then(Value::as_array).map_or(Vec::new(), |clumps| {
                        clumps
                            .iter()
                            .map(|k| serde_json::from_value::<Template>(k["spheres_m"].clone()).unwrap_or_default())
                            .collect()
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(RunScene { dt_s, deck, vibration, templates })
}

fn column_f64(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    let c = df.column(name)?.cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn polars_error(run_dir: &Path, e: PolarsError) -> Error {
    Error::Run(format!("{}: reading the states: {e}", run_dir.display()))
}
