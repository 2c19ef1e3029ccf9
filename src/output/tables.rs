//! The contract's CSV tables, one writer per file, shared by every command: `pores.csv`,
//! `throats.csv`, `wrc.csv` (rigid and coupled), `pore_states.csv`, `events.csv`,
//! `pore_events.csv`, `forces.csv` (and its reader). Names and columns come from
//! [`super::contract`].
//!
//! Floats are written in Rust's shortest round-trip form (`{:?}`: `0.1`, `1e-5`, `inf`, `NaN`),
//! so they read back exactly, by the `{:?}`-identical fast formatter of [`super::text`]; the
//! large tables are rendered in parallel chunks of rows joined in order. Tables are rendered
//! into memory and staged; nothing here touches the file system.

use super::contract as c;
use super::text::{push_f64, push_int, render_rows};
use super::Staged;
use crate::coupling::CoupledStep;
use crate::drainage::{DrainageResult, EventResult, Trapping};
use crate::forces::BodyForces;
use crate::network::PoreNetwork;
use std::fmt::Write as _;

/// Why a table could not be rendered or read.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{keys} pore keys for {rows} pores")]
    KeyCount { keys: usize, rows: usize },
    #[error("{file} line {line}: {why}")]
    Csv {
        file: &'static str,
        line: usize,
        why: String,
    },
}

/// How pores are named in a table: they are matched across codes by these keys, not by index.
#[derive(Clone, Copy, Debug)]
pub enum PoreKeys<'a> {
    /// The sorted 4 vertex ids of each cell: columns `v0,v1,v2,v3`.
    Vertices(&'a [[u32; 4]]),
    /// A pore id (generic networks): column `id`.
    Ids(&'a [i64]),
}

impl PoreKeys<'_> {
    fn columns(&self) -> &'static [&'static str] {
        match self {
            PoreKeys::Vertices(_) => &c::PORE_KEY,
            PoreKeys::Ids(_) => std::slice::from_ref(&c::PORE_ID),
        }
    }

    fn len(&self) -> usize {
        match self {
            PoreKeys::Vertices(v) => v.len(),
            PoreKeys::Ids(v) => v.len(),
        }
    }

    fn write(&self, p: usize, out: &mut Vec<u8>) {
        match self {
            PoreKeys::Vertices(v) => {
                let [a, b, c, d] = v[p];
                push_int(out, a);
                for x in [b, c, d] {
                    out.push(b',');
                    push_int(out, x);
                }
            }
            PoreKeys::Ids(v) => push_int(out, v[p]),
        }
    }

    fn check(&self, rows: usize) -> Result<(), TableError> {
        if self.len() != rows {
            return Err(TableError::KeyCount {
                keys: self.len(),
                rows,
            });
        }
        Ok(())
    }

    /// The header: `before`, the key columns, `after`.
    fn header(&self, before: &[&str], after: &[&str]) -> String {
        c::header(before.iter().chain(self.columns()).chain(after).copied())
    }
}

/// `pores.csv`: sorted vertex ids, wall count, volumes, body radius, reservoir class, then the
/// extras our cell index and the vertex ids in CGAL storage order (space separated), which
/// Yade's export writes too.
pub fn pores_csv(net: &PoreNetwork) -> String {
    render_rows(&c::header(c::PORES_COLUMNS), net.n_pores(), 128, |p, s| {
        let k = net.pore_key(p);
        for x in k {
            push_int(s, x);
            s.push(b',');
        }
        push_int(s, net.pore_n_walls[p]);
        for x in [
            net.pore_volume[p],
            net.pore_void_volume[p],
            net.pore_body_radius[p],
        ] {
            s.push(b',');
            push_f64(s, x);
        }
        s.push(b',');
        s.extend_from_slice(net.reservoir(p).as_str().as_bytes());
        s.push(b',');
        push_int(s, p);
        for (i, v) in net.pore_vertices[p].into_iter().enumerate() {
            s.push(if i == 0 { b',' } else { b' ' });
            push_int(s, v);
        }
        s.push(b'\n');
    })
}

/// `throats.csv`: sorted vertex ids, entry radius, method, the larger-id cell it was computed
/// from, and the exact solver's MS-P residual.
pub fn throats_csv(net: &PoreNetwork) -> String {
    render_rows(
        &c::header(c::THROATS_COLUMNS),
        net.n_throats(),
        80,
        |t, s| {
            for x in net.throat_key(t) {
                push_int(s, x);
                s.push(b',');
            }
            push_f64(s, net.throat_entry_radius[t]);
            s.push(b',');
            s.extend_from_slice(net.throat_method[t].as_str().as_bytes());
            s.push(b',');
            push_int(s, net.throat_pores[t][1]);
            s.push(b',');
            push_f64(s, net.throat_msp_residual[t]);
            s.push(b'\n');
        },
    )
}

/// Stages `pores.csv` and `throats.csv` under `prefix` (e.g. `"yade/"`).
pub fn stage_network(out: &mut Staged, prefix: &str, net: &PoreNetwork) {
    out.add(&format!("{prefix}{}", c::PORES), pores_csv(net));
    out.add(&format!("{prefix}{}", c::THROATS), throats_csv(net));
}

/// `wrc.csv`: the contract's columns, then `sw_with_walls` (rigid), or with the skeleton's
/// response of a coupled run, `strain_yy,stress_yy,sw_with_walls,iterations,unbalanced`.
pub fn wrc_csv(result: &DrainageResult, coupled: Option<&[CoupledStep]>) -> String {
    let mut s = match coupled {
        None => c::header(c::WRC_COLUMNS.into_iter().chain([c::SW_WITH_WALLS])),
        Some(_) => c::header(c::WRC_COLUMNS.into_iter().chain(c::WRC_COUPLED_COLUMNS)),
    };
    for (k, r) in result.wrc.iter().enumerate() {
        let _ = write!(
            s,
            "{},{:?},{:?},{:?},{},{}",
            r.step, r.pc, r.pc_norm, r.sw, r.n_drained, r.n_trapped
        );
        let _ = match coupled.and_then(|steps| steps.get(k)) {
            None => writeln!(s, ",{:?}", r.sw_with_walls),
            Some(c) => writeln!(
                s,
                ",{:?},{:?},{:?},{},{:?}",
                c.strain_yy, c.stress_yy, r.sw_with_walls, c.iterations, c.unbalanced
            ),
        };
    }
    s
}

/// `<key>,drained_step,trapped_step` (−1 = never).
pub fn pore_states_csv(keys: PoreKeys, result: &DrainageResult) -> Result<String, TableError> {
    let n = result.drained_step.len();
    keys.check(n)?;
    let header = keys.header(&[], &c::PORE_STATES_COLUMNS);
    Ok(render_rows(&header, n, 40, |p, s| {
        keys.write(p, s);
        s.push(b',');
        push_int(s, result.drained_step[p]);
        s.push(b',');
        push_int(s, result.trapped_step[p]);
        s.push(b'\n');
    }))
}

/// `order,pc,entry_pressure,throat,<key of the pore entered>,n_trapped,level`: every Haines
/// jump in order, with the quasi-static pc of its pressure level.
pub fn events_csv(keys: PoreKeys, events: &EventResult) -> Result<String, TableError> {
    keys.check(events.invasion_event.len())?;
    let header = keys.header(&c::EVENTS_COLUMNS, &c::EVENTS_LAST);
    Ok(render_rows(&header, events.events.len(), 80, |i, s| {
        let e = &events.events[i];
        push_int(s, i);
        s.push(b',');
        push_f64(s, e.pc);
        s.push(b',');
        push_f64(s, e.entry_pressure);
        s.push(b',');
        push_int(s, e.throat);
        s.push(b',');
        keys.write(e.pore as usize, s);
        s.push(b',');
        push_int(s, e.n_trapped);
        s.push(b',');
        push_int(s, e.level);
        s.push(b'\n');
    }))
}

/// `<key>,invasion_event,invasion_pressure,invasion_pc,trapped,trap_event,trapping_pc`.
///
/// `invasion_event`/`trap_event` index `events.csv` (−1: none; a pore trapped before the first
/// event has `trapped = 1`, `trap_event = −1`, `trapping_pc = -inf`); pressures are `NaN` when
/// there is no such event.
pub fn pore_events_csv(keys: PoreKeys, events: &EventResult) -> Result<String, TableError> {
    let n = events.invasion_event.len();
    keys.check(n)?;
    let header = keys.header(&[], &c::PORE_EVENTS_COLUMNS);
    Ok(render_rows(&header, n, 90, |p, s| {
        keys.write(p, s);
        let (trapped, trap_event) = match events.trapped[p] {
            None => (0, -1),
            Some(Trapping::Initially) => (1, -1),
            Some(Trapping::AtEvent(e)) => (1, e as i64),
        };
        s.push(b',');
        push_int(s, events.invasion_event[p]);
        s.push(b',');
        push_f64(s, events.invasion_pressure(p).unwrap_or(f64::NAN));
        s.push(b',');
        push_f64(s, events.invasion_pc(p).unwrap_or(f64::NAN));
        s.push(b',');
        push_int(s, trapped);
        s.push(b',');
        push_int(s, trap_event);
        s.push(b',');
        push_f64(s, events.trapping_pc(p).unwrap_or(f64::NAN));
        s.push(b'\n');
    }))
}

/// `forces.csv`: `step,body,fx,fy,fz` for the given (step, forces) frames, rows in step then
/// body order.
pub fn forces_csv(frames: &[(usize, BodyForces)]) -> String {
    // rows: every frame's bodies, in step then body order
    let starts: Vec<usize> = frames
        .iter()
        .scan(0, |acc, (_, f)| {
            let s = *acc;
            *acc += f.force.len();
            Some(s)
        })
        .collect();
    let n = frames.iter().map(|(_, f)| f.force.len()).sum();
    render_rows(&c::header(c::FORCES_COLUMNS), n, 70, |i, s| {
        let k = starts.partition_point(|&st| st <= i) - 1;
        let (step, f) = &frames[k];
        let b = i - starts[k];
        push_int(s, *step);
        s.push(b',');
        push_int(s, b);
        for x in f.force[b] {
            s.push(b',');
            push_f64(s, x);
        }
        s.push(b'\n');
    })
}

/// Reads `forces.csv` text back into (step, forces) frames, for `n_spheres` spheres (each
/// step must list the N + 6 bodies in order).
pub fn read_forces_csv(
    text: &str,
    n_spheres: usize,
) -> Result<Vec<(usize, BodyForces)>, TableError> {
    let mut frames: Vec<(usize, BodyForces)> = Vec::new();
    let bad = |line: usize, why: String| TableError::Csv {
        file: c::FORCES,
        line,
        why,
    };
    for (i, line) in text.lines().enumerate().skip(1) {
        let ln = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != c::FORCES_COLUMNS.len() {
            return Err(bad(ln, format!("{} columns, expected 5", cols.len())));
        }
        let step: usize = cols[0]
            .trim()
            .parse()
            .map_err(|_| bad(ln, format!("step `{}`", cols[0])))?;
        let body: usize = cols[1]
            .trim()
            .parse()
            .map_err(|_| bad(ln, format!("body `{}`", cols[1])))?;
        let mut f = [0.0; 3];
        for a in 0..3 {
            f[a] = cols[2 + a]
                .trim()
                .parse()
                .map_err(|_| bad(ln, format!("`{}` is not a number", cols[2 + a])))?;
        }
        if frames.last().map(|x| x.0) != Some(step) {
            frames.push((step, BodyForces::zero(n_spheres)));
        }
        let frame = &mut frames.last_mut().unwrap().1;
        if body >= frame.force.len() {
            return Err(bad(ln, format!("body {body} ≥ N + 6 = {}", n_spheres + 6)));
        }
        frame.force[body] = f;
    }
    Ok(frames)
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
        let r = ev.per_level(&net, Normalisation::default()).unwrap();
        let wrc = wrc_csv(&r, None);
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
            "order,pc,entry_pressure,throat,v0,v1,v2,v3,n_trapped,level\n0,0.1,0.1,0,1,2,3,4,1,0\n"
        );
        let pe = pore_events_csv(PoreKeys::Ids(&ids), &ev).unwrap();
        assert!(
            pe.starts_with(
                "id,invasion_event,invasion_pressure,invasion_pc,trapped,trap_event,trapping_pc\n"
            ),
            "{pe}"
        );
        assert!(pe.contains("\n11,0,0.1,0.1,0,-1,NaN\n"), "{pe}");
        assert!(pe.contains("\n13,-1,NaN,NaN,1,0,0.1\n"), "{pe}");
        assert!(pore_states_csv(PoreKeys::Ids(&ids[..3]), &r).is_err());
    }

    #[test]
    fn coupled_wrc_has_the_skeleton_columns() {
        let net = net();
        let r = invade_events(&net, Rules::YADE)
            .unwrap()
            .per_level(&net, Normalisation::default())
            .unwrap();
        let step = CoupledStep {
            strain_yy: -1e-4,
            stress_yy: -1e5,
            iterations: 1000,
            unbalanced: 3e-6,
            rebuilt: false,
            force_change: 0.0,
            predicted_increment: None,
            equilibrium: Default::default(),
        };
        let text = wrc_csv(&r, Some(&[step]));
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "step,pc,pc_norm,sw,n_drained,n_trapped,strain_yy,stress_yy,sw_with_walls,iterations,unbalanced"
        );
        let tail = format!(",-0.0001,-100000.0,{:?},1000,3e-6", r.wrc[0].sw_with_walls);
        assert!(lines[1].ends_with(&tail), "{}", lines[1]);
    }

    #[test]
    fn forces_round_trip() {
        let mut f = BodyForces::zero(1);
        f.force[0] = [0.1, -1e-300, 3.0];
        f.force[6] = [f64::MIN_POSITIVE, 1.0 / 3.0, -0.0];
        let text = forces_csv(&[(4, f.clone()), (7, f.clone())]);
        assert!(text.starts_with("step,body,fx,fy,fz\n4,0,0.1,-1e-300,3.0\n"));
        let back = read_forces_csv(&text, 1).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].0, 4);
        assert_eq!(back[1].1, f);
        assert!(read_forces_csv("h\n0,9,1,2,3\n", 1).is_err());
    }
}
