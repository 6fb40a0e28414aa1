//! MCAP round trip with the reader (NaN and ±∞ included), what a killed writer leaves
//! readable (every instant of a streamed log, every cut of a file), a full disk, and CSV export.

#[path = "../../srex-sim/tests/common/mod.rs"]
mod common;

use srex_model::{SrexParams, Subject};
use srex_report::*;
use srex_sim::*;

fn recording() -> Recording<7> {
    recording_of(0.25)
}

fn recording_of(duration_s: f64) -> Recording<7> {
    let tc = TruthConfig { params: SrexParams { subject: Some(Subject::A), ..SrexParams::default() }, error: ParameterError::default() };
    let m = tc.true_model(0);
    let mut p = AnalyticPlant::new(m.clone(), loads_from_model(&m, Friction::srex_default(), &DisturbanceConfig::srex_default(), 2), AnalyticOptions::default());
    let mut rec = common::run_ctc(&mut p, &tc.nominal(), &JointSineTask::elbow_flexion(), SensorConfig::default(), 0, duration_s, 400.0, 40.0);
    rec.metadata.gains = serde_json::json!({"kp": 400.0, "kd": 40.0});
    rec.metadata.extra.insert("note".into(), serde_json::json!("round trip"));
    rec
}

#[test]
fn mcap_round_trip() {
    let rec = recording();
    let mut buf = std::io::Cursor::new(Vec::new());
    let n = write_mcap(&rec, None, &mut buf, &McapOptions::default()).unwrap();
    assert_eq!(n, 1 + 5 * rec.len() as u64);
    let msgs = read_mcap(buf.get_ref()).unwrap();
    assert_eq!(msgs.len() as u64, n);
    let meta = msgs.iter().find(|m| m.topic == "/metadata").unwrap();
    assert_eq!(meta.data["controller"], "CTC-test");
    assert_eq!(meta.data["gains"]["kp"], 400.0);
    assert_eq!(meta.data["joints"], 7);
    assert_eq!(meta.data["term_names"][1], "e");
    assert_eq!(meta.schema, "srex_sim.RunMetadata");
    for topic in TOPICS {
        assert!(msgs.iter().any(|m| m.topic == topic), "missing {topic}");
    }
    let js: Vec<_> = msgs.iter().filter(|m| m.topic == "/joint_state").collect();
    assert_eq!(js.len(), rec.len());
    for (k, m) in js.iter().enumerate() {
        assert_eq!(m.log_time_ns, (rec.t[k] * 1e9).round() as u64);
        for i in 0..7 {
            assert_eq!(m.data["q"][i].as_f64().unwrap(), rec.q[k][i], "JSON keeps f64 exactly");
            assert_eq!(m.data["qd_meas"][i].as_f64().unwrap(), rec.qd_meas[k][i]);
        }
    }
    let k = 100;
    let terms = msgs.iter().filter(|m| m.topic == "/controller_terms").nth(k).unwrap();
    assert_eq!(terms.data["terms"]["v"][3].as_f64().unwrap(), rec.term(k, 0)[3]);
    let cart = msgs.iter().filter(|m| m.topic == "/cartesian").nth(k).unwrap();
    assert_eq!(cart.data["x"]["z"].as_f64().unwrap(), rec.x[k].z);
    let torque = msgs.iter().filter(|m| m.topic == "/torque").nth(k).unwrap();
    assert_eq!(torque.data["tau"][1].as_f64().unwrap(), rec.tau[k][1]);
    // Decimated and uncompressed variants also read back.
    let mut b2 = std::io::Cursor::new(Vec::new());
    let n2 = write_mcap(&rec, None, &mut b2, &McapOptions { compression: None, decimate: 10, ..McapOptions::default() }).unwrap();
    assert_eq!(n2, 1 + 5 * rec.len().div_ceil(10) as u64);
    assert_eq!(read_mcap(b2.get_ref()).unwrap().len() as u64, n2);
    assert!(read_mcap(b"not an mcap file").is_err());
}

#[test]
fn csv_export() {
    let rec = recording();
    let mut out = Vec::new();
    write_csv(&rec, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 9 * 7 + 6 + 2 * 7);
    assert_eq!(header[1], "q_0");
    assert_eq!(*header.last().unwrap(), "e_6");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), rec.len());
    let row: Vec<f64> = rows[10].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(row[0], rec.t[10]);
    assert_eq!(row[1 + 7 * 7 + 2], rec.tau[10][2]);
}

/// A 3-sample recording whose signals hold NaN, +∞ and −∞ in known places (a diverging run).
fn non_finite_recording() -> Recording<7> {
    use nalgebra::{SVector, Vector3};
    let meta = RunMetadata { controller: "diverging".into(), subject: "A".into(), plant: "test".into(), task: "test".into(), seed: 1, sample_period_s: 0.00125, ..Default::default() };
    let mut rec = Recording::new(meta, &["v", "e"], 3);
    for k in 0..3 {
        let f = k as f64;
        let mut q = SVector::<f64, 7>::from_fn(|i, _| 0.1 * i as f64 + f);
        let mut tau = SVector::<f64, 7>::repeat(1.5);
        let mut v = SVector::<f64, 7>::repeat(-2.0);
        let mut x = Vector3::new(0.1, 0.2, 0.3);
        if k >= 1 {
            q[2] = f64::NAN;
            tau[0] = f64::INFINITY;
            tau[6] = f64::NEG_INFINITY;
            v[3] = f64::NAN;
            x.y = f64::INFINITY;
        }
        let meas = mstfl_core::Measurement { q, qd: SVector::repeat(f64::NAN) };
        let reference = mstfl_core::Reference { q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::repeat(-0.0) };
        rec.push(&Sample { t: k as f64 * 0.00125, q, qd: SVector::zeros(), meas, reference, tau, tau_ex: SVector::zeros(), x_d: Vector3::zeros(), x, arm: None, terms: &[v, SVector::repeat(f64::MAX)] });
    }
    rec
}

fn num(v: &serde_json::Value) -> f64 {
    srex_report::json::number(v).unwrap_or_else(|| panic!("not a number of the convention: {v}"))
}

/// `a` and `b` are the same f64 (NaN equals NaN; +0 and −0 differ).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn mcap_keeps_nan_and_infinities() {
    let rec = non_finite_recording();
    let mut buf = Vec::new();
    write_mcap(&rec, None, &mut buf, &McapOptions::default()).unwrap();
    let msgs = read_mcap(&buf).unwrap();
    let pick = |topic: &str| -> Vec<&LoggedMessage> { msgs.iter().filter(|m| m.topic == topic).collect() };
    let (js, tq, terms, cart, refs) = (pick("/joint_state"), pick("/torque"), pick("/controller_terms"), pick("/cartesian"), pick("/reference"));
    assert_eq!(js.len(), 3);
    for k in 0..3 {
        for i in 0..7 {
            assert!(same(num(&js[k].data["q"][i]), rec.q[k][i]), "q[{k}][{i}]");
            assert!(same(num(&js[k].data["qd_meas"][i]), rec.qd_meas[k][i]), "qd_meas[{k}][{i}]");
            assert!(same(num(&tq[k].data["tau"][i]), rec.tau[k][i]), "tau[{k}][{i}]");
            assert!(same(num(&terms[k].data["terms"]["v"][i]), rec.term(k, 0)[i]), "v[{k}][{i}]");
            assert!(same(num(&refs[k].data["qdd_d"][i]), -0.0), "the sign of zero is kept");
        }
        assert!(same(num(&cart[k].data["x"]["y"]), rec.x[k].y));
        assert!(same(num(&cart[k].data["cartesian_error"]["y"]), rec.x[k].y - rec.x_d[k].y));
        assert_eq!(num(&terms[k].data["terms"]["e"][0]), f64::MAX);
    }
    // The spellings on the wire, and the schema that states them.
    assert_eq!(js[1].data["q"][2], "NaN");
    assert_eq!(tq[2].data["tau"][0], "Infinity");
    assert_eq!(tq[2].data["tau"][6], "-Infinity");
    let text = String::from_utf8_lossy(&buf);
    assert!(text.contains(r#""oneOf":[{"type":"number"},{"enum":["NaN","Infinity","-Infinity"]}]"#), "the schema states the convention");
    assert!(!text.contains("null"), "no value is written as null");
    // The CSV writes Rust's spellings, which parse back.
    let mut csv = Vec::new();
    write_csv(&rec, &mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let row: Vec<f64> = csv.lines().nth(2).unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert!(row[1 + 2].is_nan() && row[1 + 7 * 7] == f64::INFINITY && row[1 + 7 * 7 + 6] == f64::NEG_INFINITY);
}

/// The MCAP of [`non_finite_recording`], uncompressed, that the Python tests read
/// (`python/tests/data/nonfinite.mcap`). Set `MSTFL_REGENERATE_FIXTURES=1` to rewrite it
/// after a deliberate change of the writer.
#[test]
fn python_fixture_is_what_the_writer_writes() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/tests/data/nonfinite.mcap");
    let mut buf = Vec::new();
    write_mcap(&non_finite_recording(), None, &mut buf, &McapOptions { compression: None, ..McapOptions::default() }).unwrap();
    if std::env::var_os("MSTFL_REGENERATE_FIXTURES").is_some() {
        std::fs::write(path, &buf).unwrap();
    }
    let committed = std::fs::read(path).expect("python/tests/data/nonfinite.mcap (regenerate with MSTFL_REGENERATE_FIXTURES=1)");
    assert!(committed == buf, "python/tests/data/nonfinite.mcap is stale: regenerate it with MSTFL_REGENERATE_FIXTURES=1");
}

/// A `Write` whose bytes the test can look at while the writer still holds it: what the
/// operating system holds of a file at any instant, i.e. what a SIGKILL leaves.
#[derive(Clone, Default)]
struct Shared(std::rc::Rc<std::cell::RefCell<Vec<u8>>>);
impl std::io::Write for Shared {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_log_killed_at_any_instant_keeps_every_message_before_its_last_flush() {
    // 1.2 s at 1.25 ms: 960 samples, a flush every 0.25 s (200 samples).
    let rec = recording_of(1.2);
    let opts = McapOptions::default();
    let out = Shared::default();
    let mut log = McapLog::<_, 7>::new(out.clone(), &rec.metadata, rec.term_names(), rec.len(), None, &opts).unwrap();
    let (mut seen_len, mut readable) = (usize::MAX, 0u64);
    let (mut worst_msgs, mut worst_s) = (0u64, 0.0f64);
    let mut last_readable_t = 0.0;
    for s in (0..rec.len()).map(|k| rec.sample(k).unwrap()) {
        log.push(&s).unwrap();
        // The file changes only when a chunk is flushed; re-read it then.
        let bytes = out.0.borrow().clone();
        if bytes.len() != seen_len {
            seen_len = bytes.len();
            let (msgs, err) = read_mcap_prefix(&bytes);
            assert!(err.is_some(), "a log still being written has no summary");
            readable = msgs.len() as u64;
            last_readable_t = msgs.last().map_or(0.0, |m| m.log_time_ns as f64 * 1e-9);
        }
        // A SIGKILL now loses the messages written since the last flush.
        let lost = log.messages() - readable;
        if lost > worst_msgs {
            worst_msgs = lost;
            worst_s = s.t - last_readable_t;
        }
    }
    let dt = rec.t[1] - rec.t[0];
    let per_interval = (opts.flush_interval_s / dt).round() as u64;
    println!("worst case of a kill: {worst_msgs} messages lost = {} samples = {worst_s:.4} s of simulated time (flush interval {} s, {per_interval} samples)", worst_msgs / 5, opts.flush_interval_s);
    assert_eq!(worst_msgs % 5, 0, "whole samples are lost");
    assert!(worst_msgs / 5 <= per_interval + 1 && worst_s <= opts.flush_interval_s + dt, "lost {worst_msgs} messages over {worst_s} s");
    assert!(worst_msgs / 5 >= per_interval - 1, "the bound is tight: {worst_msgs}");
    // Finished, the log is a complete, indexed MCAP equal to write_mcap's.
    let (n, _) = log.finish().unwrap();
    let full = out.0.borrow().clone();
    let mut direct = Vec::new();
    assert_eq!(write_mcap(&rec, None, &mut direct, &opts).unwrap(), n);
    assert!(full == direct, "streaming and write_mcap write the same bytes");
    assert_eq!(read_mcap(&full).unwrap().len() as u64, n);
}

#[test]
fn a_file_cut_anywhere_reads_back_as_a_prefix_of_its_messages() {
    let rec = recording_of(0.8);
    let mut full = Vec::new();
    let n = write_mcap(&rec, None, &mut full, &McapOptions::default()).unwrap() as usize;
    let all = read_mcap(&full).unwrap();
    assert_eq!(all.len(), n);
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let mut cuts: Vec<usize> = (0..60)
        .map(|_| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng % full.len() as u64) as usize
        })
        .collect();
    cuts.extend([0, 7, 8, 100, full.len() - 1]);
    let mut max_seen = 0;
    for cut in cuts {
        let (msgs, err) = read_mcap_prefix(&full[..cut]);
        assert!(err.is_some(), "a cut file at {cut} of {} bytes reports how it ended", full.len());
        assert!(msgs.len() <= n);
        assert!(msgs[..] == all[..msgs.len()], "cut at {cut}: the messages read are the first ones of the file");
        max_seen = max_seen.max(msgs.len());
    }
    assert!(max_seen > n / 2, "cuts late in the file keep most messages ({max_seen} of {n})");
    let (msgs, err) = read_mcap_prefix(&full);
    assert!(err.is_none() && msgs.len() == n);
}

/// A writer that accepts `budget` bytes, then fails as a full disk does (ENOSPC).
struct Budget<W> {
    inner: W,
    budget: usize,
}
impl<W: std::io::Write> std::io::Write for Budget<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.budget == 0 {
            return Err(std::io::Error::from_raw_os_error(28));
        }
        let n = buf.len().min(self.budget);
        self.budget -= n;
        self.inner.write(&buf[..n])
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

#[test]
fn a_full_disk_names_the_file_and_leaves_no_file_under_its_name() {
    let rec = recording();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap-full-disk");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for budget in [0, 100, 5_000, 60_000] {
        let path = dir.join("run.mcap");
        let e = srex_report::atomic::write_atomic(&path, |f| write_mcap(&rec, None, Budget { inner: f, budget }, &McapOptions::default())).unwrap_err();
        assert_eq!(e.to_string(), format!("writing {}: No space left on device (os error 28)", path.display()), "budget {budget}");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "budget {budget}: neither the file nor its temporary is left");
    }
    // The same through the CSV writer.
    let path = dir.join("run.csv");
    let e = srex_report::atomic::write_atomic(&path, |f| write_csv(&rec, std::io::BufWriter::new(Budget { inner: f, budget: 50_000 }))).unwrap_err();
    assert!(e.to_string().starts_with(&format!("writing {}: ", path.display())) && e.to_string().contains("os error 28"), "{e}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
