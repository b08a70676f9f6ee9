//! The names of one sampling configuration, all from its typed form: the label a table prints,
//! the slug a file is named by, the key columns of a results row, and the JSON of the settings.
//! Two configurations the bench can tell apart never share a label, a slug or a key.

use super::params::SamplingParams;
use super::scheme::{Adaptive, Scheme};
use super::{Coverage, Finest, Lattice, Metric, Rule, SamplingSettings, Upscaler};

impl serde::Serialize for SamplingSettings {
    /// The flat form ([`SamplingParams`]): every parameter, defaults where the method reads none,
    /// the finest pattern and coverage resolved (a string for every method, never null).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let p = SamplingParams::from(self);
        SamplingParams { finest: Some(p.finest()), coverage: Some(p.coverage()), ..p }.serialize(s)
    }
}

/// " rgss", " geometry", " cover" …: what tells an adaptive configuration from the paper's plain
/// one (the lattice, colour contrast, no coverage), whatever the CLI's defaults.
fn adaptive_parts(a: &Adaptive, sep: char) -> String {
    let mut out = String::new();
    if a.finest != Finest::Lattice {
        out.push(sep);
        out.push_str(a.finest.name());
    }
    if a.metric != Metric::Colour {
        out.push(sep);
        out.push_str(a.metric.name());
    }
    if a.coverage == Coverage::Thin {
        out.push(sep);
        out.push_str("cover");
    }
    out
}

/// τ as names write it: the shortest decimal, or "inf".
pub fn threshold_name(t: f32) -> String {
    if t.is_finite() {
        format!("{t}")
    } else {
        "inf".into()
    }
}

impl SamplingSettings {
    /// The curve's name in tables and plots: `classic`, `ssaa S=2`, `upscale edge x2`,
    /// `selective N=8`, `quad rgss support L=3`, `tri parent L=4 temporal` (τ is the curve's
    /// parameter, not part of its name).
    pub fn label(&self) -> String {
        let still = match &self.scheme {
            Scheme::Adaptive(a) => {
                let name = a.grid.method().name();
                format!("{name}{} {} L={}", adaptive_parts(a, ' '), a.rule.name(), a.levels)
            }
            Scheme::Ssaa { ss } => format!("ssaa S={ss}"),
            Scheme::Upscale(u) => format!("upscale {} x{}", u.upscaler.name(), u.scale),
            Scheme::Selective(s) => format!("selective N={}", s.samples),
            _ => self.method().name().to_string(),
        };
        if self.temporal {
            format!("{still} temporal")
        } else {
            still
        }
    }

    /// A file-name form, τ included: `classic`, `ssaa-s2`, `tri-support-l3-t0.05`,
    /// `quad-rgss-both-cover-support-l3-t0.02-temporal`.
    pub fn slug(&self) -> String {
        let still = match &self.scheme {
            Scheme::Adaptive(a) => format!(
                "{}{}-{}-l{}-t{}",
                a.grid.method().name(),
                adaptive_parts(a, '-'),
                a.rule.name(),
                a.levels,
                threshold_name(a.threshold)
            ),
            Scheme::Ssaa { ss } => format!("ssaa-s{ss}"),
            Scheme::Upscale(u) => format!("upscale-{}-x{}", u.upscaler.name(), u.scale),
            Scheme::Selective(s) => format!("selective-n{}-t{}", s.samples, threshold_name(s.mask_threshold)),
            _ => self.method().name().to_string(),
        };
        if self.temporal {
            format!("{still}-temporal")
        } else {
            still
        }
    }

    /// The key columns of a results row.
    pub fn key(&self) -> RunKey {
        let a = self.adaptive();
        let upscale = match &self.scheme {
            Scheme::Upscale(u) => Some(u),
            _ => None,
        };
        RunKey {
            method: self.method().name(),
            rule: a.map_or(Rule::Support, |a| a.rule),
            lattice: self.lattice(),
            levels: self.levels(),
            ss: self.effective_ss(),
            threshold: self.threshold().unwrap_or(0.0),
            scale: upscale.map(|u| u.scale),
            upscaler: upscale.map(|u| u.upscaler),
            selective_samples: match &self.scheme {
                Scheme::Selective(s) => Some(s.samples),
                _ => None,
            },
            finest: a.map_or(Finest::Lattice, |a| a.finest),
            metric: self.metric(),
            temporal: self.temporal,
            coverage: a.map_or(Coverage::Off, |a| a.coverage),
        }
    }
}

/// What identifies a configuration in a results row (results.json `runs`, temporal.json, the
/// CSVs' key columns): every parameter a sweep varies, in a fixed order. Fields a method has
/// no use for take one fixed value (rule "support", levels 1, threshold 0, null scale …).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunKey {
    pub method: &'static str,
    pub rule: Rule,
    pub lattice: Lattice,
    pub levels: u32,
    pub ss: u32,
    /// τ for quad and tri; the mask threshold for selective; 0 for the others.
    #[serde(serialize_with = "threshold_json")]
    pub threshold: f32,
    /// upscale: the factor and the upscaler (null otherwise).
    pub scale: Option<f32>,
    pub upscaler: Option<Upscaler>,
    /// selective: supersamples a flagged pixel (null otherwise).
    pub selective_samples: Option<u32>,
    /// quad and tri: the finest level's pattern ("lattice" for every other method).
    pub finest: Finest,
    /// quad and tri: what the decision reads ("colour" for every other method).
    pub metric: Metric,
    /// Reuse across frames: history blended in.
    pub temporal: bool,
    /// quad and tri: coverage for thin features ("off" for every other method).
    pub coverage: Coverage,
}

/// τ in JSON (results rows, `render --json`): the outputs' one number convention, widened, ∞ as
/// "inf" (a NaN or −∞ τ is refused before any output).
pub use crate::json_number::f32_finite_or_string as threshold_json;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Grid, Scheme};

    /// The JSON of the settings names the finest pattern and coverage for every method, resolved
    /// per method (results.json's `settings.frame.sampling`, and the reference cache's key).
    #[test]
    fn the_settings_json_resolves_the_pattern_and_coverage() {
        let fields = |s: &SamplingSettings| {
            let v = serde_json::to_value(s).unwrap();
            (v["finest"].clone(), v["coverage"].clone())
        };
        assert_eq!(fields(&SamplingSettings::default()), ("lattice".into(), "off".into()));
        let tri =
            SamplingSettings { scheme: Scheme::Adaptive(Adaptive::new(Grid::Tri)), ..SamplingSettings::default() };
        assert_eq!(fields(&tri), ("rgss".into(), "thin".into()));
    }
}
