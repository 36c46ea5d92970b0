//! Sharded and unsharded sweeps give identical results, through the shard files too.

use boomsim::physics::Ground;
use boomsim::sweep::fixture::{pose_deg, reference_like_machine};
use boomsim::sweep::grid::{GridSpec, Shard};
use boomsim::sweep::reduce::{MAP_MAX_X, MAP_MAX_Y};
use boomsim::sweep::report::{summary, ShardFile};
use boomsim::sweep::run::{sweep, SweepOptions};

fn run(machine: &boomsim::physics::Machine, shard: Shard) -> ShardFile {
    run_maps(machine, shard, (MAP_MAX_X, MAP_MAX_Y))
}

fn run_maps(
    machine: &boomsim::physics::Machine,
    shard: Shard,
    map_max: (usize, usize),
) -> ShardFile {
    let out = sweep(
        machine,
        &pose_deg(0.0, 15.0, 0.0, 0.0, 3.683),
        SweepOptions {
            grid: GridSpec {
                step_deg: 6.0,
                ext_step_m: 0.5,
            },
            shard,
            progress: false,
            map_max,
            ..Default::default()
        },
    )
    .unwrap();
    ShardFile::new(out, "fixture", "test", "fixture-toml", shard)
}

#[test]
fn shards_merge_to_the_unsharded_result() {
    // A side slope and a heavy bucket, so that rollover, lift-off and interference all occur
    // and every reduction has something to merge.
    let m = side_slope_machine();
    let whole = run(&m, Shard::WHOLE);
    let a = &whole.accum;
    assert!(
        a.poses_rollover > 0 && a.poses_interfering > 0 && a.poses_liftoff > 0,
        "{a:?}"
    );
    assert!(a.front.len() > 1);
    for n in [2u64, 3, 7] {
        // Merge in reverse order, through JSON, as `boomsim sweep merge` would.
        let mut parts: Vec<ShardFile> = (0..n)
            .rev()
            .map(|i| {
                let f = run(&m, Shard::new(i, n).unwrap());
                serde_json::from_str(&f.to_json()).unwrap()
            })
            .collect();
        let mut merged = parts.remove(0);
        for p in &parts {
            merged.merge(p).unwrap();
        }
        let (va, vb) = (
            serde_json::to_value(&merged.accum).unwrap(),
            serde_json::to_value(&whole.accum).unwrap(),
        );
        let differing: Vec<&String> = va
            .as_object()
            .unwrap()
            .iter()
            .filter(|(k, v)| vb.get(k.as_str()) != Some(v))
            .map(|(k, _)| k)
            .collect();
        assert!(differing.is_empty(), "{n} shards differ in {differing:?}");
        assert_eq!(merged.accum, whole.accum, "{n} shards");
        let (mut s1, mut s2) = (summary(&merged, vec![]), summary(&whole, vec![]));
        for s in [&mut s1, &mut s2] {
            s.elapsed_s = 0.0;
            s.setup_s = 0.0;
            s.sweep_s = 0.0;
            s.poses_per_s = 0.0;
            s.shards.clear();
        }
        assert_eq!(s1, s2);
        assert!(s1.complete);
    }
}

#[test]
fn overlapping_or_foreign_shards_are_refused() {
    let m = reference_like_machine();
    let a = run(&m, Shard::new(0, 2).unwrap());
    let mut twice = a.clone();
    assert!(twice.merge(&a).is_err(), "the same shard twice");
    let mut other = run(&m, Shard::new(1, 2).unwrap());
    other.scenario_toml = "another scenario".into();
    let mut b = a.clone();
    assert!(b.merge(&other).is_err(), "shards of another scenario");
    // Shards whose histograms were binned differently do not merge.
    let mut c = a.clone();
    let mut shifted = run(&m, Shard::new(1, 2).unwrap());
    shifted.accum.hist_rx.lo += 1.0;
    assert!(
        c.merge(&shifted).is_err(),
        "shards with other histogram ranges"
    );
    // One half alone is a partial result.
    assert!(!summary(&a, vec![]).complete);
}

/// The histogram ranges come from a coarse probe of the poses, not from the a-priori bounds:
/// the values spread over many bins, almost none fall outside, and every counted pose is in
/// exactly one bin.
#[test]
fn histogram_ranges_fit_the_poses() {
    let a = run(&side_slope_machine(), Shard::WHOLE).accum;
    let in_equilibrium = a.poses_evaluated - a.poses_failed - a.poses_rollover;
    let mut hists = vec![(&a.hist_rx, in_equilibrium)];
    hists.extend(a.hist_load.iter().map(|h| (h, in_equilibrium)));
    hists.push((&a.hist_margin, a.poses_evaluated - a.poses_failed));
    for (h, n) in hists {
        let total: u64 = h.counts.iter().sum::<u64>() + h.under + h.over;
        assert_eq!(total, n, "{}", h.quantity);
        let used = h.counts.iter().filter(|&&c| c > 0).count();
        assert!(
            used >= h.counts.len() / 4,
            "{}: {used} bins used",
            h.quantity
        );
        assert!(
            (h.under + h.over) * 100 <= n,
            "{}: {} outside",
            h.quantity,
            h.under + h.over
        );
    }
    // Tighter than the a-priori R_x bound (one tire under the whole weight).
    assert!(a.hist_rx.hi - a.hist_rx.lo < 0.5 * a.front_rx_step_n * 4096.0);
}

fn side_slope_machine() -> boomsim::physics::Machine {
    let mut m = reference_like_machine();
    m.ground = Ground {
        side_tilt_rad: 8f64.to_radians(),
        inclination_rad: 3f64.to_radians(),
    };
    m.boom.payload_kg = 700.0;
    m
}

/// Maps coarser than the grid (several grid values a cell): each binned cell is the reduction
/// of the full-resolution cells it holds (least margin, largest R_x, summed counts), and shards
/// still merge to the unsharded result.
#[test]
fn binned_maps_reduce_the_full_maps_and_merge() {
    let m = side_slope_machine();
    let full = run(&m, Shard::WHOLE).accum;
    let (mx, my) = (5, 3);
    let binned = run_maps(&m, Shard::WHOLE, (mx, my)).accum;
    let fm = &full.worst_margin;
    let bm = &binned.worst_margin;
    assert!(bm.nx <= mx && bm.ny <= my && bm.x_bins.factor > 1 && bm.y_bins.factor > 1);
    assert_eq!((fm.x_bins.factor, fm.y_bins.factor), (1, 1));
    type Pick = fn(f64, f64) -> f64;
    let maps: [(
        &boomsim::sweep::reduce::Map2,
        &boomsim::sweep::reduce::Map2,
        Pick,
    ); 3] = [
        (fm, bm, f64::min),
        (&full.slice_margin, &binned.slice_margin, f64::min),
        (&full.slice_rx, &binned.slice_rx, f64::max),
    ];
    let mut cells_checked = 0;
    for (f, b, pick) in maps {
        for cy in 0..b.ny {
            for cx in 0..b.nx {
                let mut want: Option<f64> = None;
                for y in b.y_bins.range(cy) {
                    for x in b.x_bins.range(cx) {
                        if let Some(v) = f.cells[x + f.nx * y] {
                            want = Some(want.map_or(v, |w| pick(w, v)));
                        }
                    }
                }
                assert_eq!(
                    b.cells[cx + b.nx * cy],
                    want,
                    "{} cell {cx},{cy}",
                    b.quantity
                );
                cells_checked += want.is_some() as usize;
            }
        }
    }
    assert!(cells_checked > 10);
    let (fr, br) = (&full.rollover_map, &binned.rollover_map);
    let mut rolled = 0;
    for cy in 0..br.ny {
        for cx in 0..br.nx {
            let sum = |v: &Vec<u64>| {
                br.y_bins
                    .range(cy)
                    .flat_map(|y| br.x_bins.range(cx).map(move |x| x + fr.nx * y))
                    .map(|i| v[i])
                    .sum::<u64>()
            };
            assert_eq!(br.rollover[cx + br.nx * cy], sum(&fr.rollover));
            assert_eq!(br.evaluated[cx + br.nx * cy], sum(&fr.evaluated));
            rolled += br.rollover[cx + br.nx * cy];
        }
    }
    assert_eq!(rolled, full.poses_rollover);
    // Everything else is the same as at full resolution.
    assert_eq!(binned.hist_margin, full.hist_margin);
    assert_eq!(binned.front, full.front);
    let mut parts: Vec<ShardFile> = (0..3)
        .rev()
        .map(|i| {
            let f = run_maps(&m, Shard::new(i, 3).unwrap(), (mx, my));
            serde_json::from_str(&f.to_json()).unwrap()
        })
        .collect();
    let mut merged = parts.remove(0);
    for p in &parts {
        merged.merge(p).unwrap();
    }
    assert_eq!(merged.accum, binned);
}
