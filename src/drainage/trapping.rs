//! Wetting-phase trapping by reverse-time union-find (Masson 2016), at any granularity.
//!
//! The forward pass gives each interior pore the first *level* at which it is no longer wetting
//! (a schedule step for the stepped profile, an event count for the exact profile). Wetting
//! connectivity can only shrink as levels increase, so it is rebuilt backwards: pores are added
//! from the last level to the first, each united with its already-present wetting neighbours,
//! and a component is "connected" once it contains a pore adjacent to a W-reservoir pore.
//!
//! Data structure: union-find (union by size, path halving) over pores; each root that is not yet
//! connected keeps a singly linked list of its members (`head`, `tail`, `next`), concatenated in
//! O(1) on union. When such a component joins a connected one at level ℓ, its list is walked once
//! to record ℓ as each member's last connected level; every pore is walked at most once. Total
//! O((N + T) α(N) + L) time for L levels, O(N + L) memory.

use super::network::{Class, Graph};

/// "Never": a removal level past every level.
pub(crate) const NEVER: u32 = u32::MAX;

/// For each pore, the level at which it becomes trapped, or −1.
///
/// * `removal[p]`: the first level at which interior pore `p` is no longer wetting (it is wetting
///   at levels `ℓ < removal[p]`); [`NEVER`] if it stays wetting. Reservoir pores are ignored.
/// * `n_levels`: trapping is checked at levels `0..n_levels`.
///
/// A pore is trapped at the first level at which it is wetting but has no wetting path to a pore
/// adjacent to the W reservoir (Yade `updateReservoirs1` + `checkTrap`; OpenPNM
/// `_find_trapped_pores`). Paths run through interior wetting pores only, through any throat.
pub(crate) fn trapped_levels(g: &Graph, removal: &[u32], n_levels: u32) -> Vec<i32> {
    let n = g.n_pores();
    assert_eq!(removal.len(), n);
    // Highest level at which each interior pore is wetting; bucket pores by it (counting sort).
    let top = |p: usize| -> Option<u32> {
        if g.class[p] != Class::Interior {
            return None;
        }
        let r = removal[p].min(n_levels);
        r.checked_sub(1)
    };
    let mut start = vec![0u32; n_levels as usize + 1];
    for p in 0..n {
        if let Some(h) = top(p) {
            start[h as usize + 1] += 1;
        }
    }
    for l in 0..n_levels as usize {
        start[l + 1] += start[l];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; start[n_levels as usize] as usize];
    for p in 0..n {
        if let Some(h) = top(p) {
            order[fill[h as usize] as usize] = p as u32;
            fill[h as usize] += 1;
        }
    }

    let mut uf = ListUnionFind::new(n);
    let mut connected_level = vec![-1i32; n];
    for level in (0..n_levels as usize).rev() {
        let l = level as i32;
        for &p in &order[start[level] as usize..start[level + 1] as usize] {
            let p = p as usize;
            uf.activate(p, g.near_w[p]);
            if g.near_w[p] {
                connected_level[p] = l;
            }
            for a in g.neighbours(p) {
                let q = a.pore as usize;
                if uf.active[q] {
                    uf.union(p, q, |m| connected_level[m] = l);
                }
            }
        }
    }

    (0..n)
        .map(|p| match top(p) {
            Some(h) if connected_level[p] < h as i32 => connected_level[p] + 1,
            _ => -1,
        })
        .collect()
}

/// Union-find whose unconnected roots carry member lists.
struct ListUnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
    connected: Vec<bool>,
    head: Vec<u32>,
    tail: Vec<u32>,
    next: Vec<u32>,
    active: Vec<bool>,
}

const NONE: u32 = u32::MAX;

impl ListUnionFind {
    fn new(n: usize) -> Self {
        ListUnionFind {
            parent: vec![0; n],
            size: vec![0; n],
            connected: vec![false; n],
            head: vec![NONE; n],
            tail: vec![NONE; n],
            next: vec![NONE; n],
            active: vec![false; n],
        }
    }

    fn activate(&mut self, p: usize, connected: bool) {
        self.active[p] = true;
        self.parent[p] = p as u32;
        self.size[p] = 1;
        self.connected[p] = connected;
        self.head[p] = p as u32;
        self.tail[p] = p as u32;
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let gp = self.parent[self.parent[x] as usize];
            self.parent[x] = gp;
            x = gp as usize;
        }
        x
    }

    /// Unites the components of `a` and `b`; calls `on_connect` for every member of a component
    /// that becomes connected by this union.
    fn union(&mut self, a: usize, b: usize, mut on_connect: impl FnMut(usize)) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        let (ca, cb) = (self.connected[ra], self.connected[rb]);
        if ca != cb {
            let newly = if ca { rb } else { ra };
            let mut m = self.head[newly];
            while m != NONE {
                on_connect(m as usize);
                m = self.next[m as usize];
            }
        }
        let (big, small) = if self.size[ra] >= self.size[rb] {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.parent[small] = big as u32;
        self.size[big] += self.size[small];
        if ca || cb {
            self.connected[big] = true;
            self.head[big] = NONE;
            self.tail[big] = NONE;
        } else {
            // concatenate the member lists
            self.next[self.tail[big] as usize] = self.head[small];
            self.tail[big] = self.tail[small];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drainage::network::{DrainageNetwork, Rules};

    /// Chain W(0) – 1 – 2 – 3 – NW(4).
    fn chain() -> Graph {
        let net = DrainageNetwork {
            pore_volume: vec![1.0; 5],
            pore_entry_pressure: vec![f64::NEG_INFINITY; 5],
            touches_w: vec![true, false, false, false, false],
            touches_nw: vec![false, false, false, false, true],
            in_saturation: vec![true; 5],
            in_saturation_with_walls: vec![true; 5],
            throat_pores: vec![[0, 1], [1, 2], [2, 3], [3, 4]],
            throat_entry_pressure: vec![1.0; 4],
        };
        Graph::new(&net, Rules::YADE).unwrap()
    }

    #[test]
    fn removing_a_cut_pore_traps_the_far_side() {
        let g = chain();
        // pore 2 leaves the wetting phase at level 3: pore 3 (still wetting until level 5)
        // loses its path at level 3.
        let removal = [NEVER, NEVER, 3, 5, NEVER];
        let t = trapped_levels(&g, &removal, 10);
        assert_eq!(t, vec![-1, -1, -1, 3, -1]);
    }

    #[test]
    fn no_trapping_beyond_the_horizon_or_after_removal() {
        let g = chain();
        let removal = [NEVER, NEVER, 3, 4, NEVER];
        // 3 is removed at level 4, one level after 2: disconnected at level 3 → trapped at 3.
        assert_eq!(trapped_levels(&g, &removal, 10)[3], 3);
        // removed at the same level as its cut: never trapped.
        let removal = [NEVER, NEVER, 3, 3, NEVER];
        assert_eq!(trapped_levels(&g, &removal, 10)[3], -1);
        // the cut happens at the horizon: nothing trapped within levels 0..3.
        let removal = [NEVER, NEVER, 3, NEVER, NEVER];
        assert_eq!(trapped_levels(&g, &removal, 3)[3], -1);
        assert_eq!(trapped_levels(&g, &removal, 4)[3], 3);
    }

    #[test]
    fn disconnected_from_the_start_is_trapped_at_level_zero() {
        let mut g = chain();
        g.near_w = vec![false; 5];
        let t = trapped_levels(&g, &[NEVER; 5], 2);
        assert_eq!(t, vec![-1, 0, 0, 0, -1]);
    }
}
