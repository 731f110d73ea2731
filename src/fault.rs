//! Fault injection for the kill-and-resume tests: `SCREENFLOW_FAULT=SITE:N` aborts the process
//! (SIGABRT: no destructor, no flush, like SIGKILL) the N-th time the run passes the point named
//! SITE. Sites: `part-rename` (a part file synced but not yet renamed), `checkpoint-write`
//! (half of a checkpoint's temporary file written), `checkpoint-rename` (the temporary file
//! complete, not yet renamed). Unset, a point costs one relaxed atomic load.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

struct Fault {
    site: String,
    at: u64,
    seen: AtomicU64,
}

fn configured() -> Option<&'static Fault> {
    static FAULT: OnceLock<Option<Fault>> = OnceLock::new();
    FAULT
        .get_or_init(|| {
            let spec = std::env::var("SCREENFLOW_FAULT").ok()?;
            let (site, at) = spec.split_once(':')?;
            Some(Fault { site: site.to_string(), at: at.parse().ok()?, seen: AtomicU64::new(0) })
        })
        .as_ref()
}

/// Passes the point `site`; aborts when the configured fault is due here.
pub fn point(site: &str) {
    if let Some(f) = configured()
        && f.site == site
        && f.seen.fetch_add(1, Ordering::Relaxed) + 1 == f.at
    {
        eprintln!("fault injected at {site} (SCREENFLOW_FAULT)");
        std::process::abort();
    }
}
