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
