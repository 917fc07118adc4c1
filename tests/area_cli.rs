//! `map --area` from the command line: the summary's area and its polygon form, the text
//! report, bad footprints refused with the file, the line and the value, and the figures'
//! outline (the search itself: tests/area.rs).

mod common;

use std::path::Path;

use deltaspace_map::Summary;
use serde_json::Value;

use common::{deltaspace, ok, stderr};

/// `map --backend cpu --step 8 --json --no-render` with `extra` into a new folder.
fn cpu_map(extra: &[&str]) -> std::process::Output {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let args = [
        &[
            "map",
            "--backend",
            "cpu",
            "--step",
            "8",
            "--json",
            "--no-render",
            "--out",
            out.to_str().unwrap(),
        ][..],
        extra,
    ]
    .concat();
    deltaspace(&args)
}

fn area_json(extra: &[&str]) -> Value {
    let json: Value = serde_json::from_str(&ok(&cpu_map(extra))).unwrap();
    json["area"].clone()
}

#[test]
fn the_summary_reports_the_area_and_a_polygon_equals_its_rect() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("square.csv");
    std::fs::write(&file, "x,y\n-60,-60\n60,-60\n60,60\n-60,60\n").unwrap();
    let square = area_json(&["--area", "rect:120×120"]);
    assert_eq!(square["kind"], "rect");
    assert_eq!(square["width_mm"], 120.0);
    assert_eq!(square["fitted"], false);
    assert!(square["height_mm"].as_f64().unwrap() > 0.0, "{square}");
    let polygon = area_json(&["--area", &format!("polygon:{}", file.display())]);
    assert_eq!(polygon["kind"], "polygon");
    assert_eq!(polygon["vertices_mm"][2], serde_json::json!([60.0, 60.0]));
    for key in [
        "height_mm",
        "z_top_mm",
        "z_bottom_mm",
        "x_mm",
        "y_mm",
        "rotation_deg",
    ] {
        assert_eq!(polygon[key], square[key], "{key}");
    }
    let fitted = area_json(&["--area", "rect:120x120", "--area-fit"]);
    assert_eq!(fitted["fitted"], true);
    assert!(fitted["height_mm"].as_f64() >= square["height_mm"].as_f64());
    assert_eq!(fitted["search"]["offset_step_mm"], 8.0);
    assert_eq!(fitted["search"]["rotation_step_deg"], 1.0);
    // No area asked, none reported; and an older summary without one still reads.
    let plain: Value = serde_json::from_str(&ok(&cpu_map(&[]))).unwrap();
    assert!(plain.get("area").is_none());
    let old: Summary = serde_json::from_value(plain).unwrap();
    assert_eq!(old.area, None);
    // The text report says it.
    let text = ok(&deltaspace(&[
        "map",
        "--backend",
        "cpu",
        "--step",
        "8",
        "--no-render",
        "--area",
        "rect:120x120",
        "--out",
        dir.path().join("text").to_str().unwrap(),
    ]));
    assert!(
        text.contains("working area rect 120×120 mm (centred): "),
        "{text}"
    );
}

/// `map --area` with `extra` fails with exit code 1 and a message holding `needles`.
fn refused(extra: &[&str], needles: &[&str]) {
    let output = cpu_map(extra);
    assert_eq!(
        output.status.code(),
        Some(1),
        "{extra:?}: {}",
        stderr(&output)
    );
    let message = stderr(&output);
    for needle in needles {
        assert!(
            message.contains(needle),
            "{extra:?}: '{needle}' not in {message}"
        );
    }
}

fn polygon_file(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    format!("polygon:{}", path.display())
}

#[test]
fn bad_areas_are_refused_with_the_file_the_line_and_the_value() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "two.csv",
            "x,y\n0,0\n10,0\n",
            &["two.csv", "2 vertices", "accepted 3"],
        ),
        (
            "word.csv",
            "0,0\n10,zero\n10,10\n",
            &["word.csv:2", "y = 'zero'"],
        ),
        (
            "nan.csv",
            "0,0\n10,0\nNaN,10\n",
            &["nan.csv:3", "x = 'NaN'", "finite"],
        ),
        (
            "bowtie.csv",
            "0,0\n10,10\n10,0\n0,10\n",
            &["bowtie.csv:3", "simple polygon"],
        ),
        (
            "flat.csv",
            "0,0\n5,5\n10,10\n",
            &["flat.csv", "non-zero area"],
        ),
    ];
    for (name, text, needles) in cases {
        refused(&["--area", &polygon_file(dir.path(), name, text)], needles);
    }
    refused(
        &["--area", "polygon:/no/such/file.csv"],
        &["/no/such/file.csv"],
    );
    refused(
        &["--area", "rect:0x50"],
        &["--area rect:0x50", "accepted rect:WxD"],
    );
    refused(&["--area", "disc:50"], &["--area disc:50", "polygon:FILE"]);
    refused(
        &["--area", "rect:100x50", "--summary-only"],
        &["--area", "summary-only", "per-sample reachability"],
    );
}

#[test]
fn figures_outline_the_area_and_are_unchanged_without_one() {
    if common::or_skip(deltaspace_gpu::Renderer::new(None)).is_none() {
        return;
    }
    let temp = tempfile::tempdir().unwrap();
    let folder = |name: &str| temp.path().join(name);
    let map = |out: &Path, extra: &[&str]| {
        let args = [
            &[
                "map",
                "--backend",
                "cpu",
                "--step",
                "10",
                "--size",
                "600x450",
                "--out",
                out.to_str().unwrap(),
            ][..],
            extra,
        ]
        .concat();
        ok(&deltaspace(&args));
    };
    let area = ["--area", "rect:200x120", "--area-fit"];
    map(&folder("area"), &area);
    map(&folder("again"), &area);
    map(&folder("plain"), &[]);
    // The area's map without its area, drawn again: the plain map's figures, byte for byte.
    let stripped = folder("stripped");
    std::fs::create_dir(&stripped).unwrap();
    for entry in std::fs::read_dir(folder("area")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), stripped.join(entry.file_name())).unwrap();
    }
    let summary_path = stripped.join("summary.json");
    let mut summary: Value =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).unwrap()).unwrap();
    assert!(
        summary["area"]["height_mm"].as_f64().unwrap() > 0.0,
        "{}",
        summary["area"]
    );
    summary.as_object_mut().unwrap().remove("area");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).unwrap(),
    )
    .unwrap();
    ok(&deltaspace(&[
        "render",
        stripped.to_str().unwrap(),
        "--out",
        folder("redrawn").to_str().unwrap(),
        "--size",
        "600x450",
        "--metric",
        "lci",
    ]));
    for name in ["slice_xy.png", "slice_xz.png", "slice_yz.png"] {
        let read = |dir: &str| std::fs::read(folder(dir).join(name)).unwrap();
        assert_eq!(read("area"), read("again"), "{name} is not deterministic");
        assert_ne!(read("area"), read("plain"), "{name} does not show the area");
        assert_eq!(
            read("redrawn"),
            read("plain"),
            "{name} without an area changed"
        );
    }
}
