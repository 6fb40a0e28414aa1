//! The 3-D scene in the MCAP: `/tf` read back and compared with the model's forward
//! kinematics, its rate, the frame tree against the attached URDF, `/scene`, the URDF
//! attachment parsed back, non-finite samples, streaming equal to `write_mcap`.

use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;
use srex_model::{Model, SrexParams, Subject, Workspace, forward_kinematics};
use srex_report::*;
use srex_sim::*;
use std::collections::BTreeMap;

const DT: f64 = 0.00125;

fn params() -> SrexParams {
    SrexParams { subject: Some(Subject::A), ..SrexParams::default() }
}

/// Every joint on its own sine about the home pose: a trajectory that moves all 7 frames.
fn q_at(t: f64) -> SVector<f64, 7> {
    srex_model::srex_home() + SVector::from_fn(|i, _| 0.4 * (1.0 + 0.3 * i as f64) * (std::f64::consts::TAU * (0.7 + 0.23 * i as f64) * t + i as f64).sin())
}

/// `samples` samples at 1.25 ms, `q` from `q_of(k)`.
fn recording(samples: usize, q_of: impl Fn(usize) -> SVector<f64, 7>) -> Recording<7> {
    let meta = RunMetadata { controller: "test".into(), subject: "A".into(), plant: "test".into(), task: "test".into(), seed: 1, sample_period_s: DT, ..Default::default() };
    let mut rec = Recording::new(meta, &["v"], samples);
    for k in 0..samples {
        let q = q_of(k);
        let meas = mstfl_core::Measurement { q, qd: SVector::zeros() };
        let reference = mstfl_core::Reference { q, qd: SVector::zeros(), qdd: SVector::zeros() };
        let z = SVector::zeros();
        rec.push(&Sample { t: k as f64 * DT, q, qd: z, meas, reference, tau: z, tau_ex: z, x_d: Vector3::zeros(), x: Vector3::zeros(), arm: None, terms: &[z] });
    }
    rec
}

fn write(rec: &Recording<7>, scene: &Scene<7>, opts: &McapOptions) -> Vec<u8> {
    let mut buf = Vec::new();
    write_mcap(rec, Some(scene), &mut buf, opts).unwrap();
    buf
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a JSON number: {v}"))
}

fn iso(tf: &Value) -> Isometry3<f64> {
    let (t, r) = (&tf["translation"], &tf["rotation"]);
    let q = nalgebra::Quaternion::new(f(&r["w"]), f(&r["x"]), f(&r["y"]), f(&r["z"]));
    assert!((q.norm() - 1.0).abs() < 1e-12, "unit quaternion: {tf}");
    Isometry3::from_parts(Translation3::new(f(&t["x"]), f(&t["y"]), f(&t["z"])), UnitQuaternion::new_unchecked(q))
}

/// Translation error (m) and rotation error (quaternion distance up to sign).
fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let (qa, qb) = (a.rotation.coords, b.rotation.coords);
    (dt, (qa - qb).norm().min((qa + qb).norm()))
}

/// Base-frame pose of every frame of one `/tf` message, composed along the parents.
fn absolute_poses(msg: &Value) -> BTreeMap<String, Isometry3<f64>> {
    let rel: BTreeMap<String, (String, Isometry3<f64>)> =
        msg["transforms"].as_array().unwrap().iter().map(|tf| (tf["child_frame_id"].as_str().unwrap().to_string(), (tf["parent_frame_id"].as_str().unwrap().to_string(), iso(tf)))).collect();
    let mut out = BTreeMap::new();
    for child in rel.keys() {
        let (mut pose, mut frame, mut hops) = (Isometry3::identity(), child.clone(), 0);
        while frame != "base_link" {
            let (parent, p) = rel.get(&frame).unwrap_or_else(|| panic!("{frame} has no parent in /tf (the tree must reach base_link)"));
            pose = p * pose;
            frame = parent.clone();
            hops += 1;
            assert!(hops <= rel.len(), "cycle through {child}");
        }
        out.insert(child.clone(), pose);
    }
    out
}

/// The expected base-frame pose of every frame: FK of the model at `q`, the segments at their
/// straps (shoulder, elbow, wrist; srex-report scene docs).
fn expected(model: &Model<f64, 7>, q: &SVector<f64, 7>, q_h: Option<&SVector<f64, 7>>) -> BTreeMap<String, Isometry3<f64>> {
    let p = params();
    let mut ws = Workspace::new();
    forward_kinematics(model, &mut ws, q);
    let mut out: BTreeMap<String, Isometry3<f64>> = (0..7).map(|i| (format!("link{}", i + 1), *ws.link_pose(i))).collect();
    out.insert("tool".into(), *ws.tool_pose());
    let straps = [("upper_arm", 2, Isometry3::translation(0.0, 0.0, -p.d_e)), ("forearm", 4, Isometry3::translation(0.0, 0.0, -p.d_w)), ("hand", 6, Isometry3::identity())];
    for (name, link, offset) in straps {
        out.insert(format!("{name}_strap"), ws.link_pose(link) * offset);
    }
    // The segments: on the arm's own chain at `q_h` when given, else where the straps hold them.
    if let Some(q_h) = q_h {
        forward_kinematics(model, &mut ws, q_h);
    }
    for (name, link, offset) in straps {
        out.insert(name.to_string(), ws.link_pose(link) * offset);
    }
    out
}

fn urdf_links(urdf: &str) -> Vec<String> {
    urdf.split("<link name=\"").skip(1).map(|s| s.split('"').next().unwrap().to_string()).collect()
}

#[test]
fn tf_is_the_forward_kinematics_of_every_sample_it_stamps() {
    let rec = recording(1601, |k| q_at(k as f64 * DT)); // 2 s
    let scene = Scene::srex(&params());
    let model = srex_model::srex(&params());
    let bytes = write(&rec, &scene, &McapOptions::default());
    let msgs = read_mcap(&bytes).unwrap();
    let tf: Vec<&LoggedMessage> = msgs.iter().filter(|m| m.topic == "/tf").collect();
    let k_of = |ns: u64| rec.t.iter().position(|t| (t * 1e9).round() as u64 == ns).unwrap_or_else(|| panic!("/tf at {ns} ns is no sample's time"));
    let mut worst = (0.0f64, 0.0f64);
    for m in &tf {
        assert_eq!(m.schema, "foxglove.FrameTransforms");
        let k = k_of(m.log_time_ns);
        for t in m.data["transforms"].as_array().unwrap() {
            let ns = t["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000 + t["timestamp"]["nsec"].as_u64().unwrap();
            assert_eq!(ns, m.log_time_ns, "the transform's timestamp is the sample time");
        }
        let got = absolute_poses(&m.data);
        let want = expected(&model, &rec.q[k], None);
        assert_eq!(got.keys().collect::<Vec<_>>(), want.keys().collect::<Vec<_>>(), "every frame, once");
        for (name, w) in &want {
            let (dt, dr) = pose_error(&got[name], w);
            worst = (worst.0.max(dt), worst.1.max(dr));
            assert!(dt < 1e-12 && dr < 1e-12, "sample {k}, {name}: translation off by {dt:e} m, rotation by {dr:e}");
        }
    }
    println!("{} /tf messages over {} samples; worst error {:e} m, {:e} (quaternion)", tf.len(), rec.len(), worst.0, worst.1);
    // The rate: the first and the last sample, then at most one message per 1/60 s bin of
    // simulated time, and none skipped (every bin holds samples at 800 Hz).
    let ts: Vec<f64> = tf.iter().map(|m| m.log_time_ns as f64 * 1e-9).collect();
    assert_eq!(tf[0].log_time_ns, 0);
    assert_eq!(*ts.last().unwrap(), *rec.t.last().unwrap(), "the last sample has its /tf");
    let bins: Vec<i64> = ts.iter().map(|t| (t * SCENE_RATE_HZ).floor() as i64).collect();
    for w in bins.windows(2).take(bins.len() - 2) {
        assert_eq!(w[1], w[0] + 1, "one /tf per 1/60 s bin: {bins:?}");
    }
    let duration = rec.t.last().unwrap();
    assert!(tf.len() as f64 <= (duration * SCENE_RATE_HZ).floor() + 2.0, "{} messages in {duration} s", tf.len());
    assert_eq!(tf.len(), 121, "2 s at 60 Hz: t = 0, one per bin 1..=119, the bin 120 sample t = 2 s");
}

#[test]
fn the_frames_are_the_urdf_links_and_a_tree_rooted_at_the_base() {
    let rec = recording(200, |k| q_at(k as f64 * DT));
    let scene = Scene::srex(&params());
    let bytes = write(&rec, &scene, &McapOptions::default());
    let msgs = read_mcap(&bytes).unwrap();
    let att = read_mcap_attachments(&bytes).unwrap();
    assert_eq!(att.len(), 1);
    assert_eq!((att[0].name.as_str(), att[0].media_type.as_str(), att[0].log_time_ns), ("srex.urdf", "application/xml", 0));
    let urdf = String::from_utf8(att[0].data.clone()).unwrap();
    assert_eq!(urdf, scene.urdf());
    let desc: Vec<_> = msgs.iter().filter(|m| m.topic == "/robot_description").collect();
    assert_eq!(desc.len(), 1);
    assert_eq!((desc[0].schema.as_str(), desc[0].log_time_ns), ("std_msgs/String", 0));
    assert_eq!(desc[0].data["data"].as_str().unwrap(), urdf, "/robot_description carries the attachment's URDF");
    let links = urdf_links(&urdf);
    assert_eq!(links.len(), 1 + 7 + 1 + 3, "{links:?}");
    let segments = ["upper_arm", "forearm", "hand"];
    for s in segments {
        assert!(links.iter().any(|l| *l == format!("{s}_strap")), "the strap frame of {s} is a URDF link");
        assert!(!links.iter().any(|l| l == s), "the segment {s} moves with the arm: not a fixed URDF link");
    }
    // The tree: every child is a URDF link with one parent, or a segment on base_link (not
    // in the URDF); base_link is the root.
    let tf = msgs.iter().find(|m| m.topic == "/tf").unwrap();
    let mut parent = BTreeMap::new();
    for t in tf.data["transforms"].as_array().unwrap() {
        let (p, c) = (t["parent_frame_id"].as_str().unwrap(), t["child_frame_id"].as_str().unwrap());
        if segments.contains(&c) {
            assert_eq!(p, "base_link", "a segment hangs from the base");
        } else {
            assert!(links.iter().any(|l| l == c) && links.iter().any(|l| l == p), "{p} -> {c} are URDF links");
        }
        assert_ne!(c, "base_link");
        assert!(parent.insert(c.to_string(), p.to_string()).is_none(), "{c} has one parent");
    }
    assert_eq!(parent.len(), links.len() - 1 + segments.len(), "every URDF link but the base, and the segments, are /tf children");
    assert_eq!(absolute_poses(&tf.data).len(), parent.len(), "every chain reaches base_link");
    // Each URDF joint's parent is the /tf parent of its child.
    for j in urdf.split("<joint ").skip(1) {
        let get = |tag: &str| j.split(&format!("<{tag} link=\"")).nth(1).unwrap().split('"').next().unwrap().to_string();
        assert_eq!(parent[&get("child")], get("parent"), "the URDF and /tf agree on the tree");
    }
    // /scene: once at t = 0, entities locked to existing frames, forever.
    let sc: Vec<_> = msgs.iter().filter(|m| m.topic == "/scene").collect();
    assert_eq!(sc.len(), 1);
    assert_eq!((sc[0].schema.as_str(), sc[0].log_time_ns), ("foxglove.SceneUpdate", 0));
    let entities = sc[0].data["entities"].as_array().unwrap();
    assert_eq!(entities.len(), links.len(), "one entity per frame");
    let mut cylinders = 0;
    for e in entities {
        let frame = e["frame_id"].as_str().unwrap();
        assert!(frame == "base_link" || parent.contains_key(frame), "entity on an unknown frame {frame}");
        assert_eq!(e["frame_locked"], true);
        assert_eq!((e["lifetime"]["sec"].as_u64(), e["lifetime"]["nsec"].as_u64()), (Some(0), Some(0)));
        for c in e["cylinders"].as_array().unwrap() {
            cylinders += 1;
            assert!(f(&c["size"]["z"]) > 0.0 && f(&c["size"]["x"]) > 0.0);
            assert_eq!((f(&c["bottom_scale"]), f(&c["top_scale"])), (1.0, 1.0));
        }
    }
    // Links with an offset to the next joint: 2 (upper arm), 4 (forearm), 7 (tool); 3 segments.
    assert_eq!(cylinders, 3 + 3);
    let arm: Vec<f64> = ["upper_arm", "forearm", "hand"].iter().map(|n| f(&entities.iter().find(|e| e["frame_id"] == *n).unwrap()["cylinders"][0]["size"]["z"])).collect();
    assert_eq!(arm, [0.186 * 1.77, 0.146 * 1.77, 0.108 * 1.77].map(|x: f64| x).to_vec(), "Winter's segment lengths for subject A");
    // The attachment parses back into a model with the same kinematics.
    let back = Model::<f64, 7>::from_urdf_str(&urdf, "base_link", "tool").unwrap();
    let model = scene.model();
    let (mut wa, mut wb) = (Workspace::new(), Workspace::new());
    for k in (0..rec.len()).step_by(17) {
        forward_kinematics(model, &mut wa, &rec.q[k]);
        forward_kinematics(&back, &mut wb, &rec.q[k]);
        for i in 0..7 {
            let (dt, dr) = pose_error(wa.link_pose(i), wb.link_pose(i));
            assert!(dt < 1e-12 && dr < 1e-12, "sample {k} link {i}: {dt:e} {dr:e}");
        }
        let (dt, dr) = pose_error(wa.tool_pose(), wb.tool_pose());
        assert!(dt < 1e-12 && dr < 1e-12);
    }
}

#[test]
fn samples_with_non_finite_poses_have_no_tf() {
    // NaN in q from sample 10 to 29; finite again after; 40 samples.
    let rec = recording(40, |k| {
        let mut q = q_at(k as f64 * DT);
        if (10..30).contains(&k) {
            q[3] = if k % 2 == 0 { f64::NAN } else { f64::INFINITY };
        }
        q
    });
    let scene = Scene::srex(&params());
    let opts = McapOptions { scene_rate_hz: f64::INFINITY, ..McapOptions::default() };
    let bytes = write(&rec, &scene, &opts);
    let text = String::from_utf8_lossy(&bytes);
    assert!(!text.contains("null"));
    let msgs = read_mcap(&bytes).unwrap();
    let stamped: Vec<usize> = msgs.iter().filter(|m| m.topic == "/tf").map(|m| (m.log_time_ns as f64 * 1e-9 / DT).round() as usize).collect();
    let want: Vec<usize> = (0..40).filter(|k| !(10..30).contains(k)).collect();
    assert_eq!(stamped, want, "every finite sample at an unlimited rate, none of the non-finite ones");
    // The joint state keeps the non-finite values with the crate's convention.
    let js: Vec<_> = msgs.iter().filter(|m| m.topic == "/joint_state").collect();
    assert_eq!(js[10].data["q"][3], "NaN");
    assert_eq!(js[11].data["q"][3], "Infinity");
    // A run that diverges for good: the last finite sample is the last /tf.
    let rec = recording(40, |k| if k < 25 { q_at(k as f64 * DT) } else { SVector::repeat(f64::NAN) });
    let msgs = read_mcap(&write(&rec, &scene, &McapOptions::default())).unwrap();
    let tf: Vec<u64> = msgs.iter().filter(|m| m.topic == "/tf").map(|m| m.log_time_ns).collect();
    assert_eq!(tf, [0, (14.0 * DT * 1e9f64).round() as u64], "t = 0 and the first sample past 1/60 s; none after the divergence");
}

#[test]
fn rate_and_decimation_options() {
    let rec = recording(101, |k| q_at(k as f64 * DT));
    let scene = Scene::srex(&params());
    let count = |opts: &McapOptions| read_mcap(&write(&rec, &scene, opts)).unwrap().into_iter().filter(|m| m.topic == "/tf").map(|m| m.log_time_ns).collect::<Vec<_>>();
    let ns = |k: usize| (k as f64 * DT * 1e9).round() as u64;
    assert_eq!(count(&McapOptions { scene_rate_hz: f64::INFINITY, ..McapOptions::default() }), (0..101).map(ns).collect::<Vec<_>>());
    // Every 10th sample logged, all of them get a /tf; the last sample (100) is one of them.
    assert_eq!(count(&McapOptions { scene_rate_hz: f64::INFINITY, decimate: 10, ..McapOptions::default() }), (0..101).step_by(10).map(ns).collect::<Vec<_>>());
    // Every 7th: the last sample (100) is not logged, but has its /tf.
    let mut want: Vec<u64> = (0..101).step_by(7).map(ns).collect();
    want.push(ns(100));
    assert_eq!(count(&McapOptions { scene_rate_hz: f64::INFINITY, decimate: 7, ..McapOptions::default() }), want);
    // 100 Hz: one per 10 ms bin = 8 samples.
    assert_eq!(count(&McapOptions { scene_rate_hz: 100.0, ..McapOptions::default() }), [0, 8, 16, 24, 32, 40, 48, 56, 64, 72, 80, 88, 96, 100].map(ns).to_vec());
    for bad in [0.0, -1.0, f64::NAN] {
        let e = write_mcap(&rec, Some(&scene), Vec::new(), &McapOptions { scene_rate_hz: bad, ..McapOptions::default() }).unwrap_err();
        assert!(e.to_string().contains("scene_rate_hz"), "{e}");
    }
}

#[test]
fn streaming_with_a_scene_writes_what_write_mcap_writes() {
    let rec = recording(700, |k| q_at(k as f64 * DT));
    let scene = Scene::srex(&params());
    let opts = McapOptions::default();
    let mut log = McapLog::<_, 7>::new(Vec::new(), &rec.metadata, rec.term_names(), rec.len(), Some(&scene), &opts).unwrap();
    // Before the first sample the metadata, the URDF and the scene are already written out
    // (flushed), so a run killed now leaves them readable.
    assert_eq!(log.flushes(), 1);
    for k in 0..rec.len() {
        log.push(&rec.sample(k).unwrap()).unwrap();
    }
    let (n, streamed) = log.finish().unwrap();
    let direct = write(&rec, &scene, &opts);
    assert!(streamed == direct, "streaming and write_mcap write the same bytes");
    let msgs = read_mcap(&direct).unwrap();
    assert_eq!(msgs.len() as u64, n);
    let head: Vec<&str> = msgs.iter().take(3).map(|m| m.topic.as_str()).collect();
    assert_eq!(head, ["/metadata", "/robot_description", "/scene"]);
    // A file cut right after the attachment still reads the metadata and the scene.
    let (cut, _) = read_mcap_prefix(&direct[..direct.len() / 2]);
    assert!(cut.iter().any(|m| m.topic == "/scene") && cut.iter().any(|m| m.topic == "/tf"));
    // Without a scene, none of the 3-D topics.
    let mut plain = Vec::new();
    write_mcap(&rec, None, &mut plain, &opts).unwrap();
    assert!(read_mcap(&plain).unwrap().iter().all(|m| !SCENE_TOPICS.contains(&m.topic.as_str())));
    assert!(read_mcap_attachments(&plain).unwrap().is_empty());
}

#[test]
fn the_scene_of_a_run_follows_its_subject_label() {
    let meta = |s: &str| RunMetadata { subject: s.into(), ..Default::default() };
    assert_eq!(Scene::of_run(&meta("A")).unwrap().segments().len(), 3);
    assert_eq!(Scene::of_run(&meta("none")).unwrap().segments().len(), 0);
    let custom = Scene::of_run(&meta("1.5 m, 60 kg")).unwrap();
    assert_eq!(custom.segments()[0].length_m, 0.186 * 1.5);
    let e = Scene::of_run(&meta("C")).unwrap_err();
    assert!(e.to_string().contains("metadata.subject"), "{e}");
    // A bad segment is refused with its field named.
    let mut seg = Scene::srex(&params()).segments()[0].clone();
    seg.link = 7;
    let e = Scene::new(srex_model::srex(&params()), "x", vec![seg]).unwrap_err();
    assert!(e.to_string().contains("segments[0].link"), "{e}");
    let mut seg = Scene::srex(&params()).segments()[0].clone();
    seg.name = "link3".into();
    let e = Scene::new(srex_model::srex(&params()), "x", vec![seg]).unwrap_err();
    assert!(e.to_string().contains("segments[0].name"), "{e}");
    // An offset the URDF exporter would refuse (beyond ±1e6 m) is refused here, with the field.
    let mut seg = Scene::srex(&params()).segments()[1].clone();
    seg.offset.translation.vector[2] = 2e6;
    let e = Scene::new(srex_model::srex(&params()), "x", vec![seg]).unwrap_err();
    assert!(e.to_string().contains("segments[0].offset"), "{e}");
}

/// `docs/foxglove-layout.json` names topics, fields and frames that a run's MCAP has.
#[test]
fn the_foxglove_layout_names_what_the_log_holds() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/foxglove-layout.json")).unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let rec = recording(10, |k| q_at(k as f64 * DT));
    let msgs = read_mcap(&write(&rec, &Scene::srex(&params()), &McapOptions::default())).unwrap();
    let first = |topic: &str| msgs.iter().find(|m| m.topic == topic).unwrap_or_else(|| panic!("layout topic {topic} is not in the log"));
    let panels = layout["configById"].as_object().unwrap();
    let mut plotted = 0;
    for (id, cfg) in panels {
        if id.starts_with("Plot!") {
            for p in cfg["paths"].as_array().unwrap() {
                // `/topic.field[i]`
                let v = p["value"].as_str().unwrap();
                let (topic, rest) = v[1..].split_once('.').map(|(t, r)| (format!("/{t}"), r)).unwrap();
                let (field, index) = rest.trim_end_matches(']').split_once('[').unwrap();
                let value = &first(&topic).data[field][index.parse::<usize>().unwrap()];
                assert!(value.is_number(), "{v} is a number of the log, got {value}");
                plotted += 1;
            }
        } else if id.starts_with("3D!") {
            assert_eq!(cfg["followTf"], "base_link");
            for topic in cfg["topics"].as_object().unwrap().keys() {
                assert!(SCENE_TOPICS.contains(&topic.as_str()));
                first(topic);
            }
        } else if id.starts_with("RawMessages!") {
            first(cfg["topicPath"].as_str().unwrap());
        }
    }
    assert_eq!(plotted, 2 * 7 + 7, "q and q_d of every joint, and tau");
    // The layout tree holds exactly the configured panels.
    fn leaves(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::String(s) => out.push(s.clone()),
            Value::Object(m) => ["first", "second"].iter().for_each(|k| leaves(&m[*k], out)),
            _ => panic!("layout node {v}"),
        }
    }
    let mut ids = Vec::new();
    leaves(&layout["layout"], &mut ids);
    ids.sort();
    assert_eq!(ids, panels.keys().cloned().collect::<Vec<_>>());
}

/// The cost of the scene in a 20 s run's MCAP (the paper's setting, subject A, MSTFLTDC on
/// the triangle task, default options). `cargo test --release -p srex-report --test scene --
/// --ignored --nocapture mcap_size`.
#[test]
#[ignore = "a 20 s simulation: run in release"]
fn mcap_size_of_a_20_s_run_with_and_without_the_scene() {
    let mut cfg = RunConfig::paper(Subject::A, ControllerSpec::Mstfltdc(mstfl_core::MstflGains::paper()), 1);
    cfg.duration_s = Some(20.0);
    let task = srex_report::reproduce::task_at_speed(1).unwrap();
    let res = srex_sim::run(&cfg, &task).unwrap();
    let (mut plain, mut with) = (Vec::new(), Vec::new());
    let n0 = write_mcap(&res.recording, None, &mut plain, &McapOptions::default()).unwrap();
    let n1 = write_mcap(&res.recording, Some(&Scene::srex(&cfg.truth.params)), &mut with, &McapOptions::default()).unwrap();
    let tf = read_mcap(&with).unwrap().iter().filter(|m| m.topic == "/tf").count();
    println!(
        "20 s run, {} samples: without the scene {} bytes ({n0} messages), with it {} bytes ({n1} messages, {tf} on /tf): +{} bytes (+{:.1} %)",
        res.recording.len(),
        plain.len(),
        with.len(),
        with.len() - plain.len(),
        100.0 * (with.len() as f64 / plain.len() as f64 - 1.0)
    );
    assert_eq!(tf, 20 * 60 + 1, "one per 1/60 s and the last sample");
}

/// A short `srex`-profile run (the arm on cuffs): its `/tf` draws the segments from FK of the
/// recorded `q_h`, which the cuffs' deflection moves away from the rigid (strap) poses; the
/// arm's signals are in `/arm_state` and the CSV. The ideal run has neither.
#[test]
fn the_compliant_arm_is_drawn_where_it_is() {
    let task = TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_default());
    let mut cfg = RunConfig::srex(Subject::A, ControllerSpec::Tdc(ControllerSpec::baseline_pd()), 1);
    cfg.nominal = NominalSpec::ModelFree { scale: 0.2 };
    cfg.plant = PlantKind::Analytic;
    cfg.duration_s = Some(0.4);
    let rec = run(&cfg, &task).unwrap().recording;
    assert!(rec.has_arm());
    let scene = Scene::of_run(&rec.metadata).unwrap();
    let model = scene.model().clone();
    let bytes = write(&rec, &scene, &McapOptions::default());
    let msgs = read_mcap(&bytes).unwrap();
    let tf: Vec<&LoggedMessage> = msgs.iter().filter(|m| m.topic == "/tf").collect();
    assert!(tf.len() > 20);
    let (mut worst, mut moved) = (0.0f64, 0.0f64);
    for m in &tf {
        let k = rec.t.iter().position(|t| (t * 1e9).round() as u64 == m.log_time_ns).unwrap();
        let got = absolute_poses(&m.data);
        let want = expected(&model, &rec.q[k], Some(&rec.q_h[k]));
        let rigid = expected(&model, &rec.q[k], None);
        assert_eq!(got.keys().collect::<Vec<_>>(), want.keys().collect::<Vec<_>>());
        for (name, w) in &want {
            let (dt, dr) = pose_error(&got[name], w);
            worst = worst.max(dt.max(dr));
            assert!(dt < 1e-12 && dr < 1e-12, "sample {k}, {name}: off by {dt:e} m, {dr:e}");
        }
        for s in ["upper_arm", "forearm", "hand"] {
            // The strap frame stays on the exoskeleton (checked above: `want` holds it at `q`);
            // the segment is where the arm is.
            moved = moved.max(pose_error(&got[s], &rigid[s]).0);
        }
    }
    let deflection = rec.q_h.iter().zip(&rec.q).map(|(h, q)| (h - q).amax()).fold(0.0, f64::max);
    println!("srex run: {} /tf, worst {worst:e}; cuff deflection up to {deflection:e} rad moves a segment up to {moved:e} m from its strap", tf.len());
    assert!(deflection > 1e-3, "the cuffs deflect: {deflection} rad");
    assert!(moved > 1e-4, "the segments are not drawn rigidly: {moved} m");
    // `/arm_state`: one per sample, q_h and qd_h as recorded.
    let arm: Vec<&LoggedMessage> = msgs.iter().filter(|m| m.topic == ARM_TOPIC).collect();
    assert_eq!(arm.len(), rec.len());
    assert_eq!(arm[0].schema, "srex_sim.ArmState");
    for (k, m) in arm.iter().enumerate().step_by(37) {
        for (name, v) in [("q_h", &rec.q_h[k]), ("qd_h", &rec.qd_h[k])] {
            let got: Vec<f64> = m.data[name].as_array().unwrap().iter().map(f).collect();
            assert_eq!(got, v.as_slice(), "{name} at sample {k}");
        }
    }
    // CSV: the arm's 14 columns after the 9 joint groups, values as recorded.
    let mut csv = Vec::new();
    write_csv(&rec, &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 11 * 7 + 6 + rec.term_names().len() * 7);
    assert_eq!((header[1 + 9 * 7], header[1 + 10 * 7], header[1 + 11 * 7 - 1]), ("q_h_0", "qd_h_0", "qd_h_6"));
    let row: Vec<f64> = lines.nth(3).unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(&row[1 + 9 * 7..1 + 10 * 7], rec.q_h[3].as_slice());
    assert_eq!(&row[1 + 10 * 7..1 + 11 * 7], rec.qd_h[3].as_slice());
    // The same run without the arm: no /arm_state, no arm columns.
    cfg.human = None;
    let rec = run(&cfg, &task).unwrap().recording;
    assert!(!rec.has_arm());
    let msgs = read_mcap(&write(&rec, &scene, &McapOptions::default())).unwrap();
    assert!(!msgs.iter().any(|m| m.topic == ARM_TOPIC));
    let mut csv = Vec::new();
    write_csv(&rec, &mut csv).unwrap();
    assert!(!String::from_utf8(csv).unwrap().lines().next().unwrap().contains("q_h"));
}
