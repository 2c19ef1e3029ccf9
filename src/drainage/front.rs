//! The invasion front: a min-heap of frontier throats keyed by their entry pressure.
//!
//! Data structure: a 4-ary min-heap ([`QuadHeap`]; half the depth of `std`'s binary heap,
//! measurably faster on this pop-heavy load) of `u128 = key << 64 | throat << 32 | target`,
//! with the key as order-preserving `u64` bits, so one integer comparison orders by key, then
//! throat id, then target pore id. A pore that is entered pushes one entry per incident throat
//! with a finite key into a pore not yet entered, unless that pore already has a cheaper entry
//! in the heap (`best`: only a pore's cheapest crossing can ever be taken); entries whose target
//! was entered or got a cheaper entry in the meantime are discarded when they reach the top
//! (lazy deletion). Every throat end is pushed at most once: O(T log T) time, O(N + T) memory.
//!
//! The front knows nothing of trapping: it is the forward, trap-free pass of invasion
//! percolation; trapping is decided afterwards in reverse time (see `trapping`).

use super::network::{Class, Criterion, Graph, INF_BITS};

/// One frontier throat: crossing `throat` into `target` needs `key`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Crossing {
    pub key: f64,
    pub throat: u32,
    pub target: u32,
}

pub(crate) struct Front<'g> {
    g: &'g Graph,
    heap: QuadHeap,
    /// Per pore: 0 once entered (NW-reservoir pores from the start, then every popped target);
    /// otherwise the smallest entry pushed towards it so far (`u128::MAX`: none). An entry in
    /// the heap is live iff it equals its target's `best`.
    best: Vec<u128>,
}

impl<'g> Front<'g> {
    /// A front seeded with every NW-reservoir pore.
    pub fn new(g: &'g Graph) -> Front<'g> {
        let n = g.n_pores();
        let mut front = Front {
            g,
            heap: QuadHeap::with_capacity(n / 2 + 16),
            best: vec![u128::MAX; n],
        };
        for p in 0..n {
            if g.class[p] == Class::NwReservoir {
                front.best[p] = 0;
            }
        }
        for p in 0..n {
            if g.class[p] == Class::NwReservoir {
                front.push_from(p);
            }
        }
        front
    }

    fn push_from(&mut self, p: usize) {
        for a in self.g.neighbours(p) {
            if a.key == INF_BITS {
                continue; // never crossed: an infinite key, or a pore that cannot be entered
            }
            let q = a.pore as usize;
            let entry = (u128::from(a.key) << 64) | (u128::from(a.throat) << 32) | q as u128;
            if entry < self.best[q] {
                self.best[q] = entry;
                self.heap.push(entry);
            }
        }
    }

    /// Marks `q` entered and pushes its frontier throats.
    pub fn enter(&mut self, q: usize) {
        debug_assert!(self.best[q] != 0);
        self.best[q] = 0;
        self.push_from(q);
    }

    /// The cheapest live crossing, without removing it.
    pub fn peek(&mut self) -> Option<Crossing> {
        while let Some(entry) = self.heap.peek() {
            let target = entry as u32;
            if self.best[target as usize] != entry {
                self.heap.pop(); // its target was entered, or has a cheaper entry
                continue;
            }
            return Some(Crossing {
                key: super::network::from_ordered_bits((entry >> 64) as u64),
                throat: (entry >> 32) as u32,
                target,
            });
        }
        None
    }

    /// Removes the entry [`Front::peek`] returned.
    pub fn pop(&mut self) {
        self.heap.pop();
    }

    /// Pops the cheapest live crossing if `pc` crosses its key.
    pub fn pop_crossed(&mut self, pc: f64, criterion: Criterion) -> Option<Crossing> {
        let c = self.peek()?;
        if criterion.crosses(pc, c.key) {
            self.pop();
            Some(c)
        } else {
            None
        }
    }

    /// Pops the cheapest live crossing (keys of `+inf` are never pushed).
    pub fn pop_next_event(&mut self) -> Option<Crossing> {
        let c = self.peek()?;
        self.pop();
        Some(c)
    }
}

/// A 4-ary min-heap of `u128`: half the depth of a binary heap and the four children of a node
/// share a cache line pair, which matters for a pop-heavy invasion.
#[derive(Default)]
pub(crate) struct QuadHeap {
    v: Vec<u128>,
}

impl QuadHeap {
    pub fn with_capacity(n: usize) -> Self {
        QuadHeap {
            v: Vec::with_capacity(n),
        }
    }

    pub fn peek(&self) -> Option<u128> {
        self.v.first().copied()
    }

    pub fn push(&mut self, x: u128) {
        let mut i = self.v.len();
        self.v.push(x);
        while i > 0 {
            let parent = (i - 1) / 4;
            if self.v[parent] <= x {
                break;
            }
            self.v[i] = self.v[parent];
            i = parent;
        }
        self.v[i] = x;
    }

    pub fn pop(&mut self) -> Option<u128> {
        let last = self.v.pop()?;
        if self.v.is_empty() {
            return Some(last);
        }
        let top = self.v[0];
        let n = self.v.len();
        let mut i = 0;
        loop {
            let c = 4 * i + 1;
            if c >= n {
                break;
            }
            let end = (c + 4).min(n);
            let mut m = c;
            for j in c + 1..end {
                if self.v[j] < self.v[m] {
                    m = j;
                }
            }
            if self.v[m] >= last {
                break;
            }
            self.v[i] = self.v[m];
            i = m;
        }
        self.v[i] = last;
        Some(top)
    }
}

#[cfg(test)]
mod tests {
    use super::QuadHeap;

    #[test]
    fn quad_heap_pops_in_order() {
        let mut h = QuadHeap::default();
        let mut x: u64 = 12345;
        let mut all = Vec::new();
        for i in 0..2000u64 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = u128::from(x >> 40) << 64 | u128::from(i);
            all.push(v);
            h.push(v);
            if i % 3 == 0 {
                all.sort_unstable();
                assert_eq!(h.pop(), Some(all.remove(0)));
            }
        }
        all.sort_unstable();
        for v in all {
            assert_eq!(h.pop(), Some(v));
        }
        assert_eq!(h.pop(), None);
    }
}
