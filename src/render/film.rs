//! The film: what the renderer writes and the writers read.
//!
//! A [`Film`] is a `width × height` grid of linear RGBA pixels in `f32` ([`Vec4`]), stored row
//! by row, top row first (pixel `(x, y)` is at index `y * width + x`; `y = 0` is the top of the
//! image, as in PNG and EXR). The colour is scene-linear RGB (ARCHITECTURE.md: Conventions): no transfer curve, no
//! exposure, no clamping; sRGB encoding happens only in the PNG writer. Alpha is coverage, and
//! the colour is **premultiplied** by it (associated alpha, the EXR convention): averaging
//! samples that either hit (colour, 1) or miss (0, 0) gives exactly that, and a pixel half
//! covered by a white object over nothing is `(0.5, 0.5, 0.5, 0.5)`. A renderer that draws a
//! background colour for misses writes it with alpha 1.
//!
//! Besides the beauty pixels a film may carry named auxiliary layers (AOVs, [`Layer`]): depth,
//! normals, albedo, object ids, each with its own channel names and interleaved `f32` data of
//! the film's size. The EXR writer stores them as `<layer>.<channel>` channels.
//!
//! A new film is transparent black (all zeros), its layers all zeros. The renderer fills rows in
//! parallel with [`Film::par_rows_mut`] (rayon) or, when it writes AOVs too,
//! [`Film::rows_with_layers_mut`]. Non-finite values are a renderer bug (ARCHITECTURE.md: Contracts, files and failures): the film
//! stores whatever it is given, and [`Film::first_non_finite`] / [`Layer::first_non_finite`] find
//! them so that the writers can refuse them.
//!
//! Limits (ARCHITECTURE.md: Contracts, files and failures): each side at most [`MAX_DIMENSION`] pixels, at most [`MAX_LAYERS`] layers
//! of at most [`MAX_LAYER_CHANNELS`] channels each, names as [`Film::try_add_layer`] describes.

use glam::Vec4;
use rayon::prelude::*;
use thiserror::Error;

/// The largest width or height of a film, in pixels (16K). A film of that size takes 4 GiB of
/// RGBA alone; the limit exists so that a typo in a resolution fails fast instead of exhausting
/// memory.
pub const MAX_DIMENSION: u32 = 16384;

/// The most auxiliary layers a film carries.
pub const MAX_LAYERS: usize = 64;

/// The most channels in one auxiliary layer.
pub const MAX_LAYER_CHANNELS: usize = 16;

/// The longest layer name, in bytes.
pub const MAX_LAYER_NAME_LEN: usize = 200;

/// The longest channel name, in bytes.
pub const MAX_CHANNEL_NAME_LEN: usize = 32;

/// Why a film or one of its layers could not be made.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum FilmError {
    #[error("film size {width}x{height}: each side must be between 1 and {MAX_DIMENSION} pixels")]
    BadSize { width: u32, height: u32 },
    #[error("{len} pixels for a {width}x{height} film, expected {expected}")]
    PixelCount {
        width: u32,
        height: u32,
        len: usize,
        expected: usize,
    },
    #[error(
        "layer name {name:?}: expected 1 to {MAX_LAYER_NAME_LEN} printable ASCII characters \
         without spaces, not starting or ending with '.' and without \"..\""
    )]
    BadLayerName { name: String },
    #[error(
        "layer {layer:?}: channel name {channel:?}: expected 1 to {MAX_CHANNEL_NAME_LEN} printable \
         ASCII characters without spaces or '.'"
    )]
    BadChannelName { layer: String, channel: String },
    #[error("layer {layer:?}: {count} channels, expected 1 to {MAX_LAYER_CHANNELS}")]
    ChannelCount { layer: String, count: usize },
    #[error("layer {layer:?}: the channel {channel:?} appears twice")]
    DuplicateChannel { layer: String, channel: String },
    #[error("layer {name:?} already exists")]
    DuplicateLayer { name: String },
    #[error("a film holds at most {MAX_LAYERS} layers")]
    TooManyLayers,
    #[error("layer {layer:?}: {len} values, expected {expected} ({channels} channels per pixel)")]
    LayerDataLen {
        layer: String,
        len: usize,
        expected: usize,
        channels: usize,
    },
}

/// A named auxiliary layer (AOV) of a film: `channels.len()` values per pixel, interleaved, in
/// the film's pixel order (`data[(y * width + x) * channels.len() + c]`).
///
/// The fields are public so that a renderer can fill `data` directly; keep `data.len()` equal to
/// `width * height * channels.len()` and the names valid ([`Film::try_add_layer`]): the writers
/// check both ([`Film::validate_layers`]) and refuse a film that breaks them.
#[derive(Clone, PartialEq)]
pub struct Layer {
    /// The layer's name, e.g. `"albedo"`, `"depth"`, `"normal"`.
    pub name: String,
    /// The channel names in storage order, e.g. `["R", "G", "B"]`, `["Z"]`, `["id"]`.
    pub channels: Vec<String>,
    /// `channels.len()` values per pixel, interleaved, row-major, top row first.
    pub data: Vec<f32>,
}

impl Layer {
    /// Values per pixel.
    pub fn channel_count(&self) -> usize {
        self.channels.len()
    }

    /// The position of the channel called `name` in [`Layer::channels`].
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }

    /// The values of the pixel with linear index `index` (`y * width + x`, [`Film::index`]).
    ///
    /// # Panics
    ///
    /// When `index` is past the end of the layer.
    pub fn pixel(&self, index: usize) -> &[f32] {
        let n = self.channels.len();
        &self.data[index * n..(index + 1) * n]
    }

    /// The values of the pixel with linear index `index`, to change.
    ///
    /// # Panics
    ///
    /// When `index` is past the end of the layer.
    pub fn pixel_mut(&mut self, index: usize) -> &mut [f32] {
        let n = self.channels.len();
        &mut self.data[index * n..(index + 1) * n]
    }

    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        self.first_non_finite().is_none()
    }

    /// The position in [`Layer::data`] of the first NaN or infinite value, if any. Pixel
    /// `index / channel_count()`, channel `index % channel_count()`.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.data.iter().position(|v| !v.is_finite())
    }
}

impl std::fmt::Debug for Layer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Layer")
            .field("name", &self.name)
            .field("channels", &self.channels)
            .field("values", &self.data.len())
            .finish()
    }
}

/// One row of a film with the same row of each of its layers, as
/// [`Film::rows_with_layers_mut`] hands them out.
pub struct RowMut<'a> {
    /// The row's index, 0 at the top.
    pub y: u32,
    /// The row's `width` RGBA pixels.
    pub pixels: &'a mut [Vec4],
    /// The row of each layer, in the order of [`Film::layers`]: `width * channel_count` values.
    pub layers: Vec<&'a mut [f32]>,
}

/// A grid of linear, premultiplied RGBA pixels plus optional auxiliary layers (module docs).
#[derive(Clone, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    pixels: Vec<Vec4>,
    layers: Vec<Layer>,
}

impl std::fmt::Debug for Film {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Film")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("layers", &self.layers)
            .finish_non_exhaustive()
    }
}

fn check_size(width: u32, height: u32) -> Result<usize, FilmError> {
    if width == 0 || height == 0 || width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(FilmError::BadSize { width, height });
    }
    Ok(width as usize * height as usize)
}

fn printable(name: &str) -> bool {
    name.bytes().all(|b| b.is_ascii_graphic())
}

fn check_layer_name(name: &str) -> Result<(), FilmError> {
    let ok = !name.is_empty()
        && name.len() <= MAX_LAYER_NAME_LEN
        && printable(name)
        && !name.starts_with('.')
        && !name.ends_with('.')
        && !name.contains("..");
    if ok {
        Ok(())
    } else {
        Err(FilmError::BadLayerName {
            name: name.to_owned(),
        })
    }
}

fn check_channels<S: AsRef<str>>(layer: &str, channels: &[S]) -> Result<(), FilmError> {
    if channels.is_empty() || channels.len() > MAX_LAYER_CHANNELS {
        return Err(FilmError::ChannelCount {
            layer: layer.to_owned(),
            count: channels.len(),
        });
    }
    for (i, channel) in channels.iter().enumerate() {
        let channel = channel.as_ref();
        let ok = !channel.is_empty()
            && channel.len() <= MAX_CHANNEL_NAME_LEN
            && printable(channel)
            && !channel.contains('.');
        if !ok {
            return Err(FilmError::BadChannelName {
                layer: layer.to_owned(),
                channel: channel.to_owned(),
            });
        }
        if channels[..i].iter().any(|c| c.as_ref() == channel) {
            return Err(FilmError::DuplicateChannel {
                layer: layer.to_owned(),
                channel: channel.to_owned(),
            });
        }
    }
    Ok(())
}

impl Film {
    /// A transparent black film (all pixels `(0, 0, 0, 0)`) without layers.
    ///
    /// # Errors
    ///
    /// [`FilmError::BadSize`] when a side is 0 or larger than [`MAX_DIMENSION`].
    pub fn new(width: u32, height: u32) -> Result<Film, FilmError> {
        let count = check_size(width, height)?;
        Ok(Film {
            width,
            height,
            pixels: vec![Vec4::ZERO; count],
            layers: Vec::new(),
        })
    }

    /// A film made of the given pixels (row-major, top row first), without layers: for tests and
    /// readers.
    ///
    /// # Errors
    ///
    /// [`FilmError::BadSize`] as for [`Film::new`]; [`FilmError::PixelCount`] when
    /// `pixels.len() != width * height`.
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<Vec4>) -> Result<Film, FilmError> {
        let expected = check_size(width, height)?;
        if pixels.len() != expected {
            return Err(FilmError::PixelCount {
                width,
                height,
                len: pixels.len(),
                expected,
            });
        }
        Ok(Film {
            width,
            height,
            pixels,
            layers: Vec::new(),
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The linear index of pixel `(x, y)`: `y * width + x`.
    ///
    /// # Panics
    ///
    /// When `(x, y)` is outside the film.
    pub fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside a {}x{} film",
            self.width,
            self.height
        );
        y as usize * self.width as usize + x as usize
    }

    /// The pixel at `(x, y)`, `(0, 0)` being the top left.
    ///
    /// # Panics
    ///
    /// When `(x, y)` is outside the film.
    pub fn pixel(&self, x: u32, y: u32) -> Vec4 {
        self.pixels[self.index(x, y)]
    }

    /// Sets the pixel at `(x, y)`.
    ///
    /// # Panics
    ///
    /// When `(x, y)` is outside the film.
    pub fn set_pixel(&mut self, x: u32, y: u32, value: Vec4) {
        let i = self.index(x, y);
        self.pixels[i] = value;
    }

    /// All pixels, row-major, top row first.
    pub fn pixels(&self) -> &[Vec4] {
        &self.pixels
    }

    /// All pixels, row-major, top row first, to change.
    pub fn pixels_mut(&mut self) -> &mut [Vec4] {
        &mut self.pixels
    }

    /// The rows, top first, each `width` pixels long.
    pub fn rows_mut(&mut self) -> std::slice::ChunksExactMut<'_, Vec4> {
        self.pixels.chunks_exact_mut(self.width as usize)
    }

    /// The rows as a rayon parallel iterator (indexed: `.enumerate()` gives the row index `y`),
    /// each `width` pixels long. Runs on the current rayon pool.
    pub fn par_rows_mut(&mut self) -> rayon::slice::ChunksExactMut<'_, Vec4> {
        self.pixels.par_chunks_exact_mut(self.width as usize)
    }

    /// Every row together with the same row of every layer, top first, for a renderer that fills
    /// AOVs too. Iterate the vector, or `into_par_iter()` it to fill rows in parallel.
    ///
    /// # Panics
    ///
    /// When a layer's `data` does not hold `width * height * channels` values (its public fields
    /// were changed behind the film's back).
    pub fn rows_with_layers_mut(&mut self) -> Vec<RowMut<'_>> {
        let width = self.width as usize;
        let mut layer_rows: Vec<std::slice::ChunksExactMut<'_, f32>> = self
            .layers
            .iter_mut()
            .map(|layer| {
                let n = layer.channels.len();
                assert_eq!(
                    layer.data.len(),
                    width * self.height as usize * n,
                    "layer {:?} has the wrong number of values",
                    layer.name
                );
                layer.data.chunks_exact_mut(width * n)
            })
            .collect();
        self.pixels
            .chunks_exact_mut(width)
            .enumerate()
            .map(|(y, pixels)| RowMut {
                y: y as u32,
                pixels,
                layers: layer_rows
                    .iter_mut()
                    .map(|rows| rows.next().expect("layer rows match film rows"))
                    .collect(),
            })
            .collect()
    }

    /// Adds a layer of zeros called `name` with the given channels, and returns it.
    ///
    /// # Panics
    ///
    /// When [`Film::try_add_layer`] would fail: a bad or duplicate name, or too many layers or
    /// channels. Layer names come from the program, so these are programming errors; use
    /// `try_add_layer` for names from elsewhere.
    pub fn add_layer<S: AsRef<str>>(&mut self, name: &str, channels: &[S]) -> &mut Layer {
        match self.try_add_layer(name, channels) {
            Ok(layer) => layer,
            Err(error) => panic!("{error}"),
        }
    }

    /// Adds a layer of zeros called `name` with the given channels, and returns it.
    ///
    /// A layer name is 1 to [`MAX_LAYER_NAME_LEN`] printable ASCII characters without spaces; it
    /// may contain dots (EXR's nested layers, `"light.key"`) but not start or end with one or
    /// hold two in a row. A channel name is 1 to [`MAX_CHANNEL_NAME_LEN`] printable ASCII
    /// characters without spaces or dots. So `<layer>.<channel>`, split at the last dot, is
    /// unambiguous.
    ///
    /// # Errors
    ///
    /// [`FilmError::BadLayerName`], [`FilmError::DuplicateLayer`], [`FilmError::TooManyLayers`],
    /// [`FilmError::ChannelCount`], [`FilmError::BadChannelName`],
    /// [`FilmError::DuplicateChannel`].
    pub fn try_add_layer<S: AsRef<str>>(
        &mut self,
        name: &str,
        channels: &[S],
    ) -> Result<&mut Layer, FilmError> {
        check_layer_name(name)?;
        check_channels(name, channels)?;
        if self.layers.iter().any(|l| l.name == name) {
            return Err(FilmError::DuplicateLayer {
                name: name.to_owned(),
            });
        }
        if self.layers.len() >= MAX_LAYERS {
            return Err(FilmError::TooManyLayers);
        }
        let len = self.pixels.len() * channels.len();
        self.layers.push(Layer {
            name: name.to_owned(),
            channels: channels.iter().map(|c| c.as_ref().to_owned()).collect(),
            data: vec![0.0; len],
        });
        Ok(self.layers.last_mut().expect("just pushed"))
    }

    /// The layer called `name`.
    pub fn layer(&self, name: &str) -> Option<&Layer> {
        self.layers.iter().find(|l| l.name == name)
    }

    /// The layer called `name`, to change.
    pub fn layer_mut(&mut self, name: &str) -> Option<&mut Layer> {
        self.layers.iter_mut().find(|l| l.name == name)
    }

    /// All layers, in the order they were added.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// Checks that every layer still keeps the rules of [`Film::try_add_layer`] and holds
    /// `width * height * channels` values (its fields are public).
    ///
    /// # Errors
    ///
    /// The first rule broken, as [`Film::try_add_layer`] reports it, or
    /// [`FilmError::LayerDataLen`].
    pub fn validate_layers(&self) -> Result<(), FilmError> {
        if self.layers.len() > MAX_LAYERS {
            return Err(FilmError::TooManyLayers);
        }
        for (i, layer) in self.layers.iter().enumerate() {
            check_layer_name(&layer.name)?;
            check_channels(&layer.name, &layer.channels)?;
            if self.layers[..i].iter().any(|l| l.name == layer.name) {
                return Err(FilmError::DuplicateLayer {
                    name: layer.name.clone(),
                });
            }
            let expected = self.pixels.len() * layer.channels.len();
            if layer.data.len() != expected {
                return Err(FilmError::LayerDataLen {
                    layer: layer.name.clone(),
                    len: layer.data.len(),
                    expected,
                    channels: layer.channels.len(),
                });
            }
        }
        Ok(())
    }

    /// Whether every RGBA pixel is finite (layers: [`Layer::is_finite`]).
    pub fn is_finite(&self) -> bool {
        self.first_non_finite().is_none()
    }

    /// The first pixel, in row-major order, with a NaN or infinite RGBA component (layers:
    /// [`Layer::first_non_finite`]).
    pub fn first_non_finite(&self) -> Option<(u32, u32)> {
        let i = self.pixels.iter().position(|p| !p.is_finite())?;
        let w = self.width as usize;
        Some(((i % w) as u32, (i / w) as u32))
    }
}

#[cfg(test)]
#[path = "film_tests.rs"]
mod tests;
