//! `rutgrid sweep`: plans that validate every point, idempotent points that survive a
//! kill, status and collect (CSV and Parquet) — and the real engines: GNU parallel and a
//! single-node Slurm (`scripts/slurm-single-node`, started by `.ci/run`). These tests fail,
//! not skip, when the engines are missing.

mod common;

use common::csv_text as csv_table;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rutgrid"));
    c.env_remove("XDG_RUNTIME_DIR");
    c
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = bin().args(args).output().expect("run rutgrid");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rutgrid-sweep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The small Xia run (8 cm grid, 0.4 s settle) with `axes` appended.
fn sweep_file(d: &Path, duration: &str, axes: &str) -> PathBuf {
    let text = format!(
        r#"name = "test"
scene = "{}"
command = "run"
set = ["terrain.cell_m=0.08", "terrain.size_m=[12.0, 3.2]", "sim.settle_s=0.4", "sim.dt_s=0.004",
       "sim.duration_s={duration}", "report.window_s=[0.2, 0.6]"]
{axes}
"#,
        root().join("scenes/xia2023_four_track.toml").display()
    );
    let p = d.join("sweep.toml");
    std::fs::write(&p, text).unwrap();
    p
}

const SPEED_C: &str = r#"
[[axis]]
key = "vehicle.drive.left"
values = [[[0.0, 0.4, 0.0, 60.0]], [[0.0, 0.4, 0.0, 80.0]], [[0.0, 0.4, 0.0, 100.0]], [[0.0, 0.4, 0.0, 126.7606]]]
[[axis]]
key = "soil.c_pa"
range = [4000.0, 6000.0, 2]
"#;

/// The names of the entries of `dir` that `pick` keeps.
fn names_in(dir: &Path, pick: impl Fn(&str) -> bool) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| pick(n))
        .collect()
}

/// A point whose status.json was damaged after its run is a failure naming the file, not a
/// point silently counted as never run; `sweep run` runs it again.
#[test]
fn a_damaged_status_is_a_failure_that_reruns() {
    let d = dir("damaged");
    let f = sweep_file(
        &d,
        "0.6",
        "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [4000.0]\n",
    );
    let out = d.join("s");
    let (ok, _, err) = plan(&f, &out, &["--adapter", "cpu"]);
    assert!(ok, "{err}");
    let o = out.to_str().unwrap();
    let (ok, _, err) = run(&["sweep", "run", o, "--index", "0", "--quiet"]);
    assert!(ok, "{err}");
    std::fs::write(out.join("points/000000/status.json"), "{\"status\": \"do").unwrap();
    let (ok, so, err) = run(&["sweep", "status", o]);
    assert!(ok, "{err}");
    assert!(
        so.contains("1 points: 0 done, 1 failed, 0 missing")
            && so.contains("failed 0: its status.json is damaged (EOF while parsing"),
        "{so}"
    );
    let (ok, _, err) = run(&["sweep", "run", o, "--all", "--quiet"]);
    assert!(ok, "{err}");
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("1 points: 1 done"), "{so}");
    let _ = std::fs::remove_dir_all(&d);
}

fn plan(file: &Path, out: &Path, extra: &[&str]) -> (bool, String, String) {
    let mut a = vec![
        "sweep",
        "plan",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--max-parallel",
        "2",
    ];
    a.extend_from_slice(extra);
    run(&a)
}

fn manifest(out: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(out.join("manifest.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// A grid of 4 × 2 points in order (first axis slowest), the launchers for exactly those
/// points, --set on every point; zip, log ranges and seeded samples.
#[test]
fn plan_expands_axes_and_writes_the_launchers() {
    let d = dir("plan");
    let f = sweep_file(&d, "0.6", SPEED_C);
    let out = d.join("s");
    let (ok, so, se) = plan(&f, &out, &["--set", "soil.n=0.5", "--adapter", "cpu"]);
    assert!(ok, "{se}");
    assert!(so.contains("8 points"), "{so}");
    let m = manifest(&out);
    assert_eq!(m.len(), 8);
    for (i, p) in m.iter().enumerate() {
        assert_eq!(p["index"], i);
        assert_eq!(p["out"], format!("points/{i:06}"));
        let sets: Vec<&str> = p["sets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        assert!(sets.contains(&"soil.n=0.5"), "{sets:?}");
    }
    assert_eq!(m[0]["overrides"]["soil.c_pa"], 4000.0);
    assert_eq!(m[1]["overrides"]["soil.c_pa"], 6000.0);
    assert_eq!(m[2]["overrides"]["vehicle.drive.left"][0][3], 80.0);
    let sb = std::fs::read_to_string(out.join("slurm.sbatch")).unwrap();
    assert!(sb.contains("#SBATCH --array=0-7%2"), "{sb}");
    assert!(
        sb.contains("sweep run") && sb.contains("--adapter cpu"),
        "{sb}"
    );
    let k8s = std::fs::read_to_string(out.join("k8s-job.yaml")).unwrap();
    for must in [
        "completionMode: Indexed",
        "completions: 8",
        "parallelism: 2",
        "kind: Job",
    ] {
        assert!(k8s.contains(must), "{must}: {k8s}");
    }
    let par = std::fs::read_to_string(out.join("parallel.sh")).unwrap();
    assert!(
        par.contains("parallel --quote -j 2") && par.contains("$(seq 0 7)"),
        "{par}"
    );
    assert!(out.join("scenes/00_xia2023_four_track.toml").is_file());

    // zip, log_range and a seeded sample.
    let zip = r#"mode = "zip"
[[axis]]
key = "soil.kphi"
log_range = [1.0e5, 1.0e7, 3]
[[axis]]
key = "soil.c_pa"
values = [4000.0, 5000.0, 6000.0]
"#;
    let f = sweep_file(&d, "0.6", zip);
    let (ok, _, se) = plan(&f, &d.join("z"), &[]);
    assert!(ok, "{se}");
    let m = manifest(&d.join("z"));
    let k: Vec<f64> = m
        .iter()
        .map(|p| p["overrides"]["soil.kphi"].as_f64().unwrap())
        .collect();
    assert_eq!(k, vec![1.0e5, 1.0e6, 1.0e7]);
    assert_eq!(m[2]["overrides"]["soil.c_pa"], 6000.0);
    let sample = format!("{SPEED_C}\n[sample]\ncount = 3\nseed = 7\n");
    let f = sweep_file(&d, "0.6", &sample);
    let picks: Vec<Vec<serde_json::Value>> = ["a", "b"]
        .iter()
        .map(|t| {
            assert!(plan(&f, &d.join(t), &[]).0);
            manifest(&d.join(t))
                .iter()
                .map(|p| p["overrides"].clone())
                .collect()
        })
        .collect();
    assert_eq!(picks[0].len(), 3);
    assert_eq!(picks[0], picks[1], "the same seed keeps the same points");
}

/// A bad point fails the plan, naming its index, its overrides and the key; bad sweep
/// files name the sweep key.
#[test]
fn plan_refuses_a_bad_point_or_file() {
    let d = dir("bad");
    let axes = "[[axis]]\nkey = \"soil.n\"\nvalues = [0.5, 0.7, 9.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let (ok, _, err) = plan(&f, &d.join("s"), &[]);
    assert!(!ok);
    assert_eq!(err.lines().count(), 1, "{err}");
    for must in ["sweep point 2", "soil.n=9", "soil.n", "allowed"] {
        assert!(err.contains(must), "{must}: {err}");
    }
    assert!(
        !d.join("s/manifest.jsonl").exists(),
        "no manifest for a failed plan"
    );
    for (axes, must) in [
        ("[[axis]]\nkey = \"soil.n\"\n", "exactly one of values"),
        ("[[axis]]\nkey = \"soil.kphi\"\nlog_range = [0.0, 1.0, 3]\n", "> 0"),
        ("[[axis]]\nkey = \"soil.n\"\nrange = [0.5, 0.6, 2.5]\n", "count"),
        ("colour = 1\n", "unknown field `colour`"),
        ("mode = \"zip\"\n[[axis]]\nkey = \"soil.n\"\nvalues = [0.5]\n[[axis]]\nkey = \"soil.c_pa\"\nvalues = [1.0, 2.0]\n", "one length"),
        ("[[axis]]\nkey = \"soil.nope\"\nvalues = [1.0]\n", "unknown field `nope`"),
    ] {
        let f = sweep_file(&d, "0.6", axes);
        let (ok, _, err) = plan(&f, &d.join("t"), &[]);
        assert!(!ok && err.contains(must), "{axes}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // A command whose table the scene lacks, named as the sweep file spells it.
    let f = sweep_file(&d, "0.6", "[[axis]]\nkey = \"soil.n\"\nvalues = [0.5]\n");
    let text = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&f, text.replace("command = \"run\"", "command = \"plate\"")).unwrap();
    let (ok, _, err) = plan(&f, &d.join("u"), &[]);
    assert!(
        !ok && err.contains("has no [plate] table for command = \"plate\""),
        "{err}"
    );
    // An override that is not KEY=VALUE, named where it was written: the sweep file's
    // `set` entry, or the plan's own --set (not as a failure of point 0).
    let f = sweep_file(&d, "0.6", "[[axis]]\nkey = \"soil.n\"\nvalues = [0.5]\n");
    let text = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&f, text.replace("set = [", "set = [\"oops\", ")).unwrap();
    let (ok, _, err) = plan(&f, &d.join("v"), &[]);
    let want = format!(
        "error: {}: set[0]: \"oops\": expected KEY.PATH=VALUE\n",
        f.display()
    );
    assert!(!ok && err == want, "{err}");
    std::fs::write(&f, text).unwrap();
    let (ok, _, err) = plan(&f, &d.join("v"), &["--set", "oops"]);
    assert!(
        !ok && err == "error: --set oops: expected KEY.PATH=VALUE\n",
        "{err}"
    );
    assert!(!d.join("v").exists());
}

/// The plan builds each point's body as its run will: a rig that does not fit its terrain
/// on the point's grid (the Janarthanan track at 5 cm, whose margins grow with the cell)
/// fails the plan, naming the point and the terrain key, instead of failing on the cluster.
#[test]
fn plan_refuses_a_rig_that_does_not_fit() {
    let d = dir("rigfit");
    std::fs::create_dir_all(&d).unwrap();
    let f = d.join("rig.toml");
    let scene = root().join("scenes/janarthanan2024_two_track.toml");
    std::fs::write(
        &f,
        format!(
            "scene = {:?}\ncommand = \"drawbar\"\nslip = \"0.1:0.2:0.1\"\n[[axis]]\nkey = \"soil.c_pa\"\nvalues = [1500.0, 2000.0]\n",
            scene.display().to_string()
        ),
    )
    .unwrap();
    let (ok, _, err) = plan(&f, &d.join("s"), &["--set", "terrain.cell_m=0.05"]);
    assert!(!ok, "planned a rig that does not fit");
    assert_eq!(err.lines().count(), 1, "{err}");
    for must in [
        "sweep point 0",
        "terrain.size_m[0]",
        "too short for the rig",
    ] {
        assert!(err.contains(must), "{must}: {err}");
    }
    // The shipped example sets a longer terrain: it plans at 5 cm.
    let (ok, _, err) = plan(
        &root().join("sweeps/two_vs_four_strength.toml"),
        &d.join("t"),
        &["--set", "terrain.cell_m=0.05"],
    );
    assert!(ok, "{err}");
}

/// `plan --adapter cpu` is kept in the manifest: a `sweep run` without `--adapter` (as a
/// hand-typed `parallel` line would be) runs the point on the CPU twins; `--adapter` still
/// overrides it.
#[test]
fn the_plans_adapter_is_used_by_sweep_run() {
    let d = dir("adapter");
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [5000.0, 6000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    let (ok, _, err) = plan(&f, &out, &["--adapter", "cpu"]);
    assert!(ok, "{err}");
    assert_eq!(manifest(&out)[0]["adapter"], "cpu");
    let o = out.to_str().unwrap();
    let (ok, _, err) = run(&["sweep", "run", o, "--index", "0", "--quiet"]);
    assert!(ok, "{err}");
    let summary = std::fs::read_to_string(out.join("points/000000/summary.json")).unwrap();
    assert!(summary.contains("CPU twin"), "{summary}");
    let (ok, _, err) = run(&[
        "sweep",
        "run",
        o,
        "--index",
        "1",
        "--adapter",
        "software",
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let summary = std::fs::read_to_string(out.join("points/000001/summary.json")).unwrap();
    assert!(!summary.contains("CPU twin"), "{summary}");
}

/// The README's sweep example, exactly as printed (its `sh` block under "## Sweeps"), run
/// by bash with `rutgrid` on PATH in a folder where `sweeps/` and `scenes/` are the
/// repository's: every point is done, none fails, and collect writes the whole table.
#[test]
fn the_readme_sweep_example_runs_as_printed() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let sec = &readme[readme.find("## Sweeps").expect("a Sweeps section")..];
    let start = sec.find("```sh\n").expect("an sh block") + 6;
    let block = &sec[start..start + sec[start..].find("```").unwrap()];
    let d = dir("readme");
    for sub in ["sweeps", "scenes"] {
        std::os::unix::fs::symlink(root().join(sub), d.join(sub)).unwrap();
    }
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_rutgrid")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("bash")
        .args(["-euo", "pipefail", "-c", block])
        .current_dir(&d)
        .env("PATH", path)
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("bash");
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{block}\n{so}\n{se}");
    assert!(so.contains("6 points: 6 done, 0 failed, 0 missing"), "{so}");
    let (h, rows) = csv_table(&d.join("out/s/results.csv"));
    assert!(h.contains(&"soil.c_pa".to_string()), "{h:?}");
    assert_eq!(rows.len(), 6 * 4, "6 points × 4 slips");
    let failed = std::fs::read_to_string(d.join("out/s/failed.csv")).unwrap();
    assert_eq!(failed.trim(), "index,state,reason");
    assert!(d.join("out/s/results.png").exists());
}

/// A point killed mid-run leaves no point folder; rerunning the sweep runs only the
/// unfinished points (the finished ones keep their files untouched) and gives the same
/// results as runs that were never interrupted. A point whose run fails records why.
#[test]
fn a_killed_point_reruns_alone_and_failures_are_recorded() {
    // Point 2 (12 s at dt 2 ms, 6 200 steps: about 4 s here, where 6 s at 4 ms now ends
    // in 2 s) must still be running 1.5 s after it starts.
    let d = dir("kill");
    let axes =
        "mode = \"zip\"\n[[axis]]\nkey = \"sim.duration_s\"\nvalues = [0.6, 0.6, 12.0, 0.6]\n\
                [[axis]]\nkey = \"sim.dt_s\"\nvalues = [0.004, 0.004, 0.002, 0.004]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    assert!(plan(&f, &out, &[]).0);
    let o = out.to_str().unwrap();
    for i in ["0", "1"] {
        let (ok, so, se) = run(&["sweep", "run", o, "--index", i]);
        assert!(ok && so.contains("done"), "{se}");
    }
    let stamp = |i: usize| {
        std::fs::metadata(out.join(format!("points/{i:06}/status.json")))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before = (stamp(0), stamp(1));
    let mut child = bin()
        .args(["sweep", "run", o, "--index", "2"])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "point 2 finished before the kill"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !out.join("points/000002").exists(),
        "a killed point left a folder"
    );
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("4 points: 2 done, 0 failed, 2 missing"), "{so}");
    assert!(so.contains("missing: 2,3"), "{so}");
    let (ok, so, se) = run(&["sweep", "run", o, "--all"]);
    assert!(ok, "{se}");
    assert!(
        so.contains("point 0: skipped (already done")
            && so.contains("point 1: skipped (already done"),
        "{so}"
    );
    assert!(
        so.contains("point 2: done") && so.contains("point 3: done"),
        "{so}"
    );
    assert_eq!((stamp(0), stamp(1)), before, "finished points were rerun");
    let leftovers = names_in(&out.join("points"), |n| n.starts_with('.'));
    assert!(
        leftovers.is_empty(),
        "temporary folders left: {leftovers:?}"
    );
    // Point 2 as a plain run: the same bytes.
    let m = manifest(&out);
    let mut args: Vec<String> = vec![
        "run".into(),
        out.join(m[2]["scene"].as_str().unwrap())
            .display()
            .to_string(),
        "--out".into(),
        d.join("plain").display().to_string(),
        "--quiet".into(),
    ];
    for s in m[2]["sets"].as_array().unwrap() {
        args.push("--set".into());
        args.push(s.as_str().unwrap().into());
    }
    let (ok, _, se) = run(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert!(ok, "{se}");
    assert_eq!(
        std::fs::read(out.join("points/000002/timeseries.csv")).unwrap(),
        std::fs::read(d.join("plain/timeseries.csv")).unwrap()
    );
    // A point that fails when it runs (its scene copy broken after the plan: refused as not
    // the scene planned, before it is read).
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [5000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("f");
    assert!(plan(&f, &out, &[]).0);
    std::fs::write(out.join("scenes/00_xia2023_four_track.toml"), "[terrain\n").unwrap();
    let (ok, _, err) = run(&["sweep", "run", out.to_str().unwrap(), "--index", "0"]);
    assert!(!ok && err.contains("sweep point 0"), "{err}");
    let (_, so, _) = run(&["sweep", "status", out.to_str().unwrap()]);
    assert!(so.contains("1 failed") && so.contains("failed 0:"), "{so}");
    // collect lists it, with its reason, instead of dropping it silently.
    let (ok, so, se) = run(&["sweep", "collect", out.to_str().unwrap()]);
    assert!(ok && so.contains("1 not done"), "{so}{se}");
    let failed = std::fs::read_to_string(out.join("failed.csv")).unwrap();
    let lines: Vec<&str> = failed.lines().collect();
    assert_eq!(lines[0], "index,state,reason");
    assert_eq!(lines.len(), 2, "{failed}");
    assert!(
        lines[1].starts_with("0,failed,")
            && lines[1].contains(
                "00_xia2023_four_track.toml is not the scene this point was planned with"
            ),
        "{failed}"
    );
    let (ok, _, err) = run(&["sweep", "run", out.to_str().unwrap(), "--index", "5"]);
    assert!(!ok && err.contains("points 0 … 0"), "{err}");
    let (ok, _, err) = run(&["sweep", "run", out.to_str().unwrap()]);
    assert!(!ok && err.contains("no point index"), "{err}");
}

/// GNU parallel (Debian `parallel`) runs an 8-point sweep with 2 jobs; collect gives 8
/// rows whose values equal separate `rutgrid run`s, in CSV and in Parquet.
#[test]
fn gnu_parallel_runs_a_sweep_and_collect_equals_separate_runs() {
    let d = dir("parallel");
    let f = sweep_file(&d, "0.6", SPEED_C);
    let out = d.join("s");
    assert!(plan(&f, &out, &[]).0);
    let o = out.to_str().unwrap();
    let st = Command::new("parallel")
        .args([
            "-j",
            "2",
            "--halt",
            "now,fail=1",
            env!("CARGO_BIN_EXE_rutgrid"),
            "sweep",
            "run",
            o,
            "--quiet",
            "--index",
            "{}",
            ":::",
        ])
        .args((0..8).map(|i| i.to_string()))
        .env_remove("XDG_RUNTIME_DIR")
        .status()
        .expect("GNU parallel is not installed: apt-get install parallel (or run .ci/run)");
    assert!(st.success());
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("8 points: 8 done, 0 failed, 0 missing"), "{so}");
    let collect = |extra: &[&str]| {
        let mut args = vec!["sweep", "collect", o];
        args.extend_from_slice(extra);
        run(&args)
    };
    let (ok, so, se) = collect(&[
        "--metric",
        "mean.vx_mps",
        "--x",
        "soil.c_pa",
        "--by",
        "vehicle.drive.left",
    ]);
    assert!(ok, "{se}");
    assert!(so.contains("8 rows from 8 points"), "{so}");
    image::open(out.join("results.png")).expect("results.png");
    // Small multiples: a panel per cohesion (2), a line per drive schedule in each.
    let (ok, _, se) = collect(&[
        "--metric",
        "mean.vx_mps",
        "--x",
        "index",
        "--by",
        "soil.c_pa,vehicle.drive.left",
    ]);
    assert!(ok, "{se}");
    let img = image::open(out.join("results.png")).expect("results.png");
    assert_eq!((img.width(), img.height()), (1200, 2 * 450));
    let (ok, _, se) = collect(&["--metric", "mean.vx_mps", "--x", "index", "--by", "a,b,c"]);
    assert!(!ok && se.contains("allowed one column or two"), "{se}");
    // A refused collect writes nothing: no results.csv is left to look like its answer.
    std::fs::remove_file(out.join("results.csv")).unwrap();
    let (ok, _, se) = collect(&["--metric", "mean.drawbar_grid_N"]);
    assert!(
        !ok && se.contains("mean.drawbar_grid_N is now mean.drawbar_pull_N"),
        "{se}"
    );
    assert!(
        !out.join("results.csv").exists(),
        "a refused collect wrote results.csv"
    );
    let (ok, _, se) = collect(&["--metric", "mean.vx_mps", "--by", "nope"]);
    assert!(!ok && se.contains("no column \"nope\""), "{se}");
    assert!(!out.join("results.csv").exists());
    // The plot's own refusals too: an x axis that is not numbers.
    let (ok, _, se) = collect(&["--metric", "mean.vx_mps", "--x", "vehicle.drive.left"]);
    assert!(
        !ok && se.contains("--x vehicle.drive.left is not numeric"),
        "{se}"
    );
    assert!(!out.join("results.csv").exists());
    // Without --x: over the cohesion, the first axis of numbers (the schedule is a list).
    let (ok, _, se) = collect(&["--metric", "mean.vx_mps"]);
    assert!(ok, "{se}");
    std::fs::remove_file(out.join("results.csv")).unwrap();
    let (ok, _, se) = collect(&[]);
    assert!(ok, "{se}");
    let (h, rows) = csv_table(&out.join("results.csv"));
    assert_eq!(rows.len(), 8);
    assert_eq!(
        &h[..4],
        ["index", "scene", "vehicle.drive.left", "soil.c_pa"]
    );
    let m = manifest(&out);
    for (i, p) in m.iter().enumerate() {
        let plain = d.join(format!("plain{i}"));
        let mut args: Vec<String> = vec![
            "run".into(),
            out.join(p["scene"].as_str().unwrap()).display().to_string(),
            "--out".into(),
            plain.display().to_string(),
            "--quiet".into(),
        ];
        for s in p["sets"].as_array().unwrap() {
            args.push("--set".into());
            args.push(s.as_str().unwrap().into());
        }
        let (ok, _, se) = run(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
        assert!(ok, "{se}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(plain.join("summary.json")).unwrap())
                .unwrap();
        let row = &rows[i];
        assert_eq!(row[0], i.to_string());
        for (k, v) in s["mean"].as_object().unwrap() {
            let c = h
                .iter()
                .position(|x| *x == format!("mean.{k}"))
                .unwrap_or_else(|| panic!("{k}"));
            let got: f64 = row[c].parse().unwrap();
            assert_eq!(got, v.as_f64().unwrap(), "point {i} {k}");
        }
    }
    // The Parquet file holds the same table.
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let r = SerializedFileReader::new(std::fs::File::open(out.join("results.parquet")).unwrap())
        .unwrap();
    let meta = r.metadata();
    assert_eq!(meta.file_metadata().num_rows(), 8);
    let names: Vec<String> = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(names, h);
    let c = h.iter().position(|x| x == "mean.vx_mps").unwrap();
    for (i, rec) in r.get_row_iter(None).unwrap().enumerate() {
        let rec = rec.unwrap();
        let v = rec.get_double(c).unwrap();
        assert_eq!(v, rows[i][c].parse::<f64>().unwrap());
        assert_eq!(rec.get_string(1).unwrap(), &rows[i][1]);
        // The point index is an integer column.
        assert_eq!(rec.get_long(0).unwrap().to_string(), rows[i][0]);
    }
}

/// A real single-node Slurm runs the generated `slurm.sbatch` as a job array; `status`
/// then reports every point done, and a resubmission skips them all.
#[test]
fn slurm_runs_the_generated_job_array() {
    let up = Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
        .unwrap_or_default();
    assert!(
        up.contains("idle") || up.contains("mixed") || up.contains("alloc"),
        "no Slurm node is up ({up:?}): run scripts/slurm-single-node as root (.ci/run does)"
    );
    let d = dir("slurm");
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [4000.0, 5000.0, 6000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    assert!(plan(&f, &out, &["--adapter", "auto"]).0);
    let sb = out.join("slurm.sbatch");
    let st = Command::new("sbatch")
        .arg("--wait")
        .arg(&sb)
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("sbatch");
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let (_, so, _) = run(&["sweep", "status", out.to_str().unwrap()]);
    assert!(so.contains("3 points: 3 done, 0 failed, 0 missing"), "{so}");
    let logs = names_in(&out.join("logs"), |_| true);
    assert_eq!(logs.len(), 3, "one log per array task");
    let st = Command::new("sbatch")
        .arg("--wait")
        .arg(&sb)
        .output()
        .expect("sbatch");
    assert!(st.status.success());
    let skipped = std::fs::read_dir(out.join("logs"))
        .unwrap()
        .flatten()
        .filter(|e| {
            std::fs::read_to_string(e.path())
                .unwrap_or_default()
                .contains("already done")
        })
        .count();
    assert_eq!(skipped, 3, "the resubmitted array reran finished points");
}

/// A fake rutgrid for the launchers: a script that records its arguments, one line per
/// call, so a test sees exactly what a launcher ran.
fn fake_rutgrid(d: &Path) -> (PathBuf, PathBuf) {
    let log = d.join("calls.log");
    let exe = d.join("fake-rutgrid");
    std::fs::write(
        &exe,
        format!(
            // One write per call: GNU parallel runs several at once, and a line written in
            // two appends can be split by another call's.
            "#!/bin/sh\nline=$(printf '%s|' \"$@\")\nprintf '%s\\n' \"$line\" >> '{}'\n",
            log.display()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
    (exe, log)
}

/// Injection through a sweep file or a plan flag: every value bound for a launcher that a
/// shell could read as code is refused at plan time, naming it; values that pass are
/// quoted, and the launchers run nothing but rutgrid (the one `RUTGRID` names).
#[test]
fn launchers_run_nothing_but_rutgrid() {
    let d = dir("inject");
    let canary = d.join("CANARY");
    let c = canary.display().to_string();
    let evil = [
        format!("x\ntouch {c}"),
        format!("x$(touch {c})"),
        format!("x`touch {c}`"),
        format!("x'; touch {c}; '"),
        format!("x\"; touch {c}; \""),
    ];
    // In the sweep file's name.
    for (k, e) in evil.iter().enumerate() {
        let f = sweep_file(&d, "0.6", SPEED_C);
        let text = std::fs::read_to_string(&f).unwrap();
        let text = text.replacen(
            "name = \"test\"",
            &format!("name = {}", toml::Value::String(e.clone())),
            1,
        );
        std::fs::write(&f, text).unwrap();
        let (ok, _, err) = plan(&f, &d.join(format!("n{k}")), &[]);
        assert!(
            !ok && err.contains("name") && err.lines().count() == 1,
            "{e:?}: {err}"
        );
    }
    // In the plan's flags, and in the folder's path.
    let f = sweep_file(&d, "0.6", SPEED_C);
    for (flag, e) in [
        ("--time", &evil[0]),
        ("--time", &evil[1]),
        ("--exe", &evil[2]),
        ("--exe", &evil[3]),
        ("--pvc", &evil[4]),
        ("--image", &evil[0]),
    ] {
        let (ok, _, err) = plan(&f, &d.join("flags"), &[flag, e]);
        assert!(
            !ok && err.contains(flag) && err.lines().count() == 1,
            "{flag} {e:?}: {err}"
        );
    }
    for e in &evil[..3] {
        let (ok, _, err) = plan(&f, &d.join(e), &[]);
        assert!(!ok && err.contains("--out"), "{e:?}: {err}");
    }
    let (ok, _, err) = plan(&f, &d.join("cpus"), &["--cpus", "0"]);
    assert!(!ok && err.contains("--cpus"), "{err}");
    assert!(!canary.exists(), "a refused plan ran the injected command");

    // A folder whose path holds characters that pass (and the word rutgrid, which the
    // launchers must not mistake for the binary): the launchers call "$RUTGRID" only.
    let (exe, log) = fake_rutgrid(&d);
    let out = d.join("rutgrid+s,1=@%");
    let (ok, _, err) = plan(&f, &out, &["--exe", "/opt/rutgrid/bin/rutgrid"]);
    assert!(ok, "{err}");
    let st = Command::new("sh")
        .arg(out.join("parallel.sh"))
        .env("RUTGRID", &exe)
        .status()
        .unwrap();
    assert!(st.success());
    let st = Command::new("bash")
        .arg(out.join("slurm.sbatch"))
        .env("RUTGRID", &exe)
        .env("SLURM_ARRAY_TASK_ID", "3")
        .status()
        .unwrap();
    assert!(st.success());
    let calls = std::fs::read_to_string(&log).unwrap();
    let o = std::fs::canonicalize(&out).unwrap().display().to_string();
    let mut lines: Vec<&str> = calls.lines().collect();
    lines.sort();
    let mut want: Vec<String> = (0..8)
        .map(|i| format!("sweep|run|{o}|--adapter|auto|--index|{i}|"))
        .collect();
    want.push(format!("sweep|run|{o}|--adapter|auto|"));
    want.sort();
    assert_eq!(lines, want, "the launchers' calls");
    assert!(!canary.exists());
}

/// A sweep folder is one plan: the same plan again keeps its results, another is refused
/// unless --force (which clears the old results); a result recorded under another key is
/// not counted; oversized and duplicated plans are refused at once.
#[test]
fn a_sweep_folder_holds_one_plan() {
    let d = dir("oneplan");
    let f = sweep_file(&d, "0.6", SPEED_C);
    let out = d.join("s");
    let o = out.to_str().unwrap();
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    let (ok, _, err) = run(&["sweep", "run", o, "--index", "0", "--quiet"]);
    assert!(ok, "{err}");
    // The same plan again: point 0 stays done.
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("8 points: 1 done"), "{so}");
    // Another plan (one value changed) is refused, then replaces the old one with --force.
    let f2 = sweep_file(&d, "0.8", SPEED_C);
    let (ok, _, err) = plan(&f2, &out, &["--adapter", "cpu"]);
    assert!(
        !ok && err.contains("another plan") && err.contains("--force"),
        "{err}"
    );
    assert!(plan(&f2, &out, &["--adapter", "cpu", "--force"]).0);
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("8 points: 0 done"), "{so}");
    // A result whose key is not the point's is stale: not done.
    let (ok, _, err) = run(&["sweep", "run", o, "--index", "1", "--quiet"]);
    assert!(ok, "{err}");
    let sp = out.join("points/000001/status.json");
    let mut st: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sp).unwrap()).unwrap();
    st["key"] = "0000000000000000".into();
    std::fs::write(&sp, st.to_string()).unwrap();
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("8 points: 0 done"), "{so}");
    // Duplicate axes, and a zip over the point limit, refused before any expansion.
    let dup = sweep_file(&d, "0.6", "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [1.0]\n[[axis]]\nkey = \"soil.c_pa\"\nvalues = [2.0]\n");
    let (ok, _, err) = plan(&dup, &d.join("dup"), &[]);
    assert!(!ok && err.contains("axis[1].key"), "{err}");
    let big = sweep_file(
        &d,
        "0.6",
        "mode = \"zip\"\n[[axis]]\nkey = \"soil.c_pa\"\nrange = [1.0, 2.0, 1000000]\n[[axis]]\nkey = \"soil.kc\"\nrange = [1.0, 2.0, 1000000]\n",
    );
    let (ok, _, err) = plan(&big, &d.join("big"), &[]);
    assert!(!ok && err.contains("at most 100000"), "{err}");
    // A grid of 10^18 points, which no machine could expand: refused by its count alone.
    let huge = sweep_file(
        &d,
        "0.6",
        "[[axis]]\nkey = \"soil.c_pa\"\nrange = [1.0, 2.0, 1000000]\n[[axis]]\nkey = \"soil.kc\"\nrange = [1.0, 2.0, 1000000]\n[[axis]]\nkey = \"soil.kphi\"\nrange = [1.0, 2.0, 1000000]\n",
    );
    let (ok, _, err) = plan(&huge, &d.join("huge"), &[]);
    assert!(!ok && err.contains("1000000000000000000 points"), "{err}");
}

/// A refused plan leaves the folder as it was: the plan already in it keeps its scene
/// copies (a base scene changed since is another plan), and a folder that did not exist is
/// not made. A scene copy changed after the plan fails its point, named, without a run;
/// planning again writes it anew.
#[test]
fn a_refused_plan_leaves_the_folder_as_it_was() {
    let d = dir("refused");
    let xia = root().join("scenes/xia2023_four_track.toml");
    let base = std::fs::read_to_string(&xia).unwrap();
    let scene = d.join("a.toml");
    std::fs::write(&scene, &base).unwrap();
    let own = std::fs::read_to_string(sweep_file(&d, "0.6", SPEED_C))
        .unwrap()
        .replace(&xia.display().to_string(), &scene.display().to_string());
    let f = d.join("own.toml");
    std::fs::write(&f, own).unwrap();
    let out = d.join("s");
    let o = out.to_str().unwrap();
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    let copy = out.join("scenes/00_a.toml");
    let read = |p: &Path| std::fs::read(p).unwrap();
    let before = (read(&copy), read(&out.join("manifest.jsonl")));
    std::fs::write(&scene, format!("{base}# changed after the plan\n")).unwrap();
    let (ok, _, err) = plan(&f, &out, &["--adapter", "cpu"]);
    assert!(!ok && err.contains("another plan"), "{err}");
    assert_eq!((read(&copy), read(&out.join("manifest.jsonl"))), before);
    let fresh = d.join("fresh");
    let (ok, _, err) = plan(&f, &fresh, &["--set", "bad"]);
    assert!(!ok && err.contains("bad: expected KEY.PATH=VALUE"), "{err}");
    assert!(!fresh.exists());
    // The copy edited by hand: point 0 fails, naming it.
    std::fs::write(&scene, &base).unwrap();
    std::fs::write(&copy, format!("{base}# edited\n")).unwrap();
    let (ok, _, err) = run(&["sweep", "run", o, "--index", "0", "--quiet"]);
    let want = "00_a.toml is not the scene this point was planned with";
    assert!(!ok && err.contains(want), "{err}");
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("0 done, 1 failed") && so.contains(want), "{so}");
    // The same plan again writes the copy anew, and the point runs.
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    assert_eq!(read(&copy), before.0);
    let (ok, _, err) = run(&["sweep", "run", o, "--index", "0", "--quiet"]);
    assert!(ok, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Two `sweep run --all` on one folder at once: neither fails, and every point runs
/// exactly once (the other process skips a point that is held).
#[test]
fn two_run_alls_share_a_folder() {
    let d = dir("twoall");
    let f = sweep_file(&d, "0.6", SPEED_C);
    let out = d.join("s");
    let o = out.to_str().unwrap();
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    let spawn = || {
        bin()
            .args(["sweep", "run", o, "--all"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let said = String::from_utf8_lossy(&a.stdout).to_string() + &String::from_utf8_lossy(&b.stdout);
    for i in 0..8 {
        let ran = said
            .lines()
            .filter(|l| *l == format!("point {i}: done"))
            .count();
        assert_eq!(ran, 1, "point {i} ran {ran} times: {said}");
    }
    let (_, so, _) = run(&["sweep", "status", o]);
    assert!(so.contains("8 points: 8 done"), "{so}");
    // Two collects at once both succeed and agree.
    let c = || bin().args(["sweep", "collect", o]).output().unwrap();
    let (x, y) = std::thread::scope(|s| {
        let h = s.spawn(c);
        (c(), h.join().unwrap())
    });
    assert!(x.status.success() && y.status.success());
    let leftovers = names_in(&out, |n| n.ends_with(".tmp"));
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// A failed point's recorded reason reaches the terminal and failed.csv with its control
/// characters escaped (issue 39, class 6): a status file holding a newline and an escape
/// sequence prints as one line with `\n` and `\u{1b}`, and no raw escape byte.
#[test]
fn a_recorded_error_cannot_drive_the_terminal() {
    let d = dir("escape");
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [5000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    assert!(plan(&f, &out, &[]).0);
    let key = manifest(&out)[0]["key"].as_str().unwrap().to_string();
    let pd = out.join("points/000000");
    std::fs::create_dir_all(&pd).unwrap();
    let status = serde_json::json!({
        "key": key,
        "status": "failed",
        "error": "bad\nline two\u{1b}[2J\u{1b}[31mred",
    });
    std::fs::write(pd.join("status.json"), status.to_string()).unwrap();
    let (_, so, se) = run(&["sweep", "status", out.to_str().unwrap()]);
    assert!(so.contains("1 failed"), "{so}{se}");
    assert!(!so.contains('\u{1b}') && !se.contains('\u{1b}'), "{so:?}");
    let line = so.lines().find(|l| l.contains("failed 0:")).expect(&so);
    assert!(
        line.contains("bad\\nline two\\u{1b}[2J\\u{1b}[31mred"),
        "{line:?}"
    );
    let (_, _, _) = run(&["sweep", "collect", out.to_str().unwrap()]);
    let failed = std::fs::read_to_string(out.join("failed.csv")).unwrap();
    assert!(
        !failed.contains('\u{1b}') && failed.lines().count() == 2,
        "{failed:?}"
    );
}

/// A lock that is not one (empty, garbage, a host without a PID, a folder) is refused with
/// its path and what to do, exit 1, instead of leaving its point "skipped" forever (issue 39,
/// class 4); a live holder is named with its PID, host and lock; a dead holder on this host
/// is taken over.
#[test]
fn a_lock_is_valid_or_named_in_the_refusal() {
    let d = dir("locks");
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [5000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    let o = out.to_str().unwrap();
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    let lock = out.join("points/.000000.lock");
    for (what, text) in [
        ("empty", Some("")),
        ("garbage", Some("\u{1b}[2Jnot a lock at all")),
        ("host without a pid", Some("somehost")),
        ("pid zero", Some("somehost 0")),
        ("folder", None),
    ] {
        let _ = std::fs::remove_file(&lock);
        match text {
            Some(t) => std::fs::write(&lock, t).unwrap(),
            None => std::fs::create_dir(&lock).unwrap(),
        }
        let (ok, so, se) = run(&["sweep", "run", o, "--index", "0"]);
        assert!(!ok, "{what}: {so}{se}");
        assert_eq!(se.trim().lines().count(), 1, "{what}: {se}");
        assert!(
            se.contains(lock.to_str().unwrap()) && se.contains("remove it"),
            "{what}: {se}"
        );
        assert!(!se.contains('\u{1b}'), "{what}: {se:?}");
        let (ok, _, se) = run(&["sweep", "run", o, "--all"]);
        assert!(!ok && se.contains(lock.to_str().unwrap()), "{what}: {se}");
        if lock.is_dir() {
            std::fs::remove_dir(&lock).unwrap();
        }
    }
    // A live process on another host: skipped, named.
    std::fs::write(&lock, "elsewhere 4242").unwrap();
    let (ok, so, se) = run(&["sweep", "run", o, "--index", "0"]);
    assert!(ok, "{se}");
    assert!(
        so.contains("point 0: skipped (running in another process: pid 4242 on host elsewhere")
            && so.contains(lock.to_str().unwrap()),
        "{so}"
    );
    // A live process on this host (this test): skipped.
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    std::fs::write(&lock, format!("{} {}", host.trim(), std::process::id())).unwrap();
    let (ok, so, _) = run(&["sweep", "run", o, "--index", "0"]);
    assert!(
        ok && so.contains("skipped (running in another process: pid"),
        "{so}"
    );
    // A dead one on this host: taken over, the point runs, the lock is gone after.
    std::fs::write(&lock, format!("{} 4194304", host.trim())).unwrap();
    let (ok, so, se) = run(&["sweep", "run", o, "--index", "0"]);
    assert!(ok && so.contains("point 0: done"), "{so}{se}");
    assert!(!lock.exists());
    let (_, so, _) = run(&["sweep", "run", o, "--index", "0"]);
    assert!(so.contains("point 0: skipped (already done)"), "{so}");
    let stray = names_in(&out.join("points"), |n| n.contains(".lock"));
    assert!(stray.is_empty(), "{stray:?}");
}

/// A sweep folder whose path holds a space or a `%` (issue 39, class 5): planned, not
/// refused; GNU parallel gets it quoted; the Slurm array writes its logs into the folder's
/// own `logs/`, the `%` doubled (Slurm would expand `%j`) and a space inside double quotes.
/// Both run for real: parallel with a stand-in rutgrid, Slurm on the single-node cluster,
/// submitted from another folder.
#[test]
fn a_sweep_folder_may_hold_spaces_and_percents() {
    let d = dir("oddpath");
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [5000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    for name in ["s%j 50%A", "s%j%%x"] {
        let out = d.join(name);
        let (ok, so, se) = plan(&f, &out, &["--adapter", "cpu"]);
        assert!(ok, "{name}: {se}");
        let abs = std::fs::canonicalize(&out).unwrap().display().to_string();
        assert!(so.contains(&format!("sbatch '{abs}/slurm.sbatch'")), "{so}");
        let sb = std::fs::read_to_string(out.join("slurm.sbatch")).unwrap();
        let output = sb
            .lines()
            .find(|l| l.starts_with("#SBATCH --output="))
            .unwrap();
        let want = format!("{}/logs/slurm-%A_%a.out", abs.replace('%', "%%"));
        let want = if want.contains(' ') {
            format!("\"{want}\"")
        } else {
            want
        };
        assert_eq!(output, format!("#SBATCH --output={want}"), "{name}");
        // GNU parallel, with a stand-in rutgrid: one call per point, the path whole.
        let (exe, log) = fake_rutgrid(&out);
        let st = Command::new("sh")
            .arg(out.join("parallel.sh"))
            .env("RUTGRID", &exe)
            .status()
            .unwrap();
        assert!(st.success(), "{name}");
        let calls = std::fs::read_to_string(&log).unwrap();
        assert_eq!(
            calls.trim(),
            format!("sweep|run|{abs}|--adapter|cpu|--index|0|"),
            "{name}"
        );
        let st = Command::new("sbatch")
            .arg("--wait")
            .arg(out.join("slurm.sbatch"))
            .current_dir(&d)
            .env_remove("XDG_RUNTIME_DIR")
            .output()
            .expect("sbatch");
        assert!(
            st.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&st.stderr)
        );
        let (_, so, _) = run(&["sweep", "status", out.to_str().unwrap()]);
        assert!(so.contains("1 points: 1 done"), "{name}: {so}");
        let logs = names_in(&out.join("logs"), |n| n.starts_with("slurm-"));
        assert_eq!(logs.len(), 1, "{name}: the array's log in the folder");
    }
}

/// Without `--max-parallel` the launchers run as many points at once as the machine
/// planning has cores (issue 38: the plan used to suggest `-j 8` on 2 cores).
#[test]
fn max_parallel_defaults_to_the_cores_present() {
    let d = dir("cores");
    let axes = "[[axis]]\nkey = \"soil.c_pa\"\nvalues = [5000.0]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    let (ok, so, se) = run(&[
        "sweep",
        "plan",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{se}");
    let n = std::thread::available_parallelism().unwrap().get();
    assert!(so.contains(&format!("parallel --quote -j {n} ")), "{so}");
    let sb = std::fs::read_to_string(out.join("slurm.sbatch")).unwrap();
    assert!(sb.contains(&format!("#SBATCH --array=0-0%{n}")), "{sb}");
}

/// An axis over `tracks[*]` (issue 38, item 6): planned (every point resolved, so each
/// track takes the value), where `index must be a number` refused it before.
#[test]
fn an_axis_may_set_every_track() {
    let d = dir("startracks");
    let axes = "[[axis]]\nkey = \"vehicle.tracks[*].grouser_h_m\"\nvalues = [0.02, 0.04]\n";
    let f = sweep_file(&d, "0.6", axes);
    let out = d.join("s");
    let (ok, _, se) = plan(&f, &out, &[]);
    assert!(ok, "{se}");
    let m = manifest(&out);
    assert_eq!(m.len(), 2);
    assert!(m[1]["sets"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s == "vehicle.tracks[*].grouser_h_m=0.04"));
}

/// A sweep over a belted scene collects each point's pressure peaks under its road wheels
/// (summary.json's `belts`) as columns named as the time series names the wheels, equal
/// to the point's own summary; a wheel with no local maximum under it is left empty.
#[test]
fn collect_carries_the_belt_peaks_of_each_point() {
    let d = dir("belts");
    let f = d.join("sweep.toml");
    std::fs::write(
        &f,
        format!(
            r#"name = "belts"
scene = "{}"
command = "run"
set = ["terrain.cell_m=0.05", "sim.dt_s=0.005", "sim.duration_s=1.5", "sim.settle_s=0.5", "report.window_s=[0.5, 1.5]"]
[[axis]]
key = "vehicle.track_system.initial_tension_n"
values = [2000.0, 20000.0]
"#,
            root()
                .join("scenes/xia2023_four_track_road_wheels.toml")
                .display()
        ),
    )
    .unwrap();
    let out = d.join("s");
    let (h, rows) = planned_run_collected(&f, &out);
    assert_eq!(rows.len(), 2);
    let mut filled = 0;
    for (i, row) in rows.iter().enumerate() {
        let col = |name: &str| cell(&h, row, name);
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!(
                "points/{:06}/summary.json",
                col("index").parse::<usize>().unwrap()
            )))
            .unwrap(),
        )
        .unwrap();
        for t in ["front_left", "rear_right"] {
            let b = &summary["belts"]["tracks"][t];
            let mean: f64 = col(&format!("belts.{t}.mean_pressure_kPa"))
                .parse()
                .unwrap();
            assert_eq!(
                mean,
                b["mean_pressure_kPa"].as_f64().unwrap(),
                "point {i} {t}"
            );
            for w in 0..3 {
                let cell = col(&format!("belts.{t}.wheel{}_peak_over_mean", w + 1));
                match b["road_wheel_peak_over_mean"][w].as_f64() {
                    Some(p) => {
                        assert_eq!(cell.parse::<f64>().unwrap(), p, "point {i} {t} wheel {w}");
                        filled += 1;
                    }
                    None => assert!(cell.is_empty(), "point {i} {t} wheel {w}: {cell}"),
                }
            }
        }
    }
    assert!(filled > 0);
    let _ = std::fs::remove_dir_all(&d);
}

/// results.csv of the sweep folder `out`: its header and rows.
fn results(out: &Path) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let mut r = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    (h, r.records().map(|x| x.unwrap()).collect())
}

/// Plan the sweep file `f` into `out` on the CPU twins, run every point and collect:
/// [`results`].
fn planned_run_collected(f: &Path, out: &Path) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let o = out.to_str().unwrap();
    assert!(plan(f, out, &["--adapter", "cpu"]).0);
    let (ok, _, err) = run(&["sweep", "run", o, "--all", "--quiet"]);
    assert!(ok, "{err}");
    let (ok, _, err) = run(&["sweep", "collect", o]);
    assert!(ok, "{err}");
    results(out)
}

/// The cell of results row `row` under column `name` of header `h`.
fn cell(h: &csv::StringRecord, row: &csv::StringRecord, name: &str) -> String {
    let k = h
        .iter()
        .position(|x| x == name)
        .unwrap_or_else(|| panic!("no {name}: {h:?}"));
    row[k].to_string()
}

/// A scene's soil-map image, like its heightmap, is found from the sweep folder's copy of
/// the scene: the plan points the copy at the original file (the copy sits in `scenes/`,
/// where no image is).
#[test]
fn a_soil_map_image_is_found_from_the_sweep_folder() {
    let d = dir("soilmap");
    std::fs::write(
        d.join("scene.toml"),
        common::two_soils_plate_with_image_map(),
    )
    .unwrap();
    image::GrayImage::from_raw(2, 1, vec![0, 1])
        .unwrap()
        .save(d.join("map.png"))
        .unwrap();
    let f = d.join("s.toml");
    std::fs::write(
        &f,
        "name = \"soilmap\"\nscene = \"scene.toml\"\ncommand = \"plate\"\n[[axis]]\nkey = \"soil.n\"\nvalues = [0.8]\n",
    )
    .unwrap();
    let out = d.join("p");
    assert!(plan(&f, &out, &["--adapter", "cpu"]).0);
    let (ok, _, err) = run(&[
        "sweep",
        "run",
        out.to_str().unwrap(),
        "--index",
        "0",
        "--quiet",
    ]);
    assert!(ok, "{err}");
    assert!(out.join("points/000000/plate.csv").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// A sweep of missions tells which points finished their path: `collect` carries each
/// point's `mission.status` (text, in the CSV and as a UTF-8 Parquet column), its progress
/// and where it ended, and the field's totals from field.json, each equal to the point's
/// own files; a text column is refused as the plot's metric.
#[test]
fn collect_carries_each_missions_outcome_and_field() {
    let d = dir("missions");
    let f = d.join("sweep.toml");
    std::fs::write(
        &f,
        format!(
            r#"name = "missions"
scene = "{}"
command = "run"
set = ["terrain.cell_m=0.08", "terrain.size_m=[16.0, 10.0]", "vehicle.path.lanes.length_m=8.0", "vehicle.path.lanes.count=2"]
[[axis]]
key = "sim.duration_s"
values = [60.0, 20.0]
"#,
            root().join("scenes/nodule_field_lanes.toml").display()
        ),
    )
    .unwrap();
    let out = d.join("s");
    let o = out.to_str().unwrap();
    let (h, rows) = planned_run_collected(&f, &out);
    assert_eq!(rows.len(), 2);
    let col = |row: &csv::StringRecord, name: &str| cell(&h, row, name);
    let json = |i: usize, file: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("points/{i:06}/{file}"))).unwrap(),
        )
        .unwrap()
    };
    let mut statuses = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let (s, field) = (json(i, "summary.json"), json(i, "field.json"));
        let m = &s["mission"];
        statuses.push(col(row, "mission.status"));
        assert_eq!(col(row, "mission.status"), m["status"].as_str().unwrap());
        let num = |name: &str| col(row, name).parse::<f64>().unwrap();
        assert_eq!(num("mission.progress_m"), m["progress_m"].as_f64().unwrap());
        assert_eq!(
            num("mission.path_length_m"),
            m["path_length_m"].as_f64().unwrap()
        );
        assert_eq!(num("mission.at.t_s"), m["at"]["t_s"].as_f64().unwrap());
        assert_eq!(
            num("mission.least_time_s"),
            m["least_time_s"].as_f64().unwrap()
        );
        for k in ["disturbed_area_m2", "deepest_rut_m", "stored_tiles"] {
            assert_eq!(
                num(&format!("field.{k}")),
                field[k].as_f64().unwrap(),
                "{k}"
            );
        }
        for k in ["rut_m3", "berm_m3", "compacted_m3"] {
            assert_eq!(
                num(&format!("soil_volume.{k}")),
                s["soil_volume"][k].as_f64().unwrap(),
                "{k}"
            );
        }
    }
    // 20 s of driving ends on the first lane; 60 s is time for both.
    assert_eq!(statuses, ["completed", "incomplete"]);
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let p = SerializedFileReader::new(std::fs::File::open(out.join("results.parquet")).unwrap())
        .unwrap();
    let c = h.iter().position(|x| x == "mission.status").unwrap();
    for (i, rec) in p.get_row_iter(None).unwrap().enumerate() {
        assert_eq!(rec.unwrap().get_string(c).unwrap(), &statuses[i]);
    }
    let (ok, _, err) = run(&["sweep", "collect", o, "--metric", "mission.status"]);
    assert!(!ok);
    assert!(err.contains("mission.status is text, not numbers"), "{err}");

    // --per-lane: a row per lane of each point, its lanes.csv row after the axes, and the
    // plot's default lines one per lane.
    let (ok, _, err) = run(&[
        "sweep",
        "collect",
        o,
        "--per-lane",
        "--metric",
        "mid.left.slip",
    ]);
    assert!(ok, "{err}");
    let (h, rows) = results(&out);
    let h: Vec<&str> = h.iter().collect();
    let mut want = Vec::new();
    for i in 0..2 {
        let (lh, lrows) = csv_table(&out.join(format!("points/{i:06}/lanes.csv")));
        assert_eq!(h[..3], ["index", "scene", "sim.duration_s"]);
        assert_eq!(h[3..], lh[..]);
        want.extend(lrows.into_iter().map(|l| (i, l)));
    }
    assert_eq!(rows.len(), want.len());
    assert!(rows.len() >= 3, "{} lanes", rows.len());
    for (row, (i, l)) in rows.iter().zip(&want) {
        assert_eq!(row[0].parse::<usize>().unwrap(), *i);
        for (k, v) in l.iter().enumerate() {
            let (got, exp): (f64, f64) = (row[3 + k].parse().unwrap(), v.parse().unwrap());
            assert!(
                got == exp || (got.is_nan() && exp.is_nan()),
                "{} {got} {exp}",
                h[3 + k]
            );
        }
    }
    assert!(out.join("results.png").is_file());
    // A point without lanes is refused, by its index.
    std::fs::remove_file(out.join("points/000001/lanes.csv")).unwrap();
    let (ok, _, err) = run(&["sweep", "collect", o, "--per-lane"]);
    assert!(!ok);
    assert!(
        err.contains("--per-lane: point 1 has no lanes.csv"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
