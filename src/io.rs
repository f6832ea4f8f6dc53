//! File output that never leaves a truncated file under its final name: write to a temporary
//! file in the same directory, flush and sync it, then rename it over the target.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary name used while `path` is being written.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Write `bytes` to `path` atomically (temporary file, sync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir)?;
    }
    let tmp = temporary_path(path);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Read a JSON file that names its format and version (`"format"`, `"format_version"`), as
/// the plan file and the sweep manifest do; refuse another format or version. `what` names the
/// kind of file in messages ("plan file", "sweep manifest").
pub fn read_versioned_json(
    path: &Path,
    what: &str,
    format: &str,
    version: u32,
) -> Result<serde_json::Value, crate::error::InputError> {
    use crate::error::InputError;
    let origin = path.display().to_string();
    let text = fs::read_to_string(path).map_err(|e| {
        InputError::new(
            &origin,
            "(file)",
            "(unreadable)",
            format!("cannot read the {what}: {e}"),
        )
    })?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        InputError::new(&origin, "(JSON)", "(text)", format!("not valid JSON: {e}"))
    })?;
    let found = value
        .get("format")
        .and_then(|v| v.as_str())
        .unwrap_or("(missing)");
    if found != format {
        return Err(InputError::new(
            &origin,
            "format",
            found,
            format!("a {what} has format \"{format}\""),
        ));
    }
    let found = value.get("format_version").and_then(|v| v.as_u64());
    if found != Some(version as u64) {
        return Err(InputError::new(
            &origin,
            "format_version",
            found.map_or("(missing)".into(), |v| v.to_string()),
            format!("this uavsim reads {what} version {version}"),
        ));
    }
    Ok(value)
}
