//! `mstfl faults` and `mstfl soak` as a user runs them: bad arguments fail cleanly naming the
//! setting; a short soak passes and writes its report. (The full campaign runs in
//! srex-report's tests, against `docs/faults-table.md`.)

use std::process::Command;

fn mstfl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mstfl")).args(args).output().expect("runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn bad_arguments_fail_cleanly_naming_the_setting() {
    let cases: &[(&[&str], &str)] = &[
        (&["faults", "--threads", "0"], "threads"),
        (&["faults", "--seed", "x"], "--seed"),
        (&["soak", "--duration-s", "nan"], "duration_s"),
        (&["soak", "--duration-s", "1e9"], "duration_s"),
        (&["soak", "--mean-interval-s", "0"], "faults.random.mean_interval_s"),
    ];
    for (args, want) in cases {
        let (code, _, err) = mstfl(args);
        assert_ne!(code, 0, "{args:?} must fail");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(err.contains("error") && err.contains(want), "{args:?}: the message must name {want:?}: {err}");
    }
}

#[test]
fn a_short_soak_passes_and_writes_its_report() {
    let dir = concat!(env!("CARGO_TARGET_TMPDIR"), "/cli-soak");
    let (code, out, err) = mstfl(&["soak", "--duration-s", "8", "--mean-interval-s", "0.5", "--out", dir]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("non-finite samples: 0"), "{out}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(format!("{dir}/soak.json")).unwrap()).unwrap();
    assert_eq!(json["samples"], 6400);
    assert!(json["counts"]["injected"].as_u64().unwrap() >= 3, "{json}");
    assert_eq!(std::fs::read_to_string(format!("{dir}/soak.md")).unwrap(), out);
}
