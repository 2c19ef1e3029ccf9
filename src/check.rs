//! Parameter ranges, checked before any work: every numeric knob of a scene, of the DEM and of
//! the packing generator is finite and in the range its physics allows, or the run stops at
//! once with an error that names the key, the value and the allowed range.
//!
//! Each parameter struct checks itself (`check(prefix)`), naming its keys under the dotted
//! `prefix` its owner gives it (`deformation.dem.damping`).

use crate::coupling::CouplingParams;
use crate::dem::{CompactionParams, DemParams, Equilibrium, FrictMat, WallControlParams};
use crate::pack::{GenerateParams, PackingTarget};

/// A parameter out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}` = {value}: must be {allowed}")]
pub struct ParamError {
    /// The dotted key.
    pub key: String,
    pub value: String,
    /// The allowed range, in words.
    pub allowed: String,
}

/// Checks the keys of one struct under a prefix.
pub struct Checker<'a> {
    prefix: &'a str,
}

type Checked = Result<(), ParamError>;

impl<'a> Checker<'a> {
    pub fn new(prefix: &'a str) -> Checker<'a> {
        Checker { prefix }
    }

    /// The key `name` under the prefix.
    pub fn key(&self, name: &str) -> String {
        if self.prefix.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.prefix)
        }
    }

    fn fail(&self, name: &str, value: impl std::fmt::Display, allowed: &str) -> ParamError {
        ParamError {
            key: self.key(name),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// `lo ≤ v ≤ hi` (or `<` where `open_lo`/`open_hi`), finite.
    pub fn range(&self, name: &str, v: f64, lo: f64, hi: f64, open: (bool, bool)) -> Checked {
        let above = if open.0 { v > lo } else { v >= lo };
        let below = if open.1 { v < hi } else { v <= hi };
        if v.is_finite() && above && below {
            return Ok(());
        }
        let bound = |x: f64| {
            if x.is_infinite() {
                "∞".to_string()
            } else {
                format!("{x}")
            }
        };
        let allowed = match (lo, hi) {
            (l, h) if l == 0.0 && h.is_infinite() && open.0 => "a finite number > 0".to_string(),
            (l, h) if l == 0.0 && h.is_infinite() => "a finite number ≥ 0".to_string(),
            _ => format!(
                "in {}{}, {}{}",
                if open.0 { "(" } else { "[" },
                bound(lo),
                bound(hi),
                if open.1 { ")" } else { "]" }
            ),
        };
        Err(self.fail(name, v, &allowed))
    }

    /// A finite number > 0.
    pub fn positive(&self, name: &str, v: f64) -> Checked {
        self.range(name, v, 0.0, f64::INFINITY, (true, true))
    }

    /// A finite number ≥ 0.
    pub fn non_negative(&self, name: &str, v: f64) -> Checked {
        self.range(name, v, 0.0, f64::INFINITY, (false, true))
    }

    /// A finite number.
    pub fn finite(&self, name: &str, v: f64) -> Checked {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.fail(name, v, "a finite number"))
        }
    }

    /// A count of at least `min`.
    pub fn at_least(&self, name: &str, v: u64, min: u64) -> Checked {
        if v >= min {
            Ok(())
        } else {
            Err(self.fail(name, v, &format!("at least {min}")))
        }
    }

    /// A friction angle in degrees: [0°, 90°).
    pub fn angle_deg(&self, name: &str, v: f64) -> Checked {
        self.range(name, v, 0.0, 90.0, (false, true))
    }
}

impl FrictMat {
    /// E > 0, ks/kn ≥ 0, φ in [0, π/2) (radians), ρ ≥ 0 (> 0 when `massive`).
    pub fn check(&self, prefix: &str, massive: bool) -> Checked {
        let c = Checker::new(prefix);
        c.positive("young", self.young)?;
        c.non_negative("poisson", self.poisson)?;
        c.range(
            "friction_angle",
            self.friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2,
            (false, true),
        )?;
        if massive {
            c.positive("density", self.density)
        } else {
            c.non_negative("density", self.density)
        }
    }
}

impl DemParams {
    pub fn check(&self, prefix: &str) -> Checked {
        let c = Checker::new(prefix);
        c.range("damping", self.damping, 0.0, 1.0, (false, true))?;
        for g in self.gravity {
            c.finite("gravity", g)?;
        }
        c.range(
            "timestep_safety",
            self.timestep_safety,
            0.0,
            1.0,
            (true, false),
        )?;
        c.at_least("timestep_interval", self.timestep_interval, 1)?;
        if self.max_dt.is_nan() || self.max_dt <= 0.0 {
            return Err(c.fail("max_dt", self.max_dt, "> 0 (∞ for no bound)"));
        }
        if let Some(dt) = self.fixed_dt {
            c.positive("fixed_dt", dt)?;
        }
        c.positive("skin_factor", self.skin_factor)
    }
}

impl WallControlParams {
    pub fn check(&self, prefix: &str) -> Checked {
        let c = Checker::new(prefix);
        c.range(
            "stress_damping",
            self.stress_damping,
            0.0,
            1.0,
            (false, true),
        )?;
        c.range(
            "strain_damping",
            self.strain_damping,
            0.0,
            1.0,
            (false, true),
        )?;
        c.positive("max_vel", self.max_vel)?;
        c.at_least("stiffness_interval", self.stiffness_interval, 1)
    }
}

impl CompactionParams {
    pub fn check(&self, prefix: &str) -> Checked {
        let c = Checker::new(prefix);
        c.range("goal", self.goal, f64::NEG_INFINITY, 0.0, (true, true))
            .map_err(|e| ParamError {
                allowed: "a finite number < 0 (compression)".into(),
                ..e
            })?;
        c.range(
            "max_multiplier",
            self.max_multiplier,
            1.0,
            f64::INFINITY,
            (true, true),
        )?;
        c.range(
            "final_max_multiplier",
            self.final_max_multiplier,
            1.0,
            f64::INFINITY,
            (true, true),
        )?;
        c.at_least("interval", self.interval, 1)
    }
}

impl Equilibrium {
    pub fn check(&self, prefix: &str) -> Checked {
        let c = Checker::new(prefix);
        c.positive("unbalanced_tolerance", self.unbalanced_tolerance)?;
        if let Some(t) = self.stress_tolerance {
            c.positive("stress_tolerance", t)?;
        }
        c.at_least("check_interval", self.check_interval, 1)?;
        c.at_least("max_iterations", self.max_iterations, self.check_interval)?;
        c.positive("strain_tolerance", self.strain_tolerance)?;
        c.at_least("sample_interval", self.sample_interval, 1)?;
        c.non_negative("window_response_times", self.window_response_times)
    }
}

impl CouplingParams {
    pub fn check(&self, prefix: &str) -> Checked {
        let c = Checker::new(prefix);
        c.positive("confining_stress", self.confining_stress)?;
        self.sphere.check(&c.key("sphere"), true)?;
        self.wall.check(&c.key("wall"), false)?;
        self.dem.check(&c.key("dem"))?;
        c.positive("max_vel", self.max_vel)?;
        c.range(
            "stress_damping",
            self.stress_damping,
            0.0,
            1.0,
            (false, true),
        )?;
        self.stabilisation.check(&c.key("stabilisation"))?;
        self.start_equilibrium.check(&c.key("start_equilibrium"))?;
        self.step_equilibrium.check(&c.key("step_equilibrium"))
    }
}

impl GenerateParams {
    pub fn check(&self, prefix: &str) -> Checked {
        let c = Checker::new(prefix);
        c.at_least("n", self.n as u64, 4)?;
        if let PackingTarget::Porosity(t) = self.target {
            c.range("porosity", t, 0.0, 1.0, (true, true))?;
        }
        c.positive("porosity_tolerance", self.porosity_tolerance)?;
        c.positive("confining_stress", self.confining_stress)?;
        self.material.check(&c.key("material"), true)?;
        self.wall_material.check(&c.key("wall_material"), false)?;
        if let Some(f) = self.initial_friction_deg {
            c.angle_deg("initial_friction_deg", f)?;
        }
        c.angle_deg("final_friction_deg", self.final_friction_deg)?;
        c.range(
            "cloud_solid_fraction",
            self.cloud_solid_fraction,
            0.0,
            0.74,
            (true, false),
        )?;
        c.at_least("cloud_attempts", self.cloud_attempts as u64, 1)?;
        c.range(
            "friction_decay",
            self.friction_decay,
            0.0,
            1.0,
            (true, true),
        )?;
        c.angle_deg("min_friction_deg", self.min_friction_deg)?;
        c.at_least("refd_iterations", self.refd_iterations, 1)?;
        c.at_least("check_interval", self.check_interval, 1)?;
        c.positive("wide_psd_ratio", self.wide_psd_ratio)?;
        c.positive("wide_skin", self.wide_skin)?;
        self.dem.check(&c.key("dem"))?;
        self.control.check(&c.key("control"))?;
        self.compaction.check(&c.key("compaction"))?;
        self.compaction_equilibrium
            .check(&c.key("compaction_equilibrium"))?;
        self.final_equilibrium.check(&c.key("final_equilibrium"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_in_range() {
        CouplingParams::default().check("deformation").unwrap();
        GenerateParams::default().check("").unwrap();
    }

    #[test]
    fn errors_name_key_value_and_range() {
        let mut p = CouplingParams {
            confining_stress: -1e5,
            ..Default::default()
        };
        let e = p.check("deformation").unwrap_err();
        assert_eq!(e.key, "deformation.confining_stress");
        assert_eq!(
            e.to_string(),
            "`deformation.confining_stress` = -100000: must be a finite number > 0"
        );
        for bad in [0.0, f64::NAN, f64::INFINITY] {
            p.confining_stress = bad;
            assert!(p.check("deformation").is_err(), "{bad}");
        }
        let mut p = CouplingParams::default();
        p.dem.damping = 1.0;
        let e = p.check("deformation").unwrap_err();
        assert_eq!(e.key, "deformation.dem.damping");
        assert!(e.allowed.contains("[0, 1)"), "{e}");
        let mut p = CouplingParams::default();
        p.sphere.friction_angle = 95f64.to_radians();
        assert_eq!(
            p.check("deformation").unwrap_err().key,
            "deformation.sphere.friction_angle"
        );
        let mut p = CouplingParams::default();
        p.step_equilibrium.unbalanced_tolerance = 0.0;
        assert_eq!(
            p.check("deformation").unwrap_err().key,
            "deformation.step_equilibrium.unbalanced_tolerance"
        );
        let mut g = GenerateParams {
            initial_friction_deg: Some(f64::NAN),
            ..GenerateParams::default()
        };
        assert_eq!(g.check("").unwrap_err().key, "initial_friction_deg");
        g.initial_friction_deg = Some(95.0);
        assert!(g.check("").unwrap_err().allowed.contains("[0, 90)"));
    }
}
