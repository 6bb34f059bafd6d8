//! The feeder model closed around the shared controller: yield against a fixed-frequency sweep,
//! the step response, and the scenario file.

use rebound_host::feeder::metrics::step_response;
use rebound_host::feeder::report::{Driver, compare};
use rebound_host::feeder::sim::{controller_config, ideal_frequency};
use rebound_host::feeder::{Drive, FeederScenario, run, summarise, sweep};

#[test]
fn controller_yield_is_close_to_the_best_fixed_frequency_on_a_stationary_scenario() {
    let s = FeederScenario::jiang2019().stationary();
    let duration = 90.0;
    let ctrl = summarise(
        &s,
        Drive::Controller(controller_config(&s)),
        &run(&s, Drive::Controller(controller_config(&s)), duration),
    );
    let sw = sweep(&s, duration, 2.0);
    let best = sw
        .best_run()
        .expect("some fixed frequency keeps the ceiling");
    // The sweep is not trivially won by the range limits: below the best, yield is lower; above
    // it the ceiling breaks.
    assert!(
        best.frequency_hz > s.min_hz && best.frequency_hz < s.max_hz,
        "{best:?}"
    );
    assert!(sw.runs.last().unwrap().ambiguity > s.ambiguity_ceiling);
    let ratio = ctrl.qualified_per_min / best.qualified_per_min;
    assert!(ratio > 0.93, "ratio {ratio}: {ctrl:?} vs {best:?}");
    // The ceiling holds (within the Poisson noise of 90 s: ~5 % of the ceiling).
    assert!(ctrl.ambiguity < 1.05 * s.ambiguity_ceiling, "{ctrl:?}");
    assert!(ctrl.over_view_ceiling < 1e-3, "{ctrl:?}");
}

#[test]
fn frequency_loop_settles_within_2_s_after_a_new_powder() {
    let s = FeederScenario::jiang2019();
    let r = step_response(&s, 64, 20.0, 4.0);
    assert!(r.step_hz > 3.0, "{}", r.step_hz);
    assert!(
        r.settling_s < 2.0,
        "settling {} s: {:?}",
        r.settling_s,
        r.mean_error
    );
    // Before the step the controller sat at the ideal frequency (no offset).
    assert!(
        r.mean_error
            .iter()
            .rev()
            .take(10)
            .all(|e| e.1.abs() < r.band_hz)
    );
}

#[test]
fn fixed_drive_stays_at_its_frequency_and_counts_what_it_releases() {
    let s = FeederScenario::jiang2019().stationary();
    let out = run(&s, Drive::Fixed(66.0), 20.0);
    assert!(out.samples.iter().all(|x| x.setpoint_hz == 66.0));
    // Little's law: particles in view = release rate x mean dwell.
    let k = rebound_host::feeder::flight::Kinematics::of(&s.flight);
    let dwell = k.dwell_s * (0.5 * s.flight.dwell_sigma.powi(2)).exp();
    let expect = s.release_rate(66.0, 10.0) * dwell;
    let got = out.in_view_sum as f64 / out.frames as f64;
    assert!((got / expect - 1.0).abs() < 0.1, "{got} vs {expect}");
    // Qualified share as configured (ambiguous ones removed first).
    let q = out.qualified as f64 / out.impacts as f64;
    assert!((q - s.view.qualify_probability).abs() < 0.02, "{q}");
    assert!((ideal_frequency(&s, s.release_rate(66.0, 10.0), 10.0) - 66.0).abs() < 1e-3);
}

#[test]
fn scenario_file_round_trips_and_bad_values_are_refused() {
    let dir = std::env::temp_dir().join(format!("rebound_feeder_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.toml");
    let s = FeederScenario::jiang2019();
    std::fs::write(&path, toml::to_string(&s).unwrap()).unwrap();
    assert_eq!(FeederScenario::load(&path).unwrap(), s);
    std::fs::write(&path, "min_hz = 90.0\n").unwrap();
    let e = FeederScenario::load(&path).unwrap_err().to_string();
    assert!(e.contains("min_hz"), "{e}");
    std::fs::write(&path, "[release]\nburst_mean = 0.5\n").unwrap();
    assert!(FeederScenario::load(&path).is_err());
    std::fs::write(&path, "[release]\nunknown = 1\n").unwrap();
    assert!(
        FeederScenario::load(&path)
            .unwrap_err()
            .to_string()
            .contains(path.to_str().unwrap())
    );
    assert!(FeederScenario::load(&dir.join("missing.toml")).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn report_compares_the_variants_and_writes_feeder_json_without_the_blocks() {
    let s = FeederScenario::jiang2019();
    let r = compare(&s, Driver::Controller, 5.0, 10.0, 0);
    // The paper's scenario steps to a new powder: the stationary version and the one as given.
    let names: Vec<&str> = r.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["stationary", "drift+step"]);
    assert!(r.step_response.is_none(), "no step runs asked for");
    for v in &r.variants {
        assert!(!v.samples.is_empty() && !v.sweep.is_empty());
        assert!(v.best_fixed.is_none() || v.yield_ratio.is_some());
    }
    let fixed = compare(&s.stationary(), Driver::Fixed(66.0), 5.0, 0.0, 8);
    assert_eq!(fixed.variants.len(), 1);
    assert!(fixed.variants[0].sweep.is_empty() && fixed.step_response.is_none());
    assert!(
        fixed.variants[0]
            .samples
            .iter()
            .all(|x| x.setpoint_hz == 66.0)
    );

    let dir = std::env::temp_dir().join(format!("rebound_feeder_report_{}", std::process::id()));
    let path = r.write(&dir).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let keys =
        |v: &serde_json::Value| -> Vec<String> { v.as_object().unwrap().keys().cloned().collect() };
    let mut top = keys(&json);
    top.sort();
    // No provenance from the library (`analyse feeder` sets it).
    assert_eq!(
        top,
        [
            "duration_s",
            "scenario",
            "step_response",
            "variants",
            "warnings"
        ]
    );
    let mut variant = keys(&json["variants"][0]);
    variant.sort();
    assert_eq!(
        variant,
        ["best_fixed", "name", "run", "sweep", "yield_ratio"]
    );
    for name in ["feeder_stationary", "feeder_drift_step"] {
        assert!(dir.join(format!("{name}.svg")).exists(), "{name}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
