//! What a study runs: the varied keys and their values, the reference setting, and one
//! ordinary `twophase run SCENE --set … --out DIR/runs/NAME` per setting, recorded in
//! `DIR/study.json` so that the runs can be executed anywhere and collected later.

use super::StudyError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A varied key with its values, in the order given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Knob {
    pub key: String,
    pub values: Vec<String>,
}

/// Which value of a knob is the tightest (the default reference).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Tight {
    Smallest,
    Largest,
    /// Named values from tightest to loosest.
    Order(&'static [&'static str]),
    /// The first value given (seeds: any one stands for the others).
    First,
}

/// The knobs whose tightest value is known. Others take the scene's own value as reference
/// unless `--reference` names one.
const TIGHT: &[(&str, Tight)] = &[
    ("schedule.step", Tight::Smallest),
    ("network.msp_tolerance", Tight::Smallest),
    (
        "network.msp_solver",
        Tight::Order(&["converged", "yade-bisection"]),
    ),
    (
        "network.body_radius",
        Tight::Order(&["exact", "in-cell", "yade-scan"]),
    ),
    (
        "drainage.invasion",
        Tight::Order(&["event-resolved", "stepped"]),
    ),
    (
        "drainage.trapping_at",
        Tight::Order(&["level", "event", "step-end"]),
    ),
    ("drainage.tie_tolerance", Tight::Smallest),
    (
        "deformation.step_equilibrium.check_interval",
        Tight::Largest,
    ),
    (
        "deformation.step_equilibrium.unbalanced_tolerance",
        Tight::Smallest,
    ),
    (
        "deformation.step_equilibrium.strain_tolerance",
        Tight::Smallest,
    ),
    (
        "deformation.stabilisation.unbalanced_tolerance",
        Tight::Smallest,
    ),
    ("deformation.dem.timestep_safety", Tight::Smallest),
    ("pack.n", Tight::Largest),
    ("pack.seed", Tight::First),
];

/// The tightest of `values` for `key`, if known.
fn tightest(key: &str, values: &[String]) -> Option<String> {
    let (_, tight) = TIGHT.iter().find(|(k, _)| *k == key)?;
    let num = |v: &String| v.parse::<f64>().ok();
    match tight {
        Tight::Smallest | Tight::Largest => {
            let mut nums: Vec<(f64, &String)> =
                values.iter().filter_map(|v| Some((num(v)?, v))).collect();
            nums.sort_by(|a, b| a.0.total_cmp(&b.0));
            let pick = if *tight == Tight::Smallest {
                nums.first()
            } else {
                nums.last()
            };
            pick.map(|p| p.1.clone())
        }
        Tight::Order(order) => order
            .iter()
            .find(|o| values.iter().any(|v| v == *o))
            .map(|s| s.to_string()),
        Tight::First => values.first().cloned(),
    }
}

/// One run of the study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Directory name under `runs/`.
    pub name: String,
    /// The varied key (`reference` for the reference run; the joined keys of a grid run).
    pub knob: String,
    /// The value(s), as given.
    pub value: String,
    /// Its `--set` arguments (beyond the study's common ones).
    pub sets: Vec<String>,
    pub reference: bool,
    /// A packing to generate first (`pack.*` knobs): the `twophase pack` arguments.
    pub pack: Option<Vec<String>>,
    /// The run whose directory this one shares: its setting is the same once the values the
    /// scene already has are left out (e.g. the scene's own pc step in a study of steps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub same_as: Option<String>,
}

/// The whole study, as written to `study.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyPlan {
    pub scene: PathBuf,
    /// `--set` arguments every run gets (the user's, then the study's output switches).
    pub common: Vec<String>,
    pub knobs: Vec<Knob>,
    pub grid: bool,
    /// The reference setting, key by key.
    pub reference: Vec<(String, String)>,
    pub runs: Vec<RunSpec>,
}

/// Output switches of every study run: no figures or VTK (they cost time and no metric reads
/// them), the network tables (the network metrics do).
const STUDY_OUTPUTS: [&str; 4] = [
    "output.plots=false",
    "output.vtk=false",
    "output.network=true",
    "output.events=false",
];

/// Splits `V1,V2,…` at commas outside brackets and quotes.
pub fn split_values(text: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, false);
    for ch in text.chars() {
        match ch {
            '"' => quote = !quote,
            '[' if !quote => depth += 1,
            ']' if !quote => depth -= 1,
            ',' if !quote && depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    if !cur.trim().is_empty() {
        out.push(cur.trim().to_string());
    }
    out
}

/// Parses `--vary KEY=V1,V2,…`.
pub fn parse_knob(arg: &str) -> Result<Knob, StudyError> {
    let bad = |why: &str| StudyError::Arg {
        arg: format!("--vary {arg}"),
        why: why.to_string(),
    };
    let (key, values) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=V1,V2,..."))?;
    let values = split_values(values);
    if values.is_empty() || values.iter().any(|v| v.is_empty()) {
        return Err(bad("give at least one value, none empty"));
    }
    let mut seen = std::collections::HashSet::new();
    if let Some(v) = values.iter().find(|v| !seen.insert(*v)) {
        return Err(bad(&format!("the value {v} is given twice")));
    }
    Ok(Knob {
        key: key.trim().to_string(),
        values,
    })
}

/// A directory name for a setting.
fn dir_name(parts: &[(String, String)]) -> String {
    let clean = |s: &str| {
        s.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "._-+=".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect::<String>()
    };
    parts
        .iter()
        .map(|(k, v)| format!("{}={}", clean(k), clean(v)))
        .collect::<Vec<_>>()
        .join(",")
}

/// The `--set` arguments and packing of one setting; `pack.*` keys become a packing to
/// generate under `packings/`.
fn setting(parts: &[(String, String)]) -> (Vec<String>, Option<Vec<String>>) {
    let mut sets = Vec::new();
    let mut pack: Vec<(String, String)> = Vec::new();
    for (k, v) in parts {
        match k.strip_prefix("pack.") {
            Some(flag) => pack.push((flag.to_string(), v.clone())),
            None => sets.push(format!("{k}={v}")),
        }
    }
    let pack = (!pack.is_empty()).then(|| {
        pack.sort();
        let mut args = Vec::new();
        for (flag, v) in &pack {
            args.push(format!("--{}", flag.replace('_', "-")));
            args.push(v.clone());
        }
        args
    });
    (sets, pack)
}

impl StudyPlan {
    /// The runs of a study of `scene`: each knob's values one at a time from the scene's own
    /// setting (`grid`: every combination; `pack.*` knobs always combine with each other),
    /// plus the reference setting (`reference`, else each knob at its tightest value where
    /// that is known, else the scene's own), run once unless a varied run already is it.
    ///
    /// `scene_values` is the scene as a table (defaults filled in, the common overrides
    /// applied): a value it already has is no change, so runs that differ only by such values
    /// share one directory.
    pub fn new(
        scene: &Path,
        user_sets: &[String],
        knobs: Vec<Knob>,
        grid: bool,
        reference: &[(String, String)],
        scene_values: &toml::Table,
    ) -> Result<StudyPlan, StudyError> {
        if knobs.is_empty() {
            return Err(StudyError::Arg {
                arg: "--vary".into(),
                why: "give at least one --vary KEY=V1,V2,...".into(),
            });
        }
        let mut keys = std::collections::HashSet::new();
        for k in &knobs {
            if !keys.insert(k.key.as_str()) {
                return Err(StudyError::Arg {
                    arg: format!("--vary {}", k.key),
                    why: "the key is varied twice".into(),
                });
            }
        }
        for (k, _) in reference {
            if !keys.contains(k.as_str()) && k.starts_with("pack.") {
                return Err(StudyError::Arg {
                    arg: format!("--reference {k}"),
                    why: "a packing of the reference must be a varied key".into(),
                });
            }
        }
        // The reference: given, else tightest, else absent (the scene's own value); keys the
        // study does not vary may be set too (a tight reference: `check_interval=4000` for a
        // study of the equilibrium criterion). Every run, the reference included, is checked
        // as a scene before anything runs.
        let given_reference = reference;
        let mut reference: Vec<(String, String)> = knobs
            .iter()
            .filter_map(|k| {
                let given = given_reference
                    .iter()
                    .find(|(r, _)| *r == k.key)
                    .map(|r| r.1.clone());
                given
                    .or_else(|| tightest(&k.key, &k.values))
                    .map(|v| (k.key.clone(), v))
            })
            .collect();
        let extra = given_reference
            .iter()
            .filter(|(k, _)| !keys.contains(k.as_str()))
            .cloned();
        reference.extend(extra);

        // The settings: each a list of (key, value) away from the scene.
        let (packs, others): (Vec<&Knob>, Vec<&Knob>) =
            knobs.iter().partition(|k| k.key.starts_with("pack."));
        let product = |ks: &[&Knob]| -> Vec<Vec<(String, String)>> {
            let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
            for k in ks {
                out = out
                    .into_iter()
                    .flat_map(|base| {
                        k.values.iter().map(move |v| {
                            let mut b = base.clone();
                            b.push((k.key.clone(), v.clone()));
                            b
                        })
                    })
                    .collect();
            }
            out
        };
        let mut settings: Vec<Vec<(String, String)>> = Vec::new();
        if grid {
            let all: Vec<&Knob> = knobs.iter().collect();
            settings = product(&all);
        } else {
            if !packs.is_empty() {
                settings.extend(product(&packs));
            }
            for k in &others {
                for v in &k.values {
                    settings.push(vec![(k.key.clone(), v.clone())]);
                }
            }
        }
        // A run that is the reference setting: every key of the reference at its value, and
        // no other key.
        // A setting's change from the scene: its entries that the scene does not already have.
        let change = |s: &[(String, String)]| -> Vec<(String, String)> {
            let mut c: Vec<(String, String)> = s
                .iter()
                .filter(|(k, v)| !same_value(lookup(scene_values, k), v))
                .cloned()
                .collect();
            c.sort();
            c
        };
        let reference_change = change(&reference);
        let mut runs: Vec<RunSpec> = Vec::new();
        let mut changes: Vec<Vec<(String, String)>> = Vec::new();
        for s in &settings {
            let (sets, pack) = setting(s);
            let c = change(s);
            let same_as = changes
                .iter()
                .position(|o| *o == c)
                .map(|i| runs[i].name.clone());
            runs.push(RunSpec {
                name: dir_name(s),
                knob: s.iter().map(|p| p.0.clone()).collect::<Vec<_>>().join("+"),
                value: s.iter().map(|p| p.1.clone()).collect::<Vec<_>>().join("+"),
                sets,
                reference: c == reference_change,
                pack,
                same_as,
            });
            changes.push(c);
        }
        // one reference row: the first run that is it
        let mut seen = false;
        for r in &mut runs {
            if r.reference {
                r.reference = !seen;
                seen = true;
            }
        }
        if !runs.iter().any(|r| r.reference) {
            let (sets, pack) = setting(&reference);
            runs.push(RunSpec {
                name: "reference".into(),
                knob: "reference".into(),
                value: reference
                    .iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(" "),
                sets,
                reference: true,
                pack,
                same_as: None,
            });
        }
        let mut common: Vec<String> = user_sets.to_vec();
        common.extend(STUDY_OUTPUTS.iter().map(|s| s.to_string()));
        Ok(StudyPlan {
            scene: std::path::absolute(scene).map_err(|e| StudyError::Io {
                path: scene.to_path_buf(),
                source: e,
            })?,
            common,
            knobs,
            grid,
            reference,
            runs,
        })
    }

    /// The results directory of `run` (that of the run it shares one with).
    pub fn run_dir(dir: &Path, run: &RunSpec) -> PathBuf {
        dir.join("runs")
            .join(run.same_as.as_deref().unwrap_or(&run.name))
    }

    /// The packing file a `pack.*` run generates.
    pub fn pack_file(dir: &Path, run: &RunSpec) -> Option<PathBuf> {
        let args = run.pack.as_ref()?;
        let name = args
            .chunks(2)
            .map(|c| format!("{}{}", c[0].trim_start_matches("--"), c[1]))
            .collect::<Vec<_>>()
            .join("-");
        Some(dir.join("packings").join(name).join("packing.txt"))
    }

    /// The command lines of `run`: the packing first when it needs one, then the scene.
    pub fn commands(&self, dir: &Path, run: &RunSpec, exe: &str) -> Vec<Vec<String>> {
        let mut out = Vec::new();
        let mut sets: Vec<String> = self.common.clone();
        sets.extend(run.sets.iter().cloned());
        if let (Some(args), Some(file)) = (&run.pack, Self::pack_file(dir, run)) {
            let mut c = vec![exe.to_string(), "pack".into()];
            c.extend(args.iter().cloned());
            c.push("--out".into());
            c.push(file.display().to_string());
            out.push(c);
            sets.push(format!(
                "packing={}",
                quote_toml(&file.display().to_string())
            ));
        }
        let mut c = vec![
            exe.to_string(),
            "run".into(),
            self.scene.display().to_string(),
        ];
        for s in sets {
            c.push("--set".into());
            c.push(s);
        }
        c.push("--out".into());
        c.push(Self::run_dir(dir, run).display().to_string());
        out.push(c);
        out
    }
}

/// The value at dotted `key` of `table`.
fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// Does `text` (a `--set` value) say the same as `value`? Numbers compare as numbers.
fn same_value(value: Option<&toml::Value>, text: &str) -> bool {
    let Some(value) = value else {
        return false;
    };
    let given = match format!("v={text}").parse::<crate::scene::Override>() {
        Ok(o) => o.value,
        Err(_) => return false,
    };
    let num = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    };
    match (num(value), num(&given)) {
        (Some(a), Some(b)) => a == b,
        _ => *value == given,
    }
}

/// A TOML basic string.
fn quote_toml(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// A command line as one shell line (single-quoted words).
pub fn shell_line(words: &[String]) -> String {
    words
        .iter()
        .map(|w| {
            if w.chars()
                .all(|c| c.is_ascii_alphanumeric() || "/._-+=,:".contains(c))
            {
                w.clone()
            } else {
                format!("'{}'", w.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knob(s: &str) -> Knob {
        parse_knob(s).unwrap()
    }

    #[test]
    fn values_split_outside_brackets() {
        assert_eq!(split_values("1,2, 3"), ["1", "2", "3"]);
        assert_eq!(split_values("[0,50],[1]"), ["[0,50]", "[1]"]);
        assert_eq!(split_values("\"a,b\",c"), ["\"a,b\"", "c"]);
        assert!(parse_knob("schedule.step").is_err());
        assert!(parse_knob("schedule.step=1,1").is_err());
        assert!(parse_knob("schedule.step=").is_err());
    }

    #[test]
    fn one_knob_at_a_time_with_the_tightest_as_reference() {
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![
                knob("schedule.step=0.1,0.01"),
                knob("deformation.step_equilibrium.check_interval=1000,100"),
            ],
            false,
            &[],
            &toml::Table::new(),
        )
        .unwrap();
        let names: Vec<&str> = p.runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "schedule.step=0.1",
                "schedule.step=0.01",
                "deformation.step_equilibrium.check_interval=1000",
                "deformation.step_equilibrium.check_interval=100",
                "reference"
            ]
        );
        let r = p.runs.last().unwrap();
        assert!(r.reference);
        assert_eq!(
            r.sets,
            [
                "schedule.step=0.01",
                "deformation.step_equilibrium.check_interval=1000"
            ]
        );
        // one knob: its tightest value is one of the runs, not a separate one
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![knob("schedule.step=0.1,0.01,0.03")],
            false,
            &[],
            &toml::Table::new(),
        )
        .unwrap();
        assert_eq!(p.runs.len(), 3);
        assert!(p.runs[1].reference && !p.runs[0].reference);
        // a named reference; a key the study does not vary joins the reference setting (a
        // run of its own), but a packing must be varied
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![knob("deformation.dem.damping=0.2,0.4")],
            false,
            &[("deformation.dem.damping".into(), "0.4".into())],
            &toml::Table::new(),
        )
        .unwrap();
        assert!(p.runs[1].reference);
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![knob("schedule.step=0.1,0.01")],
            false,
            &[("trapping".into(), "false".into())],
            &toml::Table::new(),
        )
        .unwrap();
        assert_eq!(p.runs.len(), 3);
        let r = p.runs.last().unwrap();
        assert!(r.reference && !p.runs[1].reference);
        assert_eq!(r.sets, ["schedule.step=0.01", "trapping=false"]);
        assert!(StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![knob("schedule.step=0.1")],
            false,
            &[("pack.n".into(), "100".into())],
            &toml::Table::new(),
        )
        .is_err());
    }

    #[test]
    fn pack_knobs_combine_and_make_packings() {
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![knob("pack.n=100,200"), knob("pack.seed=1,2")],
            false,
            &[],
            &toml::Table::new(),
        )
        .unwrap();
        assert_eq!(
            p.runs.len(),
            4,
            "4 packings, the reference n=200 seed 1 among them"
        );
        assert!(p.runs[2].reference, "{:?}", p.runs[2]);
        let r = &p.runs[0];
        assert_eq!(r.pack.as_deref().unwrap(), ["--n", "100", "--seed", "1"]);
        let cmds = p.commands(Path::new("/d"), r, "twophase");
        assert_eq!(cmds.len(), 2);
        assert_eq!(cmds[0][1], "pack");
        assert!(cmds[1]
            .iter()
            .any(|w| w.starts_with("packing=\"/d/packings/")));
        // the grid
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![knob("schedule.step=0.1,0.2"), knob("trapping=true,false")],
            true,
            &[("trapping".into(), "true".into())],
            &toml::Table::new(),
        )
        .unwrap();
        assert_eq!(
            p.runs.len(),
            4,
            "the reference (0.1, true) is one of the grid"
        );
        assert!(p.runs[0].reference);
    }

    #[test]
    fn shell_lines_quote_what_needs_it() {
        let w: Vec<String> = ["twophase", "run", "a b.toml", "--set", "packing=\"x\""]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            shell_line(&w),
            "twophase run 'a b.toml' --set 'packing=\"x\"'"
        );
    }

    #[test]
    fn values_the_scene_has_are_no_change() {
        let scene: toml::Table = toml::from_str(
            "[schedule]\nstep = 0.1\n[deformation.step_equilibrium]\ncheck_interval = 1000\n",
        )
        .unwrap();
        let p = StudyPlan::new(
            Path::new("s.toml"),
            &[],
            vec![
                knob("schedule.step=0.1,0.05"),
                knob("deformation.step_equilibrium.check_interval=1000,100"),
            ],
            false,
            &[],
            &scene,
        )
        .unwrap();
        // the scene itself once; the reference (0.05, 1000) is the step=0.05 run
        assert_eq!(p.runs.len(), 4, "{:?}", p.runs);
        assert_eq!(p.runs[2].same_as.as_deref(), Some("schedule.step=0.1"));
        assert!(p.runs[1].reference);
        assert!(p.runs.iter().filter(|r| r.reference).count() == 1);
        assert_eq!(
            StudyPlan::run_dir(Path::new("/d"), &p.runs[2]),
            Path::new("/d/runs/schedule.step=0.1")
        );
    }
}
