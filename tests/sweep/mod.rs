//! Sweeps through the binary: shards + merge == unsharded, kill -9 or SIGINT + resume ==
//! uninterrupted, failing points become error rows, merge refuses foreign parts, bad sweep
//! files exit 2.

mod bad_input;
mod cluster;
mod failing;
mod realised;
mod resume;
mod shards;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub const BIN: &str = env!("CARGO_BIN_EXE_uavsim");

/// A fresh, empty directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small, fast sweep over the eavesdropper radius (baseline method, N = 20, few runs).
pub fn small_sweep(name: &str, seed: u64, values: &str) -> String {
    format!(
        r#"name = "{name}"
method = "baseline"
set = ["time.slots=20"]
runs = 20
seed = {seed}
[[parameter]]
key = "geometry.eve_radius"
values = {values}
[[parameter]]
key = "geometry.altitude"
values = [1.5]
[[plot]]
name = "asr-vs-eve-radius"
x = "geometry.eve_radius"
x_label = "R_E (length units)"
y = "asr"
"#
    )
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run the binary with arguments and extra environment variables.
pub fn uavsim(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(BIN);
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// Send `signal` (`libc::SIGINT`, `libc::SIGKILL`, ...) to a child process.
pub fn send_signal(child: &std::process::Child, signal: i32) {
    // SAFETY: kill(2) on the pid of our own child; it has not been waited for, so the pid is
    // still its own.
    let r = unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    assert_eq!(r, 0, "kill({}, {signal}) failed", child.id());
}

/// The hidden temporary files (`.NAME.tmp-PID`, uavsim::io) in `dir`.
pub fn temporaries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with('.') && n.contains(".tmp-"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Run and require success.
pub fn uavsim_ok(args: &[&str], env: &[(&str, &str)]) -> Output {
    let out = uavsim(args, env);
    assert!(
        out.status.success(),
        "uavsim {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The rows of a CSV file as string records (header first).
pub fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap();
    r.records()
        .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
        .collect()
}

/// Assert two files have the same bytes; on a difference, show the first differing line.
pub fn assert_same_file(a: &Path, b: &Path) {
    let (x, y) = (read(a), read(b));
    if x == y {
        return;
    }
    let (xs, ys) = (String::from_utf8_lossy(&x), String::from_utf8_lossy(&y));
    let line = xs
        .lines()
        .zip(ys.lines())
        .enumerate()
        .find(|(_, (l, r))| l != r);
    match line {
        Some((i, (l, r))) => panic!(
            "{} and {} differ at line {}:\n  {l}\n  {r}",
            a.display(),
            b.display(),
            i + 1
        ),
        None => panic!(
            "{} ({} bytes) and {} ({} bytes) differ",
            a.display(),
            x.len(),
            b.display(),
            y.len()
        ),
    }
}
