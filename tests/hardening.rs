//! Hostile input: each case once panicked, hung, exhausted memory or exited 0 with
//! non-finite numbers. The promises checked: exit status 2 naming what was wrong for bad
//! input, 1 for a numerical failure, never a panic (101) or a hang, and no `summary.json`
//! after a failure.

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{command, copy_dir, floecrack, run_tiny_ensemble, tiny_ensemble_output};

/// A tiny floe: 8 × 8 cells, one load step unless a test says otherwise.
const TINY: [&str; 4] = ["--set", "mesh.nx=8", "--set", "mesh.ny=8"];

/// Runs the binary with `args`, failing the test if it takes longer than `limit` (a hang).
fn run_within(args: &[&str], limit: Duration) -> Output {
    let mut child = command(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the floecrack binary runs");
    let started = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if started.elapsed() > limit {
            let _ = child.kill();
            panic!("`floecrack {}` ran longer than {limit:?}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `floecrack run` on the tiny floe with `extra` settings, in `out`.
fn run_tiny(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        "--quiet",
        "--fields",
        "none",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(&TINY);
    args.extend_from_slice(extra);
    run_within(&args, Duration::from_secs(120))
}

fn assert_input_error(o: &Output, names: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    for n in names {
        assert!(e.contains(n), "the message should name `{n}`: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn huge_counts_and_meshes_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = run_tiny(
        &out,
        &[
            "--set",
            "thickness.kind=dfn",
            "--set",
            "thickness.count=9223372036854775807",
        ],
    );
    assert_input_error(&o, &["thickness.count", "at most"]);
    let o = run_tiny(&out, &["--set", "mesh.nx=20000", "--set", "mesh.ny=20000"]);
    assert_input_error(&o, &["GiB", "--force"]);
    let o = run_within(&["bench", "--mesh", "100000"], Duration::from_secs(60));
    assert_input_error(&o, &["--mesh 100000", "GiB"]);
    let ens = dir.path().join("e");
    let ens = ens.to_str().unwrap();
    for samples in ["10000000000", "1000000000000"] {
        let o = run_within(
            &[
                "ensemble",
                "--seed",
                "1",
                "--samples",
                samples,
                "--shard",
                "3/7",
                "--out",
                ens,
            ],
            Duration::from_secs(60),
        );
        assert_input_error(&o, &["--samples", "at most"]);
    }
    assert!(!out.join("summary.json").exists());
}

#[test]
fn an_endless_configuration_file_is_refused() {
    let o = run_within(&["run", "/dev/zero"], Duration::from_secs(60));
    assert_input_error(&o, &["/dev/zero", "larger than"]);
}

#[test]
fn coordinates_beyond_double_precision_geometry_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_tiny(
        &dir.path().join("o"),
        &[
            "--set",
            "thickness.kind=segments",
            "--set",
            "thickness.segments=[{a=[-1e308,500],b=[1e308,500],height=0.1}]",
        ],
    );
    assert_input_error(&o, &["thickness.segments[0].a", "1e9"]);
}

#[test]
fn non_finite_energies_are_a_numerical_failure_without_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    for (k, case) in [
        &["loading.kind=tension", "loading.displacement=1e200"][..],
        &["material.length_scale=1e308"],
        &["thickness.value=1e-300", "thickness.floor=1e-300"],
        &["loading.max=1e300", "loading.step=1e295"],
    ]
    .iter()
    .enumerate()
    {
        let out = dir.path().join(format!("o{k}"));
        let mut extra = Vec::new();
        for c in *case {
            extra.extend(["--set", c]);
        }
        let o = run_tiny(&out, &extra);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{case:?}: {e}");
        assert!(e.contains("not finite"), "{case:?}: {e}");
        assert!(!out.join("summary.json").exists(), "{case:?}");
    }
}

#[test]
fn extreme_ramps_draw_their_pictures_without_hanging() {
    let dir = tempfile::tempdir().unwrap();
    // A ramp whose displacements are subnormal at the first load, and one whose
    // displacements are near f64::MAX: the log axis of ramp.png once never finished.
    for (k, case) in ["loading.start=1e-308", "material.youngs_modulus=1e-300"]
        .iter()
        .enumerate()
    {
        let out = dir.path().join(format!("o{k}"));
        let o = run_tiny(&out, &["--set", case, "--set", "loading.max=20000"]);
        let code = o.status.code();
        assert!(code == Some(0) || code == Some(1), "{case}: {}", stderr(&o));
        if code == Some(0) {
            assert!(out.join("ramp.png").exists(), "{case}");
        }
    }
}

#[test]
fn report_survives_loads_near_the_largest_double() {
    let dir = tempfile::tempdir().unwrap();
    let ens = dir.path().join("ens");
    let o = floecrack([
        "ensemble",
        "--seed",
        "1",
        "--samples",
        "4",
        "--jobs",
        "1",
        "--quiet",
        "--out",
        ens.to_str().unwrap(),
        "--set",
        "mesh.nx=10",
        "--set",
        "mesh.ny=10",
        "--set",
        "loading.step=20000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let path = ens.join("results.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let load = header.iter().position(|c| *c == "critical_load").unwrap();
    let fractured = header.iter().position(|c| *c == "fractured").unwrap();
    for line in lines.iter_mut().skip(1).take(2) {
        let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
        fields[load] = "1e308".to_string();
        fields[fractured] = "true".to_string();
        *line = fields.join(",");
    }
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let rep = dir.path().join("rep");
    let o = run_within(
        &[
            "report",
            ens.to_str().unwrap(),
            "--out",
            rep.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    let e = stderr(&o);
    assert!(matches!(o.status.code(), Some(0) | Some(2)), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    if o.status.success() {
        let stats = std::fs::read_to_string(rep.join("stats.json")).unwrap();
        assert!(!stats.contains("inf") && !stats.contains("NaN"), "{stats}");
        // Loads in shortest form, not 309 digits.
        let printed = String::from_utf8_lossy(&o.stdout);
        assert!(printed.contains("1e305"), "{printed}");
        assert!(printed.len() < 400, "{printed}");
    }
}

#[test]
fn messages_name_the_key_in_the_users_words() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("floe.toml");
    std::fs::write(
        &file,
        "[thickness]\nkind = \"dfn\"\nlength_range = [500, 1000, 1500]\n",
    )
    .unwrap();
    let out = dir.path().join("o");
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        run_within(&args, Duration::from_secs(60))
    };
    // An over-long array: the file, line and key, also when an override follows.
    let path = file.to_str().unwrap();
    for extra in [&[path][..], &[path, "--set", "mesh.nx=10"]] {
        let o = run(extra);
        assert_input_error(
            &o,
            &["floe.toml line 3", "thickness.length_range", "2 numbers"],
        );
    }
    let o = run(&["--set", "mesh.nx=-1"]);
    assert_input_error(&o, &["mesh.nx", "whole number"]);
    assert!(!stderr(&o).contains("usize"), "{}", stderr(&o));
    let o = run(&["--set", "mesh=3"]);
    assert_input_error(&o, &["expected a table"]);
    assert!(!stderr(&o).contains("MeshConfig"), "{}", stderr(&o));
    let o = run(&["--set", "loading.kind=tensoin"]);
    assert_input_error(&o, &["did you mean `tension`"]);
    std::fs::write(&file, "[mesh]\nnxx = 10\n").unwrap();
    let o = run(&[path]);
    assert_input_error(&o, &["did you mean `nx`"]);
    let o = run(&["--set", "floe.width=1e308"]);
    assert_input_error(&o, &["floe.width", "got 1e308"]);
}

#[test]
fn settings_without_effect_are_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    for (setting, words) in [
        (
            &["thickness.height=0.3"][..],
            "`thickness.height` has no effect",
        ),
        (
            &["thickness.segments=[{a=[0,0],b=[1,1],height=0.1}]"],
            "`thickness.segments` has no effect",
        ),
        (&["thickness.kind=dfn", "thickness.count=0"], "no lines"),
        (
            &["thickness.kind=line", "thickness.center=[5000,5000]"],
            "entirely outside the floe",
        ),
        (
            &["thickness.kind=line", "thickness.height=2"],
            "not thin ice",
        ),
    ] {
        let mut extra = vec!["--set", "loading.max=5000"];
        for s in setting {
            extra.extend(["--set", s]);
        }
        let o = run_tiny(&out, &extra);
        assert!(o.status.success(), "{setting:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(words), "{setting:?}: {}", stderr(&o));
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        assert!(
            summary.contains(words),
            "{setting:?}: summary.json lacks the warning"
        );
    }
}

/// A tiny ensemble of three floes in `dir/ens`.
fn tiny_ensemble(dir: &Path) -> std::path::PathBuf {
    let ens = dir.join("ens");
    run_tiny_ensemble(&ens);
    ens
}

#[test]
fn damaged_ensemble_folders_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let ens = tiny_ensemble(dir.path());
    let damaged = |name: &str, damage: &dyn Fn(&Path)| {
        let copy = dir.path().join(name);
        copy_dir(&ens, &copy);
        damage(&copy);
        copy
    };
    let out = dir.path().join("merged");
    let merge = |input: &Path| {
        floecrack([
            "merge",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // A record that is not UTF-8, in a merge and in a resume.
    let binary = damaged("binary", &|d| {
        std::fs::write(d.join("floes/000001.json"), b"\xff\xfe").unwrap()
    });
    assert_input_error(&merge(&binary), &["000001.json", "not a floe record"]);
    let resume = tiny_ensemble_output(&binary);
    assert_input_error(&resume, &["000001.json"]);
    let missing = damaged("missing", &|d| {
        std::fs::remove_dir_all(d.join("floes")).unwrap()
    });
    assert_input_error(&merge(&missing), &["floes", "is missing"]);
    let file = damaged("file", &|d| {
        std::fs::remove_dir_all(d.join("floes")).unwrap();
        std::fs::write(d.join("floes"), "").unwrap();
    });
    assert_input_error(&merge(&file), &["floes", "not a folder"]);
    // Records floecrack cannot have written.
    let negative = damaged("negative", &|d| {
        let path = d.join("floes/000000.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut record: serde_json::Value = serde_json::from_str(&text).unwrap();
        record["critical_load"] = serde_json::json!(-5.0);
        record["fractured"] = serde_json::json!(true);
        std::fs::write(&path, record.to_string()).unwrap();
    });
    assert_input_error(&merge(&negative), &["critical_load = -5"]);
    let unbroken = damaged("unbroken", &|d| {
        let path = d.join("floes/000000.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut record: serde_json::Value = serde_json::from_str(&text).unwrap();
        record["critical_load"] = serde_json::json!(30000.0);
        record["fractured"] = serde_json::json!(false);
        std::fs::write(&path, record.to_string()).unwrap();
    });
    assert_input_error(&merge(&unbroken), &["fractured = false"]);
    // The same in results.csv, for report; and a damaged manifest.
    let table = damaged("table", &|d| {
        let path = d.join("results.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        let load = header.iter().position(|c| *c == "critical_load").unwrap();
        let mut fields: Vec<String> = lines[1].split(',').map(str::to_string).collect();
        fields[load] = "30000".to_string();
        lines[1] = fields.join(",");
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    });
    let report = |input: &Path, out: &Path| {
        floecrack([
            "report",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let rep = dir.path().join("rep");
    assert_input_error(
        &report(&table, &rep),
        &["results.csv line 2", "fractured = false"],
    );
    let manifest = damaged("manifest", &|d| {
        std::fs::write(d.join("ensemble.json"), "{").unwrap()
    });
    assert_input_error(&report(&manifest, &rep), &["ensemble.json"]);
    let a_file = dir.path().join("a-file");
    std::fs::write(&a_file, "").unwrap();
    assert_input_error(&report(&ens, &a_file), &["a-file", "not a folder"]);
    // The root folder is never an output folder.
    assert_input_error(&report(&ens, Path::new("/")), &["root folder"]);
    assert_input_error(
        &floecrack(["merge", ens.to_str().unwrap(), "--out", "/"]),
        &["root folder"],
    );
}
