//! The figure commands: `render` of a saved map against `map`'s own PNGs, `pose`, bad
//! input (clear errors listing the valid choices), and a machine without a GPU adapter.
//! GPU tests are skipped without an adapter, except under DELTASPACE_REQUIRE_GPU=1.

mod common;

use std::path::Path;
use std::process::{Command, Output};

/// Whether the GPU tests run here (an adapter exists); `false` has reported the skip, and
/// under DELTASPACE_REQUIRE_GPU=1 a missing adapter fails the test instead.
fn has_gpu() -> bool {
    common::or_skip(deltaspace_gpu::Renderer::new(None)).is_some()
}

fn deltaspace(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_deltaspace"));
    command.args(args);
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // The child's own, so that Mesa has one; this process's environment stays as it is.
        let dir = std::env::temp_dir().join("deltaspace-xdg");
        let _ = std::fs::create_dir_all(&dir);
        command.env("XDG_RUNTIME_DIR", dir);
    }
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("the binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn map_dir(dir: &Path, extra: &[&str]) {
    let out = dir.to_str().unwrap();
    let mut args = vec!["map", "--step", "10", "--size", "600x450", "--out", out];
    args.extend_from_slice(extra);
    let output = deltaspace(&args, &[]);
    assert!(output.status.success(), "{}", stderr(&output));
}

#[test]
fn render_of_a_saved_map_equals_the_maps_own_pngs() {
    if !has_gpu() {
        return;
    }
    let temp = tempfile::tempdir().unwrap();
    let (first, again, other) = (
        temp.path().join("map"),
        temp.path().join("again"),
        temp.path().join("t2"),
    );
    map_dir(&first, &[]);
    let render = |out: &Path, metric: &str| {
        let args = [
            "render",
            first.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--size",
            "600x450",
            "--metric",
            metric,
        ];
        deltaspace(&args, &[])
    };
    for (out, metric) in [(&again, "lci"), (&other, "t2")] {
        let output = render(out, metric);
        assert!(output.status.success(), "{}", stderr(&output));
    }
    for name in ["slice_xy.png", "slice_xz.png", "slice_yz.png", "view3d.png"] {
        let original = std::fs::read(first.join(name)).unwrap();
        assert_eq!(original, std::fs::read(again.join(name)).unwrap(), "{name}");
        assert_ne!(
            original,
            std::fs::read(other.join(name)).unwrap(),
            "{name} must differ for t2"
        );
    }
    // `render --out`'s figures are one set: a render that fails at its last figure (here
    // its path is a folder) replaces none of the earlier ones.
    std::fs::remove_file(again.join("view3d.png")).unwrap();
    std::fs::create_dir(again.join("view3d.png")).unwrap();
    let output = render(&again, "t2");
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("view3d.png: is a folder"),
        "{}",
        stderr(&output)
    );
    for name in ["slice_xy.png", "slice_xz.png", "slice_yz.png"] {
        let original = std::fs::read(first.join(name)).unwrap();
        assert_eq!(
            original,
            std::fs::read(again.join(name)).unwrap(),
            "{name} was replaced"
        );
    }
}

#[test]
fn the_pose_command_draws_violating_rods_red() {
    if !has_gpu() {
        return;
    }
    let temp = tempfile::tempdir().unwrap();
    let path = temp.path().join("pose.png");
    let args = [
        "pose",
        "--p",
        "100,50,470",
        "--size",
        "600x450",
        "--out",
        path.to_str().unwrap(),
    ];
    let output = deltaspace(&args, &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("above stroke_max"),
        "{}",
        stderr(&output)
    );
    let image = image::open(&path).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), (600, 450));
    let red = image
        .pixels()
        .filter(|p| p[0] > 150 && p[1] < 60 && p[2] < 60)
        .count();
    assert!(red > 50, "only {red} red pixels");
}

#[test]
fn bad_figure_options_are_refused_with_the_valid_choices() {
    let output = deltaspace(&["map", "--metric", "bogus"], &[]);
    assert_eq!(output.status.code(), Some(2));
    for choice in ["lci", "sigma_max", "t1", "t2", "ball_joint_deg", "reasons"] {
        assert!(stderr(&output).contains(choice), "{}", stderr(&output));
    }
    let temp = tempfile::tempdir().unwrap();
    let dir = temp.path().join("map");
    map_dir(&dir, &["--no-render", "--backend", "cpu"]);
    let dir = dir.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 5] = [
        (
            &["render", dir, "--z", "5000"],
            &["--z", "outside the map's z range"],
        ),
        (
            &["render", dir, "--pose", "0,200,0"],
            &["q2 = 200", "[0, 146.8]"],
        ),
        (&["render", dir, "--size", "10x10"], &["--size", "480x360"]),
        (&["pose", "--q", "-5,10,10"], &["q1 = -5", "[0, 146.8]"]),
        (
            &["render", "/nonexistent/deltaspace"],
            &["summary.json", "deltaspace map --out"],
        ),
    ];
    for (args, expected) in cases {
        let output = deltaspace(args, &[]);
        assert_eq!(
            output.status.code(),
            Some(1),
            "{args:?}: {}",
            stderr(&output)
        );
        for text in expected {
            assert!(
                stderr(&output).contains(text),
                "{args:?}: {}",
                stderr(&output)
            );
        }
    }
}

#[test]
fn without_an_adapter_map_skips_the_figures_and_render_says_why() {
    // No adapter of a backend this build lacks: the same as a machine without a GPU.
    let none = [("WGPU_BACKEND", "metal")];
    let temp = tempfile::tempdir().unwrap();
    let dir = temp.path().join("map");
    let output = deltaspace(
        &["map", "--step", "12", "--out", dir.to_str().unwrap()],
        &none,
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("figures skipped"),
        "{}",
        stderr(&output)
    );
    assert!(!dir.join("slice_xy.png").exists() && dir.join("summary.json").exists());
    for args in [vec!["render", dir.to_str().unwrap()], vec!["pose"]] {
        let output = deltaspace(&args, &none);
        assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
        assert!(
            stderr(&output).contains("drawn on the GPU"),
            "{}",
            stderr(&output)
        );
    }
}

#[test]
fn the_figure_options_do_not_clash_with_other_flags() {
    // clap's own checks (duplicate flags among them) run in the binary's unit test
    // `the_command_line_is_consistent`; this checks the help a user sees.
    let help = deltaspace(&["map", "--help"], &[]);
    let text = String::from_utf8_lossy(&help.stdout);
    for flag in [
        "--metric",
        "--z",
        "--pose",
        "--size",
        "--azimuth",
        "--elevation",
        "--no-render",
    ] {
        assert!(text.contains(flag), "map --help lacks {flag}");
    }
}

/// With `LP_NATIVE_VECTOR_WIDTH=512` (an AVX-512 host) llvmpipe computes but cannot draw (its
/// graphics pipelines crashed the process inside LLVM before `Renderer::on` refused it):
/// `map` writes every file but the figures, with a note, the same bytes as at 256 bits, and
/// `render` fails with an error naming the variable. Each width's shaders are cached in a
/// fresh folder of their own, since Mesa's cache key leaves the width out.
#[test]
fn at_512_bits_a_map_is_written_without_its_figures() {
    if !has_gpu() {
        return;
    }
    let llvmpipe = deltaspace_gpu::GpuContext::new(None)
        .is_ok_and(|ctx| ctx.adapter.name.starts_with("llvmpipe"));
    if !llvmpipe || !deltaspace_gpu::AdapterSummary::host_has_avx512() {
        eprintln!("skipped: needs llvmpipe on an AVX-512 host");
        return;
    }
    let temp = tempfile::tempdir().unwrap();
    let caches = [temp.path().join("mesa-512"), temp.path().join("mesa-256")];
    let [cache, cache_256] = caches.each_ref().map(|dir| dir.to_str().unwrap());
    let wide = [
        ("LP_NATIVE_VECTOR_WIDTH", "512"),
        ("MESA_SHADER_CACHE_DIR", cache),
    ];
    let narrow = [
        ("LP_NATIVE_VECTOR_WIDTH", "256"),
        ("MESA_SHADER_CACHE_DIR", cache_256),
    ];
    let (at_512, at_256) = (temp.path().join("512"), temp.path().join("256"));
    let args = |out: &Path| {
        let out = out.to_str().unwrap().to_string();
        ["map", "--step", "10", "--size", "600x450", "--out"]
            .map(String::from)
            .into_iter()
            .chain([out])
            .collect::<Vec<_>>()
    };
    let run = |out: &Path, env: &[(&str, &str)]| {
        let args = args(out);
        deltaspace(&args.iter().map(String::as_str).collect::<Vec<_>>(), env)
    };
    let output = run(&at_512, &wide);
    assert!(output.status.success(), "{}", stderr(&output));
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        stderr(&output)
    );
    assert!(
        said.contains("512 bits") && said.contains("cannot draw figures"),
        "{said}"
    );
    let output = run(&at_256, &narrow);
    assert!(output.status.success(), "{}", stderr(&output));
    let (wide_files, files_256) = (common::file_names(&at_512), common::file_names(&at_256));
    assert!(wide_files.iter().all(|name| !name.ends_with(".png")));
    assert!(files_256.iter().any(|name| name.ends_with(".png")));
    // Every other file the same, byte for byte (summary.json holds timings and the adapter).
    let data: Vec<_> = files_256
        .iter()
        .filter(|name| !name.ends_with(".png") && *name != "summary.json")
        .collect();
    assert!(data.len() >= 10, "{data:?}");
    for name in data {
        let read = |dir: &Path| std::fs::read(dir.join(name)).unwrap();
        assert!(read(&at_512) == read(&at_256), "{name} differs at 512 bits");
    }
    let output = deltaspace(
        &[
            "render",
            at_256.to_str().unwrap(),
            "--out",
            at_512.to_str().unwrap(),
        ],
        &wide,
    );
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("LP_NATIVE_VECTOR_WIDTH=512"),
        "{}",
        stderr(&output)
    );
}
