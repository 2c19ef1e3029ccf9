//! Scene files: what to run, as TOML (serde), with defaults and validation.
//!
//! A scene names a packing, a fidelity profile, the fluids (surface tension), the two reservoir
//! faces, the pc schedule, the normalisation length, the drainage switches and the outputs.
//! Unknown keys are an error; every error names the scene file and the key.
//!
//! ```toml
//! packing = "../reference-data/n1000/packing.txt"   # relative to this file
//! profile = "yade"            # "yade", "exact" or "both"
//! surface_tension = 10.0      # γ, in the scene's pressure × length unit (default 0.0728)
//! trapping = true
//! body_criterion = true
//!
//! [reservoirs]                # default: W at ymin, NW at ymax (Yade's fixed choice)
//! wetting = "ymin"
//! non_wetting = "ymax"
//!
//! [normalisation]             # the length D̄ of pc_norm = pc·D̄/γ
//! length = "number-mean-diameter"   # or "yade-example" ((r_max + r_min)/2, a radius) or a number
//!
//! [schedule]                  # one of: pc = [...], start/step/end, events = true
//! start = 1e-5
//! step = 0.1
//! end = 15.0
//! length = "yade-example"     # the length of start/step/end (default: normalisation.length)
//!
//! [network]                   # single switches of the profile (src/profile.rs), e.g.
//! msp_solver = "converged"
//!
//! [drainage]                  # likewise: invasion = "stepped" or "event-resolved",
//!                             # trapping_at = "step-end", "level" or "event"
//!
//! [forces]                    # the fluid forces (of forces.csv, and on the skeleton)
//! gauge = "yade-example"      # or "wetting-zero"
//! contact_lines = "msp"       # exact method: "msp", "msp-normal-only", "solid-lines"
//!
//! [output]
//! dir = "../results/n1000"    # relative to this file; --out overrides it
//! network = true              # pores.csv, throats.csv
//! plots = true
//! events = true               # exact profile: events.csv, pore_events.csv
//! vtk = true                  # pores.vtk (ParaView)
//! large_outputs = false       # VTK (as pores.vtu) and figures above 10⁶ pores (~160k spheres)
//! force_steps = [0, 50, 149]  # forces.csv at these steps
//!
//! [deformation]               # a deformable skeleton: every key of coupling::CouplingParams,
//! confining_stress = 1e5      # e.g. the isotropic stabilisation stress (Pa)
//! rebuild_every = 0           # re-triangulate every k steps (0: one-way coupling)
//! ```

use crate::drainage::ScheduleSpec;
use crate::forces::Gauge;
use crate::packing::Packing;
use crate::profile::{
    BodyRadiusMethod, ContactLines, Coordinates, ForceMethod, Invasion, MspSolver, Profile,
    ProfileOptions, SolidVolumeMethod, TrappingAt, VoidVolumeMethod, WallThroatMethod,
    WallVolumeConstants,
};
use crate::walls::WALL_NAMES;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod overrides;
pub use overrides::Override;

/// Why a scene was rejected.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {}", crate::output::text::clip_lines(.message))]
    Toml { file: PathBuf, message: String },
    #[error("{file}: `{key}`: {message}")]
    Invalid {
        file: PathBuf,
        key: &'static str,
        message: String,
    },
    #[error("--set {}: {message}", crate::output::text::clip(.arg))]
    Override { arg: String, message: String },
    #[error("{file}: {error}")]
    Param {
        file: PathBuf,
        error: crate::check::ParamError,
    },
}

/// Which profiles a scene runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ProfileChoice {
    #[default]
    Yade,
    Exact,
    /// Both, each into its own subdirectory, with overlaid figures.
    Both,
}

impl ProfileChoice {
    pub fn profiles(self) -> Vec<Profile> {
        match self {
            ProfileChoice::Yade => vec![Profile::Yade],
            ProfileChoice::Exact => vec![Profile::Exact],
            ProfileChoice::Both => vec![Profile::Yade, Profile::Exact],
        }
    }
}

/// A length: one of the named means of the packing, or a value.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LengthSpec {
    Named(NamedLength),
    Value(f64),
}

/// What a length may be, for error messages.
pub const LENGTH_CHOICES: &str =
    "a number (a length > 0), \"number-mean-diameter\" or \"yade-example\"";

impl<'de> Deserialize<'de> for LengthSpec {
    /// A number, or one of the names; anything else is refused with the list of what is allowed
    /// (not serde's "did not match any variant of untagged enum").
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = LengthSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(LENGTH_CHOICES)
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<LengthSpec, E> {
                Ok(LengthSpec::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<LengthSpec, E> {
                Ok(LengthSpec::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<LengthSpec, E> {
                Ok(LengthSpec::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<LengthSpec, E> {
                match v {
                    "number-mean-diameter" => {
                        Ok(LengthSpec::Named(NamedLength::NumberMeanDiameter))
                    }
                    "yade-example" => Ok(LengthSpec::Named(NamedLength::YadeExample)),
                    _ => Err(E::custom(format!(
                        "unknown length {}: expected {LENGTH_CHOICES}",
                        crate::output::text::quote(v)
                    ))),
                }
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// The named lengths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NamedLength {
    /// Σ 2r_i / N, in file order.
    NumberMeanDiameter,
    /// Yade's example `meanDiameter` = (r_max + r_min)/2 — a radius despite its name.
    YadeExample,
}

impl Default for LengthSpec {
    fn default() -> Self {
        LengthSpec::Named(NamedLength::NumberMeanDiameter)
    }
}

impl LengthSpec {
    /// The value for `packing`, and a description for run.json.
    pub fn resolve(&self, packing: &Packing) -> (f64, String) {
        match self {
            LengthSpec::Value(v) => (*v, format!("{v} (given)")),
            LengthSpec::Named(NamedLength::NumberMeanDiameter) => {
                let d = packing.radii.iter().map(|r| 2.0 * r).sum::<f64>() / packing.len() as f64;
                (d, "number-mean diameter Σ2r/N".into())
            }
            LengthSpec::Named(NamedLength::YadeExample) => {
                let (lo, hi) = packing.radius_range();
                (
                    (hi + lo) / 2.0,
                    "Yade example's (r_max + r_min)/2 (a radius)".into(),
                )
            }
        }
    }
}

/// The reservoir faces by name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reservoirs {
    #[serde(default = "ymin")]
    pub wetting: String,
    #[serde(default = "ymax")]
    pub non_wetting: String,
}

fn ymin() -> String {
    "ymin".into()
}
fn ymax() -> String {
    "ymax".into()
}

impl Default for Reservoirs {
    fn default() -> Self {
        Reservoirs {
            wetting: ymin(),
            non_wetting: ymax(),
        }
    }
}

/// `[normalisation]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalisationSection {
    #[serde(default)]
    pub length: LengthSpec,
}

/// `[schedule]` as written in the file: exactly one of `pc`, `start/step/end`,
/// `events = true`. Read into a [`ScheduleSetting`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScheduleSection {
    /// Explicit capillary pressures (pressure units).
    #[serde(skip_serializing_if = "Option::is_none")]
    pc: Option<Vec<f64>>,
    /// numpy-arange start/step/end in normalised units.
    #[serde(skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    step: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    end: Option<f64>,
    /// The length normalising start/step/end (default: the scene's normalisation length).
    #[serde(skip_serializing_if = "Option::is_none")]
    length: Option<LengthSpec>,
    /// Every invasion event.
    #[serde(default)]
    events: bool,
}

/// The schedule of a scene: what the user asks for ([`ScheduleSpec`], the type drainage
/// resolves) and, for `start/step/end`, the length that normalises it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ScheduleSection", into = "ScheduleSection")]
pub struct ScheduleSetting {
    pub spec: ScheduleSpec,
    /// The length of `start/step/end` (`None`: the scene's normalisation length).
    pub length: Option<LengthSpec>,
}

impl ScheduleSetting {
    /// A checked schedule: a non-empty, non-decreasing list of finite pressures; finite
    /// start/step/end with step > 0 and end > start; `length` only with start/step/end.
    pub fn new(spec: ScheduleSpec, length: Option<LengthSpec>) -> Result<Self, String> {
        match &spec {
            ScheduleSpec::Pressures(pc) => {
                if pc.is_empty() {
                    return Err("`pc` is empty".into());
                }
                if let Some(x) = pc.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                    return Err(format!(
                        "`pc` has the value {x}: capillary pressures are finite numbers > 0"
                    ));
                }
                for (i, w) in pc.windows(2).enumerate() {
                    if w[1] < w[0] {
                        return Err(format!(
                            "`pc` must be non-decreasing: pc[{}] = {} after {}",
                            i + 1,
                            w[1],
                            w[0]
                        ));
                    }
                }
            }
            &ScheduleSpec::Arange { start, step, end } => {
                if !(start.is_finite()
                    && step.is_finite()
                    && end.is_finite()
                    && start > 0.0
                    && step > 0.0
                    && end > start)
                {
                    return Err(format!(
                        "start {start}, step {step}, end {end}: need finite values, start > 0 (a capillary pressure), step > 0, end > start"
                    ));
                }
                crate::drainage::arange_len(start, step, end).map_err(|why| {
                    format!("start {start}, step {step}, end {end} is not a usable range: {why}")
                })?;
            }
            ScheduleSpec::Events => {}
        }
        if let Some(l) = &length {
            if !matches!(spec, ScheduleSpec::Arange { .. }) {
                return Err("`length` applies to start/step/end only".into());
            }
            if let LengthSpec::Value(v) = l {
                if !(v.is_finite() && *v > 0.0) {
                    return Err(format!("length {v} must be a finite length > 0"));
                }
            }
        }
        Ok(ScheduleSetting { spec, length })
    }
}

impl TryFrom<ScheduleSection> for ScheduleSetting {
    type Error = String;

    fn try_from(s: ScheduleSection) -> Result<Self, String> {
        let arange = [s.start, s.step, s.end];
        let n_arange = arange.iter().filter(|x| x.is_some()).count();
        let forms = usize::from(s.pc.is_some()) + usize::from(n_arange > 0) + usize::from(s.events);
        if forms != 1 {
            return Err(
                "`schedule`: give exactly one of `pc = [...]`, `start`/`step`/`end`, `events = true`"
                    .into(),
            );
        }
        let spec = match (s.pc, arange) {
            (Some(pc), _) => ScheduleSpec::Pressures(pc),
            _ if s.events => ScheduleSpec::Events,
            (None, [Some(start), Some(step), Some(end)]) => {
                ScheduleSpec::Arange { start, step, end }
            }
            _ => return Err("`schedule`: `start`, `step` and `end` go together".into()),
        };
        ScheduleSetting::new(spec, s.length).map_err(|e| format!("`schedule`: {e}"))
    }
}

impl From<ScheduleSetting> for ScheduleSection {
    fn from(s: ScheduleSetting) -> Self {
        let mut out = ScheduleSection {
            length: s.length,
            ..Default::default()
        };
        match s.spec {
            ScheduleSpec::Pressures(pc) => out.pc = Some(pc),
            ScheduleSpec::Arange { start, step, end } => {
                (out.start, out.step, out.end) = (Some(start), Some(step), Some(end))
            }
            ScheduleSpec::Events => out.events = true,
        }
        out
    }
}

/// `[network]`: overrides of single switches of the profile.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkSection {
    pub body_radius: Option<BodyRadiusMethod>,
    pub msp_solver: Option<MspSolver>,
    /// Relative tolerance of the MS-P root (the solver's own when absent).
    pub msp_tolerance: Option<f64>,
    pub wall_throats: Option<WallThroatMethod>,
    pub wall_volume_constants: Option<WallVolumeConstants>,
    pub solid_volume: Option<SolidVolumeMethod>,
    /// `input` or `box-centred`.
    pub coordinates: Option<Coordinates>,
    /// `sectors` or `exact-union`.
    pub void_volume: Option<VoidVolumeMethod>,
}

/// `[drainage]`: overrides of the profile's drainage switches.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrainageSection {
    /// `stepped` or `event-resolved`.
    pub invasion: Option<Invasion>,
    /// `step-end`, `level` or `event`.
    pub trapping_at: Option<TrappingAt>,
    /// Relative tolerance of equal entry pressures for `level` trapping.
    pub tie_tolerance: Option<f64>,
}

/// `[forces]`: the fluid forces of `forces.csv` and of the skeleton's loading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcesSection {
    /// Override of the profile's method (`yade-pressure`, `exact`).
    pub method: Option<ForceMethod>,
    /// Override of the exact method's contact lines (`msp`, `msp-normal-only`,
    /// `solid-lines`).
    pub contact_lines: Option<ContactLines>,
    /// Where the pressure zero is (`yade-example`: P_w = −pc, P_n = 0, the default; or
    /// `wetting-zero`). It matters for walls only, and so for the stress-controlled top wall
    /// of a deformable skeleton.
    #[serde(default = "default_gauge")]
    pub gauge: Gauge,
}

impl Default for ForcesSection {
    fn default() -> Self {
        ForcesSection {
            method: None,
            contact_lines: None,
            gauge: default_gauge(),
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    pub dir: Option<PathBuf>,
    #[serde(default)]
    pub network: bool,
    #[serde(default = "yes")]
    pub wrc: bool,
    #[serde(default = "yes")]
    pub pore_states: bool,
    #[serde(default = "yes")]
    pub plots: bool,
    #[serde(default = "yes")]
    pub events: bool,
    /// `pores.vtk` for ParaView: the pores with their phase at the saved steps.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// The VTK file and the figures also for networks above
    /// [`crate::output::vtk::LARGE_NETWORK_PORES`] pores (about 160 000 spheres), the VTK file
    /// then as the binary `pores.vtu`; by default they are skipped there (run.json says so).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub large_outputs: bool,
    /// Steps whose phase distribution goes into the VTK file (default: every 10th and the
    /// last).
    pub saved_steps: Option<Vec<usize>>,
    /// Steps whose fluid forces go into `forces.csv` (default: none for a rigid skeleton, the
    /// protocol's list with deformation).
    pub force_steps: Option<Vec<usize>>,
}

fn default_gauge() -> Gauge {
    Gauge::YadeExample
}

fn yes() -> bool {
    true
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            dir: None,
            network: false,
            wrc: true,
            pore_states: true,
            plots: true,
            events: true,
            vtk: true,
            large_outputs: false,
            saved_steps: None,
            force_steps: None,
        }
    }
}

fn default_surface_tension() -> f64 {
    0.0728
}

/// A scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub packing: PathBuf,
    #[serde(default)]
    pub profile: ProfileChoice,
    #[serde(default = "default_surface_tension")]
    pub surface_tension: f64,
    #[serde(default = "yes")]
    pub trapping: bool,
    #[serde(default = "yes")]
    pub body_criterion: bool,
    #[serde(default)]
    pub reservoirs: Reservoirs,
    #[serde(default)]
    pub normalisation: NormalisationSection,
    pub schedule: ScheduleSetting,
    #[serde(default)]
    pub network: NetworkSection,
    #[serde(default)]
    pub drainage: DrainageSection,
    #[serde(default)]
    pub forces: ForcesSection,
    #[serde(default)]
    pub output: OutputSection,
    /// A deformable skeleton (docs/coupled-protocol.md); absent: rigid. A partly given table
    /// takes the protocol's values for the keys it leaves out.
    pub deformation: Option<crate::coupling::CouplingParams>,
    /// The `--set` arguments the scene was read with (recorded in run.json; not a file key).
    #[serde(skip)]
    pub overrides: Vec<String>,
}

impl Scene {
    /// A scene of `packing` over `schedule` with every other key at its default.
    pub fn new(packing: PathBuf, schedule: ScheduleSetting) -> Scene {
        Scene {
            packing,
            profile: ProfileChoice::default(),
            surface_tension: default_surface_tension(),
            trapping: true,
            body_criterion: true,
            reservoirs: Reservoirs::default(),
            normalisation: NormalisationSection::default(),
            schedule,
            network: NetworkSection::default(),
            drainage: DrainageSection::default(),
            forces: ForcesSection::default(),
            output: OutputSection::default(),
            deformation: None,
            overrides: Vec::new(),
        }
    }

    /// Reads and validates a scene file; relative paths become relative to its directory.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        Scene::from_file_with(path, &[])
    }

    /// Reads a scene file with `--set` overrides and validates the result. Relative paths of
    /// the file are relative to its directory; those of an override, to the working directory.
    pub fn from_file_with(path: &Path, overrides: &[Override]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let mut scene = Scene::from_toml_with(&text, path, overrides)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let overridden = |key: &str| overrides.iter().any(|o| o.key == key);
        if !overridden("packing") {
            scene.packing = base.join(&scene.packing);
        }
        if let (Some(dir), false) = (&scene.output.dir, overridden("output.dir")) {
            scene.output.dir = Some(base.join(dir));
        }
        Ok(scene)
    }

    /// Parses and validates scene text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Scene, SceneError> {
        Scene::from_toml_with(text, file, &[])
    }

    /// Parses scene text with `--set` overrides and validates the result.
    pub fn from_toml_with(
        text: &str,
        file: &Path,
        overrides: &[Override],
    ) -> Result<Scene, SceneError> {
        let doc = overrides::document(text, file, overrides)?;
        let mut scene = Scene::deserialize(toml::Value::Table(doc)).map_err(|e| {
            let message = e.to_string();
            let (what, path) = match message.trim_end().rsplit_once("\nin `") {
                Some((what, path)) => (what.to_string(), path.trim_end_matches('`').to_string()),
                None => (message.trim_end().to_string(), String::new()),
            };
            if let Some(o) = overrides::culprit(overrides, &path, &what) {
                return SceneError::Override {
                    arg: o.arg.clone(),
                    message: what,
                };
            }
            // The file's own mistake: the reader of the text names its line (when it stops at
            // the same mistake: it does not fill partly given tables).
            let message = match toml::from_str::<Scene>(text) {
                Err(e) if e.to_string().contains(&what) => e.to_string().trim_end().to_string(),
                _ if path.is_empty() => what,
                _ => format!("`{path}`: {what}"),
            };
            SceneError::Toml {
                file: file.to_path_buf(),
                message,
            }
        })?;
        scene.overrides = overrides.iter().map(|o| o.arg.clone()).collect();
        scene.validate(file).map_err(|e| match &e {
            SceneError::Invalid { key, message, .. } => {
                match overrides::culprit(overrides, key, message) {
                    Some(o) => SceneError::Override {
                        arg: o.arg.clone(),
                        message: format!("`{key}`: {message}"),
                    },
                    None => e,
                }
            }
            SceneError::Param { error, .. } => {
                match overrides::culprit(overrides, &error.key, &error.to_string()) {
                    Some(o) => SceneError::Override {
                        arg: o.arg.clone(),
                        message: error.to_string(),
                    },
                    None => e,
                }
            }
            _ => e,
        })?;
        Ok(scene)
    }

    /// Checks what serde cannot: values in range, faces that exist, a schedule a deformable
    /// skeleton can follow. A scene built in code (the CLI's) passes through here too.
    pub fn validate(&self, file: &Path) -> Result<(), SceneError> {
        let invalid = |key, message: String| SceneError::Invalid {
            file: file.to_path_buf(),
            key,
            message,
        };
        if !(self.surface_tension.is_finite() && self.surface_tension > 0.0) {
            return Err(invalid(
                "surface_tension",
                format!("{} must be a finite number > 0", self.surface_tension),
            ));
        }
        let w = face_index(&self.reservoirs.wetting)
            .ok_or_else(|| invalid("reservoirs.wetting", bad_face(&self.reservoirs.wetting)))?;
        let nw = face_index(&self.reservoirs.non_wetting).ok_or_else(|| {
            invalid(
                "reservoirs.non_wetting",
                bad_face(&self.reservoirs.non_wetting),
            )
        })?;
        if w / 2 != nw / 2 || w == nw {
            return Err(invalid(
                "reservoirs",
                format!(
                    "{} and {} are not two opposite faces of the box",
                    self.reservoirs.wetting, self.reservoirs.non_wetting
                ),
            ));
        }
        if let LengthSpec::Value(v) = self.normalisation.length {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(
                    "normalisation.length",
                    format!("{v} must be a finite length > 0"),
                ));
            }
        }
        ScheduleSetting::new(self.schedule.spec.clone(), self.schedule.length.clone())
            .map_err(|e| invalid("schedule", e))?;
        if let Some(t) = self.network.msp_tolerance {
            if !(t.is_finite() && t > 0.0 && t < 1.0) {
                return Err(invalid(
                    "network.msp_tolerance",
                    format!("{t} must be a number in (0, 1)"),
                ));
            }
        }
        if let Some(t) = self.drainage.tie_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(invalid(
                    "drainage.tie_tolerance",
                    format!("{t} must be a finite number ≥ 0"),
                ));
            }
        }
        if let Some(d) = &self.deformation {
            d.check("deformation").map_err(|error| SceneError::Param {
                file: file.to_path_buf(),
                error,
            })?;
        }
        if self.deformation.is_some() && self.schedule.spec == ScheduleSpec::Events {
            return Err(invalid(
                "deformation",
                "a deformable skeleton needs a pc schedule (a list or start/step/end), not events"
                    .into(),
            ));
        }
        Ok(())
    }

    /// The switches of `profile` with this scene's overrides.
    pub fn options(&self, profile: Profile) -> ProfileOptions {
        let mut o = profile.options();
        let n = &self.network;
        let net = &mut o.network;
        net.body_radius = n.body_radius.unwrap_or(net.body_radius);
        net.msp_solver = n.msp_solver.unwrap_or(net.msp_solver);
        net.msp_tolerance = n.msp_tolerance.or(net.msp_tolerance);
        net.wall_throats = n.wall_throats.unwrap_or(net.wall_throats);
        net.wall_volume_constants = n.wall_volume_constants.unwrap_or(net.wall_volume_constants);
        net.solid_volume = n.solid_volume.unwrap_or(net.solid_volume);
        net.coordinates = n.coordinates.unwrap_or(net.coordinates);
        net.void_volume = n.void_volume.unwrap_or(net.void_volume);
        let d = &mut o.drainage;
        d.invasion = self.drainage.invasion.unwrap_or(d.invasion);
        d.trapping_at = self.drainage.trapping_at.unwrap_or(d.trapping_at);
        d.tie_tolerance = self.drainage.tie_tolerance.unwrap_or(d.tie_tolerance);
        let f = &mut o.forces;
        f.method = self.forces.method.unwrap_or(f.method);
        f.contact_lines = self.forces.contact_lines.unwrap_or(f.contact_lines);
        if let Some(d) = &self.deformation {
            let e = &mut o.deformation;
            e.step_equilibrium = d.step_equilibrium.mode.unwrap_or(e.step_equilibrium);
            e.stabilisation = d.stabilisation.mode.unwrap_or(e.stabilisation);
        }
        o
    }

    /// The length of the schedule's start/step/end.
    pub fn schedule_length(&self) -> &LengthSpec {
        self.schedule
            .length
            .as_ref()
            .unwrap_or(&self.normalisation.length)
    }

    /// Wall indices of the reservoir faces (validated at load).
    pub fn reservoir_faces(&self) -> crate::network::ReservoirFaces {
        crate::network::ReservoirFaces {
            wetting: face_index(&self.reservoirs.wetting).expect("validated"),
            non_wetting: face_index(&self.reservoirs.non_wetting).expect("validated"),
        }
    }
}

fn face_index(name: &str) -> Option<usize> {
    WALL_NAMES.iter().position(|&n| n == name)
}

fn bad_face(name: &str) -> String {
    format!(
        "{name:?} is not a face; use one of {}",
        WALL_NAMES.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        Scene::from_toml(text, Path::new("s.toml"))
    }

    const MINIMAL: &str = "packing = \"p.txt\"\n[schedule]\nevents = true\n";

    #[test]
    fn defaults() {
        let s = parse(MINIMAL).unwrap();
        assert_eq!(s.profile, ProfileChoice::Yade);
        assert_eq!(s.surface_tension, 0.0728);
        assert!(s.trapping && s.body_criterion);
        assert_eq!(s.reservoir_faces(), Default::default());
        assert_eq!(s.normalisation.length, LengthSpec::default());
        assert_eq!(s.schedule.spec, ScheduleSpec::Events);
        assert_eq!(s.options(Profile::Yade), Profile::Yade.options());
    }

    #[test]
    fn arange_with_its_own_length() {
        let s = parse(
            "packing = \"p\"\nsurface_tension = 10\n[schedule]\nstart = 1e-5\nstep = 0.1\nend = 15\nlength = \"yade-example\"\n",
        )
        .unwrap();
        assert_eq!(
            s.schedule.spec,
            ScheduleSpec::Arange {
                start: 1e-5,
                step: 0.1,
                end: 15.0
            }
        );
        assert_eq!(
            s.schedule_length(),
            &LengthSpec::Named(NamedLength::YadeExample)
        );
        // and back: the scene serialises to what it was read from
        let back: Scene = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn unknown_keys_are_errors() {
        let e = parse(&format!("{MINIMAL}colour = 3\n")).unwrap_err();
        assert!(e.to_string().contains("colour"), "{e}");
        let e = parse("packing = \"p\"\n[schedule]\nevents = true\nstepp = 1\n").unwrap_err();
        assert!(e.to_string().contains("stepp"), "{e}");
        let e = parse(&format!("{MINIMAL}[output]\nplot = true\n")).unwrap_err();
        assert!(e.to_string().contains("plot"), "{e}");
    }

    #[test]
    fn invalid_values_name_their_key() {
        let e = parse(&format!("{MINIMAL}surface_tension = -1\n")).unwrap_err();
        assert!(e.to_string().contains("`surface_tension`"), "{e}");
        let e = parse(&format!("{MINIMAL}[reservoirs]\nwetting = \"xmin\"\n")).unwrap_err();
        assert!(e.to_string().contains("not two opposite faces"), "{e}");
        let e = parse(&format!("{MINIMAL}[reservoirs]\nwetting = \"top\"\n")).unwrap_err();
        assert!(e.to_string().contains("`reservoirs.wetting`"), "{e}");
        let e = parse("packing = \"p\"\n[schedule]\nevents = true\npc = [1.0]\n").unwrap_err();
        assert!(e.to_string().contains("exactly one"), "{e}");
        let e = parse("packing = \"p\"\n[schedule]\npc = [2.0, 1.0]\n").unwrap_err();
        assert!(e.to_string().contains("non-decreasing"), "{e}");
        let e = parse("packing = \"p\"\n[schedule]\nstart = 1\nstep = 0.1\n").unwrap_err();
        assert!(e.to_string().contains("go together"), "{e}");
        let e = parse(&format!("{MINIMAL}[normalisation]\nlength = 0\n")).unwrap_err();
        assert!(e.to_string().contains("`normalisation.length`"), "{e}");
        let e = parse("packing = \"p\"\n").unwrap_err();
        assert!(e.to_string().contains("schedule"), "{e}");
    }

    #[test]
    fn network_overrides() {
        let s = parse(&format!(
            "{MINIMAL}[network]\nbody_radius = \"exact\"\n[drainage]\ntrapping_at = \"event\"\n[forces]\ncontact_lines = \"solid-lines\"\n"
        ))
        .unwrap();
        let o = s.options(Profile::Yade);
        assert_eq!(o.network.body_radius, BodyRadiusMethod::Exact);
        assert_eq!(o.network.msp_solver, MspSolver::YadeBisection);
        // solid volumes are their own switch: they do not follow the body radius
        assert_eq!(o.network.solid_volume, SolidVolumeMethod::YadeFarCentres);
        assert_eq!(o.drainage.trapping_at, TrappingAt::Event);
        assert_eq!(
            Profile::Exact.options().drainage.trapping_at,
            TrappingAt::Level
        );
        assert_eq!(o.forces.method, ForceMethod::YadePressure);
        assert_eq!(o.forces.contact_lines, ContactLines::SolidLines);
    }
}
