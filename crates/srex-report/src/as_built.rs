//! The reproduction on the `srex` profile (the SREx as built, `docs/srex-as-built.md`): the
//! baselines tuned by one documented sweep, the main table (every controller, both subjects,
//! three speeds) beside the paper's numbers, and the robustness studies (actuation delay,
//! encoder resolution).
//!
//! # Tuning (stated before the sweep was run)
//!
//! Every family of [`tuning_grid`] is run on the `srex` profile, subject A, 1× speed, seed 1,
//! on the analytic plant (cross-checked against rapier in srex-sim's tests), for one lap. A
//! point is **admissible** when the run has no fault and finite metrics and, on **every**
//! joint `i`,
//!
//! - torque budget: RMS torque `≤` [`TORQUE_BUDGET`] `· τ_max,i` and the fraction of samples
//!   at the torque limit `≤` [`SATURATION_BUDGET`];
//! - chattering budget: RMS of the high-passed torque (the torque minus its 15 Hz zero-phase
//!   low-pass, srex-sim's chattering filter) `≤` [`CHATTER_BUDGET`] `· τ_max,i`.
//!
//! The **tuned** point of a family is its admissible point with the smallest joint RMS error
//! over the whole run. MSTFLTDC keeps Table 1's gains in every point: only its controller
//! configuration (M̄ scale, `ĥ` low-pass) is swept, beside the library's recommended
//! configuration. The per-joint chattering used for the Pareto comparison is
//! `max_i HP-RMS(τ_i) / τ_max,i`.

use srex_model::Subject;
use srex_sim::Trajectory as _;
use srex_sim::{
    ConfigError, ControllerSetup, ControllerSpec, Metrics, NominalSpec, PlantKind, Profile, RunConfig, RunResult, TruthConfig, run_many_with,
};
use mstfl_core::{MstflGains, PdGains, PidGains, StsmcGains, TdeVelocity};
use nalgebra::SVector;
use serde::Serialize;

type V7 = SVector<f64, 7>;

/// Largest admissible RMS torque per joint, as a fraction of `τ_max,i`.
pub const TORQUE_BUDGET: f64 = 0.5;
/// Largest admissible fraction of samples at the torque limit (any joint).
pub const SATURATION_BUDGET: f64 = 0.01;
/// Largest admissible high-pass torque RMS per joint, as a fraction of `τ_max,i`.
pub const CHATTER_BUDGET: f64 = 0.05;
/// Task speeds of the main table (× the paper's 15 s lap).
pub const SPEEDS: [usize; 3] = [1, 2, 3];

/// The controllers' torque limits `τ_max` (the nominal model's), N·m.
pub fn tau_max() -> V7 {
    let m = TruthConfig::with_subject(Subject::A).nominal();
    V7::from_fn(|i, _| m.limits()[i].tau_max)
}

/// RMS of the commanded torque per joint, N·m.
pub fn rms_torque_per_joint(r: &RunResult) -> [f64; 7] {
    let n = r.recording.tau.len().max(1) as f64;
    core::array::from_fn(|i| (r.recording.tau.iter().map(|t| t[i] * t[i]).sum::<f64>() / n).sqrt())
}

/// Whether a run meets the budgets of the module docs (chattering and saturation from
/// srex-sim's [`Metrics`]: `chattering_per_joint_nm`, `saturation_fraction`).
pub fn admissible(r: &RunResult, rms_per_joint: &[f64; 7]) -> bool {
    let lim = tau_max();
    let m = &r.metrics;
    r.stable()
        && m.saturation_fraction <= SATURATION_BUDGET
        && (0..7).all(|i| rms_per_joint[i] <= TORQUE_BUDGET * lim[i] && m.chattering_per_joint_nm.get(i).is_some_and(|c| *c <= CHATTER_BUDGET * lim[i]))
}

fn pd(omega: f64) -> PdGains<f64, 7> {
    PdGains::critically_damped(omega).unwrap_or_else(|_| ControllerSpec::baseline_pd())
}

/// The sweep of every family: `(family, setup)`.
///
/// | family | grid |
/// |---|---|
/// | MSTFLTDC | Table 1 gains; M̄ scale {0.1, 0.2, 0.3, 0.5, 0.72, 1.0} × ĥ low-pass {0, 100, 200} Hz × TDE {as printed, aligned} |
/// | MSTFLTDC tuned gains | ρ {3.2, 10, 20} × λ₁ {10, 40} × λ₂ {2, 100, 1000} (Table 1's δ, α, p) × M̄ scale {0.3, 0.5}, aligned TDE, ĥ low-pass 100 Hz |
/// | STSMC model-free | ρ {3.2, 10, 20} × λ₁ {10, 40, 150} × λ₂ {2, 100, 1000} × M̄ scale {0.1, 0.2, 0.3} |
/// | STSMC RNEA | ρ {3.2, 10, 20} × λ₁ {10, 40, 150} × λ₂ {2, 100, 1000} (RNEA nominal, the literature's STSMC) |
/// | TDC | ω {10, 20, 40} rad/s × M̄ scale {0.1, 0.2, 0.3, 0.5, 0.72} × ĥ low-pass {0, 100} Hz × TDE {as printed, aligned} |
///
/// "Aligned" TDE (a library feature every TDE law can use) compensates the profile's one
/// sample of actuation delay and pairs with its backward-difference velocity
/// (mstfl-core's `Config::actuation_delay_samples = 1`, `TdeVelocity::PositionDifference`).
/// | CTC | ω {10, 20, 40, 60, 80} rad/s (RNEA) |
/// | PID | {0.5, 1, 2, 4} × (200, 100, 10) (RNEA gravity) |
pub fn tuning_grid() -> Vec<(&'static str, ControllerSetup)> {
    let mut g = Vec::new();
    let paper = MstflGains::<f64, 7>::paper();
    // TDE as printed (eq. 17) or aligned with the profile's 1-sample delay and its
    // backward-difference velocity.
    let tde = |c: ControllerSpec, scale: f64, fc: f64, aligned: bool| ControllerSetup {
        controller: c,
        nominal: NominalSpec::ModelFree { scale },
        tde_cutoff_hz: fc,
        tde_delay_samples: if aligned { 1 } else { 0 },
        tde_velocity: if aligned { TdeVelocity::PositionDifference } else { TdeVelocity::Sampled },
    };
    for scale in [0.1, 0.2, 0.3, 0.5, 0.72, 1.0] {
        for fc in [0.0, 100.0, 200.0] {
            for aligned in [false, true] {
                g.push((MSTFLTDC_FAMILY, tde(ControllerSpec::Mstfltdc(paper), scale, fc, aligned)));
            }
        }
    }
    // MSTFLTDC with its gains tuned like the baselines' (Table 1's δ, α, p kept), in the
    // library's aligned TDE with the ĥ low-pass at 100 Hz.
    for rho in [3.2, 10.0, 20.0] {
        for l1 in [10.0, 40.0] {
            for l2 in [2.0, 100.0, 1000.0] {
                let Ok(gains) = MstflGains::uniform(rho, l1, l2, paper.delta()[0], paper.alpha()[0], paper.p()[0]) else { continue };
                for scale in [0.3, 0.5] {
                    g.push(("MSTFLTDC tuned gains", tde(ControllerSpec::Mstfltdc(gains), scale, 100.0, true)));
                }
            }
        }
    }
    for rho in [3.2, 10.0, 20.0] {
        for l1 in [10.0, 40.0, 150.0] {
            for l2 in [2.0, 100.0, 1000.0] {
                let Ok(gains) = StsmcGains::uniform(rho, l1, l2) else { continue };
                let c = ControllerSpec::Stsmc(gains);
                for scale in [0.1, 0.2, 0.3] {
                    g.push(("STSMC model-free", ControllerSetup::with_nominal(c, NominalSpec::ModelFree { scale })));
                }
                g.push(("STSMC RNEA", ControllerSetup::with_nominal(c, NominalSpec::Rnea)));
            }
        }
    }
    for omega in [10.0, 20.0, 40.0] {
        for scale in [0.1, 0.2, 0.3, 0.5, 0.72] {
            for fc in [0.0, 100.0] {
                for aligned in [false, true] {
                    g.push(("TDC", tde(ControllerSpec::Tdc(pd(omega)), scale, fc, aligned)));
                }
            }
        }
    }
    for omega in [10.0, 20.0, 40.0, 60.0, 80.0] {
        g.push(("CTC", ControllerSetup::with_nominal(ControllerSpec::Ctc(pd(omega)), NominalSpec::Rnea)));
    }
    let (kp, ki, kd) = srex_sim::BASELINE_PID;
    for k in [0.5, 1.0, 2.0, 4.0] {
        if let Ok(p) = PidGains::new(V7::repeat(kp * k), V7::repeat(ki * k), V7::repeat(kd * k)) {
            g.push(("PID", ControllerSetup::with_nominal(ControllerSpec::Pid(p), NominalSpec::Rnea)));
        }
    }
    g
}

/// The published tuned setup of each family of [`FAMILIES`] on the `srex` profile: the sweep's
/// choice ([`tuned`]) written out, so notebooks and Python can run it without the sweep. The
/// full reproduction test checks that the sweep still picks exactly these (CI).
///
/// | family | setup | ‖e‖_RMS (rad), chattering (sweep) |
/// |---|---|---|
/// | MSTFLTDC | Table 1 gains, M̄ × 0.5, ĥ low-pass 100 Hz, aligned TDE | 0.02660, 0.0474 |
/// | MSTFLTDC tuned gains | ρ = 20, λ₁ = 10, λ₂ = 2 (Table 1's δ, α, p), M̄ × 0.5, 100 Hz, aligned | 0.01619, 0.0483 |
/// | STSMC model-free | ρ = 20, λ₁ = 40, λ₂ = 1000, M̄ × 0.3 | 0.01680, 0.0373 |
/// | STSMC RNEA | ρ = 20, λ₁ = 10, λ₂ = 100, RNEA | 0.01937, 0.0190 |
/// | TDC | ω = 40 rad/s, M̄ × 0.3, 100 Hz, aligned | 0.01206, 0.0276 |
/// | CTC | ω = 60 rad/s, RNEA | 0.01413, 0.0298 |
/// | PID | 2 × (200, 100, 10), RNEA gravity | 0.01738, 0.0311 |
pub fn tuned_setup(family: &str) -> Option<ControllerSetup> {
    let paper = MstflGains::<f64, 7>::paper();
    let aligned = |c: ControllerSpec, scale: f64| ControllerSetup {
        controller: c,
        nominal: NominalSpec::ModelFree { scale },
        tde_cutoff_hz: 100.0,
        tde_delay_samples: 1,
        tde_velocity: TdeVelocity::PositionDifference,
    };
    let (kp, ki, kd) = srex_sim::BASELINE_PID;
    Some(match family {
        "MSTFLTDC" => aligned(ControllerSpec::Mstfltdc(paper), 0.5),
        "MSTFLTDC tuned gains" => aligned(ControllerSpec::Mstfltdc(MstflGains::uniform(20.0, 10.0, 2.0, paper.delta()[0], paper.alpha()[0], paper.p()[0]).ok()?), 0.5),
        "STSMC model-free" => ControllerSetup::with_nominal(ControllerSpec::Stsmc(StsmcGains::uniform(20.0, 40.0, 1000.0).ok()?), NominalSpec::ModelFree { scale: 0.3 }),
        "STSMC RNEA" => ControllerSetup::with_nominal(ControllerSpec::Stsmc(StsmcGains::uniform(20.0, 10.0, 100.0).ok()?), NominalSpec::Rnea),
        "TDC" => aligned(ControllerSpec::Tdc(pd(40.0)), 0.3),
        "CTC" => ControllerSetup::with_nominal(ControllerSpec::Ctc(pd(60.0)), NominalSpec::Rnea),
        "PID" => ControllerSetup::with_nominal(ControllerSpec::Pid(PidGains::new(V7::repeat(kp * 2.0), V7::repeat(ki * 2.0), V7::repeat(kd * 2.0)).ok()?), NominalSpec::Rnea),
        _ => return None,
    })
}

/// Families of [`tuning_grid`], in table order.
pub const FAMILIES: [&str; 7] = ["MSTFLTDC", "MSTFLTDC tuned gains", "STSMC model-free", "STSMC RNEA", "TDC", "CTC", "PID"];

/// The family of [`FAMILIES`] that is MSTFLTDC with Table 1 gains (the recommendation's family).
pub const MSTFLTDC_FAMILY: &str = FAMILIES[0];

/// Whether a sweep point is a baseline: any family but MSTFLTDC's (its Table 1 configurations,
/// its tuned gains and the recommendation).
fn is_baseline(p: &SweepPoint) -> bool {
    !p.family.starts_with(MSTFLTDC_FAMILY)
}

/// `p` at least as good as `r` on both axes of the comparison, (RMS error, per-joint
/// chattering): `≤` on both (weak dominance; [`dominating`] also asks for one `<`).
fn at_least_as_good(p: &SweepPoint, r: &SweepPoint) -> bool {
    p.metrics.rms_error_rad <= r.metrics.rms_error_rad && p.metrics.chattering_max_rel <= r.metrics.chattering_max_rel
}

/// The point with the smallest per-joint chattering.
fn smoothest<'a>(points: impl IntoIterator<Item = &'a SweepPoint>) -> Option<&'a SweepPoint> {
    points.into_iter().min_by(|a, b| a.metrics.chattering_max_rel.total_cmp(&b.metrics.chattering_max_rel))
}

/// One sweep point.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPoint {
    /// Family of [`FAMILIES`].
    pub family: String,
    /// [`ControllerSetup::label`].
    pub setup: String,
    /// The run's metrics.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// RMS torque per joint, N·m.
    pub rms_torque_per_joint_nm: [f64; 7],
    /// No fault, finite metrics.
    pub stable: bool,
    /// Within the budgets.
    pub admissible: bool,
    #[serde(skip)]
    setup_value: Option<ControllerSetup>,
}

impl SweepPoint {
    /// A point of `family` for `setup` with its results (for tests and external sweeps).
    pub fn new(family: &str, setup: &ControllerSetup, metrics: Metrics, rms_torque_per_joint_nm: [f64; 7], stable: bool, admissible: bool) -> Self {
        Self { family: family.into(), setup: setup.label(), metrics, rms_torque_per_joint_nm, stable, admissible, setup_value: Some(*setup) }
    }

    /// The swept setup.
    pub fn controller_setup(&self) -> Option<ControllerSetup> {
        self.setup_value
    }
}

/// Options of [`reproduce_srex`].
#[derive(Clone, Debug)]
pub struct SrexOptions {
    /// Run length, s; `None` = the task's 15 s.
    pub duration_s: Option<f64>,
    /// Master seed.
    pub seed: u64,
    /// Physics of the main table (rapier, as the ideal table).
    pub plant: PlantKind,
    /// Physics of the sweeps (analytic: 5× faster, cross-checked).
    pub sweep_plant: PlantKind,
    /// Worker threads.
    pub threads: usize,
    /// Subjects of the main table.
    pub subjects: Vec<(String, Subject)>,
    /// Speeds of the main table.
    pub speeds: Vec<usize>,
    /// When set (e.g. by a signal handler), running runs stop after their current sample and
    /// no new run starts ([`srex_sim::run_many_with`]); the results are then incomplete and
    /// the caller should discard them. Default none.
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for SrexOptions {
    fn default() -> Self {
        Self {
            duration_s: None,
            seed: 1,
            plant: PlantKind::Rapier,
            sweep_plant: PlantKind::Analytic,
            threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
            subjects: vec![("A".into(), Subject::A), ("B".into(), Subject::B)],
            speeds: SPEEDS.to_vec(),
            cancel: None,
        }
    }
}

fn base(subject: Subject, setup: &ControllerSetup, plant: PlantKind, opts: &SrexOptions) -> RunConfig {
    let mut c = setup.apply(RunConfig::srex(subject, setup.controller, opts.seed));
    c.plant = plant;
    c.duration_s = opts.duration_s;
    c
}

/// Runs the tuning sweep, with `recommended` added as family [`RECOMMENDED_FAMILY`];
/// returns every point.
pub fn tune(opts: &SrexOptions, recommended: ControllerSetup, progress: &(dyn Fn(&str) + Sync)) -> Result<Vec<SweepPoint>, ConfigError> {
    let mut grid = tuning_grid();
    grid.push((RECOMMENDED_FAMILY, recommended));
    let task = crate::reproduce::task_at_speed(1)?;
    let jobs: Vec<RunConfig> = grid.iter().map(|(_, s)| base(Subject::A, s, opts.sweep_plant, opts)).collect();
    let mut out = Vec::with_capacity(grid.len());
    for ((family, setup), r) in grid.iter().zip(run_many_with(&jobs, &task, opts.threads, &|i, _| progress(grid[i].0), opts.cancel.as_deref())) {
        let r = r?;
        let f = rms_torque_per_joint(&r);
        let (stable, admissible) = (r.stable(), admissible(&r, &f));
        out.push(SweepPoint { family: (*family).into(), setup: setup.label(), metrics: r.metrics.clone(), rms_torque_per_joint_nm: f, stable, admissible, setup_value: Some(*setup) });
    }
    Ok(out)
}

/// The tuned point of `family`: its admissible point with the smallest RMS error.
pub fn tuned<'a>(points: &'a [SweepPoint], family: &str) -> Option<&'a SweepPoint> {
    points.iter().filter(|p| p.family == family && p.admissible).min_by(|a, b| a.metrics.rms_error_rad.total_cmp(&b.metrics.rms_error_rad))
}

/// Baseline points (every family but MSTFLTDC's) that dominate `reference` on (RMS error, per-joint chattering):
/// both `≤` and one `<`.
pub fn dominating<'a>(points: &'a [SweepPoint], reference: &SweepPoint) -> Vec<&'a SweepPoint> {
    let (e, c) = (reference.metrics.rms_error_rad, reference.metrics.chattering_max_rel);
    points.iter().filter(|p| is_baseline(p) && p.stable && at_least_as_good(p, reference) && (p.metrics.rms_error_rad < e || p.metrics.chattering_max_rel < c)).collect()
}

/// One row of the `srex` main table.
#[derive(Clone, Debug, Serialize)]
pub struct SrexRow {
    /// Subject label.
    pub subject: String,
    /// Speed factor.
    pub speed: usize,
    /// Row label, e.g. "MSTFLTDC (Table 1, recommended configuration)".
    pub label: String,
    /// Controller name.
    pub controller: String,
    /// [`ControllerSetup::label`].
    pub setup: String,
    /// The run's metrics.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// RMS torque per joint, N·m.
    pub rms_torque_per_joint_nm: [f64; 7],
    /// No fault, finite metrics.
    pub stable: bool,
    /// `"srex"`.
    pub profile: String,
    /// Master seed.
    pub seed: u64,
}

/// What [`reproduce_srex`] returns.
#[derive(Debug)]
pub struct SrexReproduction {
    /// The tuning sweep.
    pub sweep: Vec<SweepPoint>,
    /// The main table.
    pub rows: Vec<SrexRow>,
    /// The runs of subject A at 1× of the main table, for figures and logs: `(row index, run)`.
    pub runs: Vec<(usize, RunResult)>,
    /// MSTFLTDC's controller change reported on both profiles (1×, rapier): per subject and
    /// profile, Table 1 gains in the paper's configuration and in the configuration the
    /// library recommends for that profile's plant.
    pub change: Vec<SrexRow>,
    /// The robustness study ([`robustness`]) of MSTFLTDC recommended and the tuned baselines.
    pub robust: Vec<RobustPoint>,
    /// The sliding floor of the recommended MSTFLTDC in the sweep's setting
    /// ([`srex_sim::sliding_floor_rms_error_rad`] of its ρ, the start offset, the sweep's
    /// samples), rad; NaN if `recommended` has no sliding surface.
    pub sliding_floor_rad: f64,
}

/// [`srex_sim::sliding_floor_rms_error_rad`] of `setup` (its ρ per joint) in the sweep's
/// setting (subject A, 1×, `opts`' duration or the lap's `lap_s`); NaN for a controller
/// without a sliding surface (TDC, CTC, PID).
pub fn sliding_floor(setup: &ControllerSetup, opts: &SrexOptions, lap_s: f64) -> Result<f64, ConfigError> {
    let rho: Vec<f64> = match &setup.controller {
        ControllerSpec::Mstfltdc(g) => g.rho().iter().copied().collect(),
        ControllerSpec::Stsmc(g) => g.rho().iter().copied().collect(),
        _ => return Ok(f64::NAN),
    };
    let cfg = base(Subject::A, setup, opts.sweep_plant, opts);
    let samples = cfg.steps_for(opts.duration_s.unwrap_or(lap_s))?;
    Ok(srex_sim::sliding_floor_rms_error_rad(cfg.initial_offset_rad, &rho, cfg.sample_period_s, samples))
}

/// The rows of the main table: `(label, setup)`: MSTFLTDC with Table 1 gains in the paper's
/// configuration and in `recommended`, STSMC with Table 1 gains, and every tuned family.
pub fn table_setups(sweep: &[SweepPoint], recommended: ControllerSetup) -> Vec<(String, ControllerSetup)> {
    let mut v = vec![
        ("MSTFLTDC (Table 1, paper's configuration)".to_string(), ControllerSetup::paper(ControllerSpec::mstfltdc_paper())),
        ("MSTFLTDC (Table 1, recommended configuration)".to_string(), recommended),
        ("STSMC (Table 1)".to_string(), ControllerSetup::paper(ControllerSpec::stsmc_paper())),
    ];
    for fam in FAMILIES.iter().skip(1) {
        // (the MSTFLTDC family with Table 1 gains is represented by `recommended`)
        if let Some(p) = tuned(sweep, fam).and_then(|p| p.controller_setup()) {
            v.push((format!("{fam} (tuned)"), p));
        }
    }
    v
}

/// Number of runs [`reproduce_srex`] makes with `opts` (for a progress bar): the sweep and
/// its recommended point, the main table (at most [`FAMILIES`]` + 2` rows per subject and
/// speed), the controller change (2 profiles × 2 configurations per subject) and the
/// robustness study.
pub fn srex_run_count(opts: &SrexOptions) -> usize {
    let rows = FAMILIES.len() + 2;
    tuning_grid().len() + 1 + opts.subjects.len() * opts.speeds.len() * rows + opts.subjects.len() * 4 + (rows - 2) * (ROBUST_DELAYS.len() + ROBUST_ENCODER_COUNTS.len())
}

/// MSTFLTDC's recommended configuration on the `srex` profile (Table 1 gains):
/// [`srex_sim::recommended_setup`] of `RunConfig::srex(A, MSTFLTDC Table 1, seed)` (the
/// recommendation does not depend on the subject: it uses the exoskeleton's nominal and true
/// inertia and the motor side).
pub fn recommended(seed: u64) -> Result<ControllerSetup, ConfigError> {
    srex_sim::recommended_setup(&RunConfig::srex(Subject::A, ControllerSpec::mstfltdc_paper(), seed))
}

/// The whole `srex` reproduction: sweep, then the main table with `recommended` as MSTFLTDC's
/// configuration.
pub fn reproduce_srex(opts: &SrexOptions, recommended: ControllerSetup, progress: &(dyn Fn(&str) + Sync)) -> Result<SrexReproduction, ConfigError> {
    let sweep = tune(opts, recommended, progress)?;
    let setups = table_setups(&sweep, recommended);
    let mut jobs = Vec::new();
    let mut labels = Vec::new();
    let mut tasks = Vec::new();
    for &speed in &opts.speeds {
        tasks.push((speed, crate::reproduce::task_at_speed(speed)?));
    }
    let mut rows = Vec::new();
    let mut runs = Vec::new();
    for (speed, task) in &tasks {
        jobs.clear();
        labels.clear();
        for (name, subject) in &opts.subjects {
            for (label, setup) in &setups {
                jobs.push(base(*subject, setup, opts.plant, opts));
                labels.push((name.clone(), label.clone(), *setup));
            }
        }
        for ((name, label, setup), r) in labels.iter().zip(run_many_with(&jobs, task, opts.threads, &|i, _| progress(jobs[i].controller.name()), opts.cancel.as_deref())) {
            let r = r?;
            let f = rms_torque_per_joint(&r);
            rows.push(SrexRow {
                subject: name.clone(),
                speed: *speed,
                label: label.clone(),
                controller: setup.controller.name().into(),
                setup: setup.label(),
                metrics: r.metrics.clone(),
                rms_torque_per_joint_nm: f,
                stable: r.stable(),
                profile: Profile::Srex.name().into(),
                seed: opts.seed,
            });
            if *speed == 1 && name == "A" {
                runs.push((rows.len() - 1, r));
            }
        }
    }
    let change = controller_change(opts, progress)?;
    let robust_setups: Vec<(String, ControllerSetup)> = setups.iter().filter(|(l, _)| !l.contains("paper's configuration") && !l.contains("Table 1)")).cloned().collect();
    let rec_fn = |c: &RunConfig| srex_sim::recommended_setup(c);
    let robust = robustness(opts, &robust_setups, Some(&rec_fn), progress)?;
    let lap_s = match tasks.iter().find(|(speed, _)| *speed == 1) {
        Some((_, t)) => t.duration(),
        None => crate::reproduce::task_at_speed(1)?.duration(),
    };
    let sliding_floor_rad = sliding_floor(&recommended, opts, lap_s)?;
    Ok(SrexReproduction { sweep, rows, runs, change, robust, sliding_floor_rad })
}

/// MSTFLTDC (Table 1 gains) in the paper's configuration and in [`srex_sim::recommended_setup`]
/// for each profile's plant, both subjects, 1×, the main table's plant.
pub fn controller_change(opts: &SrexOptions, progress: &(dyn Fn(&str) + Sync)) -> Result<Vec<SrexRow>, ConfigError> {
    let task = crate::reproduce::task_at_speed(1)?;
    let mut jobs = Vec::new();
    let mut meta = Vec::new();
    for (name, subject) in &opts.subjects {
        for profile in Profile::ALL {
            let mut c = RunConfig::for_profile(profile, *subject, ControllerSpec::mstfltdc_paper(), opts.seed);
            c.plant = opts.plant;
            c.duration_s = opts.duration_s;
            let rec = srex_sim::recommended_setup(&c)?;
            jobs.push(c);
            meta.push((name.clone(), profile, "MSTFLTDC (Table 1, paper's configuration)", ControllerSetup::of(&c)));
            jobs.push(rec.apply(c));
            meta.push((name.clone(), profile, "MSTFLTDC (Table 1, recommended configuration)", rec));
        }
    }
    let mut out = Vec::new();
    for ((name, profile, label, setup), r) in meta.into_iter().zip(run_many_with(&jobs, &task, opts.threads, &|i, _| progress(jobs[i].controller.name()), opts.cancel.as_deref())) {
        let r = r?;
        out.push(SrexRow {
            subject: name,
            speed: 1,
            label: label.into(),
            controller: setup.controller.name().into(),
            setup: setup.label(),
            rms_torque_per_joint_nm: rms_torque_per_joint(&r),
            stable: r.stable(),
            metrics: r.metrics.clone(),
            profile: profile.name().into(),
            seed: opts.seed,
        });
    }
    Ok(out)
}

/// The `srex` reproduction's `metrics.json`: the main table, the controller change on both
/// profiles and the robustness study (pretty JSON with the crate's non-finite convention,
/// [`crate::json`]; `docs/srex-metrics.json` is the committed one).
pub fn metrics_json(rep: &SrexReproduction) -> Result<String, serde_json::Error> {
    #[derive(Serialize)]
    struct SrexMetrics<'a> {
        table: &'a [SrexRow],
        controller_change: &'a [SrexRow],
        robustness: &'a [RobustPoint],
    }
    crate::json::to_string_pretty(&SrexMetrics { table: &rep.rows, controller_change: &rep.change, robustness: &rep.robust })
}

/// The paper's experimental MSTFLTDC error per subject (Table 2), rad.
fn paper_error(subject: &str) -> Option<f64> {
    crate::reproduce::PAPER_TABLE_2.iter().find(|r| r.0 == subject).map(|r| r.1)
}

/// The Markdown report of the `srex` reproduction: the main table per speed, the ratio to
/// the paper's experiment, the tuned baselines, the Pareto check and the targets.
pub fn srex_table(rep: &SrexReproduction, recommended: &ControllerSetup, elapsed_s: f64, opts: &SrexOptions) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "## The SREx as built (`srex` profile, {} plant, seed {})\n", opts.plant.name(), opts.seed);
    let _ = writeln!(s, "Plant values: docs/srex-as-built.md. MSTFLTDC's recommended configuration: {}.\n", recommended.label());
    let _ = writeln!(s, "Columns: joint RMS error over the lap (from the 5° start offset) and after the {} s transient, max error after the transient, settling time into ±{}°, per-joint chattering (worst joint's high-pass torque RMS ÷ its τ_max), fraction of samples at a torque limit, stability (srex-sim's definition).\n", srex_sim::TRANSIENT_S, srex_sim::SETTLING_BAND_RAD.to_degrees());
    let _ = writeln!(s, "| subject | speed | controller | ‖e‖_RMS (rad) | ‖e‖_RMS after transient | max \\|e\\| after transient (°) | settling (s) | ‖τ‖_RMS (N·m) | chattering | saturated | stable |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rep.rows {
        let m = &r.metrics;
        let settle = if m.settling_time_s.is_finite() { format!("{:.2}", m.settling_time_s) } else { "–".into() };
        let _ = writeln!(
            s,
            "| {} | {}× | {} | {:.4} | {:.4} | {:.2} | {settle} | {:.2} | {:.4} | {:.1} % | {} |",
            r.subject, r.speed, r.label, m.rms_error_rad, m.rms_error_steady_rad, m.max_error_steady_rad.to_degrees(), m.rms_torque_nm, m.chattering_max_rel, 100.0 * m.saturation_fraction, if r.stable { "yes" } else { "**NO**" }
        );
    }
    let _ = writeln!(s, "\n### MSTFLTDC against the paper's experiment (1×)\n");
    let _ = writeln!(s, "| subject | paper ‖e‖ (rad) | this, recommended ‖e‖ | ratio | this, paper's configuration ‖e‖ | ratio |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for (name, _) in &opts.subjects {
        let find = |label: &str| rep.rows.iter().find(|r| &r.subject == name && r.speed == 1 && r.label.contains(label));
        if let (Some(p), Some(rec), Some(pap)) = (paper_error(name), find("recommended"), find("paper's configuration")) {
            let _ = writeln!(s, "| {name} | {p:.4} | {:.4} | {:.2} | {:.4} | {:.2} |", rec.metrics.rms_error_rad, rec.metrics.rms_error_rad / p, pap.metrics.rms_error_rad, pap.metrics.rms_error_rad / p);
        }
    }
    let _ = writeln!(s, "\n### Tuning sweep (subject A, 1×, {} plant; budgets per joint: RMS τ ≤ {TORQUE_BUDGET}·τ_max, saturated ≤ {} %, HP-RMS τ ≤ {CHATTER_BUDGET}·τ_max)\n", opts.sweep_plant.name(), 100.0 * SATURATION_BUDGET);
    let _ = writeln!(s, "| family | points | admissible | tuned setup | ‖e‖_RMS (rad) | chattering |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for fam in FAMILIES {
        let n = rep.sweep.iter().filter(|p| p.family == fam).count();
        let a = rep.sweep.iter().filter(|p| p.family == fam && p.admissible).count();
        match tuned(&rep.sweep, fam) {
            Some(t) => {
                let _ = writeln!(s, "| {fam} | {n} | {a} | {} | {:.5} | {:.4} |", t.setup, t.metrics.rms_error_rad, t.metrics.chattering_max_rel);
            }
            None => {
                let _ = writeln!(s, "| {fam} | {n} | {a} | none admissible | – | – |");
            }
        }
    }
    if let Some(r) = rep.sweep.iter().find(|p| p.family == RECOMMENDED_FAMILY) {
        let dom = dominating(&rep.sweep, r);
        let _ = writeln!(s, "\nMSTFLTDC recommended in the sweep's setting: ‖e‖ = {:.5} rad, chattering {:.4}; sweep points of other families dominating it on (‖e‖, chattering): {}.", r.metrics.rms_error_rad, r.metrics.chattering_max_rel, dom.len());
        for d in dom.iter().take(10) {
            let _ = writeln!(s, "- {} ({}): ‖e‖ = {:.5}, chattering {:.4}", d.family, d.setup, d.metrics.rms_error_rad, d.metrics.chattering_max_rel);
        }
    }
    let _ = writeln!(s, "\n### MSTFLTDC's controller change on both profiles (1×, {} plant)\n", opts.plant.name());
    let _ = writeln!(s, "| subject | profile | configuration | setup | ‖e‖_RMS (rad) | max \\|e\\| (rad) | chattering | stable |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in &rep.change {
        let _ = writeln!(s, "| {} | {} | {} | {} | {:.5} | {:.4} | {:.4} | {} |", r.subject, r.profile, r.label, r.setup, r.metrics.rms_error_rad, r.metrics.max_error_rad, r.metrics.chattering_max_rel, if r.stable { "yes" } else { "NO" });
    }
    for (study, xl) in [("delay", "actuation delay (samples)"), ("encoder", "encoder counts per joint revolution")] {
        let _ = writeln!(s, "\n### Robustness: {xl} (subject A, 1×, {} plant; ‖e‖_RMS rad / chattering, * = unstable)\n", opts.sweep_plant.name());
        let mut xs: Vec<f64> = rep.robust.iter().filter(|p| p.study == study).map(|p| p.x).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let mut labels: Vec<&str> = Vec::new();
        for p in rep.robust.iter().filter(|p| p.study == study) {
            if !labels.contains(&p.label.as_str()) {
                labels.push(&p.label);
            }
        }
        let _ = write!(s, "| controller |");
        for x in &xs {
            let _ = write!(s, " {x} |");
        }
        let _ = writeln!(s, "\n|---|{}", "---|".repeat(xs.len()));
        for l in labels {
            let _ = write!(s, "| {l} |");
            for x in &xs {
                if let Some(p) = rep.robust.iter().find(|p| p.study == study && p.label == l && p.x == *x) {
                    let _ = write!(s, " {:.4} / {:.3}{} |", p.metrics.rms_error_rad, p.metrics.chattering_max_rel, if p.stable { "" } else { "*" });
                }
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(s, "\n### Targets (MSTFLTDC with Table 1 gains in the recommended configuration)\n");
    let ok = |b: bool| if b { "met" } else { "MISSED" };
    let rec_rows: Vec<&SrexRow> = rep.rows.iter().filter(|r| r.label.contains("recommended")).collect();
    let tuned_rows: Vec<&SrexRow> = rep.rows.iter().filter(|r| r.label.ends_with("(tuned)")).collect();
    let all_stable = rec_rows.iter().chain(&tuned_rows).all(|r| r.stable);
    let _ = writeln!(s, "- every run of MSTFLTDC recommended and of the tuned baselines is stable: {} ({} of {} runs); the Table 1 reference rows (MSTFLTDC in the paper's configuration, STSMC with Table 1 gains) are unstable in {} of {} runs", ok(all_stable), rec_rows.iter().chain(&tuned_rows).filter(|r| r.stable).count(), rec_rows.len() + tuned_rows.len(), rep.rows.iter().filter(|r| !r.stable).count(), rep.rows.len() - rec_rows.len() - tuned_rows.len());
    let worst = rec_rows.iter().filter(|r| r.speed == 1).map(|r| r.metrics.max_error_steady_rad).fold(f64::NEG_INFINITY, f64::max);
    let _ = writeln!(s, "- MSTFLTDC's max error after the {} s transient at 1× ≤ 3° on both subjects: {} ({:.2}°; over the whole lap the max error is the 5° start offset by construction)", srex_sim::TRANSIENT_S, ok(worst.to_degrees() <= 3.0), worst.to_degrees());
    if let Some(r) = rep.sweep.iter().find(|p| p.family == RECOMMENDED_FAMILY) {
        let dom = dominating(&rep.sweep, r).len();
        let _ = writeln!(s, "- no baseline sweep point dominates MSTFLTDC on (‖e‖_RMS, chattering): {} ({dom} do)", ok(dom == 0));
        // MSTFLTDC's own swept configurations (Table 1 gains) against the recommendation.
        let own: Vec<&SweepPoint> = rep.sweep.iter().filter(|p| p.family == MSTFLTDC_FAMILY && p.stable && at_least_as_good(p, r)).collect();
        let best_own = smoothest(own.iter().copied());
        let _ = write!(s, "  - the recommendation itself: within the sweep's budgets: {}; {} of MSTFLTDC's own swept configurations (Table 1 gains) are at least as good on both axes", if r.admissible { "yes" } else { "NO" }, own.len());
        match best_own {
            Some(p) => {
                let _ = writeln!(s, ", the smoothest {} (‖e‖ = {:.5} rad, chattering {:.4}).", p.setup, p.metrics.rms_error_rad, p.metrics.chattering_max_rel);
            }
            None => {
                let _ = writeln!(s, ".");
            }
        }
        let floor = rep.sliding_floor_rad;
        if floor.is_finite() {
            let below: Vec<&SweepPoint> = rep.sweep.iter().filter(|p| is_baseline(p) && p.stable && p.metrics.rms_error_rad < floor).collect();
            let undominated = rep.sweep.iter().filter(|p| p.family == MSTFLTDC_FAMILY && p.stable && dominating(&rep.sweep, p).is_empty()).count();
            let own_total = rep.sweep.iter().filter(|p| p.family == MSTFLTDC_FAMILY).count();
            // The ρ the floor was computed with: the recommendation's own gains.
            let rho = match r.controller_setup().map(|c| c.controller) {
                Some(ControllerSpec::Mstfltdc(g)) => rho_text(g.rho().as_slice()),
                _ => "?".into(),
            };
            let _ = write!(
                s,
                "  - why: on the surface s = ρe + ė the start offset decays no faster than e^(−ρt) unless s overshoots; sliding alone from the first sample (srex_sim::sliding_floor_rms_error_rad, ρ = {rho} s⁻¹) gives ‖e‖_RMS = {floor:.5} rad over the lap, and MSTFLTDC recommended reaches {:.5} rad. {} baseline points are below that floor",
                r.metrics.rms_error_rad,
                below.len()
            );
            match smoothest(below.iter().copied()) {
                Some(p) => {
                    let _ = writeln!(s, ", the smoothest at chattering {:.4} ({}: ‖e‖ = {:.5} rad), so with this ρ MSTFLTDC is undominated only if it chatters less than that; {undominated} of its {own_total} swept configurations (Table 1 gains) are undominated.", p.metrics.chattering_max_rel, p.setup, p.metrics.rms_error_rad);
                }
                None => {
                    let _ = writeln!(s, ".");
                }
            }
        }
    }
    let unstable = rep.rows.iter().filter(|r| !r.stable).count();
    let _ = writeln!(s, "\nUnstable main-table runs: {unstable} of {}. {} sweep points. {elapsed_s:.1} s ({} threads).", rep.rows.len(), rep.sweep.len(), opts.threads);
    s
}

/// `ρ` per joint as text: one value if all joints share it (`3.2`), else the list.
fn rho_text(rho: &[f64]) -> String {
    match rho.split_first() {
        Some((first, rest)) if rest.iter().all(|x| x == first) => format!("{first}"),
        _ => format!("{rho:?}"),
    }
}

/// Family name of the recommended MSTFLTDC point added to the sweep.
pub const RECOMMENDED_FAMILY: &str = "MSTFLTDC recommended";

/// Logs (MCAP, CSV) and figures of the kept runs (subject A, 1×) into `<out>/<stem>.*` and
/// `<out>/figures/`, and the sweep's error–chattering plane with MSTFLTDC's recommended point
/// marked (`<out>/figures/srex_pareto.png`). `out` is [`RunDir::root`](crate::run_dir::RunDir::root)
/// or a directory under it; every file is written atomically and recorded in `dir`'s
/// manifest. When `dir` is cancelled, stops before the next file.
pub fn write_srex_files(rep: &SrexReproduction, dir: &mut crate::run_dir::RunDir, out: &std::path::Path) -> Result<(), crate::reproduce::WriteError> {
    use crate::plots::{DESIRED, Marker, PALETTE, ScatterGroup, ScatterPoint, robustness_figure_marked, scatter_groups};
    let fig = out.join("figures");
    dir.create_dir(&fig)?;
    for (i, run) in &rep.runs {
        let r = &rep.rows[*i];
        let slug: String = r.label.to_lowercase().chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
        let slug = slug.split('_').filter(|s| !s.is_empty()).collect::<Vec<_>>().join("_");
        let stem = format!("srex_{}_{}x_{slug}", r.subject, r.speed);
        let label = format!("{}, subject {}, srex profile", r.label, r.subject);
        crate::reproduce::write_run_files(dir, out, &fig, &stem, &label, &run.recording)?;
        if dir.cancelled() {
            return Ok(());
        }
    }
    if dir.cancelled() {
        return Ok(());
    }
    let mut groups = Vec::new();
    for (k, fam) in FAMILIES.iter().enumerate() {
        let points: Vec<ScatterPoint> = rep
            .sweep
            .iter()
            .filter(|p| p.stable && p.family == *fam)
            .map(|p| ScatterPoint { x: p.metrics.rms_error_rad, y: p.metrics.chattering_max_rel, label: String::new() })
            .collect();
        groups.push(ScatterGroup { legend: format!("{fam} ({} stable points)", points.len()), points, color: PALETTE[k % PALETTE.len()], marker: Marker::Dot });
    }
    if let Some(p) = rep.sweep.iter().find(|p| p.family == RECOMMENDED_FAMILY) {
        groups.push(ScatterGroup {
            legend: "MSTFLTDC, Table 1 gains, recommended configuration".into(),
            points: vec![ScatterPoint { x: p.metrics.rms_error_rad, y: p.metrics.chattering_max_rel, label: "MSTFLTDC recommended".into() }],
            color: DESIRED,
            marker: Marker::Star,
        });
    }
    dir.render(&fig.join("srex_pareto.png"), |p| {
        scatter_groups(p, "srex profile: tuning sweep, stable points (subject A, 1×)", "joint RMS error (rad)", "chattering: max_i HP-RMS(τ_i) / τ_max,i", &groups, false, true)
    })?;
    for (study, xl, logx) in [("delay", "actuation delay (control periods)", false), ("encoder", "encoder counts per joint revolution", true)] {
        let mut xs: Vec<f64> = rep.robust.iter().filter(|p| p.study == study).map(|p| p.x).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let mut labels: Vec<String> = Vec::new();
        for p in rep.robust.iter().filter(|p| p.study == study) {
            if !labels.contains(&p.label) {
                labels.push(p.label.clone());
            }
        }
        let pick = |l: &str, f: &dyn Fn(&RobustPoint) -> f64| -> (Vec<f64>, Vec<bool>) {
            xs.iter()
                .map(|x| rep.robust.iter().find(|p| p.study == study && p.label == l && p.x == *x).map_or((f64::NAN, false), |p| (f(p), !p.stable)))
                .unzip()
        };
        for (metric, yl, f) in [
            ("error", "joint RMS error (rad)", &(|p: &RobustPoint| p.metrics.rms_error_rad) as &dyn Fn(&RobustPoint) -> f64),
            ("chattering", "chattering: max_i HP-RMS(τ_i) / τ_max,i", &|p: &RobustPoint| p.metrics.chattering_max_rel),
        ] {
            let (series, unstable): (Vec<(&str, Vec<f64>)>, Vec<Vec<bool>>) = labels
                .iter()
                .map(|l| {
                    let (v, u) = pick(l, f);
                    ((l.as_str(), v), u)
                })
                .unzip();
            let what = if metric == "error" { "RMS error" } else { "per-joint chattering" };
            let against = if study == "delay" { "actuation delay" } else { "encoder resolution" };
            if dir.cancelled() {
                return Ok(());
            }
            let title = format!("srex profile: {what} against {against} (subject A, 1×)");
            dir.render(&fig.join(format!("srex_robustness_{study}_{metric}.png")), |p| robustness_figure_marked(p, &title, xl, yl, &xs, &series, &unstable, logx, true))?;
        }
    }
    Ok(())
}

/// Actuation delays of the robustness study, control periods.
pub const ROBUST_DELAYS: [usize; 4] = [0, 1, 2, 3];
/// Encoder resolutions of the robustness study, counts per joint revolution: Hall sensors
/// only (48 per motor revolution × 100, sheet §4), 200 and 500 lines ×4 through 100:1
/// (80 000, 200 000 = the profile's), a 17-bit motor encoder (13 107 200, the ideal profile's).
pub const ROBUST_ENCODER_COUNTS: [u64; 5] = [4_800, 80_000, 200_000, 2_000_000, 13_107_200];

/// One robustness point.
#[derive(Clone, Debug, Serialize)]
pub struct RobustPoint {
    /// "delay" or "encoder".
    pub study: String,
    /// The varied value (samples, or counts per joint revolution).
    pub x: f64,
    /// Row label of the controller.
    pub label: String,
    /// The run's metrics.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// RMS torque per joint, N·m.
    pub rms_torque_per_joint_nm: [f64; 7],
    /// No fault, finite metrics.
    pub stable: bool,
}

/// Error and chattering against the actuation delay ([`ROBUST_DELAYS`]) and the encoder
/// resolution ([`ROBUST_ENCODER_COUNTS`]) for each `(label, setup)` on the `srex` profile
/// (subject A, 1×, the sweep's plant). `recommend`, when given, re-derives MSTFLTDC's
/// recommended configuration for each varied plant (the library's recommendation follows the
/// plant it is given); the other setups stay fixed.
pub fn robustness(
    opts: &SrexOptions,
    setups: &[(String, ControllerSetup)],
    recommend: Option<&dyn Fn(&RunConfig) -> Result<ControllerSetup, ConfigError>>,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<RobustPoint>, ConfigError> {
    let task = crate::reproduce::task_at_speed(1)?;
    let mut jobs = Vec::new();
    let mut meta = Vec::new();
    for (label, setup) in setups {
        let is_rec = label.contains("recommended");
        for &d in &ROBUST_DELAYS {
            let mut c = base(Subject::A, setup, opts.sweep_plant, opts);
            c.timing.actuation_delay_samples = d;
            if let (true, Some(f)) = (is_rec, recommend) {
                c = f(&c)?.apply(c);
            }
            jobs.push(c);
            meta.push(("delay", d as f64, label.clone()));
        }
        for &n in &ROBUST_ENCODER_COUNTS {
            let mut c = base(Subject::A, setup, opts.sweep_plant, opts);
            c.sensor.counts_per_rev = n;
            if let (true, Some(f)) = (is_rec, recommend) {
                c = f(&c)?.apply(c);
            }
            jobs.push(c);
            meta.push(("encoder", n as f64, label.clone()));
        }
    }
    let mut out = Vec::new();
    for ((study, x, label), r) in meta.into_iter().zip(run_many_with(&jobs, &task, opts.threads, &|i, _| progress(jobs[i].controller.name()), opts.cancel.as_deref())) {
        let r = r?;
        out.push(RobustPoint { study: study.into(), x, label, rms_torque_per_joint_nm: rms_torque_per_joint(&r), stable: r.stable(), metrics: r.metrics.clone() });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::rho_text;

    #[test]
    fn rho_text_names_one_value_or_the_list() {
        assert_eq!(rho_text(&[3.2; 7]), "3.2");
        assert_eq!(rho_text(&[3.2, 3.2, 4.0]), "[3.2, 3.2, 4.0]");
        assert_eq!(rho_text(&[]), "[]");
    }
}
