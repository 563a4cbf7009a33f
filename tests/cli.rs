//! The binary: bad inputs exit non-zero with one line naming the key and the allowed range
//! (never a panic); `plate` writes plate.csv with the contract's columns.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::LazyLock;

/// Output paths for the refusals: a name of this process's own under the temp folder, never
/// created, so no file another run left (a `/tmp/x` of someone's) can answer first.
static X: LazyLock<String> = LazyLock::new(|| {
    std::env::temp_dir()
        .join(format!("rutgrid-cli-refused-{}", std::process::id()))
        .display()
        .to_string()
});
static X_PNG: LazyLock<String> = LazyLock::new(|| format!("{}.png", *X));
static X_GIF: LazyLock<String> = LazyLock::new(|| format!("{}.gif", *X));
static X_WEBM: LazyLock<String> = LazyLock::new(|| format!("{}.webm", *X));

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rutgrid"));
    c.env_remove("XDG_RUNTIME_DIR");
    c
}

fn scene_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// Run the binary and return (status ok, stderr).
fn run(args: &[&str]) -> (bool, String, String) {
    let out = bin().args(args).output().expect("run rutgrid");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn expect_error(args: &[&str], must_contain: &[&str]) {
    let (ok, _, err) = run(args);
    assert!(!ok, "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got {err:?}");
    for m in must_contain {
        assert!(lines[0].contains(m), "{args:?}: {:?} lacks {m:?}", lines[0]);
    }
}

fn write_tmp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rutgrid-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn plate_scene() -> String {
    scene_dir()
        .join("xia2023_plate.toml")
        .to_string_lossy()
        .into_owned()
}

/// A flag that would change nothing is not a flag of that command: `--set`/`--unset` where
/// no scene is read (`render` draws a state as saved, `adapters`), `--adapter` for `fmu`
/// (the FMU opens its adapter when a host instantiates it), `sweep collect --by`/`--x`
/// without `--metric` (no plot to shape). They were taken and ignored.
#[test]
fn flags_that_would_change_nothing_are_refused() {
    let xia = scene_dir().join("xia2023_four_track.toml");
    let fmu = std::env::temp_dir().join(format!("rutgrid-cli-noflag-{}.fmu", std::process::id()));
    for (args, flag) in [
        (
            vec!["render", "x.state", "--out", "x.png", "--set", "soil.kc=5"],
            "--set",
        ),
        (vec!["adapters", "--unset", "soil.kc"], "--unset"),
        (
            vec![
                "fmu",
                xia.to_str().unwrap(),
                "--out",
                fmu.to_str().unwrap(),
                "--adapter",
                "cpu",
            ],
            "--adapter",
        ),
    ] {
        let (ok, _, err) = run(&args);
        assert!(
            !ok && err.starts_with(&format!("error: unexpected argument '{flag}' found")),
            "{args:?}: {err}"
        );
    }
    assert!(!fmu.exists());
    // A plot's options without the plot.
    for opt in ["--by", "--x"] {
        let (ok, _, err) = run(&["sweep", "collect", "no-sweep-here", opt, "scene"]);
        assert!(
            !ok && err.contains("required arguments were not provided") && err.contains("--metric"),
            "{opt}: {err}"
        );
    }
}

/// A command refusing a scene that lacks its table says that in one line, without the
/// scene's warnings about the table it has (the Lete rig's flat ends): they are said only for
/// a scene the command runs.
#[test]
fn a_refused_scene_gets_no_warnings_first() {
    let lete = scene_dir().join("lete_sand_track.toml");
    let lete = lete.to_str().unwrap();
    let out = std::env::temp_dir().join(format!("rutgrid-cli-nowarn-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let fmu = out.join("t.fmu");
    for (cmd, want) in [
        (
            vec!["run", lete, "--out", o],
            "`rutgrid run` needs a [vehicle] table",
        ),
        (
            vec!["plate", lete, "--out", o],
            "`rutgrid plate` needs a [plate] table",
        ),
        (
            vec!["fmu", lete, "--out", fmu.to_str().unwrap()],
            "`rutgrid fmu` needs a [vehicle] table",
        ),
    ] {
        expect_error(&cmd, &[lete, want]);
    }
    // A flag the command refuses comes before the scene's warnings too.
    let (ok, _, err) = run(&[
        "drawbar", lete, "--slip", "0.2", "--passes", "0", "--out", o,
    ]);
    assert!(!ok);
    assert_eq!(err, "error: --passes 0: allowed 1 or more\n");
    // The same scene run by the command that drives its rig says the warning.
    let (ok, _, err) = run(&[
        "drawbar",
        lete,
        "--slip",
        "0.2:0.2:0.1",
        "--out",
        o,
        "--set",
        "terrain.cell_m=0.05",
    ]);
    assert!(ok, "{err}");
    assert!(
        err.starts_with(&format!("warning: {lete}: rig.wheel_radius_m = 0")),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn missing_file_is_one_line() {
    expect_error(
        &["plate", "no/such/scene.toml", "--out", X.as_str()],
        &["no/such/scene.toml", "cannot read scene"],
    );
}

#[test]
fn malformed_toml_is_one_line() {
    let p = write_tmp("bad.toml", "[terrain\ncell_m = 0.01\n");
    expect_error(
        &["plate", p.to_str().unwrap(), "--out", X.as_str()],
        &["bad.toml", "malformed TOML"],
    );
}

#[test]
fn negative_n_names_key_and_range() {
    expect_error(
        &[
            "plate",
            &plate_scene(),
            "--out",
            X.as_str(),
            "--set",
            "soil.n=-0.5",
        ],
        &["xia2023_plate.toml", "soil.n", "-0.5", "(0, 2]"],
    );
}

#[test]
fn negative_plate_width_names_key_and_range() {
    expect_error(
        &[
            "plate",
            &plate_scene(),
            "--out",
            X.as_str(),
            "--set",
            "plate.width_m=-0.55",
        ],
        &["plate.width_m", "(0, 100]"],
    );
}

#[test]
fn unknown_key_is_an_error() {
    expect_error(
        &[
            "plate",
            &plate_scene(),
            "--out",
            X.as_str(),
            "--set",
            "soil.kphii=1",
        ],
        &["soil", "unknown field `kphii`"],
    );
    let text = std::fs::read_to_string(plate_scene())
        .unwrap()
        .replace("[sim]", "[sim]\nfoo = 1");
    let p = write_tmp("unknown.toml", &text);
    expect_error(
        &["plate", p.to_str().unwrap(), "--out", X.as_str()],
        &["unknown.toml", "sim", "unknown field `foo`"],
    );
}

#[test]
fn indexed_override_reaches_one_track() {
    let scene = scene_dir().join("xia2023_four_track.toml");
    expect_error(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            X.as_str(),
            "--set",
            "vehicle.tracks[2].limit_deg=95",
        ],
        &["vehicle.tracks[2].limit_deg = 95", "[0, 89]"],
    );
    expect_error(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            X.as_str(),
            "--set",
            "vehicle.tracks[7].width_m=1",
        ],
        &["index out of range"],
    );
}

#[test]
fn wrong_type_names_key() {
    expect_error(
        &[
            "plate",
            &plate_scene(),
            "--out",
            X.as_str(),
            "--set",
            "terrain.cell_m=\"fine\"",
        ],
        &["terrain.cell_m", "invalid type"],
    );
}

#[test]
fn missing_required_model_key_names_it() {
    expect_error(
        &[
            "plate",
            &plate_scene(),
            "--out",
            X.as_str(),
            "--set",
            "soil.pressure_model=peat",
        ],
        &["soil.kp", "required when soil.pressure_model = \"peat\""],
    );
}

/// The Xia plate at 2 cm, pressed at 0.2 m/s, on `adapter`, into `out`.
fn coarse_plate(out: &std::path::Path, adapter: &str) -> (bool, String, String) {
    run(&[
        "plate",
        &plate_scene(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "terrain.cell_m=0.02",
        "--set",
        "plate.rate_mps=0.2",
        "--adapter",
        adapter,
    ])
}

#[test]
fn plate_writes_csv_with_contract_columns_and_clean_stderr() {
    let out = std::env::temp_dir().join(format!("rutgrid-cli-plate-{}", std::process::id()));
    let (ok, stdout, err) = coarse_plate(&out, "software");
    assert!(ok, "plate failed: {err}");
    assert!(
        err.trim().is_empty(),
        "stderr must stay clean (Mesa's XDG_RUNTIME_DIR warning included): {err:?}"
    );
    assert!(stdout.contains("22150 Pa @ 0.2878 m"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("plate.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t_s,sinkage_m,pressure_pa"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let peak = rows.iter().map(|r| r[2]).fold(0.0, f64::max);
    assert!((peak - 30000.0).abs() < 1.0, "final target reached: {peak}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["adapter"]["device_type"], "Cpu");
    assert_eq!(summary["grid"]["cell_m"], 0.02);
}

/// `--adapter cpu` runs the CPU twins (no Vulkan needed) and writes the same contract,
/// with plate.csv equal to the software adapter's within the twin tolerance.
#[test]
fn cpu_adapter_runs_the_twins_and_matches_the_gpu_path() {
    let mut csvs = Vec::new();
    for adapter in ["cpu", "software"] {
        let out = std::env::temp_dir().join(format!(
            "rutgrid-cli-plate-{adapter}-{}",
            std::process::id()
        ));
        let (ok, stdout, err) = coarse_plate(&out, adapter);
        assert!(ok, "plate --adapter {adapter} failed: {err}");
        assert!(stdout.contains("22150 Pa @ 0.2878 m"), "{stdout}");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        if adapter == "cpu" {
            assert_eq!(summary["adapter"]["name"], "CPU twin");
        }
        let csv = std::fs::read_to_string(out.join("plate.csv")).unwrap();
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        csvs.push(rows);
    }
    assert_eq!(csvs[0].len(), csvs[1].len(), "same steps on both");
    for (c, g) in csvs[0].iter().zip(&csvs[1]) {
        assert!(
            (c[1] - g[1]).abs() <= 1e-5 * c[1].abs().max(1e-3),
            "{c:?} vs {g:?}"
        );
        assert!(
            (c[2] - g[2]).abs() <= 1e-4 * c[2].abs().max(1.0),
            "{c:?} vs {g:?}"
        );
    }
}

/// `adapters` lists what there is and what it would use, and lavapipe's thread count:
/// rutgrid's default of two per core where `LP_NUM_THREADS` is unset, the caller's own where
/// it is set.
#[test]
fn adapters_lists_and_chooses() {
    let (ok, stdout, err) = run(&["adapters"]);
    assert!(ok, "{err}");
    assert!(stdout.contains("would use"), "{stdout}");
    if !stdout.contains(" software\n") {
        // A run on a hardware GPU alone (RUTGRID_TEST_ADAPTER=gpu) has no lavapipe to ask.
        assert_eq!(
            std::env::var("RUTGRID_TEST_ADAPTER").as_deref(),
            Ok("gpu"),
            "{stdout}"
        );
        return;
    }
    let threads = |env: Option<&str>| {
        let mut c = bin();
        c.arg("adapters").env_remove("LP_NUM_THREADS");
        if let Some(v) = env {
            c.env("LP_NUM_THREADS", v);
        }
        let o = c.output().unwrap();
        let so = String::from_utf8_lossy(&o.stdout).into_owned();
        so.lines()
            .find(|l| l.starts_with("lavapipe threads: "))
            .unwrap_or_else(|| panic!("no thread line: {so}"))
            .to_string()
    };
    let cores = std::thread::available_parallelism().unwrap().get();
    assert_eq!(
        threads(None),
        format!(
            "lavapipe threads: LP_NUM_THREADS={} (rutgrid's default, 2 per core)",
            2 * cores
        )
    );
    assert_eq!(
        threads(Some("3")),
        "lavapipe threads: LP_NUM_THREADS=3 (set before rutgrid started)"
    );
}

/// The environment's adapter filters are named when nothing passes them, and a
/// WGPU_BACKEND that names no backend says which names there are (wgpu itself would only
/// find nothing), in one line; the CPU twins need no adapter and still run.
#[test]
fn adapter_filters_that_match_nothing_are_named() {
    let plate = scene_dir().join("xia2023_plate.toml");
    let out = run_dir("filters");
    for (env, must) in [
        (
            [("WGPU_BACKEND", "nonsense"), ("WGPU_ADAPTER_NAME", "")],
            vec![
                "WGPU_BACKEND=nonsense",
                "no backend of that name",
                "allowed vulkan",
            ],
        ),
        (
            [
                ("WGPU_BACKEND", "vulkan"),
                ("WGPU_ADAPTER_NAME", "no-such-card"),
            ],
            vec!["matching WGPU_ADAPTER_NAME=no-such-card with WGPU_BACKEND=vulkan"],
        ),
    ] {
        let o = bin()
            .envs(env)
            .args([
                "plate",
                plate.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.lines().count() == 1,
            "{env:?}: {err}"
        );
        for m in must {
            assert!(err.contains(m), "{env:?}: {err}");
        }
    }
    let o = bin()
        .env("WGPU_BACKEND", "nonsense")
        .args(["adapters", "--adapter", "cpu"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn run_dir(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rutgrid-cli-{tag}-{}", std::process::id()))
}

/// A coarse, quick Xia run: 5 cm cells, 5 ms steps, 1 s of settling (each a `--set`).
const COARSE_SETS: [&str; 3] = ["terrain.cell_m=0.05", "sim.dt_s=0.005", "sim.settle_s=1.0"];

/// [`COARSE_SETS`] as command-line flags.
fn coarse() -> Vec<&'static str> {
    COARSE_SETS.iter().flat_map(|s| ["--set", *s]).collect()
}

#[test]
fn same_scene_twice_gives_byte_identical_timeseries() {
    let scene = scene_dir().join("xia2023_four_track.toml");
    let mut outs = Vec::new();
    for k in 0..2 {
        let out = run_dir(&format!("det{k}"));
        let mut args = vec![
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--set",
            "sim.duration_s=1.5",
            "--set",
            "report.window_s=[0.0, 1.5]",
        ];
        args.extend(coarse());
        let (ok, _, err) = run(&args);
        assert!(ok, "{err}");
        outs.push(std::fs::read(out.join("timeseries.csv")).unwrap());
    }
    assert!(outs[0].len() > 1000);
    assert!(
        outs[0] == outs[1],
        "timeseries.csv differs between two identical runs"
    );
}

/// A plot PNG of the requested size whose plot areas hold coloured lines.
fn assert_plot(path: &Path, w: u32, h: u32, panels: u32) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), (w, h), "{}", path.display());
    for k in 0..panels {
        let (y0, y1) = (k * h / panels, (k + 1) * h / panels);
        let coloured = (y0..y1)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let [r, g, b] = img.get_pixel(x, y).0;
                r.max(g).max(b) - r.min(g).min(b) > 60
            })
            .count();
        assert!(
            coloured > 300,
            "{} panel {k}: only {coloured} coloured pixels",
            path.display()
        );
    }
}

/// Every scene in scenes/ runs a few simulated seconds on a coarse grid, with the
/// subcommand its tables call for.
#[test]
fn every_scene_smoke_runs() {
    let mut n = 0;
    let mut entries: Vec<_> = std::fs::read_dir(scene_dir()).unwrap().collect();
    entries.sort_by_key(|e| e.as_ref().map(|e| e.path()).ok());
    for entry in entries {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let out = run_dir(&format!("smoke-{name}"));
        let p = path.to_str().unwrap();
        let o = out.to_str().unwrap();
        let (ok, _, err) = if text.contains("\n[vehicle]") {
            let mut args = vec![
                "run",
                p,
                "--out",
                o,
                "--quiet",
                "--set",
                "sim.duration_s=2.0",
                "--set",
                "report.window_s=[0.0, 2.0]",
            ];
            // A touching start has no settling (sim.settle_s must stay 0).
            let touching = text.contains("start = \"touching\"");
            args.extend(
                COARSE_SETS
                    .iter()
                    .filter(|s| !(touching && s.starts_with("sim.settle_s")))
                    .flat_map(|s| ["--set", *s]),
            );
            let r = run(&args);
            for f in ["timeseries.csv", "summary.json", "rut.png"] {
                assert!(out.join(f).exists(), "{name}: {f} missing");
            }
            assert_plot(&out.join("timeseries.png"), 1500, 1900, 6);
            let s: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            for key in [
                "scene",
                "status",
                "adapter",
                "grid",
                "steps",
                "sim_time_s",
                "wall_time_s",
                "mean",
                "min",
                "max",
            ] {
                assert!(s.get(key).is_some(), "{name}: summary.json lacks {key}");
            }
            r
        } else if text.contains("\n[rig]") {
            run(&[
                "drawbar",
                p,
                "--slip",
                "0.1",
                "--out",
                o,
                "--quiet",
                "--set",
                "rig.settle_lengths=1.1",
                "--set",
                "rig.measure_lengths=0.2",
            ])
        } else if text.contains("\n[plate]") {
            run(&[
                "plate",
                p,
                "--out",
                o,
                "--quiet",
                "--set",
                "terrain.cell_m=0.04",
                "--set",
                "plate.rate_mps=0.5",
            ])
        } else {
            panic!("{name}: no [vehicle], [rig] or [plate] table");
        };
        assert!(ok, "{name}: {err}");
        n += 1;
    }
    assert!(n >= 6, "scenes found: {n}");
}

#[test]
fn run_without_vehicle_is_one_line() {
    expect_error(
        &["run", &plate_scene(), "--out", X.as_str()],
        &["vehicle: missing"],
    );
}

#[test]
fn bad_track_key_names_the_track() {
    let scene = scene_dir().join("xia2023_four_track.toml");
    expect_error(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            X.as_str(),
            "--set",
            "vehicle.drive.left=[[1.0, 0.5, 0.0, 10.0]]",
        ],
        &["vehicle.drive.left[0][1] (t1_s)", "out of range"],
    );
    let text =
        std::fs::read_to_string(&scene)
            .unwrap()
            .replacen("width_m = 0.55", "width_m = -0.55", 1);
    let p = write_tmp("badtrack.toml", &text);
    expect_error(
        &["run", p.to_str().unwrap(), "--out", X.as_str()],
        &["vehicle.tracks[0].width_m", "(0, 20]"],
    );
}

#[test]
fn run_saves_state_frames_and_exports_and_render_rerenders() {
    let scene = scene_dir().join("xia2023_four_track.toml");
    let out = run_dir("state");
    let state = out.join("state.bin");
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "sim.duration_s=1.0",
        "--set",
        "report.window_s=[0.0, 1.0]",
        "--png-every",
        "0.5",
        "--save-state",
        state.to_str().unwrap(),
        "--export",
        "--map",
        "pressure",
    ];
    args.extend(coarse());
    let (ok, _, err) = run(&args);
    assert!(ok, "{err}");
    let frames: Vec<_> = std::fs::read_dir(out.join("frames")).unwrap().collect();
    assert_eq!(frames.len(), 3, "frames at t = 0, 0.5, 1.0 s");
    for f in [
        "depth.npy",
        "depth.png",
        "depth.json",
        "surface.npy",
        "surface.png",
        "surface.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let png = out.join("passes.png");
    let (ok, _, err) = run(&[
        "render",
        state.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
        "--map",
        "passes",
        "--size",
        "300x40",
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let img = image::open(&png).unwrap();
    use rutgrid::output::picture::{
        picture_size, AXIS_MARGIN, BAR_MARGIN, LEFT_MARGIN, SCALE_MARGIN, TOP,
    };
    // As wide as the map with its margins, or as its berm key needs, if wider.
    assert_eq!((img.width(), img.height()), picture_size(300, 40, true));
    assert!(img.width() >= LEFT_MARGIN + 300 + BAR_MARGIN);
    assert_eq!(img.height(), 40 + TOP + AXIS_MARGIN + SCALE_MARGIN);
    expect_error(
        &[
            "render",
            state.to_str().unwrap(),
            "--out",
            X_PNG.as_str(),
            "--size",
            "0x5",
        ],
        &["--size 0x5", "1…16384"],
    );
    expect_error(
        &["render", scene.to_str().unwrap(), "--out", X_PNG.as_str()],
        &["not a rutgrid state"],
    );
}

/// `rutgrid validate --quick` runs every check on the test adapter, writes the report and
/// passes; `--set` is refused (each check sets its own keys).
#[test]
fn validate_quick_writes_a_passing_report() {
    let out = run_dir("validate");
    let (ok, _, err) = run(&["validate", "--quick", "--out", out.to_str().unwrap()]);
    let md = std::fs::read_to_string(out.join("validation.md")).expect("validation.md");
    assert!(ok, "{err}\n{md}");
    assert!(err.trim().is_empty(), "stderr not clean: {err}");
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| quantity"))
        .collect();
    assert!(rows.len() >= 12, "{md}");
    assert!(rows.iter().all(|r| r.ends_with("| pass |")), "{md}");
    for must in [
        "docs/physics.md, \"Pressure–sinkage\"",
        "docs/physics.md, \"Pressure–sinkage\"",
        "docs/physics.md, \"Pressure–sinkage\"",
        "docs/physics.md, Bulldozing",
        "passive force on the Xia track sunk 0.30 m",
        "bulldozing and flow: mean vx",
        "docs/physics.md, \"Shear laws\"",
        "Baek eq. 6",
        "Baek eq. 13",
        "(calibration)",
        "level-held track",
        "docs/physics.md, \"Resistance estimators\"",
        "Xia eq. 27",
        "two tracks over four",
        "steady turn",
    ] {
        assert!(md.contains(must), "no {must} row:\n{md}");
    }
    // The plots it used, linked from the report, each a decodable image.
    for png in [
        "plate_xia_clay.png",
        "plate_lete_sand.png",
        "thrust_vs_slip.png",
        "baek_slip_sinkage.png",
    ] {
        assert!(md.contains(&format!("({png})")), "{png} not linked");
        image::open(out.join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
    }
    expect_error(
        &[
            "validate",
            "--quick",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "soil.n=0.5",
        ],
        &["--set is not accepted"],
    );
}

/// `rutgrid validate --quick --adapter cpu` passes too: the CPU twin once stopped on the Baek
/// rig ("rig: no equilibrium for load 254 N") where the software adapter passed, when an
/// undamped Newton step on a stale Broyden Jacobian threw the track's pitch away.
#[test]
fn validate_quick_passes_on_the_cpu_twin() {
    let out = run_dir("validate-cpu");
    let (ok, _, err) = run(&[
        "validate",
        "--quick",
        "--adapter",
        "cpu",
        "--out",
        out.to_str().unwrap(),
    ]);
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap_or_default();
    assert!(ok, "{err}\n{md}");
    assert!(md.contains("on CPU twin"), "{md}");
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| quantity"))
        .collect();
    assert!(rows.len() >= 12, "{md}");
    assert!(rows.iter().all(|r| r.ends_with("| pass |")), "{md}");
}

/// `rutgrid compare A:N B:M`: drawbar pulls scaled to whole vehicles, the verdict line with
/// the leader's margin as X/Y − 1 (a known pair: B/A = 1.130 is +13.0 %, not the 11.5 % of
/// 1 − A/B), slips where both pulls are below 1 % of the weight listed and left out,
/// compare.csv with the difference per slip, `--metric pull` (the default) and `estimate`,
/// the old names refused with the new ones, and the chart; a bad DIR:N is one line.
#[test]
fn compare_scales_two_drawbar_results_and_says_which_pulls_more() {
    let base = run_dir("compare");
    // (slip, estimated pull, grid pull) per row; normal load 10 kN per track.
    let write = |name: &str, pulls: &[(f64, f64, f64)]| {
        let d = base.join(name);
        std::fs::create_dir_all(&d).unwrap();
        let mut s = String::from("slip,thrust_N,normal_N,drawbar_pull_estimate_N,drawbar_pull_N\n");
        for (i, p, g) in pulls {
            s += &format!("{i},{},10000,{p},{g}\n", p + 100.0);
        }
        std::fs::write(d.join("drawbar.csv"), s).unwrap();
        d
    };
    let a = write(
        "long",
        &[
            (0.0, 20.0, 20.0),
            (0.1, 1000.0, 900.0),
            (0.2, 1100.0, 1000.0),
        ],
    );
    let b = write(
        "short",
        &[(0.0, 5.0, 5.0), (0.1, 480.0, 565.0), (0.2, 500.0, 565.0)],
    );
    let out = base.join("out");
    let cmp = |metric: &str| {
        run(&[
            "compare",
            &format!("{}:2", a.display()),
            &format!("{}:4", b.display()),
            "--out",
            out.to_str().unwrap(),
            "--metric",
            metric,
        ])
    };
    let (ok, stdout, err) = cmp("estimate");
    assert!(ok, "{err}");
    // 2 × 1000 vs 4 × 480 = +4.2 %, 2 × 1100 vs 4 × 500 = +10 %: mean +7.1 %; at slip 0
    // both pulls (40 N, 20 N) are below 1 % of the 40 kN vehicle.
    assert!(
        stdout.contains(
            "long (×2) pulls more than short (×4) at every slip compared: A/B − 1 = +7.1 % on average (+4.2 … +10.0 % over slips 0.10…0.20, drawbar_pull_estimate_N); slips 0 left out (both pulls below 1 % of the weight)"
        ),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert!(
        rows[0].ends_with(",A_over_B_minus_1,B_over_A_minus_1,compared"),
        "{csv}"
    );
    assert!(
        rows[1].starts_with("0,40,20,20,") && rows[1].ends_with(",0"),
        "{csv}"
    );
    assert!(
        rows[2].starts_with("0.1,2000,1920,80,") && rows[2].ends_with(",1"),
        "{csv}"
    );
    // The drawbar pulls (the default): B = 4 × 565 = 2260 against A = 1800 and 2000:
    // B/A = 1.2556 and 1.130, so B leads by +25.6 % and +13.0 %.
    let (ok, stdout, err) = cmp("pull");
    assert!(ok, "{err}");
    assert!(
        stdout.contains(
            "short (×4) pulls more than long (×2) at every slip compared: B/A − 1 = +19.3 % on average (+13.0 … +25.6 % over slips 0.10…0.20, drawbar_pull_N)"
        ),
        "{stdout}"
    );
    image::open(out.join("compare.png")).expect("chart decodes");
    // A result against itself has no leader.
    let (ok, same, err) = run(&[
        "compare",
        &format!("{}:2", a.display()),
        &format!("{}:2", a.display()),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        same.contains("long (×2) and long (×2) pull the same at every slip compared (0.10…0.20, drawbar_pull_N); slips 0 left out (both pulls below 1 % of the weight)"),
        "{same}"
    );
    let (ok, default, _) = run(&[
        "compare",
        &format!("{}:2", a.display()),
        &format!("{}:4", b.display()),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok && default == stdout, "{default}");
    // The names before the rename are refused with the new one.
    for (old, new) in [("grid", "`pull`"), ("estimated", "`estimate`")] {
        let (ok, _, err) = cmp(old);
        assert!(
            !ok && err.contains(&format!("`{old}` is now {new}")),
            "{err}"
        );
    }
    expect_error(
        &[
            "compare",
            &format!("{}:0", a.display()),
            "x:1",
            "--out",
            X.as_str(),
        ],
        &["expected DIR:N"],
    );
    // A folder of another command's outputs, and a value that is no number, named.
    let run_out = base.join("a-run");
    std::fs::create_dir_all(&run_out).unwrap();
    let not_drawbar = format!("{}:2", run_out.display());
    expect_error(
        &[
            "compare",
            &format!("{}:2", a.display()),
            &not_drawbar,
            "--out",
            X.as_str(),
        ],
        &[&format!("compare {not_drawbar}: "), "holds no drawbar.csv"],
    );
    let nan = write("nan", &[(0.1, 5.0, f64::NAN)]);
    expect_error(
        &[
            "compare",
            &format!("{}:2", a.display()),
            &format!("{}:2", nan.display()),
            "--out",
            X.as_str(),
        ],
        &["drawbar.csv: row 1: drawbar_pull_N = \"NaN\" is not a finite number"],
    );
}

/// `run --animate FILE.gif`: the stated number of frames (the run's duration over
/// `--animate-every`, both ends), each of the frame size and decodable; bad requests are
/// one line.
#[test]
fn run_animate_writes_a_gif_of_the_stated_frames() {
    use image::AnimationDecoder;
    let out = run_dir("animate");
    let gif = out.join("run.gif");
    let scene = scene_dir().join("xia2023_four_track.toml");
    let sets = [
        "--set",
        "terrain.cell_m=0.08",
        "--set",
        "terrain.size_m=[12.0, 3.2]",
        "--set",
        "sim.settle_s=0.4",
        "--set",
        "sim.duration_s=1.2",
        "--set",
        "report.window_s=[0.0, 1.2]",
    ];
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--animate",
        gif.to_str().unwrap(),
        "--animate-every",
        "0.2",
    ];
    args.extend_from_slice(&sets);
    let (ok, _, err) = run(&args);
    assert!(ok, "{err}");
    assert!(err.trim().is_empty(), "{err}");
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    let frames = dec
        .into_frames()
        .collect_frames()
        .expect("every frame decodes");
    // t = 0, 0.2, …, 1.2 s.
    assert_eq!(frames.len(), 7);
    // A 960 × 256 px map composed as rut.png is: axes in metres, the colour bar, the scale.
    use rutgrid::output::picture::{picture_size, LEFT_MARGIN, TOP};
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), picture_size(960, 256, true));
        let (n, d) = f.delay().numer_denom_ms();
        assert_eq!(n / d, 100);
    }
    // The colour bar beside the map: viridis from yellow (top) to purple (bottom), in every
    // frame, after a frame made of "as before" pixels too.
    let lut = rutgrid::render::viridis_lut();
    let bx = LEFT_MARGIN + 960 + rutgrid::output::picture::BAR_X + 2;
    for f in [&frames[0], &frames[6]] {
        let b = f.buffer();
        let (top, bottom) = (b.get_pixel(bx, TOP + 1).0, b.get_pixel(bx, TOP + 254).0);
        let near = |p: [u8; 4], c: u32| {
            let q = rutgrid::render::rgb(c);
            (0..3).all(|i| p[i].abs_diff(q[i]) <= 12)
        };
        assert!(
            near(top, lut[255]) && near(bottom, lut[0]),
            "{top:?} {bottom:?}"
        );
    }
    // The time stamp (white text on a dark box) differs from frame to frame; the map too.
    assert_ne!(frames[1].buffer().as_raw(), frames[6].buffer().as_raw());
    assert!(!out.join("run.gif.tmp").exists());
    let bad = |extra: &[&str], must: &str| {
        let mut a = vec![
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        a.extend_from_slice(&sets);
        expect_error(&a, &[must]);
    };
    bad(
        &["--animate", X_WEBM.as_str()],
        "allowed a .gif or .mp4 file",
    );
    bad(
        &["--animate", X_GIF.as_str(), "--animate-every", "0"],
        "allowed > 0 seconds",
    );
    // A frame is at most one per step: 1 ms frames of 2 ms steps over 1.6 s are 800.
    bad(
        &[
            "--animate",
            X_GIF.as_str(),
            "--animate-every",
            "0.001",
            "--set",
            "sim.dt_s=0.002",
        ],
        "at most 300",
    );
    bad(
        &["--animate", X_GIF.as_str(), "--size", "2000x100"],
        "at most 960 px",
    );
}

/// `run --view oblique` writes view.png beside rut.png; `render STATE --view oblique` draws
/// the saved state with the camera and size asked for; the CPU twins (no raster pipeline)
/// and a camera without the view are one-line errors.
#[test]
fn oblique_view_from_run_and_render() {
    let out = run_dir("view");
    let scene = scene_dir().join("xia2023_four_track.toml");
    let state = out.join("s.state");
    let base = [
        "--set",
        "terrain.cell_m=0.08",
        "--set",
        "terrain.size_m=[12.0, 3.2]",
        "--set",
        "sim.settle_s=0.4",
        "--set",
        "sim.duration_s=0.6",
        "--set",
        "report.window_s=[0.0, 0.6]",
    ];
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--view",
        "oblique",
        "--exaggeration",
        "2",
        "--save-state",
        state.to_str().unwrap(),
    ];
    args.extend_from_slice(&base);
    let (ok, _, err) = run(&args);
    assert!(ok, "{err}");
    let v = image::open(out.join("view.png"))
        .expect("view.png")
        .to_rgb8();
    // 2000 × 1200 view, the colour bar beside it and the caption above.
    assert!(
        v.width() > 2000 && v.height() > 1200,
        "{:?}",
        v.dimensions()
    );
    image::open(out.join("rut.png")).expect("rut.png");
    // The saved state's oblique view, 800 × 500 from the camera given, into `png`.
    let render_view = |png: &Path, extra: &[&str]| {
        let mut args = vec![
            "render",
            state.to_str().unwrap(),
            "--view",
            "oblique",
            "--camera",
            "-90:45:12",
            "--size",
            "800x500",
            "--out",
            png.to_str().unwrap(),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        let (ok, _, err) = run(&args);
        assert!(ok, "{err}");
        image::open(png).unwrap().to_rgb8()
    };
    let png = out.join("v.png");
    let r = render_view(&png, &[]);
    assert_eq!(
        r.dimensions(),
        (800 + 150, 500 + 28 + 44),
        "the view, the colour bar, the caption"
    );
    // The mesh is drawn: some pixels are neither sky nor the white margin.
    let sky = rutgrid::view::BACKGROUND.map(|c| (c * 255.0).round() as u8);
    let drawn = r
        .pixels()
        .filter(|p| p.0 != [255, 255, 255] && p.0 != [sky[0], sky[1], sky[2]])
        .count();
    assert!(drawn > 10_000, "{drawn}");
    // --bare: the view's own pixels, the same as the composed picture's (it was ignored).
    let b = render_view(&out.join("bare.png"), &["--bare"]);
    assert_eq!(b.dimensions(), (800, 500), "the view alone");
    assert!(
        (0..500).all(|y| (0..800).all(|x| b.get_pixel(x, y) == r.get_pixel(x, y + 28))),
        "the bare view is the composed one's view"
    );
    expect_error(
        &[
            "render",
            state.to_str().unwrap(),
            "--view",
            "oblique",
            "--adapter",
            "cpu",
            "--out",
            png.to_str().unwrap(),
        ],
        &["needs a Vulkan adapter"],
    );
    expect_error(
        &[
            "render",
            state.to_str().unwrap(),
            "--camera",
            "0:30:5",
            "--out",
            png.to_str().unwrap(),
        ],
        &["--camera needs --view oblique"],
    );
    expect_error(
        &[
            "render",
            state.to_str().unwrap(),
            "--view",
            "oblique",
            "--camera",
            "0:95:5",
            "--out",
            png.to_str().unwrap(),
        ],
        &["EL in (0, 90]"],
    );
    expect_error(
        &[
            "render",
            state.to_str().unwrap(),
            "--view",
            "oblique",
            "--exaggeration",
            "0",
            "--out",
            png.to_str().unwrap(),
        ],
        &["--exaggeration 0: allowed (0, 100]"],
    );
}

/// `rutgrid run` of the Xia scene on an 8 cm grid with a 0.4 s settle, driving
/// `duration_s`, into `out`, quiet, with `extra` arguments (the animation tests).
fn animated_xia(out: &Path, duration_s: &str, extra: &[&str]) -> Vec<String> {
    xia_run(
        out,
        duration_s,
        &["terrain.cell_m=0.08", "sim.settle_s=0.4"],
        extra,
    )
}

/// `rutgrid run` of the Xia scene into `out`, quiet, for `duration_s` with the report
/// window over all of it, with `sets` (each a `--set`) and `extra` flags.
fn xia_run(out: &Path, duration_s: &str, sets: &[&str], extra: &[&str]) -> Vec<String> {
    let scene = scene_dir().join("xia2023_four_track.toml");
    let mut a: Vec<String> = [
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    let window = [
        format!("sim.duration_s={duration_s}"),
        format!("report.window_s=[0.0, {duration_s}]"),
    ];
    for set in sets.iter().map(|s| s.to_string()).chain(window) {
        a.push("--set".into());
        a.push(set);
    }
    a
}

/// Every frame of an animated GIF, decoded.
fn gif_frames(path: &Path) -> Vec<image::Frame> {
    use image::AnimationDecoder;
    image::codecs::gif::GifDecoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()))
        .unwrap()
        .into_frames()
        .collect_frames()
        .expect("every frame decodes")
}

/// `--animate run.mp4`: with ffmpeg on PATH an H.264 MP4 of the stated frames (ffprobe
/// counts them); without it, one line naming the remedy before the run starts.
#[test]
fn run_animate_writes_an_mp4_when_ffmpeg_is_on_path() {
    let out = run_dir("animate-mp4");
    let mp4 = out.join("run.mp4");
    let args = animated_xia(
        &out,
        "1.2",
        &[
            "--animate",
            mp4.to_str().unwrap(),
            "--animate-every",
            "0.2",
            "--set",
            "terrain.size_m=[12.0, 3.2]",
        ],
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let ffmpeg = Command::new("ffmpeg").arg("-version").output().is_ok();
    if !ffmpeg {
        expect_error(
            &args,
            &["run.mp4", "ffmpeg", "apt-get install ffmpeg", ".gif"],
        );
        assert!(
            !out.join("timeseries.csv").exists(),
            "refused before the run"
        );
        return;
    }
    let (ok, _, err) = run(&args);
    assert!(ok && err.trim().is_empty(), "{err}");
    let bytes = std::fs::read(&mp4).unwrap();
    assert_eq!(&bytes[4..8], b"ftyp", "an MP4 container");
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,codec_name",
            "-of",
            "csv=p=0",
        ])
        .arg(&mp4)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&probe.stdout);
    // Frames at t = 0, 0.2, …, 1.2 s.
    assert_eq!(text.trim(), "h264,7", "{text}");
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// `--animate … --follow`: frames a window around the vehicle, as wide as the frame limit
/// and far taller than the whole-terrain strip, with the footprints (white) in every frame.
#[test]
fn run_animate_follow_keeps_the_vehicle_in_a_wide_frame() {
    let out = run_dir("animate-follow");
    let gif = out.join("run.gif");
    let args = animated_xia(
        &out,
        "6.0",
        &[
            "--animate",
            gif.to_str().unwrap(),
            "--animate-every",
            "1.0",
            "--follow",
        ],
    );
    let (ok, _, err) = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "{err}");
    let frames = gif_frames(&gif);
    assert_eq!(frames.len(), 7);
    for f in &frames {
        let b = f.buffer();
        // The terrain is 29 m × 3.2 m: whole, 960 × 106 px; followed, 9.6 m × 2.8 m (its
        // map 960 px wide, composed with axes and the colour bar).
        assert_eq!(
            b.width(),
            rutgrid::output::picture::picture_size(960, 1, true).0
        );
        assert!(b.height() > 250, "{} px tall", b.height());
        let white = b.pixels().filter(|p| p.0[..3] == [255, 255, 255]).count();
        assert!(
            white > 500,
            "the footprints' outlines are in the frame ({white} px)"
        );
    }
}

/// `--animate-view oblique`: every frame is the lit 3-D view (960 × 540 px) with the
/// footprints' boxes, the camera options taken without `--view oblique`.
#[test]
fn run_animate_oblique_frames_are_views() {
    let out = run_dir("animate-oblique");
    let gif = out.join("run.gif");
    let args = animated_xia(
        &out,
        "3.0",
        &[
            "--animate",
            gif.to_str().unwrap(),
            "--animate-every",
            "1.0",
            "--animate-view",
            "oblique",
            "--follow",
            "--camera",
            "-110:30:8",
        ],
    );
    let (ok, _, err) = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "{err}");
    assert!(
        !out.join("view.png").exists(),
        "the frames are views, not an extra view.png"
    );
    let frames = gif_frames(&gif);
    assert_eq!(frames.len(), 4);
    let sky = rutgrid::view::BACKGROUND.map(|v| (v * 255.0).round() as u8);
    for f in &frames {
        let b = f.buffer();
        assert_eq!(
            (b.width(), b.height()),
            rutgrid::output::picture::picture_size(960, 540, false)
        );
        let ground = b
            .pixels()
            .filter(|p| p.0[..3].iter().zip(&sky).any(|(a, s)| a.abs_diff(*s) > 8))
            .count();
        assert!(
            ground > 960 * 540 / 10,
            "the terrain fills the frame ({ground} px)"
        );
        let white = b.pixels().filter(|p| p.0[..3] == [255, 255, 255]).count();
        assert!(white > 100, "the footprints' boxes are drawn ({white} px)");
    }
}

/// The Mesa runtime folder a killed run left (`rutgrid-xdg-PID` of a process that has
/// ended) is removed by the next run; a live process's folder stays, and the run leaves
/// none of its own.
#[test]
fn a_killed_run_s_runtime_folder_is_removed_by_the_next_run() {
    let tmp = std::env::temp_dir().join(format!("rutgrid-cli-xdg-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = tmp.join(format!("rutgrid-xdg-{dead}"));
    let live = tmp.join(format!("rutgrid-xdg-{}", std::process::id()));
    for d in [&stale, &live] {
        std::fs::create_dir_all(d).unwrap();
    }
    let o = bin().env("TMPDIR", &tmp).arg("soils").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stale.exists(), "the dead run's folder is still there");
    assert!(live.exists(), "a live process's folder was removed");
    let left: Vec<String> = std::fs::read_dir(&tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, vec![format!("rutgrid-xdg-{}", std::process::id())]);
    std::fs::remove_dir_all(&tmp).ok();
}

/// `--export ply,vtk` (issue 38, item 6): surface.ply carries each vertex's rut depth as the
/// float property `depth` (equal to depth.npy's value at that cell), and path.vtp the
/// speed, slip, sinkage and drawbar pull of every row beside its time.
#[test]
fn exports_carry_the_depth_and_the_path_values() {
    let out = run_dir("exports");
    let args = xia_run(
        &out,
        "1.0",
        &COARSE_SETS,
        &["--export", "ply", "--export", "vtk", "--export", "npy"],
    );
    let (ok, _, err) = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "{err}");
    let ply = std::fs::read(out.join("surface.ply")).unwrap();
    let end = b"end_header\n";
    let at = ply.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = String::from_utf8_lossy(&ply[..at]).to_string();
    assert!(
        header.contains("property uchar blue\nproperty float depth\n"),
        "{header}"
    );
    let (rows, cols, depth) =
        rutgrid::output::export::npy_parse(&std::fs::read(out.join("depth.npy")).unwrap()).unwrap();
    let vertex = 3 * 4 + 3 + 4;
    let mut deepest = 0.0f32;
    assert_eq!(depth.len(), rows * cols);
    for (k, want) in depth.iter().enumerate() {
        let o = at + k * vertex + 15;
        let d = f32::from_le_bytes(ply[o..o + 4].try_into().unwrap());
        assert_eq!(d.to_bits(), want.to_bits(), "vertex {k}");
        deepest = deepest.max(d);
    }
    assert!(deepest > 0.01, "the tracks left ruts: {deepest}");
    let vtp = std::fs::read_to_string(out.join("path.vtp")).unwrap();
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let n = ts.lines().count() - 1;
    for name in ["t_s", "speed_mps", "slip", "sinkage_m", "drawbar_pull_N"] {
        let tag = format!("Name=\"{name}\" format=\"ascii\">");
        let i = vtp.find(&tag).unwrap_or_else(|| panic!("{name} missing"));
        let body = &vtp[i + tag.len()..];
        let values = body[..body.find('<').unwrap()].split(' ').count();
        assert_eq!(values, n, "{name}");
    }
}

/// A run with belt lower runs writes each track's pressure profile over time
/// (`belt_pressure_<track>.npy`, one row per time-series row), its plot, the belt tension
/// and road-wheel load columns, the window's profile and peaks in summary.json, and with
/// `--export vtk` every track system's shape (`belts.vtp`: the lower run, the wheels, the top
/// run, the carrier rollers).
#[test]
fn a_belt_run_writes_its_pressure_profiles_columns_and_shapes() {
    let out = run_dir("belts");
    let scene = scene_dir().join("xia2023_four_track_road_wheels.toml");
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--export",
        "vtk",
        "--set",
        "sim.duration_s=2.0",
        "--set",
        "report.window_s=[0.0, 2.0]",
    ];
    args.extend(coarse());
    let (ok, _, err) = run(&args);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let rows = csv.lines().count() - 1;
    for c in [
        "front_left_belt_tension_N",
        "front_left_wheel1_load_N",
        "rear_right_wheel3_load_N",
    ] {
        assert!(header.contains(&c), "no column {c}");
    }
    for t in ["front_left", "front_right", "rear_left", "rear_right"] {
        let bytes = std::fs::read(out.join(format!("belt_pressure_{t}.npy"))).unwrap();
        let (r, c, v) = rutgrid::output::export::npy_parse(&bytes).unwrap();
        assert_eq!(r, rows, "{t}: a profile per time-series row");
        assert!(c >= 3 && v.iter().all(|p| p.is_finite() && *p >= 0.0));
        assert!(
            v[(r - 1) * c..].iter().any(|&p| p > 1.0),
            "{t}: pressed at the end"
        );
    }
    assert!(out.join("belt_pressure.png").exists());
    // summary.json's belts: per track the window's mean pressure and a peak (or null) per
    // road wheel.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let belts = &summary["belts"];
    assert_eq!(belts["window_s"], serde_json::json!([0.0, 2.0]), "{belts}");
    for t in ["front_left", "front_right", "rear_left", "rear_right"] {
        let b = &belts["tracks"][t];
        assert!(b["mean_pressure_kPa"].as_f64().unwrap() > 1.0, "{t}: {b}");
        let peaks = b["road_wheel_peak_over_mean"].as_array().unwrap();
        assert_eq!(peaks.len(), 3, "{t}: {b}");
        assert!(
            peaks
                .iter()
                .all(|p| p.is_null() || p.as_f64().unwrap() > 0.0),
            "{t}: {b}"
        );
    }
    let vtp = std::fs::read_to_string(out.join("belts.vtp")).unwrap();
    // Per track: the lower run, three road wheels, two end wheels, the top run; a vertex
    // at its carrier roller.
    assert!(
        vtp.contains(r#"NumberOfVerts="4" NumberOfLines="28""#),
        "{vtp:.300}"
    );
    for name in ["pressure_kPa", "track", "part"] {
        assert!(vtp.contains(&format!(r#"Name="{name}""#)), "{name}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Flags whose values may start with a minus sign take them as values: a region or a
/// section left of the origin, a colour range below zero, braking slips. clap read
/// `--region -1:1:-1:1` as an unknown flag `-1`, so negatives needed `--region=…`.
#[test]
fn negative_values_reach_the_flags_that_take_them() {
    let xia = scene_dir().join("xia2023_four_track.toml");
    let xia = xia.to_str().unwrap();
    let out = run_dir("negative-flags");
    let out = out.to_str().unwrap();
    let run_with = |flag: &[&str], expect: &[&str]| {
        let mut args = vec!["run", xia, "--adapter", "cpu", "--quiet", "--out", out];
        args.extend_from_slice(flag);
        expect_error(&args, expect);
    };
    // Each refused by rutgrid's own check of the value, not by the parser; the terrain's
    // extent as a scene states it (f32 sums gave 25.499999 and 1.5999998).
    run_with(
        &["--region", "-100:-99:-1:1"],
        &[
            "--region -100:-99:-1:1 lies outside the terrain",
            "x ∈ [-3.5, 25.5], y ∈ [-1.6, 1.6] m",
        ],
    );
    run_with(
        &["--section", "-500"],
        &["--section -500: allowed -3.5 … 25.5 m"],
    );
    // Numbers that cannot be negative are refused by their own range, not as unknown flags.
    run_with(
        &["--exaggeration", "-5"],
        &["--exaggeration -5: allowed (0, 100]"],
    );
    run_with(
        &["--png-every", "-1"],
        &["--png-every -1: allowed > 0 seconds"],
    );
    // A state file that is a folder, refused before the run (it failed after it, with the
    // run's outputs half written and no summary.json).
    let folder = std::env::temp_dir();
    run_with(
        &["--save-state", folder.to_str().unwrap()],
        &["--save-state ", ": is a folder; allowed a state file path"],
    );
    assert!(!Path::new(out).exists());
    run_with(
        &["--range", "-0.05:-0.1"],
        &["--range -0.05:-0.1: expected LO:HI with HI > LO"],
    );
    let rahman = scene_dir().join("rahman_designed_vehicle.toml");
    expect_error(
        &[
            "drawbar",
            rahman.to_str().unwrap(),
            "--slip",
            "-0.96:-0.5:0.1",
            "--adapter",
            "cpu",
            "--out",
            out,
        ],
        &["--slip -0.96:-0.5:0.1: expected FROM:TO:STEP with -0.95 <= FROM"],
    );
    // Counts and indices: a negative one is a bad value of its flag (clap's own lines), not
    // an unknown argument "-1".
    let lete = scene_dir().join("lete_sand_track.toml");
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/small_xia_speed.toml");
    for (args, flag) in [
        (
            vec!["sweep", "run", out, "--index", "-1"],
            "--index <INDEX>",
        ),
        (
            vec![
                "drawbar",
                lete.to_str().unwrap(),
                "--slip",
                "0.1:0.1:0.1",
                "--passes",
                "-2",
                "--out",
                out,
            ],
            "--passes <PASSES>",
        ),
        (
            vec![
                "sweep",
                "plan",
                sweep.to_str().unwrap(),
                "--out",
                out,
                "--cpus",
                "-1",
            ],
            "--cpus <CPUS>",
        ),
        (
            vec![
                "sweep",
                "plan",
                sweep.to_str().unwrap(),
                "--out",
                out,
                "--max-parallel",
                "-3",
            ],
            "--max-parallel <MAX_PARALLEL>",
        ),
    ] {
        let (ok, _, err) = run(&args);
        let first = err.lines().next().unwrap_or_default();
        assert!(
            !ok && first.contains(&format!("for '{flag}': expected a whole number, 0 or more")),
            "{args:?}: {err}"
        );
    }
    // Accepted where they are in range: a close-up left of the origin, rendered (bare:
    // the map's own pixels, one a cell).
    let (ok, _, err) = run(&[
        "run",
        xia,
        "--adapter",
        "cpu",
        "--quiet",
        "--out",
        out,
        "--set",
        "terrain.cell_m=0.05",
        "--set",
        "sim.dt_s=0.005",
        "--set",
        "sim.duration_s=0.2",
        "--set",
        "sim.settle_s=0",
        "--set",
        "report.window_s=[0, 0.2]",
        "--region",
        "-1:1:-1:1",
        "--range",
        "-0.01:0.3",
        "--section",
        "-0.5",
        "--bare",
    ]);
    assert!(ok, "{err}");
    let png = image::open(Path::new(out).join("rut.png")).unwrap();
    assert_eq!((png.width(), png.height()), (40, 40));
    assert!(Path::new(out).join("section.csv").exists());
    let _ = std::fs::remove_dir_all(out);
}
