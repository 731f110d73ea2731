//! The dense vibrated bed benchmark, the work LAMMPS runs in benches/compare-lammps.sh (the
//! packings are scenes/data/bed-*.csv.zst, uncompressed).
//!
//! `cargo run --release --example bed -- BED.csv [--steps N] [--threads T] [--box LX,LY] [--skin S]`
//!
//! Periodic in x and y over the box (read from the `.data` file next to the CSV, or `--box`),
//! floor plane z = 0.004 (1 − cos(2π·25 t)), E = 5e7 Pa, ν = 0.45, ρ = 2700 kg/m³, e = 0.3,
//! μ = 0.5, no rolling friction, floor of the same material, g = 9.81 m/s² along −z,
//! dt = 5e-6 s. Prints particle-steps/s of the stepping loop (loading excluded) and the final
//! kinetic energy.

use std::time::Instant;

use dem::*;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut path = None;
    let mut steps = 2000u64;
    let mut threads = 1usize;
    let mut boxlen: Option<(f64, f64)> = None;
    let mut skin = 1e-3;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--steps" => {
                steps = args[i + 1].parse().expect("--steps N");
                i += 1;
            }
            "--threads" => {
                threads = args[i + 1].parse().expect("--threads T");
                i += 1;
            }
            "--skin" => {
                skin = args[i + 1].parse().expect("--skin S");
                i += 1;
            }
            "--box" => {
                let v: Vec<f64> = args[i + 1].split(',').map(|s| s.parse().expect("--box LX,LY")).collect();
                boxlen = Some((v[0], v[1]));
                i += 1;
            }
            s => path = Some(s.to_string()),
        }
        i += 1;
    }
    let path = path.expect("usage: bed BED.csv [--steps N] [--threads T] [--box LX,LY]");
    let (lx, ly) = boxlen.unwrap_or_else(|| box_from_data(&path));
    let particles = match load_particles_csv(&path, 0) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let mut mats = MaterialTable::new(vec![Material { youngs_modulus: 5e7, poisson_ratio: 0.45, density: 2700.0 }]);
    mats.set_interaction(0, 0, Interaction { restitution: 0.3, friction: 0.5, rolling_friction: 0.0 });
    let mut cfg = WorldConfig::new(5e-6);
    cfg.periodic = Periodicity { x: Some((0.0, lx)), y: Some((0.0, ly)) };
    cfg.skin = skin;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut world = World::new(cfg, mats);
        world.add_particles(&particles);
        world.add_wall(Wall::new(WallShape::Plane(Plane::floor(0.0)), 0).with_motion(Motion::wiggle(DVec3::Z, 0.004, 25.0)));
        let n = world.particles().len();
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        world.run(steps);
        let el = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - c0;
        let st = world.stage_times();
        eprintln!("stages: integrate {:.3} s, rebuild {:.3} s, pairs {:.3} s, particles {:.3} s, bodies {:.3} s", st.integrate, st.rebuild, st.pairs, st.particles, st.bodies);
        let st = world.contact_stats();
        println!(
            "{path}: {n} particles, {steps} steps, {threads} threads: {el:.3} s, {:.4e} particle-steps/s (cpu {cpu:.2} s: {:.4e} per cpu-second), KE = {:.9e} J, rebuilds = {}, pairs = {}, contacts = {} + {} wall, max overlap {:.3} %",
            n as f64 * steps as f64 / el,
            n as f64 * steps as f64 / cpu,
            world.kinetic_energy(),
            world.neighbor_builds(),
            world.listed_pairs(),
            st.pair_contacts,
            st.wall_contacts,
            st.max_overlap_fraction * 100.0
        );
    });
}

/// Box lengths from the `xlo xhi` / `ylo yhi` lines of the LAMMPS data file next to the CSV.
fn box_from_data(csv: &str) -> (f64, f64) {
    let data = csv.trim_end_matches(".csv").to_string() + ".data";
    let text = std::fs::read_to_string(&data).unwrap_or_else(|_| panic!("no --box and cannot read {data}"));
    let mut l = [0.0; 2];
    for line in text.lines().take(30) {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() == 4 && (w[2] == "xlo" || w[2] == "ylo") {
            let k = if w[2] == "xlo" { 0 } else { 1 };
            l[k] = w[1].parse::<f64>().unwrap() - w[0].parse::<f64>().unwrap();
        }
    }
    (l[0], l[1])
}

/// User + system CPU time of this process (all threads), from /proc/self/stat (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    // fields after the parenthesised command name; utime and stime are fields 14 and 15
    let rest = &s[s.rfind(')').map(|i| i + 2).unwrap_or(0)..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    ticks / 100.0
}
