//! `deltaspace render` and `deltaspace pose`, and the figure options `map` shares.

use std::path::PathBuf;
use std::process::ExitCode;

use glam::DVec3;

use crate::cli::{AdapterArg, RobotArg};
use crate::errors::CommandError;
use crate::geometry::Geometry;
use crate::kinematics::Model;
use crate::render::{FigureSettings, Metric, PoseRequest, Renderer, ViewOptions};

/// `--size WxH` in pixels.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("'{text}': expected WIDTHxHEIGHT in pixels, e.g. 1200x900"))?;
    let parse = |part: &str| {
        part.trim()
            .parse::<u32>()
            .map_err(|_| format!("'{text}': '{part}' is not a whole number of pixels"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Three comma-separated numbers (mm).
pub fn parse_triple(text: &str) -> Result<[f64; 3], String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|item| {
            item.trim()
                .parse::<f64>()
                .map_err(|_| format!("'{item}' is not a number"))
        })
        .collect::<Result<_, _>>()?;
    values.try_into().map_err(|values: Vec<f64>| {
        format!("expected 3 comma-separated values, got {}", values.len())
    })
}

/// Smallest and largest accepted figure sides, px.
pub const SIZE_LIMITS: ((u32, u32), (u32, u32)) = ((480, 360), (8192, 8192));

/// Size and camera of a figure.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// Figure size in pixels, WIDTHxHEIGHT (480x360 … 8192x8192).
    #[arg(long, default_value = "1200x900", value_parser = parse_size)]
    pub size: (u32, u32),
    /// 3D view: camera azimuth in degrees about +z, from +x (leg 1 of igus-delta-360 is at 90°).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub azimuth: f64,
    /// 3D view: camera elevation in degrees above the horizontal, −90 … 90 (positive looks
    /// down on the base; z points down).
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    pub elevation: f64,
}

impl ViewArgs {
    pub fn options(&self) -> Result<ViewOptions, CommandError> {
        let ((min_w, min_h), (max_w, max_h)) = SIZE_LIMITS;
        let (w, h) = self.size;
        if !(min_w..=max_w).contains(&w) || !(min_h..=max_h).contains(&h) {
            return Err(CommandError::input(
                "--size",
                format!("{w}x{h}: accepted {min_w}x{min_h} … {max_w}x{max_h} px"),
            ));
        }
        if !self.azimuth.is_finite() {
            return Err(CommandError::input(
                "--azimuth",
                format!("{}: accepted a finite angle in degrees", self.azimuth),
            ));
        }
        if !(self.elevation.is_finite() && (-90.0..=90.0).contains(&self.elevation)) {
            return Err(CommandError::input(
                "--elevation",
                format!("{}: accepted −90 … 90 degrees", self.elevation),
            ));
        }
        Ok(ViewOptions {
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
            size: (w, h),
        })
    }
}

/// Figure options shared by `map` and `render`.
#[derive(Debug, Clone, clap::Args)]
pub struct FigureArgs {
    /// Colour the figures by this metric (reasons: why a point is unreachable, as categories).
    #[arg(long, value_enum, default_value = "lci")]
    pub metric: Metric,
    /// z of the XY slice, mm (snapped to the nearest layer); default: the layer of the widest
    /// centred disc, plus the mid-plane of the largest cylinder (slice_xy_mid.png).
    #[arg(long, allow_hyphen_values = true)]
    pub z: Option<f64>,
    /// The robot's pose in the 3D view: carriage travel Q1,Q2,Q3 in mm, each inside the
    /// stroke; default: home (every carriage at mid-stroke).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    pub pose: Option<[f64; 3]>,
    #[command(flatten)]
    pub view: ViewArgs,
}

impl FigureArgs {
    /// The options, checked (the pose and z are checked against the robot and map later).
    pub fn settings(&self) -> Result<FigureSettings, CommandError> {
        if let Some(z) = self.z.filter(|z| !z.is_finite()) {
            return Err(CommandError::input(
                "--z",
                format!("{z}: accepted a finite z in mm"),
            ));
        }
        Ok(FigureSettings {
            metric: self.metric,
            z: self.z,
            pose: self.pose.map_or(PoseRequest::Home, PoseRequest::Joints),
            view: self.view.options()?,
        })
    }
}

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct RenderArgs {
    /// A folder written by `deltaspace map` (summary.json, robot.toml and the .npy files).
    pub dir: PathBuf,
    /// Where the PNGs go; default DIR itself.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub figures: FigureArgs,
    #[command(flatten)]
    pub adapter: AdapterArg,
}

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct PoseArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Carriage travel Q1,Q2,Q3 in mm, each inside the stroke; default: home (mid-stroke).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true, conflicts_with = "p")]
    pub q: Option<[f64; 3]>,
    /// Platform position X,Y,Z in mm (z down); legs whose carriage would leave the stroke,
    /// or that break another limit, are drawn red.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    pub p: Option<[f64; 3]>,
    /// The PNG to write; default deltaspace-out/<robot>/pose.png.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub view: ViewArgs,
    #[command(flatten)]
    pub adapter: AdapterArg,
}

/// The figures need the GPU: a missing adapter is an error here (not a skip, as in `map`).
pub fn open_renderer(adapter: Option<&str>, origin: &str) -> Result<Renderer, CommandError> {
    Renderer::new(adapter).map_err(|err| {
        CommandError::input(
            origin,
            format!("the figures are drawn on the GPU and none could be opened: {err}"),
        )
    })
}

pub fn run_render(args: RenderArgs) -> Result<ExitCode, CommandError> {
    let settings = args.figures.settings()?;
    let saved = crate::render::saved::load(&args.dir)?;
    crate::render::check_settings(&saved.grid, &saved.facts, &saved.model, &settings)?;
    let renderer = open_renderer(args.adapter.adapter.as_deref(), "render")?;
    let out = args.out.unwrap_or_else(|| args.dir.clone());
    let written = crate::render::write_map_figures(
        &renderer,
        &out,
        &saved.grid,
        &saved.arrays,
        &saved.facts,
        &saved.model,
        &settings,
    )?;
    for path in written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn run_pose(args: PoseArgs) -> Result<ExitCode, CommandError> {
    let geometry = Geometry::resolve(&args.robot.robot)?;
    let model = Model::new(&geometry)?;
    let view = args.view.options()?;
    let (request, origin) = match (args.q, args.p) {
        (Some(q), _) => (PoseRequest::Joints(q), "--q"),
        (None, Some(p)) => (PoseRequest::Point(DVec3::from_array(p)), "--p"),
        (None, None) => (PoseRequest::Home, "pose"),
    };
    crate::render::robot::resolve_pose(&model, request, origin)?;
    let renderer = open_renderer(args.adapter.adapter.as_deref(), "pose")?;
    let path = args.out.unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(&geometry.name)
            .join("pose.png")
    });
    let pose = crate::render::write_pose_figure(&renderer, &path, &model, request, origin, &view)?;
    for message in pose.violations.iter().flatten() {
        eprintln!("note: {message} (drawn red)");
    }
    println!("{}: {}", geometry.name, pose.describe());
    println!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}
