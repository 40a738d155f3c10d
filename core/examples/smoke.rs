use tetherdem::*;
fn main() {
    let oc: u8 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(2);
    let s = Scenario::for_condition(Scale::Reduced, &OperatingCondition::get(oc).unwrap());
    let path = "/tmp/reduced_bed.csv";
    let bed = match tetherdem::io::read_bed(std::path::Path::new(path)) {
        Ok(b) => b,
        Err(_) => {
            let b = tetherdem::bed::prepare_bed(&s, &mut |_| {}).unwrap().grains;
            tetherdem::io::write_bed(std::path::Path::new(path), &b).unwrap();
            b
        }
    };
    let mut r = tetherdem::run::Run::new(&s, &bed).unwrap();
    println!(
        "grains {} dt {:.3e} substeps {:?}",
        r.world.grains.len(),
        r.world.dt,
        r.world.tether.as_ref().map(|t| t.substeps)
    );
    let t0 = std::time::Instant::now();
    let dur: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(5.0);
    while r.world.time_s < dur {
        if let Err(e) = r.step() {
            println!("{e}");
            break;
        }
    }
    for smp in r.samples.iter().step_by(20) {
        println!(
            "{:.2} a {:.3} {:.3} {:.3} b {:.3} {:.3} {:.3} F {:.3e} {:.3e} c {} L {:.5}",
            smp.t_s,
            smp.pos[0].x,
            smp.pos[0].y,
            smp.pos[0].z,
            smp.pos[1].x,
            smp.pos[1].y,
            smp.pos[1].z,
            smp.force_n[0],
            smp.force_n[1],
            smp.tether_contacts,
            smp.tether_length_m
        );
    }
    println!(
        "wall {:.1} s for {:.1} s",
        t0.elapsed().as_secs_f64(),
        r.world.time_s
    );
}
