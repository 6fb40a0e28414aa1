//! The fault campaign of `mstfl faults` (30 runs of 8 s on the analytic plant, ~30 s in a
//! debug build on 2 cores): its thresholds, and `docs/faults-table.md` and the README's table
//! are exactly its output. Also the soak's looped task (the soak itself runs alone in
//! `soak.rs`, where the process's memory is its own).

use srex_report::faults::{Campaign, CampaignOptions, FaultRow, campaign, table};
use srex_report::soak::Looped;
use srex_sim::PAPER_SAMPLE_PERIOD_S as P;
use srex_sim::Trajectory;
use srex_sim::faults::{Injection, standard_faults};

/// The deployment configuration's torque-rate limit, N·m/s (mstfl-core's default).
const RATE_LIMIT: f64 = 1000.0;
/// The SREx's largest torque limit, N·m.
const TAU_MAX: f64 = 40.0;
/// Every fault but the count jump is back in the band within this time after its window, s.
const RECOVERY_WITHIN_S: f64 = 1.0;

fn rows_of<'a>(c: &'a Campaign, kind: &'a str) -> impl Iterator<Item = &'a FaultRow> + 'a {
    c.rows.iter().filter(move |r| r.kind == kind)
}

#[test]
fn the_campaign_meets_its_thresholds_and_the_docs_are_its_output() {
    let c = campaign(&CampaignOptions::default(), &|_| {}).unwrap();
    let faults = standard_faults();
    assert_eq!(c.rows.len(), 2 * faults.len());

    // No fault-free run raises an event; nothing is ever non-finite; the torque limits hold.
    assert!(c.baselines.iter().all(|b| b.events == 0), "{:?}", c.baselines);
    for r in &c.rows {
        assert!(r.finite, "{} {}: a non-finite value", r.fault, r.subject);
        assert!(r.max_tau_nm <= TAU_MAX + 1e-9, "{} {}: |τ| {}", r.fault, r.subject, r.max_tau_nm);
    }

    // Detection: what the supervision can see is seen at once (the first sample it can be
    // seen at: a missed cycle at the next call, a stuck encoder when it reads again).
    let detect = |kind: &str, what: &str, ms: f64| {
        for r in rows_of(&c, kind) {
            let d = r.detected.as_deref().unwrap_or("no");
            assert!(d.starts_with(what), "{} {}: detected {d:?}, want {what:?}", r.fault, r.subject);
            let t = r.time_to_detect_ms.unwrap_or(f64::INFINITY);
            assert!((t - ms).abs() < 1e-9, "{} {}: detected after {t} ms, want {ms} ms", r.fault, r.subject);
        }
    };
    // Rows are subject by subject, the faults in order within.
    let with_fault = || c.rows.iter().zip(faults.iter().cycle());
    for (r, f) in with_fault() {
        assert_eq!(r.fault, f.label());
        if let Injection::MissedCycles { cycles } = *f {
            assert_eq!(r.detected.as_deref(), Some("late sample"), "{}", r.fault);
            assert!((r.time_to_detect_ms.unwrap() - cycles as f64 * P * 1e3).abs() < 1e-9, "{} {}", r.fault, r.subject);
        }
    }
    detect("position_spike", "jump on joint 3", 0.0);
    detect("dropout", "stale frame", 0.0);
    detect("count_jump", "latched: q̇ out of range on joint 3", 0.0);
    detect("stuck_encoder", "latched: q̇ out of range on joint 3", 200.0);
    // What it cannot see (inside the dt window, or acting beyond the sensors) it rides
    // through without latching.
    for kind in ["late_cycles", "velocity_noise", "amplifier_saturation", "power_loss", "comm_delay", "spasm", "payload"] {
        for r in rows_of(&c, kind) {
            assert!(!r.latched && r.resets == 0, "{} {}: latched", r.fault, r.subject);
        }
    }
    // A dropout longer than 20 events latches; one operator reset suffices everywhere.
    for r in rows_of(&c, "dropout") {
        assert_eq!(r.latched, r.fault.contains("×40"), "{}", r.fault);
    }
    assert!(c.rows.iter().all(|r| r.resets <= 1), "one reset per fault");

    // Torque rate: within the limit while running, after rejected samples too (the limit
    // applies over each command's own period).
    for (r, _) in with_fault() {
        let bound = RATE_LIMIT * (1.0 + 1e-9);
        assert!(r.max_tau_rate_running_nm_s <= bound, "{} {}: running |τ̇| {} > {bound}", r.fault, r.subject, r.max_tau_rate_running_nm_s);
    }

    // Recovery: every fault but the count jump, within RECOVERY_WITHIN_S of its window's end;
    // the count jump leaves a permanent 1000-count offset (1.8°) the controller cannot see.
    for r in &c.rows {
        if r.kind == "count_jump" {
            assert!(!r.recovered, "{}: a permanent offset cannot be recovered", r.subject);
            continue;
        }
        assert!(r.recovered, "{} {}: not recovered", r.fault, r.subject);
        let t = r.time_to_recover_s.unwrap();
        assert!(t <= RECOVERY_WITHIN_S, "{} {}: recovered after {t} s", r.fault, r.subject);
    }

    // The docs and the README hold exactly this table.
    let md = table(&c);
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let doc = std::fs::read_to_string(format!("{root}/docs/faults-table.md")).unwrap();
    assert!(doc == md, "docs/faults-table.md is not the campaign's output: regenerate it with `mstfl faults --out docs`\n{md}");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    for line in md.lines().filter(|l| !l.is_empty()) {
        assert!(readme.contains(line), "README.md lacks the campaign's line {line:?}: copy docs/faults-table.md into its Faults section");
    }
}

#[test]
fn options_that_cannot_judge_recovery_are_rejected_naming_the_option() {
    let bad = |o: CampaignOptions| o.validate().unwrap_err().field;
    assert_eq!(bad(CampaignOptions { onset_s: f64::NAN, ..Default::default() }), "onset_s");
    assert_eq!(bad(CampaignOptions { duration_s: 3.5, ..Default::default() }), "faults[0]");
    assert_eq!(bad(CampaignOptions { threads: 0, ..Default::default() }), "threads");
    assert_eq!(bad(CampaignOptions { subjects: vec![], ..Default::default() }), "subjects");
    assert!(CampaignOptions::default().validate().is_ok());
}

#[test]
fn the_looped_lap_closes_below_an_encoder_count() {
    let lap = srex_report::reproduce::task_at_speed(1).unwrap();
    let looped = Looped { task: &lap, duration_s: 3600.0 };
    let (end, start) = (looped.reference(15.0 - 1e-9), looped.reference(15.0));
    assert_eq!(start, lap.reference(0.0));
    assert!((end.q - start.q).amax() < std::f64::consts::TAU / 200_000.0, "{:e}", (end.q - start.q).amax());
    // The CLIK correction leaves a residual speed far below the velocity quantum (0.025 rad/s).
    assert!((end.qd - start.qd).amax() < 1e-3, "{:e}", (end.qd - start.qd).amax());
    assert_eq!(looped.duration(), 3600.0);
}

