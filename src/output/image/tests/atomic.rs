//! Tests of atomic writes: missing and read-only folders, replacement only on success, leftover
//! temporary files, concurrent writes and paths without a folder.

use super::*;

#[test]
fn missing_folder_is_an_error_and_not_created() {
    let dir = TestDir::new("missing");
    let path = dir.join("out").join("frame_0001.png");
    let film = test_film(4, 4);
    let error = write_png(&film, &path, &PngOptions::default()).unwrap_err();
    assert!(
        matches!(&error, ImageError::MissingFolder { folder, .. } if folder == &dir.join("out")),
        "{error}"
    );
    let message = error.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    assert!(message.contains("does not exist"), "{message}");
    let error = write_exr(&film, &path, &ExrOptions::default()).unwrap_err();
    assert!(matches!(error, ImageError::MissingFolder { .. }));
    assert!(dir.names().is_empty());
}

#[test]
fn existing_file_is_replaced_only_on_success() {
    let dir = TestDir::new("replace");
    let path = dir.join("frame.png");
    fs::write(&path, b"old frame").unwrap();

    // A refused film leaves the old file alone.
    let mut bad = test_film(4, 4);
    bad.set_pixel(0, 0, Vec4::splat(f32::NAN));
    assert!(write_png(&bad, &path, &PngOptions::default()).is_err());
    assert_eq!(fs::read(&path).unwrap(), b"old frame");

    // A good one replaces it whole.
    let film = test_film(4, 4);
    write_png(&film, &path, &PngOptions::default()).unwrap();
    assert_eq!(read_png(&path).unwrap().width(), 4);
    assert_eq!(dir.names(), ["frame.png"]);

    let exr = dir.join("frame.exr");
    fs::write(&exr, b"old").unwrap();
    write_exr(&film, &exr, &ExrOptions::default()).unwrap();
    assert_eq!(read_exr(&exr).unwrap().width(), 4);
    assert_eq!(dir.names(), ["frame.exr", "frame.png"]);
}

#[test]
fn failed_rename_removes_the_temporary_file() {
    let dir = TestDir::new("renamefail");
    // The destination is a non-empty folder: the temporary file is written, the rename fails.
    let path = dir.join("frame.png");
    fs::create_dir(&path).unwrap();
    fs::write(path.join("keep"), b"x").unwrap();
    let film = test_film(4, 4);
    let error = write_png(&film, &path, &PngOptions::default()).unwrap_err();
    assert!(matches!(error, ImageError::Io { .. }), "{error}");
    assert!(error.to_string().contains("rename"), "{error}");
    assert_eq!(dir.names(), ["frame.png"]);
    assert_eq!(fs::read(path.join("keep")).unwrap(), b"x");
    let error = write_exr(&film, &path, &ExrOptions::default()).unwrap_err();
    assert!(matches!(error, ImageError::Io { .. }), "{error}");
    assert_eq!(dir.names(), ["frame.png"]);
}

#[test]
fn parent_that_is_a_file_is_an_error() {
    let dir = TestDir::new("parentfile");
    fs::write(dir.join("out"), b"").unwrap();
    let path = dir.join("out").join("f.png");
    let error = write_png(&test_film(2, 2), &path, &PngOptions::default()).unwrap_err();
    assert!(error.to_string().contains("not a folder"), "{error}");
}

#[cfg(unix)]
#[test]
fn read_only_folder_fails_and_leaves_nothing() {
    use std::os::unix::fs::PermissionsExt;
    let dir = TestDir::new("readonly");
    let folder = dir.join("ro");
    fs::create_dir(&folder).unwrap();
    fs::set_permissions(&folder, fs::Permissions::from_mode(0o555)).unwrap();
    // Root ignores permissions; there the check says nothing.
    let probe = folder.join("probe");
    let enforced = fs::write(&probe, b"").is_err();
    let _ = fs::remove_file(&probe);
    if enforced {
        let path = folder.join("f.png");
        let error = write_png(&test_film(2, 2), &path, &PngOptions::default()).unwrap_err();
        assert!(matches!(error, ImageError::Io { .. }), "{error}");
        assert!(error.to_string().contains("temporary file"), "{error}");
        assert_eq!(fs::read_dir(&folder).unwrap().count(), 0);
    }
    fs::set_permissions(&folder, fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn concurrent_writes_to_one_folder_do_not_collide() {
    let dir = TestDir::new("concurrent");
    let film = test_film(16, 16);
    std::thread::scope(|scope| {
        for t in 0..4 {
            let (dir, film) = (&dir, &film);
            scope.spawn(move || {
                for i in 0..5 {
                    let path = dir.join(&format!("f{t}_{i}.png"));
                    write_png(film, &path, &PngOptions::default()).unwrap();
                    // All threads also hammer one shared name.
                    write_png(film, &dir.join("shared.png"), &PngOptions::default()).unwrap();
                }
            });
        }
    });
    assert_eq!(dir.names().len(), 21);
    assert!(dir.leftovers().is_empty());
    assert_eq!(read_png(&dir.join("shared.png")).unwrap().width(), 16);
}

#[test]
fn relative_path_without_folder_writes_to_the_current_folder() {
    // Path::parent of "x.png" is "": the writer uses "." for the temporary file.
    let name = format!("inbetween-image-test-{}.png", std::process::id());
    let path = Path::new(&name);
    write_png(&test_film(2, 2), path, &PngOptions::default()).unwrap();
    assert!(path.exists());
    fs::remove_file(path).unwrap();
}
