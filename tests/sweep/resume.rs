use super::*;
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn journal_lines(path: &Path) -> usize {
    std::fs::read(path)
        .map(|b| b.iter().filter(|&&c| c == b'\n').count())
        .unwrap_or(0)
}

/// Interrupt a sweep with `signal` once three of its eight points are journaled, then
/// `--resume` it: the same bytes as an uninterrupted run, nothing half-written left behind.
fn interrupt_then_resume_equals_an_uninterrupted_run(name: &str, signal: i32) {
    let dir = scratch(name);
    let sweep = write(
        &dir,
        "s.toml",
        &small_sweep(name, 3, "[0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45]"),
    );
    let clean = dir.join("clean");
    uavsim_ok(&["sweep", s(&sweep), "--out", s(&clean)], &[]);

    // One thread, 200 ms per point: interrupt once three points are journaled.
    let out = dir.join("interrupted");
    let mut child = Command::new(BIN)
        .args(["sweep", s(&sweep), "--out", s(&out)])
        .env("RAYON_NUM_THREADS", "1")
        .env("UAVSIM_SWEEP_POINT_DELAY_MS", "200")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let journal = out.join("journal.jsonl");
    let started = Instant::now();
    while journal_lines(&journal) < 1 + 3 {
        assert!(started.elapsed() < Duration::from_secs(60), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it was interrupted"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    send_signal(&child, signal);
    let status = child.wait().unwrap();
    if signal == libc::SIGINT {
        // The handler removes the temporary files and exits 130.
        assert_eq!(status.code(), Some(130), "{status:?}");
        assert_eq!(temporaries(&out), Vec::<String>::new());
    } else {
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(signal), "{status:?}");
    }
    let done = journal_lines(&journal) - 1;
    assert!((3..8).contains(&done), "{done} points journaled");
    assert!(
        !out.join("results.csv").exists(),
        "the interrupted run must not have finished"
    );

    // A write cut short by the interruption: half a line at the end of the journal.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&journal)
        .unwrap();
    f.write_all(b"{\"point\":7,\"rows\":[[\"7\",\"0.4").unwrap();
    drop(f);

    // Without --resume the directory is refused (nothing is overwritten).
    let r = uavsim(&["sweep", s(&sweep), "--out", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--resume"));

    let r = uavsim_ok(&["sweep", s(&sweep), "--out", s(&out), "--resume"], &[]);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        stdout.contains(&format!("{} evaluated, {done} from the journal", 8 - done)),
        "{stdout}"
    );
    for f in ["results.csv", "manifest.json", "asr-vs-eve-radius.svg"] {
        assert_same_file(&clean.join(f), &out.join(f));
    }
    // The journal is whole again: header + 8 points, every line complete.
    assert_eq!(journal_lines(&journal), 9);
    assert!(read(&journal).ends_with(b"\n"));
    assert_eq!(temporaries(&out), Vec::<String>::new());

    // Resuming a finished sweep evaluates nothing and writes the same bytes.
    let r = uavsim_ok(&["sweep", s(&sweep), "--out", s(&out), "--resume"], &[]);
    assert!(String::from_utf8_lossy(&r.stdout).contains("0 evaluated, 8 from the journal"));
    assert_eq!(
        read(&clean.join("results.csv")),
        read(&out.join("results.csv"))
    );
}

#[test]
fn kill_during_a_sweep_then_resume_equals_an_uninterrupted_run() {
    interrupt_then_resume_equals_an_uninterrupted_run("resume", libc::SIGKILL);
}

#[test]
fn sigint_during_a_sweep_then_resume_equals_an_uninterrupted_run() {
    interrupt_then_resume_equals_an_uninterrupted_run("resume-sigint", libc::SIGINT);
}

#[test]
fn resume_refuses_the_journal_of_a_changed_sweep() {
    let dir = scratch("resume-changed");
    let sweep = write(&dir, "s.toml", &small_sweep("changed", 3, "[0.1, 0.2]"));
    let out = dir.join("out");
    uavsim_ok(&["sweep", s(&sweep), "--out", s(&out)], &[]);
    write(&dir, "s.toml", &small_sweep("changed", 4, "[0.1, 0.2]"));
    let r = uavsim(&["sweep", s(&sweep), "--out", s(&out), "--resume"], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("another sweep"));
}
