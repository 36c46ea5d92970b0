//! Safety events along an animation: wheel lift-off and touch-down, the stability margin falling
//! below its threshold, rollover, loss of lateral or longitudinal mobility, immobilised wheels.
//!
//! [`EventDetector`] is fed one solved frame at a time and reports transitions, so it needs no
//! memory of the whole run. A state that is already bad at the first frame is reported there.
//!
//! Once the truck has rolled over, the static model goes on solving the poses as if it still
//! stood on its wheels; what it reports after that (the rollover ending, wheels touching down,
//! margins) is what would have happened had the truck not tipped. Every event at a frame after
//! the first rollover is therefore marked [`Event::hypothetical`], and its message starts with
//! [`HYPOTHETICAL_PREFIX`], so that the event list, the on-frame banner and the review page all
//! say so.

use serde::Serialize;

use crate::physics::{PoseResult, WheelId};

/// What changed between two frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A wheel left the ground.
    LiftOff,
    /// A wheel came back down.
    TouchDown,
    /// The stability margin fell below the threshold.
    MarginLow,
    /// The margin rose back above the threshold.
    MarginRecovered,
    /// The truck rolled over (no static equilibrium).
    Rollover,
    /// Static equilibrium again.
    RolloverEnded,
    /// The lateral mobility margin fell below 1.
    LateralMobilityLost,
    /// It rose back to 1 or more.
    LateralMobilityRegained,
    /// The longitudinal mobility margin fell below 1.
    LongitudinalMobilityLost,
    /// It rose back to 1 or more.
    LongitudinalMobilityRegained,
    /// A wheel sank past its limit.
    Immobilised,
    /// The wheel came back within its limit.
    Freed,
}

impl EventKind {
    /// Whether the event makes things worse (drawn as a warning banner).
    pub fn is_hazard(self) -> bool {
        matches!(
            self,
            EventKind::LiftOff
                | EventKind::MarginLow
                | EventKind::Rollover
                | EventKind::LateralMobilityLost
                | EventKind::LongitudinalMobilityLost
                | EventKind::Immobilised
        )
    }
}

/// How the message of a hypothetical event begins.
pub const HYPOTHETICAL_PREFIX: &str = "hypothetical, had the truck not tipped: ";

/// One event, as `events.json` writes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// The frame it happened at, from 0.
    pub frame: usize,
    /// Time on the animation clock, s.
    pub time_s: f64,
    /// What changed.
    pub kind: EventKind,
    /// The wheel concerned, for wheel events.
    pub wheel: Option<&'static str>,
    /// The stability margin at that frame, m.
    pub stability_margin_m: f64,
    /// The event as a sentence (with the hypothetical prefix after a rollover).
    pub message: String,
    /// The truck rolled over at an earlier frame: this is what the static model says had it not
    /// tipped, not what happens to a truck on its side.
    pub hypothetical: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    in_contact: [bool; 4],
    immobilised: [bool; 4],
    margin_low: bool,
    rollover: bool,
    lateral_lost: bool,
    longitudinal_lost: bool,
}

impl State {
    fn of(r: &PoseResult, threshold_m: f64) -> Self {
        Self {
            in_contact: r.wheels.each_ref().map(|w| w.in_contact),
            immobilised: r.wheels.each_ref().map(|w| w.tire.immobilised),
            margin_low: r.stability.margin_m < threshold_m,
            rollover: r.rollover,
            lateral_lost: r.lateral_margin.is_some_and(|m| m < 1.0),
            longitudinal_lost: r.longitudinal_margin.is_some_and(|m| m < 1.0),
        }
    }

    /// The state before the first frame: everything fine.
    const GOOD: State = State {
        in_contact: [true; 4],
        immobilised: [false; 4],
        margin_low: false,
        rollover: false,
        lateral_lost: false,
        longitudinal_lost: false,
    };
}

/// Streams frames, reports transitions.
#[derive(Debug, Clone)]
pub struct EventDetector {
    threshold_m: f64,
    prev: State,
    /// The frame of the first rollover, once there was one.
    tipped_at: Option<usize>,
}

impl EventDetector {
    /// A detector that reports a low margin below `margin_threshold_m` m, before any frame.
    pub fn new(margin_threshold_m: f64) -> Self {
        Self {
            threshold_m: margin_threshold_m,
            prev: State::GOOD,
            tipped_at: None,
        }
    }

    /// The events between the previous frame's state and this one's (`r`, solved at `frame` and
    /// `time_s`); before the first frame the state is all good (wheels down, margins met).
    pub fn step(&mut self, frame: usize, time_s: f64, r: &PoseResult) -> Vec<Event> {
        let now = State::of(r, self.threshold_m);
        let prev = std::mem::replace(&mut self.prev, now);
        let mut out = Vec::new();
        let margin = r.stability.margin_m;
        let hypothetical = self.tipped_at.is_some_and(|f| f < frame);
        if now.rollover && self.tipped_at.is_none() {
            self.tipped_at = Some(frame);
        }
        let mut push = |kind, wheel: Option<WheelId>, message: String| {
            out.push(Event {
                frame,
                time_s,
                kind,
                wheel: wheel.map(|w| w.name()),
                stability_margin_m: margin,
                message: if hypothetical {
                    format!("{HYPOTHETICAL_PREFIX}{message}")
                } else {
                    message
                },
                hypothetical,
            })
        };
        // During a rollover the contact flags describe the tipping edge, not lift-off.
        if !now.rollover && !prev.rollover {
            for w in WheelId::ALL {
                let i = w.index();
                if prev.in_contact[i] && !now.in_contact[i] {
                    push(
                        EventKind::LiftOff,
                        Some(w),
                        format!("{} wheel lifts off", w.name()),
                    );
                } else if !prev.in_contact[i] && now.in_contact[i] {
                    push(
                        EventKind::TouchDown,
                        Some(w),
                        format!("{} wheel back on the ground", w.name()),
                    );
                }
            }
        }
        for w in WheelId::ALL {
            let i = w.index();
            if !prev.immobilised[i] && now.immobilised[i] {
                push(
                    EventKind::Immobilised,
                    Some(w),
                    format!(
                        "{} wheel immobilised (sinkage beyond the model's range)",
                        w.name()
                    ),
                );
            } else if prev.immobilised[i] && !now.immobilised[i] {
                push(
                    EventKind::Freed,
                    Some(w),
                    format!("{} wheel no longer immobilised", w.name()),
                );
            }
        }
        let edge = r.stability.tipping_edge.describe();
        match (prev.rollover, now.rollover) {
            (false, true) => push(
                EventKind::Rollover,
                None,
                format!("ROLLOVER over the {edge} edge"),
            ),
            (true, false) => push(
                EventKind::RolloverEnded,
                None,
                "weight point back inside the support polygon".into(),
            ),
            _ => {}
        }
        match (prev.margin_low, now.margin_low) {
            (false, true) if !now.rollover => push(
                EventKind::MarginLow,
                None,
                format!(
                    "stability margin {margin:.3} m below {:.3} m ({edge} edge)",
                    self.threshold_m
                ),
            ),
            (true, false) => push(
                EventKind::MarginRecovered,
                None,
                format!("stability margin back to {margin:.3} m"),
            ),
            _ => {}
        }
        match (prev.lateral_lost, now.lateral_lost) {
            (false, true) => push(
                EventKind::LateralMobilityLost,
                None,
                format!(
                    "side skid: lateral margin {:.3}",
                    r.lateral_margin.unwrap_or(0.0)
                ),
            ),
            (true, false) => push(
                EventKind::LateralMobilityRegained,
                None,
                "lateral margin back above 1".into(),
            ),
            _ => {}
        }
        match (prev.longitudinal_lost, now.longitudinal_lost) {
            (false, true) => push(
                EventKind::LongitudinalMobilityLost,
                None,
                format!(
                    "wheels slip: longitudinal margin {:.3}",
                    r.longitudinal_margin.unwrap_or(0.0)
                ),
            ),
            (true, false) => push(
                EventKind::LongitudinalMobilityRegained,
                None,
                "longitudinal margin back above 1".into(),
            ),
            _ => {}
        }
        out
    }
}
