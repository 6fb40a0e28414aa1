//! Records `git describe --always --dirty` of the source tree, when git and the repository
//! are there, for the run manifest's `library.git` (`run_dir::GIT_DESCRIBE`). Without them
//! the manifest carries the crate version only.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string()).filter(|s| !s.is_empty())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if let Some(d) = git(&["describe", "--always", "--dirty"]) {
        println!("cargo:rustc-env=SREX_REPORT_GIT_DESCRIBE={d}");
    }
    // Re-describe when HEAD moves (checkout, commit) or the index changes (staging).
    let mut watch = vec!["HEAD".to_string(), "index".to_string()];
    if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch.push(r);
    }
    for w in watch {
        // (A missing path would make cargo rerun this script on every build.)
        if let Some(p) = git(&["rev-parse", "--git-path", &w]).filter(|p| std::path::Path::new(p).exists()) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
}
