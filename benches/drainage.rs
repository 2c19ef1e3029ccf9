//! Drainage of a synthetic network the size of a 40k-sphere packing (≈ 240k pores, ≈ 480k
//! throats, 4 throats per pore as in a tetrahedral mesh): event-resolved (exact profile), 150
//! stepped Yade-profile steps, and Yade's event-resolving protocol.
//!
//! The graph is a 4-regular cubic-lattice variant: every site links to its two x neighbours, and
//! to one y and one z neighbour chosen by the parity of i+j+k (a 3-D brick wall). W reservoir at
//! y = 0, NW reservoir at y = max. Throat and body entry pressures are uniform random.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use twophase::drainage::*;

struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn brick_network(n: usize, seed: u64) -> DrainageNetwork {
    let mut r = Rng(seed);
    let id = |i: usize, j: usize, k: usize| (i + n * (j + n * k)) as u32;
    let mut net = DrainageNetwork::default();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let _ = i;
                net.pore_volume.push(0.5 + r.unit());
                net.pore_entry_pressure.push(2.0 + 6.0 * r.unit());
                net.touches_w.push(j == 0);
                net.touches_nw.push(j == n - 1);
                let side = i == 0 || i == n - 1 || k == 0 || k == n - 1;
                let res = j == 0 || j == n - 1;
                net.in_saturation.push(!res && !side);
                net.in_saturation_with_walls.push(!res);
            }
        }
    }
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let a = id(i, j, k);
                if i + 1 < n {
                    net.throat_pores.push([a, id(i + 1, j, k)]);
                }
                if (i + j + k) % 2 == 0 {
                    if j + 1 < n {
                        net.throat_pores.push([a, id(i, j + 1, k)]);
                    }
                    if k + 1 < n {
                        net.throat_pores.push([a, id(i, j, k + 1)]);
                    }
                }
            }
        }
    }
    for _ in 0..net.throat_pores.len() {
        net.throat_entry_pressure.push(1.0 + 9.0 * r.unit());
    }
    net
}

fn bench(c: &mut Criterion) {
    let net = brick_network(62, 7);
    eprintln!(
        "network: {} pores, {} throats",
        net.n_pores(),
        net.n_throats()
    );
    let ev = invade_events(&net, Rules::YADE).unwrap();
    let trapped = ev.trapped.iter().filter(|t| t.is_some()).count();
    eprintln!(
        "exact: {} events, {} trapped pores, final pc {}",
        ev.events.len(),
        trapped,
        ev.events.last().map(|e| e.pc).unwrap_or(0.0)
    );
    let schedule = Schedule::arange(1e-5, 0.1, 15.0, Normalisation::default()).unwrap();
    let stepped = drain_stepped(&net, Rules::YADE, &schedule).unwrap();
    let last = stepped.wrc.last().unwrap();
    eprintln!(
        "yade, {} steps: final sw {}, {} drained, {} trapped",
        schedule.len(),
        last.sw,
        last.n_drained,
        last.n_trapped
    );

    let mut g = c.benchmark_group("drainage_240k");
    g.sample_size(10);
    g.bench_function("exact_events", |b| {
        b.iter(|| invade_events(black_box(&net), Rules::YADE).unwrap())
    });
    g.bench_function("exact_events_plus_per_event_wrc", |b| {
        b.iter(|| {
            let ev = invade_events(black_box(&net), Rules::YADE).unwrap();
            ev.per_event(&net, Normalisation::default()).unwrap()
        })
    });
    g.bench_function("exact_read_at_150_steps", |b| {
        b.iter(|| ev.at_schedule(black_box(&net), &schedule).unwrap())
    });
    g.bench_function("yade_150_steps", |b| {
        b.iter(|| drain_stepped(black_box(&net), Rules::YADE, &schedule).unwrap())
    });
    g.bench_function("yade_protocol", |b| {
        b.iter(|| {
            drain_yade_protocol(black_box(&net), Rules::YADE, Normalisation::default()).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
