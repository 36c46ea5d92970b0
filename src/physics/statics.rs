//! Static wheel normal reactions of a compliant rigid frame on four one-sided supports.
//!
//! Each support is a vertical spring (tire and suspension in series). The frame is a rigid
//! plane, so the compressions are `w_i = w0 + s_x x_i + s_y y_i`, `R_i = k_i w_i`. Equilibrium
//! with the normal weight `W` acting at the effective weight point `(x_g, y_g)` gives, for the
//! wheels in contact, the 3x3 linear system
//!
//! ```text
//! [ Σk    Σkx   Σky  ] [w0 ]   [ W     ]
//! [ Σkx   Σkx²  Σkxy ] [s_x] = [ W x_g ]
//! [ Σky   Σkxy  Σky² ] [s_y]   [ W y_g ]
//! ```
//!
//! Contact is one-sided: of the five contact sets (all four, or any three) the answer is the one
//! whose reactions are all >= 0 and whose lifted wheel has w <= 0 on the solved plane
//! ([`solve_exact`]). [`solve_by_removal`] finds it the other way (drop the most negative wheel,
//! re-solve); a test compares the two. With three supports the reactions no longer depend on the
//! stiffnesses: they are the barycentric weights of the weight point in the triangle.
//!
//! On warped ground (MODEL.md section 8) each support's ground point stands `e_i` above the
//! fitted plane, so `w_i = w0 + s_x x_i + s_y y_i + e_i`; the matrix is unchanged and the
//! offsets move to the right-hand side (`solve_set_offset`, `solve_exact_offset`). The
//! functions without offsets are these with `e = 0`, bit for bit.

use glam::{DMat3, DVec2, DVec3};

use super::model::WheelId;
use super::num::Sig;

/// One support: contact point in the ground plane and its vertical stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Contact point in the ground plane, m (truck frame x, y).
    pub at: DVec2,
    /// Vertical stiffness of the support (tire and suspension in series), N/m (> 0).
    pub stiffness_n_per_m: f64,
}

/// The solved reactions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reactions {
    /// Normal load of each support, N (0 when lifted off), in [`WheelId::ALL`] order.
    pub load_n: [f64; 4],
    /// Whether each support touches the ground.
    pub in_contact: [bool; 4],
    /// Spring compression of each support on the solved plane (negative: lifted by that much).
    pub compression_m: [f64; 4],
    /// The plane `(w0, s_x, s_y)`.
    pub plane: DVec3,
}

/// Why the wheel loads could not be solved.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum StaticsError {
    /// The weight point lies outside every admissible contact set: no static equilibrium.
    #[error("no static equilibrium: the effective weight point is outside the support polygon (the truck rolls over)")]
    NoEquilibrium,
    /// The supports are degenerate (collinear or zero stiffness); fix the wheel layout.
    #[error("the support layout of {} is degenerate: their contact points are (nearly) collinear, or their stiffnesses differ too much for the frame's plane to be solved", wheel_list(in_contact))]
    Degenerate {
        /// The supports of the contact set that could not be solved.
        in_contact: [bool; 4],
    },
    /// A support of zero or non-finite stiffness.
    #[error("the {} support has no stiffness (tire and suspension in series give {} N/m)", wheel.name(), Sig(*stiffness_n_per_m))]
    NoStiffness {
        /// The wheel of that support.
        wheel: WheelId,
        /// The stiffness found, N/m.
        stiffness_n_per_m: f64,
    },
}

fn wheel_list(in_contact: &[bool; 4]) -> String {
    WheelId::ALL
        .iter()
        .filter(|w| in_contact[w.index()])
        .map(|w| w.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The statics matrix of a contact set: `Σ k r r^T` over the supports flagged in `active`,
/// with `r = (1, x, y)`.
#[inline]
pub(crate) fn set_matrix(supports: &[Support; 4], active: [bool; 4]) -> DMat3 {
    let mut a = DMat3::ZERO;
    for (s, _) in supports.iter().zip(active).filter(|(_, on)| *on) {
        let k = s.stiffness_n_per_m;
        let r = DVec3::new(1.0, s.at.x, s.at.y);
        // Outer product k r r^T, column by column.
        a += DMat3::from_cols(r * (k * r.x), r * (k * r.y), r * (k * r.z));
    }
    a
}

/// Whether a set matrix can be solved: its determinant is not negligible against the cube of
/// its stiffness sum.
#[inline]
fn solvable(a: &DMat3) -> bool {
    let det = a.determinant();
    let scale = a.x_axis.x.powi(3).max(f64::MIN_POSITIVE);
    det.abs() > 1e-12 * scale
}

/// The inverse of [`set_matrix`], `None` when the set is degenerate (the case where
/// [`solve_set`] fails with [`StaticsError::Degenerate`] or [`StaticsError::NoStiffness`]).
#[inline]
pub(crate) fn set_inverse(supports: &[Support; 4], active: [bool; 4]) -> Option<DMat3> {
    let a = set_matrix(supports, active);
    solvable(&a).then(|| a.inverse())
}

/// Solve the plane for the supports flagged in `active`.
pub(crate) fn solve_set(
    supports: &[Support; 4],
    active: [bool; 4],
    normal_n: f64,
    point: DVec2,
) -> Result<Reactions, StaticsError> {
    solve_set_offset(supports, active, normal_n, point, &NO_OFFSET)
}

/// No warp: every ground point on the plane.
pub(crate) const NO_OFFSET: [f64; 4] = [0.0; 4];

/// [`solve_set`] with each support's ground point `offset_m[i]` above the plane (m): the
/// compressions are `w_i = w0 + s_x x_i + s_y y_i + e_i`, and the system
/// `A (w0, s_x, s_y) = (W, W x_g, W y_g) - Σ_active k_i e_i (1, x_i, y_i)`.
pub(crate) fn solve_set_offset(
    supports: &[Support; 4],
    active: [bool; 4],
    normal_n: f64,
    point: DVec2,
    offset_m: &[f64; 4],
) -> Result<Reactions, StaticsError> {
    let a = set_matrix(supports, active);
    if !solvable(&a) {
        let limp = WheelId::ALL.into_iter().find(|w| {
            let k = supports[w.index()].stiffness_n_per_m;
            active[w.index()] && !(k > 0.0 && k.is_finite())
        });
        return Err(match limp {
            Some(wheel) => StaticsError::NoStiffness {
                wheel,
                stiffness_n_per_m: supports[wheel.index()].stiffness_n_per_m,
            },
            None => StaticsError::Degenerate { in_contact: active },
        });
    }
    let mut rhs = DVec3::new(normal_n, normal_n * point.x, normal_n * point.y);
    // Skipped without offsets, so that the plane-ground solve keeps its bits.
    for i in (0..4).filter(|&i| active[i] && offset_m[i] != 0.0) {
        let s = &supports[i];
        rhs -= DVec3::new(1.0, s.at.x, s.at.y) * (s.stiffness_n_per_m * offset_m[i]);
    }
    let plane = a.inverse() * rhs;
    let mut load_n = [0.0; 4];
    let mut compression_m = [0.0; 4];
    for i in 0..4 {
        let on_plane = plane.x + plane.y * supports[i].at.x + plane.z * supports[i].at.y;
        let w = if offset_m[i] != 0.0 {
            on_plane + offset_m[i]
        } else {
            on_plane
        };
        compression_m[i] = w;
        if active[i] {
            load_n[i] = supports[i].stiffness_n_per_m * w;
        }
    }
    Ok(Reactions {
        load_n,
        in_contact: active,
        compression_m,
        plane,
    })
}

/// Relative tolerance below which a reaction (against the normal weight) or a lifted wheel's
/// compression (against the largest compression of the solved plane) counts as zero.
pub(crate) const SIGN_TOL: f64 = 1e-12;

/// The five-set rule's test of one solved set: every wheel in contact pushes
/// (`R >= -SIGN_TOL W`) and every lifted wheel is clear of the ground on the solved plane
/// (`w <= SIGN_TOL max|w|`).
#[inline]
pub(crate) fn is_admissible(r: &Reactions, normal_n: f64) -> bool {
    admissible(r, normal_n, compression_scale(r))
}

fn admissible(r: &Reactions, normal_n: f64, scale_m: f64) -> bool {
    (0..4).all(|i| {
        if r.in_contact[i] {
            r.load_n[i] >= -SIGN_TOL * normal_n
        } else {
            r.compression_m[i] <= SIGN_TOL * scale_m
        }
    })
}

fn compression_scale(r: &Reactions) -> f64 {
    r.compression_m
        .iter()
        .fold(0.0f64, |m, w| m.max(w.abs()))
        .max(f64::MIN_POSITIVE)
}

const ALL_FOUR: [bool; 4] = [true; 4];

fn three_without(i: usize) -> [bool; 4] {
    let mut s = ALL_FOUR;
    s[i] = false;
    s
}

/// The exact definition: try all four, then each set of three, take the admissible one.
pub fn solve_exact(
    supports: &[Support; 4],
    normal_n: f64,
    point: DVec2,
) -> Result<Reactions, StaticsError> {
    solve_exact_offset(supports, normal_n, point, &NO_OFFSET)
}

/// [`solve_exact`] on warped ground (see [`solve_set_offset`]): a wheel over a hollow may hang
/// free, a wheel on a hump carries more.
pub(crate) fn solve_exact_offset(
    supports: &[Support; 4],
    normal_n: f64,
    point: DVec2,
    offset_m: &[f64; 4],
) -> Result<Reactions, StaticsError> {
    let four = solve_set_offset(supports, ALL_FOUR, normal_n, point, offset_m)?;
    if admissible(&four, normal_n, compression_scale(&four)) {
        return Ok(four);
    }
    for i in 0..4 {
        if let Ok(r) = solve_set_offset(supports, three_without(i), normal_n, point, offset_m) {
            if admissible(&r, normal_n, compression_scale(&r)) {
                return Ok(r);
            }
        }
    }
    Err(StaticsError::NoEquilibrium)
}

/// The removal rule: solve with four; if a reaction is negative drop the most negative wheel
/// and re-solve with the other three.
pub fn solve_by_removal(
    supports: &[Support; 4],
    normal_n: f64,
    point: DVec2,
) -> Result<Reactions, StaticsError> {
    let four = solve_set(supports, ALL_FOUR, normal_n, point)?;
    let (worst, worst_load) =
        four.load_n
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |acc, (i, l)| if l < acc.1 { (i, l) } else { acc },
            );
    if worst_load >= -SIGN_TOL * normal_n {
        return Ok(four);
    }
    let three = solve_set(supports, three_without(worst), normal_n, point)?;
    if admissible(&three, normal_n, compression_scale(&three)) {
        Ok(three)
    } else {
        Err(StaticsError::NoEquilibrium)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(k: [f64; 4]) -> [Support; 4] {
        // front left, front right, rear left, rear right
        let at = [
            DVec2::new(4.0, 1.0),
            DVec2::new(4.0, -1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.0, -1.0),
        ];
        std::array::from_fn(|i| Support {
            at: at[i],
            stiffness_n_per_m: k[i],
        })
    }

    #[test]
    fn centred_weight_on_equal_springs_splits_four_ways() {
        let r = solve_exact(&rect([1e5; 4]), 40_000.0, DVec2::new(2.0, 0.0)).unwrap();
        for l in r.load_n {
            assert!((l - 10_000.0).abs() < 1e-6, "{:?}", r.load_n);
        }
    }

    #[test]
    fn hand_computed_three_support_case() {
        // Weight point near the front-left corner: the rear-right wheel lifts, and the other
        // three carry the barycentric shares of the triangle FL, FR, RL.
        // P = (3.5, 0.8): in the triangle FL(4,1), FR(4,-1), RL(0,1):
        //   x = 4 - 4 u_RL  -> u_RL = 0.125;  y = 1 - 2 u_FR -> u_FR = 0.1; u_FL = 0.775.
        let w = 10_000.0;
        let r = solve_exact(&rect([1e5, 2e5, 3e5, 4e5]), w, DVec2::new(3.5, 0.8)).unwrap();
        assert_eq!(r.in_contact, [true, true, true, false]);
        let expect = [0.775 * w, 0.1 * w, 0.125 * w, 0.0];
        for i in 0..4 {
            assert!((r.load_n[i] - expect[i]).abs() < 1e-6, "{:?}", r.load_n);
        }
        assert!(
            r.compression_m[3] <= 0.0,
            "the lifted wheel is off the ground"
        );
    }

    #[test]
    fn offsets_enter_as_a_prescribed_compression() {
        // A twist (+e, -e, -e, +e) on a square of equal springs with the weight at the centre:
        // by symmetry the plane stays level (s_x = s_y = 0) and w0 = W / 4k, so each wheel
        // carries W/4 + k e_i (the sum is unchanged: the twist is self-balanced).
        let k = 2e5;
        let sq: [Support; 4] = std::array::from_fn(|i| Support {
            at: [
                DVec2::new(2.0, 2.0),
                DVec2::new(2.0, -2.0),
                DVec2::new(-2.0, 2.0),
                DVec2::new(-2.0, -2.0),
            ][i],
            stiffness_n_per_m: k,
        });
        let (w, e) = (40_000.0, 0.01);
        let off = [e, -e, -e, e];
        let r = solve_exact_offset(&sq, w, DVec2::ZERO, &off).unwrap();
        for i in 0..4 {
            let expect = w / 4.0 + k * off[i];
            assert!((r.load_n[i] - expect).abs() < 1e-6, "{:?}", r.load_n);
        }
        // A twist larger than W / 4k lifts one diagonal pair... of which the five-set rule
        // keeps three wheels: the lifted one hangs over its hollow (w <= 0).
        let big = [0.2, -0.2, -0.2, 0.2];
        let r = solve_exact_offset(&sq, w, DVec2::new(0.1, 0.05), &big).unwrap();
        assert_eq!(r.in_contact.iter().filter(|c| **c).count(), 3, "{r:?}");
        let lifted = r.in_contact.iter().position(|c| !c).unwrap();
        assert!(r.compression_m[lifted] <= 0.0, "{r:?}");
        assert!(r.load_n.iter().all(|&l| l >= 0.0), "{r:?}");
        // Zero offsets are the plain solve, bit for bit.
        let p = DVec2::new(0.3, -0.2);
        assert_eq!(
            solve_exact_offset(&sq, w, p, &NO_OFFSET),
            solve_exact(&sq, w, p)
        );
    }

    #[test]
    fn outside_the_polygon_has_no_equilibrium() {
        let s = rect([1e5; 4]);
        assert!(solve_exact(&s, 1.0, DVec2::new(2.0, 0.999)).is_ok());
        assert_eq!(
            solve_exact(&s, 1.0, DVec2::new(2.0, 1.001)),
            Err(StaticsError::NoEquilibrium)
        );
        assert_eq!(
            solve_by_removal(&s, 1.0, DVec2::new(4.01, 0.0)),
            Err(StaticsError::NoEquilibrium)
        );
    }

    #[test]
    fn collinear_supports_are_degenerate() {
        let mut s = rect([1e5; 4]);
        for (i, p) in s.iter_mut().enumerate() {
            p.at = DVec2::new(i as f64, 0.0);
        }
        assert_eq!(
            solve_set(&s, ALL_FOUR, 1.0, DVec2::ZERO),
            Err(StaticsError::Degenerate {
                in_contact: ALL_FOUR
            })
        );
        let e = solve_set(&s, ALL_FOUR, 1.0, DVec2::ZERO).unwrap_err();
        assert!(
            e.to_string()
                .contains("front_left, front_right, rear_left, rear_right"),
            "{e}"
        );
    }

    #[test]
    fn a_support_without_stiffness_is_named() {
        // Two wheels of a three-wheel set without stiffness leave the plane undetermined.
        let s = rect([1e5, 0.0, 0.0, 1e5]);
        let e = solve_set(&s, three_without(0), 1.0, DVec2::new(2.0, 0.0)).unwrap_err();
        assert_eq!(
            e,
            StaticsError::NoStiffness {
                wheel: WheelId::FrontRight,
                stiffness_n_per_m: 0.0
            }
        );
    }
}
