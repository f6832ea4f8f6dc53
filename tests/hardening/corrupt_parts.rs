//! `uavsim merge` on damaged part directories (truncated, of another format version, missing
//! files): exit code 2 and one message naming the file, the key and value, and the rule; no
//! merged output. (Parts of another sweep, overlapping, missing and unfinished shards and an
//! edited manifest are in tests/sweep/shards.rs.)

use crate::sweep::{read, s, scratch, small_sweep, uavsim, uavsim_ok, write};
use std::path::{Path, PathBuf};

/// Merge `parts` into `out`; require exit 2 and every `needles` in the message.
fn refused(parts: &[&Path], out: &Path, needles: &[&str]) {
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["--out", s(out)]);
    let r = uavsim(&args, &[]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{needles:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in: {err}");
    }
    assert_eq!(err.lines().count(), 1, "one message: {err}");
    assert!(!out.join("results.csv").exists());
}

/// Copy a part directory (its files) to `to`.
fn copy_part(from: &Path, to: &Path) -> PathBuf {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
    to.to_path_buf()
}

#[test]
fn merge_refuses_truncated_and_foreign_version_parts_naming_the_file() {
    let dir = scratch("corrupt-parts");
    let sweep = write(
        &dir,
        "s.toml",
        &small_sweep("corrupt", 5, "[0.1, 0.2, 0.3]"),
    );
    let part = |k: usize| {
        let out = dir.join(format!("p{k}"));
        uavsim_ok(
            &[
                "sweep",
                s(&sweep),
                "--shard",
                &format!("{k}/2"),
                "--out",
                s(&out),
            ],
            &[],
        );
        out
    };
    let (p0, p1) = (part(0), part(1));
    let out = dir.join("merged");
    // The intact parts merge.
    uavsim_ok(&["merge", s(&p0), s(&p1), "--out", s(&out)], &[]);
    std::fs::remove_dir_all(&out).unwrap();

    // A manifest cut in half.
    let bad = copy_part(&p1, &dir.join("truncated-manifest"));
    let m = read(&bad.join("manifest.json"));
    std::fs::write(bad.join("manifest.json"), &m[..m.len() / 2]).unwrap();
    let file = bad.join("manifest.json").display().to_string();
    refused(
        &[&p0, &bad],
        &out,
        &[&file, "(JSON)", "not valid JSON", "EOF"],
    );

    // A manifest of another format version.
    let bad = copy_part(&p1, &dir.join("version"));
    let text = String::from_utf8(read(&bad.join("manifest.json"))).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["format_version"] = 7.into();
    std::fs::write(bad.join("manifest.json"), v.to_string()).unwrap();
    let file = bad.join("manifest.json").display().to_string();
    refused(
        &[&p0, &bad],
        &out,
        &[
            &file,
            "format_version = 7",
            "reads sweep manifest version 1",
        ],
    );

    // Not a sweep manifest at all (a summary file put in its place).
    let bad = copy_part(&p1, &dir.join("format"));
    std::fs::write(
        bad.join("manifest.json"),
        r#"{"format": "uavsim-summary", "format_version": 1}"#,
    )
    .unwrap();
    refused(
        &[&p0, &bad],
        &out,
        &["format = uavsim-summary", "format \"uavsim-sweep"],
    );

    // results.csv cut in the middle of a row.
    let bad = copy_part(&p1, &dir.join("truncated-results"));
    let r = read(&bad.join("results.csv"));
    std::fs::write(bad.join("results.csv"), &r[..r.len() - 40]).unwrap();
    let file = bad.join("results.csv").display().to_string();
    refused(&[&p0, &bad], &out, &[&file, "row "]);

    // results.csv or the manifest missing: a directory that is not (or no longer) a part.
    let bad = copy_part(&p1, &dir.join("no-results"));
    std::fs::remove_file(bad.join("results.csv")).unwrap();
    let file = bad.join("results.csv").display().to_string();
    refused(
        &[&p0, &bad],
        &out,
        &[&file, "cannot read this results file"],
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let file = empty.join("manifest.json").display().to_string();
    refused(
        &[&p0, &empty],
        &out,
        &[&file, "cannot read this sweep manifest"],
    );
}
