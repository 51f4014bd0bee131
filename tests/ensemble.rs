//! End-to-end tests of `floecrack ensemble`, `merge`, `sweep` and `report`: reproducibility
//! whatever the split of the work, nothing lost or doubled when a run is killed, refusal of
//! mixed results, and statistics checked against values worked out by hand.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

mod common;
use common::{command, floecrack};

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn ok(output: Output) -> Output {
    assert!(output.status.success(), "{}", text(&output));
    output
}

fn refused(output: Output, needle: &str) {
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains(needle), "`{needle}` not in: {stderr}");
}

/// Six random floes on a 40 x 40 mesh: under a second each, and all of them break.
const SAMPLES: &str = "6";
const COARSE: [&str; 4] = ["--set", "mesh.nx=40", "--set", "mesh.ny=40"];

fn ensemble(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "ensemble",
        "--samples",
        SAMPLES,
        "--seed",
        "11",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(&COARSE);
    args.extend_from_slice(extra);
    floecrack(&args)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `results.csv` without its `seconds` column (the one value that differs between runs).
fn without_seconds(csv: &str) -> String {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let drop = header.iter().position(|c| *c == "seconds").unwrap();
    let keep = |line: &str| {
        line.split(',')
            .enumerate()
            .filter(|(i, _)| *i != drop)
            .map(|(_, f)| f)
            .collect::<Vec<_>>()
            .join(",")
    };
    std::iter::once(keep(&header.join(",")))
        .chain(lines.map(keep))
        .collect::<Vec<_>>()
        .join("\n")
}

fn samples_column(csv: &str) -> Vec<u64> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// The reference: the ensemble run once, unsharded, two floes at a time.
fn reference() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, path) = DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("reference");
        ok(ensemble(&path, &["--jobs", "2"]));
        (dir, path)
    });
    path
}

#[test]
fn results_do_not_depend_on_repetition_threads_or_shards() {
    let reference = reference();
    let results = read(&reference.join("results.csv"));
    assert_eq!(samples_column(&results), vec![0, 1, 2, 3, 4, 5]);
    let header = results.lines().next().unwrap();
    assert_eq!(
        header,
        "sample,critical_load,fractured,fragments,crack_length,mean_thickness,min_thickness,alpha,most_vertical_height,most_vertical_sin,iterations,seconds"
    );
    // Random floes differ: not every floe has the same mean thickness.
    let thickness: std::collections::HashSet<&str> = results
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap())
        .collect();
    assert!(thickness.len() > 1, "{results}");

    let dir = tempfile::tempdir().unwrap();
    // The same command again, into a new folder, one floe at a time.
    let serial = dir.path().join("serial");
    ok(ensemble(&serial, &["--jobs", "1"]));
    assert_eq!(
        without_seconds(&read(&serial.join("results.csv"))),
        without_seconds(&results)
    );
    assert_eq!(
        read(&serial.join("segments.csv")),
        read(&reference.join("segments.csv"))
    );
    assert_eq!(
        read(&serial.join("ensemble.json")),
        read(&reference.join("ensemble.json"))
    );

    // The same command in the finished folder computes nothing and changes nothing.
    let finished = read(&serial.join("results.csv"));
    let again = ok(ensemble(&serial, &["--jobs", "2"]));
    assert!(text(&again).contains("0 computed now"), "{}", text(&again));
    assert_eq!(read(&serial.join("results.csv")), finished);

    // Two shards, merged, give the unsharded folder.
    let one = dir.path().join("shard-0");
    let two = dir.path().join("shard-1");
    ok(ensemble(&one, &["--shard", "1/2", "--jobs", "2"]));
    ok(ensemble(&two, &["--shard", "2/2", "--jobs", "2"]));
    assert_eq!(
        samples_column(&read(&one.join("results.csv"))),
        vec![0, 2, 4]
    );
    assert_eq!(
        samples_column(&read(&two.join("results.csv"))),
        vec![1, 3, 5]
    );
    let merged = dir.path().join("merged");
    ok(floecrack(&[
        "merge",
        one.to_str().unwrap(),
        two.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]));
    let merged_results = read(&merged.join("results.csv"));
    assert_eq!(without_seconds(&merged_results), without_seconds(&results));
    assert_eq!(
        read(&merged.join("segments.csv")),
        read(&reference.join("segments.csv"))
    );
    assert_eq!(
        read(&merged.join("ensemble.json")),
        read(&reference.join("ensemble.json"))
    );
    // The merged `seconds` are the ones each shard measured.
    let seconds = |csv: &str, sample: usize| {
        csv.lines()
            .nth(sample + 1)
            .unwrap()
            .rsplit(',')
            .next()
            .unwrap()
            .to_string()
    };
    let shard_one = read(&one.join("results.csv"));
    let shard_two = read(&two.join("results.csv"));
    assert_eq!(seconds(&merged_results, 0), seconds(&shard_one, 0));
    assert_eq!(seconds(&merged_results, 3), seconds(&shard_two, 1));

    // The merged folder is a complete ensemble folder: running into it computes nothing.
    let into_merged = ok(ensemble(&merged, &[]));
    assert!(text(&into_merged).contains("0 computed now"));

    // Refusals: a sample twice, samples missing, shards of different ensembles.
    let out = dir.path().join("bad-merge");
    let out = out.to_str().unwrap();
    refused(
        floecrack(&[
            "merge",
            one.to_str().unwrap(),
            serial.to_str().unwrap(),
            "--out",
            out,
        ]),
        "recorded both",
    );
    refused(
        floecrack(&["merge", one.to_str().unwrap(), "--out", out]),
        "3 of the 6 samples are in none of the folders (samples 1, 3, 5)",
    );
    let other = dir.path().join("other-seed");
    let mut args = vec![
        "ensemble",
        "--samples",
        SAMPLES,
        "--seed",
        "12",
        "--quiet",
        "--shard",
        "2/2",
        "--out",
    ];
    args.push(other.to_str().unwrap());
    args.extend_from_slice(&["--set", "mesh.nx=4", "--set", "mesh.ny=4"]);
    ok(floecrack(&args));
    refused(
        floecrack(&[
            "merge",
            one.to_str().unwrap(),
            other.to_str().unwrap(),
            "--out",
            out,
        ]),
        "config.mesh.nx = 40 vs 4",
    );
    assert!(!Path::new(out).join("results.csv").exists());
}

#[test]
fn a_killed_run_resumes_without_losing_or_doubling_a_floe() {
    let reference = reference();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("killed");
    let mut args: Vec<String> = [
        "ensemble",
        "--samples",
        SAMPLES,
        "--seed",
        "11",
        "--quiet",
        "--jobs",
        "1",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.push(out.to_str().unwrap().to_string());
    args.extend(COARSE.iter().map(|s| s.to_string()));
    let mut child = command(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let floes = out.join("floes");
    let records = |floes: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(floes)
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().to_string())
                    .filter(|n| n.ends_with(".json"))
                    .collect()
            })
            .unwrap_or_default();
        names.sort();
        names
    };
    let started = Instant::now();
    while records(&floes).is_empty() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no floe finished within a minute"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // SIGKILL: no chance to clean up; the next floe is half computed.
    child.kill().unwrap();
    child.wait().unwrap();
    let before = records(&floes);
    assert!(
        !before.is_empty() && before.len() < 6,
        "killed after {} floes: the test needs a run killed part-way",
        before.len()
    );
    let kept: Vec<String> = before.iter().map(|n| read(&floes.join(n))).collect();
    // What a kill during a record's write leaves behind: a partial temporary file.
    std::fs::write(
        floes.join("000005.json.tmp"),
        "{\"sample\": 5, \"critical_lo",
    )
    .unwrap();

    let resumed = ok(floecrack(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    assert!(
        text(&resumed).contains(&format!("{} from before", before.len())),
        "{}",
        text(&resumed)
    );
    let results = read(&out.join("results.csv"));
    assert_eq!(samples_column(&results), vec![0, 1, 2, 3, 4, 5]);
    assert_eq!(
        without_seconds(&results),
        without_seconds(&read(&reference.join("results.csv")))
    );
    assert_eq!(
        read(&out.join("segments.csv")),
        read(&reference.join("segments.csv"))
    );
    // The floes finished before the kill were kept as they were, not computed again.
    for (name, text) in before.iter().zip(&kept) {
        assert_eq!(&read(&floes.join(name)), text);
    }
    assert_eq!(records(&floes).len(), 6);
    assert!(!floes.join("000005.json.tmp").exists());
}

#[test]
fn a_folder_of_another_ensemble_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tiny");
    let tiny = |extra: &[&str]| {
        let mut args = vec![
            "ensemble",
            "--samples",
            "2",
            "--seed",
            "5",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "mesh.nx=6",
            "--set",
            "mesh.ny=6",
        ];
        args.extend_from_slice(extra);
        floecrack(&args)
    };
    ok(tiny(&[]));
    let results = read(&out.join("results.csv"));
    refused(tiny(&["--set", "mesh.nx=8"]), "config.mesh.nx = 6 vs 8");
    refused(
        tiny(&["--set", "material.toughness=20"]),
        "config.material.toughness",
    );
    refused(tiny(&["--shard", "1/2"]), "shard");
    refused(tiny(&["--variant", "most-vertical"]), "variant");
    let mut args = vec![
        "ensemble",
        "--samples",
        "3",
        "--seed",
        "5",
        "--quiet",
        "--out",
    ];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(&["--set", "mesh.nx=6", "--set", "mesh.ny=6"]);
    args[2] = "1";
    refused(floecrack(&args), "samples = 2 vs 1");
    args[4] = "6";
    args[2] = "2";
    refused(floecrack(&args), "seed = 5 vs 6");
    // Nothing was mixed in.
    assert_eq!(read(&out.join("results.csv")), results);

    // A copy of the tables without the per-floe records (as docs/paper-study is kept) is
    // not recomputed into.
    std::fs::remove_dir_all(out.join("floes")).unwrap();
    refused(tiny(&[]), "no floes/ folder");
    assert_eq!(read(&out.join("results.csv")), results);
    assert!(!out.join("floes").exists());

    // A folder with results but no manifest, bad arguments, bad configuration.
    let stray = dir.path().join("stray");
    std::fs::create_dir_all(&stray).unwrap();
    std::fs::write(stray.join("results.csv"), "sample\n").unwrap();
    let stray = stray.to_str().unwrap();
    refused(
        floecrack(&["ensemble", "--samples", "2", "--seed", "1", "--out", stray]),
        "no ensemble.json",
    );
    let fresh = dir.path().join("fresh");
    let fresh = fresh.to_str().unwrap();
    for (extra, needle) in [
        (vec!["--samples", "2", "--shard", "3/2"], "--shard 3/2"),
        (vec!["--samples", "0"], "--samples must be at least 1"),
        (
            vec!["--samples", "2", "--jobs", "0"],
            "--jobs must be at least 1",
        ),
        (vec!["--samples", "2", "--set", "mesh.nx=0"], "mesh.nx"),
        (
            vec![
                "--samples",
                "2",
                "--variant",
                "most-vertical",
                "--set",
                "thickness.kind=uniform",
            ],
            "most-vertical needs",
        ),
    ] {
        let mut args = vec!["ensemble", "--seed", "1", "--out", fresh];
        args.extend_from_slice(&extra);
        refused(floecrack(&args), needle);
    }
    assert!(!Path::new(fresh).join("results.csv").exists());
}

#[test]
fn report_statistics_match_a_table_worked_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    // Four broken floes and one unbroken. Mean thickness x = (1, 2, 3, 4) m against critical
    // loads y = (10, 30, 20, 40) kN/m: deviations (−1.5, −0.5, 0.5, 1.5) and (−15, 5, −5,
    // 15) kN/m, Σdxdy = 40, Σdx² = 5, Σdy² = 500, so r = 40/√2500 = 0.8. With n − 2 = 2
    // degrees of freedom the t distribution's CDF is 1/2 + t/(2√(2 + t²)), which turns the
    // two-sided p-value of t = r√(2/(1 − r²)) into exactly 1 − |r| = 0.2.
    // α = (0.4, 0.1, 0.3, 0.2): deviations (0.15, −0.15, 0.05, −0.05), Σdαdy = −4,
    // Σdα² = 0.05, so r = −4/√(0.05 · 500) = −0.8 and p = 0.2 again. The unbroken floe,
    // with its outlying thickness, would change both if it were counted.
    let csv = "\
sample,critical_load,fractured,mean_thickness,min_thickness,alpha,most_vertical_height,most_vertical_sin,iterations,seconds,critical_load_most_vertical
0,10000,true,1,0.1,0.4,0.1,0.9,100,1,15000
1,30000,true,2,0.1,0.1,0.2,0.9,100,1,30000
2,20000,true,3,0.1,0.3,0.3,0.9,100,1,
3,40000,true,4,0.1,0.2,0.4,0.9,100,1,45000
4,,false,9,0.1,0.9,0.5,0.9,100,1,
";
    std::fs::write(dir.path().join("results.csv"), csv).unwrap();
    let sweep = dir.path().join("sweep.csv");
    std::fs::write(
        &sweep,
        "height,critical_load,fractured,mean_thickness,min_thickness,iterations,seconds\n0,5000,true,1,0.001,1,1\n0.5,35000,true,1,0.5,1,1\n1,,false,1,1,1,1\n",
    )
    .unwrap();
    let d = dir.path().to_str().unwrap();
    ok(floecrack(&[
        "report",
        d,
        "--sweep",
        sweep.to_str().unwrap(),
    ]));
    let stats: Value = serde_json::from_str(&read(&dir.path().join("stats.json"))).unwrap();
    assert_eq!(stats["n"], 5);
    assert_eq!(stats["n_fractured"], 4);
    assert_eq!(stats["n_unbroken"], 1);
    let c = &stats["correlations"];
    let close = |v: &Value, expected: f64, tol: f64| {
        let v = v.as_f64().unwrap();
        assert!((v - expected).abs() < tol, "{v} vs {expected}");
    };
    close(&c["mean_thickness"]["r"], 0.8, 1e-14);
    close(&c["mean_thickness"]["p_value"], 0.2, 1e-12);
    close(
        &c["mean_thickness"]["t"],
        0.8 * (2.0f64 / 0.36).sqrt(),
        1e-12,
    );
    assert_eq!(c["mean_thickness"]["n"], 4);
    close(&c["alpha"]["r"], -0.8, 1e-13);
    close(&c["alpha"]["p_value"], 0.2, 1e-12);
    let load = &stats["critical_load"];
    close(&load["mean"], 25000.0, 1e-9);
    close(&load["min"], 10000.0, 1e-9);
    close(&load["max"], 40000.0, 1e-9);
    // Type 7 quantiles of (10, 20, 30, 40): the median is 25, the 5 % quantile at position
    // 3 · 0.05 = 0.15 is 10 + 0.15 · 10 = 11.5 kN/m.
    let quantile = |p: f64| {
        load["quantiles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|q| q["percent"].as_f64() == Some(p))
            .map(|q| q["value"].as_f64().unwrap())
            .unwrap()
    };
    assert!((quantile(50.0) - 25000.0).abs() < 1e-9);
    assert!((quantile(5.0) - 11500.0).abs() < 1e-9);
    // Changes with only the most vertical segment: +5, 0, +5 kN/m (floe 2 unbroken alone).
    let mv = &stats["most_vertical_change"];
    assert_eq!(mv["n"], 3);
    assert_eq!(mv["n_unbroken_alone"], 1);
    assert_eq!(
        (mv["n_increase"].clone(), mv["n_equal"].clone()),
        (2.into(), 1.into())
    );
    for name in [
        "histogram.png",
        "scatter_thickness_alpha.png",
        "critical_vs_thickness.png",
        "critical_vs_alpha.png",
        "most_vertical.png",
    ] {
        let bytes = std::fs::read(dir.path().join(name)).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{name} is not a PNG"
        );
    }
    // Each file is written to `<name>.tmp` and renamed; none is left behind.
    for entry in std::fs::read_dir(dir.path()).unwrap() {
        let name = entry.unwrap().file_name();
        assert!(!name.to_string_lossy().ends_with(".tmp"), "{name:?} left");
    }

    // A malformed table is bad input, named by file, line and column.
    std::fs::write(
        dir.path().join("results.csv"),
        csv.replace("3,40000", "3,4e4x"),
    )
    .unwrap();
    refused(floecrack(&["report", d]), "line 5: column `critical_load`");
    refused(
        floecrack(&["report", dir.path().join("none").to_str().unwrap()]),
        "cannot read",
    );
}

#[test]
fn the_line_height_sweep_rises_to_the_uniform_floe() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    ok(floecrack(&[
        "sweep",
        "line-height",
        "--heights",
        "0.2:1:0.4",
        "--quiet",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "mesh.nx=40",
        "--set",
        "mesh.ny=40",
    ]));
    let csv = read(&out.join("sweep.csv"));
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let heights: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(heights, ["0.2", "0.6", "1"]);
    let loads: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    // A thicker line is stronger ice everywhere (h is pointwise larger), so the critical load
    // does not fall with H.
    assert!(loads.windows(2).all(|w| w[0] <= w[1]), "{loads:?}");
    // A line as thick as the intact ice (H = h0 = 1 m) leaves h ≡ h0: the uniform floe.
    let uniform = dir.path().join("uniform");
    ok(floecrack(&[
        "run",
        "--quiet",
        "--out",
        uniform.to_str().unwrap(),
        "--set",
        "mesh.nx=40",
        "--set",
        "mesh.ny=40",
    ]));
    let summary: Value = serde_json::from_str(&read(&uniform.join("summary.json"))).unwrap();
    assert_eq!(summary["critical_load"].as_f64(), Some(loads[2]));
    assert!(
        loads[0] < loads[2],
        "a 0.2 m line must weaken the floe: {loads:?}"
    );

    for bad in ["0:1", "1:0:0.1", "0:1:0", "x:1:0.1", "-1:1:0.5"] {
        let o = dir.path().join("bad");
        refused(
            floecrack(&[
                "sweep",
                "line-height",
                "--heights",
                bad,
                "--out",
                o.to_str().unwrap(),
            ]),
            "START:STOP:STEP",
        );
        assert!(!o.join("sweep.csv").exists());
    }
}

#[test]
fn the_most_vertical_variant_equals_a_run_with_that_segment_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("variant");
    ok(floecrack(&[
        "ensemble",
        "--samples",
        "2",
        "--seed",
        "4",
        "--quiet",
        "--variant",
        "most-vertical",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "mesh.nx=30",
        "--set",
        "mesh.ny=30",
    ]));
    let results = read(&out.join("results.csv"));
    assert!(
        results
            .lines()
            .next()
            .unwrap()
            .ends_with(",seconds,critical_load_most_vertical")
    );
    let record: Value = serde_json::from_str(&read(&out.join("floes/000001.json"))).unwrap();
    let k = record["most_vertical_segment"].as_u64().unwrap() as usize;
    let segments = record["segments"].as_array().unwrap();
    let seg = &segments[k];
    // It is the segment of largest |sin θ|.
    let sin = |s: &Value| s["angle"].as_f64().unwrap().to_radians().sin().abs();
    assert!(segments.iter().all(|s| sin(s) <= sin(seg) + 1e-12));
    assert_eq!(record["most_vertical_height"], seg["height"]);
    // The same floe with that segment alone, set up by hand (serde_json writes floats in
    // shortest round-trip form, so the TOML holds the exact endpoints).
    let config = dir.path().join("one-segment.toml");
    std::fs::write(
        &config,
        format!(
            "[mesh]\nnx = 30\nny = 30\n[thickness]\nkind = \"segments\"\n[[thickness.segments]]\na = {}\nb = {}\nheight = {}\n",
            seg["a"], seg["b"], seg["height"]
        ),
    )
    .unwrap();
    let single = dir.path().join("single");
    ok(floecrack(&[
        "run",
        config.to_str().unwrap(),
        "--quiet",
        "--out",
        single.to_str().unwrap(),
    ]));
    let summary: Value = serde_json::from_str(&read(&single.join("summary.json"))).unwrap();
    let row = results.lines().nth(2).unwrap();
    let expected = summary["critical_load"].as_f64().unwrap();
    assert_eq!(
        row.rsplit(',').next().unwrap().parse::<f64>().unwrap(),
        expected
    );
    assert_eq!(
        record["most_vertical"]["critical_load"].as_f64(),
        Some(expected)
    );
}

/// A CSV column by name, as text.
fn column<'a>(csv: &'a str, name: &str) -> Vec<&'a str> {
    let mut lines = csv.lines();
    let k = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines.map(|l| l.split(',').nth(k).unwrap()).collect()
}

#[test]
fn fragments_and_crack_lengths_are_recorded_per_floe() {
    // The fragments test stops each floe when its crack separates it, so a broken floe has
    // at least two pieces and a crack between them; one that holds is one piece.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fragments");
    ok(ensemble(
        &out,
        &["--jobs", "2", "--set", "fracture.test=\"fragments\""],
    ));
    let results = read(&out.join("results.csv"));
    let fractured = column(&results, "fractured");
    let fragments = column(&results, "fragments");
    let crack = column(&results, "crack_length");
    assert!(fractured.contains(&"true"), "{results}");
    for k in 0..fractured.len() {
        let n: usize = fragments[k].parse().unwrap();
        let length: f64 = crack[k].parse().unwrap();
        if fractured[k] == "true" {
            // A crack across the 1 km floe is at least ~1 km long; > 0 is all that holds
            // for any floe (a crack may cut a corner), so assert that and a piece count.
            assert!(n >= 2 && length > 0.0, "row {k}: {results}");
        } else {
            assert_eq!(n, 1, "row {k}: {results}");
        }
        // The record has the pieces' areas, which tile the 1 km × 1 km floe: their sum is
        // its area up to the rounding of adding a few hundred triangle areas (1e-12).
        let record: Value =
            serde_json::from_str(&read(&out.join(format!("floes/{k:06}.json")))).unwrap();
        let areas: Vec<f64> = record["fragment_areas"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_f64().unwrap())
            .collect();
        assert_eq!(areas.len(), n);
        assert_eq!(record["fragments"].as_u64(), Some(n as u64));
        let total: f64 = areas.iter().sum();
        assert!((total - 1e6).abs() <= 1e-12 * 1e6, "{total}");
    }
}

/// Raising `--samples` on a folder of the same ensemble computes only the new floes, and the
/// folder then equals a fresh run of the larger ensemble (floe i depends on the seed and i
/// alone).
#[test]
fn an_ensemble_grows_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &Path, samples: &str| {
        ok(floecrack(&[
            "ensemble",
            "--samples",
            samples,
            "--seed",
            "5",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "mesh.nx=6",
            "--set",
            "mesh.ny=6",
        ]))
    };
    let grown = dir.path().join("grown");
    run(&grown, "2");
    let output = run(&grown, "3");
    let said = String::from_utf8_lossy(&output.stdout).to_string();
    assert!(
        said.contains("3/3 floes recorded (1 computed now") && said.contains("2 from before"),
        "{said}"
    );
    let fresh = dir.path().join("fresh");
    run(&fresh, "3");
    assert_eq!(
        without_seconds(&read(&grown.join("results.csv"))),
        without_seconds(&read(&fresh.join("results.csv")))
    );
    assert_eq!(
        read(&grown.join("ensemble.json")),
        read(&fresh.join("ensemble.json"))
    );
}
