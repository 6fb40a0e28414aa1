//! The paper reproduction (Table 2, Figs. 4–13) and the fair STSMC comparison.
//!
//! For each subject (A, B of the paper's Section 3) on the rapier plant
//! ([`RunConfig::paper`]: parameter error, friction, disturbance, encoder quantisation):
//!
//! - MSTFLTDC with Table 1's gains (`gains = "paper"`);
//! - STSMC with Table 1's gains (`"paper"`) — the paper gives no STSMC gains;
//! - STSMC over the grid [`STSMC_SWEEP_LAMBDA1`] × [`STSMC_SWEEP_LAMBDA2`] (`"sweep"`), and
//!   `"tuned"` = the sweep point with the smallest joint RMS error whose RMS torque is at
//!   most [`TUNED_TORQUE_RATIO`] × MSTFLTDC's;
//! - TDC, CTC and PID with [`baseline_gains`] (`"tuned"` by hand once, fixed here).
//!
//! The Pareto check: no sweep point has both RMS error and chattering index `≤` MSTFLTDC's
//! ([`Reproduction::dominated_by`]).

use crate::plots::{DESIRED, MEASURED, Marker, PALETTE, ScatterGroup, ScatterPoint, run_figure_jobs, scatter_groups, torque_overlay};
use crate::run_dir::RunDir;
use crate::{McapOptions, Scene, write_csv, write_mcap};
use mstfl_core::StsmcGains;
use serde::Serialize;
use srex_model::Subject;
use srex_sim::{ConfigError, ControllerSpec, Metrics, PlantKind, RunConfig, RunResult, TriangleTask, TriangleTaskConfig, TruthConfig, run_many_with};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// λ₁ values of the STSMC sweep (every joint).
pub const STSMC_SWEEP_LAMBDA1: [f64; 6] = [10.0, 20.0, 40.0, 60.0, 100.0, 150.0];
/// λ₂ values of the STSMC sweep (every joint).
pub const STSMC_SWEEP_LAMBDA2: [f64; 7] = [2.0, 20.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0];
/// `tuned` STSMC may use at most this multiple of MSTFLTDC's RMS torque.
pub const TUNED_TORQUE_RATIO: f64 = 1.25;

/// Surface slope `ρ` of every STSMC sweep point, 1/s (Table 1's).
pub const STSMC_SWEEP_RHO: f64 = 3.2;

/// Gains of the extra baselines ([`ControllerSpec::default_for`]): TDC and CTC with the PD of
/// [`srex_sim::BASELINE_PD_OMEGA`] (`ω = 20 rad/s`, critically damped: `K_p = 400 s⁻²,
/// K_d = 40 s⁻¹`); PID [`srex_sim::BASELINE_PID`] (`K_p = 200 N·m/rad, K_i = 100
/// N·m/(rad·s), K_d = 10 N·m·s/rad`) with RNEA gravity feed-forward.
pub fn baseline_gains() -> [ControllerSpec; 3] {
    [ControllerSpec::Tdc(ControllerSpec::baseline_pd()), ControllerSpec::Ctc(ControllerSpec::baseline_pd()), ControllerSpec::Pid(ControllerSpec::baseline_pid())]
}

/// Options of [`reproduce`].
#[derive(Clone, Debug)]
pub struct ReproduceOptions {
    /// Run length, s; `None` = one lap of the triangle task.
    pub duration_s: Option<f64>,
    /// Master seed of every run.
    pub seed: u64,
    /// Physics.
    pub plant: PlantKind,
    /// Worker threads for the independent runs.
    pub threads: usize,
    /// Subjects to run, with their labels.
    pub subjects: Vec<(String, Subject)>,
    /// STSMC sweep grid `(λ₁, λ₂)`.
    pub sweep: Vec<(f64, f64)>,
    /// When set (e.g. by a signal handler), running runs stop after their current sample and
    /// no new run starts ([`srex_sim::run_many_with`]); the results are then incomplete and
    /// the caller should discard them. Default none.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for ReproduceOptions {
    fn default() -> Self {
        let sweep = STSMC_SWEEP_LAMBDA1.iter().flat_map(|&l1| STSMC_SWEEP_LAMBDA2.iter().map(move |&l2| (l1, l2))).collect();
        Self {
            duration_s: None,
            seed: 1,
            plant: PlantKind::Rapier,
            threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
            subjects: vec![("A".into(), Subject::A), ("B".into(), Subject::B)],
            sweep,
            cancel: None,
        }
    }
}

/// One row of the results (one run).
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// "A" or "B".
    pub subject: String,
    /// "MSTFLTDC", "STSMC", "TDC", "CTC" or "PID".
    pub controller: String,
    /// "paper", "tuned" or "sweep".
    pub gains: String,
    /// λ₁ for STSMC rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda1: Option<f64>,
    /// λ₂ for STSMC rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda2: Option<f64>,
    /// The run's metrics (flattened into the row's JSON: `rms_error_rad`, …).
    #[serde(flatten)]
    pub metrics: Metrics,
    /// Stable by [`srex_sim::Stability`] (no fault, finite, errors and saturation within bounds, no limit cycle).
    pub stable: bool,
    /// Why the run is not stable (empty when stable): [`srex_sim::Stability::describe`].
    pub unstable_reasons: Vec<String>,
    /// Master seed.
    pub seed: u64,
}

impl Row {
    fn new(subject: &str, spec: &ControllerSpec, gains: &str, r: &RunResult, seed: u64) -> Self {
        let (lambda1, lambda2) = match spec {
            ControllerSpec::Stsmc(g) => (Some(g.lambda1()[0]), Some(g.lambda2()[0])),
            _ => (None, None),
        };
        Self {
            subject: subject.into(),
            controller: spec.name().into(),
            gains: gains.into(),
            lambda1,
            lambda2,
            metrics: r.metrics.clone(),
            stable: r.stable(),
            unstable_reasons: r.stability().describe(),
            seed,
        }
    }
}

/// Velocity-noise levels of the TDE noise study (white, added to the encoder-derived
/// velocity), rad/s.
pub const NOISE_STD: [f64; 4] = [0.0, 0.001, 0.002, 0.005];
/// Low-pass cut-offs on `ĥ` of the noise study, Hz (0 = unfiltered, the paper's TDE).
pub const NOISE_CUTOFF_HZ: [f64; 4] = [0.0, 30.0, 100.0, 200.0];

/// One point of the TDE noise study: MSTFLTDC (Table 1), subject A.
#[derive(Clone, Debug, Serialize)]
pub struct NoiseRow {
    /// Velocity noise standard deviation, rad/s.
    pub velocity_noise_std: f64,
    /// Cut-off of the low-pass on `ĥ`, Hz (0 = off).
    pub tde_cutoff_hz: f64,
    /// Joint RMS error norm, rad.
    pub rms_error_rad: f64,
    /// Chattering index.
    pub chattering: f64,
    /// RMS torque norm, N·m.
    pub rms_torque_nm: f64,
    /// Stable run.
    pub stable: bool,
}

/// What [`reproduce`] returns.
#[derive(Debug)]
pub struct Reproduction {
    /// The TDE noise study (velocity noise × `ĥ` low-pass cut-off), MSTFLTDC subject A.
    pub noise: Vec<NoiseRow>,
    /// Every run's metrics: per subject MSTFLTDC paper, STSMC paper, STSMC tuned, TDC, CTC,
    /// PID, then the sweep.
    pub rows: Vec<Row>,
    /// The full runs of the non-sweep rows, in the same order as those rows, for figures and
    /// logs: `(row index, run)`.
    pub runs: Vec<(usize, RunResult)>,
}

impl Reproduction {
    /// The row of `subject`, `controller`, `gains`.
    pub fn row(&self, subject: &str, controller: &str, gains: &str) -> Option<&Row> {
        self.rows.iter().find(|r| r.subject == subject && r.controller == controller && r.gains == gains)
    }

    /// Sweep points of `subject` with both RMS error and chattering `≤` MSTFLTDC's (should be none).
    pub fn dominated_by(&self, subject: &str) -> Vec<&Row> {
        let Some(m) = self.row(subject, "MSTFLTDC", "paper") else { return vec![] };
        self.rows
            .iter()
            .filter(|r| r.subject == subject && r.gains == "sweep" && r.metrics.rms_error_rad <= m.metrics.rms_error_rad && r.metrics.chattering <= m.metrics.chattering)
            .collect()
    }
}

/// The triangle task built on the nominal model of the default SREx.
pub fn default_task() -> TriangleTask<7> {
    TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_default())
}

/// The triangle task at `speed` × the paper's pace ([`TriangleTaskConfig::srex_at_speed`]:
/// laps of 15 s / `speed`, 15 s in total); `speed = 1` is [`default_task`].
pub fn task_at_speed(speed: usize) -> Result<TriangleTask<7>, ConfigError> {
    Ok(TriangleTask::new(&TruthConfig::with_subject(Subject::A).nominal(), TriangleTaskConfig::srex_at_speed(speed)?))
}

/// Number of runs [`reproduce`] makes with `opts` (for a progress bar).
pub fn run_count(opts: &ReproduceOptions) -> usize {
    opts.subjects.len() * (5 + opts.sweep.len()) + NOISE_STD.len() * NOISE_CUTOFF_HZ.len()
}

impl ReproduceOptions {
    /// Checks the options (threads `1 ..= 256`, at least one subject, finite positive sweep
    /// gains, and the run configuration they give, by [`RunConfig::validate`]: a positive
    /// finite duration, the plant) before any run starts; each run's configuration is checked
    /// again when it runs.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(1..=256).contains(&self.threads) {
            return Err(ConfigError::new("threads", format!("must be in 1 ..= 256 (got {})", self.threads)));
        }
        if self.subjects.is_empty() {
            return Err(ConfigError::new("subjects", "must name at least one subject"));
        }
        for (i, &(l1, l2)) in self.sweep.iter().enumerate() {
            StsmcGains::<f64, 7>::uniform(STSMC_SWEEP_RHO, l1, l2).map_err(|e| ConfigError::new(format!("sweep[{i}].{}", e.parameter), e.reason))?;
        }
        self.config(Subject::A, ControllerSpec::mstfltdc_paper()).validate()
    }

    /// The run configuration of `spec` on `subject` with these options' plant, seed and duration.
    fn config(&self, subject: Subject, spec: ControllerSpec) -> RunConfig {
        let mut c = RunConfig::paper(subject, spec, self.seed);
        c.plant = self.plant;
        c.duration_s = self.duration_s;
        c
    }
}

/// Runs the reproduction ([`ReproduceOptions::validate`] first; every run through
/// [`run_many_with`] with the options' cancel flag). `progress` is called once per finished run with the controller name.
pub fn reproduce(opts: &ReproduceOptions, progress: &(dyn Fn(&str) + Sync)) -> Result<Reproduction, ConfigError> {
    opts.validate()?;
    let task = default_task();
    let cfg = |subject: Subject, spec: ControllerSpec| opts.config(subject, spec);
    // Stage 1: everything but tuned STSMC (which needs MSTFLTDC's torque and the sweep).
    let mut jobs = Vec::new();
    let mut labels = Vec::new();
    for (name, subject) in &opts.subjects {
        let (name, subject) = (name.as_str(), *subject);
        let mut fixed = vec![(ControllerSpec::mstfltdc_paper(), "paper"), (ControllerSpec::stsmc_paper(), "paper")];
        fixed.extend(baseline_gains().map(|s| (s, "tuned")));
        for (spec, g) in fixed {
            jobs.push(cfg(subject, spec));
            labels.push((name, spec, g));
        }
        for &(l1, l2) in &opts.sweep {
            let spec = ControllerSpec::Stsmc(StsmcGains::uniform(STSMC_SWEEP_RHO, l1, l2).map_err(|e| ConfigError::new(format!("sweep.{}", e.parameter), e.reason))?);
            jobs.push(cfg(subject, spec));
            labels.push((name, spec, "sweep"));
        }
    }
    let n_main = jobs.len();
    let mut noise_points = Vec::new();
    for &sd in &NOISE_STD {
        for &fc in &NOISE_CUTOFF_HZ {
            let mut c = cfg(Subject::A, ControllerSpec::mstfltdc_paper());
            c.sensor.velocity_noise_std = sd;
            c.tde_cutoff_hz = fc;
            jobs.push(c);
            noise_points.push((sd, fc));
        }
    }
    let mut results = Vec::with_capacity(jobs.len());
    for r in run_many_with(&jobs, &task, opts.threads, &|i, _| progress(jobs[i].controller.name()), opts.cancel.as_deref()) {
        results.push(r?);
    }
    let noise = results
        .split_off(n_main)
        .iter()
        .zip(&noise_points)
        .map(|(r, &(sd, fc))| NoiseRow {
            velocity_noise_std: sd,
            tde_cutoff_hz: fc,
            rms_error_rad: r.metrics.rms_error_rad,
            chattering: r.metrics.chattering,
            rms_torque_nm: r.metrics.rms_torque_nm,
            stable: r.stable(),
        })
        .collect();
    let rows_all: Vec<Row> = labels.iter().zip(&results).map(|((s, spec, g), r)| Row::new(s, spec, g, r, opts.seed)).collect();

    let mut rows = Vec::new();
    let mut runs = Vec::new();
    let mut results: Vec<Option<RunResult>> = results.into_iter().map(Some).collect();
    for (name, _) in &opts.subjects {
        let idx: Vec<usize> = (0..rows_all.len()).filter(|&i| &rows_all[i].subject == name).collect();
        let m_tau = idx.iter().map(|&i| &rows_all[i]).find(|r| r.controller == "MSTFLTDC").map_or(f64::INFINITY, |r| r.metrics.rms_torque_nm);
        let tuned = idx
            .iter()
            .copied()
            .filter(|&i| rows_all[i].gains == "sweep" && rows_all[i].stable && rows_all[i].metrics.rms_torque_nm <= TUNED_TORQUE_RATIO * m_tau)
            .min_by(|&a, &b| rows_all[a].metrics.rms_error_rad.total_cmp(&rows_all[b].metrics.rms_error_rad));
        let mut push_run = |i: usize, gains: &str, rows: &mut Vec<Row>, runs: &mut Vec<(usize, RunResult)>, keep: bool| {
            let mut r = rows_all[i].clone();
            r.gains = gains.into();
            rows.push(r);
            if keep {
                if let Some(run) = results[i].take() {
                    runs.push((rows.len() - 1, run));
                }
            }
        };
        // Order: MSTFLTDC paper, STSMC paper, STSMC tuned, TDC, CTC, PID.
        push_run(idx[0], "paper", &mut rows, &mut runs, true);
        push_run(idx[1], "paper", &mut rows, &mut runs, true);
        if let Some(t) = tuned {
            push_run(t, "tuned", &mut rows, &mut runs, true);
        }
        for &i in &idx[2..5] {
            push_run(i, "tuned", &mut rows, &mut runs, true);
        }
        for &i in &idx[5..] {
            push_run(i, "sweep", &mut rows, &mut runs, false);
        }
    }
    Ok(Reproduction { noise, rows, runs })
}

/// The paper's Table 2 (experiment): `(subject, MSTFLTDC ‖e‖, MSTFLTDC ‖τ‖, STSMC ‖e‖, STSMC ‖τ‖)`.
pub const PAPER_TABLE_2: [(&str, f64, f64, f64, f64); 2] = [("A", 0.0150, 2.6908, 0.0588, 3.2147), ("B", 0.0129, 2.5811, 0.0544, 3.3827)];

fn ratio(a: f64, b: f64) -> String {
    format!("{:.3}", a / b)
}

/// The Markdown table of results, side by side with the paper's Table 2, and the checks.
pub fn table(rep: &Reproduction, elapsed_s: f64, opts: &ReproduceOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Reproduction of Table 2 (simulation, {} plant, seed {})\n", opts.plant.name(), opts.seed);
    let _ = writeln!(s, "| subject | controller | gains | ‖e‖_RMS (rad) | Cartesian RMS (m) | max \\|e\\| (rad) | ‖τ‖_RMS (N·m) | chattering | TV (N·m/s) | stable |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for r in rep.rows.iter().filter(|r| r.gains != "sweep") {
        let gains = match (r.lambda1, r.lambda2) {
            (Some(l1), Some(l2)) => format!("{} (λ₁={l1}, λ₂={l2})", r.gains),
            _ => r.gains.clone(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.5} | {:.5} | {:.4} | {:.3} | {:.4} | {:.0} | {} |",
            r.subject, r.controller, gains, r.metrics.rms_error_rad, r.metrics.rms_error_cartesian_m, r.metrics.max_error_rad, r.metrics.rms_torque_nm, r.metrics.chattering, r.metrics.torque_tv_per_s, if r.stable { "yes" } else { "NO" }
        );
    }
    let _ = writeln!(s, "\n### Side by side with the paper (ratios MSTFLTDC / STSMC)\n");
    let _ = writeln!(s, "| subject | source | MSTFLTDC ‖e‖ | MSTFLTDC ‖τ‖ | STSMC ‖e‖ | STSMC ‖τ‖ | error ratio | torque ratio | chattering ratio |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for (subj, me, mt, se, st) in PAPER_TABLE_2 {
        let _ = writeln!(s, "| {subj} | paper (experiment) | {me:.4} | {mt:.4} | {se:.4} | {st:.4} | {} | {} | – |", ratio(me, se), ratio(mt, st));
        let m = rep.row(subj, "MSTFLTDC", "paper");
        for g in ["tuned", "paper"] {
            if let (Some(m), Some(t)) = (m, rep.row(subj, "STSMC", g)) {
                let _ = writeln!(
                    s,
                    "| {subj} | this, STSMC {g} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {} |",
                    m.metrics.rms_error_rad, m.metrics.rms_torque_nm, t.metrics.rms_error_rad, t.metrics.rms_torque_nm,
                    ratio(m.metrics.rms_error_rad, t.metrics.rms_error_rad), ratio(m.metrics.rms_torque_nm, t.metrics.rms_torque_nm), ratio(m.metrics.chattering, t.metrics.chattering)
                );
            }
        }
    }
    let _ = writeln!(s, "\n### Checks (targets of the reproduction)\n");
    for (subj, _) in &opts.subjects {
        let subj = subj.as_str();
        let (Some(m), Some(t)) = (rep.row(subj, "MSTFLTDC", "paper"), rep.row(subj, "STSMC", "tuned")) else {
            let _ = writeln!(s, "- subject {subj}: no tuned STSMC (no sweep point within {TUNED_TORQUE_RATIO}× MSTFLTDC's torque)");
            continue;
        };
        let dom = rep.dominated_by(subj);
        let ok = |b: bool| if b { "ok" } else { "MISSED" };
        let er = m.metrics.rms_error_rad / t.metrics.rms_error_rad;
        let tr = m.metrics.rms_torque_nm / t.metrics.rms_torque_nm;
        let cr = m.metrics.chattering / t.metrics.chattering;
        let _ = writeln!(s, "- subject {subj}: error ratio {er:.3} (≤ 0.35: {}), torque ratio {tr:.3} (≤ 1.0: {}), chattering ratio {cr:.3} (≤ 0.2: {}), MSTFLTDC max error {:.2}° (≤ 3°: {}), sweep points dominating MSTFLTDC: {} ({})",
            ok(er <= 0.35), ok(tr <= 1.0), ok(cr <= 0.2), m.metrics.max_error_rad.to_degrees(), ok(m.metrics.max_error_rad.to_degrees() <= 3.0), dom.len(), ok(dom.is_empty()));
    }
    let _ = writeln!(s, "\n### TDE and velocity noise (MSTFLTDC, Table 1 gains, subject A)\n");
    let _ = writeln!(s, "TDE differentiates the measured velocity (÷ t_s = 800×). Each cell: joint RMS error (rad) / chattering index, for white velocity noise added to the encoder's backward-difference velocity and a first-order low-pass on ĥ.\n");
    let cut: Vec<f64> = {
        let mut c: Vec<f64> = rep.noise.iter().map(|n| n.tde_cutoff_hz).collect();
        c.dedup();
        c.sort_by(f64::total_cmp);
        c.dedup();
        c
    };
    let _ = write!(s, "| velocity noise σ (rad/s) |");
    for c in &cut {
        let _ = write!(s, " {} |", if *c == 0.0 { "ĥ unfiltered".to_string() } else { format!("ĥ low-pass {c} Hz") });
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(cut.len()));
    let mut sds: Vec<f64> = rep.noise.iter().map(|n| n.velocity_noise_std).collect();
    sds.dedup();
    for sd in sds {
        let _ = write!(s, "| {sd} |");
        for c in &cut {
            if let Some(n) = rep.noise.iter().find(|n| n.velocity_noise_std == sd && n.tde_cutoff_hz == *c) {
                let _ = write!(s, " {:.2e} / {:.4}{} |", n.rms_error_rad, n.chattering, if n.stable { "" } else { " (unstable)" });
            }
        }
        let _ = writeln!(s);
    }
    let unstable = rep.rows.iter().filter(|r| !r.stable).count() + rep.noise.iter().filter(|n| !n.stable).count();
    let runs = run_count(opts);
    let _ = writeln!(s, "\nUnstable runs: {unstable} of {runs}. {runs} runs in {elapsed_s:.1} s ({} threads).", opts.threads);
    s
}

/// A report file that could not be written: the file, the operation and the cause
/// ([`crate::atomic::FileError`]).
pub use crate::atomic::FileError as WriteError;

/// The reproduction's `metrics.json`: [`Reproduction::rows`] as pretty JSON with the crate's
/// non-finite convention ([`crate::json`]; `docs/reproduction-metrics.json` is the committed one).
pub fn metrics_json(rep: &Reproduction) -> Result<String, serde_json::Error> {
    crate::json::to_string_pretty(&rep.rows)
}

fn highlight(r: &Row, label: &str) -> ScatterPoint {
    ScatterPoint { x: r.metrics.rms_error_rad, y: r.metrics.chattering, label: label.into() }
}

/// One run's files: `<out>/<stem>.mcap`, `<out>/<stem>.csv` and its figures
/// `<fig>/<stem>_<figure>.png` titled `label`, each written atomically and recorded in `dir`'s
/// manifest; returns early (Ok) before the next file when `dir` is cancelled. Shared by the
/// ideal and the `srex` reproductions and `mstfl sweep --replay`.
pub fn write_run_files(dir: &mut RunDir, out: &Path, fig: &Path, stem: &str, label: &str, recording: &srex_sim::Recording<7>) -> Result<(), WriteError> {
    if dir.cancelled() {
        return Ok(());
    }
    dir.write(&out.join(format!("{stem}.mcap")), |f| write_mcap(recording, Some(&Scene::of_run(&recording.metadata)?), f, &McapOptions::default()))?;
    if dir.cancelled() {
        return Ok(());
    }
    dir.write(&out.join(format!("{stem}.csv")), |f| write_csv(recording, f))?;
    for (path, render) in run_figure_jobs(recording, fig, stem, label) {
        if dir.cancelled() {
            return Ok(());
        }
        dir.render(&path, render)?;
    }
    Ok(())
}

/// Per-run MCAP and CSV logs `<out>/<stem>.{mcap,csv}` and the figures of every kept run
/// into `<out>/figures/<stem>_<figure>.png` ([`crate::RUN_FIGURES`] and
/// [`crate::plots::RUN_FIGURES_EXTRA`]), with `stem = <subject>_<controller>_<gains>`; per subject
/// the STSMC Pareto plot with MSTFLTDC and TDC marked (`<subject>_stsmc_pareto.png`) and the
/// MSTFLTDC-vs-tuned-STSMC torque overlay (`<subject>_torque_mstfltdc_vs_stsmc.png`); and the
/// TDE noise trade-off (`A_tde_noise_tradeoff.png`). `out` is [`RunDir::root`] or a directory
/// under it; every file is written atomically and recorded in `dir`'s manifest. When `dir`
/// is [`RunDir::cancelled`], stops before the next file (the files written are complete).
pub fn write_files(rep: &Reproduction, dir: &mut RunDir, out: &Path) -> Result<(), WriteError> {
    let fig = out.join("figures");
    dir.create_dir(&fig)?;
    for (i, run) in &rep.runs {
        let r = &rep.rows[*i];
        let stem = format!("{}_{}_{}", r.subject, r.controller.to_lowercase(), r.gains);
        let label = format!("{} ({}), subject {}", r.controller, r.gains, r.subject);
        write_run_files(dir, out, &fig, &stem, &label, &run.recording)?;
        if dir.cancelled() {
            return Ok(());
        }
    }
    let subjects: Vec<&str> = {
        let mut v: Vec<&str> = rep.rows.iter().map(|r| r.subject.as_str()).collect();
        v.dedup();
        v
    };
    for subj in subjects {
        let Some(m) = rep.row(subj, "MSTFLTDC", "paper") else { continue };
        if dir.cancelled() {
            return Ok(());
        }
        let sweep = |stable: bool| -> Vec<ScatterPoint> {
            rep.rows
                .iter()
                .filter(|r| r.subject == subj && r.gains == "sweep" && r.stable == stable)
                .map(|r| ScatterPoint { x: r.metrics.rms_error_rad, y: r.metrics.chattering, label: format!("{:.0}/{:.0}", r.lambda1.unwrap_or(0.0), r.lambda2.unwrap_or(0.0)) })
                .collect()
        };
        let n_unstable = sweep(false).len();
        let mut groups = vec![ScatterGroup {
            legend: format!("STSMC sweep, stable (λ₁/λ₂){}", if n_unstable > 0 { format!("; {n_unstable} unstable not shown") } else { String::new() }),
            points: sweep(true),
            color: MEASURED,
            marker: Marker::Dot,
        }];
        groups.push(ScatterGroup { legend: "MSTFLTDC (Table 1)".into(), points: vec![highlight(m, "MSTFLTDC (Table 1)")], color: DESIRED, marker: Marker::Star });
        if let Some(t) = rep.row(subj, "TDC", "tuned") {
            groups.push(ScatterGroup { legend: "TDC (PD ω = 20 rad/s)".into(), points: vec![highlight(t, "TDC")], color: PALETTE[2], marker: Marker::Square });
        }
        let title = format!("STSMC gain sweep vs MSTFLTDC and TDC, subject {subj}");
        dir.render(&fig.join(format!("{subj}_stsmc_pareto.png")), |p| scatter_groups(p, &title, "joint RMS error (rad)", "chattering index", &groups, true, true))?;
        // Torque overlay, MSTFLTDC against tuned STSMC (paper Figs. 8 and 13), 1 s window.
        let run_of = |controller: &str, gains: &str| rep.runs.iter().find(|(i, _)| rep.rows[*i].subject == subj && rep.rows[*i].controller == controller && rep.rows[*i].gains == gains).map(|(_, r)| r);
        if let (Some(mr), Some(sr)) = (run_of("MSTFLTDC", "paper"), run_of("STSMC", "tuned")) {
            if dir.cancelled() {
                return Ok(());
            }
            let t_end = mr.recording.t.last().copied().unwrap_or(0.0);
            let window = (0.5 * t_end - 0.5, 0.5 * t_end + 0.5);
            let title = format!("Torque, MSTFLTDC vs tuned STSMC, subject {subj} (t = {:.1}–{:.1} s)", window.0, window.1);
            dir.render(&fig.join(format!("{subj}_torque_mstfltdc_vs_stsmc.png")), |p| {
                torque_overlay(p, &title, &[("MSTFLTDC (Table 1)", &mr.recording), ("STSMC (tuned)", &sr.recording)], &[0, 1, 3, 5], Some(window))
            })?;
        }
    }
    if dir.cancelled() {
        return Ok(());
    }
    // TDE noise trade-off: error vs chattering, points labelled "σ, cut-off".
    let noise = |stable: bool| -> Vec<ScatterPoint> {
        rep.noise
            .iter()
            .filter(|n| n.stable == stable)
            .map(|n| ScatterPoint {
                x: n.rms_error_rad,
                y: n.chattering,
                label: format!("σ={}, {}", n.velocity_noise_std, if n.tde_cutoff_hz == 0.0 { "no LP".into() } else { format!("LP {} Hz", n.tde_cutoff_hz) }),
            })
            .collect()
    };
    let n_unstable = noise(false).len();
    let mut groups = vec![ScatterGroup {
        legend: format!("MSTFLTDC, velocity noise σ (rad/s) × ĥ low-pass{}", if n_unstable > 0 { format!("; {n_unstable} unstable not shown") } else { String::new() }),
        points: noise(true),
        color: MEASURED,
        marker: Marker::Dot,
    }];
    if let Some(t) = rep.row("A", "STSMC", "tuned") {
        groups.push(ScatterGroup { legend: "tuned STSMC (σ = 0)".into(), points: vec![highlight(t, "tuned STSMC (σ = 0)")], color: DESIRED, marker: Marker::Star });
    }
    dir.render(&fig.join("A_tde_noise_tradeoff.png"), |p| scatter_groups(p, "MSTFLTDC: velocity noise and the low-pass on ĥ (subject A)", "joint RMS error (rad)", "chattering index", &groups, true, true))?;
    Ok(())
}
