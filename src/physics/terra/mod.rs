//! Tire-soil contact (Bekker/Wong) and motion resistance, one tire at one load.
//!
//! [`solve_tire`] is the whole of MODEL.md sections 3 to 5 for one tire: it predicts the mode
//! by eq. 1, runs the forced or predicted mode ([`elastic`] or [`rigid`]), then the resistances
//! ([`resistance`]) and the validity checks. All SI.

pub mod elastic;
pub mod mode;
pub mod resistance;
pub mod rigid;

use serde::Serialize;

use super::model::{ModeSetting, ModelOptions, Soil, Tire, TireMode};
use super::num::Sig;

/// Everything the model says about one tire at one load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TireState {
    pub normal_load_n: f64,
    pub mode_predicted: TireMode,
    pub mode_used: TireMode,
    /// Critical ground pressure of eq. 1 (Pa).
    pub critical_pressure_pa: f64,
    pub deflection_m: f64,
    pub contact_width_m: f64,
    pub contact_length_m: f64,
    pub contact_area_m2: f64,
    /// Average ground pressure on the flat section (elastic) or over the patch (rigid), Pa.
    pub ground_pressure_pa: f64,
    pub sinkage_m: f64,
    pub compaction_resistance_n: f64,
    pub flexing_resistance_n: f64,
    pub bulldozing_resistance_n: f64,
    pub rolling_resistance_n: f64,
    /// R_x / W; 0 for a wheel that carries no load.
    pub rolling_resistance_coefficient: f64,
    /// Sinkage beyond the wheel radius or the ground clearance: the model is out of range and
    /// the wheel is stuck.
    pub immobilised: bool,
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerraError {
    #[error("tire `{tire}`: load {} N is negative or not finite", Sig(*load_n))]
    BadLoad { tire: String, load_n: f64 },
    #[error("tire `{tire}`: at {} N the deflection {deflection_m:.4} m would exceed the tire radius {radius_m:.4} m; lower the load or raise the inflation pressure", Sig(*load_n))]
    DeflectionExceedsRadius {
        tire: String,
        load_n: f64,
        deflection_m: f64,
        radius_m: f64,
    },
    #[error("tire `{tire}`: load {} N is outside the deflection table ({} to {} N); extend the table rather than extrapolate", Sig(*load_n), Sig(*min_n), Sig(*max_n))]
    LoadOutsideTable {
        tire: String,
        load_n: f64,
        min_n: f64,
        max_n: f64,
    },
    #[error("tire `{tire}` at {} N: with the `paper` entry-arc formula (eq. 9) the vertical balance (eq. 10) is not monotonic on this soil (n = {}), so its root is not unique; set model.entry_arc = \"exact\"", Sig(*load_n), Sig(*n))]
    NotMonotonic { tire: String, load_n: f64, n: f64 },
    #[error("tire `{tire}` at {} N: the vertical balance (eq. 10) has no root in the bracket; with `paper` (eq. 9) try model.entry_arc = \"exact\"", Sig(*load_n))]
    NoRoot { tire: String, load_n: f64 },
    #[error("tire `{tire}` at {} N: the contact solve reached a relative residual of {residual:.2e}, above the required 1e-9", Sig(*load_n))]
    Residual {
        tire: String,
        load_n: f64,
        residual: f64,
    },
    #[error("tire `{tire}`: the deflection table gives no deflection at {} N, where the elastic contact (eq. 4) needs a positive one; start the table's deflections above 0, or run the tire in rigid mode", Sig(*load_n))]
    ZeroDeflection { tire: String, load_n: f64 },
    #[error("tire `{tire}` at {} N: the {quantity} is not a finite number", Sig(*load_n))]
    NotFinite {
        tire: String,
        load_n: f64,
        quantity: &'static str,
    },
}

impl TerraError {
    /// The tire the error is about.
    pub fn tire(&self) -> &str {
        match self {
            TerraError::BadLoad { tire, .. }
            | TerraError::DeflectionExceedsRadius { tire, .. }
            | TerraError::LoadOutsideTable { tire, .. }
            | TerraError::NotMonotonic { tire, .. }
            | TerraError::NoRoot { tire, .. }
            | TerraError::Residual { tire, .. }
            | TerraError::ZeroDeflection { tire, .. }
            | TerraError::NotFinite { tire, .. } => tire,
        }
    }

    /// Which inputs the error comes from, so that a caller can name the fields.
    pub fn cause(&self) -> TerraCause {
        match self {
            TerraError::BadLoad { .. } => TerraCause::Load,
            TerraError::DeflectionExceedsRadius { .. } => TerraCause::TireDeflection,
            TerraError::LoadOutsideTable { .. } => TerraCause::DeflectionTableLoads,
            TerraError::ZeroDeflection { .. } => TerraCause::DeflectionTableDeflections,
            TerraError::NotMonotonic { .. }
            | TerraError::NoRoot { .. }
            | TerraError::Residual { .. } => TerraCause::SoilWithEntryArc,
            TerraError::NotFinite { .. } => TerraCause::TireAndSoil,
        }
    }
}

/// The inputs behind a [`TerraError`] (the physics names quantities; the scenario module maps
/// them to field paths).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TerraCause {
    /// The load handed to the tire model (a caller's bug, not an input).
    Load,
    /// The load-deflection relation: inflation pressure, diameter and width (eq. 3), or the
    /// deflection table.
    TireDeflection,
    /// The deflection table's load range.
    DeflectionTableLoads,
    /// The deflection table's deflections.
    DeflectionTableDeflections,
    /// The soil's Bekker parameters together with the entry-arc formula (eqs. 9, 10).
    SoilWithEntryArc,
    /// The tire and the soil together.
    TireAndSoil,
}

/// Required relative residual of eq. 10 (MODEL.md section 4).
pub const RESIDUAL_TOL: f64 = 1e-9;

/// Sinkage beyond this fraction of the diameter makes bulldozing matter (MODEL.md section 5).
pub const BULLDOZING_SINKAGE_FRACTION: f64 = 0.06;

/// The contact geometry and pressure found by a mode solve, before resistances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub deflection_m: f64,
    pub width_m: f64,
    pub length_m: f64,
    pub ground_pressure_pa: f64,
    pub sinkage_m: f64,
}

/// The divisor of kc: the contact width, or the contact length where that is smaller.
pub fn kc_divisor(width_m: f64, length_m: f64) -> f64 {
    width_m.min(length_m)
}

/// Solves one tire at one load: mode, contact, resistances, validity.
pub fn solve_tire(
    tire: &Tire,
    soil: &Soil,
    load_n: f64,
    options: &ModelOptions,
    ground_clearance_m: f64,
) -> Result<TireState, TerraError> {
    if !(load_n.is_finite() && load_n >= 0.0) {
        return Err(TerraError::BadLoad {
            tire: tire.name.clone(),
            load_n,
        });
    }
    let critical_pressure_pa = mode::critical_pressure_pa(tire, soil, load_n)?;
    let mode_predicted = mode::predict(tire, critical_pressure_pa);
    let mode_used = match tire.mode {
        ModeSetting::Auto => mode_predicted,
        ModeSetting::Elastic => TireMode::Elastic,
        ModeSetting::Rigid => TireMode::Rigid,
    };
    let mut warnings = Vec::new();
    if mode_used != mode_predicted {
        warnings.push(format!(
            "tire `{}` at {:.1} kN: mode forced to {} but eq. 1 predicts {} (p_i + p_c = {:.0} kPa, p_gcr = {:.0} kPa)",
            tire.name,
            load_n / 1e3,
            mode_used.name(),
            mode_predicted.name(),
            (tire.inflation_pressure_pa + tire.carcass_pressure_pa) / 1e3,
            critical_pressure_pa / 1e3
        ));
    }
    if load_n == 0.0 {
        return Ok(unloaded(
            load_n,
            mode_predicted,
            mode_used,
            critical_pressure_pa,
            warnings,
        ));
    }
    let contact = match mode_used {
        TireMode::Elastic => elastic::solve(tire, soil, load_n, options.entry_arc)?,
        TireMode::Rigid => rigid::solve(tire, soil, load_n)?,
    };
    if !resolved(&contact, mode_used) {
        warnings.push(format!(
            "tire `{}`: a load of {} N is below what the model resolves in floating point (the contact patch underflows); it is taken as no load",
            tire.name,
            Sig(load_n)
        ));
        return Ok(unloaded(
            load_n,
            mode_predicted,
            mode_used,
            critical_pressure_pa,
            warnings,
        ));
    }
    let d = tire.diameter_m;
    let divisor = kc_divisor(contact.width_m, contact.length_m);
    let compaction = resistance::compaction_n(soil, contact.width_m, divisor, contact.sinkage_m);
    let flexing = match mode_used {
        TireMode::Elastic => resistance::flexing_n(
            contact.width_m,
            d,
            contact.ground_pressure_pa,
            contact.deflection_m,
            tire.section_height_m,
            tire.k_e,
        ),
        TireMode::Rigid => 0.0,
    };
    let bulldozing = if options.bulldozing {
        resistance::bulldozing_n(soil, contact.width_m, contact.sinkage_m)
    } else {
        if contact.sinkage_m > BULLDOZING_SINKAGE_FRACTION * d {
            warnings.push(format!(
                "tire `{}` at {:.1} kN: sinkage {:.3} m exceeds 6% of the diameter ({:.3} m), where bulldozing matters; it is off (model.bulldozing = false)",
                tire.name,
                load_n / 1e3,
                contact.sinkage_m,
                BULLDOZING_SINKAGE_FRACTION * d
            ));
        }
        0.0
    };
    let limit = tire.radius_m().min(ground_clearance_m);
    let immobilised = contact.sinkage_m > limit;
    if immobilised {
        warnings.push(format!(
            "tire `{}` at {:.1} kN: sinkage {:.3} m exceeds {} ({:.3} m): the model is out of range and the wheel is immobilised",
            tire.name,
            load_n / 1e3,
            contact.sinkage_m,
            if tire.radius_m() <= ground_clearance_m { "the wheel radius" } else { "the ground clearance" },
            limit
        ));
    }
    let total = compaction + flexing + bulldozing;
    let state = TireState {
        normal_load_n: load_n,
        mode_predicted,
        mode_used,
        critical_pressure_pa,
        deflection_m: contact.deflection_m,
        contact_width_m: contact.width_m,
        contact_length_m: contact.length_m,
        contact_area_m2: contact.width_m * contact.length_m,
        ground_pressure_pa: contact.ground_pressure_pa,
        sinkage_m: contact.sinkage_m,
        compaction_resistance_n: compaction,
        flexing_resistance_n: flexing,
        bulldozing_resistance_n: bulldozing,
        rolling_resistance_n: total,
        rolling_resistance_coefficient: total / load_n,
        immobilised,
        warnings,
    };
    check_finite(tire, &state)?;
    Ok(state)
}

/// Whether a mode solve's patch is within f64's normal range. A load so small that the
/// deflection (elastic) or the sinkage (rigid) underflows, or the patch's width or length, has
/// no resolvable contact: every length, force and the coefficient are 0 to within the smallest
/// normal f64 there, which is the zero-load state.
fn resolved(c: &Contact, mode: TireMode) -> bool {
    let normal = |x: f64| x >= f64::MIN_POSITIVE;
    let patch = normal(c.width_m) && normal(c.length_m);
    match mode {
        TireMode::Elastic => patch && normal(c.deflection_m),
        TireMode::Rigid => patch && normal(c.sinkage_m),
    }
}

/// The model's last line of defence: a state with a NaN or an infinity is an error naming the
/// quantity, never a result.
fn check_finite(tire: &Tire, s: &TireState) -> Result<(), TerraError> {
    let quantities = [
        ("critical ground pressure (eq. 1)", s.critical_pressure_pa),
        ("deflection", s.deflection_m),
        ("contact width", s.contact_width_m),
        ("contact length", s.contact_length_m),
        ("contact area", s.contact_area_m2),
        ("ground pressure", s.ground_pressure_pa),
        ("sinkage", s.sinkage_m),
        ("compaction resistance", s.compaction_resistance_n),
        ("flexing resistance", s.flexing_resistance_n),
        ("bulldozing resistance", s.bulldozing_resistance_n),
        ("rolling resistance", s.rolling_resistance_n),
        (
            "rolling resistance coefficient",
            s.rolling_resistance_coefficient,
        ),
    ];
    match quantities.iter().find(|(_, v)| !v.is_finite()) {
        Some((quantity, _)) => Err(TerraError::NotFinite {
            tire: tire.name.clone(),
            load_n: s.normal_load_n,
            quantity,
        }),
        None => Ok(()),
    }
}

/// The state at zero load, which is the limit of every length, force and of the coefficient
/// f = R_x / W as the load goes to 0 (each tends to 0; for f, like W^(1/(2n+1)) or faster, see
/// the tests): no deflection, no patch, no sinkage, no resistance. The pressures of a patch
/// that is not there are reported as 0; that is also their limit for n > 1/2 (or kc = 0),
/// while for n <= 1/2 with kc > 0 the Bekker modulus kc/l grows as fast as the sinkage
/// shrinks or faster, so the pressure under a vanishing patch does not tend to 0
/// (docs/json.md). A rigid wheel's contact width is the section width at every positive load
/// (its patch shrinks in length only); at zero load there is no patch and it reads 0.
fn unloaded(
    load_n: f64,
    mode_predicted: TireMode,
    mode_used: TireMode,
    critical_pressure_pa: f64,
    warnings: Vec<String>,
) -> TireState {
    TireState {
        normal_load_n: load_n,
        mode_predicted,
        mode_used,
        critical_pressure_pa,
        deflection_m: 0.0,
        contact_width_m: 0.0,
        contact_length_m: 0.0,
        contact_area_m2: 0.0,
        ground_pressure_pa: 0.0,
        sinkage_m: 0.0,
        compaction_resistance_n: 0.0,
        flexing_resistance_n: 0.0,
        bulldozing_resistance_n: 0.0,
        rolling_resistance_n: 0.0,
        rolling_resistance_coefficient: 0.0,
        immobilised: false,
        warnings,
    }
}

#[cfg(test)]
pub(crate) mod testdata {
    //! Short names for the reference tire and soil in the unit tests.
    pub use crate::physics::reference::medium_mineral_soil as medium_soil;
    pub use crate::physics::reference::tire_225_70r19_5 as tire;
}

#[cfg(test)]
mod zero_load_tests {
    //! A wheel that carries (almost) nothing: finite values that tend to the zero-load state.
    use super::testdata::*;
    use super::*;
    use crate::physics::model::{DeflectionModel, EntryArcModel};

    /// Wong's dry sand (n = 1.1) and wet sandy loam (n = 0.2), beside the medium soil (n = 0.8).
    fn soils() -> [Soil; 3] {
        let sand = Soil {
            name: "dry-sand".into(),
            n: 1.1,
            kc: 0.99e3,
            kphi: 1528.43e3,
            cohesion_pa: 1.04e3,
            friction_angle_rad: 28f64.to_radians(),
            unit_weight_n_per_m3: 15.7e3,
        };
        let loam = Soil {
            name: "sandy-loam-22".into(),
            n: 0.2,
            kc: 2.56e3,
            kphi: 43.12e3,
            cohesion_pa: 1.38e3,
            friction_angle_rad: 38f64.to_radians(),
            unit_weight_n_per_m3: 15.7e3,
        };
        [medium_soil(), sand, loam]
    }

    /// Every way of running a tire: mode forced or predicted, both entry-arc formulas (`paper`
    /// only where MODEL.md allows it, n <= 1); bulldozing off (it has its own test).
    fn cases() -> Vec<(Tire, Soil, ModelOptions)> {
        let mut out = Vec::new();
        for front in [true, false] {
            for soil in soils() {
                for mode in [ModeSetting::Auto, ModeSetting::Elastic, ModeSetting::Rigid] {
                    for entry_arc in [EntryArcModel::Exact, EntryArcModel::Paper] {
                        if entry_arc == EntryArcModel::Paper && soil.n > 1.0 {
                            continue;
                        }
                        let mut t = tire(front);
                        t.mode = mode;
                        let options = ModelOptions {
                            entry_arc,
                            bulldozing: false,
                        };
                        out.push((t, soil.clone(), options));
                    }
                }
            }
        }
        out
    }

    fn lengths_and_forces(s: &TireState) -> [(&'static str, f64); 10] {
        [
            ("deflection", s.deflection_m),
            ("width", s.contact_width_m),
            ("length", s.contact_length_m),
            ("area", s.contact_area_m2),
            ("sinkage", s.sinkage_m),
            ("R_c", s.compaction_resistance_n),
            ("R_f", s.flexing_resistance_n),
            ("R_b", s.bulldozing_resistance_n),
            ("R_x", s.rolling_resistance_n),
            ("f", s.rolling_resistance_coefficient),
        ]
    }

    /// The loads of the brief, heaviest first.
    const LOADS_N: [f64; 4] = [1e-3, 1e-6, 1e-9, 1e-14];

    #[test]
    fn tiny_loads_are_finite_and_tend_to_the_zero_load_state() {
        for (t, soil, options) in cases() {
            let label = format!(
                "{} {} {:?} {:?}",
                t.name, soil.name, t.mode, options.entry_arc
            );
            let zero = solve_tire(&t, &soil, 0.0, &options, 0.3).unwrap();
            for (q, v) in lengths_and_forces(&zero) {
                assert_eq!(v, 0.0, "{label}: {q} at W = 0");
            }
            let states: Vec<TireState> = LOADS_N
                .iter()
                .map(|&w| {
                    solve_tire(&t, &soil, w, &options, 0.3)
                        .unwrap_or_else(|e| panic!("{label} at {w} N: {e}"))
                })
                .collect();
            for s in &states {
                check_finite(&t, s).unwrap();
                assert!(
                    s.warnings.iter().all(|w| !w.contains("resolves")),
                    "{label}: {:?}",
                    s.warnings
                );
            }
            for k in 0..10 {
                let v: Vec<f64> = states.iter().map(|s| lengths_and_forces(s)[k].1).collect();
                let q = lengths_and_forces(&states[0])[k].0;
                if q == "width" && states[0].mode_used == TireMode::Rigid {
                    // A rigid wheel's patch is the section width by l = sqrt(D z0) for any
                    // load; only at zero load is there no patch (docs/json.md).
                    assert!(
                        v.iter().all(|&x| x == t.section_width_m()),
                        "{label}: {v:?}"
                    );
                    continue;
                }
                if v[0] == 0.0 {
                    // Identically zero in this mode (R_f of a rigid wheel, deflection...).
                    assert!(v.iter().all(|&x| x == 0.0), "{label}: {q} {v:?}");
                    continue;
                }
                for i in 1..v.len() {
                    assert!(
                        v[i] > 0.0 && v[i] < v[i - 1],
                        "{label}: {q} not decreasing to 0: {v:?}"
                    );
                }
                // Every one of them goes like a positive power of W (see `unloaded`): over 11
                // decades of load the slowest (f = R_x/W, like W^(1/(2n+1)) with n = 1.1) falls
                // by more than 1e3.
                assert!(
                    v[3] < 1e-3 * v[0],
                    "{label}: {q} does not approach 0: {v:?}"
                );
            }
        }
    }

    #[test]
    fn pressures_tend_to_zero_where_n_exceeds_one_half() {
        // For n > 1/2 the ground pressure and p_gcr vanish with the load, asymptotically like
        // W^((n - 1/2)/(2n + 1)) (elastic, the entry arc carrying the load) or W^((n - 1/2)/n)
        // (rigid, kc/l dominating): slowly (n = 0.8: 10^-3.1 over 27 decades), and only once
        // the flat section's share has faded. Checked: strictly decreasing over 27 decades and
        // below 1e-2 of the value at 1 mN.
        let loads = [1e-3, 1e-6, 1e-9, 1e-14, 1e-20, 1e-30];
        for soil in soils().into_iter().filter(|s| s.n > 0.5) {
            for mode in [ModeSetting::Elastic, ModeSetting::Rigid] {
                let mut t = tire(true);
                t.mode = mode;
                let options = ModelOptions::default();
                let states: Vec<TireState> = loads
                    .iter()
                    .map(|&w| solve_tire(&t, &soil, w, &options, 0.3).unwrap())
                    .collect();
                for (q, v) in [
                    (
                        "p_gr",
                        states
                            .iter()
                            .map(|s| s.ground_pressure_pa)
                            .collect::<Vec<_>>(),
                    ),
                    (
                        "p_gcr",
                        states.iter().map(|s| s.critical_pressure_pa).collect(),
                    ),
                ] {
                    for i in 1..v.len() {
                        assert!(
                            v[i] > 0.0 && v[i] < v[i - 1],
                            "{} {mode:?}: {q} {v:?}",
                            soil.name
                        );
                    }
                    assert!(v[5] < 1e-2 * v[0], "{} {mode:?}: {q} {v:?}", soil.name);
                }
            }
        }
    }

    #[test]
    fn with_bulldozing_the_coefficient_follows_the_cohesion_term() {
        // Rigid with kc/l dominating: W ~ z0^n, and Bekker's cohesion term R_b ~ b c z0, so
        // R_b / W ~ z0^(1-n) ~ W^((1-n)/n): to 0 for n < 1 (W^0.25 with n = 0.8), while for
        // n > 1 it grows as the load vanishes (documented in docs/json.md; finite at every
        // positive load, and 0 at W = 0 where nothing rolls).
        let mut t = tire(true);
        t.mode = ModeSetting::Rigid;
        let options = ModelOptions {
            entry_arc: EntryArcModel::Exact,
            bulldozing: true,
        };
        let f = |soil: &Soil, w: f64| {
            solve_tire(&t, soil, w, &options, 0.3)
                .unwrap()
                .rolling_resistance_coefficient
        };
        let [medium, sand, _] = soils();
        let ratio = f(&medium, 1e-14) / f(&medium, 1e-9);
        let expect = 1e-5f64.powf((1.0 - medium.n) / medium.n);
        assert!((ratio / expect - 1.0).abs() < 0.05, "{ratio} vs {expect}");
        let (a, b) = (f(&sand, 1e-9), f(&sand, 1e-14));
        assert!(b.is_finite() && b > a, "{a} -> {b}");
        assert_eq!(f(&sand, 0.0), 0.0);
    }

    #[test]
    fn the_lift_off_load_of_the_issue_gives_finite_resistances() {
        // Issue 11: 3.1e-12 N on the rear pair, elastic, `paper`: R_f read 0/0.
        let mut t = tire(false);
        t.mode = ModeSetting::Elastic;
        let options = ModelOptions {
            entry_arc: EntryArcModel::Paper,
            bulldozing: false,
        };
        let s = solve_tire(&t, &medium_soil(), 3.1e-12, &options, 0.3).unwrap();
        assert!(
            s.flexing_resistance_n.is_finite() && s.flexing_resistance_n > 0.0,
            "{s:?}"
        );
        assert!(s.rolling_resistance_coefficient.is_finite(), "{s:?}");
        assert!(s.rolling_resistance_coefficient < 1e-3, "{s:?}");
    }

    #[test]
    fn loads_below_what_f64_resolves_are_no_load_with_a_warning() {
        for (t, soil, options) in cases() {
            for w in [1e-300, f64::MIN_POSITIVE, 5e-324] {
                let label = format!("{} {} {:?} at {w:e} N", t.name, soil.name, t.mode);
                let s = solve_tire(&t, &soil, w, &options, 0.3)
                    .unwrap_or_else(|e| panic!("{label}: {e}"));
                check_finite(&t, &s).unwrap();
                for (q, v) in lengths_and_forces(&s) {
                    if q == "width" && s.mode_used == TireMode::Rigid {
                        continue; // the section width (see above)
                    }
                    assert!((0.0..1e-100).contains(&v), "{label}: {q} = {v}");
                }
            }
        }
        // The subnormal load has no resolvable patch in either mode: said so.
        let s = solve_tire(
            &tire(true),
            &medium_soil(),
            5e-324,
            &ModelOptions::default(),
            0.3,
        )
        .unwrap();
        assert!(
            s.warnings.iter().any(|w| w.contains("taken as no load")),
            "{:?}",
            s.warnings
        );
    }

    #[test]
    fn a_table_without_deflection_at_a_positive_load_is_refused() {
        let mut t = tire(true);
        t.mode = ModeSetting::Elastic;
        t.deflection = DeflectionModel::Table {
            load_n: vec![1e3, 5e3, 20e3],
            deflection_m: vec![0.0, 0.0, 0.03],
        };
        let o = ModelOptions::default();
        for w in [1e3, 3e3, 5e3] {
            let e = solve_tire(&t, &medium_soil(), w, &o, 0.3).unwrap_err();
            assert!(matches!(e, TerraError::ZeroDeflection { .. }), "{w}: {e}");
            assert_eq!(e.cause(), TerraCause::DeflectionTableDeflections);
        }
        // Just past the zero run the deflection is positive and the solve proceeds.
        let s = solve_tire(&t, &medium_soil(), 5.5e3, &o, 0.3).unwrap();
        assert!(s.deflection_m > 0.0);
    }
}
