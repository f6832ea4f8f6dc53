//! `uavsim fly` on corrupt or infeasible plan files: a clear error and exit code 2, never a
//! panic or a silent flight.

use std::path::Path;
use std::process::Command;

fn uavsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uavsim"))
}

/// `uavsim fly PATH`: its exit code and stderr. A refusal must name the file.
fn fly(path: &Path) -> (Option<i32>, String) {
    let out = uavsim()
        .arg("fly")
        .arg(path)
        .args(["--runs", "5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() {
        assert!(err.contains(&path.display().to_string()), "{err}");
    }
    (out.status.code(), err)
}

#[test]
fn fly_refuses_corrupt_and_infeasible_plans() {
    let dir = std::env::temp_dir().join(format!("uavsim-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.plan.json");
    let out = uavsim()
        .args([
            "plan",
            "--method",
            "baseline",
            "--set",
            "time.slots=20",
            "--set",
            "time.duration_s=2.0",
            "--set",
            "geometry.max_speed=40.0",
            "-o",
        ])
        .arg(&good)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&good).unwrap();
    assert_eq!(fly(&good).0, Some(0));

    // Truncated JSON.
    let p = dir.join("truncated.json");
    std::fs::write(&p, &text[..text.len() / 2]).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not valid JSON"), "{err}");

    // An empty file.
    let p = dir.join("empty.json");
    std::fs::write(&p, "").unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("(JSON)") && err.contains("EOF"), "{err}");

    // Another format version.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["format_version"] = 99.into();
    let p = dir.join("version.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("format_version = 99") && err.contains("reads plan file version 1"),
        "{err}"
    );

    // Another kind of file (a summary given for a plan).
    let p = dir.join("summary.json");
    std::fs::write(&p, r#"{"format": "uavsim-summary", "format_version": 1}"#).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("format = uavsim-summary") && err.contains("has format \"uavsim-plan\""),
        "{err}"
    );

    // A value of the wrong type, and an unknown status: the path of the field is named.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["schemes"][1]["history"][0]["seconds"] = "soon".into();
    let p = dir.join("type.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("schemes[1].history[0].seconds = \"soon\"") && err.contains("invalid type"),
        "{err}"
    );
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["schemes"][2]["status"] = "great".into();
    let p = dir.join("status.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("schemes[2].status = \"great\"") && err.contains("unknown variant `great`"),
        "{err}"
    );

    // A mission inside the plan that breaks a rule.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["mission"]["geometry"]["altitude"] = (-1.0).into();
    let p = dir.join("mission.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("geometry.altitude = -1") && err.contains("must be > 0"),
        "{err}"
    );

    // Per-slot arrays of the wrong length: a design's arrays of unequal lengths (refused as
    // the design is read), a plan's other per-slot array against the mission's N.
    for (key, rule) in [
        ("zeta", "p_s_mw 20, p_j_mw 20, zeta 19, q_s 20, q_j 20"),
        ("isr_bps_hz", "time.slots = 20 entries"),
    ] {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["schemes"][0][key].as_array_mut().unwrap().pop();
        let p = dir.join(format!("short-{key}.json"));
        std::fs::write(&p, v.to_string()).unwrap();
        let (code, err) = fly(&p);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("schemes[0]") && err.contains(rule), "{err}");
    }

    // A design that breaks C2 (peak power), although its stored audit says it is fine: the
    // audit is recomputed, and the plan is refused with the scheme, constraint and slot.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["schemes"][1]["p_s_mw"][3] = 5.0.into();
    let p = dir.join("infeasible.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let (code, err) = fly(&p);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("schemes[1] (GJT)") && err.contains("C2 violated by 3.000e0 at slot 4"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
