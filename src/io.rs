//! Temporary files that keep a truncated file from ever standing under its final name: an
//! output is written to `.NAME.tmp-PID` in the final file's directory, synced, renamed over
//! the final name, and the directory is synced so that the rename itself survives a power cut
//! (`Temporary`). Which outputs take this path, and how the others (standard output, FIFOs,
//! devices) are written, is the `output` module's policy.
//!
//! Temporary files of an interrupted process: this process's are registered while they exist
//! (`Temporary`), and [`remove_temporaries_on_interrupt`] (installed by the `uavsim` binary)
//! removes them on SIGINT, SIGTERM or SIGHUP before exiting with `INTERRUPTED_EXIT_CODE`.
//! SIGKILL cannot be caught: the temporaries of a killed process stay until the next write to
//! the same final name, which removes those of processes no longer alive
//! ([`remove_stale_temporaries`], Linux's `/proc`; elsewhere they stay, hidden and unread).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporary name used while `path` is being written.
pub(crate) fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// The exit code of a process interrupted by SIGINT, SIGTERM or SIGHUP (128 + SIGINT).
pub(crate) const INTERRUPTED_EXIT_CODE: i32 = 130;

/// This process's temporary files that exist now. Created and removed under the lock, so the
/// interrupt handler (which keeps the lock until the process exits) sees every one.
static IN_PROGRESS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn in_progress() -> MutexGuard<'static, Vec<PathBuf>> {
    IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner())
}

/// A temporary file beside a final path, registered for removal on interruption. Dropping it
/// removes the file unless [`Temporary::persist`] renamed it into place.
#[derive(Debug)]
pub(crate) struct Temporary {
    path: PathBuf,
}

impl Temporary {
    /// Create the (empty) temporary file for `final_path`, creating its directory, and register
    /// it. Stale temporaries of `final_path` left by dead processes are removed first.
    pub(crate) fn create(final_path: &Path) -> std::io::Result<(Temporary, fs::File)> {
        if let Some(dir) = final_path.parent().filter(|d| !d.as_os_str().is_empty()) {
            fs::create_dir_all(dir)?;
        }
        remove_stale_temporaries(final_path);
        let path = temporary_path(final_path);
        let mut list = in_progress();
        let file = fs::File::create(&path)?;
        list.push(path.clone());
        Ok((Temporary { path }, file))
    }

    /// The temporary file's path (to write it by name).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rename the finished (synced) file to `final_path`, then sync the directory so that the
    /// rename is on disk too.
    pub(crate) fn persist(self, final_path: &Path) -> std::io::Result<()> {
        fs::rename(&self.path, final_path)?;
        sync_parent_dir(final_path)
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        let mut list = in_progress();
        // After a successful persist the file is gone already and this fails harmlessly.
        let _ = fs::remove_file(&self.path);
        list.retain(|p| p != &self.path);
    }
}

/// Sync the directory holding `path` (after a rename into it). A file system that cannot sync
/// a directory (`EINVAL`) is taken as having nothing to sync; any other error is returned.
pub(crate) fn sync_parent_dir(path: &Path) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match fs::File::open(dir).and_then(|d| d.sync_all()) {
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => Ok(()),
        r => r,
    }
}

/// Remove this process's temporary files, write `note` (if any) on stderr and exit with
/// `code`. The lock on the list is kept until the exit, so no new temporary file can appear
/// after the removal. Used on interruption and when standard output is closed
/// (the `output` module).
pub(crate) fn exit_removing_temporaries(code: i32, note: Option<&str>) -> ! {
    let list = in_progress();
    for p in list.iter() {
        let _ = fs::remove_file(p);
    }
    if let Some(note) = note {
        let _ = writeln!(std::io::stderr(), "{note}");
    }
    std::process::exit(code);
}

/// Install the handler of SIGINT, SIGTERM and SIGHUP: remove this process's temporary files
/// and exit with `INTERRUPTED_EXIT_CODE`. Files already under their final names are whole
/// (they were renamed complete); nothing else is cleaned up (a sweep's journal is kept for
/// `--resume`). Call once, early in `main`.
pub fn remove_temporaries_on_interrupt() -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(|| {
        exit_removing_temporaries(
            INTERRUPTED_EXIT_CODE,
            Some("interrupted: temporary files removed, no output left half-written"),
        )
    })
}

/// Remove the temporary files `.NAME.tmp-PID` of `final_path` left by processes that are no
/// longer alive (killed with SIGKILL, say), and return their paths. Needs `/proc` to tell a
/// live process from a dead one; without it (not Linux) nothing is removed. The temporaries of
/// live processes, this one included, are left alone.
pub fn remove_stale_temporaries(final_path: &Path) -> Vec<PathBuf> {
    let (Some(dir), Some(name)) = (final_path.parent(), final_path.file_name()) else {
        return Vec::new();
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let proc_fs = Path::new("/proc");
    if !proc_fs.join("self").exists() {
        return Vec::new();
    }
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) = file_name
            .to_str()
            .and_then(|n| n.strip_prefix(&prefix))
            .filter(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
        else {
            continue;
        };
        if pid == std::process::id().to_string() || proc_fs.join(pid).exists() {
            continue;
        }
        let path = entry.path();
        if fs::remove_file(&path).is_ok() {
            removed.push(path);
        }
    }
    removed.sort();
    removed
}

/// Read a JSON file that names its format and version (`"format"`, `"format_version"`), as
/// the plan file and the sweep manifest do; refuse another format or version. `what` names the
/// kind of file in messages ("plan file", "sweep manifest").
pub(crate) fn read_versioned_json(
    path: &Path,
    what: &str,
    format: &str,
    version: u32,
) -> Result<serde_json::Value, crate::error::InputError> {
    use crate::error::InputError;
    let origin = path.display().to_string();
    let text = fs::read_to_string(path).map_err(|e| InputError::unreadable(path, what, &e))?;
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
