//! Every kind of output path, through the binary (uavsim::output's policy): a regular file
//! and a new path are replaced whole; a symlink keeps its link while its target gets the file;
//! a FIFO's reader receives the whole file and the FIFO stays; `/dev/stdout` and `-` put the
//! file alone on stdout (the table moves to stderr); a read-only directory and a full file
//! system are clear errors (exit 1, the path named, nothing half-written under a final name,
//! no temporary left); a closed stdout ends the program without a panic (exit 0 or 141). And
//! the planning spinner: on a terminal, only for plans that run longer than about 2 s.
//!
//! The read-only and full file systems are small tmpfs mounts when the tests run as root (as
//! CI does): root ignores directory permissions, so a `chmod` would prove nothing. Without
//! root the read-only case uses `chmod 0555`, and the full case `/dev/full` alone; where root
//! cannot mount, the read-only case is not tried. What was not tried is said on stderr.

use crate::sweep::{read, s, temporaries, BIN};
use std::io::{Read, Write};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use uavsim::output::BROKEN_PIPE_EXIT_CODE;

fn scratch(name: &str) -> PathBuf {
    crate::sweep::scratch(&format!("outputs-{name}"))
}

fn assert_no_temporaries(dirs: &[&Path]) {
    for dir in dirs {
        assert_eq!(
            temporaries(dir),
            Vec::<String>::new(),
            "in {}",
            dir.display()
        );
    }
}

/// Whether `path` itself is a symbolic link.
fn is_link(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "uavsim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `uavsim check --json PATH`: fast, and its JSON is the same bytes every run.
fn check_json(path: &Path) -> Output {
    ok(&["check", "--json", s(path)])
}

/// The report `check --json` writes, from a plain file: what every other kind must receive.
fn reference_report(dir: &Path) -> Vec<u8> {
    let path = dir.join("reference.json");
    check_json(&path);
    read(&path)
}

/// A short baseline plan (N = 20): a plan file of a few kB in well under a second.
const SHORT_PLAN: [&str; 5] = ["plan", "--method", "baseline", "--set", "time.slots=20"];

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

fn mkfifo(path: &Path) {
    let st = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(st.success(), "mkfifo {}", path.display());
}

/// A reader of the FIFO `path` on its own thread: opens it and reads it to its end.
struct FifoReader(std::sync::mpsc::Receiver<Vec<u8>>);

/// How long a FIFO's reader may wait once the writer is done: a writer that replaced the
/// FIFO instead of writing into it leaves the reader blocked for ever.
const FIFO_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);

impl FifoReader {
    fn start(path: &Path) -> FifoReader {
        let path = path.to_path_buf();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            std::fs::File::open(&path)
                .unwrap()
                .read_to_end(&mut bytes)
                .unwrap();
            let _ = tx.send(bytes);
        });
        FifoReader(rx)
    }

    /// What the reader received, once the writer has finished.
    fn received(self) -> Vec<u8> {
        self.0
            .recv_timeout(FIFO_TIMEOUT)
            .expect("the FIFO's reader received no end of file: the FIFO was not written")
    }
}

#[test]
fn a_regular_file_and_a_new_path_are_replaced_whole_keeping_permissions() {
    let dir = scratch("regular");
    let want = reference_report(&dir);
    // A new path in a directory that does not exist yet.
    let new = dir.join("a/b/check.json");
    check_json(&new);
    assert_eq!(read(&new), want);
    // An existing file, longer than the report and read-only: replaced, its mode kept.
    let old = dir.join("old.json");
    std::fs::write(&old, vec![b'x'; want.len() * 2]).unwrap();
    std::fs::set_permissions(&old, std::fs::Permissions::from_mode(0o440)).unwrap();
    check_json(&old);
    assert_eq!(read(&old), want);
    let mode = std::fs::metadata(&old).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o440, "the replaced file keeps its permission bits");
    assert_no_temporaries(&[&dir, &dir.join("a/b")]);
}

#[test]
fn a_symlink_stays_a_link_and_its_target_gets_the_file() {
    let dir = scratch("symlink");
    let want = reference_report(&dir);
    std::fs::create_dir_all(dir.join("real")).unwrap();
    let target = dir.join("real/report.json");
    std::fs::write(&target, b"old content").unwrap();
    // A relative link, and a chain of two links ending at it.
    let link = dir.join("link.json");
    std::os::unix::fs::symlink("real/report.json", &link).unwrap();
    let chain = dir.join("chain.json");
    std::os::unix::fs::symlink("link.json", &chain).unwrap();
    for path in [&link, &chain] {
        std::fs::write(&target, b"old content").unwrap();
        check_json(path);
        assert!(is_link(path), "{} is still a link", path.display());
        assert_eq!(read(&target), want, "the target holds the new file");
    }
    assert_eq!(
        std::fs::read_link(&link).unwrap(),
        Path::new("real/report.json")
    );
    // A dangling link: its target is created, the link kept.
    let dangling = dir.join("dangling.json");
    std::os::unix::fs::symlink("real/new.json", &dangling).unwrap();
    check_json(&dangling);
    assert!(is_link(&dangling), "the dangling link is still a link");
    assert_eq!(read(&dir.join("real/new.json")), want);
    // The temporary file was made beside the target (one file system), and is gone.
    assert_no_temporaries(&[&dir, &dir.join("real")]);
}

#[test]
fn a_fifo_reader_receives_the_whole_file_and_the_fifo_stays() {
    let dir = scratch("fifo");
    let want = reference_report(&dir);
    let fifo = dir.join("report.fifo");
    mkfifo(&fifo);
    let reader = FifoReader::start(&fifo);
    check_json(&fifo);
    assert_eq!(reader.received(), want);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_no_temporaries(&[&dir]);

    // A plan file through a FIFO, and a recording (written as a set) onto a FIFO.
    let plan_fifo = dir.join("plan.fifo");
    mkfifo(&plan_fifo);
    let reader = FifoReader::start(&plan_fifo);
    let mut args = SHORT_PLAN.to_vec();
    args.extend(["-o", s(&plan_fifo)]);
    ok(&args);
    let plan = dir.join("plan.json");
    std::fs::write(&plan, reader.received()).unwrap();
    uavsim::plan_file::PlanFile::read(&plan).expect("the FIFO's reader got a whole plan file");

    let plain = dir.join("plain");
    ok(&["record", s(&plan), "--out", s(&plain), "--name", "r"]);
    let streamed = dir.join("streamed");
    std::fs::create_dir_all(&streamed).unwrap();
    let mcap_fifo = streamed.join("r.mcap");
    mkfifo(&mcap_fifo);
    let reader = FifoReader::start(&mcap_fifo);
    ok(&["record", s(&plan), "--out", s(&streamed), "--name", "r"]);
    assert_eq!(reader.received(), read(&plain.join("r.mcap")));
    assert!(std::fs::metadata(&mcap_fifo).unwrap().file_type().is_fifo());
    assert_no_temporaries(&[&streamed]);
}

#[test]
fn dev_stdout_and_dash_put_the_file_alone_on_stdout() {
    let dir = scratch("stdout");
    let want = reference_report(&dir);
    for path in ["/dev/stdout", "-"] {
        let out = ok(&["check", "--json", path]);
        assert_eq!(text(&out.stdout), text(&want), "check --json {path}");
        assert!(
            text(&out.stderr).contains("valid"),
            "the report moves to stderr"
        );
    }
    // plan -o -: the plan file on stdout, the table and "wrote" on stderr.
    let mut args = SHORT_PLAN.to_vec();
    args.extend(["-o", "-"]);
    let out = ok(&args);
    let plan = dir.join("plan.json");
    std::fs::write(&plan, &out.stdout).unwrap();
    uavsim::plan_file::PlanFile::read(&plan).expect("stdout holds the plan file alone");
    assert!(text(&out.stderr).contains("wrote standard output"));
    // fly --json - and --csv -, one at a time; both at once are refused.
    let summary = dir.join("summary.json");
    ok(&["fly", s(&plan), "--runs", "20", "--json", s(&summary)]);
    let out = ok(&["fly", s(&plan), "--runs", "20", "--json", "-"]);
    assert_eq!(out.stdout, read(&summary));
    let csv = dir.join("runs.csv");
    ok(&["fly", s(&plan), "--runs", "20", "--csv", s(&csv)]);
    let out = ok(&["fly", s(&plan), "--runs", "20", "--csv", "-"]);
    assert_eq!(out.stdout, read(&csv));
    let out = run(&["fly", s(&plan), "--json", "-", "--csv", "/dev/stdout"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--csv = /dev/stdout: standard output takes one output only"),
        "{}",
        text(&out.stderr)
    );
}

/// A tmpfs mounted for one test (root only), unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mount a tmpfs with `options` (`size=16k`, `ro`) at `dir`, or None when mount fails.
    fn mount(dir: &Path, options: &str) -> Option<Tmpfs> {
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "uavsim-test"])
            .arg(dir)
            .stderr(Stdio::null())
            .status()
            .ok()?;
        st.success().then(|| Tmpfs(dir.to_path_buf()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Tell the person running the tests what part of a test did not run, and why (visible
/// without --nocapture: it bypasses the test harness's capture).
fn say_skipped(what: &str) {
    let _ = writeln!(std::io::stderr(), "note: {what}");
}

#[test]
fn a_read_only_directory_is_a_clear_error_and_writes_nothing() {
    let dir = scratch("read-only");
    let ro = dir.join("ro");
    std::fs::create_dir_all(&ro).unwrap();
    let _mount = if is_root() {
        // Root writes through any permission bits: only a read-only mount shows the case.
        let Some(m) = Tmpfs::mount(&ro, "ro,size=64k") else {
            say_skipped("read-only directory: not tried (root, and mount -t tmpfs failed)");
            return;
        };
        Some(m)
    } else {
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        None
    };
    let path = ro.join("check.json");
    let out = run(&["check", "--json", s(&path)]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains(&format!("writing {}", path.display()))
            && (err.contains("Read-only file system") || err.contains("Permission denied")),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(&ro).unwrap().count(),
        0,
        "nothing written"
    );
    if !is_root() {
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn a_full_file_system_is_a_clear_error_and_leaves_nothing_half_written() {
    // /dev/full: every write fails with ENOSPC; the device node must stay a device node. As
    // root, a private node of the same device (1, 7), so that a regression replaces that one
    // and not the machine's /dev/full.
    let dir = scratch("full");
    let full = if is_root() {
        let node = dir.join("full");
        let st = Command::new("mknod")
            .arg(&node)
            .args(["c", "1", "7"])
            .status();
        assert!(st.is_ok_and(|st| st.success()), "mknod {}", node.display());
        node
    } else {
        PathBuf::from("/dev/full")
    };
    let mut args = SHORT_PLAN.to_vec();
    args.extend(["-o", s(&full)]);
    let out = run(&args);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains(&format!("writing {}", full.display()))
            && err.contains("No space left on device"),
        "{err}"
    );
    assert!(
        !text(&out.stdout).contains("wrote"),
        "no 'wrote' on a failure"
    );
    let meta = std::fs::metadata(&full).unwrap();
    assert!(
        meta.file_type().is_char_device(),
        "{} is still a device",
        full.display()
    );

    let small = dir.join("small");
    std::fs::create_dir_all(&small).unwrap();
    let Some(_mount) = is_root()
        .then(|| Tmpfs::mount(&small, "size=16k"))
        .flatten()
    else {
        say_skipped("full file system: only /dev/full was tried (mounting a tmpfs needs root)");
        return;
    };
    // An earlier, small file under the final name, and a plan of about 80 kB (N = 100)
    // that cannot fit: the earlier file stays whole, no temporary is left.
    let path = small.join("plan.json");
    std::fs::write(&path, b"earlier plan").unwrap();
    let out = run(&["plan", "--method", "baseline", "-o", s(&path)]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains(&format!("writing {}", path.display()))
            && err.contains("No space left on device"),
        "{err}"
    );
    assert_eq!(read(&path), b"earlier plan");
    let names: Vec<_> = std::fs::read_dir(&small)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["plan.json"], "no temporary file left");
}

/// Run `command` in bash with `set -o pipefail` off, and return the exit status of its first
/// process (`PIPESTATUS[0]`) and the pipeline's stderr.
fn first_status_of_pipeline(command: &str) -> (i32, String) {
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "{command} >/dev/null; echo \"status=${{PIPESTATUS[0]}}\" >&2"
        ))
        .env("UAVSIM", BIN)
        .output()
        .unwrap();
    let err = text(&out.stderr);
    let status = err
        .lines()
        .find_map(|l| l.strip_prefix("status="))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no status from {command}: {err}"));
    (status, err)
}

#[test]
fn a_closed_stdout_ends_the_program_without_a_panic() {
    // The issue's two pipelines: whichever way the race with `head` goes, 0 or 141.
    for command in [
        "\"$UAVSIM\" check | head -1",
        "\"$UAVSIM\" plan --method baseline -o - | head -c 10",
    ] {
        let (status, err) = first_status_of_pipeline(command);
        assert!(
            status == 0 || status == BROKEN_PIPE_EXIT_CODE,
            "{command}: status {status}, {err}"
        );
        assert!(!err.contains("panicked"), "{command}: {err}");
    }
    // A reader that has gone before the first write: EPIPE for sure, so exit 141 quietly.
    let mut child = Command::new(BIN)
        .arg("check")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(BROKEN_PIPE_EXIT_CODE));
    assert_eq!(text(&out.stderr), "", "quiet: no message");
    // A large output (a per-run CSV of about 1 MB) into `head -c 10`: 141, no panic.
    let dir = scratch("pipe");
    let plan = dir.join("plan.json");
    let mut args = SHORT_PLAN.to_vec();
    args.extend(["-o", s(&plan)]);
    ok(&args);
    let (status, err) = first_status_of_pipeline(&format!(
        "\"$UAVSIM\" fly '{}' --runs 5000 --csv - | head -c 10",
        plan.display()
    ));
    assert_eq!(status, BROKEN_PIPE_EXIT_CODE, "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn stdout_that_cannot_be_written_is_an_error_naming_it() {
    let out = Command::new(BIN)
        .arg("check")
        .stdout(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        )
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("error: writing standard output: No space left on device"),
        "{err}"
    );
}

/// Run `args` on a pseudo-terminal (`script`); returns what the terminal showed and how long
/// the command took.
fn on_a_terminal(args: &[&str]) -> (String, std::time::Duration) {
    let command = std::iter::once(BIN)
        .chain(args.iter().copied())
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(" ");
    let start = std::time::Instant::now();
    let out = Command::new("script")
        .args(["-q", "-e", "-c", &command, "/dev/null"])
        .stdin(Stdio::null())
        .output()
        .expect("script (util-linux) runs a command on a pseudo-terminal");
    let took = start.elapsed();
    assert!(out.status.success(), "{command}: {}", text(&out.stdout));
    (text(&out.stdout), took)
}

#[test]
fn a_long_plan_shows_its_progress_on_a_terminal_and_a_short_one_does_not() {
    use uavsim::plan_and_fly::PROGRESS_DELAY;
    // eh-aware on WoJ at N = 200: several seconds (about 6 s of CPU here). Whether the spinner
    // must have appeared is decided by the time the run took: surely when it took 1 s longer
    // than the delay, surely not when it took less than the delay.
    let long = [
        "plan",
        "--method",
        "eh-aware",
        "--scheme",
        "woj",
        "--set",
        "time.slots=200",
    ];
    let (shown, took) = on_a_terminal(&long);
    let spinner = shown.contains("plan (eh-aware): 0/1 schemes planned");
    if took > PROGRESS_DELAY + std::time::Duration::from_secs(1) {
        assert!(spinner, "{took:?} without a spinner: {shown}");
    } else if took < PROGRESS_DELAY {
        assert!(!spinner, "a spinner after {took:?}: {shown}");
    } else {
        say_skipped(&format!(
            "the long plan took {took:?}, too close to the spinner's delay to tell"
        ));
    }
    assert!(
        shown.contains("WoJ     eh-aware"),
        "the table is there: {shown}"
    );
    let (shown, took) = on_a_terminal(&SHORT_PLAN);
    assert!(took < PROGRESS_DELAY, "the short plan took {took:?}");
    assert!(!shown.contains("schemes planned"), "{shown}");
    assert!(
        shown.contains("scheme  method"),
        "the table is there: {shown}"
    );
}
