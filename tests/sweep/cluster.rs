//! tools/cluster/slurm-sweep.sh against a stand-in `sbatch` that records its calls: the
//! submission it makes, then its array tasks and merge job run the way Slurm would run them.

use super::*;
use std::process::Command;

#[test]
fn the_slurm_script_submits_an_array_and_a_dependent_merge_that_reproduce_the_sweep() {
    let dir = scratch("slurm");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/cluster/slurm-sweep.sh");
    let sweep = write(
        &dir,
        "s.toml",
        &small_sweep("slurm", 5, "[0.1, 0.2, 0.3, 0.4, 0.5]"),
    );
    // The stand-in sbatch appends its arguments (one per line, then a blank line) to a log and
    // prints a job id like `sbatch --parsable` does.
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let calls = dir.join("sbatch-calls");
    write(
        &bin,
        "sbatch",
        &format!(
            "#!/usr/bin/env bash\nn=$(grep -c '^$' '{0}' 2>/dev/null || true)\nprintf '%s\\n' \"$@\" >> '{0}'\necho >> '{0}'\necho \"$((4200 + n));cluster\"\n",
            calls.display()
        ),
    );
    Command::new("chmod")
        .arg("+x")
        .arg(bin.join("sbatch"))
        .status()
        .unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let out = dir.join("out");
    let submit = Command::new("bash")
        .arg(&script)
        .args([s(&sweep), "3", s(&out)])
        .env("PATH", &path)
        .env("UAVSIM", BIN)
        .env("SBATCH_ARGS", "--partition=short")
        .output()
        .unwrap();
    assert!(
        submit.status.success(),
        "{}",
        String::from_utf8_lossy(&submit.stderr)
    );
    let log = std::fs::read_to_string(&calls).unwrap();
    let jobs: Vec<Vec<&str>> = log
        .split("\n\n")
        .filter(|j| !j.trim().is_empty())
        .map(|j| j.lines().collect())
        .collect();
    assert_eq!(jobs.len(), 2, "{log}");
    let (array, merge) = (&jobs[0], &jobs[1]);
    assert!(
        array.contains(&"--array=0-2") && array.contains(&"--partition=short"),
        "{array:?}"
    );
    assert!(merge.contains(&"--dependency=afterok:4200"), "{merge:?}");
    // The job script and its arguments follow the options.
    let job_args = |job: &Vec<&str>| -> Vec<String> {
        let i = job
            .iter()
            .position(|a| a.ends_with("slurm-sweep.sh"))
            .unwrap();
        job[i + 1..].iter().map(|a| a.to_string()).collect()
    };
    let task_args = job_args(array);
    assert_eq!(task_args[0], "--task");

    // Run the array's tasks as Slurm would (out of order), then the merge job.
    for k in [2, 0, 1] {
        let r = Command::new("bash")
            .arg(&script)
            .args(&task_args)
            .env("UAVSIM", BIN)
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_CPUS_PER_TASK", "1")
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let r = Command::new("bash")
        .arg(&script)
        .args(job_args(merge))
        .env("UAVSIM", BIN)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));

    let whole = dir.join("whole");
    uavsim_ok(&["sweep", s(&sweep), "--out", s(&whole)], &[]);
    for f in ["results.csv", "manifest.json", "asr-vs-eve-radius.svg"] {
        assert_same_file(&whole.join(f), &out.join("merged").join(f));
    }

    // Bad shard counts are refused before anything is submitted.
    let r = Command::new("bash")
        .arg(&script)
        .args([s(&sweep), "0"])
        .env("PATH", &path)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
}
