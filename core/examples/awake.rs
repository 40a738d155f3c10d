//! Scratch: awake fraction over time of one reduced or full condition.
use tetherdem::run::Run;
use tetherdem::{OperatingCondition, Scale, Scenario};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bed = tetherdem::io::read_bed(std::path::Path::new(&args[1])).unwrap();
    let scale = if args[2] == "full" {
        Scale::Full
    } else {
        Scale::Reduced
    };
    let oc: u8 = args[3].parse().unwrap();
    let dur: f64 = args[4].parse().unwrap();
    let mut s = Scenario::for_condition(scale, &OperatingCondition::get(oc).unwrap());
    s.duration_s = dur;
    if args.len() > 5 {
        s.sleep.enabled = args[5] == "1";
    }
    if args.len() > 6 {
        s.sleep.speed_m_s = args[6].parse().unwrap();
    }
    if args.len() > 7 {
        s.sleep.wake_acceleration_m_s2 = args[7].parse().unwrap();
    }
    let contacts = tetherdem::io::read_contacts(std::path::Path::new(&args[1]))
        .unwrap()
        .unwrap_or_default();
    let mut run = Run::with_contacts(&s, &bed, &contacts).unwrap();
    let t0 = std::time::Instant::now();
    let mut next = 0.0;
    while !run.finished() {
        run.step().unwrap();
        if run.world.time_s >= next {
            let g = &run.world.grains;
            let fast = g.vel.iter().filter(|v| v.length() > 1e-4).count() as f64 / g.len() as f64;
            let p = run.world.detectors[0].position();
            println!(
                "t={:.2} awake={:.4} fast1e-4={:.4} builds={} wall={:.1}s a=({:.5},{:.5},{:.5})",
                run.world.time_s,
                run.world.awake_fraction(),
                fast,
                run.world.neighbours.builds,
                t0.elapsed().as_secs_f64(),
                p.x,
                p.y,
                p.z
            );
            next += dur / 20.0;
        }
    }
}
