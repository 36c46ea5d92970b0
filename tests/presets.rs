//! Each safety preset shows the case it is named for, found by the event detector along its own
//! animation.

use boomsim::events::{EventDetector, EventKind};
use boomsim::physics::solve_pose;
use boomsim::scenario;

fn events_of(name: &str) -> Vec<boomsim::events::Event> {
    let s = scenario::load(name, &[]).unwrap_or_else(|e| panic!("{e}"));
    let mut det = EventDetector::new(s.safety.margin_threshold_m());
    let fps = 10.0;
    let n = (s.animation.duration_s() * fps).round() as usize;
    let mut all = Vec::new();
    for f in 0..=n {
        let t = f as f64 / fps;
        let r = solve_pose(&s.machine, &s.animation.pose_at(t)).expect("solve");
        all.extend(det.step(f, t, &r));
    }
    all
}

fn kinds(ev: &[boomsim::events::Event]) -> Vec<EventKind> {
    ev.iter().map(|e| e.kind).collect()
}

#[test]
fn side_slope_rollover_rolls_over() {
    let ev = events_of("side-slope-rollover");
    let k = kinds(&ev);
    assert!(k.contains(&EventKind::Rollover), "{ev:#?}");
    let first = ev.iter().find(|e| e.kind == EventKind::Rollover).unwrap();
    assert!(first.message.contains("left side"), "{}", first.message);
    // The warning comes first: the margin falls below the threshold before the truck tips.
    let low = ev
        .iter()
        .position(|e| e.kind == EventKind::MarginLow)
        .expect("margin-low event");
    let roll = ev
        .iter()
        .position(|e| e.kind == EventKind::Rollover)
        .unwrap();
    assert!(low < roll);
}

#[test]
fn liftoff_lifts_a_wheel_without_rolling_over() {
    let ev = events_of("liftoff");
    let k = kinds(&ev);
    assert!(k.contains(&EventKind::LiftOff), "{ev:#?}");
    assert!(!k.contains(&EventKind::Rollover), "{ev:#?}");
    let lift = ev.iter().find(|e| e.kind == EventKind::LiftOff).unwrap();
    assert_eq!(lift.wheel, Some("rear_right"));
}

#[test]
fn soft_soil_traction_loses_traction() {
    let ev = events_of("soft-soil-traction");
    let k = kinds(&ev);
    assert!(k.contains(&EventKind::LongitudinalMobilityLost), "{ev:#?}");
    assert!(!k.contains(&EventKind::Rollover));
    // At the start (boom over the rear) the truck could climb.
    assert!(ev
        .iter()
        .all(|e| e.kind != EventKind::LongitudinalMobilityLost || e.frame > 0));
}

#[test]
fn safe_morphing_stays_safe() {
    let ev = events_of("safe-morphing");
    let hazards: Vec<_> = ev.iter().filter(|e| e.kind.is_hazard()).collect();
    assert!(hazards.is_empty(), "{hazards:#?}");
}

#[test]
#[ignore]
fn print_events() {
    for p in [
        "side-slope-rollover",
        "liftoff",
        "soft-soil-traction",
        "safe-morphing",
    ] {
        for e in events_of(p) {
            println!("{p} {:5.1}s {:?} {}", e.time_s, e.kind, e.message);
        }
    }
}

#[test]
fn every_preset_loads_without_a_warning() {
    for (name, _) in scenario::PRESETS {
        let s = scenario::load(name, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty(), "{name}: {:?}", s.warnings);
    }
}

#[test]
fn every_soil_of_wongs_table_is_accepted_without_a_warning() {
    for p in boomsim::scenario::soils::PRESETS {
        let set = format!("soil.preset={}", p.name);
        let s = scenario::load("paper-fig4", &[set]).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty(), "{}: {:?}", p.name, s.warnings);
        // Written out field by field, the same numbers pass the ranges too.
        let sets: Vec<String> = [
            format!("soil.n={}", p.n),
            format!("soil.kc_kn_per_m_n1={}", p.kc_kn_per_m_n1),
            format!("soil.kphi_kn_per_m_n2={}", p.kphi_kn_per_m_n2),
            format!("soil.cohesion_kpa={}", p.cohesion_kpa),
            format!("soil.friction_angle_deg={}", p.friction_angle_deg),
            format!("soil.unit_weight_kn_per_m3={}", p.unit_weight_kn_per_m3),
        ]
        .into();
        let s = scenario::load("paper-fig4", &sets).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty(), "{}: {:?}", p.name, s.warnings);
    }
}
