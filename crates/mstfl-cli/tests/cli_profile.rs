//! `mstfl simulate`'s plant-profile flags as a user runs them: `--profile srex` runs and
//! prints the usual JSON, bad values of `--profile`, `--speed`, `--actuation-delay`,
//! `--jitter` and `--initial-offset-deg` fail cleanly (non-zero exit, a message naming the flag
//! or the configuration field, never a panic).

use std::process::Command;

fn mstfl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mstfl")).args(args).output().expect("runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = mstfl(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {out}"))
}

const KEYS: [&str; 11] =
    ["rms_error_rad", "rms_error_cartesian_m", "max_error_rad", "rms_torque_nm", "chattering", "torque_tv_per_s", "controller", "gains", "seed", "stable", "fault"];

#[test]
fn srex_profile_runs_and_prints_the_usual_json() {
    let srex = json_of(&["simulate", "--profile", "srex", "--plant", "analytic", "--duration", "0.3", "--json"]);
    for k in KEYS {
        assert!(srex.get(k).is_some(), "--profile srex --json lacks {k:?}: {srex}");
    }
    assert_eq!(srex["controller"], "MSTFLTDC");
    // 0.3 s ends inside the 1 s transient: the run is not judged, so not called stable.
    assert_eq!(srex["stable"], false, "{srex}");
    assert!(srex["unstable_reasons"].to_string().contains("not judged"), "{srex}");
    // Long enough to judge, the recommended configuration is stable on the srex profile.
    let judged = json_of(&["simulate", "--profile", "srex", "--plant", "analytic", "--duration", "2.5", "--recommended", "--json"]);
    assert_eq!(judged["stable"], true, "{judged}");
    assert!(srex["rms_error_rad"].as_f64().is_some_and(f64::is_finite), "{srex}");
    // The profile changes the plant: the 5° start offset alone makes the error larger than
    // the ideal plant's on the same run.
    let ideal = json_of(&["simulate", "--profile", "ideal", "--plant", "analytic", "--duration", "0.3", "--json"]);
    let (e_srex, e_ideal) = (srex["rms_error_rad"].as_f64().unwrap_or(f64::NAN), ideal["rms_error_rad"].as_f64().unwrap_or(f64::NAN));
    assert!(e_srex > e_ideal, "want the srex error {e_srex} above the ideal {e_ideal}");
    // Deterministic for one seed; the profile's flags override its values.
    let again = json_of(&["simulate", "--profile", "srex", "--plant", "analytic", "--duration", "0.3", "--json"]);
    assert_eq!(again, srex);
    let no_offset = json_of(&["simulate", "--profile", "srex", "--plant", "analytic", "--duration", "0.3", "--initial-offset-deg", "0", "--json"]);
    assert_ne!(no_offset["rms_error_rad"], srex["rms_error_rad"], "--initial-offset-deg 0 must reach the run");
    let fast = json_of(&["simulate", "--profile", "srex", "--plant", "analytic", "--duration", "0.3", "--speed", "3", "--json"]);
    assert_ne!(fast["rms_error_rad"], srex["rms_error_rad"], "--speed 3 must reach the task");
}

#[test]
fn bad_profile_flags_fail_cleanly() {
    // (arguments, text the error message must contain: the flag or the configuration field)
    let cases: &[(&[&str], &str)] = &[
        (&["simulate", "--profile", "bogus"], "--profile"),
        (&["simulate", "--speed", "0"], "speed"),
        (&["simulate", "--speed", "11"], "speed"),
        (&["simulate", "--speed=-1"], "--speed"),
        (&["simulate", "--actuation-delay", "99"], "timing.actuation_delay_samples"),
        (&["simulate", "--profile", "srex", "--actuation-delay", "99"], "timing.actuation_delay_samples"),
        (&["simulate", "--actuation-delay=-1"], "--actuation-delay"),
        (&["simulate", "--jitter", "1"], "timing.jitter_s"),
        (&["simulate", "--jitter", "nan"], "timing.jitter_s"),
        (&["simulate", "--profile", "srex", "--jitter=-1e-6"], "timing.jitter_s"),
        (&["simulate", "--initial-offset-deg", "90"], "initial_offset_rad"),
        (&["simulate", "--initial-offset-deg", "nan"], "initial_offset_rad"),
        (&["simulate", "--profile", "srex", "--substeps", "4"], "substeps"),
    ];
    for (args, want) in cases {
        let (code, _out, err) = mstfl(args);
        assert_ne!(code, 0, "{args:?} must fail");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(err.contains("error"), "{args:?}: no error message: {err}");
        assert!(err.contains(want), "{args:?}: the message must name {want:?}: {err}");
    }
}

/// `simulate --profile srex --out`: the arm on cuffs is in the CSV (`q_h_i`, `qd_h_i`) and in
/// the streamed MCAP (`/arm_state`, one per sample; the segments on `/tf` hang from
/// `base_link`); the ideal profile's files have neither.
#[test]
fn srex_profile_logs_the_arm_and_the_ideal_does_not() {
    for (profile, arm) in [("srex", true), ("ideal", false)] {
        let dir = format!("{}/cli-arm-{profile}", env!("CARGO_TARGET_TMPDIR"));
        let _ = std::fs::remove_dir_all(&dir);
        let (code, _, err) = mstfl(&["simulate", "--profile", profile, "--plant", "analytic", "--duration", "0.3", "--out", &dir]);
        assert_eq!(code, 0, "{err}");
        let files: Vec<std::path::PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
        let find = |ext: &str| files.iter().find(|p| p.extension().is_some_and(|e| e == ext)).unwrap_or_else(|| panic!("a .{ext} in {dir}")).clone();
        let csv = std::fs::read_to_string(find("csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows = lines.count();
        for j in 0..7 {
            for g in ["q_h", "qd_h"] {
                assert_eq!(header.contains(&format!("{g}_{j}").as_str()), arm, "{profile}: column {g}_{j}");
            }
        }
        let msgs = srex_report::read_mcap(&std::fs::read(find("mcap")).unwrap()).unwrap();
        let count = |topic: &str| msgs.iter().filter(|m| m.topic == topic).count();
        assert_eq!(count("/joint_state"), rows);
        assert_eq!(count(srex_report::ARM_TOPIC), if arm { rows } else { 0 }, "{profile}");
        let tf = msgs.iter().find(|m| m.topic == "/tf").unwrap();
        for t in tf.data["transforms"].as_array().unwrap() {
            if ["upper_arm", "forearm", "hand"].contains(&t["child_frame_id"].as_str().unwrap()) {
                assert_eq!(t["parent_frame_id"], "base_link");
            }
        }
    }
}
