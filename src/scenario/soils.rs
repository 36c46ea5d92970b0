//! Soil presets: the medium mineral soil of MODEL.md and the terrains of Wong's table of
//! Bekker parameters, selectable by name.
//!
//! Source for all but `medium-mineral`: J. Y. Wong, *Theory of Ground Vehicles*, 4th ed.,
//! Wiley 2008, Table 2.3 ("Values of terrain parameters"), which collects measurements by the
//! Land Locomotion Laboratory (LLL), the Waterways Experiment Station (WES), Wong's own group and
//! others (the `origin` of each row). Units as in the table: kc in kN/m^(n+1), kphi in
//! kN/m^(n+2), c in kPa, phi in degrees. Unit weights are not in that table: they are typical
//! bulk values for the soil class (used only by the optional bulldozing term) and marked as
//! assumptions. Check the rows against your copy of the book before citing them.

/// One preset soil, in table units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilPreset {
    /// The name `[soil] preset` takes (`dry-sand`, ...).
    pub name: &'static str,
    /// A readable label (`Dry sand`).
    pub label: &'static str,
    /// The source table.
    pub origin: &'static str,
    /// Moisture content, %, where the table gives it.
    pub moisture_percent: Option<f64>,
    /// Sinkage exponent n.
    pub n: f64,
    /// Cohesive modulus kc, kN/m^(n+1).
    pub kc_kn_per_m_n1: f64,
    /// Frictional modulus kphi, kN/m^(n+2).
    pub kphi_kn_per_m_n2: f64,
    /// Cohesion c, kPa.
    pub cohesion_kpa: f64,
    /// Friction angle phi, deg.
    pub friction_angle_deg: f64,
    /// Assumed typical bulk unit weight (kN/m^3).
    pub unit_weight_kn_per_m3: f64,
}

#[allow(clippy::too_many_arguments)]
const fn row(
    name: &'static str,
    label: &'static str,
    origin: &'static str,
    moisture_percent: Option<f64>,
    n: f64,
    kc: f64,
    kphi: f64,
    c: f64,
    phi: f64,
    gamma: f64,
) -> SoilPreset {
    SoilPreset {
        name,
        label,
        origin,
        moisture_percent,
        n,
        kc_kn_per_m_n1: kc,
        kphi_kn_per_m_n2: kphi,
        cohesion_kpa: c,
        friction_angle_deg: phi,
        unit_weight_kn_per_m3: gamma,
    }
}

/// Every preset, by name.
pub const PRESETS: &[SoilPreset] = &[
    row(
        "medium-mineral",
        "Medium mineral soil (reference study)",
        "MODEL.md section 7",
        Some(12.0),
        0.8,
        29.76,
        2083.0,
        8.62,
        22.5,
        16.0,
    ),
    row(
        "dry-sand",
        "Dry sand",
        "Wong Table 2.3 (LLL)",
        Some(0.0),
        1.1,
        0.99,
        1528.43,
        1.04,
        28.0,
        15.7,
    ),
    row(
        "sandy-loam-15",
        "Sandy loam, 15% moisture",
        "Wong Table 2.3 (LLL)",
        Some(15.0),
        0.7,
        5.27,
        1515.04,
        1.72,
        29.0,
        15.7,
    ),
    row(
        "sandy-loam-22",
        "Sandy loam, 22% moisture",
        "Wong Table 2.3 (LLL)",
        Some(22.0),
        0.2,
        2.56,
        43.12,
        1.38,
        38.0,
        15.7,
    ),
    row(
        "michigan-sandy-loam-11",
        "Sandy loam (Michigan), 11% moisture",
        "Wong Table 2.3 (Strong, Buchele)",
        Some(11.0),
        0.9,
        52.53,
        1127.97,
        4.83,
        20.0,
        15.7,
    ),
    row(
        "michigan-sandy-loam-23",
        "Sandy loam (Michigan), 23% moisture",
        "Wong Table 2.3 (Strong, Buchele)",
        Some(23.0),
        0.4,
        11.42,
        808.96,
        9.65,
        35.0,
        15.7,
    ),
    row(
        "hanamoto-sandy-loam-26",
        "Sandy loam, 26% moisture",
        "Wong Table 2.3 (Hanamoto)",
        Some(26.0),
        0.3,
        2.79,
        141.11,
        13.79,
        22.0,
        15.7,
    ),
    row(
        "hanamoto-sandy-loam-32",
        "Sandy loam, 32% moisture",
        "Wong Table 2.3 (Hanamoto)",
        Some(32.0),
        0.5,
        0.77,
        51.91,
        5.17,
        11.0,
        15.7,
    ),
    row(
        "clayey-soil-38",
        "Clayey soil (Thailand), 38% moisture",
        "Wong Table 2.3",
        Some(38.0),
        0.5,
        13.19,
        692.15,
        4.14,
        13.0,
        16.5,
    ),
    row(
        "clayey-soil-55",
        "Clayey soil (Thailand), 55% moisture",
        "Wong Table 2.3",
        Some(55.0),
        0.7,
        16.03,
        1262.53,
        2.07,
        10.0,
        16.5,
    ),
    row(
        "heavy-clay-25",
        "Heavy clay, 25% moisture",
        "Wong Table 2.3 (WES)",
        Some(25.0),
        0.13,
        12.70,
        1555.95,
        68.95,
        34.0,
        17.5,
    ),
    row(
        "heavy-clay-40",
        "Heavy clay, 40% moisture",
        "Wong Table 2.3 (WES)",
        Some(40.0),
        0.11,
        1.84,
        103.27,
        20.69,
        6.0,
        17.5,
    ),
    row(
        "lean-clay-22",
        "Lean clay, 22% moisture",
        "Wong Table 2.3 (WES)",
        Some(22.0),
        0.2,
        16.43,
        1724.69,
        68.95,
        20.0,
        17.5,
    ),
    row(
        "lean-clay-32",
        "Lean clay, 32% moisture",
        "Wong Table 2.3 (WES)",
        Some(32.0),
        0.15,
        1.52,
        119.61,
        13.79,
        11.0,
        17.5,
    ),
    row(
        "lete-sand",
        "LETE sand",
        "Wong Table 2.3 (Wong)",
        None,
        0.79,
        102.0,
        5301.0,
        1.3,
        31.1,
        15.7,
    ),
    row(
        "upland-sandy-loam",
        "Upland sandy loam, 51% moisture",
        "Wong Table 2.3 (Wong)",
        Some(51.0),
        1.10,
        74.6,
        2080.0,
        3.3,
        33.7,
        15.7,
    ),
    row(
        "rubicon-sandy-loam",
        "Rubicon sandy loam, 43% moisture",
        "Wong Table 2.3 (Wong)",
        Some(43.0),
        0.66,
        6.9,
        752.0,
        3.7,
        29.8,
        15.7,
    ),
    row(
        "north-gower-clayey-loam",
        "North Gower clayey loam, 46% moisture",
        "Wong Table 2.3 (Wong)",
        Some(46.0),
        0.73,
        41.6,
        2471.0,
        6.1,
        26.6,
        16.5,
    ),
    row(
        "grenville-loam",
        "Grenville loam, 24% moisture",
        "Wong Table 2.3 (Wong)",
        Some(24.0),
        1.01,
        0.06,
        5880.0,
        3.1,
        29.8,
        16.0,
    ),
    row(
        "snow-us",
        "Snow (U.S.)",
        "Wong Table 2.3 (Harrison)",
        None,
        1.6,
        4.37,
        196.72,
        1.03,
        19.7,
        3.0,
    ),
    row(
        "snow-sweden",
        "Snow (Sweden)",
        "Wong Table 2.3",
        None,
        1.44,
        10.55,
        66.08,
        6.0,
        20.7,
        3.0,
    ),
];

/// The preset of that name, if there is one.
pub fn preset(name: &str) -> Option<&'static SoilPreset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The presets' names, in table order.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_values_in_range() {
        let mut names = names();
        names.sort();
        let before = names.len();
        names.dedup();
        assert_eq!(before, names.len());
        for p in PRESETS {
            assert!(p.n > 0.0 && p.n <= 2.0, "{}", p.name);
            assert!(
                p.kc_kn_per_m_n1 >= 0.0 && p.kphi_kn_per_m_n2 > 0.0,
                "{}",
                p.name
            );
            assert!((0.0..60.0).contains(&p.friction_angle_deg), "{}", p.name);
        }
    }

    #[test]
    fn medium_mineral_is_the_model_md_soil() {
        let p = preset("medium-mineral").unwrap();
        assert_eq!(
            (p.n, p.kc_kn_per_m_n1, p.kphi_kn_per_m_n2),
            (0.8, 29.76, 2083.0)
        );
        assert_eq!((p.cohesion_kpa, p.friction_angle_deg), (8.62, 22.5));
    }
}
