//! Atomic writes: the encoded file goes to a synced temporary file in the destination folder,
//! which is then renamed over the destination, so a killed render never leaves a truncated
//! frame and a failed write leaves nothing behind.

use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::{ImageError, io_error};

/// Distinguishes the temporary files of concurrent writes within one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes the temporary file when dropped, unless it was renamed into place: on every error
/// path, and on a panic too.
struct TempFile {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Writes `bytes` to `path` through a synced temporary file in the same folder and a rename
/// (module docs). The folder must exist.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    let Some(file_name) = path.file_name() else {
        return Err(ImageError::Unsupported {
            path: path.to_path_buf(),
            message: "not a file path".to_owned(),
        });
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match fs::metadata(folder) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => {
            return Err(ImageError::Unsupported {
                path: path.to_path_buf(),
                message: format!("{} is not a folder", folder.display()),
            });
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(ImageError::MissingFolder {
                path: path.to_path_buf(),
                folder: folder.to_path_buf(),
            });
        }
        Err(e) => return Err(io_error(path, "cannot inspect the folder")(e)),
    }

    // A leftover from a killed process with the same id may hold a name: try the next one.
    let mut attempt = 0;
    let (mut file, temp) = loop {
        let mut name = OsString::from(".");
        name.push(file_name);
        name.push(format!(
            ".tmp-{}-{}",
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let temp_path = folder.join(name);
        match OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp_path)
        {
            Ok(file) => {
                let temp = TempFile {
                    path: temp_path,
                    armed: true,
                };
                break (file, temp);
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 16 => attempt += 1,
            Err(e) => {
                let what = format!("cannot create the temporary file {}", temp_path.display());
                return Err(io_error(path, what)(e));
            }
        }
    };
    let what = |verb: &str| format!("cannot {verb} the temporary file {}", temp.path.display());
    file.write_all(bytes)
        .map_err(io_error(path, what("write")))?;
    file.flush().map_err(io_error(path, what("flush")))?;
    file.sync_all().map_err(io_error(path, what("sync")))?;
    drop(file);
    fs::rename(&temp.path, path).map_err(io_error(
        path,
        format!("cannot rename {} into place", temp.path.display()),
    ))?;
    let mut temp = temp;
    temp.armed = false;
    // Make the rename itself durable. Best effort: the frame is complete either way.
    #[cfg(unix)]
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
    Ok(())
}
