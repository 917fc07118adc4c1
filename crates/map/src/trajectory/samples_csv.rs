//! samples.csv: one row per sample, units in the column names, an empty cell where a value
//! does not exist (no IK root, no FK point), never NaN. Where the forces were computed,
//! seven more columns follow: [`FORCE_COLUMNS`].

use deltaspace_model::Forces;

use super::sample::{Reach, TrajSample};
use super::units::JointUnits;
use super::validate::Validation;

/// The force columns after the efforts, as the `forces` command names them: the leg forces
/// leg1..leg3 (N along each rod pair, tension positive) and the power Σ Eᵢ·q̇ᵢ (W). The
/// efforts before them are F1..F3 (N along each rail) or T1..T3 (N·m about each shoulder
/// axis): [`JointUnits::effort_columns`].
pub const FORCE_COLUMNS: [&str; 4] = ["leg1", "leg2", "leg3", "power_w"];

/// samples.csv: one row per sample, units in the column names (the joint columns `units`'),
/// empty where undefined; `forces` (one per sample) adds the efforts and [`FORCE_COLUMNS`].
pub fn write(
    writer: &mut dyn std::io::Write,
    samples: &[TrajSample],
    validation: &Validation,
    forces: Option<&[Option<Forces>]>,
    units: &JointUnits,
) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(writer);
    let mut header = vec![
        "t_s", "segment", "mode", "x_mm", "y_mm", "z_mm", "vx_mm_s", "vy_mm_s", "vz_mm_s",
        "ax_mm_s2", "ay_mm_s2", "az_mm_s2",
    ];
    header.extend(units.q_columns);
    header.extend(["lci", "reachable", "violations"]);
    if forces.is_some() {
        header.extend(units.effort_columns);
        header.extend(FORCE_COLUMNS);
    }
    csv.write_record(&header)?;
    let cells = |values: Option<[f64; 3]>| -> [String; 3] {
        match values {
            Some(v) => v.map(|x| format!("{x:.9}")),
            None => [String::new(), String::new(), String::new()],
        }
    };
    for (index, sample) in samples.iter().enumerate() {
        let mut row = vec![
            format!("{:.6}", sample.t),
            (sample.segment + 1).to_string(),
            sample.mode.name().to_string(),
        ];
        for group in [
            sample.p.map(|p| p.to_array()),
            sample.v.map(|v| v.to_array()),
            sample.a.map(|a| a.to_array()),
            sample.q,
            sample.qd,
            sample.qdd,
        ] {
            row.extend(cells(group));
        }
        let (lci, reachable) = match sample.reach {
            Reach::Reachable { lci } => (format!("{lci:.9}"), "1"),
            Reach::Unreachable { .. } => (String::new(), "0"),
        };
        row.push(lci);
        row.push(reachable.to_string());
        row.push(validation.flags_of(index));
        if let Some(forces) = forces {
            match forces.get(index).copied().flatten() {
                Some(f) => {
                    row.extend(cells(Some(f.effort)));
                    row.extend(cells(Some(f.leg_force)));
                    row.push(format!("{:.9}", f.power_w));
                }
                None => row.extend(std::iter::repeat_n(
                    String::new(),
                    units.effort_columns.len() + FORCE_COLUMNS.len(),
                )),
            }
        }
        csv.write_record(&row)?;
    }
    csv.flush()
}
