//! The few lines `simulate` prints without `--json`: the setup with each gain's source,
//! the tracking error, efforts and saturation, a stop, and the rate.

use super::report::SimReport;

impl SimReport {
    /// A few lines for the terminal.
    pub fn summary_text(&self) -> String {
        let u = &self.gain_units;
        let kp = self.gains.kp_n_per_mm.or(self.gains.kp_nm_per_deg);
        let kd = self.gains.kd_n_s_per_mm.or(self.gains.kd_nm_s_per_deg);
        let limit = self.effort_limit_n.or(self.effort_limit_nm).flatten();
        let gains = &self.gains;
        let bandwidth = format!(
            "from the bandwidth: {} Hz, ζ {}",
            gains.bandwidth_hz, gains.damping_ratio
        );
        let source = |given_by: &Option<String>| {
            given_by
                .as_ref()
                .map_or_else(|| bandwidth.clone(), |by| format!("given: {by}"))
        };
        let (kp, kd) = (kp.unwrap_or(f64::NAN), kd.unwrap_or(f64::NAN));
        let gains_text = if gains.kp_given_by.is_none() && gains.kd_given_by.is_none() {
            format!("kp {kp:.4} {}, kd {kd:.5} {} ({bandwidth})", u.kp, u.kd)
        } else {
            format!(
                "kp {kp:.4} {} ({}), kd {kd:.5} {} ({})",
                u.kp,
                source(&gains.kp_given_by),
                u.kd,
                source(&gains.kd_given_by)
            )
        };
        let mut text = format!(
            "{}: {} on {} ({} planner), {gains_text}, step {} s, control every {} s\n",
            self.robot,
            self.controller,
            self.name.as_deref().unwrap_or(&self.waypoints),
            self.planner,
            self.integration.step_s,
            self.integration.control_period_s,
        );
        text += &format!(
            "payload: plant {} kg, model {} kg; model masses × {:?} ({}, rod, platform); effort limit {}\n",
            self.payload_kg.plant,
            self.payload_kg.model,
            self.model_mass_ratio,
            if u.joint == "deg" { "arm" } else { "carriage" },
            limit.map_or("none".into(), |l| format!(
                "{l} {} ({})",
                u.effort,
                self.effort_limit_source
            )),
        );
        text += &format!(
            "tracking error: max {:.4e} mm, rms {:.4e} mm; final {:.3e} mm after {} s of {} s planned\n",
            self.tracking_error_mm.max,
            self.tracking_error_mm.rms,
            self.final_error_mm,
            seconds(self.simulated_s, 3),
            seconds(self.planned_s, 3),
        );
        text += &format!(
            "effort max [{:.3}, {:.3}, {:.3}] {}; saturated [{:.4}, {:.4}, {:.4}] s; energy {:.4} J (positive work {:.4} J)\n",
            self.effort_max[0],
            self.effort_max[1],
            self.effort_max[2],
            u.effort,
            self.saturated_s[0],
            self.saturated_s[1],
            self.saturated_s[2],
            self.energy_j,
            self.positive_work_j,
        );
        if self.saturation_count > 0 {
            text += &format!(
                "asked for up to [{:.3}, {:.3}, {:.3}] {} before saturation\n",
                self.effort_demand_max[0],
                self.effort_demand_max[1],
                self.effort_demand_max[2],
                u.effort
            );
        }
        if let Some(first) = self.saturations.first() {
            text += &format!(
                "first saturation: actuator {} from {} s to {} s (segment {}); {} {} in all\n",
                first.actuator,
                seconds(first.t_start_s, 4),
                seconds(first.t_end_s, 4),
                first.segment,
                self.saturation_count,
                if self.saturation_count == 1 {
                    "stretch"
                } else {
                    "stretches"
                }
            );
        }
        if let Some(stop) = &self.stopped {
            text += &format!(
                "STOPPED at t = {} s, p = ({:.3}, {:.3}, {:.3}) mm: {}\n",
                seconds(stop.t_s, 4),
                stop.p_mm[0],
                stop.p_mm[1],
                stop.p_mm[2],
                stop.message
            );
        }
        text += &format!(
            "{} s simulated in {:.3} s ({:.1} simulated s per wall s)\n",
            seconds(self.simulated_s, 3),
            self.rate.wall_s,
            self.rate.simulated_s_per_wall_s
        );
        text
    }
}

/// A time in seconds with at least `decimals` decimals and at least three significant
/// digits: 0.252, 0.000447 (not 0.000).
pub fn seconds(t: f64, decimals: usize) -> String {
    if !(t.is_finite() && t > 0.0) {
        return format!("{t:.decimals$}");
    }
    let significant = (2 - t.log10().floor() as i64).clamp(0, 12) as usize;
    format!("{t:.*}", decimals.max(significant))
}
