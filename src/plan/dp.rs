//! Exact dynamic programming over stages x lattice poses, and the brute force it must equal.
//!
//! A plan is a sequence of rest points `(stage, pose)` from stage 0 to the last stage, joined
//! by moves ([`super::lattice::Moves`]); a move of `n` stages passes `n - 1` stage points and
//! `n` half-stage points strictly between its ends ([`Problem::inner`]). Every point counts:
//! its energy and margin enter the objective, its flags the constraints.
//!
//! - [`additive`]: least sum of a per-point cost, every point feasible (flags clear, score at
//!   least a floor); `relaxed` counts the infeasible points instead of refusing them and
//!   minimises (count, cost) lexicographically (the best infeasible plan). Both are exact:
//!   the sums are over the points of a path, and (count, cost) pairs add and order
//!   compatibly.
//! - [`bottleneck`]: the largest least score (the margins the goal counts) over a path of
//!   feasible points.
//!
//! Memory: the values of the last `max_stages + 1` stages (a ring) and one `u16` back-pointer
//! (the move's offset index) per stage and pose.

use rayon::prelude::*;

/// One point of a plan as the objective sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// Work against the rolling resistance and the grade over the point's share of the route (J).
    pub energy_j: f64,
    /// The stability margin (m): the weighted goal's margin.
    pub margin_m: f64,
    /// The max-margin goal's score of the point (`fast::Margins::score`): the stability
    /// margin (m) by default, else the least of the chosen margins, normalised.
    pub score: f64,
    /// The route length the point stands for (m); 0 for a half-stage point.
    pub weight_m: f64,
    /// The constraint flags broken (`fast::flag`); 0: feasible.
    pub flags: u8,
}

/// What the DP needs of a plan's model.
pub trait Problem: Sync {
    /// Stages of the plan.
    fn n_stages(&self) -> usize;
    /// Poses in the lattice.
    fn n_poses(&self) -> usize;
    /// Move offsets per stage (offset 0 the hold).
    fn n_deltas(&self) -> usize;
    /// The move into `to` by offset `d` that ends at stage `k`: `(from, stages)`, if allowed.
    fn move_into(&self, k: usize, to: usize, d: usize) -> Option<(usize, usize)>;
    /// Pose `p` at stage `k`.
    fn rest(&self, k: usize, p: usize) -> Cost;
    /// The points strictly inside the move into `to` by `d` ending at stage `k`.
    fn inner(&self, k: usize, to: usize, d: usize, f: &mut dyn FnMut(Cost));
    /// The most stages a move takes.
    fn max_stages(&self) -> usize;
}

/// A plan on the lattice: rest points, stage 0 first and the last stage last.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// `(stage, pose, offset index of the move that arrives here)`; offset 0 at stage 0.
    pub rest: Vec<(usize, usize, usize)>,
}

impl Path {
    /// Holding one pose at every stage.
    pub fn hold(n_stages: usize, pose: usize) -> Path {
        Path {
            rest: (0..n_stages).map(|k| (k, pose, 0)).collect(),
        }
    }

    /// Every point of the path, in order.
    pub fn points(&self, pr: &dyn Problem, f: &mut dyn FnMut(Cost)) {
        for (i, &(k, p, d)) in self.rest.iter().enumerate() {
            if i > 0 {
                pr.inner(k, p, d, f);
            }
            f(pr.rest(k, p));
        }
    }
}

const NONE: u16 = u16::MAX;

/// The hard/relaxed value of a point under `cost` with score floor `floor_m`:
/// `None` where a hard plan cannot pass.
#[inline]
fn point_value(
    c: &Cost,
    cost: &dyn Fn(&Cost) -> f64,
    floor_m: f64,
    relaxed: bool,
) -> Option<(u32, f64)> {
    let bad = c.flags != 0 || !(c.score >= floor_m);
    match (bad, relaxed) {
        (true, false) => None,
        (b, _) => Some((b as u32, cost(c))),
    }
}

#[inline]
fn better(a: (u32, f64), b: (u32, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// The best plan and its value `(infeasible points, summed cost)`, or `None` if no plan
/// passes (never with `relaxed`). `progress` is called once per stage.
pub fn additive(
    pr: &dyn Problem,
    cost: &(dyn Fn(&Cost) -> f64 + Sync),
    floor_m: f64,
    relaxed: bool,
    progress: &(dyn Fn() + Sync),
) -> Option<(Path, (u32, f64))> {
    let (n, p, nd) = (pr.n_stages(), pr.n_poses(), pr.n_deltas());
    let ring = pr.max_stages() + 1;
    const INF: (u32, f64) = (u32::MAX, f64::INFINITY);
    let mut v: Vec<Vec<(u32, f64)>> = vec![vec![INF; p]; ring];
    let mut back: Vec<u16> = vec![NONE; n * p];
    for (q, val) in v[0].iter_mut().enumerate() {
        if let Some(x) = point_value(&pr.rest(0, q), cost, floor_m, relaxed) {
            *val = x;
            back[q] = 0;
        }
    }
    progress();
    for k in 1..n {
        let row: Vec<((u32, f64), u16)> = (0..p)
            .into_par_iter()
            .map(|to| {
                let Some(here) = point_value(&pr.rest(k, to), cost, floor_m, relaxed) else {
                    return (INF, NONE);
                };
                let mut best = (INF, NONE);
                for d in 0..nd {
                    let Some((from, s)) = pr.move_into(k, to, d) else {
                        continue;
                    };
                    if s > k {
                        continue;
                    }
                    let start = v[(k - s) % ring][from];
                    if start.0 == u32::MAX {
                        continue;
                    }
                    let mut acc = Some((start.0 + here.0, start.1 + here.1));
                    pr.inner(k, to, d, &mut |c| {
                        acc = match (acc, point_value(&c, cost, floor_m, relaxed)) {
                            (Some(a), Some(x)) => Some((a.0 + x.0, a.1 + x.1)),
                            _ => None,
                        };
                    });
                    if let Some(a) = acc {
                        if better(a, best.0) {
                            best = (a, d as u16);
                        }
                    }
                }
                best
            })
            .collect();
        let slot = &mut v[k % ring];
        for (to, (val, d)) in row.into_iter().enumerate() {
            slot[to] = val;
            back[k * p + to] = d;
        }
        progress();
    }
    let last = &v[(n - 1) % ring];
    let (mut best_p, mut best) = (usize::MAX, INF);
    for (q, &x) in last.iter().enumerate() {
        if x.0 != u32::MAX && better(x, best) {
            best = x;
            best_p = q;
        }
    }
    if best_p == usize::MAX {
        return None;
    }
    Some((trace(pr, &back, n - 1, best_p), best))
}

/// The plan with the largest least score over its points (all feasible), and that score.
pub fn bottleneck(pr: &dyn Problem, progress: &(dyn Fn() + Sync)) -> Option<(Path, f64)> {
    let (n, p, nd) = (pr.n_stages(), pr.n_poses(), pr.n_deltas());
    let ring = pr.max_stages() + 1;
    let val = |c: &Cost| {
        if c.flags == 0 {
            c.score
        } else {
            f64::NEG_INFINITY
        }
    };
    let mut v: Vec<Vec<f64>> = vec![vec![f64::NEG_INFINITY; p]; ring];
    let mut back: Vec<u16> = vec![NONE; n * p];
    for q in 0..p {
        v[0][q] = val(&pr.rest(0, q));
        back[q] = 0;
    }
    progress();
    for k in 1..n {
        let row: Vec<(f64, u16)> = (0..p)
            .into_par_iter()
            .map(|to| {
                let here = val(&pr.rest(k, to));
                if here == f64::NEG_INFINITY {
                    return (here, NONE);
                }
                let mut best = (f64::NEG_INFINITY, NONE);
                for d in 0..nd {
                    let Some((from, s)) = pr.move_into(k, to, d) else {
                        continue;
                    };
                    if s > k {
                        continue;
                    }
                    let mut acc = v[(k - s) % ring][from].min(here);
                    if !(acc > best.0) {
                        continue;
                    }
                    pr.inner(k, to, d, &mut |c| acc = acc.min(val(&c)));
                    if acc > best.0 {
                        best = (acc, d as u16);
                    }
                }
                best
            })
            .collect();
        let slot = &mut v[k % ring];
        for (to, (x, d)) in row.into_iter().enumerate() {
            slot[to] = x;
            back[k * p + to] = d;
        }
        progress();
    }
    let last = &v[(n - 1) % ring];
    let (mut best_p, mut best) = (usize::MAX, f64::NEG_INFINITY);
    for (q, &x) in last.iter().enumerate() {
        if x > best {
            best = x;
            best_p = q;
        }
    }
    (best_p != usize::MAX).then(|| (trace(pr, &back, n - 1, best_p), best))
}

fn trace(pr: &dyn Problem, back: &[u16], mut k: usize, mut q: usize) -> Path {
    let p = pr.n_poses();
    let mut rest = Vec::new();
    while k > 0 {
        let d = back[k * p + q] as usize;
        let (from, s) = pr.move_into(k, q, d).expect("a stored move exists");
        rest.push((k, q, d));
        k -= s;
        q = from;
    }
    rest.push((0, q, 0));
    rest.reverse();
    Path { rest }
}

/// The additive value of a path (as [`additive`] sums it), `None` where a hard plan fails.
pub fn path_additive(
    pr: &dyn Problem,
    path: &Path,
    cost: &dyn Fn(&Cost) -> f64,
    floor_m: f64,
    relaxed: bool,
) -> Option<(u32, f64)> {
    let mut acc = Some((0u32, 0.0));
    path.points(pr, &mut |c| {
        acc = match (acc, point_value(&c, cost, floor_m, relaxed)) {
            (Some(a), Some(x)) => Some((a.0 + x.0, a.1 + x.1)),
            _ => None,
        };
    });
    acc
}

/// The least score over a path's points (minus infinity if one is infeasible).
pub fn path_bottleneck(pr: &dyn Problem, path: &Path) -> f64 {
    let mut m = f64::INFINITY;
    path.points(pr, &mut |c| {
        m = m.min(if c.flags == 0 {
            c.score
        } else {
            f64::NEG_INFINITY
        })
    });
    m
}

/// Every plan on the lattice, each handed to `f` (small problems only: tests).
pub fn for_each_path(pr: &dyn Problem, f: &mut dyn FnMut(&Path)) {
    fn go(pr: &dyn Problem, path: &mut Path, f: &mut dyn FnMut(&Path)) {
        let &(k, at, _) = path.rest.last().expect("a start");
        let last = pr.n_stages() - 1;
        if k == last {
            f(path);
            return;
        }
        for end in k + 1..=(k + pr.max_stages()).min(last) {
            for to in 0..pr.n_poses() {
                for d in 0..pr.n_deltas() {
                    if pr.move_into(end, to, d) == Some((at, end - k)) {
                        path.rest.push((end, to, d));
                        go(pr, path, f);
                        path.rest.pop();
                    }
                }
            }
        }
    }
    for p in 0..pr.n_poses() {
        let mut path = Path {
            rest: vec![(0, p, 0)],
        };
        go(pr, &mut path, f);
    }
}
