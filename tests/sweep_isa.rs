//! The whole sweep (kernel, tire lookups, reductions, the workers' merge, the summary) gives
//! the same results bit for bit on every instruction set this CPU runs.

use boomsim::physics::{Ground, Machine, Pose};
use boomsim::sweep::fixture::{pose_deg, reference_like_machine};
use boomsim::sweep::grid::{GridSpec, Shard};
use boomsim::sweep::report::{summary, ShardFile};
use boomsim::sweep::run::{sweep, SweepError, SweepOptions};
use boomsim::sweep::simd::Isa;

/// The shard file and the summary as JSON (floats round-trip bit-exactly), less the timings.
fn results(machine: &Machine, pose: &Pose, isa: Isa, map_max: (usize, usize)) -> (String, String) {
    let out = sweep(
        machine,
        pose,
        SweepOptions {
            grid: GridSpec {
                // Coarse (the histogram probe is as coarse): a few seconds in a debug build.
                step_deg: 10.0,
                ext_step_m: 1.0,
            },
            map_max,
            isa,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        out.isa, isa,
        "the sweep ran on the instruction set it was given"
    );
    let mut f = ShardFile::new(out, "isa", "test", "toml", Shard::WHOLE);
    (f.setup_s, f.sweep_s) = (0.0, 0.0);
    let mut s = serde_json::to_value(summary(&f, vec![])).unwrap();
    for k in ["elapsed_s", "setup_s", "sweep_s", "poses_per_s"] {
        s.as_object_mut().unwrap().remove(k);
    }
    (f.to_json(), s.to_string())
}

/// The portable results, after checking that every other available set gives the same.
fn same_on_every_isa(machine: &Machine, pose: &Pose, map_max: (usize, usize)) -> String {
    let isas = Isa::available();
    let reference = results(machine, pose, Isa::Portable, map_max);
    for &isa in &isas[1..] {
        let got = results(machine, pose, isa, map_max);
        assert!(
            got.0 == reference.0,
            "{isa}: the merged sweep state differs from portable"
        );
        assert!(
            got.1 == reference.1,
            "{isa}: the summary differs from portable"
        );
    }
    eprintln!("compared: {isas:?}");
    reference.0
}

#[test]
fn paper_preset_is_bit_identical_on_every_isa() {
    // Every lane clean: the one-pass lane reduction (with the worst-margin row) and the batch
    // tire lookups.
    let sc = boomsim::scenario::load("paper-fig4", &[]).unwrap();
    same_on_every_isa(&sc.machine, &sc.pose, (512, 256));
}

#[test]
fn rollover_liftoff_and_interference_are_bit_identical_on_every_isa() {
    // A side slope and a heavy bucket on the fixture: rollover, lift-off, interference and the
    // slow statics path all occur, so lanes go pose by pose too.
    let mut m = reference_like_machine();
    m.ground = Ground {
        side_tilt_rad: 8f64.to_radians(),
        inclination_rad: 3f64.to_radians(),
    };
    m.boom.payload_kg = 700.0;
    let pose = pose_deg(0.0, 15.0, 0.0, 0.0, 3.683);
    // Binned maps too (several theta1 and theta3 values per cell).
    let json = same_on_every_isa(&m, &pose, (8, 4));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let a = &v["accum"];
    for k in ["poses_rollover", "poses_liftoff", "poses_interfering"] {
        assert!(
            a[k].as_u64().unwrap() > 0,
            "{k} is zero: the case tests less than it says"
        );
    }
    // Some lanes clean (the vector reductions) and some not (pose by pose).
    assert!(a["poses_rollover"].as_u64() < a["poses_evaluated"].as_u64());
    assert!(a["worst_margin"]["x_bins"]["factor"].as_u64().unwrap() > 1);
}

#[test]
fn an_isa_this_cpu_lacks_is_refused() {
    let sc = boomsim::scenario::load("paper-fig4", &[]).unwrap();
    for isa in Isa::ALL.into_iter().filter(|i| !i.is_supported()) {
        let r = sweep(
            &sc.machine,
            &sc.pose,
            SweepOptions {
                isa,
                ..Default::default()
            },
        );
        let Err(SweepError::Isa(e)) = r else {
            panic!("{isa} accepted on a CPU without it");
        };
        assert!(e.to_string().contains(isa.name()), "{e}");
    }
}
