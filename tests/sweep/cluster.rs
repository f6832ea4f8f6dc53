//! tools/cluster/slurm-sweep.sh against a stand-in `sbatch` that records its calls: the
//! submission it makes (each job's own options from SBATCH_ARRAY_ARGS and SBATCH_MERGE_ARGS,
//! --throttle), then its array tasks and merge job run the way Slurm would run them (with an
//! empty environment, as `--export=NONE` gives) and write their state files; options the
//! script owns and bad arguments are refused before sbatch. tests/cluster/slurm.rs runs the
//! same script on a real Slurm cluster.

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
    // No queue: the stand-in squeue lists nothing (every earlier job has ended).
    write(&bin, "squeue", "#!/usr/bin/env bash\nexit 0\n");
    Command::new("chmod")
        .arg("+x")
        .arg(bin.join("sbatch"))
        .arg(bin.join("squeue"))
        .status()
        .unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let out = dir.join("out");
    let submit = Command::new("bash")
        .arg(&script)
        .args(["--throttle", "2", s(&sweep), "3", s(&out)])
        .env("PATH", &path)
        .env("UAVSIM", BIN)
        .env("SBATCH_ARGS", "--partition=short")
        .env("SBATCH_ARRAY_ARGS", "--time=02:00:00")
        .env("SBATCH_MERGE_ARGS", "--time=00:10:00 --job-name=my-merge")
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
    for option in [
        "--array=0-2%2",
        "--partition=short",
        "--cpus-per-task=1",
        "--open-mode=append",
        "--job-name=uavsim-out",
        "--time=02:00:00",
    ] {
        assert!(array.contains(&option), "{option}: {array:?}");
    }
    for option in [
        "--dependency=afterok:4200",
        "--kill-on-invalid-dep=yes",
        "--open-mode=append",
        "--partition=short",
        "--time=00:10:00",
        "--job-name=my-merge",
    ] {
        assert!(merge.contains(&option), "{option}: {merge:?}");
    }
    // Each job gets its own options only, and one --array and one --dependency (the
    // script's).
    assert!(!array.contains(&"--time=00:10:00"), "{array:?}");
    assert!(!merge.contains(&"--time=02:00:00"), "{merge:?}");
    assert!(!merge.iter().any(|o| o.starts_with("--array")), "{merge:?}");
    assert_eq!(
        array.iter().filter(|o| o.starts_with("--array")).count(),
        1,
        "{array:?}"
    );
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
    // The binary travels as an argument (an absolute path), not through the environment.
    let bin = std::fs::canonicalize(BIN).unwrap();
    assert_eq!(Path::new(&task_args[1]), bin);

    // Run the array's tasks as Slurm would (out of order), with nothing in the environment
    // but Slurm's variables, then the merge job. Task 1 runs alone, as a resubmitted task
    // does (an array of one task: SLURM_ARRAY_TASK_COUNT=1): it is still shard 1/3.
    let job = |args: &[String], slurm: &[(&str, &str)]| {
        let r = Command::new("/bin/bash")
            .arg(&script)
            .args(args)
            .env_clear()
            .envs(slurm.iter().copied())
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout).into_owned()
    };
    for (k, count) in [("2", "3"), ("0", "3"), ("1", "1")] {
        let log = job(
            &task_args,
            &[
                ("SLURM_ARRAY_TASK_ID", k),
                ("SLURM_ARRAY_JOB_ID", "4200"),
                ("SLURM_ARRAY_TASK_COUNT", count),
                ("SLURM_CPUS_PER_TASK", "2"),
            ],
        );
        assert!(
            log.contains(&format!("(shard {k}/3)")) && log.contains("2 thread(s)"),
            "{log}"
        );
    }
    job(&job_args(merge), &[("SLURM_JOB_ID", "4201")]);
    // Each job wrote its final state beside the parts, for --wait to read once Slurm has
    // forgotten the job.
    for (file, job) in [
        ("4200.0.state", "4200_0"),
        ("4200.2.state", "4200_2"),
        ("4201.merge.state", "4201"),
    ] {
        let state = std::fs::read_to_string(out.join("slurm").join(file)).unwrap();
        assert!(
            state.contains("state=COMPLETED\nexit=0\n") && state.contains(&format!("job={job}\n")),
            "{file}: {state}"
        );
    }

    let whole = dir.join("whole");
    uavsim_ok(&["sweep", s(&sweep), "--out", s(&whole)], &[]);
    for f in ["results.csv", "manifest.json", "asr-vs-eve-radius.svg"] {
        assert_same_file(&whole.join(f), &out.join("merged").join(f));
    }

    // `--tasks 1` resubmits task 1 alone, with a new merge job.
    std::fs::remove_file(&calls).unwrap();
    let r = Command::new("bash")
        .arg(&script)
        .args(["--tasks", "1", s(&sweep), "3", s(&out)])
        .env("PATH", &path)
        .env("UAVSIM", BIN)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let log = std::fs::read_to_string(&calls).unwrap();
    assert!(log.lines().any(|l| l == "--array=1"), "{log}");
    assert_eq!(log.matches("--kill-on-invalid-dep=yes").count(), 1, "{log}");
    // The new merge waits for the new array only (the stand-in numbers it 4200 again), not
    // for tasks of an earlier one: their parts are finished and nothing of it is queued.
    assert!(
        log.lines().any(|l| l == "--dependency=afterok:4200"),
        "{log}"
    );

    // Refused before anything is submitted (exit 2, sbatch never called): bad shard counts,
    // a task that does not exist, and a sweep file uavsim refuses (named, with its key).
    std::fs::remove_file(&calls).unwrap();
    let bad = write(&dir, "bad.toml", &small_sweep("bad", 5, "[0.1, \"wide\"]"));
    let fresh = dir.join("fresh");
    let fresh_args = [s(&sweep), "3", s(&fresh)];
    let cases: [(Vec<&str>, &str, &str, &str); 9] = [
        (vec![s(&sweep), "0"], "", "", "SHARDS must be"),
        (
            vec!["--tasks", "3", s(&sweep), "3"],
            "",
            "",
            "task 3 does not exist",
        ),
        (
            vec!["--cpus", "0", s(&sweep), "3"],
            "",
            "",
            "--cpus must be",
        ),
        (
            vec!["--wait-limit", "soon", s(&sweep), "3"],
            "",
            "",
            "--wait-limit must be",
        ),
        (vec![s(&bad), "3"], "", "", "parameter[0].values[1]"),
        // Options the script sets itself, in any of the three variables.
        (
            fresh_args.to_vec(),
            "SBATCH_ARGS",
            "--partition=short --dependency=afterany:7",
            "SBATCH_ARGS: '--dependency=afterany:7' sets --dependency",
        ),
        (
            fresh_args.to_vec(),
            "SBATCH_ARRAY_ARGS",
            "--array=0-2%1",
            "use --throttle N",
        ),
        (
            fresh_args.to_vec(),
            "SBATCH_MERGE_ARGS",
            "-a 0",
            "SBATCH_MERGE_ARGS: '-a' sets --array",
        ),
        (
            fresh_args.to_vec(),
            "SBATCH_ARGS",
            "--dep=afterok:7",
            "sets --dependency",
        ),
    ];
    for (args, var, value, message) in cases {
        let mut c = Command::new("bash");
        c.arg(&script)
            .args(&args)
            .env("PATH", &path)
            .env("UAVSIM", BIN);
        if !var.is_empty() {
            c.env(var, value);
        }
        let r = c.output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?} {var}={value}: {err}");
        assert!(err.contains(message), "{args:?} {var}={value}: {err}");
        assert!(!calls.exists(), "{args:?} {var}={value} submitted a job");
    }
    let r = Command::new("bash")
        .arg(&script)
        .args([s(&bad), "3"])
        .env("PATH", &path)
        .env("UAVSIM", BIN)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("parameter[0].values[1]"),
        "{err}"
    );
}
