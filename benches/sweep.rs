//! Sweep throughput: the cost of one sweep run (20 s of the triangle task: its 15 s lap, then
//! 5 s holding; 16 000 control periods; `srex_sweep::run_one`:
//! the run, its metrics, the gain and TDE verdicts, the row) on both plants and both profiles,
//! and a local sweep of 8 such 20 s runs (`srex`, analytic) on 1 and on 2 threads (the scaling
//! of the rayon pool; plan, parts, status file and all, into a fresh directory per iteration).
//! The runs are the 20 s triangle the throughput target is stated for: with 2 s runs the
//! sweep's fixed cost (the plan, the directory, the thread pool) weighs as much as the runs and
//! the ratio measures it instead of the pool.
//!
//! Runs per second per core = 1 / the median of `sweep_run/*`. The 1 → 2 core scaling is the
//! ratio of the medians of `sweep_local_8/threads_1` and `.../threads_2` of the same run.
//!
//! Run: `cargo bench --bench sweep` (see BENCHMARKS.md, "Sweeps").

use criterion::{Criterion, criterion_group, criterion_main};
use srex_sweep::{LocalOptions, Plan, SweepSpec, run_one, sweep};
use std::hint::black_box;
use std::time::Duration;

fn spec(profile: &str, plant: &str, samples: usize, duration: Option<f64>) -> SweepSpec {
    let duration = duration.map_or(String::new(), |d| format!("duration_s = {d}\n"));
    let text = format!(
        r#"
seed = 1
sampling = "halton"
samples = {samples}
profile = "{profile}"
plant = "{plant}"
{duration}
[[controllers]]
name = "MSTFLTDC recommended"
preset = "recommended"
"#
    );
    match SweepSpec::from_toml(&text) {
        Ok(s) => s,
        Err(e) => panic!("bench spec: {e}"),
    }
}

fn one_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep_run");
    g.sample_size(10).measurement_time(Duration::from_secs(20)).warm_up_time(Duration::from_secs(1));
    for (profile, plant) in [("ideal", "analytic"), ("srex", "analytic"), ("ideal", "rapier"), ("srex", "rapier")] {
        let plan = match Plan::new(&spec(profile, plant, 1, Some(20.0))) {
            Ok(p) => p,
            Err(e) => panic!("{e}"),
        };
        g.bench_function(format!("{plant}_{profile}_20s"), |b| b.iter(|| black_box(run_one(&plan, 0, None, None))));
    }
    g.finish();
}

fn local_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep_local_8");
    g.sample_size(10).measurement_time(Duration::from_secs(60)).warm_up_time(Duration::from_secs(1));
    let s = spec("srex", "analytic", 8, Some(20.0));
    let base = std::env::temp_dir().join(format!("mstfl-bench-sweep-{}", std::process::id()));
    for threads in [1, 2] {
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                let _ = std::fs::remove_dir_all(&base);
                let r = sweep(&s, &base, &LocalOptions { threads, ..LocalOptions::default() });
                black_box(r.map(|x| x.progress.done).unwrap_or(0))
            })
        });
    }
    let _ = std::fs::remove_dir_all(&base);
    g.finish();
}

criterion_group!(benches, one_run, local_scaling);
criterion_main!(benches);
