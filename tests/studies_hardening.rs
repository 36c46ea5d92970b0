//! Issue 20, the studies: work counted before it starts (`uncertainty`, `plan`), shard counts
//! and the cluster environment, merges that do not trust their files, `plan`'s outputs
//! checked first and never over an input, numbers and messages in a sane form. Each case
//! through the binary, as a user meets it.

mod cli_support;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use cli_support::boomsim;

const SCATTER: [&str; 4] = [
    "--set",
    "soil.uncertainty.n.distribution=normal",
    "--set",
    "soil.uncertainty.n.sd=0.05",
];

/// `boomsim ARGS` (with the environment `env`), which must fail within `limit`; its stderr.
fn refused_within(args: &[&str], env: &[(&str, &str)], limit: Duration) -> String {
    let mut c = Command::new(env!("CARGO_BIN_EXE_boomsim"));
    c.args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX");
    for (k, v) in env {
        c.env(k, v);
    }
    let mut child = c.spawn().unwrap();
    let t = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error")).count(),
        1,
        "one error: {err}"
    );
    assert!(!err.contains("Caused by"), "said once: {err}");
    err
}

fn refused(args: &[&str]) -> String {
    refused_within(args, &[], Duration::from_secs(60))
}

fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn with_scatter<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut v = args.to_vec();
    v.extend(SCATTER);
    v
}

#[test]
fn uncertainty_counts_its_work_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("u");
    let out = out.to_str().unwrap();
    // The top of the documented sample range: refused at once, not an abort at 10.5 GB.
    let e = refused(&with_scatter(&[
        "uncertainty",
        "paper-fig4",
        "--samples",
        "1000000000",
        "--out",
        out,
    ]));
    assert!(
        e.contains("386000000000 pose-samples (386 poses x 1000000000 samples)")
            && e.contains("limit of 10000000000")
            && e.contains("--max-pose-samples"),
        "{e}"
    );
    // Past the documented range of the sample count.
    let e = refused(&with_scatter(&[
        "uncertainty",
        "paper-fig4",
        "--samples",
        "2e9",
        "--max-pose-samples",
        "1e15",
        "--out",
        out,
    ]));
    assert!(
        e.contains("--samples 2000000000 must be at most 1000000000"),
        "{e}"
    );
    // A route at the least stage: its stages counted from the route's length.
    let e = refused(&with_scatter(&[
        "uncertainty",
        "right-of-way",
        "--over",
        "route",
        "--stage-m",
        "1e-4",
        "--out",
        out,
    ]));
    assert!(
        e.contains("779405 route stages x 1000 samples")
            && e.contains("limit of 100000000")
            && e.contains("--max-pose-samples"),
        "{e}"
    );
    let e = refused(&with_scatter(&[
        "uncertainty",
        "right-of-way",
        "--over",
        "route",
        "--stage-m",
        "1e-4",
        "--max-poses",
        "1000",
        "--out",
        out,
    ]));
    assert!(
        e.contains("779405 stages per sample, above the limit of 1000 (--max-poses)"),
        "{e}"
    );
    // In a shard, the shard's share counts.
    let e = refused(&with_scatter(&[
        "uncertainty",
        "paper-fig4",
        "--samples",
        "100",
        "--shard",
        "0/2",
        "--max-pose-samples",
        "10000",
        "--out",
        out,
    ]));
    assert!(
        e.contains("19300 pose-samples (386 poses x 50 samples in this shard)"),
        "{e}"
    );
    assert!(!Path::new(out).join("shard-0-of-2.json").exists());
}

#[test]
fn shard_counts_are_bounded_and_no_shard_is_empty() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let e = refused(&with_scatter(&[
        "uncertainty",
        "paper-fig4",
        "--samples",
        "10",
        "--shard",
        "3/18446744073709551615",
        "--out",
        out,
    ]));
    assert!(e.contains("at most 1000000 shards"), "{e}");
    let e = refused(&with_scatter(&[
        "uncertainty",
        "paper-fig4",
        "--samples",
        "10",
        "--shard",
        "3/11",
        "--out",
        out,
    ]));
    assert!(
        e.contains("11 shards of 10 samples would leave shards empty; use at most 10 shards"),
        "{e}"
    );
    // The sweep's work units are its outer tuples: 30 deg and 1 m on paper-fig4 has 100.
    let e = refused(&[
        "sweep",
        "paper-fig4",
        "--step-deg",
        "30",
        "--ext-step-m",
        "1",
        "--shard",
        "5/101",
        "--out",
        out,
    ]);
    assert!(
        e.contains("the grid has 100 outer tuples") && e.contains("use at most 100 shards"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(out).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn slurm_ids_outside_the_array_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let args = with_scatter(&[
        "uncertainty",
        "paper-fig4",
        "--samples",
        "10",
        "--shard",
        "env",
        "--out",
        out,
    ]);
    let limit = Duration::from_secs(60);
    let e = refused_within(
        &args,
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_MAX", "6"),
        ],
        limit,
    );
    assert!(
        e.contains("SLURM_ARRAY_TASK_ID 1 is below SLURM_ARRAY_TASK_MIN 3"),
        "{e}"
    );
    let e = refused_within(
        &args,
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_MAX", "1"),
        ],
        limit,
    );
    assert!(
        e.contains("SLURM_ARRAY_TASK_MAX 1 is below SLURM_ARRAY_TASK_MIN 3"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(out).unwrap().count(),
        0,
        "nothing written"
    );
}

/// Two shards of a 20-sample study into `dir`.
fn two_uncertainty_shards(dir: &Path) {
    for i in ["0/2", "1/2"] {
        ok(boomsim(&with_scatter(&[
            "uncertainty",
            "paper-fig4",
            "--samples",
            "20",
            "--shard",
            i,
            "--out",
            dir.to_str().unwrap(),
        ])));
    }
}

#[test]
fn uncertainty_merge_does_not_trust_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    two_uncertainty_shards(d);
    let first = d.join("shard-0-of-2.json");
    let first = first.to_str().unwrap();
    let good: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("shard-1-of-2.json")).unwrap()).unwrap();
    let write = |name: &str, f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        f(&mut v);
        let p = d.join(name);
        std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let out = d.join("merged");
    let out = out.to_str().unwrap();
    type Edit<'a> = &'a dyn Fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 5] = [
        (
            "failed.json",
            &|v| v["counts"][0]["failed"] = (1u64 << 63).into(),
            "pose 0: counts 9223372036854775808 failed",
        ),
        (
            "flags.json",
            &|v| v["flags_b64"] = "".into(),
            "0 outcome bytes and 30880 R_x bytes decoded, expected 3860 and 30880",
        ),
        (
            "rx.json",
            &|v| {
                let t = v["rx_b64"].as_str().unwrap().to_string();
                v["rx_b64"] = t[..t.len() / 8 * 4].to_string().into();
            },
            "R_x bytes decoded",
        ),
        (
            "count.json",
            &|v| v["shard"][1] = u64::MAX.into(),
            "the count must be 1 to 1000000",
        ),
        (
            "sums.json",
            &|v| v["rx_sum_micro_n"][3] = 7.into(),
            "the counts or the R_x sums are not those of the rows",
        ),
    ];
    for (name, f, want) in cases {
        let p = write(name, f);
        let e = refused(&["uncertainty", "merge", first, &p, "--out", out]);
        assert!(e.contains(&p) && e.contains(want), "{name}: {e}");
    }
    assert!(!Path::new(out).exists(), "nothing merged");
    let e = refused(&["uncertainty", "merge", first, "/dev/zero", "--out", out]);
    assert!(
        e.contains("/dev/zero is a device, FIFO or socket, not a regular file"),
        "{e}"
    );
    #[cfg(unix)]
    {
        let fifo = d.join("fifo.json");
        assert!(Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success());
        let fifo = fifo.to_str().unwrap();
        let limit = Duration::from_secs(30);
        let e = refused_within(
            &["uncertainty", "merge", first, fifo, "--out", out],
            &[],
            limit,
        );
        assert!(
            e.contains(&format!("{fifo} is a device, FIFO or socket")),
            "{e}"
        );
        let e = refused_within(&["sweep", "merge", fifo, "--out", out], &[], limit);
        assert!(
            e.contains(&format!("{fifo} is a device, FIFO or socket")),
            "{e}"
        );
    }
    let e = refused(&["sweep", "merge", "/dev/zero", "--out", out]);
    assert!(e.contains("/dev/zero is a device"), "{e}");
}

#[test]
fn sweep_merge_says_once_which_setting_differs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let shard = |step: &str, i: &str, extra: &[&str]| {
        let out = d.join(format!("s{step}{}", extra.len()));
        let mut a = vec![
            "sweep",
            "paper-fig4",
            "--step-deg",
            step,
            "--ext-step-m",
            "1",
            "--shard",
            i,
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(extra);
        ok(boomsim(&a));
        out.join(format!("shard-{}-of-2.json", &i[..1]))
            .to_str()
            .unwrap()
            .to_string()
    };
    let a = shard("30", "0/2", &[]);
    let b = shard("45", "1/2", &[]);
    let c = shard("30", "1/2", &["--set", "pose.theta1_deg=10"]);
    let out = d.join("m");
    let out = out.to_str().unwrap();
    let e = refused(&["sweep", "merge", &a, &b, "--out", out]);
    assert!(
        e.contains(&format!(
            "{b}: does not merge with {a}: --step-deg differs (30 in the first, 45 in this one)"
        )),
        "{e}"
    );
    assert_eq!(e.matches("preset:paper-fig4").count(), 0, "{e}");
    let e = refused(&["sweep", "merge", &a, &c, "--out", out]);
    assert!(
        e.contains("the resolved scenario differs (`theta1_deg = 0.0` in the first, `theta1_deg = 10.0` in this one)"),
        "{e}"
    );
    let e = refused(&["sweep", "merge", &a, &a, "--out", out]);
    assert_eq!(e.matches("covered twice").count(), 1, "{e}");
}

#[test]
fn plan_counts_its_work_and_prints_counts_in_a_sane_form() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let out = out.to_str().unwrap();
    let e = refused(&[
        "plan",
        "right-of-way",
        "--goal",
        "min-energy",
        "--stage-m",
        "0.05",
        "--lattice",
        "theta1=0.5,theta3=0.5",
        "--out",
        out,
    ]);
    assert!(
        e.contains("226118880 stage-poses (1560 stages of 0.05 m over the route's 77.9403 m x 144948 lattice poses), above the limit of 20000000")
            && e.contains("--max-stage-poses"),
        "{e}"
    );
    let e = refused(&[
        "plan",
        "right-of-way",
        "--goal",
        "min-energy",
        "--lattice",
        "ext=1e-300",
        "--out",
        out,
    ]);
    assert!(
        e.contains("the lattice would hold 3.683e300 poses, above the limit of 1048576"),
        "{e}"
    );
    assert!(!e.contains("00000000000000000000"), "{e}");
}

#[test]
fn plan_checks_its_outputs_first_and_never_overwrites_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A scenario saved as NAME-plan.toml, whose plan would be written over it.
    let text = std::fs::read_to_string("assets/scenarios/terrain-demo.toml").unwrap();
    let name = text
        .lines()
        .find_map(|l| l.strip_prefix("name = \""))
        .and_then(|l| l.strip_suffix('"'))
        .expect("the demo has a name")
        .to_string();
    let input = d.join(format!("{name}-plan.toml"));
    // Terrain and soil-map paths stay relative to the assets folder.
    let abs = std::fs::canonicalize("assets/scenarios").unwrap();
    let text = text.replace("file = \"", &format!("file = \"{}/", abs.display()));
    std::fs::write(&input, &text).unwrap();
    let before = std::fs::read(&input).unwrap();
    let args = |out: &str| {
        vec![
            "plan".to_string(),
            input.to_str().unwrap().to_string(),
            "--goal".into(),
            "min-energy".into(),
            "--out".into(),
            out.to_string(),
        ]
    };
    let t = Instant::now();
    for out in [
        d.to_str().unwrap().to_string(),
        format!(
            "{}/../{}/.",
            d.display(),
            d.file_name().unwrap().to_str().unwrap()
        ),
    ] {
        let a = args(&out);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let e = refused(&a);
        assert!(
            e.contains("this output would replace an input of the scenario")
                && e.contains(input.to_str().unwrap()),
            "{e}"
        );
    }
    assert_eq!(std::fs::read(&input).unwrap(), before, "the input is kept");
    assert!(!d.join("plan.json").exists());
    // plan.json a folder: refused before the work.
    let o = d.join("o");
    std::fs::create_dir_all(o.join("plan.json")).unwrap();
    let a = args(o.to_str().unwrap());
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let e = refused(&a);
    assert!(e.contains("plan.json is a directory"), "{e}");
    assert!(
        t.elapsed() < Duration::from_secs(20),
        "refused before planning"
    );
}

#[test]
fn uncertainty_help_describes_the_whole_pose_grid() {
    let help = ok(boomsim(&["uncertainty", "--help"]));
    let line = help
        .lines()
        .find(|l| l.trim_start().starts_with("- pose-grid:"))
        .expect("the pose-grid value is described");
    assert!(
        line.contains("whole grid") && line.contains("--step-deg") && !line.contains("the rest at"),
        "{line}"
    );
}
