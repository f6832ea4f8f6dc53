use super::*;

#[test]
fn an_infeasible_point_becomes_an_error_row_and_the_sweep_completes() {
    let dir = scratch("failing");
    // zone_radius = 60 is beyond the EH bound of the paper mission: that point is infeasible.
    let text = r#"name = "failing"
method = "baseline"
set = ["time.slots=20"]
runs = 10
[[parameter]]
key = "geometry.zone_radius"
values = [3.75, 60.0, 3.7]
"#;
    let sweep = write(&dir, "s.toml", text);
    let out = dir.join("out");
    let r = uavsim_ok(&["sweep", s(&sweep), "--out", s(&out)], &[]);
    assert!(String::from_utf8_lossy(&r.stdout).contains("9 rows, 3 failed"));
    let rows = csv_rows(&out.join("results.csv"));
    let h = &rows[0];
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    assert_eq!(rows.len(), 1 + 9);
    for row in &rows[1..] {
        let point: usize = row[0].parse().unwrap();
        if point == 1 {
            assert_eq!(row[col("outcome")], "error");
            assert!(row[col("planned_asr_bps_hz")].is_empty());
            let e = &row[col("error")];
            assert!(
                e.contains("geometry.zone_radius") && e.contains("energy harvesting"),
                "{e}"
            );
        } else {
            assert_eq!(row[col("outcome")], "ok", "{row:?}");
            assert!(row[col("error")].is_empty());
            let asr: f64 = row[col("planned_asr_bps_hz")].parse().unwrap();
            assert!(asr > 0.0);
            assert_eq!(row[col("planner_status")], "not-optimised");
        }
    }
    // The manifest records the point's error and no mission hash for it.
    let m: serde_json::Value = serde_json::from_slice(&read(&out.join("manifest.json"))).unwrap();
    assert!(m["points"][1]["mission_hash"].is_null());
    assert!(m["points"][1]["error"]
        .as_str()
        .unwrap()
        .contains("zone_radius"));
    assert_eq!(m["points"][0]["mission_hash"].as_str().unwrap().len(), 64);
}

/// Error rows (and so results.csv, the manifest and the sweep hash) do not depend on where the
/// sweep file and its base mission lie or how the sweep is invoked.
#[test]
fn error_messages_do_not_depend_on_paths() {
    let dir = scratch("paths");
    let text = r#"name = "paths"
mission = "base.toml"
method = "baseline"
set = ["time.slots=20", "source.peak_power_mw=1.0"]
runs = 5
[[parameter]]
key = "source.average_power_mw"
values = [0.5, 2.0]
"#;
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/paper.toml"))
            .unwrap();
    let mut outs = Vec::new();
    for (k, sub) in ["a", "deeper/b"].iter().enumerate() {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).unwrap();
        write(&d, "base.toml", &base);
        write(&d, "s.toml", text);
        let out = dir.join(format!("out{k}"));
        // Once by absolute path, once relative to the working directory.
        let mut c = std::process::Command::new(BIN);
        if k == 0 {
            c.args(["sweep", s(&d.join("s.toml")), "--out", s(&out)]);
        } else {
            c.current_dir(&d)
                .args(["sweep", "s.toml", "--out", s(&out)]);
        }
        let r = c.output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        outs.push(out);
    }
    let rows = csv_rows(&outs[0].join("results.csv"));
    let err = rows[0].iter().position(|c| c == "error").unwrap();
    // Point 1: average 2.0 above the peak 1.0 set by the sweep.
    assert!(
        rows[4][err].contains("source.peak_power_mw"),
        "{:?}",
        rows[4]
    );
    assert!(rows[4][err].contains("set[1]"), "{:?}", rows[4]);
    for f in ["results.csv", "manifest.json"] {
        assert_same_file(&outs[0].join(f), &outs[1].join(f));
    }
}
