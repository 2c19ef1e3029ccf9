//! A results directory written as a whole or not at all.
//!
//! Every output of a run is written into a staging directory beside the target
//! (`.<name>.staging-<pid>`), `run.json` last; on success the target is replaced in one step:
//! the previous directory is renamed aside (`.<name>.old-<pid>`), the staging directory renamed
//! into its place, and the previous contents removed. On an error the staging directory is
//! removed and the target is untouched; on SIGINT or SIGTERM too (a signal that arrives while the
//! target is being replaced waits for the replacement to finish). So after a run, the directory
//! holds exactly that run's files, or exactly the previous run's.
//!
//! A target that exists and is not a results directory (not empty, no `run.json`) is refused,
//! never replaced.
//!
//! Testing aid: with `TWOPHASE_FAILPOINT=write:N` the N-th file written by this process fails
//! (an injected I/O error), so tests can check that no failure leaves a mixed directory.

use super::contract::RUN_JSON;
use super::Staged;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, Once};

/// Why a results directory could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{}: cannot write: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not replaced: it is not a twophase results directory (it is not empty and has no run.json); choose another --out", path.display())]
    NotResults { path: PathBuf },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Staging (and set-aside) directories of this process, removed by the signal handler. Every
/// change to the file system under them happens with this lock held, so the handler (which
/// takes it and keeps it until the process exits) never races a write.
static ACTIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn active() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner())
}
static HANDLER: Once = Once::new();

/// On SIGINT/SIGTERM: remove every staging directory (waiting for a replacement in progress,
/// which holds the lock), then exit with 128 + the signal number.
fn install_signal_handler() {
    HANDLER.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            return; // without a handler a signal still leaves the target whole
        };
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let dirs = active();
                for d in dirs.iter() {
                    let _ = std::fs::remove_dir_all(d);
                }
                std::process::exit(128 + sig);
            }
        });
    });
}

/// Files written so far, for the failpoint.
static WRITES: AtomicUsize = AtomicUsize::new(0);

fn failpoint() -> std::io::Result<()> {
    let n = WRITES.fetch_add(1, Ordering::SeqCst) + 1;
    let fail_at = std::env::var("TWOPHASE_FAILPOINT")
        .ok()
        .and_then(|v| v.strip_prefix("write:")?.parse::<usize>().ok());
    if fail_at == Some(n) {
        return Err(std::io::Error::other(format!(
            "injected failure (TWOPHASE_FAILPOINT=write:{n})"
        )));
    }
    Ok(())
}

/// Writes one file (through the failpoint).
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    failpoint().map_err(io_error(path))?;
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(io_error(d))?;
    }
    let mut f = std::fs::File::create(path).map_err(io_error(path))?;
    f.write_all(bytes).map_err(io_error(path))?;
    f.sync_all().map_err(io_error(path))
}

/// A results directory being written.
pub struct Transaction {
    target: PathBuf,
    staging: PathBuf,
    done: bool,
}

/// `dir`'s sibling named `.<name>.<what>-<pid>`.
fn sibling(dir: &Path, what: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.with_file_name(format!(".{name}.{what}-{}", std::process::id()))
}

impl Transaction {
    /// Starts writing the results directory `target`.
    pub fn begin(target: &Path) -> Result<Transaction, WriteError> {
        // `out/.` or `out/..` have no file name to stage beside: use the canonical form.
        let target = if target.file_name().is_none() {
            std::path::absolute(target).map_err(io_error(target))?
        } else {
            target.to_path_buf()
        };
        if target.exists() {
            let meta = std::fs::metadata(&target).map_err(io_error(&target))?;
            let empty = meta.is_dir()
                && std::fs::read_dir(&target)
                    .map_err(io_error(&target))?
                    .next()
                    .is_none();
            if !meta.is_dir() || !(empty || target.join(RUN_JSON).is_file()) {
                return Err(WriteError::NotResults { path: target });
            }
        }
        install_signal_handler();
        let staging = sibling(&target, "staging");
        if let Some(parent) = staging.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(io_error(parent))?;
        }
        {
            let mut active = active();
            let _ = std::fs::remove_dir_all(&staging);
            active.push(staging.clone());
            std::fs::create_dir(&staging).map_err(io_error(&staging))?;
        }
        Ok(Transaction {
            target,
            staging,
            done: false,
        })
    }

    /// Runs `write` on the staging directory (figures are drawn there directly), with the
    /// signal handler held off until it returns.
    pub fn write_with<R>(&self, write: impl FnOnce(&Path) -> R) -> R {
        let _held = active();
        write(&self.staging)
    }

    /// The staging directory (write into it only through [`Transaction::write_with`]).
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// The directory that will hold the run.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// `path` under the staging directory, as it will be under the target.
    pub fn final_path(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(&self.staging) {
            Ok(rel) => self.target.join(rel),
            Err(_) => path.to_path_buf(),
        }
    }

    /// Writes every staged file (the `run.json` files last), then replaces the target.
    pub fn commit(mut self, staged: Staged) -> Result<(), WriteError> {
        let (markers, files): (Vec<_>, Vec<_>) = staged
            .files
            .into_iter()
            .partition(|(name, _)| Path::new(name).file_name() == Some(RUN_JSON.as_ref()));
        // the tables first, run.json (the commit marker) after them; the files of each group
        // in parallel so their flushes to disk overlap
        for group in [&files, &markers] {
            let _held = active();
            group
                .par_iter()
                .try_for_each(|(name, bytes)| write_file(&self.staging.join(name), bytes))
                .map_err(|e| match e {
                    // name the file as the user will look for it
                    WriteError::Io { path, source } => WriteError::Io {
                        path: self.final_path(&path),
                        source,
                    },
                    other => other,
                })?;
        }
        let mut active = active();
        let old = sibling(&self.target, "old");
        let had_target = self.target.exists();
        if had_target {
            let _ = std::fs::remove_dir_all(&old);
            active.push(old.clone());
            std::fs::rename(&self.target, &old).map_err(io_error(&self.target))?;
        }
        if let Err(source) = std::fs::rename(&self.staging, &self.target) {
            if had_target {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(WriteError::Io {
                path: self.target.clone(),
                source,
            });
        }
        self.done = true;
        active.retain(|d| d != &self.staging);
        if had_target {
            let _ = std::fs::remove_dir_all(&old);
            active.retain(|d| d != &old);
        }
        Ok(())
    }
}

impl Drop for Transaction {
    fn drop(&mut self) {
        if !self.done {
            let mut active = active();
            let _ = std::fs::remove_dir_all(&self.staging);
            active.retain(|d| d != &self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn staged(files: &[(&str, &str)]) -> Staged {
        let mut s = Staged::new();
        for (n, b) in files {
            s.add(n, b.as_bytes().to_vec());
        }
        s
    }

    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_run_replaces_the_previous_one_whole() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("out");
        let tx = Transaction::begin(&out).unwrap();
        tx.commit(staged(&[
            ("a.csv", "1"),
            ("yade/b.csv", "2"),
            ("run.json", "{}"),
        ]))
        .unwrap();
        assert_eq!(listing(&out), ["a.csv", "run.json", "yade"]);
        let tx = Transaction::begin(&out).unwrap();
        tx.commit(staged(&[("c.csv", "3"), ("run.json", "{}")]))
            .unwrap();
        assert_eq!(
            listing(&out),
            ["c.csv", "run.json"],
            "nothing of the old run"
        );
        assert_eq!(
            listing(d.path()),
            ["out"],
            "no staging or old directory left"
        );
    }

    #[test]
    fn a_failed_run_leaves_the_target_and_no_staging() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("out");
        Transaction::begin(&out)
            .unwrap()
            .commit(staged(&[("a.csv", "1"), ("run.json", "{}")]))
            .unwrap();
        {
            let tx = Transaction::begin(&out).unwrap();
            std::fs::write(tx.staging().join("partial.csv"), "x").unwrap();
            // dropped without commit: the error path
        }
        assert_eq!(listing(&out), ["a.csv", "run.json"]);
        assert_eq!(listing(d.path()), ["out"]);
    }

    #[test]
    fn directories_that_are_not_results_are_refused() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("thesis.tex"), "mine").unwrap();
        let e = Transaction::begin(d.path()).err().unwrap();
        assert!(matches!(e, WriteError::NotResults { .. }), "{e}");
        assert!(e.to_string().contains("not a twophase results directory"));
        let f = d.path().join("thesis.tex");
        assert!(Transaction::begin(&f).is_err(), "a file is not a directory");
        // an empty directory is fine
        let empty = d.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        Transaction::begin(&empty)
            .unwrap()
            .commit(staged(&[("run.json", "{}")]))
            .unwrap();
        assert_eq!(listing(&empty), ["run.json"]);
    }

    #[test]
    fn final_paths_name_the_target() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("out");
        let tx = Transaction::begin(&out).unwrap();
        let p = tx.staging().join("wrc.png");
        assert_eq!(tx.final_path(&p), out.join("wrc.png"));
    }
}
