//! Where every output goes, and how: the one writer of plan files, summaries, CSV files,
//! recordings, sweep files and figures, and of the text uavsim prints.
//!
//! A path given for an output is one of these (`Destination::of`):
//! - `-` or `/dev/stdout`: standard output, written through the process's own descriptor.
//!   Wherever a command writes one file (`check --json`, `plan -o`, `fly --json`, `fly --csv`)
//!   `-` may stand for it; the command's table and messages then go to stderr
//!   ([`claim_stdout`]), so that stdout holds the file alone.
//! - A FIFO, a character device (`/dev/full`, a terminal), a socket, or a path to an open
//!   descriptor (`/dev/stderr`, `/dev/fd/N` as `>(jq .)` gives, `/proc/self/fd/N`): opened
//!   for writing (appending, never truncating or creating) and written straight through. No
//!   temporary file and no rename: a reader of a FIFO receives the whole file, and the device
//!   node stays a device node.
//! - A regular file, or a path where nothing exists yet: replaced atomically
//!   (`crate::io::Temporary`): written to `.NAME.tmp-PID` beside it, synced, renamed over it,
//!   then the directory synced. A file under a final name is never half-written; an existing
//!   file keeps its permission bits.
//! - A symbolic link (or a chain of them, dangling or not): followed to its final target, and
//!   that target is replaced as above (its temporary beside it, so the rename stays within one
//!   file system); the link itself stays.
//! - A directory: refused.
//!
//! Any failure (no space, a read-only file system, no permission, a short write, which
//! `write_all` turns into an error) is an error that names the path; the `uavsim` binary exits
//! with code 1 (`error::exit_code::FAILURE`).
//!
//! Streamed outputs (the recordings, written by their sinks over many calls) use `Staged`: a
//! temporary file for every destination, then `Staged::commit` under the same policy, the
//! rename for files and a copy of the finished file for FIFOs and devices.
//!
//! Text on the terminal: [`out!`](crate::out), [`outln!`](crate::outln) and
//! [`errln!`](crate::errln) are uavsim's `print!`, `println!` and `eprintln!`. A closed pipe
//! (`EPIPE`, as `uavsim check | head -1` gives once `head` has its line) ends the process
//! quietly with [`BROKEN_PIPE_EXIT_CODE`] (141 = 128 + SIGPIPE, what a shell reports for a
//! process killed by SIGPIPE): no panic, no message, this process's temporary files removed.
//! 141 rather than 0 because uavsim's real work is often the files it writes after printing
//! (plan-and-fly prints its table before recording): when stdout closes the command stops
//! there, and a 0 would claim a run that did not finish. Any other failure to write stdout
//! (`uavsim check > /dev/full`) is an error naming standard output, exit 1.

use crate::error::Context;
use crate::error::{exit_code, InputError};
use crate::io::{exit_removing_temporaries, Temporary};
use std::fmt;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The exit code when standard output (or stderr) is a closed pipe: 128 + SIGPIPE (13).
pub const BROKEN_PIPE_EXIT_CODE: i32 = 141;

/// The path that means standard output wherever one file is written.
pub(crate) const STDOUT_PATH: &str = "-";

/// Symbolic links followed before giving up (Linux's own limit, `ELOOP`).
const MAX_SYMLINKS: usize = 40;

/// How an output path is written (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Destination {
    /// `-` or `/dev/stdout`: the process's standard output.
    Stdout,
    /// A FIFO, device, socket or open descriptor: opened and written straight through.
    Stream(PathBuf),
    /// A regular file or a new path (a symlink's final target): replaced atomically.
    Replace(PathBuf),
}

impl Destination {
    /// How `path` is written: follows symbolic links to their final target.
    pub fn of(path: &Path) -> io::Result<Destination> {
        let mut p = path.to_path_buf();
        for _ in 0..MAX_SYMLINKS {
            if p == Path::new(STDOUT_PATH) || p == Path::new("/dev/stdout") {
                return Ok(Destination::Stdout);
            }
            if names_a_descriptor(&p) {
                return Ok(Destination::Stream(p));
            }
            let meta = match fs::symlink_metadata(&p) {
                Err(e) if e.kind() == io::ErrorKind::NotFound => {
                    return Ok(Destination::Replace(p))
                }
                r => r?,
            };
            let kind = meta.file_type();
            if kind.is_symlink() {
                let target = fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) => dir.join(target),
                    None => target,
                };
            } else if kind.is_dir() {
                return Err(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "is a directory (give a file name)",
                ));
            } else if kind.is_file() {
                return Ok(Destination::Replace(p));
            } else {
                return Ok(Destination::Stream(p));
            }
        }
        Err(io::Error::other(format!(
            "more than {MAX_SYMLINKS} symbolic links to follow"
        )))
    }
}

/// `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`, `/proc/PID/fd/N`: links to open descriptors
/// whose targets (`pipe:[N]`) are no paths, so they are opened, never followed by name.
fn names_a_descriptor(p: &Path) -> bool {
    if p == Path::new("/dev/stderr") || p.starts_with("/dev/fd") {
        return true;
    }
    let mut parts = p.components().skip(1).map(|c| c.as_os_str());
    parts.next() == Some("proc".as_ref())
        && parts.next().is_some()
        && parts.next() == Some("fd".as_ref())
}

/// Whether `path` stands for standard output (`-` or `/dev/stdout`).
pub(crate) fn is_stdout(path: &Path) -> bool {
    path == Path::new(STDOUT_PATH) || path == Path::new("/dev/stdout")
}

/// How a path is named in messages: `standard output` for `-`.
pub fn shown(path: &Path) -> String {
    if path == Path::new(STDOUT_PATH) {
        "standard output".into()
    } else {
        path.display().to_string()
    }
}

/// Set once an output goes to standard output: the printed text moves to stderr.
static STDOUT_HOLDS_AN_OUTPUT: AtomicBool = AtomicBool::new(false);

/// Reserve standard output for the output of the option that names it (`-` or
/// `/dev/stdout`), so that [`out!`](crate::out) prints on stderr from now on. `outputs` are
/// the command's single-file outputs with their option names; two of them on stdout are
/// refused (their bytes would mix).
pub fn claim_stdout(outputs: &[(&str, Option<&Path>)]) -> Result<(), InputError> {
    let mut on_stdout = outputs
        .iter()
        .filter_map(|(flag, p)| p.filter(|p| is_stdout(p)).map(|p| (*flag, p)));
    if on_stdout.next().is_some() {
        if let Some((flag, p)) = on_stdout.next() {
            return Err(InputError::new(
                "command line",
                flag,
                p.display().to_string(),
                "standard output takes one output only: give this one a file name",
            ));
        }
        STDOUT_HOLDS_AN_OUTPUT.store(true, Ordering::SeqCst);
    }
    Ok(())
}

/// Write `bytes` to `path` under the policy of the module docs; the error names the path.
pub fn write(path: &Path, bytes: &[u8]) -> crate::error::Result<()> {
    write_to(path, bytes).with_context(|| format!("writing {}", shown(path)))
}

/// Write `value` as pretty-printed JSON with a final newline, like [`write`](fn@write).
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> crate::error::Result<()> {
    let text = serde_json::to_string_pretty(value)? + "\n";
    write(path, text.as_bytes())
}

fn write_to(path: &Path, bytes: &[u8]) -> io::Result<()> {
    match Destination::of(path)? {
        Destination::Stdout => end_on_broken_pipe(write_flushed(io::stdout().lock(), bytes)),
        Destination::Stream(p) => write_flushed(open_stream(&p)?, bytes),
        Destination::Replace(file) => replace(&file, bytes),
    }
}

fn write_flushed(mut w: impl Write, bytes: &[u8]) -> io::Result<()> {
    w.write_all(bytes)?;
    w.flush()
}

/// Open a FIFO, device or descriptor for writing: never created, never truncated. Opening a
/// FIFO waits for its reader.
fn open_stream(p: &Path) -> io::Result<fs::File> {
    fs::OpenOptions::new().append(true).open(p)
}

/// Replace the regular file (or new path) `file`: temporary, sync, rename, sync the directory.
fn replace(file: &Path, bytes: &[u8]) -> io::Result<()> {
    let (tmp, mut f) = Temporary::create(file)?;
    f.write_all(bytes)?;
    keep_permissions(file, &f)?;
    f.sync_all()?;
    drop(f);
    tmp.persist(file)
}

/// Give the new file `f` the permission bits of the file it replaces, if there is one.
fn keep_permissions(replaced: &Path, f: &fs::File) -> io::Result<()> {
    match fs::metadata(replaced) {
        Ok(meta) => f.set_permissions(meta.permissions()),
        Err(_) => Ok(()),
    }
}

/// An output written by name over many calls (a recording's sink): the sink writes
/// [`Staged::path`], a temporary file; [`Staged::commit`] then puts the finished file in place
/// under the module's policy. Dropping it uncommitted removes the temporary file.
#[derive(Debug)]
pub(crate) struct Staged {
    named: PathBuf,
    destination: Destination,
    tmp: Temporary,
}

impl Staged {
    /// Create the (empty) temporary file for the output `path`. Standard output is refused: a
    /// streamed output is one of several files written as a set.
    pub(crate) fn create(path: &Path) -> crate::error::Result<Staged> {
        let destination =
            Destination::of(path).with_context(|| format!("writing {}", shown(path)))?;
        let beside = match &destination {
            Destination::Stdout => crate::bail!(
                "writing {}: a recording cannot go to standard output",
                shown(path)
            ),
            Destination::Stream(_) => path.to_path_buf(),
            Destination::Replace(file) => file.clone(),
        };
        let (tmp, _) = Temporary::create(&beside)
            .with_context(|| format!("creating a temporary file for {}", path.display()))?;
        Ok(Staged {
            named: path.to_path_buf(),
            destination,
            tmp,
        })
    }

    /// The temporary file to write.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// The regular file that [`Staged::commit`] replaces, if any (a FIFO or a device has none):
    /// what to remove to take a committed set back.
    pub fn replaces(&self) -> Option<&Path> {
        match &self.destination {
            Destination::Replace(file) => Some(file),
            _ => None,
        }
    }

    /// Put the finished temporary file in place: renamed over a regular file (the directory
    /// synced), or copied whole into a FIFO or device (a FIFO's reader receives the whole
    /// file once every file of the set is finished).
    pub fn commit(self) -> crate::error::Result<()> {
        let done = match &self.destination {
            Destination::Replace(file) => self.tmp.persist(file),
            Destination::Stream(p) => fs::File::open(self.tmp.path()).and_then(|mut from| {
                let mut to = open_stream(p)?;
                io::copy(&mut from, &mut to)?;
                to.flush()
            }),
            Destination::Stdout => unreachable!("refused by Staged::create"),
        };
        done.with_context(|| format!("writing {}", self.named.display()))
    }
}

/// Write formatted text on stdout, or on stderr once stdout holds an output
/// ([`claim_stdout`]); the implementation of [`out!`](crate::out).
pub fn print(args: fmt::Arguments) {
    if STDOUT_HOLDS_AN_OUTPUT.load(Ordering::SeqCst) {
        eprint(args);
    } else {
        end_on_error(print_flushed(io::stdout().lock(), args), "standard output");
    }
}

/// Write formatted text on stderr; the implementation of [`errln!`](crate::errln).
pub fn eprint(args: fmt::Arguments) {
    end_on_error(print_flushed(io::stderr().lock(), args), "standard error");
}

fn print_flushed(mut w: impl Write, args: fmt::Arguments) -> io::Result<()> {
    w.write_fmt(args)?;
    w.flush()
}

/// A closed pipe ends the process quietly (see the module docs); other results pass.
fn end_on_broken_pipe(r: io::Result<()>) -> io::Result<()> {
    match r {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
            exit_removing_temporaries(BROKEN_PIPE_EXIT_CODE, None)
        }
        r => r,
    }
}

/// A printed line that cannot be written ends the process: quietly on a closed pipe, else
/// with an error naming `what` (exit 1).
fn end_on_error(r: io::Result<()>, what: &str) {
    if let Err(e) = end_on_broken_pipe(r) {
        let note = format!("error: writing {what}: {e}");
        exit_removing_temporaries(exit_code::FAILURE, Some(&note));
    }
}

/// uavsim's `print!`: [`output::print`](crate::output::print) (a closed pipe ends the process
/// quietly; stderr once stdout holds an output).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::print(format_args!($($arg)*))
    };
}

/// uavsim's `println!`: [`out!`](crate::out) with a newline.
#[macro_export]
macro_rules! outln {
    () => {
        $crate::output::print(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::print(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// uavsim's `eprintln!`: [`output::eprint`](crate::output::eprint) with a newline (a closed
/// pipe ends the process quietly).
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::output::eprint(format_args!("{}\n", format_args!($($arg)*)))
    };
}
