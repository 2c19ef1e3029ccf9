use twophase::packing::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let fr: f64 = a[2].parse().unwrap();
    let p = GenerateParams {
        n,
        target: PackingTarget::FixedFriction,
        initial_friction_deg: Some(fr),
        ..Default::default()
    };
    let (pk, rep) = generate_packing(&p).unwrap();
    let dmax = 1.4;
    print!(
        "n={n} fr={fr} box={:.4} t={:.1}s it={}",
        rep.porosity, rep.seconds, rep.iterations
    );
    for m in [0.5, 1.0, 1.5, 2.0] {
        print!(
            " m{m}:{:.4}",
            porosity::region_porosity(&pk, &porosity::shrink(&rep.bbox, m * dmax))
        );
    }
    println!();
    for s in &rep.stages {
        println!("  {:?}", s);
    }
}
