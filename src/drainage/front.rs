//! The invasion front: a binary min-heap of frontier throats keyed by their entry pressure.
//!
//! Data structure: `BinaryHeap<Reverse<(key, throat << 32 | target)>>` with the key as
//! order-preserving `u64` bits, so ties are broken by throat id, then by target pore id (a throat
//! is pushed at most once per direction). A pore that is entered pushes one entry per incident
//! throat whose far pore is enterable and not yet entered; entries whose target was entered in
//! the meantime are discarded when they reach the top (lazy deletion). Over a whole drainage
//! every throat end is pushed at most once: O(T log T) time, O(T) memory.
//!
//! The front knows nothing of trapping: it is the forward, trap-free pass of invasion
//! percolation; trapping is decided afterwards in reverse time (see `trapping`).

use super::network::{ordered_bits, Class, Criterion, Graph};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// One frontier throat: crossing `throat` into `target` needs `key`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Crossing {
    pub key: f64,
    pub throat: u32,
    pub target: u32,
}

pub(crate) struct Front<'g> {
    g: &'g Graph,
    heap: BinaryHeap<Reverse<(u64, u64)>>,
    /// Entered by the front: NW-reservoir pores from the start, then every popped target.
    pub entered: Vec<bool>,
}

impl<'g> Front<'g> {
    /// A front seeded with every NW-reservoir pore.
    pub fn new(g: &'g Graph) -> Front<'g> {
        let n = g.n_pores();
        let mut front = Front {
            g,
            heap: BinaryHeap::with_capacity(n / 2 + 16),
            entered: vec![false; n],
        };
        for p in 0..n {
            if g.class[p] == Class::NwReservoir {
                front.entered[p] = true;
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
        for &[t, q] in self.g.neighbours(p) {
            let q = q as usize;
            if !self.entered[q] && self.g.enterable(q) {
                let key = self.g.key(t as usize, q);
                self.heap.push(Reverse((
                    ordered_bits(key),
                    (u64::from(t) << 32) | q as u64,
                )));
            }
        }
    }

    /// Marks `q` entered and pushes its frontier throats.
    pub fn enter(&mut self, q: usize) {
        debug_assert!(!self.entered[q]);
        self.entered[q] = true;
        self.push_from(q);
    }

    /// The cheapest live crossing, without removing it.
    pub fn peek(&mut self) -> Option<Crossing> {
        while let Some(&Reverse((k, tq))) = self.heap.peek() {
            let target = (tq & 0xffff_ffff) as u32;
            if self.entered[target as usize] {
                self.heap.pop();
                continue;
            }
            let key = super::network::from_ordered_bits(k);
            return Some(Crossing {
                key,
                throat: (tq >> 32) as u32,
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

    /// Pops the cheapest live crossing unless its key is `+inf` (a throat that never invades).
    pub fn pop_next_event(&mut self) -> Option<Crossing> {
        let c = self.peek()?;
        if c.key == f64::INFINITY {
            return None;
        }
        self.pop();
        Some(c)
    }
}
