//! EXR files: films to single-part scan-line EXRs of linear half or float samples, with the AOV
//! layers as `<layer>.<channel>` channels in a recorded order and the metadata as string
//! attributes, and EXR files back to films and metadata.

use std::fs::File;
use std::io::{BufReader, Cursor};
use std::path::Path;

use exr::prelude::{
    AnyChannel, AnyChannels, AttributeValue, Blocks, Compression, Encoding, FlatSamples,
    LayerAttributes, LineOrder, ReadChannels, ReadLayers, Text, WritableImage, f16,
};
use glam::Vec4;

use super::atomic::write_atomically;
use super::exr_header::{read_first_header, reorder_last_attributes};
use super::metadata::Metadata;
use super::{ImageError, check_layers, check_pixels, check_read_size, io_error};
use crate::render::film::Film;

/// Name of the EXR header attribute (a text vector) in which [`write_exr`] records the AOV
/// channels in the film's order (`"albedo.R"`, `"albedo.G"`, ...). EXR stores channels sorted
/// by name; [`read_exr`] uses this list to restore the film's layer and channel order.
pub const EXR_LAYER_ORDER_ATTRIBUTE: &str = "inbetweenLayerChannels";

/// Sample type of the channels of an EXR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExrPrecision {
    /// 16-bit half float: 11 significant bits, up to 65504 (larger values are saturated to
    /// 65504, so that the file stays finite). The usual choice for beauty frames.
    #[default]
    Half,
    /// 32-bit float: the film's values exactly.
    Float,
}

/// How [`write_exr`] stores a film.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExrOptions {
    /// Sample type of RGBA and the AOV channels. Two kinds of AOV channel are always written as
    /// float: depth (a layer whose only channel is `Z`) and ids (any channel named `id`), since
    /// half holds integers exactly only up to 2048 and depth to three significant digits.
    pub precision: ExrPrecision,
    /// Write the film's AOV layers too, as channels `<layer>.<channel>` (the EXR convention for
    /// layers in a single-part file).
    pub layers: bool,
}

impl Default for ExrOptions {
    /// Half precision, with the layers.
    fn default() -> Self {
        ExrOptions {
            precision: ExrPrecision::Half,
            layers: true,
        }
    }
}

/// The compression [`write_exr`] uses: ZIP over blocks of 16 scan lines. Lossless (half and
/// float come back bit for bit), read by every EXR reader, deterministic, and on rendered frames
/// smaller than RLE and cheaper than PIZ to decode; the timing test compares them.
pub const EXR_COMPRESSION: Compression = Compression::ZIP16;

/// Writes `film` to `path` as a single-part scan-line EXR, atomically (module docs), without
/// metadata: the same as [`write_exr_with_metadata`] with an empty [`Metadata`].
///
/// Channels `R`, `G`, `B`, `A` hold the film's linear premultiplied RGBA; with
/// `options.layers`, each AOV channel is a channel `<layer>.<channel>` (e.g. `albedo.R`,
/// `depth.Z`), and the attribute [`EXR_LAYER_ORDER_ATTRIBUTE`] records their order. The data
/// window is the display window, `(0, 0)` to `(width - 1, height - 1)`, increasing line order,
/// [`EXR_COMPRESSION`]. The same film gives the same bytes.
///
/// # Errors
///
/// [`ImageError::NonFinitePixel`], [`ImageError::NonFiniteLayer`] and [`ImageError::Film`] (a
/// layer whose public fields were left inconsistent): nothing is written. Then the file errors
/// of an atomic write: [`ImageError::MissingFolder`], [`ImageError::Io`].
pub fn write_exr(film: &Film, path: &Path, options: &ExrOptions) -> Result<(), ImageError> {
    write_exr_with_metadata(film, path, options, &Metadata::new())
}

/// Writes `film` to `path` as [`write_exr`] does, with `metadata` as header attributes of type
/// `string`, one per pair: the key as the attribute's name, the value as its text, both in
/// UTF-8. They come last in the header, after the layer order attribute, in the metadata's
/// order (the exr crate alone would write them in a different order on every run). With empty
/// metadata the bytes are exactly [`write_exr`]'s; the same film, options and metadata give the
/// same bytes. [`read_exr_metadata`] reads the pairs back.
///
/// # Errors
///
/// As [`write_exr`].
pub fn write_exr_with_metadata(
    film: &Film,
    path: &Path,
    options: &ExrOptions,
    metadata: &Metadata,
) -> Result<(), ImageError> {
    check_pixels(film, path)?;
    if options.layers {
        film.validate_layers().map_err(|source| ImageError::Film {
            path: path.to_path_buf(),
            source,
        })?;
        check_layers(film, path)?;
    }
    let bytes = encode_exr(film, options, metadata).map_err(|source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomically(path, &bytes)
}

pub(super) fn samples(
    values: impl ExactSizeIterator<Item = f32>,
    precision: ExrPrecision,
) -> FlatSamples {
    match precision {
        ExrPrecision::Float => FlatSamples::F32(values.collect()),
        ExrPrecision::Half => FlatSamples::F16(
            values
                .map(|v| f16::from_f32(v.clamp(-65504.0, 65504.0)))
                .collect(),
        ),
    }
}

fn exr_text(name: &str) -> Text {
    // Film names are printable ASCII (Film::try_add_layer), which EXR text holds as is.
    Text::new_or_panic(name)
}

pub(super) fn encode_exr(
    film: &Film,
    options: &ExrOptions,
    metadata: &Metadata,
) -> exr::error::Result<Vec<u8>> {
    let size = (film.width() as usize, film.height() as usize);
    let pixels = film.pixels();
    let mut channels: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B", "A"]
        .iter()
        .enumerate()
        .map(|(c, name)| {
            AnyChannel::new(
                exr_text(name),
                samples(pixels.iter().map(|p| p[c]), options.precision),
            )
        })
        .collect();
    let mut attributes = LayerAttributes {
        software_name: Some(exr_text(concat!("inbetween ", env!("CARGO_PKG_VERSION")))),
        ..LayerAttributes::default()
    };
    if options.layers && !film.layers().is_empty() {
        let mut order = Vec::new();
        for layer in film.layers() {
            let k = layer.channel_count();
            for (c, channel) in layer.channels.iter().enumerate() {
                let depth = k == 1 && channel == "Z";
                let precision = if depth || channel == "id" {
                    ExrPrecision::Float
                } else {
                    options.precision
                };
                let name = exr_text(&format!("{}.{}", layer.name, channel));
                let values = layer.data.iter().skip(c).step_by(k).copied();
                channels.push(AnyChannel::new(name.clone(), samples(values, precision)));
                order.push(name);
            }
        }
        attributes.other.insert(
            exr_text(EXR_LAYER_ORDER_ATTRIBUTE),
            AttributeValue::TextVector(order),
        );
    }
    // Metadata keys never collide with the layer order attribute nor a standard attribute
    // (Metadata::insert refuses those names).
    for (key, value) in metadata {
        attributes.other.insert(
            Text::from_slice_unchecked(key.as_bytes()),
            AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes())),
        );
    }
    // The exr crate writes `other` last, in its HashMap's order, which changes from run to run
    // when there are several: put them in a fixed order afterwards.
    let mut fixed_order: Vec<&[u8]> = Vec::new();
    if attributes
        .other
        .contains_key(&exr_text(EXR_LAYER_ORDER_ATTRIBUTE))
    {
        fixed_order.push(EXR_LAYER_ORDER_ATTRIBUTE.as_bytes());
    }
    fixed_order.extend(metadata.iter().map(|(key, _)| key.as_bytes()));
    let encoding = Encoding {
        compression: EXR_COMPRESSION,
        blocks: Blocks::ScanLines,
        // Increasing, not Unspecified: with Unspecified the exr crate writes blocks in the order
        // its threads finish them, and the same film would give different bytes.
        line_order: LineOrder::Increasing,
    };
    let layer = exr::prelude::Layer::new(
        size,
        attributes,
        encoding,
        AnyChannels::sort(channels.into()),
    );
    let image = exr::prelude::Image::from_layer(layer);
    let mut bytes = Cursor::new(Vec::new());
    // Sequential compression: the exr crate would otherwise build a thread pool of every core
    // for each file, ignoring the render's thread count (see the timing test for the cost).
    image.write().non_parallel().to_buffered(&mut bytes)?;
    let bytes = bytes.into_inner();
    if fixed_order.len() < 2 {
        return Ok(bytes);
    }
    reorder_last_attributes(&bytes, &fixed_order)
}

/// Rank of a channel name within a layer when the file does not record the order: R, G, B, A
/// first, then the rest alphabetically.
fn channel_rank(name: &str) -> (usize, &str) {
    let rank = ["R", "G", "B", "A"]
        .iter()
        .position(|c| *c == name)
        .unwrap_or(4);
    (rank, name)
}

fn flat_to_f32(samples: &FlatSamples) -> Vec<f32> {
    match samples {
        FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
        FlatSamples::F32(v) => v.clone(),
        FlatSamples::U32(v) => v.iter().map(|&u| u as f32).collect(),
    }
}

/// Reads an EXR into a film.
///
/// The first part (EXR "layer" in the exr crate's words) with channels `R`, `G` and `B` gives
/// the pixels; `A` is optional (1 when missing). Its channels named `<layer>.<channel>` (split
/// at the last dot) come back as AOV layers, in the order [`write_exr`] recorded, else R, G, B,
/// A first and the rest alphabetically. Only the largest resolution level is read; the data
/// window's size is the film's size (its offset is ignored); half, float and uint samples all
/// become `f32`.
///
/// Not read (documented limits): other parts, channels without a dot other than R, G, B, A
/// (e.g. a bare `Z`), AOV layers whose names [`Film::try_add_layer`] refuses or beyond
/// [`crate::render::film::MAX_LAYERS`], deep data.
///
/// # Errors
///
/// [`ImageError::Exr`] when the file does not decode (including a missing file),
/// [`ImageError::Unsupported`] when no part has R, G and B, a channel is subsampled, or a side
/// exceeds [`MAX_DIMENSION`].
///
/// [`MAX_DIMENSION`]: crate::render::film::MAX_DIMENSION
pub fn read_exr(path: &Path) -> Result<Film, ImageError> {
    let exr_error = |source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    };
    let unsupported = |message: &str| ImageError::Unsupported {
        path: path.to_path_buf(),
        message: message.to_owned(),
    };
    // Sizes first, from the headers alone, so that a hostile header cannot make the decoder
    // allocate gigabytes.
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(exr_error)?;
    for header in &meta.headers {
        check_read_size(path, header.layer_size.0, header.layer_size.1)?;
    }
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(exr_error)?;
    let has = |layer: &exr::prelude::Layer<AnyChannels<FlatSamples>>, name: &str| {
        layer.channel_data.list.iter().any(|c| c.name == *name)
    };
    let part = image
        .layer_data
        .iter()
        .find(|l| has(l, "R") && has(l, "G") && has(l, "B"))
        .ok_or_else(|| unsupported("no part of the file has R, G and B channels"))?;
    if part
        .channel_data
        .list
        .iter()
        .any(|c| c.sampling != exr::math::Vec2(1, 1))
    {
        return Err(unsupported("subsampled channels are not supported"));
    }
    let (width, height) = (part.size.0, part.size.1);
    let film_error = |source| ImageError::Film {
        path: path.to_path_buf(),
        source,
    };
    let channel = |name: &str| {
        part.channel_data
            .list
            .iter()
            .find(|c| c.name == *name)
            .map(|c| flat_to_f32(&c.sample_data))
    };
    let (r, g, b) = (
        channel("R").unwrap_or_default(),
        channel("G").unwrap_or_default(),
        channel("B").unwrap_or_default(),
    );
    let a = channel("A");
    let pixels = (0..width * height)
        .map(|i| Vec4::new(r[i], g[i], b[i], a.as_ref().map_or(1.0, |a| a[i])))
        .collect();
    let mut film = Film::from_pixels(width as u32, height as u32, pixels).map_err(film_error)?;

    // AOV channels: the recorded order first, then whatever else has a dot, by rank.
    let dotted: Vec<String> = part
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .filter(|n| n.contains('.'))
        .collect();
    let mut ordered: Vec<String> = Vec::new();
    if let Some(AttributeValue::TextVector(recorded)) = part
        .attributes
        .other
        .get(&exr_text(EXR_LAYER_ORDER_ATTRIBUTE))
    {
        for name in recorded.iter().map(|t| t.to_string()) {
            if dotted.contains(&name) && !ordered.contains(&name) {
                ordered.push(name);
            }
        }
    }
    let mut rest: Vec<&String> = dotted.iter().filter(|n| !ordered.contains(n)).collect();
    rest.sort_by(|x, y| {
        let (lx, cx) = x.rsplit_once('.').expect("dotted");
        let (ly, cy) = y.rsplit_once('.').expect("dotted");
        (lx, channel_rank(cx)).cmp(&(ly, channel_rank(cy)))
    });
    ordered.extend(rest.into_iter().cloned());
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for full in &ordered {
        let (layer, ch) = full.rsplit_once('.').expect("dotted");
        match groups.iter_mut().find(|(l, _)| l == layer) {
            Some((_, channels)) => channels.push(ch.to_owned()),
            None => groups.push((layer.to_owned(), vec![ch.to_owned()])),
        }
    }
    for (name, channels) in groups {
        let columns: Vec<Vec<f32>> = channels
            .iter()
            .map(|c| channel(&format!("{name}.{c}")).unwrap_or_default())
            .collect();
        let Ok(layer) = film.try_add_layer(&name, &channels) else {
            continue; // a name or count the film refuses: documented as not read
        };
        let k = channels.len();
        for (c, column) in columns.iter().enumerate() {
            for (i, v) in column.iter().enumerate() {
                layer.data[i * k + c] = *v;
            }
        }
    }
    Ok(film)
}

/// Reads the custom string attributes of an EXR's first header as metadata, in file order: the
/// pairs [`write_exr_with_metadata`] wrote, in their order.
///
/// Taken: attributes of type `string` whose names are not standard EXR attributes (`owner`,
/// `comments`, `software`, ...). Names and values are decoded as UTF-8, or as Latin-1 when they
/// are not valid UTF-8 (the exr crate's own convention for text). Pairs are taken as
/// [`Metadata::insert`] would take them in file order; pairs it refuses are skipped. Only the
/// header is read: this does not check the pixels ([`verify_image`] does). Of a multi-part
/// file, only the first part's header is read.
///
/// # Errors
///
/// [`ImageError::Io`] when the file cannot be opened, [`ImageError::Exr`] when it is not an EXR
/// or its header is malformed or truncated.
///
/// [`verify_image`]: super::verify_image
pub fn read_exr_metadata(path: &Path) -> Result<Metadata, ImageError> {
    let file = File::open(path).map_err(io_error(path, "cannot open the file"))?;
    let header = read_first_header(BufReader::new(file)).map_err(|source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    })?;
    let text = |bytes: &[u8]| match std::str::from_utf8(bytes) {
        Ok(s) => s.to_owned(),
        Err(_) => bytes.iter().map(|&b| char::from(b)).collect(),
    };
    let mut metadata = Metadata::new();
    for attribute in header.attributes {
        if attribute.type_name == b"string" {
            // Standard names (and the layer order's) are refused by insert: skipped.
            let _ = metadata.insert(text(&attribute.name), text(&attribute.value));
        }
    }
    Ok(metadata)
}

/// Decodes a whole EXR (every part, every resolution level, every block), pedantically: a
/// missing or malformed block is an error.
pub(super) fn verify_exr(path: &Path) -> Result<(), ImageError> {
    let exr_error = |source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_error(path, "cannot open the file"))?;
    // Sizes first, from the headers alone, as in read_exr.
    let meta =
        exr::meta::MetaData::read_from_buffered(BufReader::new(file), true).map_err(exr_error)?;
    for header in &meta.headers {
        check_read_size(path, header.layer_size.0, header.layer_size.1)?;
    }
    let file = File::open(path).map_err(io_error(path, "cannot open the file"))?;
    exr::prelude::read()
        .no_deep_data()
        .all_resolution_levels()
        .all_channels()
        .all_layers()
        .all_attributes()
        .pedantic()
        .non_parallel()
        .from_buffered(BufReader::new(file))
        .map_err(exr_error)?;
    Ok(())
}
