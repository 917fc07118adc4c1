//! samples.csv of `simulate`: one row per recorded instant (every `sample_dt_s`, and the
//! last), units in the column names (F1..F3 are N, as `forces` and `traj` name them; sat1..3
//! are 0 or 1): the commanded and actual platform position, the velocity, the tracking error,
//! the commanded and actual joints and their errors, the applied efforts and whether each
//! saturated. On a rotary delta the joints are in degrees (`q1_cmd_deg`, `e1_deg`) and the
//! efforts T1..T3 in N·m, as `traj` names them ([`crate::trajectory::joint_units`]).

use deltaspace_model::Architecture;

use super::run::SimSample;
use crate::trajectory::joint_units;

pub const COLUMNS: [&str; 27] = [
    "t_s",
    "segment",
    "x_cmd_mm",
    "y_cmd_mm",
    "z_cmd_mm",
    "x_mm",
    "y_mm",
    "z_mm",
    "vx_mm_s",
    "vy_mm_s",
    "vz_mm_s",
    "error_mm",
    "q1_cmd_mm",
    "q2_cmd_mm",
    "q3_cmd_mm",
    "q1_mm",
    "q2_mm",
    "q3_mm",
    "e1_mm",
    "e2_mm",
    "e3_mm",
    "F1",
    "F2",
    "F3",
    "sat1",
    "sat2",
    "sat3",
];

/// The columns for a robot of `architecture`: [`COLUMNS`] on a linear delta; the joints'
/// `_mm` in `_deg` and F1..F3 as T1..T3 on a rotary one.
pub fn columns(architecture: Architecture) -> Vec<String> {
    let units = joint_units(architecture);
    COLUMNS
        .iter()
        .enumerate()
        .map(|(index, name)| match index {
            12..=20 => name.replace("_mm", &format!("_{}", units.q)),
            21..=23 => units.effort_columns[index - 21].to_string(),
            _ => name.to_string(),
        })
        .collect()
}

/// The rows of `samples`; `segments` is the plan's count (the settling phase is "settle").
pub fn write(
    writer: &mut dyn std::io::Write,
    samples: &[SimSample],
    segments: usize,
    architecture: Architecture,
) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(writer);
    csv.write_record(columns(architecture))?;
    for sample in samples {
        let mut row = vec![format!("{:.6}", sample.t)];
        row.push(if sample.segment >= segments {
            "settle".into()
        } else {
            (sample.segment + 1).to_string()
        });
        for v in [sample.p_cmd, sample.p, sample.v] {
            row.extend(v.to_array().map(|x| format!("{x:.9}")));
        }
        row.push(format!("{:.9}", sample.tracking_error()));
        row.extend(sample.q_cmd.map(|x| format!("{x:.9}")));
        row.extend(sample.q.map(|x| format!("{x:.9}")));
        row.extend((0..3).map(|i| format!("{:.9}", sample.q_cmd[i] - sample.q[i])));
        row.extend(sample.effort.map(|x| format!("{x:.9}")));
        row.extend(sample.saturated.map(|s| u8::from(s).to_string()));
        csv.write_record(&row)?;
    }
    csv.flush()
}
