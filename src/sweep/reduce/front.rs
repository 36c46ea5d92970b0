//! The Pareto front of total rolling resistance (lower is better) against stability margin
//! (higher is better): an epsilon-Pareto archive with one pose at most per R_x column.

use serde::{Deserialize, Serialize};

/// A point of the Pareto front: low rolling resistance, high stability margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrontPoint {
    /// Total rolling resistance, N.
    pub rx_n: f64,
    /// Stability margin, m.
    pub margin_m: f64,
    /// The pose's flat index in the grid.
    pub index: u64,
}

/// Columns of the Pareto front: the R_x axis `[0, FRONT_COLUMNS * step)` is cut into this many
/// columns (the last one also takes everything above), and the front keeps at most one pose
/// per column.
pub(crate) const FRONT_COLUMNS: usize = 4096;

/// The column of a total rolling resistance.
#[inline(always)]
pub(crate) fn column_of(rx_n: f64, inv_step: f64) -> usize {
    ((rx_n * inv_step) as usize).min(FRONT_COLUMNS - 1)
}

/// The better representative of a column: larger margin, then smaller R_x, then smaller pose
/// index (a total order, so the choice does not depend on the order of the work).
#[inline(always)]
fn better(q: &FrontPoint, r: &FrontPoint) -> bool {
    q.margin_m > r.margin_m
        || (q.margin_m == r.margin_m
            && (q.rx_n < r.rx_n || (q.rx_n == r.rx_n && q.index < r.index)))
}

const NO_POINT: FrontPoint = FrontPoint {
    rx_n: f64::INFINITY,
    margin_m: f64::NEG_INFINITY,
    index: u64::MAX,
};

/// The front of column representatives: ascending columns, each kept only if its margin is
/// above every kept one before it (a representative of a lower column has a smaller R_x, so
/// one with no more margin is dominated).
fn front_of_columns<'p>(reps: impl Iterator<Item = &'p FrontPoint>) -> Vec<FrontPoint> {
    let mut out: Vec<FrontPoint> = Vec::new();
    for r in reps {
        if r.index == u64::MAX {
            continue;
        }
        if out.last().is_none_or(|l| r.margin_m > l.margin_m) {
            out.push(*r);
        }
    }
    out
}

/// The column front (an epsilon-Pareto archive in R_x) of any set of points.
pub(crate) fn column_front(points: &[FrontPoint], rx_step_n: f64) -> Vec<FrontPoint> {
    let inv = 1.0 / rx_step_n;
    let mut cols: std::collections::BTreeMap<usize, FrontPoint> = Default::default();
    for p in points {
        let c = column_of(p.rx_n, inv);
        let e = cols.entry(c).or_insert(NO_POINT);
        if better(p, e) {
            *e = *p;
        }
    }
    front_of_columns(cols.values())
}

/// The hot form of the column front.
#[derive(Debug, Clone)]
pub(crate) struct Front {
    pub(crate) inv_step: f64,
    /// Best pose of each column.
    rep: Vec<FrontPoint>,
    /// Largest representative margin of the columns below (non-decreasing).
    below: Vec<f64>,
    /// `max(below[c], rep[c].margin_m)`: a pose of column c with less margin changes nothing.
    pub(crate) gate: Vec<f64>,
}

impl Front {
    pub(crate) fn new(rx_step_n: f64) -> Front {
        Front {
            inv_step: 1.0 / rx_step_n,
            rep: vec![NO_POINT; FRONT_COLUMNS],
            below: vec![f64::NEG_INFINITY; FRONT_COLUMNS],
            gate: vec![f64::NEG_INFINITY; FRONT_COLUMNS],
        }
    }

    #[inline(always)]
    pub(crate) fn insert(&mut self, q: FrontPoint) {
        let c = column_of(q.rx_n, self.inv_step);
        // A pose dominated by a lower column's representative is never on the front, and
        // one with less margin than its column's representative never represents it.
        if !(q.margin_m >= self.gate[c]) || !better(&q, &self.rep[c]) {
            return;
        }
        let m = q.margin_m;
        self.rep[c] = q;
        if self.gate[c] < m {
            self.gate[c] = m;
        }
        for k in c + 1..FRONT_COLUMNS {
            if self.below[k] >= m {
                break;
            }
            self.below[k] = m;
            if self.gate[k] < m {
                self.gate[k] = m;
            }
        }
    }

    pub(crate) fn points(&self) -> Vec<FrontPoint> {
        front_of_columns(self.rep.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mk(&(r, m, i): &(f64, f64, u64)) -> FrontPoint {
        FrontPoint {
            rx_n: r,
            margin_m: m,
            index: i,
        }
    }

    fn hot_front(pts: &[FrontPoint], step: f64) -> Vec<FrontPoint> {
        let mut f = Front::new(step);
        for p in pts {
            f.insert(*p);
        }
        f.points()
    }

    #[test]
    fn front_keeps_only_non_dominated_points_whatever_the_order() {
        let pts: Vec<FrontPoint> = [
            (5.0, 0.1, 0),
            (4.0, 0.2, 1),
            (6.0, 0.5, 2),
            (4.0, 0.2, 3),
            (7.0, 0.4, 4),
            (3.0, 0.05, 5),
            (6.0, 0.5, 6),
        ]
        .iter()
        .map(mk)
        .collect();
        // Columns narrower than any gap between the points: the exact front.
        let step = 1e-3;
        let a = hot_front(&pts, step);
        let rev: Vec<FrontPoint> = pts.iter().rev().copied().collect();
        let b = hot_front(&rev, step);
        let idx: Vec<u64> = a.iter().map(|p| p.index).collect();
        assert_eq!(idx, vec![5, 1, 2]);
        assert_eq!(a, b);
        assert_eq!(column_front(&pts, step), a);
    }

    /// Random points with many ties and near-ties, split and merged in any order: the same
    /// front, which epsilon-dominates the exact front and holds no dominated point.
    #[test]
    fn column_front_is_order_free_bounded_and_covers_the_exact_front() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let step = 0.05;
        let pts: Vec<FrontPoint> = (0..4000u64)
            .map(|i| {
                // A curved trade-off with noise, rounded so that ties occur.
                let u = rnd();
                let rx = ((10.0 * u + rnd()) * 100.0).round() / 100.0;
                let m = ((u.sqrt() - 0.3 * rnd()) * 100.0).round() / 100.0;
                FrontPoint {
                    rx_n: rx,
                    margin_m: m,
                    index: i,
                }
            })
            .collect();
        let whole = hot_front(&pts, step);
        assert!(whole.len() > 5 && whole.len() <= FRONT_COLUMNS);
        // Split in three, merged in reverse order through column_front.
        let parts: Vec<Vec<FrontPoint>> = pts.chunks(1500).map(|c| hot_front(c, step)).collect();
        let mut merged = parts[2].clone();
        merged.extend_from_slice(&parts[1]);
        merged = column_front(&merged, step);
        merged.extend_from_slice(&parts[0]);
        merged = column_front(&merged, step);
        assert_eq!(merged, whole);
        // No point of the result dominates another; all are input points.
        for (k, p) in whole.iter().enumerate() {
            assert!(pts.contains(p));
            for (l, q) in whole.iter().enumerate() {
                if k != l {
                    assert!(
                        !(p.rx_n <= q.rx_n && p.margin_m >= q.margin_m),
                        "{p:?} {q:?}"
                    );
                }
            }
        }
        // Every exact Pareto point is within one column of R_x of a front point with at least
        // its margin.
        let exact: Vec<&FrontPoint> = pts
            .iter()
            .filter(|q| {
                !pts.iter().any(|p| {
                    p.rx_n <= q.rx_n
                        && p.margin_m >= q.margin_m
                        && (p.rx_n < q.rx_n || p.margin_m > q.margin_m)
                })
            })
            .collect();
        assert!(!exact.is_empty());
        for q in exact {
            assert!(
                whole
                    .iter()
                    .any(|p| p.margin_m >= q.margin_m && p.rx_n < q.rx_n + step),
                "{q:?} not covered"
            );
        }
    }
}
