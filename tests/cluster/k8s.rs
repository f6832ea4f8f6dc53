//! tools/cluster/k8s-sweep.sh against a stand-in kubectl (tests/cluster/kubectl-stub.sh: no
//! Kubernetes cluster runs in CI) that plays a Job's life: a failed shards Job ends the script
//! at once with exit 1 (it does not wait for a `complete` that never comes), and the merge is
//! never released; a failed merge Job, pods stuck Pending and a Job past its timeout end it
//! too; a rerun deletes the earlier Jobs before applying; SHARDS and `completions` must agree
//! (exit 2 before any kubectl call).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// Each scenario ends within this (the script polls every second here); the failure modes
/// this guards against waited 48 hours.
const PROMPT: Duration = Duration::from_secs(20);

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-k8s-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run k8s-sweep.sh with the stand-in kubectl playing `play`; returns its output, the calls
/// it made (one line each) and how long it took.
fn run(play: &str, manifest: Option<&Path>, dir: &Path) -> (Output, Vec<String>, Duration) {
    let log = dir.join(format!("{play}.calls"));
    let _ = std::fs::remove_file(&log);
    let mut c = Command::new("bash");
    c.arg(repo("tools/cluster/k8s-sweep.sh"));
    if let Some(m) = manifest {
        c.arg(m);
    }
    c.env("KUBECTL", repo("tests/cluster/kubectl-stub.sh"))
        .env("STUB_PLAY", play)
        .env("STUB_LOG", &log)
        .env("POLL_S", "1")
        .env("PENDING_TIMEOUT", "2")
        .env("SHARD_TIMEOUT", "4");
    let start = Instant::now();
    let out = c.output().unwrap();
    let took = start.elapsed();
    let calls = std::fs::read_to_string(&log)
        .unwrap_or_default()
        .lines()
        .map(String::from)
        .collect();
    (out, calls, took)
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn position(calls: &[String], prefix: &str) -> Option<usize> {
    calls.iter().position(|c| c.starts_with(prefix))
}

#[test]
fn k8s_sweep_returns_at_once_on_a_failed_job_and_replaces_earlier_jobs() {
    let dir = scratch("stub");

    // A sweep that works: the earlier Jobs are deleted (with their pods) before the apply,
    // the merge is released only after the shards completed.
    let (out, calls, _) = run("ok", None, &dir);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let delete = position(&calls, "delete job uavsim-sweep-shards uavsim-sweep-merge")
        .unwrap_or_else(|| panic!("no delete of the earlier Jobs: {calls:?}"));
    assert!(calls[delete].contains("--cascade=foreground"), "{calls:?}");
    let apply = position(&calls, "apply -f").unwrap();
    let patch = position(&calls, "patch job uavsim-sweep-merge").unwrap();
    assert!(delete < apply && apply < patch, "{calls:?}");

    // The shards Job fails: exit 1 at once, naming the reason and the failed indexes; the
    // merge is not released.
    let (out, calls, took) = run("shards-fail", None, &dir);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(took < PROMPT, "took {took:?}");
    assert!(
        err.contains("job uavsim-sweep-shards failed: FailedIndexes")
            && err.contains("failed indexes: 1,3"),
        "{err}"
    );
    assert!(
        err.contains("logs -l job-name=uavsim-sweep-shards"),
        "{err}"
    );
    assert_eq!(position(&calls, "patch"), None, "merge released: {calls:?}");

    // The merge Job fails (exit 2 matched its FailJob rule): exit 1.
    let (out, _, took) = run("merge-fail", None, &dir);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(took < PROMPT, "took {took:?}");
    assert!(
        err.contains("job uavsim-sweep-merge failed: PodFailurePolicy"),
        "{err}"
    );

    // Pods that stay Pending (PENDING_TIMEOUT 2 s), and a Job past its timeout (4 s).
    let (out, _, took) = run("pending", None, &dir);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(took < PROMPT, "took {took:?}");
    assert!(
        err.contains("every pod has been Pending") && err.contains("describe pod"),
        "{err}"
    );
    let (out, _, took) = run("running", None, &dir);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(took < PROMPT, "took {took:?}");
    assert!(err.contains("neither Complete nor Failed"), "{err}");

    // SHARDS and completions disagree: exit 2 naming both, before any kubectl call.
    let shipped = std::fs::read_to_string(repo("tools/cluster/k8s-sweep.yaml")).unwrap();
    let edited = shipped.replace("completions: 4 # = SHARDS", "completions: 3");
    assert_ne!(edited, shipped, "the manifest's completions line moved");
    let manifest = dir.join("three.yaml");
    std::fs::write(&manifest, edited).unwrap();
    let (out, calls, _) = run("ok", Some(&manifest), &dir);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("three.yaml")
            && err.contains("data.SHARDS = 4")
            && err.contains("spec.completions = 3"),
        "{err}"
    );
    assert!(calls.is_empty(), "kubectl called: {calls:?}");
}
