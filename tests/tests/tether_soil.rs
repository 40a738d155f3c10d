//! The tether's geometry as scenario inputs and its contact with the soil: the new
//! fields refused out of range, a draped tether at rest on the bed before release,
//! a tether at the detectors' lowest points in the soil within a second, the soil's
//! force on the tether against the chain's momentum balance, its spells and mark, and
//! a recording's grain contacts per rod.

use tetherdem::bed::{prepare_bed, PreparedBed};
use tetherdem::params::{TetherGeometry, TetherShape};
use tetherdem::study::marks::{marks, MarkKind};
use tetherdem::study::replay::{Recorder, Replay, RunRecording};
use tetherdem::study::run::Run;
use tetherdem::world::drape::DRAPE_REST_S;
use tetherdem::{DVec3, OperatingCondition, Scale, Scenario};

/// OC 2 (tethered, Vx 0.3 m/s) of the calibrated preset, the page's live bed.
fn calibrated_oc2() -> Scenario {
    let oc = OperatingCondition::get(2).expect("OC 2 exists");
    Scenario::for_condition(Scale::Calibrated, &oc)
}

fn bed_of(s: &Scenario) -> PreparedBed {
    prepare_bed(s, &mut |_| {}).expect("the calibrated bed prepares")
}

/// A change to a scenario.
type Change = Box<dyn Fn(&mut Scenario)>;

/// Each new field out of its range is refused, naming the field and the range.
#[test]
fn tether_geometry_out_of_range_is_refused_naming_the_field() {
    let cases: Vec<(&str, Change)> = vec![
        (
            "tether.attach_below_equator_deg",
            Box::new(|s| s.tether.attach_below_equator_deg = 91.0),
        ),
        (
            "tether.attach_below_equator_deg",
            Box::new(|s| s.tether.attach_below_equator_deg = -1.0),
        ),
        (
            "tether.attach_below_equator_deg",
            Box::new(|s| s.tether.attach_below_equator_deg = f64::NAN),
        ),
        ("tether.slack_m", Box::new(|s| s.tether.slack_m = -0.01)),
        (
            "tether.slack_m",
            Box::new(|s| {
                s.tether.slack_m = s.tether.length_m;
                s.tether.initial_shape = TetherShape::Draped;
            }),
        ),
        (
            // At the lowest points the centres are (length − slack) apart: 0.35 m
            // of slack leaves 0.15 m, less than the two radii.
            "tether.slack_m",
            Box::new(|s| {
                s.tether.attach_below_equator_deg = 90.0;
                s.tether.slack_m = 0.35;
                s.tether.initial_shape = TetherShape::Arched;
            }),
        ),
        ("tether.initial_shape", Box::new(|s| s.tether.slack_m = 0.1)),
        (
            "tether.drape_damping_per_s",
            Box::new(|s| s.tether.drape_damping_per_s = -1.0),
        ),
        (
            "tether.drape_max_time_s",
            Box::new(|s| s.tether.drape_max_time_s = 0.0),
        ),
    ];
    for (field, set) in cases {
        let mut s = calibrated_oc2();
        set(&mut s);
        let e = s.validate().expect_err("out of range");
        println!("{e}");
        assert_eq!(e.field, field, "{e}");
        assert!(!e.allowed.is_empty());
    }
    // And the geometries measured are valid.
    for (angle, slack, shape) in [
        (0.0, 0.0, TetherShape::Straight),
        (90.0, 0.0, TetherShape::Straight),
        (90.0, 0.1, TetherShape::Draped),
        (0.0, 0.1, TetherShape::Draped),
        (45.0, 0.05, TetherShape::Arched),
    ] {
        let mut s = calibrated_oc2();
        s.tether.attach_below_equator_deg = angle;
        s.tether.slack_m = slack;
        s.tether.initial_shape = shape;
        s.validate().expect("valid geometry");
    }
}

/// Geometry of the attachments: at the lowest points with slack s the detectors'
/// centres are (L − s) apart, the ends sit r below the centres, and the tether
/// starts with every rod at its rest length L/N (no tension, so no start spike).
#[test]
fn attachments_at_the_lowest_points_set_the_spacing_and_start_free_of_tension() {
    let mut s = calibrated_oc2();
    s.tether.attach_below_equator_deg = 90.0;
    s.tether.slack_m = 0.1;
    s.tether.initial_shape = TetherShape::Arched;
    let bed = bed_of(&s);
    let run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("valid");
    let w = &run.world;
    let (a, b) = (w.detectors()[0].position(), w.detectors()[1].position());
    let t = w.tether().expect("tethered");
    let expect = s.tether.length_m - s.tether.slack_m;
    println!(
        "centres {:.9} m apart across the groove (expected {expect} m); end a {:.3e} m below a's centre",
        b.z - a.z,
        a.y - t.pos[0].y
    );
    assert!(((b.z - a.z) - expect).abs() < 1e-12);
    assert!((a.y - t.pos[0].y - s.detectors.radius_m).abs() < 1e-12);
    let rest = s.tether.length_m / s.tether.segments as f64;
    for p in t.pos.windows(2) {
        let l = (p[1] - p[0]).length();
        assert!(
            (l - rest).abs() < 1e-12 * rest,
            "rod {l} against rest {rest}"
        );
    }
    assert!((t.length() - s.tether.length_m).abs() < 1e-12);
}

/// The distance from `p` to the nearest grain's surface in `w` (m).
fn gap_to_grains(w: &tetherdem::World, p: DVec3) -> f64 {
    let g = w.grains();
    (0..g.len())
        .map(|i| (g.pos[i] - p).length() - g.radius[i])
        .fold(f64::INFINITY, f64::min)
}

/// A draped tether rests on the bed before release: after draping, every free node
/// is within a rod radius plus one grain radius of a grain's surface (the ends are
/// held by the detectors) and above the floor, grains carry it, and it came to rest
/// (the drape ends only when every node has been slower than the bed's rest speed
/// for a second); then every node moves with the detectors.
#[test]
fn a_draped_tether_rests_on_the_bed_before_release() {
    let mut s = calibrated_oc2();
    TetherGeometry::DrapedLowest.apply(&mut s.tether);
    let bed = bed_of(&s);
    let run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("drapes");
    let d = run.drape.expect("draped");
    let w = &run.world;
    assert_eq!(
        (w.time_s(), w.steps()),
        (0.0, 0),
        "the run starts after the drape"
    );
    let t = w.tether().expect("tethered");
    let (r_rod, r_grain) = (t.radius, 0.5 * s.grains.diameter_m);
    let mut worst: f64 = 0.0;
    let n = t.pos.len() - 1;
    for p in &t.pos[1..n] {
        worst = worst.max(gap_to_grains(w, *p));
        assert!(p.y > 0.0, "a node under the floor");
    }
    println!(
        "draped in {:.2} s ({} steps), {} grain–rod contacts; the free node farthest from a grain is {:.2} mm from its surface (limit {:.1} mm); the ends, held by the detectors, {:.1} and {:.1} mm",
        d.time_s,
        d.steps,
        d.contacts,
        1e3 * worst,
        1e3 * (r_rod + r_grain),
        1e3 * gap_to_grains(w, t.pos[0]),
        1e3 * gap_to_grains(w, t.pos[n])
    );
    assert!(worst <= r_rod + r_grain, "a node hangs above the bed");
    assert!(d.contacts > 0, "no grain carries the tether");
    assert!(d.time_s >= DRAPE_REST_S && d.time_s < s.tether.drape_max_time_s);
    // At rest before release: the run gives the nodes the detectors' velocity, so
    // their spread about it is what the drape left (below the rest speed).
    let v0 = DVec3::from_array(s.detectors.velocity_m_s);
    let spread = t.vel.iter().map(|v| (*v - v0).length()).fold(0.0, f64::max);
    assert!(
        spread < 1e-12,
        "nodes not moving with the detectors: {spread}"
    );
}

/// With its ends at the detectors' lowest points (straight, 5 mm above the grain
/// tops) the tether touches the soil within the first second, where the study's
/// equatorial tether never does in its first second.
#[test]
fn a_tether_at_the_lowest_points_touches_the_soil_within_a_second() {
    let mut s = calibrated_oc2();
    s.duration_s = 1.0;
    let bed = bed_of(&s);
    let first_touch = |s: &Scenario| {
        let mut run = Run::with_contacts(s, &bed.grains, &bed.contacts).expect("valid");
        run.advance(u64::MAX).expect("stable");
        let t = run.events.tether_summary();
        println!(
            "attachments {}° below the equator: first touch {:?} s, on the soil {:.1} % of the first second, soil impulse {:.3e} N·s",
            s.tether.attach_below_equator_deg,
            t.first_touch_s,
            100.0 * t.contact_share,
            t.impulse_n_s
        );
        t.first_touch_s
    };
    assert_eq!(
        first_touch(&s),
        None,
        "the equatorial tether touched the soil"
    );
    s.tether.attach_below_equator_deg = 90.0;
    let t = first_touch(&s).expect("the tether never touched the soil");
    assert!(t < 1.0);
}

/// Newton's second law for the chain as a whole: over every step, the change of the
/// free nodes' momentum equals the impulse of the soil on the tether, of gravity on
/// the free nodes, and of the detectors on its ends (minus the connection forces,
/// the tether's forces on them). Checked step by step on a draped tether dragged
/// through the soil, to 1e-6 of the largest impulse.
#[test]
fn the_soil_force_on_the_tether_closes_its_momentum_balance() {
    let mut s = calibrated_oc2();
    TetherGeometry::DrapedLowest.apply(&mut s.tether);
    let bed = bed_of(&s);
    let mut run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("drapes");
    let g = s.gravity();
    let momentum = |run: &Run| {
        let t = run.world.tether().expect("tethered");
        let mut p = DVec3::ZERO;
        let mut m = 0.0;
        for (v, &w) in t.vel.iter().zip(&t.inv_mass) {
            if w > 0.0 {
                p += *v / w;
                m += 1.0 / w;
            }
        }
        (p, m)
    };
    let dt = run.world.dt();
    let (mut worst, mut scale, mut soil_steps) = (0.0_f64, 0.0_f64, 0);
    for _ in 0..3000 {
        let (p0, m) = momentum(&run);
        run.step().expect("stable");
        let (p1, _) = momentum(&run);
        let t = run.world.tether().expect("tethered");
        let [fa, fb] = t.connection_force;
        let impulse = (t.soil_force + m * g - fa - fb) * dt;
        worst = worst.max((p1 - p0 - impulse).length());
        scale = scale.max(impulse.length()).max(t.soil_force.length() * dt);
        soil_steps += usize::from(t.touching > 0);
    }
    println!(
        "largest residual {worst:.3e} N·s against the largest impulse {scale:.3e} N·s, over 3000 steps, {soil_steps} with soil contact"
    );
    assert!(soil_steps > 100, "the tether hardly touched the soil");
    assert!(worst <= 1e-6 * scale, "momentum balance broken: {worst:e}");
}

/// The spells on the soil and the first-touch mark: a draped tether touches the soil
/// from the start; the events list the spells in order, each ending before the next
/// starts; the first-touch mark is at the first spell's start; the contact share
/// lies in (0, 1].
#[test]
fn the_tether_soil_spells_and_their_mark() {
    let mut s = calibrated_oc2();
    TetherGeometry::DrapedLowest.apply(&mut s.tether);
    s.duration_s = 2.0;
    let bed = bed_of(&s);
    let mut run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("drapes");
    run.advance(u64::MAX).expect("stable");
    let sum = run.events.tether_summary();
    let spells = &run.events.tether_soil;
    println!("{sum:?}\n{} spells", spells.len());
    assert!(sum.contact_share > 0.0 && sum.contact_share <= 1.0);
    assert_eq!(
        sum.first_touch_s,
        Some(0.0),
        "draped: on the soil from the start"
    );
    for w in spells.windows(2) {
        let end = w[0].t_end_s.expect("an earlier spell ended");
        assert!(end < w[1].t_start_s);
    }
    let m = marks(&run.events, &run.samples);
    let touch: Vec<_> = m
        .iter()
        .filter(|m| m.kind == MarkKind::TetherSoil)
        .collect();
    assert_eq!(touch.len(), 1);
    assert_eq!(touch[0].t_s, spells[0].t_start_s);
    let csv = run.events.csv();
    assert_eq!(
        csv.lines()
            .filter(|l| l.starts_with("tether,soil,"))
            .count(),
        spells.len()
    );
    // The last sample's split is that of the last step's connection forces: pull
    // ½|F_a − F_b| and push ½|F_a + F_b|, and F_a is their vector sum, so |F_a|
    // lies between their difference and their sum.
    let last = run.samples.last().expect("samples");
    let [fa, fb] = run.world.tether().expect("tethered").connection_force;
    assert_eq!(last.pull_between_n, 0.5 * (fa - fb).length());
    assert_eq!(last.soil_through_tether_n, 0.5 * (fa + fb).length());
    let (pull, push) = (last.pull_between_n, last.soil_through_tether_n);
    assert!((pull - push).abs() <= fa.length() * (1.0 + 1e-12) + 1e-15);
    assert!(fa.length() <= (pull + push) * (1.0 + 1e-12) + 1e-15);
    assert_eq!(last.force_n[0], fa.length());
}

/// A straight tether at the lowest points starts clear of the grains: the pair is
/// lifted until every rod is at least the start gap from every grain's surface (on
/// the reduced bed of seed 3, where a rod 5 mm over the grain under each detector
/// cut into a grain between them, a 29 % overlap at step 0), and the first steps run;
/// the study's tether needs no lift.
#[test]
fn a_tether_at_the_lowest_points_starts_clear_of_the_grains() {
    let oc = OperatingCondition::get(2).expect("OC 2 exists");
    let mut s = Scenario::for_condition(Scale::Reduced, &oc);
    s.bed.seed = 3;
    let bed = prepare_bed(&s, &mut |_| {}).expect("the reduced bed prepares");
    let clearance = |s: &Scenario| {
        let run = Run::with_contacts(s, &bed.grains, &bed.contacts).expect("valid");
        let t = run.world.tether().expect("tethered").clone();
        let worst = bed
            .grains
            .iter()
            .flat_map(|g| {
                t.pos.windows(2).map(move |w| {
                    let (_, q) = tetherdem::tether::closest_on_segment(w[0], w[1], g.pos);
                    (g.pos - q).length() - g.radius - t.radius
                })
            })
            .fold(f64::INFINITY, f64::min);
        (run, worst)
    };
    let (_, equator) = clearance(&s);
    s.tether.attach_below_equator_deg = 90.0;
    let (mut run, worst) = clearance(&s);
    let gap = s.detectors.start_gap_m;
    println!(
        "closest grain surface to the rods: {:.2} mm at the equators, {:.4} mm at the lowest points (start gap {:.1} mm)",
        1e3 * equator,
        1e3 * worst,
        1e3 * gap
    );
    assert!(equator > gap);
    assert!(
        worst >= gap * (1.0 - 1e-6),
        "a rod starts within the gap of a grain"
    );
    assert!(worst < gap * 1.01, "lifted more than needed");
    run.advance(200).expect("the first steps run");
}

/// `tether.initial_velocity = "rest"`: a draped tether lies still at the start while
/// the detectors come in at their initial velocity, and so does a straight one.
#[test]
fn a_tether_can_start_at_rest() {
    let mut s = calibrated_oc2();
    TetherGeometry::DrapedLowest.apply(&mut s.tether);
    s.tether.initial_velocity = tetherdem::params::TetherStart::Rest;
    let bed = bed_of(&s);
    let run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("drapes");
    let t = run.world.tether().expect("tethered");
    let n = t.pos.len() - 1;
    let fastest = t.vel[1..n].iter().map(|v| v.length()).fold(0.0, f64::max);
    println!("fastest free node at the start: {fastest:.3e} m/s");
    assert!(fastest < s.bed.rest_speed_m_s);
    let v = run.world.detectors()[0].velocity();
    assert_eq!(v, DVec3::from_array(s.detectors.velocity_m_s));
    // A straight tether at rest too: every node still, the detectors moving.
    for angle in [0.0, 90.0] {
        let mut s = calibrated_oc2();
        s.tether.attach_below_equator_deg = angle;
        s.tether.initial_velocity = tetherdem::params::TetherStart::Rest;
        let run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("valid");
        let t = run.world.tether().expect("tethered");
        assert!(
            t.vel.iter().all(|v| *v == DVec3::ZERO),
            "straight at {angle}°: {:?}",
            t.vel[1]
        );
        assert_eq!(
            run.world.detectors()[1].velocity(),
            DVec3::from_array(s.detectors.velocity_m_s)
        );
    }
}

/// The untethered twin of a run starts where the tethered run does, lift included:
/// the pair's start is set by the tether's geometry whether or not it is there.
#[test]
fn the_untethered_twin_starts_where_the_tethered_run_does() {
    let oc = OperatingCondition::get(2).expect("OC 2 exists");
    let mut s = Scenario::for_condition(Scale::Reduced, &oc);
    s.bed.seed = 3;
    s.tether.attach_below_equator_deg = 90.0;
    let bed = prepare_bed(&s, &mut |_| {}).expect("the reduced bed prepares");
    let start = |s: &Scenario| {
        let run = Run::with_contacts(s, &bed.grains, &bed.contacts).expect("valid");
        let d = run.world.detectors();
        [d[0].position(), d[1].position()]
    };
    let tethered = start(&s);
    s.tether.enabled = false;
    let untethered = start(&s);
    s.tether.attach_below_equator_deg = 0.0;
    let study = start(&s);
    println!(
        "start heights: tethered {:.4}/{:.4} m, untethered {:.4}/{:.4} m, the study's {:.4}/{:.4} m",
        tethered[0].y, tethered[1].y, untethered[0].y, untethered[1].y, study[0].y, study[1].y
    );
    assert_eq!(tethered, untethered);
    assert!(
        tethered[0].y > study[0].y,
        "the lowest-point tether needed a lift here"
    );
}

/// A recording keeps, frame by frame, the grains touching each rod of a tether
/// draped on the bed (what the page's replay draws as rods on the soil), equal to
/// the chain's own count at that step, through the file's bytes.
#[test]
fn a_recording_keeps_each_rods_grain_contacts_frame_by_frame() {
    let mut s = calibrated_oc2();
    s.duration_s = 1.0;
    TetherGeometry::DrapedLowest.apply(&mut s.tether);
    let bed = bed_of(&s);
    let mut run = Run::with_contacts(&s, &bed.grains, &bed.contacts).expect("valid");
    let mut rec = Recorder::new(&run.world);
    let mut counts = Vec::new();
    let rods = |w: &tetherdem::World| w.tether().map_or_else(Vec::new, |t| t.rod_touching.clone());
    rec.record(&run.world);
    counts.push(rods(&run.world));
    while !run.finished() {
        run.step().expect("stable");
        if rec.due(&run.world) {
            rec.record(&run.world);
            counts.push(rods(&run.world));
        }
    }
    let replay = Replay::pack(
        "touching",
        [s.groove.length_x_m, s.groove.width_z_m, s.bed.depth_m],
        s.grains.diameter_m,
        0.0,
        &[RunRecording {
            oc: 2,
            tethered: true,
            samples_csv: "t_s\n".into(),
            marks: Vec::new(),
            recorder: &rec,
        }],
    )
    .expect("packs");
    let back = Replay::from_bytes(&replay.to_bytes()).expect("reads back");
    let frames = &back.runs[0].frames;
    let recorded: Vec<Vec<u16>> = frames.iter().map(|f| f.touching.clone()).collect();
    let touching = recorded.iter().filter(|c| c.iter().any(|&n| n > 0)).count();
    println!(
        "{} frames, {touching} with a rod on the soil; contacts per frame {:?}",
        frames.len(),
        recorded
            .iter()
            .map(|c| c.iter().map(|&n| n as u32).sum::<u32>())
            .collect::<Vec<_>>()
    );
    assert_eq!(recorded, counts, "the frames' contacts are the chain's");
    assert!(touching > 0, "no frame has the tether on the soil");
}
