//! Writing a network as the contract's `pores.csv` and `throats.csv`.

use super::PoreNetwork;
use crate::output::Staged;
use std::fmt::Write as _;

/// Stages `pores.csv` and `throats.csv` (floats in shortest round-trip form).
///
/// `pores.csv`: `v0,v1,v2,v3,n_walls,volume,void_volume,body_radius,reservoir,cell_id,
/// cgal_vertices` — sorted vertex ids, then the extras: our cell index and the vertex ids in
/// CGAL storage order (space separated), which Yade's export writes too.
/// `throats.csv`: `a,b,c,entry_radius,method,from_cell,msp_residual`.
pub fn stage_network(out: &mut Staged, net: &PoreNetwork) {
    let mut s = String::with_capacity(net.n_pores() * 120);
    s.push_str(
        "v0,v1,v2,v3,n_walls,volume,void_volume,body_radius,reservoir,cell_id,cgal_vertices\n",
    );
    for p in 0..net.n_pores() {
        let k = net.pore_key(p);
        let v = net.pore_vertices[p];
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:?},{:?},{:?},{},{},{} {} {} {}",
            k[0],
            k[1],
            k[2],
            k[3],
            net.pore_n_walls[p],
            net.pore_volume[p],
            net.pore_void_volume[p],
            net.pore_body_radius[p],
            net.pore_reservoir[p].as_str(),
            p,
            v[0],
            v[1],
            v[2],
            v[3]
        );
    }
    out.add("pores.csv", s);

    let mut s = String::with_capacity(net.n_throats() * 80);
    s.push_str("a,b,c,entry_radius,method,from_cell,msp_residual\n");
    for t in 0..net.n_throats() {
        let k = net.throat_key(t);
        let _ = writeln!(
            s,
            "{},{},{},{:?},{},{},{:?}",
            k[0],
            k[1],
            k[2],
            net.throat_entry_radius[t],
            net.throat_method[t].as_str(),
            net.throat_pores[t][1],
            net.throat_msp_residual[t]
        );
    }
    out.add("throats.csv", s);
}
