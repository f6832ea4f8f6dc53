use super::*;

#[test]
fn shards_then_merge_equal_the_unsharded_run_byte_for_byte() {
    let dir = scratch("shards");
    // Five points over three shards (2 + 2 + 1 points), awkward decimals on purpose.
    // The paper method (Algorithm 1 with Clarabel) must be as reproducible as the baseline.
    let text = small_sweep("shards", 7, "[0.1, 0.2, 0.3, 0.35, 0.45]")
        .replace("method = \"baseline\"", "method = \"paper\"");
    let sweep = write(&dir, "s.toml", &text);
    let whole = dir.join("whole");
    uavsim_ok(
        &["sweep", s(&sweep), "--out", s(&whole)],
        &[("RAYON_NUM_THREADS", "1")],
    );
    let mut parts = Vec::new();
    for k in 0..3 {
        let part = dir.join(format!("parts/{k}"));
        uavsim_ok(
            &[
                "sweep",
                s(&sweep),
                "--shard",
                &format!("{k}/3"),
                "--out",
                s(&part),
            ],
            &[("RAYON_NUM_THREADS", "2")],
        );
        // A part holds only its own points, and draws no plot.
        let rows = csv_rows(&part.join("results.csv"));
        assert!(rows[1..]
            .iter()
            .all(|r| r[0].parse::<usize>().unwrap() % 3 == k));
        assert!(!part.join("asr-vs-eve-radius.svg").exists());
        parts.push(part);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    // Parts given out of order: the merge sorts.
    args.extend([s(&parts[2]), s(&parts[0]), s(&parts[1])]);
    args.extend(["--out", s(&merged)]);
    uavsim_ok(&args, &[]);

    for f in [
        "results.csv",
        "manifest.json",
        "asr-vs-eve-radius.svg",
        "asr-vs-eve-radius.png",
    ] {
        assert_same_file(&whole.join(f), &merged.join(f));
    }
    // The whole run: one row per point and scheme, sorted by point then scheme.
    let rows = csv_rows(&whole.join("results.csv"));
    assert_eq!(rows.len(), 1 + 5 * 3);
    let keys: Vec<(usize, String)> = rows[1..]
        .iter()
        .map(|r| (r[0].parse().unwrap(), r[3].clone()))
        .collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);
    assert_eq!(rows[0][1], "geometry.eve_radius");
    assert_eq!(rows[4][1], "0.2");
    let status = rows[0].iter().position(|c| c == "planner_status").unwrap();
    assert!(
        rows[1..].iter().all(|r| r[status] == "converged"),
        "{rows:?}"
    );
    // The part manifests name their shard; the merged one is whole.
    let part0 = String::from_utf8(read(&parts[0].join("manifest.json"))).unwrap();
    assert!(part0.contains("\"count\": 3"));
    // timings.csv of the merge holds every point and scheme too.
    assert_eq!(csv_rows(&merged.join("timings.csv")).len(), 1 + 5 * 3);
}

#[test]
fn merge_refuses_foreign_overlapping_and_incomplete_parts() {
    let dir = scratch("refuse");
    let a = write(&dir, "a.toml", &small_sweep("refuse", 1, "[0.1, 0.2, 0.3]"));
    let b = write(&dir, "b.toml", &small_sweep("refuse", 2, "[0.1, 0.2, 0.3]"));
    let part = |sweep: &Path, shard: &str, out: &str| {
        let out = dir.join(out);
        uavsim_ok(
            &["sweep", s(sweep), "--shard", shard, "--out", s(&out)],
            &[],
        );
        out
    };
    let a0 = part(&a, "0/2", "a0");
    let a1 = part(&a, "1/2", "a1");
    let b1 = part(&b, "1/2", "b1");
    let out = dir.join("out");

    // A part of a different sweep (another seed).
    let r = uavsim(&["merge", s(&a0), s(&b1), "--out", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("sweep_hash") && err.contains("different sweeps"),
        "{err}"
    );
    assert!(err.contains("b1"), "{err}");

    // The same part twice.
    let r = uavsim(&["merge", s(&a0), s(&a1), s(&a0), "--out", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("overlap"));

    // A missing shard.
    let r = uavsim(&["merge", s(&a0), "--out", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("no part holds these points") && err.contains("points = 1:"),
        "{err}"
    );

    // A part whose results lost a row (an unfinished shard).
    let text = String::from_utf8(read(&a1.join("results.csv"))).unwrap();
    let cut: Vec<&str> = text.lines().collect();
    std::fs::write(
        a1.join("results.csv"),
        cut[..cut.len() - 1].join("\n") + "\n",
    )
    .unwrap();
    let r = uavsim(&["merge", s(&a0), s(&a1), "--out", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("unfinished"));

    // An edited manifest no longer matches its hash.
    let m = String::from_utf8(read(&a0.join("manifest.json"))).unwrap();
    std::fs::write(
        a0.join("manifest.json"),
        m.replace("\"runs\": 20", "\"runs\": 21"),
    )
    .unwrap();
    let r = uavsim(&["merge", s(&a0), s(&a1), "--out", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("edited or damaged"));
    assert!(!out.join("results.csv").exists());
}

/// A sweep over the rate model (fixed rates, feedback) and the secrecy target, with outage
/// targets (the outage and feedback planners) and a plot with a series: two shards merged are
/// the unsharded run, byte for byte, and the series plot draws one curve per rate model.
#[test]
fn feedback_sweeps_shard_and_merge_to_the_unsharded_bytes() {
    let dir = scratch("shards-feedback");
    let text = r#"name = "feedback-shards"
method = "eh-aware"
set = ["time.slots=20", "planner.connection_outage_max=0.1", "planner.eh_outage_max=0.4"]
runs = 50
seed = 3
[[parameter]]
key = "simulation.rates"
values = ["fixed", "feedback"]
[[parameter]]
key = "planner.secrecy_outage_max"
values = [0.05, 0.2]
[[plot]]
name = "asr-by-rates"
x = "planner.secrecy_outage_max"
series = "simulation.rates"
y = "asr"
"#;
    let sweep = write(&dir, "s.toml", text);
    let whole = dir.join("whole");
    uavsim_ok(
        &["sweep", s(&sweep), "--out", s(&whole)],
        &[("RAYON_NUM_THREADS", "2")],
    );
    let mut parts = Vec::new();
    for k in 0..2 {
        let part = dir.join(format!("parts/{k}"));
        let shard = format!("{k}/2");
        uavsim_ok(
            &["sweep", s(&sweep), "--shard", &shard, "--out", s(&part)],
            &[("RAYON_NUM_THREADS", "1")],
        );
        parts.push(part);
    }
    let merged = dir.join("merged");
    uavsim_ok(
        &["merge", s(&parts[1]), s(&parts[0]), "--out", s(&merged)],
        &[],
    );
    for f in [
        "results.csv",
        "manifest.json",
        "asr-by-rates.csv",
        "asr-by-rates.png",
    ] {
        assert_same_file(&whole.join(f), &merged.join(f));
    }
    let rows = csv_rows(&whole.join("results.csv"));
    let outcome = rows[0].iter().position(|c| c == "outcome").unwrap();
    let feedback: Vec<&Vec<String>> = rows[1..]
        .iter()
        .filter(|r| r[1] == "\"feedback\"")
        .collect();
    assert_eq!(feedback.len(), 2 * 3);
    assert!(feedback.iter().all(|r| r[outcome] == "ok"), "{feedback:?}");
    // One curve per rate model and scheme in the plot's CSV.
    let plotted = csv_rows(&whole.join("asr-by-rates.csv"));
    let series = plotted[0].iter().position(|c| c == "series").unwrap();
    let mut curves: Vec<String> = plotted[1..].iter().map(|r| r[series].clone()).collect();
    curves.sort();
    curves.dedup();
    assert!(
        curves.iter().any(|c| c.contains("\"feedback\"")),
        "{curves:?}"
    );
    assert!(curves.iter().any(|c| c.contains("\"fixed\"")), "{curves:?}");
}
