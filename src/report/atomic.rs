//! Atomic file output: temp file in the destination directory, then rename. A set of files is
//! staged completely before any is renamed, so a failure leaves none of the new outputs.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::ReportError;

/// Temporary files staged and not yet renamed into place, so that an exit that skips
/// destructors (a second Ctrl-C) can still remove them.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn register(p: &Path) {
    if let Ok(mut v) = STAGED.lock() {
        v.push(p.to_path_buf());
    }
}

fn unregister(p: &Path) {
    if let Ok(mut v) = STAGED.lock() {
        v.retain(|q| q != p);
    }
}

/// Remove every staged temporary file (for an exit that skips destructors).
pub fn remove_staged() {
    if let Ok(mut v) = STAGED.lock() {
        for p in v.drain(..) {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// A staged file: removed (and unregistered) when dropped unless renamed into place.
struct Staged {
    tmp: Option<tempfile::NamedTempFile>,
    path: PathBuf,
}

impl Drop for Staged {
    fn drop(&mut self) {
        unregister(&self.path);
    }
}

/// Where an output really goes: a symbolic link is followed to its target (the link stays a
/// link), and a target that is not a regular file — a device such as /dev/null, a FIFO — is
/// written in place (`true`), never replaced by a renamed file.
fn target(path: &Path) -> (PathBuf, bool) {
    let real = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).unwrap_or_else(|_| {
            // A link to a file not yet there: write where it points.
            match std::fs::read_link(path) {
                Ok(t) if t.is_absolute() => t,
                Ok(t) => path.parent().unwrap_or(Path::new(".")).join(t),
                Err(_) => path.to_path_buf(),
            }
        }),
        _ => path.to_path_buf(),
    };
    let special = std::fs::metadata(&real)
        .map(|m| !m.is_file() && !m.is_dir())
        .unwrap_or(false);
    (real, special)
}

/// Write `bytes` straight into a special file (a device, a FIFO).
fn write_in_place(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// `bytes` in a temp file in `path`'s directory, ready to be renamed onto `path`.
fn stage(path: &Path, bytes: &[u8]) -> std::io::Result<Staged> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("the directory {} does not exist", dir.display()),
        ));
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".launchopt-")
        .tempfile_in(dir)?;
    let mut staged = Staged {
        tmp: None,
        path: tmp.path().to_path_buf(),
    };
    register(&staged.path);
    tmp.write_all(bytes)?;
    tmp.flush()?;
    // Temp files are created private (0600); outputs are ordinary files (0644).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    staged.tmp = Some(tmp);
    Ok(staged)
}

impl Staged {
    fn persist(mut self, path: &Path) -> std::io::Result<()> {
        match self.tmp.take() {
            Some(t) => t.persist(path).map(|_| ()).map_err(|e| e.error),
            None => Err(std::io::Error::other("nothing staged")),
        }
    }
}

/// Write `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let (path, special) = target(path);
    if special {
        return write_in_place(&path, bytes);
    }
    stage(&path, bytes)?.persist(&path)
}

/// Write several files as one set: all are staged before any is renamed; a file already at a
/// target is moved aside first, and if any rename fails every target is put back as it was
/// (the new files removed, the old ones restored), so a failure leaves neither a partial nor a
/// mixed set. The error names the file that failed.
pub fn write_set(files: &[(PathBuf, Vec<u8>)]) -> Result<(), ReportError> {
    // Links followed; special files (devices, FIFOs) written in place, first (they cannot be
    // rolled back, and a failure there leaves the regular outputs untouched).
    let targets: Vec<(PathBuf, bool)> = files.iter().map(|(p, _)| target(p)).collect();
    for ((path, special), (_, bytes)) in targets.iter().zip(files) {
        if *special {
            write_in_place(path, bytes).map_err(|e| ReportError::io(path, e))?;
        }
    }
    let mut staged = Vec::with_capacity(files.len());
    for ((path, special), (_, bytes)) in targets.iter().zip(files) {
        if *special {
            continue;
        }
        let tmp = stage(path, bytes).map_err(|e| ReportError::io(path, e))?;
        staged.push((path, tmp));
    }
    // (target, the previous file moved aside, if there was one)
    let mut done: Vec<(&PathBuf, Option<tempfile::TempPath>)> = Vec::new();
    let rollback = |done: Vec<(&PathBuf, Option<tempfile::TempPath>)>| {
        for (target, old) in done.into_iter().rev() {
            match old {
                Some(old) => {
                    let _ = old.persist(target);
                }
                None => {
                    let _ = std::fs::remove_file(target);
                }
            }
        }
    };
    for (path, tmp) in staged {
        let aside = if path.is_file() {
            match move_aside(path) {
                Ok(a) => Some(a),
                Err(e) => {
                    rollback(done);
                    return Err(ReportError::io(path, e));
                }
            }
        } else {
            None
        };
        if let Err(e) = tmp.persist(path) {
            if let Some(a) = aside {
                let _ = a.persist(path);
            }
            rollback(done);
            return Err(ReportError::io(path, e));
        }
        done.push((path, aside));
    }
    // Success: the previous files go (dropping a TempPath removes it).
    drop(done);
    Ok(())
}

/// Create `dir` and its missing ancestors; returns the directories created, outermost first,
/// for [`remove_created`] to take away if the write that needed them fails.
pub fn create_dirs(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut missing = Vec::new();
    let mut d = Some(dir);
    while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
        missing.push(p.to_path_buf());
        d = p.parent();
    }
    missing.reverse();
    std::fs::create_dir_all(dir)?;
    Ok(missing)
}

/// Remove the directories [`create_dirs`] made, innermost first, when they are still empty (a
/// failed output set leaves no empty directory behind).
pub fn remove_created(created: &[PathBuf]) {
    for d in created.iter().rev() {
        let _ = std::fs::remove_dir(d);
    }
}

/// Move the file at `path` to a temporary name in its directory (removed when dropped).
fn move_aside(path: &Path) -> std::io::Result<tempfile::TempPath> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let aside = tempfile::Builder::new()
        .prefix(".launchopt-old-")
        .tempfile_in(dir)?
        .into_temp_path();
    std::fs::rename(path, &aside)?;
    Ok(aside)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failing_member_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("a.json");
        let bad = dir.path().join("no_such_dir").join("b.csv");
        let err = write_set(&[(good.clone(), b"{}".to_vec()), (bad, b"x".to_vec())]).unwrap_err();
        assert!(err.to_string().contains("b.csv"), "{err}");
        assert!(!good.exists());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "no temp files left"
        );
        write_set(&[(good.clone(), b"{}".to_vec())]).unwrap();
        assert_eq!(std::fs::read(&good).unwrap(), b"{}");
    }

    /// A rename that fails after others succeeded (a target that is a directory) puts every
    /// earlier target back as it was: old contents restored, new files removed, no temp left.
    #[test]
    fn a_failing_rename_restores_the_previous_set() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b, c) = (
            dir.path().join("a.json"),
            dir.path().join("b.md"),
            dir.path().join("c.svg"),
        );
        std::fs::write(&a, b"old a").unwrap();
        std::fs::create_dir(&c).unwrap();
        let err = write_set(&[
            (a.clone(), b"new a".to_vec()),
            (b.clone(), b"new b".to_vec()),
            (c.clone(), b"new c".to_vec()),
        ])
        .unwrap_err();
        assert!(err.to_string().contains("c.svg"), "{err}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert!(!b.exists());
        assert!(c.is_dir());
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }
}
