//! Per-frame text metadata: an ordered list of (key, value) pairs that the writers store in the
//! file (PNG text chunks, EXR string attributes) and the readers give back.

use thiserror::Error;

use super::EXR_LAYER_ORDER_ATTRIBUTE;

/// The most characters in a key: the limit of a PNG keyword (79 bytes of Latin-1, one byte per
/// character).
pub const MAX_METADATA_KEY_CHARS: usize = 79;

/// The most bytes in a value, in UTF-8. Far above a settings summary; it bounds what a reader
/// of a frame has to hold.
pub const MAX_METADATA_VALUE_BYTES: usize = 1 << 20;

/// Why a key or value cannot be stored as metadata. Every message names the key.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum MetadataError {
    #[error("metadata key {key:?}: {why}")]
    BadKey { key: String, why: String },
    #[error("metadata value of {key:?}: {why}")]
    BadValue { key: String, why: String },
}

/// Text metadata of one image file: an ordered list of (key, value) string pairs, each key at
/// most once. Which keys are used (`inbetween:frame`, `inbetween:scene_hash`, ...) is the
/// caller's choice; this type only carries them.
///
/// Every `Metadata` can be written in both formats: [`Metadata::insert`] refuses what either
/// cannot hold. A **key** is a valid PNG keyword that is not a standard EXR attribute name:
///
/// - 1 to [`MAX_METADATA_KEY_CHARS`] characters, each printable Latin-1: U+0020 to U+007E or
///   U+00A1 to U+00FF (so `é` is allowed, `→` and control characters are not);
/// - no space at the start or the end, and never two spaces in a row;
/// - not a name the EXR format defines (`owner`, `comments`, `software`, `channels`, ...,
///   matched exactly, case-sensitively), nor [`EXR_LAYER_ORDER_ATTRIBUTE`].
///
/// A **value** is any string without a NUL character, at most [`MAX_METADATA_VALUE_BYTES`]
/// bytes in UTF-8.
///
/// Equality compares the pairs in order: the same pairs in another order are another
/// `Metadata` (files written from them differ too).
///
/// ```
/// use inbetween::output::image::Metadata;
///
/// let mut meta = Metadata::new();
/// meta.insert("inbetween:frame", "12").unwrap();
/// meta.insert("inbetween:settings", "samples=16 depth=5").unwrap();
/// assert_eq!(meta.get("inbetween:frame"), Some("12"));
/// // A second insert of a key replaces its value and keeps its place.
/// meta.insert("inbetween:frame", "13").unwrap();
/// let keys: Vec<&str> = meta.iter().map(|(k, _)| k).collect();
/// assert_eq!(keys, ["inbetween:frame", "inbetween:settings"]);
/// assert!(meta.insert(" leading space", "x").is_err());
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct Metadata {
    pairs: Vec<(String, String)>,
}

impl Metadata {
    /// No pairs.
    pub fn new() -> Metadata {
        Metadata::default()
    }

    /// Sets `key` to `value`: a new key goes to the end of the list, an existing key keeps its
    /// place and gets the new value, which returns the old one.
    ///
    /// # Errors
    ///
    /// [`MetadataError::BadKey`] or [`MetadataError::BadValue`] (type docs for the rules);
    /// the metadata is then unchanged.
    pub fn insert(
        &mut self,
        key: impl Into<String>,
        value: impl Into<String>,
    ) -> Result<Option<String>, MetadataError> {
        let (key, value) = (key.into(), value.into());
        check_key(&key)?;
        check_value(&key, &value)?;
        match self.pairs.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => Ok(Some(std::mem::replace(v, value))),
            None => {
                self.pairs.push((key, value));
                Ok(None)
            }
        }
    }

    /// The value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Removes `key` and returns its value; the other pairs keep their order.
    pub fn remove(&mut self, key: &str) -> Option<String> {
        let i = self.pairs.iter().position(|(k, _)| k == key)?;
        Some(self.pairs.remove(i).1)
    }

    /// The number of pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether there are no pairs.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The pairs, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (&str, &str)> + '_ {
        self.pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))
    }
}

impl<'a> IntoIterator for &'a Metadata {
    type Item = (&'a str, &'a str);
    type IntoIter = std::iter::Map<
        std::slice::Iter<'a, (String, String)>,
        fn(&'a (String, String)) -> (&'a str, &'a str),
    >;

    fn into_iter(self) -> Self::IntoIter {
        self.pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))
    }
}

/// Whether `key` is a key [`Metadata::insert`] accepts, and why not.
///
/// # Errors
///
/// [`MetadataError::BadKey`], naming the first rule the key breaks.
pub fn check_key(key: &str) -> Result<(), MetadataError> {
    let bad = |why: String| {
        Err(MetadataError::BadKey {
            key: key.to_owned(),
            why,
        })
    };
    let chars = key.chars().count();
    if chars == 0 {
        return bad("a key must not be empty".to_owned());
    }
    if chars > MAX_METADATA_KEY_CHARS {
        return bad(format!(
            "{chars} characters, more than the {MAX_METADATA_KEY_CHARS} of a PNG keyword"
        ));
    }
    if let Some(c) = key
        .chars()
        .find(|&c| !matches!(c, '\u{20}'..='\u{7e}' | '\u{a1}'..='\u{ff}'))
    {
        return bad(format!(
            "the character {c:?} (U+{:04X}) is not printable Latin-1, which a PNG keyword \
             requires (U+0020 to U+007E, U+00A1 to U+00FF)",
            c as u32
        ));
    }
    if key.starts_with(' ') || key.ends_with(' ') || key.contains("  ") {
        return bad(
            "a PNG keyword has no space at either end and never two spaces in a row".to_owned(),
        );
    }
    if is_reserved(key) {
        return bad(
            "the name of a standard EXR attribute (choose a prefix such as \"inbetween:\")"
                .to_owned(),
        );
    }
    Ok(())
}

/// Whether `value` can be stored under `key`.
fn check_value(key: &str, value: &str) -> Result<(), MetadataError> {
    let bad = |why: String| {
        Err(MetadataError::BadValue {
            key: key.to_owned(),
            why,
        })
    };
    if value.len() > MAX_METADATA_VALUE_BYTES {
        return bad(format!(
            "{} bytes, more than {MAX_METADATA_VALUE_BYTES}",
            value.len()
        ));
    }
    if value.contains('\0') {
        return bad("a value must not contain a NUL character".to_owned());
    }
    Ok(())
}

/// The EXR format's own attribute names, and ours.
fn is_reserved(key: &str) -> bool {
    key == EXR_LAYER_ORDER_ATTRIBUTE
        || ::exr::meta::header::standard_names::ALL.contains(&key.as_bytes())
}

/// Whether every character of `s` is Latin-1 (one byte each in a PNG tEXt chunk).
pub(super) fn is_latin1(s: &str) -> bool {
    s.chars().all(|c| (c as u32) <= 0xff)
}
