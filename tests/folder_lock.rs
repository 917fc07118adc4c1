//! The folder lock of map, traj and render (crates/map/src/swap.rs), and the robot folder a
//! trajectory makes, which a later map replaces keeping traj/.

mod common;
mod folder_common;

use std::path::Path;
use std::process::Output;

use deltaspace_map::{lock_folder, LockMode, MARKER};

use common::{ok, stderr};
use folder_common::{cpu_map, names, path_str};

/// Issue "Hardening" 4: every command that writes into a robot's folder takes its lock:
/// `map` and `render` exclusively, `traj` shared (it runs beside another shared holder).
#[test]
fn map_traj_and_render_take_the_folder_lock() {
    let temp = tempfile::tempdir().unwrap();
    let out = temp.path().join("robot");
    ok(&cpu_map(&out, &["--step", "12"]));
    let before = names(&out);
    let waypoints = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed-pick.toml");
    let traj_out = out.join("traj");
    let traj = || {
        common::deltaspace(&[
            "traj",
            "--waypoints",
            path_str(&waypoints),
            "--dt",
            "0.01",
            "--out",
            path_str(&traj_out),
        ])
    };
    let message = format!("another deltaspace run is writing {}", out.display());
    let refused = |output: Output, what: &str| {
        assert!(!output.status.success(), "{what} ran under another's lock");
        assert!(
            stderr(&output).contains(&message),
            "{what}: {}",
            stderr(&output)
        );
    };
    {
        let _held = lock_folder(&out, &out, LockMode::Exclusive).unwrap();
        refused(cpu_map(&out, &["--step", "12"]), "map");
        refused(traj(), "traj");
        refused(common::deltaspace(&["render", path_str(&out)]), "render");
        assert_eq!(names(&out), before);
    }
    {
        let _held = lock_folder(&out, &out, LockMode::Shared).unwrap();
        refused(cpu_map(&out, &["--step", "12"]), "map");
        ok(&traj());
        assert!(traj_out.join("report.json").is_file());
    }
    // Unlocked again: the map replaces the folder and keeps traj/.
    ok(&cpu_map(&out, &["--step", "12", "--summary-only"]));
    assert!(traj_out.join("report.json").is_file());
}

/// `traj` into a new robot folder marks it, so that a later map replaces it and keeps traj/.
#[test]
fn a_map_after_traj_keeps_the_trajectory() {
    let temp = tempfile::tempdir().unwrap();
    let waypoints = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed-pick.toml");
    common::run_cli(
        temp.path(),
        &["traj", "--waypoints", path_str(&waypoints), "--dt", "0.01"],
        "",
    )
    .assert_exit(0, &[]);
    let folder = temp.path().join("deltaspace-out/igus-delta-360");
    assert!(folder.join(MARKER).is_file());
    common::run_cli(
        temp.path(),
        &["map", "--backend", "cpu", "--step", "12", "--summary-only"],
        "",
    )
    .assert_exit(0, &[]);
    assert!(folder.join("traj/report.json").is_file() && folder.join("summary.json").is_file());
}
