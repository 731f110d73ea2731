//! Multi-sphere clump templates: the LIGGGHTS `particletemplate/multisphere` text format.
//!
//! One sphere per line, `x y z r` separated by whitespace; `#` starts a comment; blank lines are
//! ignored (docs/validation.md §2.1). A template is a shape: it is scaled to its class size
//! later, so its units do not matter. An optional `scale` multiplies positions and radii, as
//! in LIGGGHTS.

use std::path::Path;

use glam::DVec3;

/// A rigid clump of overlapping spheres, in its own (file) frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    pub name: String,
    pub centres: Vec<DVec3>,
    pub radii: Vec<f64>,
}

/// Refuse templates with more spheres than this: the study's use a few dozen at most.
pub const MAX_SPHERES: usize = 10_000;

impl Template {
    pub fn new(name: impl Into<String>, centres: Vec<DVec3>, radii: Vec<f64>) -> Result<Template, String> {
        if centres.is_empty() {
            return Err("a template needs at least one sphere".to_string());
        }
        if centres.len() > MAX_SPHERES {
            return Err(format!("{} spheres: at most {MAX_SPHERES} are accepted", centres.len()));
        }
        for (i, (c, r)) in centres.iter().zip(&radii).enumerate() {
            if !c.is_finite() {
                return Err(format!("sphere {}: centre {c} is not finite", i + 1));
            }
            if !(r.is_finite() && *r > 0.0) {
                return Err(format!("sphere {}: radius {r}, expected > 0", i + 1));
            }
        }
        Ok(Template { name: name.into(), centres, radii })
    }

    /// The template of its `n` largest spheres (ties to the earlier), in their order: a simpler
    /// rock of the same kind; the template itself when it has no more than `n`.
    pub fn largest(&self, n: usize) -> Template {
        if self.radii.len() <= n {
            return self.clone();
        }
        let mut order: Vec<usize> = (0..self.radii.len()).collect();
        order.sort_by(|a, b| self.radii[*b].total_cmp(&self.radii[*a]).then(a.cmp(b)));
        let mut keep = order[..n.max(1)].to_vec();
        keep.sort_unstable();
        Template {
            name: self.name.clone(),
            centres: keep.iter().map(|&i| self.centres[i]).collect(),
            radii: keep.iter().map(|&i| self.radii[i]).collect(),
        }
    }

    /// Reads the text format; errors name the line.
    pub fn parse(name: &str, text: &str, scale: f64) -> Result<Template, String> {
        let mut centres = Vec::new();
        let mut radii = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.len() != 4 {
                return Err(format!("line {}: expected `x y z r`, found {} fields", i + 1, fields.len()));
            }
            let mut v = [0.0; 4];
            for (k, f) in fields.iter().enumerate() {
                v[k] = f.parse::<f64>().map_err(|_| format!("line {}: `{f}` is not a number", i + 1))?;
            }
            centres.push(DVec3::new(v[0], v[1], v[2]) * scale);
            radii.push(v[3] * scale);
            if centres.len() > MAX_SPHERES {
                return Err(format!("more than {MAX_SPHERES} spheres"));
            }
        }
        Template::new(name, centres, radii).map_err(|e| format!("{e} (in {name})"))
    }

    pub fn read(path: &Path, scale: f64) -> Result<Template, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let name = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        Template::parse(&name, &text, scale)
    }

    /// The template in the text format (readable back by [`Template::parse`]).
    pub fn to_text(&self) -> String {
        let mut s = format!("# screenflow clump template {}: x y z r, one sphere per line\n", self.name);
        for (c, r) in self.centres.iter().zip(&self.radii) {
            s.push_str(&format!("{:?} {:?} {:?} {:?}\n", c.x, c.y, c.z, r));
        }
        s
    }

    /// The same shape, every length multiplied by `factor`, about the origin.
    pub fn scaled(&self, factor: f64) -> Template {
        Template {
            name: self.name.clone(),
            centres: self.centres.iter().map(|c| *c * factor).collect(),
            radii: self.radii.iter().map(|r| r * factor).collect(),
        }
    }

    /// Axis-aligned bounds of the spheres.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for (c, r) in self.centres.iter().zip(&self.radii) {
            lo = lo.min(*c - DVec3::splat(*r));
            hi = hi.max(*c + DVec3::splat(*r));
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_liggghts_format_with_comments_and_scale() {
        let text = "# a dumbbell\n0 0 0 1.0\n\n  1.5 0 0 1.0   # second sphere\n";
        let t = Template::parse("dumbbell", text, 0.001).unwrap();
        assert_eq!(t.centres, vec![DVec3::ZERO, DVec3::new(0.0015, 0.0, 0.0)]);
        assert_eq!(t.radii, vec![0.001, 0.001]);
        let again = Template::parse("dumbbell", &t.to_text(), 1.0).unwrap();
        assert_eq!(again, t);
    }

    #[test]
    fn bad_lines_are_reported_with_their_number() {
        assert_eq!(
            Template::parse("t", "0 0 0 1\n0 0 1\n", 1.0).unwrap_err(),
            "line 2: expected `x y z r`, found 3 fields"
        );
        assert_eq!(Template::parse("t", "0 0 0 one\n", 1.0).unwrap_err(), "line 1: `one` is not a number");
        assert!(Template::parse("t", "0 0 0 -1\n", 1.0).unwrap_err().contains("radius -1"));
        assert!(Template::parse("t", "# nothing\n", 1.0).unwrap_err().contains("at least one sphere"));
    }
}
