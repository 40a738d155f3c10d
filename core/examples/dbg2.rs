use tetherdem::*;
fn main() {
    let s = Scenario::for_condition(Scale::Reduced, &OperatingCondition::get(1).unwrap());
    let bed = tetherdem::io::read_bed(std::path::Path::new("/tmp/reduced_bed.csv")).unwrap();
    let mut w = World::new(&s, &bed).unwrap();
    for k in 0..1500 {
        w.step().unwrap();
        let d = &w.detectors[0];
        if k % 50 == 0 {
            println!(
                "t {:.3} y {:.4} vy {:.4} vx {:.4} ke_det {:.4e} ke_all {:.4e} ncont {}",
                w.time_s,
                d.position().y,
                d.velocity().y,
                d.velocity().x,
                d.kinetic_energy(),
                w.kinetic_energy(),
                w.detector_history[0].grains.len()
            );
        }
    }
}
