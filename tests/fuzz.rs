//! Fuzzing the three input parsers with proptest: the packing reader (bytes → spheres), the
//! scene reader (TOML → a checked scene) and the generic-network CSV reader (two tables → a
//! drainage network). Each is fed arbitrary bytes and input built from the format's own pieces
//! (numbers of every kind, comment and blank lines, byte-order marks, non-UTF-8 bytes, the
//! known keys and column names with random values), and must return `Ok` or an error whose
//! message names its file — never panic.
//!
//! `cargo test --release --test fuzz` runs a smoke pass (FUZZ_CASES, default 2000 cases per
//! generator, a few seconds); `make fuzz` runs 1e6 cases per parser.

#[path = "common/proptest_seed.rs"]
mod proptest_seed;

use proptest::prelude::*;
use std::path::Path;
use twophase::drainage::generic::parse_generic;
use twophase::packing::{packing_text, parse_packing};
use twophase::scene::Scene;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        ..proptest_seed::fixed_seed(cases())
    }
}

/// Number-like tokens: ordinary, huge, tiny, signed, special, malformed.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")),
        (-10.0f64..10.0).prop_map(|x| format!("{x}")),
        (0u32..400, any::<bool>())
            .prop_map(|(e, neg)| format!("{}1e{e}", if neg { "-" } else { "" })),
        (0u32..400).prop_map(|e| format!("1e-{e}")),
        prop::sample::select(vec![
            "nan", "NaN", "inf", "-inf", "infinity", "-0", "0", "1e", "1.2.3", "+", "-", "0x10",
            "1_000", "٣", "1e308", "1e309", "-1e308", "5e-324", "",
        ])
        .prop_map(String::from),
        "[0-9eE+.-]{1,30}",
    ]
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => number(),
        1 => "[a-z#]{1,8}",
        1 => prop::sample::select(vec!["\u{feff}", "\u{fffd}", "é", "\t", "  "]).prop_map(String::from),
    ]
}

/// A packing file's bytes: mostly lines of 3–5 tokens, comments, blanks, BOMs and stray bytes.
fn packing_bytes() -> impl Strategy<Value = Vec<u8>> {
    let line = prop_oneof![
        6 => prop::collection::vec(token(), 3..=5).prop_map(|t| t.join(" ").into_bytes()),
        1 => "# [ -~]{0,20}".prop_map(String::into_bytes),
        1 => prop::collection::vec(any::<u8>(), 0..12).prop_map(|b| {
            let mut l = b"# ".to_vec();
            l.extend(b);
            l
        }),
        1 => Just(Vec::new()),
        1 => prop::collection::vec(any::<u8>(), 0..16),
    ];
    (
        any::<bool>(),
        prop::collection::vec(line, 0..40),
        prop::sample::select(vec!["\n", "\r\n", "\r"]),
    )
        .prop_map(|(bom, lines, eol)| {
            let mut out = if bom {
                b"\xef\xbb\xbf".to_vec()
            } else {
                Vec::new()
            };
            for l in lines {
                out.extend(l);
                out.extend_from_slice(eol.as_bytes());
            }
            out
        })
}

fn check_packing(bytes: Vec<u8>) -> Result<(), TestCaseError> {
    let path = Path::new("fuzz.txt");
    let text = match packing_text(bytes, path) {
        Ok(t) => t,
        Err(e) => {
            prop_assert!(e.to_string().starts_with("fuzz.txt"), "{e}");
            return Ok(());
        }
    };
    match parse_packing(&text, path) {
        Ok((p, _)) => {
            prop_assert!(p.len() >= 4);
            prop_assert!(p.radii.iter().all(|r| r.is_finite() && *r > 0.0));
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("fuzz.txt"), "{msg}");
            prop_assert!(msg.chars().count() < 600, "{} characters", msg.len());
        }
    }
    Ok(())
}

/// Scene text: known keys (and a few unknown ones) with random TOML values.
fn scene_text() -> impl Strategy<Value = String> {
    let key = prop::sample::select(vec![
        "packing",
        "profile",
        "surface_tension",
        "trapping",
        "body_criterion",
        "schedule.start",
        "schedule.step",
        "schedule.end",
        "schedule.pc",
        "schedule.events",
        "schedule.length",
        "normalisation.length",
        "reservoirs.wetting",
        "reservoirs.non_wetting",
        "output.dir",
        "output.plots",
        "output.force_steps",
        "network.msp_tolerance",
        "network.body_radius",
        "drainage.trapping_at",
        "drainage.tie_tolerance",
        "deformation.confining_stress",
        "deformation.dem.damping",
        "deformation.dem.friction",
        "nonsense.key",
    ]);
    let value = prop_oneof![
        number(),
        "\"[ -~]{0,12}\"",
        prop::sample::select(vec![
            "true",
            "false",
            "[]",
            "[1, 2, 0.5]",
            "[1e308, -1]",
            "{}",
            "\"yade\"",
            "\"both\"",
            "\"exact\"",
            "\"yade-example\"",
            "\"number-mean-diameter\"",
            "\"ymin\"",
            "\"ymax\"",
            "\"xmin\"",
            "\"level\"",
            "\"event\"",
            "1979-05-27",
            "\"p.txt\"",
        ])
        .prop_map(String::from),
    ];
    prop::collection::vec((key, value), 0..12).prop_map(|kv| {
        // group dotted keys under their tables (a repeated table or key is a TOML error, fine)
        let mut out = String::new();
        for (k, v) in kv {
            match k.rsplit_once('.') {
                Some((table, leaf)) => out.push_str(&format!("[{table}]\n{leaf} = {v}\n")),
                None => out.insert_str(0, &format!("{k} = {v}\n")),
            }
        }
        out
    })
}

fn check_scene(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = Scene::from_toml(text, Path::new("fuzz.toml")) {
        let msg = e.to_string();
        prop_assert!(
            msg.starts_with("fuzz.toml") || msg.starts_with("--set"),
            "{msg}"
        );
    }
    Ok(())
}

/// A CSV table: a header of known and unknown names, rows of random fields.
fn csv_table(names: &'static [&'static str]) -> impl Strategy<Value = String> {
    let field = prop_oneof![
        4 => number(),
        2 => (0i64..8).prop_map(|i| i.to_string()),
        1 => prop::sample::select(vec!["True", "False", "1", "0", "TRUE", "x", "\"1,2\"", "\"", " 3 "])
            .prop_map(String::from),
    ];
    (
        prop::sample::subsequence(names.to_vec(), 0..=names.len()).prop_shuffle(),
        prop::collection::vec(prop::collection::vec(field, 0..7), 0..20),
    )
        .prop_map(|(header, rows)| {
            let mut out = header.join(",");
            out.push('\n');
            for r in rows {
                out.push_str(&r.join(","));
                out.push('\n');
            }
            out
        })
}

const PORE_NAMES: &[&str] = &[
    "id",
    "pore_id",
    "volume",
    "pore.volume",
    "is_inlet",
    "pore.inlet",
    "is_outlet",
    "pore.outlet",
    "other",
];
const THROAT_NAMES: &[&str] = &[
    "id",
    "throat_id",
    "pore1",
    "pore2",
    "throat.conns[0]",
    "throat.conns[1]",
    "entry_pressure",
    "throat.entry_pressure",
    "other",
];

fn check_network(pores: &str, throats: &str) -> Result<(), TestCaseError> {
    match parse_generic(Path::new("p.csv"), pores, Path::new("t.csv"), throats) {
        Ok(g) => {
            let n = g.network.n_pores();
            prop_assert_eq!(g.pore_ids.len(), n);
            prop_assert!(g
                .network
                .throat_pores
                .iter()
                .all(|t| (t[0] as usize) < n && (t[1] as usize) < n && t[0] != t[1]));
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(
                msg.starts_with("p.csv") || msg.starts_with("t.csv"),
                "{msg}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn packing_reader_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_packing(bytes)?;
    }

    #[test]
    fn packing_reader_structured(bytes in packing_bytes()) {
        check_packing(bytes)?;
    }

    #[test]
    fn scene_reader_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_scene(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn scene_reader_structured(text in scene_text()) {
        check_scene(&text)?;
    }

    #[test]
    fn network_reader_arbitrary_bytes(
        p in prop::collection::vec(any::<u8>(), 0..300),
        t in prop::collection::vec(any::<u8>(), 0..300),
    ) {
        check_network(&String::from_utf8_lossy(&p), &String::from_utf8_lossy(&t))?;
    }

    #[test]
    fn network_reader_structured(p in csv_table(PORE_NAMES), t in csv_table(THROAT_NAMES)) {
        check_network(&p, &t)?;
    }
}
