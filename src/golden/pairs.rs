//! Which golden goes with which actual image: single files, folders matched by file name, and
//! frame patterns (`frame_####.png`) matched by frame number.

use std::collections::{BTreeMap, BTreeSet};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::GoldenError;

/// A frame pattern: a path whose file name holds one run of `#`, the frame number zero-padded
/// to the run's width (wider numbers keep all their digits), as render's `--out` writes them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramePattern {
    folder: PathBuf,
    before: String,
    width: usize,
    after: String,
}

impl FramePattern {
    /// The pattern in `path`, or `None` when its file name has no `#`.
    ///
    /// # Errors
    ///
    /// [`GoldenError::Usage`] when the file name has two runs of `#`, is not UTF-8, or a `#`
    /// is in a folder of the path.
    pub fn parse(path: &Path) -> Result<Option<FramePattern>, GoldenError> {
        let bad = |why: &str| {
            GoldenError::Usage(format!("{}: not a frame pattern: {why}", path.display()))
        };
        let Some(name) = path.file_name() else {
            return Ok(None);
        };
        let Some(name) = name.to_str() else {
            return if name.to_string_lossy().contains('#') {
                Err(bad("the file name is not UTF-8"))
            } else {
                Ok(None)
            };
        };
        let Some(start) = name.find('#') else {
            if path.to_string_lossy().contains('#') {
                return Err(bad(
                    "the run of # must be in the file name, not in a folder",
                ));
            }
            return Ok(None);
        };
        let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
        if folder.to_string_lossy().contains('#') {
            return Err(bad(
                "the run of # must be in the file name, not in a folder",
            ));
        }
        let width = name[start..].chars().take_while(|&c| c == '#').count();
        let after = &name[start + width..];
        if after.contains('#') {
            return Err(bad("expected one run of # (e.g. frame_####.png)"));
        }
        Ok(Some(FramePattern {
            folder,
            before: name[..start].to_owned(),
            width,
            after: after.to_owned(),
        }))
    }

    /// The folder the frames are in (empty for the current folder).
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// The file name of frame `frame`.
    pub fn file_name(&self, frame: u64) -> String {
        format!(
            "{}{:0width$}{}",
            self.before,
            frame,
            self.after,
            width = self.width
        )
    }

    /// The path of frame `frame`.
    pub fn path(&self, frame: u64) -> PathBuf {
        self.folder.join(self.file_name(frame))
    }

    /// The frame number of a file name that matches the pattern: the digits where the `#` run
    /// is, exactly the run's width, or more without a leading zero.
    pub fn frame_of(&self, file_name: &str) -> Option<u64> {
        let digits = file_name
            .strip_prefix(&self.before)?
            .strip_suffix(&self.after)?;
        let fits =
            digits.len() == self.width || (digits.len() > self.width && !digits.starts_with('0'));
        if digits.is_empty() || !fits || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        digits.parse().ok()
    }

    /// The frames present in `folder` (the pattern's own, or another), by number: files (or
    /// links to files) whose names match. A folder that does not exist has none.
    ///
    /// # Errors
    ///
    /// [`GoldenError::Folder`] when the folder exists but cannot be listed.
    pub fn frames_in(&self, folder: &Path) -> Result<BTreeMap<u64, PathBuf>, GoldenError> {
        let mut frames = BTreeMap::new();
        for name in list_files(folder)? {
            if let Some(frame) = name.to_str().and_then(|n| self.frame_of(n)) {
                frames.insert(frame, folder.join(&name));
            }
        }
        Ok(frames)
    }
}

/// The names of the files (or links to files) in `folder`, sorted; none when it does not
/// exist.
fn list_files(folder: &Path) -> Result<BTreeSet<OsString>, GoldenError> {
    let listing = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    let entries = match std::fs::read_dir(listing) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeSet::new()),
        Err(source) => {
            return Err(GoldenError::Folder {
                path: folder.to_path_buf(),
                source,
            });
        }
    };
    let mut names = BTreeSet::new();
    for entry in entries {
        let entry = entry.map_err(|source| GoldenError::Folder {
            path: folder.to_path_buf(),
            source,
        })?;
        if std::fs::metadata(entry.path()).is_ok_and(|m| m.is_file()) {
            names.insert(entry.file_name());
        }
    }
    Ok(names)
}

/// The images of a folder that a folder comparison takes: `.png` and `.exr` files (any case),
/// not hidden (a name starting with `.`, like the atomic writer's temporary files).
fn images_in(folder: &Path) -> Result<BTreeSet<OsString>, GoldenError> {
    Ok(list_files(folder)?
        .into_iter()
        .filter(|name| {
            let path = Path::new(name);
            let image = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("exr"));
            image && !name.to_string_lossy().starts_with('.')
        })
        .collect())
}

/// One golden and the actual image it is compared with. Either may not exist: a missing
/// golden (to bless) or a missing actual image (not rendered) is a failure of its own, found
/// when the pair is loaded ([`GoldenError::NotFound`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pair {
    /// The name in reports: the file name (for a single pair, the golden's path).
    pub name: String,
    /// The frame number, in a pattern comparison.
    pub frame: Option<u64>,
    pub golden: PathBuf,
    pub actual: PathBuf,
}

/// The pairs of a comparison, in order (by name in a folder, by frame number for a pattern).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pairing {
    pub pairs: Vec<Pair>,
    /// Whether the arguments were folders or patterns (a set), rather than two files: a set's
    /// differences go to a folder.
    pub set: bool,
}

/// Pairs GOLDEN with ACTUAL (paths as given on the command line).
///
/// - GOLDEN a frame pattern (a `#` run in a file name that does not exist as such): every
///   frame of GOLDEN's folder that matches, with the same frame of ACTUAL, a pattern too, or
///   the file of the same name in ACTUAL, a folder; plus every frame of ACTUAL without a golden.
/// - GOLDEN a folder: every image of it (`.png`, `.exr`, not hidden), with the file of the same
///   name in ACTUAL, which must be a folder (or not exist); plus every image of ACTUAL without
///   a golden.
/// - GOLDEN a file, or nothing: one pair, with ACTUAL, or with the file of GOLDEN's name in
///   ACTUAL when that is a folder.
///
/// # Errors
///
/// [`GoldenError::Usage`] when the kinds do not go together (a folder against a file, a file
/// against a pattern, a bad pattern); [`GoldenError::Folder`] when a folder cannot be listed.
pub fn pair_up(golden: &Path, actual: &Path) -> Result<Pairing, GoldenError> {
    let pattern_of = |p: &Path| -> Result<Option<FramePattern>, GoldenError> {
        if p.exists() {
            Ok(None)
        } else {
            FramePattern::parse(p)
        }
    };
    let golden_pattern = pattern_of(golden)?;
    let actual_pattern = pattern_of(actual)?;

    if let Some(gp) = golden_pattern {
        let goldens = gp.frames_in(gp.folder())?;
        // Frame f of ACTUAL: the actual pattern's, or the golden's file name in ACTUAL.
        let actual_pattern = match actual_pattern {
            Some(ap) => ap,
            None if actual.is_dir() || !actual.exists() => FramePattern {
                folder: actual.to_path_buf(),
                ..gp.clone()
            },
            None => {
                return Err(GoldenError::Usage(format!(
                    "GOLDEN {} is a frame pattern, so ACTUAL must be a pattern or a folder, \
                     not the file {}",
                    golden.display(),
                    actual.display()
                )));
            }
        };
        let actuals = actual_pattern.frames_in(actual_pattern.folder())?;
        let frames: BTreeSet<u64> = goldens.keys().chain(actuals.keys()).copied().collect();
        let pairs = frames
            .into_iter()
            .map(|f| Pair {
                name: gp.file_name(f),
                frame: Some(f),
                golden: goldens.get(&f).cloned().unwrap_or_else(|| gp.path(f)),
                actual: actuals
                    .get(&f)
                    .cloned()
                    .unwrap_or_else(|| actual_pattern.path(f)),
            })
            .collect();
        return Ok(Pairing { pairs, set: true });
    }

    if golden.is_dir() {
        if actual_pattern.is_some() || (actual.exists() && !actual.is_dir()) {
            return Err(GoldenError::Usage(format!(
                "GOLDEN {} is a folder, so ACTUAL must be a folder, not {}",
                golden.display(),
                actual.display()
            )));
        }
        let mut names = images_in(golden)?;
        names.extend(images_in(actual)?);
        let pairs = names
            .into_iter()
            .map(|name| Pair {
                name: name.to_string_lossy().into_owned(),
                frame: None,
                golden: golden.join(&name),
                actual: actual.join(&name),
            })
            .collect();
        return Ok(Pairing { pairs, set: true });
    }

    if actual_pattern.is_some() {
        return Err(GoldenError::Usage(format!(
            "ACTUAL {} is a frame pattern, so GOLDEN must be one too, not {}",
            actual.display(),
            golden.display()
        )));
    }
    let actual = match golden.file_name() {
        Some(name) if golden.is_file() && actual.is_dir() => actual.join(name),
        _ => actual.to_path_buf(),
    };
    Ok(Pairing {
        pairs: vec![Pair {
            name: golden.display().to_string(),
            frame: None,
            golden: golden.to_path_buf(),
            actual,
        }],
        set: false,
    })
}
