use super::*;

/// A bad sweep file exits 2 with one message naming the file, the key, the value and the rule.
#[test]
fn bad_sweep_files_name_file_key_value_and_rule() {
    let dir = scratch("bad");
    let good = small_sweep("bad", 1, "[0.1, 0.2]");
    let cases: Vec<(String, &str, &str)> = vec![
        (
            good.replace("geometry.eve_radius\"", "geometry.eve_radius_x\""),
            "parameter[0].key",
            "must be a mission key",
        ),
        (
            good.replace("[0.1, 0.2]", "[0.1, \"wide\"]"),
            "parameter[0].values[1]",
            "must be a number",
        ),
        (
            good.replace("method = \"baseline\"", "method = \"fast\""),
            "method",
            "must be one of",
        ),
        (
            good.replace("runs = 20", "runs = -3"),
            "runs",
            "whole number",
        ),
        (
            good.replace("y = \"asr\"", "y = \"speed\""),
            "plot[0].y",
            "must be one of",
        ),
        (format!("colour = \"red\"\n{good}"), "colour", "unknown key"),
        (
            good.replace("name = \"bad\"", "name = \"../x\""),
            "name",
            "file-name-safe",
        ),
        (
            good.replace("time.slots=20", "time.slots=1"),
            "time.slots",
            "whole number from 2",
        ),
        (
            good.replace("[[parameter]]", "[[parameters]]"),
            "parameters",
            "unknown key",
        ),
        ("name = \"x\"\nvalues = [".into(), "(TOML syntax)", ""),
    ];
    for (i, (text, key, rule)) in cases.iter().enumerate() {
        let path = write(&dir, &format!("bad{i}.toml"), text);
        let r = uavsim(&["sweep", s(&path), "--out", s(&dir.join("out"))], &[]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "case {i}: {err}");
        assert!(err.contains(key) && err.contains(rule), "case {i}: {err}");
        assert!(err.contains(&format!("bad{i}.toml")), "case {i}: {err}");
        assert!(!dir.join("out").join("results.csv").exists());
    }
    let good_path = write(&dir, "good.toml", &good);
    let r = uavsim(&["sweep", s(&good_path), "--shard", "3/3"], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--shard"));
    let r = uavsim(&["sweep", s(&dir.join("missing.toml"))], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("missing.toml"));
}
