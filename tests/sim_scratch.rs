mod sim_common;
use sim_common::*;

#[test]
fn scratch() {
    let (geometry, model) = igus();
    for (name, text) in [("2g", SEED_PICK_2G), ("seed", SEED_PICK)] {
        for mode in [None, Some(deltaspace_map::trajectory::Mode::Joint)] {
            let (_, plan) = planned(
                &model,
                text,
                Overrides {
                    mode,
                    planner: None,
                },
            );
            let command = PlanCommand {
                model: &model,
                plan: &plan,
            };
            for (label, spec) in [
                ("ce", ControlSpec::default()),
                (
                    "open",
                    ControlSpec {
                        kp: Some(0.0),
                        kd: Some(0.0),
                        ..ControlSpec::default()
                    },
                ),
                (
                    "pd",
                    ControlSpec {
                        controller: Controller::PdGravity,
                        ..ControlSpec::default()
                    },
                ),
            ] {
                let setup = setup_for(&geometry, &model, &command, 0.0, &spec);
                let t0 = std::time::Instant::now();
                let run = simulate(&model, &command, &setup);
                println!(
                "{name} {mode:?} {label}: kp {:.3} kd {:.4} steps {} dur {:.3}: max {:.3e} rms {:.3e} final {:.3e} effort {:?} stop {:?} energy {:.4} wall {:.2}s",
                setup.kp, setup.kd, setup.steps, plan.duration, run.tracking.max, run.tracking.rms(), run.final_error,
                run.effort_max, run.stop.as_ref().map(|s| (s.t, s.message.clone())), run.energy_j, t0.elapsed().as_secs_f64()
            );
            }
        }
    }
}
