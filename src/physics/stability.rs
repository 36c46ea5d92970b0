//! Support polygon, stability margin and the moment ratio about the tipping edge.
//!
//! The support polygon is the convex hull of the four ground-contact points. The stability
//! margin is the signed distance from the effective weight point to the nearest edge (positive
//! inside). About that edge, each mass's normal weight acts at its own ground point; those inside
//! stabilise, those outside overturn, and the ratio of the two moments is what stability
//! standards compare with 1.

use glam::DVec2;
use serde::Serialize;

use super::mass::{ground_point_of, PointMass};
use super::model::WheelId;
use glam::DVec3;

/// An edge of the support polygon between two wheels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Edge {
    /// The wheel at one end.
    pub from: WheelId,
    /// The wheel at the other end.
    pub to: WheelId,
}

impl Edge {
    /// A name for people: `left side`, `rear`, `front`, `right side`, or the wheel pair.
    pub fn describe(&self) -> String {
        use WheelId::*;
        let pair = |a, b| (self.from == a && self.to == b) || (self.from == b && self.to == a);
        if pair(FrontLeft, RearLeft) {
            "left side".into()
        } else if pair(FrontRight, RearRight) {
            "right side".into()
        } else if pair(FrontLeft, FrontRight) {
            "front axle".into()
        } else if pair(RearLeft, RearRight) {
            "rear axle".into()
        } else {
            format!("{}-{}", self.from.name(), self.to.name())
        }
    }
}

/// The stability of one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// Signed distance from the weight point to the nearest edge (m), positive inside.
    pub margin_m: f64,
    /// The nearest edge: the one the truck would tip over.
    pub tipping_edge: Edge,
    /// Stabilising over overturning moment about the tipping edge; `None` when nothing
    /// overturns (every mass's ground point is inside that edge).
    pub moment_ratio: Option<f64>,
    /// Whether the weight point is outside the support polygon (margin below 0): the truck tips
    /// over that edge.
    pub rollover: bool,
}

/// The support polygon: hull vertices in counter-clockwise order (seen from above).
pub(crate) fn support_polygon(contacts: &[DVec2; 4]) -> Vec<(WheelId, DVec2)> {
    let mut pts: Vec<(WheelId, DVec2)> = WheelId::ALL
        .iter()
        .map(|&w| (w, contacts[w.index()]))
        .collect();
    pts.sort_by(|a, b| a.1.x.total_cmp(&b.1.x).then(a.1.y.total_cmp(&b.1.y)));
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    // Andrew's monotone chain: lower hull left to right, then upper hull right to left.
    let mut hull: Vec<(WheelId, DVec2)> = Vec::with_capacity(8);
    for pass in [pts.clone(), pts.iter().rev().copied().collect::<Vec<_>>()] {
        let start = hull.len();
        for p in pass {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2].1, hull[hull.len() - 1].1, p.1) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Signed distance from `p` to the line through `a`, `b` of a counter-clockwise polygon:
/// positive on the inside (left of a->b).
pub(crate) fn signed_distance_to_edge(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    (b - a).perp_dot(p - a) / (b - a).length()
}

/// The nearest edge of `hull` to `p` and the signed distance to it.
///
/// Inside a convex polygon the margin is the smallest distance to an edge line; outside it is
/// minus the distance to the polygon.
pub(crate) fn nearest_edge(hull: &[(WheelId, DVec2)], p: DVec2) -> (Edge, f64) {
    let n = hull.len();
    let edges = (0..n).map(|i| (hull[i], hull[(i + 1) % n]));
    let inside = edges
        .clone()
        .all(|(a, b)| signed_distance_to_edge(p, a.1, b.1) >= 0.0);
    // (edge, distance, whether the foot of the perpendicular lies on the edge)
    let mut best: Option<(Edge, f64, bool)> = None;
    for (a, b) in edges {
        let (d, foot_on_edge) = if inside {
            (signed_distance_to_edge(p, a.1, b.1), true)
        } else {
            let (d, on) = distance_to_segment(p, a.1, b.1);
            (-d, on)
        };
        let better = match best {
            None => true,
            Some((_, bd, bon)) => {
                if inside {
                    d < bd
                } else {
                    // Far away the distances to neighbouring edges round to the same number;
                    // the edge the point stands squarely in front of is then the nearer one.
                    d > bd || (d == bd && foot_on_edge && !bon)
                }
            }
        };
        if better {
            best = Some((Edge { from: a.0, to: b.0 }, d, foot_on_edge));
        }
    }
    let (edge, d, _) = best.expect("a hull of four wheels has edges");
    (edge, d)
}

/// Distance from `p` to the segment `ab`, and whether the foot of the perpendicular from `p`
/// lies on it (strictly between the ends).
fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> (f64, bool) {
    let ab = b - a;
    let t_line = (p - a).dot(ab) / ab.length_squared();
    let t = t_line.clamp(0.0, 1.0);
    let on_edge = t_line > 0.0 && t_line < 1.0;
    let v = p - (a + ab * t);
    let d = v.length();
    let d = if d.is_finite() {
        d
    } else {
        // x^2 + y^2 overflowed (a weight point beyond 1e154 m): the same length without it.
        v.x.hypot(v.y)
    };
    (d, on_edge)
}

/// Margin, tipping edge and moment ratio for weight point `p` and the individual masses.
pub(crate) fn assess(
    contacts: &[DVec2; 4],
    weight_point: DVec2,
    masses: &[PointMass],
    g_dir: DVec3,
) -> Stability {
    let hull = support_polygon(contacts);
    let (edge, margin_m) = nearest_edge(&hull, weight_point);
    let a = contacts[edge.from.index()];
    let b = contacts[edge.to.index()];
    let normal_g = -g_dir.z;
    let (mut stab, mut over) = (0.0, 0.0);
    for m in masses {
        let d = signed_distance_to_edge(ground_point_of(m.at_in_truck, g_dir), a, b);
        let moment = m.mass_kg * normal_g * d;
        if moment >= 0.0 {
            stab += moment;
        } else {
            over -= moment;
        }
    }
    let moment_ratio = (over > 0.0).then(|| stab / over);
    Stability {
        margin_m,
        tipping_edge: edge,
        moment_ratio,
        rollover: margin_m < 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> [DVec2; 4] {
        [
            DVec2::new(4.0, 1.0),
            DVec2::new(4.0, -1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.0, -1.0),
        ]
    }

    #[test]
    fn hull_of_a_rectangle_has_four_ccw_vertices() {
        let h = support_polygon(&rect());
        assert_eq!(h.len(), 4);
        let area: f64 = (0..4)
            .map(|i| h[i].1.perp_dot(h[(i + 1) % 4].1))
            .sum::<f64>()
            / 2.0;
        assert!((area - 8.0).abs() < 1e-12, "ccw area {area}");
    }

    #[test]
    fn margin_is_distance_to_nearest_edge_signed() {
        let h = support_polygon(&rect());
        let (e, d) = nearest_edge(&h, DVec2::new(2.0, 0.7));
        assert!((d - 0.3).abs() < 1e-12);
        assert_eq!(e.describe(), "left side");
        let (e, d) = nearest_edge(&h, DVec2::new(-0.5, 0.0));
        assert!((d + 0.5).abs() < 1e-12);
        assert_eq!(e.describe(), "rear axle");
    }

    #[test]
    fn a_weight_point_of_absurd_size_gives_a_finite_margin_and_the_right_edge() {
        let h = support_polygon(&rect());
        // x^2 overflows beyond 1.3e154 m; the margin is still the distance.
        for x in [1e200, 1e300, 1e307] {
            let (e, d) = nearest_edge(&h, DVec2::new(x, 0.5));
            assert!(
                d.is_finite() && (d + (x - 4.0)).abs() <= 1e-15 * x,
                "{x:e}: {d}"
            );
            assert_eq!(e.describe(), "front axle", "{x:e}");
            let (e, d) = nearest_edge(&h, DVec2::new(2.0, -x));
            assert!(d.is_finite() && d < 0.0, "{x:e}: {d}");
            assert_eq!(e.describe(), "right side", "{x:e}");
        }
    }

    #[test]
    fn moment_ratio_is_above_one_inside_and_below_outside() {
        let g = DVec3::NEG_Z;
        let truck = PointMass {
            mass_kg: 1000.0,
            at_in_truck: DVec3::new(2.0, 0.0, 1.0),
        };
        let load_at = |y: f64| PointMass {
            mass_kg: 500.0,
            at_in_truck: DVec3::new(2.0, y, 3.0),
        };
        // Combined point y = 500 y / 1500: inside for y < 3, outside for y > 3.
        for (y, stable) in [(2.9, true), (3.1, false)] {
            let m = [truck, load_at(y)];
            let p = DVec2::new(2.0, 500.0 * y / 1500.0);
            let s = assess(&rect(), p, &m, g);
            let r = s.moment_ratio.unwrap();
            assert_eq!(r > 1.0, stable, "y {y}: ratio {r}");
            assert_eq!(s.rollover, !stable);
            // Ratio from the closed form: 1000 * 1 / (500 (y - 1)).
            assert!((r - 1000.0 / (500.0 * (y - 1.0))).abs() < 1e-9);
        }
    }
}
