//! `twophase run SCENE --set KEY=VALUE`: every scene key can be overridden, with the checks a
//! key in the file gets, and the errors name the `--set` argument.

use std::path::Path;
use toml::{Table, Value};
use twophase::coupling::CouplingParams;
use twophase::scene::{Override, Scene};

const MINIMAL: &str = "packing = \"p.txt\"\n[schedule]\nstart = 1e-5\nstep = 0.1\nend = 15.0\n";

/// Every leaf key of a TOML table, dotted, with its value.
fn leaves(prefix: &str, t: &Table, out: &mut Vec<(String, Value)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => leaves(&key, t, out),
            v => out.push((key, v.clone())),
        }
    }
}

fn lookup<'a>(t: &'a Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// A value of the same type that differs from `v` (where the type allows).
fn changed(v: &Value) -> Value {
    match v {
        Value::Float(x) if *x == 0.0 => Value::Float(0.5),
        Value::Float(x) => Value::Float(x * 0.5),
        Value::Integer(i) => Value::Integer(i + 1),
        Value::Boolean(b) => Value::Boolean(!b),
        Value::Array(a) if a.iter().all(|x| x.is_integer()) => {
            Value::Array(vec![Value::Integer(0), Value::Integer(3)])
        }
        other => other.clone(),
    }
}

fn scene_table(s: &Scene) -> Table {
    Table::try_from(s).unwrap()
}

#[test]
fn set_round_trips_every_scene_key() {
    // A scene with every section present: each of its leaves is a key a user can set.
    let text = format!(
        "{MINIMAL}[network]\nbody_radius = \"exact\"\nmsp_solver = \"converged\"\nwall_throats = \"msp-planes\"\nwall_volume_constants = \"exact\"\nsolid_volume = \"wall-planes\"\n\
         [drainage]\ntrapping_at = \"event\"\n[forces]\nmethod = \"exact\"\ncontact_lines = \"solid-lines\"\n\
         [output]\ndir = \"out\"\nsaved_steps = [1, 2]\nforce_steps = [0, 1]\n[deformation]\nconfining_stress = 1e5\n"
    );
    let full = Scene::from_toml(&text, Path::new("full.toml")).unwrap();
    let mut keys = Vec::new();
    leaves("", &scene_table(&full), &mut keys);
    assert!(keys.len() > 50, "{} keys", keys.len());
    let mut checked = 0;
    for (key, value) in keys {
        if key.starts_with("schedule.") {
            continue; // the schedule's forms are tested below
        }
        let new = changed(&value);
        let arg = format!("{key}={new}");
        let o: Override = arg.parse().unwrap_or_else(|e| panic!("{arg}: {e}"));
        let scene = match Scene::from_toml_with(MINIMAL, Path::new("s.toml"), &[o]) {
            Ok(s) => s,
            // A changed value may leave an allowed range: the error names the argument.
            Err(e) => {
                assert!(e.to_string().starts_with(&format!("--set {arg}:")), "{e}");
                continue;
            }
        };
        let got = scene_table(&scene);
        assert_eq!(lookup(&got, &key), Some(&new), "--set {arg}");
        assert_eq!(scene.overrides, vec![arg]);
        checked += 1;
    }
    assert!(checked > 50, "{checked} keys round-tripped");
}

#[test]
fn set_replaces_the_schedule_form() {
    let o = |s: &str| s.parse::<Override>().unwrap();
    let s = Scene::from_toml_with(MINIMAL, Path::new("s"), &[o("schedule.events=true")]).unwrap();
    assert_eq!(s.schedule.spec, twophase::drainage::ScheduleSpec::Events);
    let s = Scene::from_toml_with(MINIMAL, Path::new("s"), &[o("schedule.pc=[1.0, 2.0]")]).unwrap();
    assert_eq!(
        s.schedule.spec,
        twophase::drainage::ScheduleSpec::Pressures(vec![1.0, 2.0])
    );
    let s = Scene::from_toml_with(MINIMAL, Path::new("s"), &[o("schedule.step=0.03")]).unwrap();
    assert_eq!(
        s.schedule.spec,
        twophase::drainage::ScheduleSpec::Arange {
            start: 1e-5,
            step: 0.03,
            end: 15.0
        }
    );
}

#[test]
fn set_errors_name_the_argument() {
    let err = |arg: &str| {
        Scene::from_toml_with(MINIMAL, Path::new("s"), &[arg.parse().unwrap()])
            .unwrap_err()
            .to_string()
    };
    let e = err("schedule.stepp=1");
    assert!(
        e.starts_with("--set schedule.stepp=1:") && e.contains("unknown field `stepp`"),
        "{e}"
    );
    let e = err("deformation.dem.damping=abc");
    assert!(
        e.starts_with("--set deformation.dem.damping=abc:") && e.contains("expected f64"),
        "{e}"
    );
    let e = err("surface_tension=-1");
    assert!(e.starts_with("--set surface_tension=-1:"), "{e}");
    let e = err("network.msp_solver=fast");
    assert!(e.contains("unknown variant `fast`"), "{e}");
    let e = err("packing.x=1");
    assert!(e.contains("`packing` is a string"), "{e}");
    // A mistake in the file itself is still the file's, with its line.
    let e = Scene::from_toml_with(
        "packing = 1\n[schedule]\nevents = true\n",
        Path::new("bad.toml"),
        &["trapping=false".parse().unwrap()],
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("bad.toml:") && e.contains("line 1"), "{e}");
}

#[test]
fn partly_given_nested_tables_take_the_protocol_defaults() {
    // `[deformation.dem] damping = 0.2` alone: every other key keeps its default.
    let s = Scene::from_toml(
        &format!("{MINIMAL}[deformation.dem]\ndamping = 0.2\n[deformation.stabilisation]\ncheck_interval = 50\n"),
        Path::new("s"),
    )
    .unwrap();
    let d = s.deformation.unwrap();
    let defaults = CouplingParams::default();
    assert_eq!(d.dem.damping, 0.2);
    assert_eq!(d.dem.gravity, defaults.dem.gravity);
    assert_eq!(d.stabilisation.check_interval, 50);
    assert_eq!(
        d.stabilisation.unbalanced_tolerance,
        defaults.stabilisation.unbalanced_tolerance
    );
    assert_eq!(d.step_equilibrium, defaults.step_equilibrium);
    // and unknown keys in them are still errors
    let e = Scene::from_toml(
        &format!("{MINIMAL}[deformation.dem]\ndampingg = 0.2\n"),
        Path::new("s"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("dampingg"), "{e}");
}

#[test]
fn msp_tolerance_trades_root_accuracy_for_time() {
    use twophase::network::{build_network, ReservoirFaces};
    use twophase::packing::read_packing;
    use twophase::profile::Profile;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (p, _) = read_packing(&root.join("reference-data/loose30/packing.txt")).unwrap();
    for profile in [Profile::Yade, Profile::Exact] {
        let base = profile.options().network;
        let radii = |tol: Option<f64>| {
            let o = twophase::profile::NetworkOptions {
                msp_tolerance: tol,
                ..base
            };
            build_network(&p, None, &o, ReservoirFaces::default(), false)
                .unwrap()
                .throat_entry_radius
        };
        let own = radii(None);
        for tol in [1e-2, 1e-4] {
            let loose = radii(Some(tol));
            let worst = own
                .iter()
                .zip(&loose)
                .map(|(a, b)| ((a - b) / a).abs())
                .fold(0.0, f64::max);
            assert!(worst > 0.0, "{profile:?} {tol}: the tolerance is used");
            // a bracket of tol·r_max (yade) or tol·r (exact) around the root; r_max / r ≤ ~3 here
            assert!(worst <= 3.0 * tol, "{profile:?} {tol}: {worst}");
        }
    }
}
