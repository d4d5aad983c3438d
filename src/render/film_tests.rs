use glam::Vec4;
use rayon::prelude::*;

use super::*;

#[test]
fn new_is_transparent_black_and_sized() {
    let film = Film::new(3, 2).unwrap();
    assert_eq!((film.width(), film.height()), (3, 2));
    assert_eq!(film.pixels().len(), 6);
    assert!(film.pixels().iter().all(|p| *p == Vec4::ZERO));
    assert!(film.layers().is_empty());
    assert!(film.is_finite());
}

#[test]
fn size_limits() {
    assert_eq!(
        Film::new(0, 5),
        Err(FilmError::BadSize {
            width: 0,
            height: 5
        })
    );
    assert!(Film::new(5, 0).is_err());
    assert!(Film::new(MAX_DIMENSION + 1, 1).is_err());
    assert!(Film::new(1, MAX_DIMENSION + 1).is_err());
    assert!(Film::new(MAX_DIMENSION, 1).is_ok());
    let message = Film::new(0, 5).unwrap_err().to_string();
    assert!(
        message.contains("0x5") && message.contains("16384"),
        "{message}"
    );
}

#[test]
fn pixels_are_row_major_top_first() {
    let mut film = Film::new(4, 3).unwrap();
    film.set_pixel(1, 2, Vec4::new(1.0, 2.0, 3.0, 4.0));
    assert_eq!(film.index(1, 2), 9);
    assert_eq!(film.pixels()[9], Vec4::new(1.0, 2.0, 3.0, 4.0));
    assert_eq!(film.pixel(1, 2), Vec4::new(1.0, 2.0, 3.0, 4.0));
    film.pixels_mut()[0] = Vec4::ONE;
    assert_eq!(film.pixel(0, 0), Vec4::ONE);
}

#[test]
#[should_panic(expected = "outside")]
fn pixel_outside_panics() {
    let film = Film::new(4, 3).unwrap();
    let _ = film.pixel(4, 0);
}

#[test]
fn from_pixels_checks_the_count() {
    let film = Film::from_pixels(2, 2, vec![Vec4::ONE; 4]).unwrap();
    assert_eq!(film.pixel(1, 1), Vec4::ONE);
    assert_eq!(
        Film::from_pixels(2, 2, vec![Vec4::ONE; 3]),
        Err(FilmError::PixelCount {
            width: 2,
            height: 2,
            len: 3,
            expected: 4
        })
    );
}

#[test]
fn rows_mut_sequential_and_parallel() {
    let mut film = Film::new(5, 4).unwrap();
    for (y, row) in film.rows_mut().enumerate() {
        assert_eq!(row.len(), 5);
        for (x, p) in row.iter_mut().enumerate() {
            *p = Vec4::new(x as f32, y as f32, 0.0, 1.0);
        }
    }
    assert_eq!(film.pixel(3, 2), Vec4::new(3.0, 2.0, 0.0, 1.0));
    film.par_rows_mut().enumerate().for_each(|(y, row)| {
        for (x, p) in row.iter_mut().enumerate() {
            p.z = (y * 10 + x) as f32;
        }
    });
    assert_eq!(film.pixel(3, 2).z, 23.0);
}

#[test]
fn rows_with_layers_in_parallel() {
    let mut film = Film::new(3, 2).unwrap();
    film.add_layer("depth", &["Z"]);
    film.add_layer("normal", &["X", "Y", "Z"]);
    film.rows_with_layers_mut()
        .into_par_iter()
        .for_each(|mut row| {
            assert_eq!(row.pixels.len(), 3);
            assert_eq!(row.layers.len(), 2);
            assert_eq!(row.layers[0].len(), 3);
            assert_eq!(row.layers[1].len(), 9);
            for x in 0..3 {
                let v = (row.y * 3 + x as u32) as f32;
                row.pixels[x] = Vec4::splat(v);
                row.layers[0][x] = v;
                row.layers[1][3 * x + 2] = -v;
            }
        });
    let i = film.index(2, 1);
    assert_eq!(film.pixel(2, 1), Vec4::splat(5.0));
    assert_eq!(film.layer("depth").unwrap().pixel(i), &[5.0]);
    assert_eq!(film.layer("normal").unwrap().pixel(i), &[0.0, 0.0, -5.0]);
}

#[test]
fn layers_are_named_and_zeroed() {
    let mut film = Film::new(4, 2).unwrap();
    let albedo = film.add_layer("albedo", &["R", "G", "B"]);
    assert_eq!(albedo.data.len(), 4 * 2 * 3);
    assert_eq!(albedo.channel_index("G"), Some(1));
    albedo.pixel_mut(5)[2] = 0.5;
    film.add_layer("id", &["id"]);
    assert_eq!(film.layers().len(), 2);
    assert_eq!(film.layer("albedo").unwrap().data[5 * 3 + 2], 0.5);
    assert_eq!(film.layer("albedo").unwrap().pixel(5), &[0.0, 0.0, 0.5]);
    assert!(film.layer("missing").is_none());
    film.layer_mut("id").unwrap().data[0] = 7.0;
    assert_eq!(film.layer("id").unwrap().data[0], 7.0);
    assert!(film.validate_layers().is_ok());
}

#[test]
fn layer_rules() {
    let mut film = Film::new(2, 2).unwrap();
    film.add_layer("light.key", &["R", "G", "B"]);
    for bad in ["", ".a", "a.", "a..b", "with space", "é"] {
        assert!(
            matches!(
                film.try_add_layer(bad, &["R"]),
                Err(FilmError::BadLayerName { .. })
            ),
            "{bad:?}"
        );
    }
    assert!(matches!(
        film.try_add_layer("x", &["R.G"]),
        Err(FilmError::BadChannelName { .. })
    ));
    assert!(matches!(
        film.try_add_layer("x", &["R", "R"]),
        Err(FilmError::DuplicateChannel { .. })
    ));
    let none: [&str; 0] = [];
    assert!(matches!(
        film.try_add_layer("x", &none),
        Err(FilmError::ChannelCount { count: 0, .. })
    ));
    assert!(film.try_add_layer("x", &["c"]).is_ok());
    assert!(matches!(
        film.try_add_layer("x", &["c"]),
        Err(FilmError::DuplicateLayer { .. })
    ));
    let many: Vec<String> = (0..=MAX_LAYER_CHANNELS).map(|i| format!("c{i}")).collect();
    assert!(matches!(
        film.try_add_layer("many", &many),
        Err(FilmError::ChannelCount { .. })
    ));
    for i in film.layers().len()..MAX_LAYERS {
        film.add_layer(&format!("l{i}"), &["v"]);
    }
    assert_eq!(
        film.try_add_layer("one_more", &["v"]).unwrap_err(),
        FilmError::TooManyLayers
    );
}

#[test]
#[should_panic(expected = "already exists")]
fn add_layer_panics_on_a_duplicate() {
    let mut film = Film::new(2, 2).unwrap();
    film.add_layer("a", &["v"]);
    film.add_layer("a", &["v"]);
}

#[test]
fn validate_layers_catches_tampering() {
    let mut film = Film::new(2, 2).unwrap();
    film.add_layer("a", &["v"]).data.pop();
    assert!(matches!(
        film.validate_layers(),
        Err(FilmError::LayerDataLen {
            len: 3,
            expected: 4,
            ..
        })
    ));
    film.layer_mut("a").unwrap().data.push(0.0);
    film.layer_mut("a").unwrap().name = "bad name".into();
    assert!(matches!(
        film.validate_layers(),
        Err(FilmError::BadLayerName { .. })
    ));
}

#[test]
fn non_finite_is_found() {
    let mut film = Film::new(3, 3).unwrap();
    assert_eq!(film.first_non_finite(), None);
    film.set_pixel(2, 1, Vec4::new(0.0, f32::INFINITY, 0.0, 1.0));
    film.set_pixel(0, 2, Vec4::new(f32::NAN, 0.0, 0.0, 1.0));
    assert!(!film.is_finite());
    assert_eq!(film.first_non_finite(), Some((2, 1)));

    let layer = film.add_layer("n", &["X", "Y"]);
    assert!(layer.is_finite());
    layer.data[7] = f32::NEG_INFINITY;
    assert_eq!(layer.first_non_finite(), Some(7));
    assert!(!layer.is_finite());
}

#[test]
fn debug_is_short() {
    let mut film = Film::new(64, 64).unwrap();
    film.add_layer("depth", &["Z"]);
    let text = format!("{film:?}");
    assert!(text.len() < 200, "{text}");
    assert!(text.contains("depth"));
}
