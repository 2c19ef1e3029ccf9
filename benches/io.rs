//! Reading and writing speed on the 40k bench case (MB/s in criterion's throughput): the
//! packing reader (with its validation), the generic (OpenPNM-style) network reader, and the
//! contract tables `pores.csv`, `throats.csv`, `pore_states.csv` rendered to text. The 1M case
//! is measured as whole commands by `scripts/bench_scale.sh`.

mod common;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::path::Path;
use std::time::Duration;
use twophase::drainage::drain_stepped;
use twophase::drainage::generic::read_generic;
use twophase::drainage::Rules;
use twophase::output::tables::{self, PoreKeys};
use twophase::packing::read_packing;

fn bench_io(c: &mut Criterion) {
    let (name, rel) = common::CASES[1];
    let Some(case) = common::example_drainage(name, rel) else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let packing_path = root.join(rel);
    let mut group = c.benchmark_group("io");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(4));

    let bytes = std::fs::metadata(&packing_path).unwrap().len();
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function(format!("{name}/read-packing"), |b| {
        b.iter(|| read_packing(&packing_path).unwrap())
    });

    // the network as a generic network (OpenPNM's columns), written once
    let dir = root.join("target/bench/generic-").join(name);
    let dir = Path::new(&format!("{}", dir.display())).to_path_buf();
    let input = &case.input;
    if !dir.join("throats.csv").exists() {
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = String::from("id,volume,is_inlet,is_outlet\n");
        for i in 0..input.n_pores() {
            let v = input.pore_volume[i].abs();
            let (a, o) = (input.touches_nw[i] as u8, input.touches_w[i] as u8);
            p.push_str(&format!("{i},{v:?},{a},{o}\n"));
        }
        std::fs::write(dir.join("pores.csv"), p).unwrap();
        let mut t = String::from("id,pore1,pore2,entry_pressure\n");
        for (i, [a, b]) in input.throat_pores.iter().enumerate() {
            let e = input.throat_entry_pressure[i];
            t.push_str(&format!("{i},{a},{b},{e:?}\n"));
        }
        std::fs::write(dir.join("throats.csv"), t).unwrap();
    }
    let bytes = ["pores.csv", "throats.csv"]
        .iter()
        .map(|f| std::fs::metadata(dir.join(f)).unwrap().len())
        .sum();
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function(format!("{name}/read-generic"), |b| {
        b.iter(|| read_generic(&dir).unwrap())
    });

    let net = &case.net;
    let bytes = (tables::pores_csv(net).len() + tables::throats_csv(net).len()) as u64;
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function(format!("{name}/write-network-csv"), |b| {
        b.iter(|| (tables::pores_csv(net), tables::throats_csv(net)))
    });

    let r = drain_stepped(input, Rules::YADE, &case.schedule).unwrap();
    let keys: Vec<[u32; 4]> = (0..net.n_pores()).map(|p| net.pore_key(p)).collect();
    let keys = PoreKeys::Vertices(&keys);
    let bytes = tables::pore_states_csv(keys, &r).unwrap().len() as u64;
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function(format!("{name}/write-pore-states"), |b| {
        b.iter(|| tables::pore_states_csv(keys, &r).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_io);
criterion_main!(benches);
