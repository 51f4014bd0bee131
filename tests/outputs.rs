//! End-to-end tests of what `floecrack run` and `floecrack gallery` write for people to
//! look at: the PNG pictures, the per-step VTU series and its PVD collection, the gallery;
//! and the exit status and message of the gallery's bad input.

use floecrack::plot::figures::{phase_colour, thickness_colour};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

mod common;
mod vtu_reader;
use common::{SMALL_RAMP, floecrack};
use vtu_reader::{CELL_FIELDS, POINT_FIELDS};

fn succeeds(output: &Output) {
    assert!(
        output.status.success(),
        "status {:?}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A small random floe under tension: one load step, a fraction of a second.
const TENSION: [&str; 8] = [
    "--set",
    "mesh.nx=20",
    "--set",
    "mesh.ny=20",
    "--set",
    "thickness.kind=dfn",
    "--set",
    "loading.kind=tension",
];

fn run_into(out: &Path, base: &[&str], extra: &[&str]) -> Output {
    let mut args = vec!["run", "--quiet", "--out", out.to_str().expect("utf-8 path")];
    args.extend_from_slice(base);
    args.extend_from_slice(extra);
    floecrack(&args)
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("valid JSON")
}

/// A decoded PNG: width, height and RGB pixels.
fn read_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG header");
    let mut buffer = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buffer).expect("PNG image data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let pixels = buffer[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, pixels)
}

fn count(pixels: &[[u8; 3]], colour: plotters::style::RGBColor) -> usize {
    pixels
        .iter()
        .filter(|p| **p == [colour.0, colour.1, colour.2])
        .count()
}

#[test]
fn step_series_reads_back_and_its_collection_lists_every_step_by_load() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("ramp");
    // Without the settled crack, whose state (fields.vtu) is not one of the load steps.
    succeeds(&run_into(
        &out,
        &SMALL_RAMP,
        &["--fields", "steps", "--set", "fracture.settle=false"],
    ));
    let summary = read_json(&out.join("summary.json"));
    let steps = summary["steps"].as_array().expect("steps");
    let loads: Vec<f64> = steps
        .iter()
        .map(|s| s["load"].as_f64().expect("a traction ramp has loads"))
        .collect();
    assert!(loads.len() >= 2, "{loads:?}");
    assert_eq!(summary["fractured"], true);

    let text = std::fs::read_to_string(out.join("steps.pvd")).expect("steps.pvd");
    let xml = roxmltree::Document::parse(&text).expect("steps.pvd is well-formed XML");
    let root = xml.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("Collection"));
    let datasets: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("DataSet"))
        .collect();
    assert_eq!(datasets.len(), loads.len());
    for (k, (d, load)) in datasets.iter().zip(&loads).enumerate() {
        let timestep: f64 = d
            .attribute("timestep")
            .expect("timestep")
            .parse()
            .expect("a number");
        assert_eq!(timestep, *load);
        let file = d.attribute("file").expect("file");
        assert_eq!(file, format!("steps/step-{:04}.vtu", k + 1));
        assert!(
            out.join(file).is_file(),
            "steps.pvd lists {file}, which is missing"
        );
        // Each step file holds the state its summary step describes: the phase range to the
        // bit (the summary's floats round-trip).
        let vtu = vtu_reader::read(&out.join(file));
        assert_eq!((vtu.points, vtu.cells), (441, 800));
        assert_eq!(vtu.point_layout(), POINT_FIELDS);
        assert_eq!(vtu.cell_layout(), CELL_FIELDS);
        let s = &vtu.point("s").values;
        let range = (
            s.iter().copied().fold(f64::INFINITY, f64::min),
            s.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        let step = &steps[k];
        assert_eq!(
            range,
            (
                step["min_phase"].as_f64().expect("min_phase"),
                step["max_phase"].as_f64().expect("max_phase")
            ),
            "{file}"
        );
    }
    // No stray step files, and the last step is the final state of fields.vtu, to the bit.
    let files = std::fs::read_dir(out.join("steps"))
        .expect("steps/")
        .count();
    assert_eq!(files, loads.len());
    let last = datasets
        .last()
        .and_then(|d| d.attribute("file"))
        .expect("a step");
    let last = vtu_reader::read(&out.join(last));
    let last_final = vtu_reader::read(&out.join("fields.vtu"));
    for name in ["u", "s", "h"] {
        assert_eq!(
            last.point(name).values,
            last_final.point(name).values,
            "{name}"
        );
    }
}

#[test]
fn pictures_are_png_images_of_the_fields() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("ramp");
    succeeds(&run_into(&out, &SMALL_RAMP, &["--fields", "none"]));
    for name in ["thickness.png", "phase.png", "ramp.png"] {
        let (w, h, pixels) = read_png(&out.join(name));
        assert_eq!((w, h), (800, 700), "{name}");
        // Not blank: a picture with axes, text and a colour bar has many colours.
        let mut colours = pixels.clone();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 50, "{name}: {} colours", colours.len());
    }
    // The rasterised fields use the documented colours: the intact ice (h = 1 m, most of a
    // random floe) and the crack (s ≤ 0 takes the end colour exactly) both show.
    let (_, _, thickness) = read_png(&out.join("thickness.png"));
    assert!(count(&thickness, thickness_colour(1.0, 1.0)) > 10_000);
    let (_, _, phase) = read_png(&out.join("phase.png"));
    assert!(count(&phase, phase_colour(0.0)) > 100);
    // Displacement loading has no ramp to draw.
    let out = dir.path().join("tension");
    succeeds(&run_into(&out, &TENSION, &["--fields", "none"]));
    assert!(out.join("phase.png").is_file() && !out.join("ramp.png").exists());
}

#[test]
fn fields_option_decides_which_vtu_files_a_run_leaves() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("run");
    let vtu_files = |out: &Path| {
        (
            out.join("fields.vtu").exists(),
            out.join("steps.pvd").exists(),
            out.join("steps").exists(),
        )
    };
    succeeds(&run_into(&out, &TENSION, &["--fields", "steps"]));
    assert_eq!(vtu_files(&out), (true, true, true));
    // A later run into the same folder leaves no file of the earlier one behind.
    succeeds(&run_into(&out, &TENSION, &["--fields", "none"]));
    assert_eq!(vtu_files(&out), (false, false, false));
    assert!(out.join("summary.json").is_file() && out.join("phase.png").is_file());
    succeeds(&run_into(&out, &TENSION, &[]));
    assert_eq!(vtu_files(&out), (true, false, false));
    let bad = run_into(&out, &TENSION, &["--fields", "all"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// `v` without its measured times (`seconds`, and the solver's `timings`), which vary from
/// run to run.
fn without_seconds(mut v: Value) -> Value {
    match &mut v {
        Value::Object(map) => {
            map.remove("seconds");
            map.remove("timings");
            for value in map.values_mut() {
                *value = without_seconds(value.take());
            }
        }
        Value::Array(items) => {
            for value in items.iter_mut() {
                *value = without_seconds(value.take());
            }
        }
        _ => {}
    }
    v
}

#[test]
fn gallery_runs_one_floe_per_seed_into_its_folder_and_draws_them_side_by_side() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let gallery = |out: &Path, jobs: &str| {
        let mut args = vec![
            "gallery",
            "--seeds",
            "2,1",
            "--jobs",
            jobs,
            "--fields",
            "none",
            "--out",
            out.to_str().expect("utf-8 path"),
        ];
        args.extend_from_slice(&TENSION);
        floecrack(&args)
    };
    let out = dir.path().join("gallery");
    let result = gallery(&out, "2");
    succeeds(&result);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("seed 2: ") && stdout.contains("gallery of 2 floes"));
    // Two columns of 420 px panels and a colour-bar strip; a title and two rows.
    let (w, h, _) = read_png(&out.join("gallery.png"));
    assert_eq!((w, h), (2 * 420 + 110, 44 + 2 * 420));
    let summary = read_json(&out.join("gallery.json"));
    let seeds: Vec<u64> = summary["floes"]
        .as_array()
        .expect("floes")
        .iter()
        .map(|f| f["seed"].as_u64().expect("a seed"))
        .collect();
    assert_eq!(seeds, [2, 1]);
    assert_eq!(summary["jobs"], 2);
    // Each member is exactly the floe `floecrack run` makes with that seed.
    let single = dir.path().join("single");
    succeeds(&run_into(&single, &TENSION, &["--set", "thickness.seed=1"]));
    assert_eq!(
        without_seconds(read_json(&out.join("seed-1/summary.json"))),
        without_seconds(read_json(&single.join("summary.json")))
    );
    for file in ["config.toml", "thickness.png", "phase.png"] {
        assert!(out.join("seed-2").join(file).is_file(), "seed-2/{file}");
    }
    let config = std::fs::read_to_string(out.join("seed-2/config.toml")).expect("config");
    assert!(config.contains("seed = 2"), "{config}");
    // One floe at a time gives the same floes: each floe's numerics are single-threaded.
    let serial = dir.path().join("serial");
    succeeds(&gallery(&serial, "1"));
    let mut a = without_seconds(read_json(&out.join("gallery.json")));
    let mut b = without_seconds(read_json(&serial.join("gallery.json")));
    a["jobs"] = Value::Null;
    b["jobs"] = Value::Null;
    assert_eq!(a, b);
}

#[test]
fn gallery_refuses_bad_input_with_status_2_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let blocker = dir.path().join("a-file");
    std::fs::write(&blocker, b"").expect("a plain file");
    let unwritable = blocker.join("gallery");
    let out = dir.path().join("out");
    let out = out.to_str().expect("utf-8 path");
    let cases: [(&[&str], &str); 7] = [
        (&["--seeds", "", "--out", out], "list of seeds is empty"),
        (&["--seeds", "1,x", "--out", out], "`x` is not a seed"),
        (&["--seeds", "1,-2", "--out", out], "`-2` is not a seed"),
        (&["--seeds", "3,3", "--out", out], "seed 3 is given twice"),
        (
            &[
                "--seeds",
                "1",
                "--set",
                "thickness.kind=uniform",
                "--out",
                out,
            ],
            "thickness.kind is `uniform`",
        ),
        (
            &["--seeds", "1", "--jobs", "0", "--out", out],
            "--jobs must be at least 1",
        ),
        (
            &[
                "--seeds",
                "1",
                "--out",
                unwritable.to_str().expect("utf-8 path"),
            ],
            "cannot write",
        ),
    ];
    for (args, message) in cases {
        let mut all = vec!["gallery"];
        all.extend_from_slice(args);
        let result = floecrack(&all);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!Path::new(out).join("gallery.json").exists());
        assert!(!Path::new(out).join("seed-1").exists());
    }
    // `run` refuses an output folder that cannot be written in the same way.
    let result = floecrack(&["run", "--out", unwritable.to_str().expect("utf-8 path")]);
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("cannot write"));
}
