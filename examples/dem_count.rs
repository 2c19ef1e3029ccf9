// fixed work for instruction counting: load, 300 iterations at isotropic stress
use twophase::dem::*;
use twophase::packing::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (p, _) = read_packing(std::path::Path::new(&args[1])).unwrap();
    let iters: u64 = args[2].parse().unwrap();
    let ext = p.extents();
    let mut dem = Dem::new(
        &p,
        &ext,
        FrictMat::default(),
        FrictMat::frictionless_wall(),
        DemParams {
            parallel_min_spheres: usize::MAX,
            ..DemParams::default()
        },
    )
    .unwrap();
    dem.control.max_vel = 10.0;
    dem.set_isotropic_stress(-1e5);
    dem.run(iters);
    println!("{:?} {:e}", dem.contact_counts(), dem.unbalanced_force());
}
