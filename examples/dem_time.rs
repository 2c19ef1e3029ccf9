use std::time::Instant;
use twophase::dem::*;
use twophase::packing::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (p, _) = read_packing(std::path::Path::new(&args[1])).unwrap();
    let par: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(4000);
    let ext = p.extents();
    let mut dem = Dem::new(
        &p,
        &ext,
        FrictMat::default(),
        FrictMat::frictionless_wall(),
        DemParams {
            parallel_min_spheres: par,
            skin_factor: std::env::var("SKIN")
                .map(|s| s.parse().unwrap())
                .unwrap_or(0.5),
            ..DemParams::default()
        },
    )
    .unwrap();
    dem.control.max_vel = 10.0;
    dem.set_isotropic_stress(-1e5);
    dem.run(2000);
    let t = Instant::now();
    dem.times = StageTimes::default();
    let n = 2000;
    dem.run(n);
    let el = t.elapsed().as_secs_f64();
    println!(
        "{} spheres: {:.1} us/iter; contacts {:?}; pairs {:?} rebuilds {}; unb {:.3e} mean {:.4e}",
        dem.len(),
        el / n as f64 * 1e6,
        dem.contact_counts(),
        dem.pair_counts(),
        dem.rebuilds(),
        dem.unbalanced_force(),
        dem.mean_stress()
    );
    println!("{:?}", dem.times);
}
