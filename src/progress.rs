//! Progress of a run: a bar on a terminal, a plain line per interval otherwise, or nothing.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// How often a plain progress line is printed when stderr is not a terminal.
pub const LOG_INTERVAL: Duration = Duration::from_secs(10);

pub struct Progress {
    mode: Mode,
    total_steps: u64,
    dt_s: f64,
    /// Where this process took the run up (a resumed run's checkpoint; 0 otherwise): rate and
    /// eta count only the steps done since, in the wall time since.
    start: Snapshot,
    started: Instant,
    last_log: Instant,
}

enum Mode {
    Quiet,
    Bar(ProgressBar),
    Log,
}

/// One snapshot of a run, as the progress display shows it.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot {
    pub step: u64,
    pub particles_alive: u64,
    pub particle_steps: u64,
}

impl Snapshot {
    /// A run that has not stepped yet.
    pub const START: Snapshot = Snapshot { step: 0, particles_alive: 0, particle_steps: 0 };
}

impl Progress {
    pub fn new(total_steps: u64, dt_s: f64, start: Snapshot, quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            // a resumed run: the steps before the checkpoint are not this process's rate
            // (set_position feeds the estimator, reset_eta then restarts its clock)
            let bar = ProgressBar::new(total_steps);
            bar.set_position(start.step);
            bar.reset_eta();
            bar.set_style(
                ProgressStyle::with_template("{bar:30} {msg} eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            Mode::Bar(bar)
        } else {
            Mode::Log
        };
        let now = Instant::now();
        Progress { mode, total_steps, dt_s, start, started: now, last_log: now }
    }

    pub fn update(&mut self, s: Snapshot) {
        match &self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => {
                bar.set_position(s.step);
                bar.set_message(self.line(s, false));
            }
            Mode::Log => {
                if self.last_log.elapsed() >= LOG_INTERVAL {
                    self.last_log = Instant::now();
                    eprintln!("{}", self.line(s, true));
                }
            }
        }
    }

    pub fn finish(&mut self, s: Snapshot) {
        match &self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => bar.finish_and_clear(),
            Mode::Log => eprintln!("{}", self.line(s, true)),
        }
    }

    /// `t = 1.250 / 30.000 s, 41,873 alive, 2.41e7 particle-steps/s[, eta 4m12s]`.
    fn line(&self, s: Snapshot, with_eta: bool) -> String {
        let wall = self.started.elapsed().as_secs_f64();
        format_line(s, self.start, self.total_steps, self.dt_s, wall, with_eta)
    }
}

/// The line for snapshot `s` of a process that took the run up at `start` `wall_s` ago.
pub fn format_line(s: Snapshot, start: Snapshot, total_steps: u64, dt_s: f64, wall_s: f64, with_eta: bool) -> String {
    let done = s.particle_steps.saturating_sub(start.particle_steps);
    let rate = if wall_s > 0.0 { done as f64 / wall_s } else { 0.0 };
    let mut line = format!(
        "t = {:.3} / {:.3} s, {} alive, {:.2e} particle-steps/s",
        s.step as f64 * dt_s,
        total_steps as f64 * dt_s,
        s.particles_alive,
        rate
    );
    let steps_done = s.step.saturating_sub(start.step);
    if with_eta && steps_done > 0 {
        let remaining = wall_s * (total_steps.saturating_sub(s.step)) as f64 / steps_done as f64;
        line.push_str(&format!(", eta {}", format_duration(remaining)));
    }
    line
}

fn format_duration(seconds: f64) -> String {
    let s = seconds.round() as u64;
    match s {
        0..=59 => format!("{s}s"),
        60..=3599 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, s % 3600 / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_line_has_time_alive_rate_and_eta() {
        // halfway after 10 s of wall time: 10 s remain; 1e6 particle-steps in 10 s = 1e5/s
        let s = Snapshot { step: 500, particles_alive: 42, particle_steps: 1_000_000 };
        let line = format_line(s, Snapshot::START, 1000, 1e-3, 10.0, true);
        assert_eq!(line, "t = 0.500 / 1.000 s, 42 alive, 1.00e5 particle-steps/s, eta 10s");
        assert_eq!(format_duration(3725.0), "1h02m");
    }

    #[test]
    fn a_resumed_run_counts_only_its_own_steps() {
        // resumed at step 400 (8e5 particle-steps done before); 100 steps and 2e5 particle-steps
        // in 10 s: 2e4/s, and the 500 steps left take 50 s (not the 10 s that 500 steps in 10 s
        // would give, nor a rate of 1e5/s counting the steps before the resume)
        let start = Snapshot { step: 400, particles_alive: 40, particle_steps: 800_000 };
        let s = Snapshot { step: 500, particles_alive: 42, particle_steps: 1_000_000 };
        let line = format_line(s, start, 1000, 1e-3, 10.0, true);
        assert_eq!(line, "t = 0.500 / 1.000 s, 42 alive, 2.00e4 particle-steps/s, eta 50s");
    }
}
