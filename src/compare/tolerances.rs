//! The tolerances file (TOML) that gates a comparison, exactly in the format the reference-data
//! writers use. Every section and every key is optional; an unknown key or a value of the wrong
//! type is an error naming the file and the key.
//!
//! ```toml
//! [network]
//! pores_identical = true          # pore sets must match exactly
//! throats_identical = true
//! [network.pores]
//! volume = 1e-12                  # max relative difference over matched pores
//! void_volume = 1e-12
//! body_radius = 1e-12
//! [network.throats]
//! entry_radius = 1e-12
//! [drainage]
//! drained_step_identical = true   # every matched pore has the same drained_step (and trapped_step)
//! sw_abs = 1e-12                  # max |Δsw| over steps
//! [forces]
//! rel_to_max = 1e-12
//! [strain]
//! peak_rel = 0.10                 # |peak_A − peak_B| / |peak_A|
//! peak_pc_norm_abs = 0.2
//! final_rel = 0.20
//! final_abs = 1e-6                # |final_A − final_B|
//! l2_abs = 6e-6                   # sqrt(Σ (ε_A − ε_B)²) over common steps
//! shrink_then_swell = true
//! ```

use super::error::CompareError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    pub network: Option<NetworkTolerances>,
    pub drainage: Option<DrainageTolerances>,
    pub forces: Option<ForcesTolerances>,
    pub strain: Option<StrainTolerances>,
    /// The file the tolerances were read from (not a TOML key).
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkTolerances {
    /// The pore sets (sorted vertex ids) are identical; with it, `n_walls` and `reservoir` must
    /// agree on every matched pore.
    pub pores_identical: Option<bool>,
    /// The throat sets (sorted facet ids) are identical.
    pub throats_identical: Option<bool>,
    pub pores: Option<PoreTolerances>,
    pub throats: Option<ThroatTolerances>,
}

/// Maximum relative differences over matched pores.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoreTolerances {
    pub volume: Option<f64>,
    pub void_volume: Option<f64>,
    pub body_radius: Option<f64>,
}

/// Maximum relative differences over matched throats.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThroatTolerances {
    pub entry_radius: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrainageTolerances {
    /// Every matched pore has the same `drained_step` and the same `trapped_step`.
    pub drained_step_identical: Option<bool>,
    /// Maximum |Δsw| over the steps (which must be the same on both sides).
    pub sw_abs: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcesTolerances {
    /// Maximum |F_A − F_B| / (largest |F| of that step), over all (step, body).
    pub rel_to_max: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrainTolerances {
    /// |peak_A − peak_B| / |peak_A|, the peak being the strain of largest magnitude.
    pub peak_rel: Option<f64>,
    /// |pc_norm at peak_A − pc_norm at peak_B|.
    pub peak_pc_norm_abs: Option<f64>,
    /// |final_A − final_B| / |final_A|.
    pub final_rel: Option<f64>,
    /// |final_A − final_B| (for when the final strain is within scatter of zero and a relative
    /// limit is meaningless: gate at a measured scatter).
    pub final_abs: Option<f64>,
    /// The L2 distance of the two curves over their common steps.
    pub l2_abs: Option<f64>,
    /// Both curves shrink, then swell.
    pub shrink_then_swell: Option<bool>,
}

/// A file (and possibly a column) that a tolerance needs on both sides.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Requirement {
    pub file: &'static str,
    pub column: Option<&'static str>,
    /// The tolerance key that needs it.
    pub reason: &'static str,
}

impl Tolerances {
    pub fn from_file(path: &Path) -> Result<Tolerances, CompareError> {
        let text = std::fs::read_to_string(path).map_err(|source| CompareError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let mut tol = Tolerances::from_toml(&text, path)?;
        tol.source = Some(path.to_path_buf());
        Ok(tol)
    }

    /// The gate `compare` applies when no tolerances file is given, by the profile of A (its
    /// run.json's `profile`): for `yade`, the defaults of a reference case
    /// (`yade-scripts/tolerances.toml`: identical sets and states, values to 1e-12); otherwise
    /// identical pore and throat sets only.
    pub fn default_for(profile: Option<&str>) -> Tolerances {
        const YADE: &str = include_str!("../../yade-scripts/tolerances.toml");
        let (mut tol, what) = match profile {
            Some("yade") => (
                Tolerances::from_toml(YADE, Path::new("yade-scripts/tolerances.toml"))
                    .expect("the built-in tolerances parse"),
                "built-in, yade profile (yade-scripts/tolerances.toml)",
            ),
            _ => (
                Tolerances {
                    network: Some(NetworkTolerances {
                        pores_identical: Some(true),
                        throats_identical: Some(true),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                "built-in: identical pore and throat sets",
            ),
        };
        tol.source = Some(PathBuf::from(what));
        tol
    }

    /// Parses `text`; `file` only names the source in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Tolerances, CompareError> {
        let tol: Tolerances = toml::from_str(text).map_err(|e| CompareError::Tolerances {
            file: file.to_path_buf(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        for (key, value) in tol.limits() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(CompareError::Tolerances {
                    file: file.to_path_buf(),
                    message: format!("{key} = {value} must be a finite number >= 0"),
                });
            }
        }
        Ok(tol)
    }

    /// Every numeric tolerance that is set, with its dotted key.
    fn limits(&self) -> Vec<(&'static str, f64)> {
        let mut out = Vec::new();
        let mut push = |key, v: Option<f64>| {
            if let Some(v) = v {
                out.push((key, v));
            }
        };
        if let Some(n) = &self.network {
            if let Some(p) = &n.pores {
                push("network.pores.volume", p.volume);
                push("network.pores.void_volume", p.void_volume);
                push("network.pores.body_radius", p.body_radius);
            }
            if let Some(t) = &n.throats {
                push("network.throats.entry_radius", t.entry_radius);
            }
        }
        if let Some(d) = &self.drainage {
            push("drainage.sw_abs", d.sw_abs);
        }
        if let Some(f) = &self.forces {
            push("forces.rel_to_max", f.rel_to_max);
        }
        if let Some(s) = &self.strain {
            push("strain.peak_rel", s.peak_rel);
            push("strain.peak_pc_norm_abs", s.peak_pc_norm_abs);
            push("strain.final_rel", s.final_rel);
            push("strain.final_abs", s.final_abs);
            push("strain.l2_abs", s.l2_abs);
        }
        out
    }

    pub fn pores(&self) -> PoreTolerances {
        self.network
            .as_ref()
            .and_then(|n| n.pores.clone())
            .unwrap_or_default()
    }

    pub fn throats(&self) -> ThroatTolerances {
        self.network
            .as_ref()
            .and_then(|n| n.throats.clone())
            .unwrap_or_default()
    }

    pub fn pores_identical(&self) -> bool {
        self.network
            .as_ref()
            .is_some_and(|n| n.pores_identical == Some(true))
    }

    pub fn throats_identical(&self) -> bool {
        self.network
            .as_ref()
            .is_some_and(|n| n.throats_identical == Some(true))
    }

    pub fn drainage(&self) -> DrainageTolerances {
        self.drainage.clone().unwrap_or_default()
    }

    pub fn forces(&self) -> ForcesTolerances {
        self.forces.clone().unwrap_or_default()
    }

    pub fn strain(&self) -> StrainTolerances {
        self.strain.clone().unwrap_or_default()
    }

    /// The files (and columns) the set tolerances need on both sides.
    pub(crate) fn requirements(&self) -> Vec<Requirement> {
        let mut out = Vec::new();
        let mut need = |on: bool, file, column, reason| {
            if on {
                out.push(Requirement {
                    file,
                    column,
                    reason,
                });
            }
        };
        let p = self.pores();
        need(
            self.pores_identical(),
            "pores.csv",
            None,
            "network.pores_identical",
        );
        need(
            p.volume.is_some(),
            "pores.csv",
            None,
            "network.pores.volume",
        );
        need(
            p.void_volume.is_some(),
            "pores.csv",
            None,
            "network.pores.void_volume",
        );
        need(
            p.body_radius.is_some(),
            "pores.csv",
            None,
            "network.pores.body_radius",
        );
        need(
            self.throats_identical(),
            "throats.csv",
            None,
            "network.throats_identical",
        );
        need(
            self.throats().entry_radius.is_some(),
            "throats.csv",
            None,
            "network.throats.entry_radius",
        );
        let d = self.drainage();
        need(
            d.drained_step_identical == Some(true),
            "pore_states.csv",
            None,
            "drainage.drained_step_identical",
        );
        need(d.sw_abs.is_some(), "wrc.csv", None, "drainage.sw_abs");
        need(
            self.forces().rel_to_max.is_some(),
            "forces.csv",
            None,
            "forces.rel_to_max",
        );
        let s = self.strain();
        for (on, reason) in [
            (s.peak_rel.is_some(), "strain.peak_rel"),
            (s.peak_pc_norm_abs.is_some(), "strain.peak_pc_norm_abs"),
            (s.final_rel.is_some(), "strain.final_rel"),
            (s.final_abs.is_some(), "strain.final_abs"),
            (s.l2_abs.is_some(), "strain.l2_abs"),
            (
                s.shrink_then_swell == Some(true),
                "strain.shrink_then_swell",
            ),
        ] {
            need(on, "wrc.csv", Some("strain_yy"), reason);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: &str = r#"
[network]
pores_identical = true          # pore sets must match exactly
throats_identical = true
[network.pores]
volume = 1e-12                  # max relative difference over matched pores
void_volume = 1e-12
body_radius = 1e-12
[network.throats]
entry_radius = 1e-12
[drainage]
drained_step_identical = true   # every matched pore has the same drained_step (and trapped_step)
sw_abs = 1e-12                  # max |Δsw| over steps
[forces]
rel_to_max = 1e-12
[strain]
peak_rel = 0.10                 # |peak_A − peak_B| / |peak_A|
peak_pc_norm_abs = 0.2
final_rel = 0.20
shrink_then_swell = true
"#;

    fn parse(text: &str) -> Result<Tolerances, CompareError> {
        Tolerances::from_toml(text, Path::new("tol.toml"))
    }

    #[test]
    fn the_full_format_parses() {
        let t = parse(FULL).unwrap();
        assert!(t.pores_identical() && t.throats_identical());
        assert_eq!(t.pores().volume, Some(1e-12));
        assert_eq!(t.throats().entry_radius, Some(1e-12));
        assert_eq!(t.drainage().drained_step_identical, Some(true));
        assert_eq!(t.drainage().sw_abs, Some(1e-12));
        assert_eq!(t.forces().rel_to_max, Some(1e-12));
        assert_eq!(t.strain().peak_rel, Some(0.10));
        assert_eq!(t.strain().shrink_then_swell, Some(true));
        assert_eq!(t.requirements().len(), 13);
    }

    #[test]
    fn every_section_is_optional() {
        let t = parse("").unwrap();
        assert_eq!(t, Tolerances::default());
        assert!(t.requirements().is_empty());
        let t = parse("[drainage]\nsw_abs = 0.01\n").unwrap();
        assert!(t.network.is_none() && t.strain.is_none());
        assert_eq!(
            t.requirements(),
            vec![Requirement {
                file: "wrc.csv",
                column: None,
                reason: "drainage.sw_abs"
            }]
        );
        let t = parse("[network.pores]\nvolume = 0\n").unwrap();
        assert_eq!(t.pores().volume, Some(0.0));
        assert!(!t.pores_identical());
    }

    #[test]
    fn unknown_keys_are_rejected_with_file_and_key() {
        for (text, key) in [
            ("[network]\npore_identical = true\n", "pore_identical"),
            ("[network.pores]\nvolumes = 1e-12\n", "volumes"),
            ("[drainge]\nsw_abs = 1\n", "drainge"),
            ("[strain]\npeak = 0.1\n", "peak"),
        ] {
            let err = parse(text).unwrap_err().to_string();
            assert!(err.starts_with("tol.toml:"), "{err}");
            assert!(err.contains(key), "{err}");
        }
    }

    #[test]
    fn wrong_types_and_bad_values_are_rejected() {
        let err = parse("[network.pores]\nvolume = \"small\"\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("tol.toml") && err.contains("volume"), "{err}");
        let err = parse("[network]\npores_identical = 1\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("pores_identical"), "{err}");
        let err = parse("[forces]\nrel_to_max = -1e-3\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("forces.rel_to_max"), "{err}");
        let err = parse("[strain]\nfinal_rel = nan\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("strain.final_rel"), "{err}");
    }

    #[test]
    fn false_flags_require_nothing() {
        let t = parse(
            "[network]\npores_identical = false\n[drainage]\ndrained_step_identical = false\n",
        )
        .unwrap();
        assert!(!t.pores_identical());
        assert!(t.requirements().is_empty());
    }
}
