//! `boomsim tire`: the tire-soil model alone at given loads (the layout of the reference
//! study's Table 4), one row per load.

use anyhow::{bail, Context};
use boomsim::physics::num::Sig;
use boomsim::physics::Warning;
use boomsim::report::{ensure_finite, TireRecord};
use boomsim::scenario::blame;

use super::common::ScenarioArgs;

#[derive(Debug, clap::Args)]
pub struct TireArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Which tire, by its name under `[tires]` (the paper preset has `front` and `rear`).
    #[arg(long)]
    pub tire: String,
    /// Loads in kN: a list `11,10,8` or a range `start:stop:step`.
    #[arg(long = "loads-kn", value_name = "LIST")]
    pub loads_kn: String,
    /// Print a JSON array of rows (each with the tire's warnings at that load).
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print CSV.
    #[arg(long)]
    pub csv: bool,
}

/// Parses `11,10,8` or `2:24:0.5` (stop included when it falls on the grid).
pub fn parse_list_or_range(s: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    let num = |t: &str| -> anyhow::Result<f64> {
        let v: f64 = t
            .trim()
            .parse()
            .with_context(|| format!("{what}: `{t}` is not a number"))?;
        if !v.is_finite() {
            bail!("{what}: `{t}` is not finite");
        }
        Ok(v)
    };
    if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            bail!("{what}: a range is start:stop:step (got `{s}`)");
        }
        let (a, b, st) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if st <= 0.0 || b < a {
            bail!("{what}: a range needs stop >= start and step > 0 (got `{s}`)");
        }
        let n = ((b - a) / st + 1e-9).floor() as usize;
        if n > 1_000_000 {
            bail!("{what}: the range `{s}` has more than a million points");
        }
        Ok((0..=n).map(|i| a + i as f64 * st).collect())
    } else {
        s.split(',').map(num).collect()
    }
}

pub fn run(args: TireArgs) -> anyhow::Result<()> {
    let sc = args.scenario.load()?;
    let m = &sc.machine;
    let Some(tire) = m.tires.iter().find(|t| t.name == args.tire) else {
        bail!(
            "--tire {}: no such tire; the scenario defines: {}",
            args.tire,
            m.tires
                .iter()
                .map(|t| t.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    };
    let loads = parse_list_or_range(&args.loads_kn, "--loads-kn")?;
    if let Some(bad) = loads.iter().find(|w| **w <= 0.0) {
        bail!("--loads-kn: every load must be > 0 kN (got {})", Sig(*bad));
    }
    let overrides = args.scenario.overrides();
    let mut rows = Vec::with_capacity(loads.len());
    let mut warnings = Vec::new();
    for w_kn in &loads {
        // The refusal names the tire, the load and the fields behind it.
        let state = blame::solve_tire(&sc, &overrides, tire, w_kn * 1e3)?;
        warnings.extend(state.warnings.iter().map(|w| (*w_kn, w.clone())));
        rows.push(TireRecord::from_tire(&tire.name, &state));
    }
    // Before anything is printed, in any format: a NaN must not pass as `null` or `NaN`.
    ensure_finite(&rows)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else if args.csv {
        // The columns of `tire --json`'s keys, by the one column table.
        print!("{}", boomsim::output::columns::to_csv(&rows)?);
    } else {
        println!(
            "tire `{}` on {} (entry arc {}), mode setting {}",
            tire.name,
            m.soil.name,
            m.options.entry_arc.name(),
            tire.mode.name()
        );
        println!(
            "{:>7} {:>8} {:>8} {:>9} {:>8} {:>7} {:>8} {:>7} {:>7} {:>7} {:>7}",
            "W kN",
            "l m",
            "b m",
            "area m2",
            "delta m",
            "z0 m",
            "p_gr kPa",
            "R_c kN",
            "R_f kN",
            "R_x kN",
            "f"
        );
        for r in rows.iter().map(|r| &r.wheel) {
            println!(
                "{:>7.2} {:>8.4} {:>8.4} {:>9.5} {:>8.4} {:>7.4} {:>8.1} {:>7.4} {:>7.4} {:>7.4} {:>7.4}  {}/{}",
                r.normal_load_n / 1e3,
                r.contact_length_m,
                r.contact_width_m,
                r.contact_area_m2,
                r.deflection_m,
                r.sinkage_m,
                r.ground_pressure_pa / 1e3,
                r.compaction_resistance_n / 1e3,
                r.flexing_resistance_n / 1e3,
                r.rolling_resistance_n / 1e3,
                r.rolling_resistance_coefficient,
                r.mode_predicted,
                r.mode_used
            );
        }
    }
    for line in summarise_warnings(&warnings) {
        eprintln!("warning: {line}");
    }
    Ok(())
}

/// One line per kind of warning, not one per load: warnings of the same code are grouped, with
/// how many loads they concern; the first of each group is shown in full.
fn summarise_warnings(warnings: &[(f64, Warning)]) -> Vec<String> {
    let mut groups: Vec<(&Warning, Vec<f64>)> = Vec::new();
    for (load_kn, w) in warnings {
        match groups.iter_mut().find(|g| g.0.code() == w.code()) {
            Some(g) => g.1.push(*load_kn),
            None => groups.push((w, vec![*load_kn])),
        }
    }
    groups
        .into_iter()
        .map(|(first, loads)| {
            if loads.len() == 1 {
                first.to_string()
            } else {
                let lo = loads.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = loads.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                format!(
                    "{first} [and the same kind ({}) at {} more load{}, {} to {} kN]",
                    first.code(),
                    loads.len() - 1,
                    if loads.len() == 2 { "" } else { "s" },
                    Sig(lo),
                    Sig(hi)
                )
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use boomsim::physics::TireMode;

    #[test]
    fn warnings_of_the_same_code_are_grouped() {
        let forced = |load_n: f64, critical_pressure_pa: f64| Warning::ModeForced {
            tire: "front".into(),
            load_n,
            used: TireMode::Rigid,
            predicted: TireMode::Elastic,
            tire_pressure_pa: 250e3,
            critical_pressure_pa,
        };
        let bulldozing = Warning::BulldozingIgnored {
            tire: "front".into(),
            load_n: 3e3,
            sinkage_m: 0.05,
            threshold_m: 0.04,
        };
        let w = vec![
            (2.0, forced(2e3, 64e3)),
            (3.0, forced(3e3, 82e3)),
            (3.0, bulldozing.clone()),
        ];
        let s = summarise_warnings(&w);
        assert_eq!(s.len(), 2, "{s:?}");
        assert!(s[0].starts_with(&w[0].1.to_string()), "{s:?}");
        assert!(
            s[0].ends_with("[and the same kind (mode_forced) at 1 more load, 2 to 3 kN]"),
            "{s:?}"
        );
        assert_eq!(s[1], bulldozing.to_string());
    }
}
