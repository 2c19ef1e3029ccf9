//! Wetting-phase trapping by reverse-time union-find (Masson 2016), at any granularity.
//!
//! The forward pass gives each interior pore the first *level* at which it is no longer wetting
//! (a schedule step for the stepped profile, an event count for the exact profile). Wetting
//! connectivity can only shrink as levels increase, so it is rebuilt backwards: pores are added
//! from the last level to the first, each united with its already-present wetting neighbours,
//! and a component is "connected" once it contains a pore adjacent to a W-reservoir pore.
//!
//! Data structure: union-find (union by size, path halving) over pores, one 32-byte record per
//! pore; each root that is not yet connected keeps a singly linked list of its members (`head`,
//! `tail`, `next`), concatenated in O(1) on union. When such a component joins a connected one at level ℓ, its list is walked once
//! to record ℓ as each member's last connected level; every pore is walked at most once. Total
//! O((N + T) α(N) + L) time for L levels, O(N + L) memory.

use super::network::{prefetch, Class, Graph};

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
    // The pores are taken level by level from the last (in `order`: blocks in reverse, each
    // in order), so the ones to come are known but lie anywhere in memory: their records,
    // offsets and throat ends are prefetched some pores ahead, their neighbours' records a few.
    // `seq` is that sequence (levels of one pore each, as in event-resolved trapping, need the
    // look-ahead across levels).
    let seq: Vec<u32> = (0..n_levels as usize)
        .rev()
        .flat_map(|l| {
            order[start[l] as usize..start[l + 1] as usize]
                .iter()
                .copied()
        })
        .collect();
    const AHEAD: usize = 8;
    let mut pos = 0usize;
    for level in (0..n_levels as usize).rev() {
        let l = level as i32;
        let count = (start[level + 1] - start[level]) as usize;
        for &p in &seq[pos..pos + count] {
            if let Some(&f) = seq.get(pos + 2 * AHEAD) {
                g.prefetch_offset(f as usize);
                prefetch(&uf.node[f as usize]);
            }
            if let Some(&f) = seq.get(pos + AHEAD) {
                g.prefetch_ends(f as usize);
            }
            if let Some(&f) = seq.get(pos + AHEAD / 2) {
                for a in g.neighbours(f as usize) {
                    prefetch(&uf.node[a.pore as usize]);
                }
            }
            pos += 1;
            let p = p as usize;
            uf.activate(p, g.near_w[p]);
            if g.near_w[p] {
                uf.node[p].connected_level = l;
            }
            for a in g.neighbours(p) {
                let q = a.pore as usize;
                if uf.node[q].active {
                    uf.union(p, q, l);
                }
            }
        }
    }

    (0..n)
        .map(|p| match top(p) {
            Some(h) if uf.node[p].connected_level < h as i32 => uf.node[p].connected_level + 1,
            _ => -1,
        })
        .collect()
}

/// One pore of the union-find: everything a union reads or writes about it in one 32-byte
/// record (half a cache line), since pores are visited in no spatial order.
#[derive(Clone, Copy)]
struct Node {
    parent: u32,
    size: u32,
    /// Member list of an unconnected root: first and last member; `next` links members.
    head: u32,
    tail: u32,
    next: u32,
    /// The last level at which the pore is connected to the W reservoir (−1: none yet).
    connected_level: i32,
    connected: bool,
    active: bool,
}

/// Union-find whose unconnected roots carry member lists.
struct ListUnionFind {
    node: Vec<Node>,
}

const NONE: u32 = u32::MAX;

impl ListUnionFind {
    fn new(n: usize) -> Self {
        ListUnionFind {
            node: vec![
                Node {
                    parent: 0,
                    size: 0,
                    head: NONE,
                    tail: NONE,
                    next: NONE,
                    connected_level: -1,
                    connected: false,
                    active: false,
                };
                n
            ],
        }
    }

    fn activate(&mut self, p: usize, connected: bool) {
        let v = &mut self.node[p];
        v.active = true;
        v.parent = p as u32;
        v.size = 1;
        v.connected = connected;
        v.head = p as u32;
        v.tail = p as u32;
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.node[x].parent as usize != x {
            let gp = self.node[self.node[x].parent as usize].parent;
            self.node[x].parent = gp;
            x = gp as usize;
        }
        x
    }

    /// Unites the components of `a` and `b`; every member of a component that becomes
    /// connected by this union gets `level` as its last connected level.
    fn union(&mut self, a: usize, b: usize, level: i32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        let (ca, cb) = (self.node[ra].connected, self.node[rb].connected);
        if ca != cb {
            let newly = if ca { rb } else { ra };
            let mut m = self.node[newly].head;
            while m != NONE {
                self.node[m as usize].connected_level = level;
                m = self.node[m as usize].next;
            }
        }
        let (big, small) = if self.node[ra].size >= self.node[rb].size {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.node[small].parent = big as u32;
        self.node[big].size += self.node[small].size;
        if ca || cb {
            self.node[big].connected = true;
            self.node[big].head = NONE;
            self.node[big].tail = NONE;
        } else {
            // concatenate the member lists
            let (tail, head) = (self.node[big].tail, self.node[small].head);
            self.node[tail as usize].next = head;
            self.node[big].tail = self.node[small].tail;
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
