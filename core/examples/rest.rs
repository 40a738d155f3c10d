//! Scratch: prepare a bed, then leave it alone with sleeping off and report the largest move.
use tetherdem::bed::prepare_bed;
use tetherdem::{Scale, Scenario, World};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scale = if args[1] == "full" {
        Scale::Full
    } else {
        Scale::Reduced
    };
    let mut s = Scenario::preset(scale);
    if args.len() > 2 && args[2] != "0" {
        let side: f64 = args[2].parse().unwrap();
        s.groove.length_x_m = side;
        s.groove.width_z_m = side;
    }
    let hold: f64 = if args.len() > 3 {
        args[3].parse().unwrap()
    } else {
        20.0
    };
    s.detectors.enabled = false;
    s.tether.enabled = false;
    let t0 = std::time::Instant::now();
    let mut last = 0.0;
    let bed = prepare_bed(&s, &mut |t| {
        if t - last > 0.5 {
            last = t;
            eprintln!("  prep t={t:.2} wall={:.1}", t0.elapsed().as_secs_f64());
        }
    })
    .unwrap();
    let prep_wall = t0.elapsed().as_secs_f64();
    let top = tetherdem::bed::surface_height(&bed.grains);
    let d = 2.0 * s.grains.diameter_m;
    let phi = tetherdem::bed::packing_fraction(
        &bed.grains,
        tetherdem::DVec3::new(d, 0.0, d),
        tetherdem::DVec3::new(s.groove.length_x_m - d, top - d, s.groove.width_z_m - d),
    );
    println!("grains={} prep_sim={:.2}s deposit_end={:.2}s settled={} prep_wall={:.1}s packing={:.4} top={:.4}", bed.grains.len(), bed.prep_time_s, bed.deposit_time_s, bed.settled, prep_wall, phi, top);
    s.sleep.enabled = false;
    let mut w = World::new(&s, &bed.grains).unwrap();
    let start = w.grains.pos.clone();
    let steps = (hold / w.dt).ceil() as u64;
    for k in 0..steps {
        w.step().unwrap();
        if (k + 1) % (steps / 4) == 0 {
            let mv: Vec<f64> = w
                .grains
                .pos
                .iter()
                .zip(&start)
                .map(|(a, b)| (*a - *b).length())
                .collect();
            let max = mv.iter().cloned().fold(0.0, f64::max);
            let n01 = mv.iter().filter(|&&m| m > 1e-4).count();
            let i = mv
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap()
                .0;
            println!(
                "t={:.1} max_move={:.3e} m (grain {} at {:?}) n>0.1mm={} maxspeed={:.2e}",
                w.time_s,
                max,
                i,
                w.grains.pos[i],
                n01,
                w.grains.vel.iter().map(|v| v.length()).fold(0.0, f64::max)
            );
        }
    }
}
