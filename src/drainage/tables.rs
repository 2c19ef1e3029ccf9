//! CSV tables of drainage results: `wrc.csv`, `pore_states.csv` (the results-directory contract)
//! and, for the exact profile, `events.csv` and `pore_events.csv`.
//!
//! Floats are written in Rust's shortest round-trip form (`{:?}`: `0.1`, `1e-5`, `inf`, `NaN`),
//! so they read back exactly. Files are written through a temporary file and a rename.

use super::events::{EventResult, Trapping};
use super::result::DrainageResult;
use super::DrainageError;
use crate::output::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// How pores are named in a table: they are matched across codes by these keys, not by index.
#[derive(Clone, Copy, Debug)]
pub enum PoreKeys<'a> {
    /// The sorted 4 vertex ids of each cell: columns `v0,v1,v2,v3`.
    Vertices(&'a [[u32; 4]]),
    /// A pore id (generic networks): column `id`.
    Ids(&'a [i64]),
}

impl PoreKeys<'_> {
    fn header(&self) -> &'static str {
        match self {
            PoreKeys::Vertices(_) => "v0,v1,v2,v3",
            PoreKeys::Ids(_) => "id",
        }
    }

    fn len(&self) -> usize {
        match self {
            PoreKeys::Vertices(v) => v.len(),
            PoreKeys::Ids(v) => v.len(),
        }
    }

    fn write(&self, p: usize, out: &mut String) {
        match self {
            PoreKeys::Vertices(v) => {
                let [a, b, c, d] = v[p];
                let _ = write!(out, "{a},{b},{c},{d}");
            }
            PoreKeys::Ids(v) => {
                let _ = write!(out, "{}", v[p]);
            }
        }
    }

    fn check(&self, n: usize) -> Result<(), DrainageError> {
        if self.len() != n {
            return Err(DrainageError::LengthMismatch {
                array: "pore keys",
                len: self.len(),
                expected: n,
            });
        }
        Ok(())
    }
}

/// `step,pc,pc_norm,sw,n_drained,n_trapped,sw_with_walls`.
pub fn wrc_csv(result: &DrainageResult) -> String {
    let mut s = String::from("step,pc,pc_norm,sw,n_drained,n_trapped,sw_with_walls\n");
    for r in &result.wrc {
        let _ = writeln!(
            s,
            "{},{:?},{:?},{:?},{},{},{:?}",
            r.step, r.pc, r.pc_norm, r.sw, r.n_drained, r.n_trapped, r.sw_with_walls
        );
    }
    s
}

/// `<key>,drained_step,trapped_step` (−1 = never).
pub fn pore_states_csv(keys: PoreKeys, result: &DrainageResult) -> Result<String, DrainageError> {
    let n = result.drained_step.len();
    keys.check(n)?;
    let mut s = format!("{},drained_step,trapped_step\n", keys.header());
    for p in 0..n {
        keys.write(p, &mut s);
        let _ = writeln!(s, ",{},{}", result.drained_step[p], result.trapped_step[p]);
    }
    Ok(s)
}

/// `order,pc,entry_pressure,throat,<key of the pore entered>,n_trapped`.
pub fn events_csv(keys: PoreKeys, events: &EventResult) -> Result<String, DrainageError> {
    keys.check(events.invasion_event.len())?;
    let mut s = format!(
        "order,pc,entry_pressure,throat,{},n_trapped\n",
        keys.header()
    );
    for (i, e) in events.events.iter().enumerate() {
        let _ = write!(s, "{i},{:?},{:?},{},", e.pc, e.entry_pressure, e.throat);
        keys.write(e.pore as usize, &mut s);
        let _ = writeln!(s, ",{}", e.n_trapped);
    }
    Ok(s)
}

/// `<key>,invasion_event,invasion_pressure,invasion_pc,trapped,trap_event,trapping_pc`.
///
/// `invasion_event`/`trap_event` index `events.csv` (−1: none; a pore trapped before the first
/// event has `trapped = 1`, `trap_event = −1`, `trapping_pc = -inf`); pressures are `NaN` when
/// there is no such event.
pub fn pore_events_csv(keys: PoreKeys, events: &EventResult) -> Result<String, DrainageError> {
    let n = events.invasion_event.len();
    keys.check(n)?;
    let mut s = format!(
        "{},invasion_event,invasion_pressure,invasion_pc,trapped,trap_event,trapping_pc\n",
        keys.header()
    );
    for p in 0..n {
        keys.write(p, &mut s);
        let (trapped, trap_event) = match events.trapped[p] {
            None => (0, -1),
            Some(Trapping::Initially) => (1, -1),
            Some(Trapping::AtEvent(e)) => (1, e as i64),
        };
        let _ = writeln!(
            s,
            ",{},{:?},{:?},{},{},{:?}",
            events.invasion_event[p],
            events.invasion_pressure(p).unwrap_or(f64::NAN),
            events.invasion_pc(p).unwrap_or(f64::NAN),
            trapped,
            trap_event,
            events.trapping_pc(p).unwrap_or(f64::NAN),
        );
    }
    Ok(s)
}

/// Writes `wrc.csv` atomically.
pub fn write_wrc(path: &Path, result: &DrainageResult) -> std::io::Result<()> {
    write_atomic(path, wrc_csv(result).as_bytes())
}

/// Writes `pore_states.csv` atomically.
pub fn write_pore_states(
    path: &Path,
    keys: PoreKeys,
    result: &DrainageResult,
) -> Result<(), DrainageError> {
    let s = pore_states_csv(keys, result)?;
    write_atomic(path, s.as_bytes()).map_err(|e| DrainageError::io(path, e))
}

/// Writes `events.csv` and `pore_events.csv` atomically into `dir`.
pub fn write_events(dir: &Path, keys: PoreKeys, events: &EventResult) -> Result<(), DrainageError> {
    let a = events_csv(keys, events)?;
    let b = pore_events_csv(keys, events)?;
    let pa = dir.join("events.csv");
    write_atomic(&pa, a.as_bytes()).map_err(|e| DrainageError::io(&pa, e))?;
    let pb = dir.join("pore_events.csv");
    write_atomic(&pb, b.as_bytes()).map_err(|e| DrainageError::io(&pb, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drainage::{invade_events, DrainageNetwork, Normalisation, Rules};

    fn net() -> DrainageNetwork {
        DrainageNetwork {
            pore_volume: vec![1.0, 0.1, 1.0, 0.3],
            pore_entry_pressure: vec![f64::NEG_INFINITY; 4],
            touches_w: vec![false, false, true, false],
            touches_nw: vec![true, false, false, false],
            in_saturation: vec![false, true, false, true],
            in_saturation_with_walls: vec![false, true, false, true],
            throat_pores: vec![[0, 1], [1, 2], [1, 3]],
            throat_entry_pressure: vec![0.1, 5.0, 7.0],
        }
    }

    #[test]
    fn tables_round_trip_floats_and_name_pores() {
        let net = net();
        let ev = invade_events(&net, Rules::YADE).unwrap();
        let r = ev.per_event(&net, Normalisation::default()).unwrap();
        let wrc = wrc_csv(&r);
        let lines: Vec<&str> = wrc.lines().collect();
        assert_eq!(
            lines[0],
            "step,pc,pc_norm,sw,n_drained,n_trapped,sw_with_walls"
        );
        // pore 3 (0.3) is trapped by the first event; sw = 0.3 / 0.4
        assert_eq!(
            lines[1],
            format!("0,0.1,0.1,{:?},1,1,{:?}", 0.3 / 0.4, 0.3 / 0.4)
        );
        let sw: f64 = lines[1].split(',').nth(3).unwrap().parse().unwrap();
        assert_eq!(sw, 0.3 / 0.4);

        let ids = [10, 11, 12, 13];
        let ps = pore_states_csv(PoreKeys::Ids(&ids), &r).unwrap();
        assert_eq!(
            ps,
            "id,drained_step,trapped_step\n10,0,-1\n11,0,-1\n12,-1,-1\n13,-1,0\n"
        );
        let verts = [[0, 1, 2, 3], [1, 2, 3, 4], [2, 3, 4, 5], [3, 4, 5, 6]];
        let e = events_csv(PoreKeys::Vertices(&verts), &ev).unwrap();
        assert_eq!(
            e,
            "order,pc,entry_pressure,throat,v0,v1,v2,v3,n_trapped\n0,0.1,0.1,0,1,2,3,4,1\n"
        );
        let pe = pore_events_csv(PoreKeys::Ids(&ids), &ev).unwrap();
        assert!(pe.contains("\n11,0,0.1,0.1,0,-1,NaN\n"), "{pe}");
        assert!(pe.contains("\n13,-1,NaN,NaN,1,0,0.1\n"), "{pe}");
        assert!(pore_states_csv(PoreKeys::Ids(&ids[..3]), &r).is_err());
    }

    #[test]
    fn files_are_written_whole() {
        let dir = tempfile::tempdir().unwrap();
        let net = net();
        let ev = invade_events(&net, Rules::YADE).unwrap();
        let r = ev.per_event(&net, Normalisation::default()).unwrap();
        write_wrc(&dir.path().join("wrc.csv"), &r).unwrap();
        write_events(dir.path(), PoreKeys::Ids(&[1, 2, 3, 4]), &ev).unwrap();
        let back = std::fs::read_to_string(dir.path().join("wrc.csv")).unwrap();
        assert_eq!(back, wrc_csv(&r));
        assert!(dir.path().join("pore_events.csv").exists());
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .contains("tmp")
            })
            .collect();
        assert!(leftovers.is_empty());
    }
}
