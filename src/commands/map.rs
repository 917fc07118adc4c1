//! `deltaspace map`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use deltaspace_map::firmware::{Firmware, FirmwareRequest, FirmwareSettings};
use deltaspace_map::jobs::{run_map, MapRequest};
use deltaspace_map::mesh::{MeshFormat, MeshRequest};
use deltaspace_map::{Backend, Summary, Thresholds};
use deltaspace_model::PresetFacts;

use super::print_json;
use crate::args::{parse_backend, parse_box, AdapterArg, FigureArgs, RobotArg};
use crate::errors::CommandError;
use crate::progress::Bar;

pub const MAP_HELP: &str = "Map the workspace on a regular grid (x fastest, then y, then z). \
Frame: origin at the centre of the base plane, z points DOWN, mm. Writes summary.json, layers.csv, \
workspace.vti (ParaView) and one .npy per array (NumPy, shape (nz, ny, nx)) into --out. \
A sample is reachable when every leg has a real IK root inside [stroke_min, stroke_max], the \
ball-joint cone holds (when set) and the platform is in the home assembly mode.";

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct MapArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Grid step in mm (the same on x, y and z); default 2 mm, or for a robot whose default
    /// box would hold more than 8 M samples at 2 mm the first of 2.5, 5, 10, 20, … mm that
    /// holds at most 8 M (the irb360-class preset: 10 mm).
    #[arg(long)]
    pub step: Option<f64>,
    /// Grid box x0,x1,y0,y1,z0,z1 in mm; default: derived from the geometry (it contains every
    /// reachable point), centred on the z axis and snapped to the step.
    #[arg(long = "box", value_parser = parse_box, allow_hyphen_values = true)]
    pub bounds: Option<[f64; 6]>,
    /// Where the map is computed: auto (the GPU if an adapter opens, else the CPU), gpu, cpu.
    #[arg(long, default_value = "auto", value_parser = parse_backend)]
    pub backend: Backend,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// Also report the tallest centred cylinder of this diameter (mm). igus-delta-360 defaults
    /// to 360, its advertised working diameter.
    #[arg(long)]
    pub cylinder_diameter: Option<f64>,
    /// Output folder; default deltaspace-out/<robot>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON (also quiets the progress bar).
    #[arg(long)]
    pub json: bool,
    /// Skip the PNG figures (slice_xy, slice_xz, slice_yz, view3d).
    #[arg(long)]
    pub no_render: bool,
    #[command(flatten)]
    pub render: FigureArgs,
    /// Keep only per-layer reductions: no per-sample arrays, no .vti/.npy.
    #[arg(long, conflicts_with = "roundtrip")]
    pub summary_only: bool,
    /// For every reachable sample run FK on its IK joints (on the map's backend: f32 on the
    /// GPU) and record |FK(IK(p)) − p| as the array `roundtrip_mm` and the summary's
    /// `roundtrip` (max, 99.9th percentile, split near singularities and far from the axis).
    #[arg(long)]
    pub roundtrip: bool,
    /// A reachable sample with t1 = min |ρ̂·w| below this counts as near a type-1 singularity.
    #[arg(long, default_value_t = 0.1)]
    pub near_type1: f64,
    /// A reachable sample with t2 = |det[ρ̂₁ ρ̂₂ ρ̂₃]| below this counts as near type 2.
    #[arg(long, default_value_t = 0.1)]
    pub near_type2: f64,
    /// Refuse a full map whose arrays need more host memory than this (MiB).
    #[arg(long, default_value_t = 4096)]
    pub max_memory_mib: u64,
    /// Dynamics (DESIGN §8): at every reachable sample the holding force (effort_hold), the
    /// worst actuator force over every acceleration of magnitude ≤ this (effort_worst), the
    /// worst leg tension and compression, and with [actuators] force_max_n the largest
    /// acceleration possible in every direction (accel_max), mm/s². Needs [masses].
    #[arg(long, value_name = "MM_S2")]
    pub accel: Option<f64>,
    /// The payload of --accel, kg, in place of the robot's [masses] payload_kg.
    #[arg(long, value_name = "KG", requires = "accel")]
    pub payload: Option<f64>,
    /// Also the tallest right prism of this footprint in the workspace: rect:WxD (W along x
    /// at rotation 0, D along y, mm; `×` or `x`) or polygon:FILE (a CSV of x,y vertices, mm,
    /// header optional). Centred (x = y = 0, rotation 0) unless --area-fit. Full maps only.
    #[arg(long, value_name = "rect:WxD|polygon:FILE")]
    pub area: Option<String>,
    /// Search the --area's best x, y offset (on the grid step) and rotation (whole degrees,
    /// from +x toward +y): the tallest prism; ties go to the smallest |offset|, then rotation.
    #[arg(long, requires = "area")]
    pub area_fit: bool,
    /// Write the reachable set's boundary as a closed, outward-oriented triangle mesh in mm,
    /// contoured from the reach margin between samples: workspace.stl (binary STL, CAD),
    /// .glb (glTF with --metric as vertex colours) or .vtp (ParaView); also cylinder.<ext>
    /// (the usable cylinder) and, with --mesh-where, where.<ext>. Repeat for more formats.
    #[arg(long, value_name = "stl|glb|vtp", value_parser = parse_mesh_format)]
    pub mesh: Vec<MeshFormat>,
    /// Also mesh the reachable region where an array meets a bound, e.g. "lci >= 0.2" or,
    /// with --accel, "effort_worst <= 40" (>=, <=, > and < are accepted).
    #[arg(long, value_name = "CONDITION")]
    pub mesh_where: Option<String>,
    /// Meshes in CAD's z-up frame: turned 180° about x (y → −y, z → −z; a rotation, so still
    /// right-handed and outward). z then grows upward and the workspace lies below z = 0.
    #[arg(long)]
    pub z_up: bool,
    /// Print the values to set in this firmware (klipper, marlin, reprap), from this map:
    /// print_radius (Klipper [printer] print_radius, Marlin DELTA_PRINTABLE_RADIUS,
    /// RepRapFirmware M665 B) is the largest centred disc reachable on every grid layer from
    /// the bed (--bed-z) up to --print-height above it, kept one grid step inside the map's
    /// disc (the nearest unreachable sample) and rounded down to 0.1 mm; Klipper's
    /// minimum_z_position is the height above the bed (z up, ≤ 0) of the lowest layer at or
    /// below the bed down to which every layer still holds that disc (with the same one-step
    /// margin), rounded up to 0.1 mm.
    /// A rotary robot: klipper writes only minimum_z_position (rotary_delta's bound radius is
    /// the arms'); reprap (M669 K10) writes the print radius M669 B, the Z limits M208 S1 Z and
    /// M208 S0 Z (the top print layer) and the whole M669 K10 line of the robot (bearings at
    /// the bed's height H, A = −joint_max:−joint_min, which must lie within ±90°); marlin is
    /// refused.
    /// Also the summary's `firmware` object (--json).
    #[arg(long, value_name = "FIRMWARE", value_parser = parse_firmware)]
    pub firmware: Option<Firmware>,
    /// The bed plane's z in this frame (z down from the base plane, mm); required with
    /// --firmware. A robot file from `deltaspace robots --from-*` names it in its comments.
    #[arg(long, value_name = "Z", requires = "firmware")]
    pub bed_z: Option<f64>,
    /// The print height above the bed, mm: every grid layer from bed_z − H to bed_z must hold
    /// the print_radius disc. Default: the height of the largest-volume centred cylinder
    /// standing on the bed.
    #[arg(long, value_name = "H", requires = "firmware")]
    pub print_height: Option<f64>,
}

fn parse_mesh_format(text: &str) -> Result<MeshFormat, String> {
    MeshFormat::parse(text).ok_or_else(|| {
        format!(
            "'{text}' is not a mesh format: accepted {}",
            MeshFormat::NAMES.join(", ")
        )
    })
}

/// `--firmware NAME`.
fn parse_firmware(text: &str) -> Result<Firmware, String> {
    Firmware::from_name(text).ok_or_else(|| {
        let names: Vec<&str> = Firmware::ALL.iter().map(|f| f.name()).collect();
        format!("'{text}': accepted {}", names.join(", "))
    })
}

pub fn run(args: MapArgs) -> Result<ExitCode, CommandError> {
    // Every figure flag is checked, drawn or not (--no-render).
    let figures = args.render.settings()?;
    let request = MapRequest {
        robot: args.robot.robot.clone(),
        step: args.robot.step_or_default(args.step)?,
        bounds: args.bounds,
        backend: args.backend,
        adapter: args.adapter.adapter.clone(),
        cylinder_diameter: args.cylinder_diameter,
        out: args.out.clone(),
        summary_only: args.summary_only,
        roundtrip: args.roundtrip,
        thresholds: Thresholds {
            near_type1: args.near_type1,
            near_type2: args.near_type2,
        },
        max_memory_mib: args.max_memory_mib,
        figures,
        draw: !args.no_render,
        accel: args.accel,
        payload: args.payload,
        area: deltaspace_map::area::AreaRequest::from_flags(args.area.as_deref(), args.area_fit)?,
        mesh: MeshRequest {
            formats: args.mesh.clone(),
            z_up: args.z_up,
            region: args.mesh_where.clone(),
            colour: args.render.metric,
            picture: !args.no_render,
            memory_limit_bytes: args.max_memory_mib.saturating_mul(1 << 20),
        },
        firmware: args.firmware.map(|firmware| FirmwareRequest {
            firmware,
            bed_z: args.bed_z,
            print_height: args.print_height,
        }),
    };
    let outcome = run_map(&request, &deltaspace_gpu::Wgpu, &Bar::new(!args.json))?;
    for note in &outcome.notes {
        eprintln!("note: {note}");
    }
    if args.json {
        print_json(&outcome.summary);
    } else {
        for figure in &outcome.figures {
            println!("wrote {}", figure.display());
        }
        print_report(&outcome.summary, &outcome.out);
        if let Some(firmware) = &outcome.summary.firmware {
            print_firmware(firmware);
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_report(s: &Summary, out: &Path) {
    let r = &s.reductions;
    println!(
        "{} on {} ({}): step {} mm, {}×{}×{} = {} samples",
        s.robot, s.backend, s.adapter, s.step_mm, s.dims[0], s.dims[1], s.dims[2], s.samples
    );
    let Some([z_min, z_max]) = r.z_range_mm else {
        // A grid of a few samples a side misses a workspace it could hold: name the step then.
        let coarse = s.dims.iter().filter(|&&n| n < 8).count() >= 2;
        let why = if coarse {
            format!(
                "the grid has only {}×{}×{} samples at step {} mm: try a finer --step (or check \
                 rod_length, the stroke and the radii)",
                s.dims[0], s.dims[1], s.dims[2], s.step_mm
            )
        } else {
            "check rod_length, the stroke and the radii, or the --box".to_string()
        };
        println!("the workspace is EMPTY: no grid sample is reachable ({why})");
        println!("wrote {}", out.display());
        return;
    };
    println!(
        "reachable: {} samples = {:.3} L, z {z_min} … {z_max} mm (z down from the base plane)",
        r.reachable, r.volume_l
    );
    if !s.clipped_faces.is_empty() {
        println!(
            "CLIPPED: the box cuts the workspace at {}; the volume, sections and cylinders below are of the part inside the box, not of the whole workspace",
            s.clipped_faces.join(", ")
        );
    }
    if let Some(z) = r.max_disc_z_mm {
        println!(
            "widest centred disc: Ø{:.1} mm at z = {z} mm",
            r.max_disc_diameter_mm
        );
    }
    match &r.cylinder {
        Some(c) => println!(
            "largest centred cylinder: Ø{:.1} mm × {:.1} mm (z {} … {} mm)",
            c.diameter_mm, c.height_mm, c.z_top_mm, c.z_bottom_mm
        ),
        None => println!(
            "largest centred cylinder: none (no two layers share a reachable centred disc)"
        ),
    }
    if let Some(c) = &r.cylinder_at_diameter {
        match (c.z_top_mm, c.z_bottom_mm) {
            (Some(top), Some(bottom)) => println!(
                "centred Ø{} mm cylinder: {:.1} mm tall (z {top} … {bottom} mm)",
                c.diameter_mm, c.height_mm
            ),
            _ => println!(
                "centred Ø{} mm cylinder: none — no layer holds a reachable disc that wide",
                c.diameter_mm
            ),
        }
        // A maker's claim is held up only against the map of that very geometry, and only
        // by the cylinder of the claimed diameter.
        let facts = s.preset.as_deref().and_then(PresetFacts::of);
        if let Some((maker, claimed)) =
            facts.and_then(|facts| Some((facts.maker, facts.advertised_working_diameter_mm?)))
        {
            if c.diameter_mm == claimed {
                println!(
                    "{maker}'s \"{claimed} mm working diameter\": the widest reachable section is Ø{:.1} mm; a Ø{claimed} mm cylinder is usable over {:.1} mm of height{}",
                    r.max_disc_diameter_mm,
                    c.height_mm,
                    if s.clipped_faces.is_empty() { "" } else { " (inside the clipping box)" }
                );
            }
        }
    }
    if let Some(claim) = &s.claim {
        println!(
            "{}: {} of its {} samples at {} mm reachable ({:.1} %; Ø{:.1} mm from z {:.1} to {:.1} mm, to z {:.1} mm in all)",
            claim.source,
            claim.reachable,
            claim.samples,
            s.step_mm,
            100.0 * claim.reachable_fraction,
            2.0 * claim.radius_mm,
            claim.z_top_mm,
            claim.z_bottom_mm,
            claim.z_end_mm
        );
    }
    if let Some(area) = &s.area {
        println!("working area {}", area.describe());
        if let Some(search) = area.search.as_ref().filter(|search| !search.complete) {
            println!(
                "  (the search stopped after {} evaluations: the best found, not proven best)",
                search.evaluations
            );
        }
    }
    println!(
        "GCI (mean lci) {}; near type-1 (t1 < {}): {} samples; near type-2 (t2 < {}): {} samples",
        r.gci
            .map_or("none (no reachable sample)".into(), |gci| format!(
                "{gci:.4}"
            )),
        r.thresholds.near_type1,
        r.near_type1,
        r.thresholds.near_type2,
        r.near_type2
    );
    if r.ball_joint_limited > 0 || r.assembly_mode_excluded > 0 {
        println!(
            "refused by the ball-joint cone: {} samples; in the other assembly mode: {} samples",
            r.ball_joint_limited, r.assembly_mode_excluded
        );
    }
    if let Some(trip) = &s.roundtrip {
        println!(
            "FK∘IK round trip over {} reachable samples: max {:.3e} mm, 99.9% {:.3e} mm; worst at {:?} mm (t1 {:.3}, t2 {:.3}); {} FK failures",
            trip.all.samples, trip.all.max_mm, trip.all.p999_mm, trip.worst_at_mm.unwrap_or_default(), trip.worst_t1, trip.worst_t2, trip.fk_failed
        );
        println!(
            "  near a singularity: max {:.3e} / 99.9% {:.3e} mm ({} samples); elsewhere {:.3e} / {:.3e} mm",
            trip.near_singular.max_mm, trip.near_singular.p999_mm, trip.near_singular.samples, trip.regular.max_mm, trip.regular.p999_mm
        );
        println!(
            "  outer quarter of the radius: max {:.3e} / 99.9% {:.3e} mm; inner: {:.3e} / {:.3e} mm",
            trip.outer.max_mm, trip.outer.p999_mm, trip.inner.max_mm, trip.inner.p999_mm
        );
    }
    if let Some(d) = &s.dynamics {
        let n = |value: Option<f64>| value.map_or("none".to_string(), |v| format!("{v:.3}"));
        println!(
            "dynamics at rest, |a| ≤ {} mm/s², payload {} kg: holding force up to {} {unit}, worst force {} {unit}, worst leg force {} N (tension {}, compression {})",
            d.accel_mm_s2, d.payload_kg, n(d.hold_max), n(d.worst_max), n(d.leg_force_worst_max_n),
            n(d.leg_tension_worst_max_n), n(d.leg_compression_worst_max_n), unit = d.effort_unit
        );
        match (d.effort_max, d.accel_max_min_mm_s2) {
            (Some(limit), value) => println!(
                "  with force_max_n = {limit} N, every direction reaches at least {} mm/s² everywhere",
                n(value)
            ),
            (None, _) => println!("  (no [actuators] force_max_n: no accel_max)"),
        }
    }
    let samples = if s.samples >= 100_000 {
        format!("{:.1} M samples", s.samples as f64 / 1e6)
    } else {
        format!("{} samples", s.samples)
    };
    println!(
        "{samples} in {:.3} s ({:.1} M/s); {:.2} s in all",
        s.seconds,
        s.samples_per_s / 1e6,
        s.run.total_seconds
    );
    if !s.run.phases.is_empty() {
        let phases: Vec<String> = s
            .run
            .phases
            .iter()
            .map(|phase| format!("{} {:.3} s", phase.name, phase.seconds))
            .collect();
        println!("  phases: {}", phases.join(", "));
    }
    if let (Some(estimate), Some(peak)) = (s.run.estimated_peak_mib, s.run.peak_rss_mib) {
        println!("memory: peak {peak:.0} MiB resident (estimated: {estimate:.0} MiB)");
    }
    println!("wrote {}", out.display());
}

/// `--firmware`: the values and what they mean.
fn print_firmware(f: &FirmwareSettings) {
    println!(
        "{} settings from this map (bed at z = {} mm; print layers z {} … {} mm, {:.3} mm of print height{}):",
        f.firmware,
        f.bed_z_mm,
        f.print_layers_z_mm[0],
        f.print_layers_z_mm[1],
        f.print_height_mm,
        match (f.print_height_default, f.bound_radius_mm) {
            (false, _) => "".to_string(),
            (true, None) => ", the largest-volume centred cylinder on the bed".to_string(),
            (true, Some(radius)) => format!(", every layer from the bed up that holds the firmware's own {radius} mm disc"),
        }
    );
    for setting in &f.settings {
        println!(
            "  {} = {}   # {}",
            setting.key, setting.value, setting.meaning
        );
    }
    if !f.config_lines.is_empty() {
        println!("  config.g lines (the robot's geometry with these settings):");
        for line in &f.config_lines {
            println!("    {line}");
        }
    }
    let held = match f.bound_radius_mm {
        Some(radius) => {
            format!("Klipper's rotary_delta max_xy disc of {radius} mm (fixed by the arms) stays")
        }
        // RRF's rotary delta: the print radius is M669 B.
        None if !f.config_lines.is_empty() => "M669 B stays".to_string(),
        None => "print_radius stays".to_string(),
    };
    println!(
        "  (the map's disc over those layers: radius {:.4} mm, to the nearest unreachable sample; {held} {} mm, one step, inside it and holds down to the layer at z = {} mm, {:.3} mm above the bed)",
        f.map_disc_radius_mm, f.margin_mm, f.lowest_layer_z_mm, f.minimum_z_position_mm
    );
}
