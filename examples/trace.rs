use twophase::dem::*;
use twophase::packing::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let fr: f64 = a[2].parse().unwrap();
    let mm: f64 = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(1.001);
    let damping: f64 = a.get(4).map(|s| s.parse().unwrap()).unwrap_or(0.4);
    let psd = Psd::default();
    let radii = psd.radii(n);
    let solid: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    let side = (solid / 0.25).cbrt();
    let mut rng = generate::Rng::new(1);
    let c = generate::random_cloud(&radii, side, &mut rng, 1000).unwrap();
    let pk = Packing::new(c, radii.clone());
    let bbox = Aabb {
        min: [0.0; 3],
        max: [side; 3],
    };
    let mut m = FrictMat::default();
    m.friction_angle = fr.to_radians();
    let mut dem = Dem::new(
        &pk,
        &bbox,
        m,
        FrictMat::frictionless_wall(),
        DemParams {
            damping,
            ..DemParams::default()
        },
    )
    .unwrap();
    dem.start_compaction(CompactionParams {
        goal: -1e5,
        max_multiplier: mm,
        ..Default::default()
    });
    let t = std::time::Instant::now();
    for k in 0..60 {
        dem.run(500);
        let g = dem.radii()[0] / radii[0];
        let b = dem.bbox();
        let inner = porosity::region_porosity(&dem.to_packing(), &porosity::shrink(&b, 1.4 * g));
        println!(
            "{:6} unb {:.3e} mean {:.4e} box {:.4} inner {:.4} dt {:.3e} t {:.1}",
            dem.iteration(),
            dem.unbalanced_force(),
            dem.mean_stress(),
            dem.porosity(),
            inner,
            dem.dt(),
            t.elapsed().as_secs_f64()
        );
        let _ = k;
    }
}
