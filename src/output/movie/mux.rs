//! The MP4 file of one H.264 video track (ISO/IEC 14496-12, and -15 for H.264), laid out for
//! progressive playback ("fast start"): `ftyp`, then `moov`, then `mdat`, so a browser can
//! start playing before the whole file has arrived.
//!
//! ```text
//! ftyp  isom (minor 512), compatible isom iso2 avc1 mp41
//! moov  mvhd                       timescale, duration
//!       trak  tkhd                 track 1, enabled, width x height
//!             mdia  mdhd           the same timescale and duration
//!                   hdlr           vide
//!                   minf  vmhd, dinf/dref/url (self-contained)
//!                         stbl  stsd  avc1 (avcC: the SPS and PPS; colr: BT.709 limited; pasp 1:1)
//!                               stts  one entry: every sample the same delta
//!                               stss  the IDR frames
//!                               stsc  one sample per chunk
//!                               stsz  each sample's size
//!                               stco  each chunk's offset (co64 past 4 GiB)
//! mdat  the samples: each frame's NAL units, each behind its 4-byte length
//! ```
//!
//! The boxes are `mp4-atom`'s; this file chooses them and computes the offsets. The chunk
//! offsets depend on the length of `moov`, which does not depend on their values, so `moov` is
//! encoded once to measure it and once with the true offsets.

use mp4_atom::{
    Avc1, Avcc, AvccExt, Co64, Codec, Colr, Dinf, Dref, Encode, FixedPoint, FourCC, Ftyp, Hdlr,
    Mdhd, Mdia, Minf, Moov, Mvhd, Pasp, Stbl, Stco, Stsc, StscEntry, Stsd, Stss, Stsz, StszSamples,
    Stts, SttsEntry, Tkhd, Trak, Url, Visual, Vmhd,
};

/// One H.264 track's samples and what its boxes say about them.
#[derive(Debug, Clone)]
pub(super) struct H264Track {
    /// The coded picture size (even).
    pub width: u16,
    pub height: u16,
    /// Units per second of every time in the file.
    pub timescale: u32,
    /// Each sample's duration, in `timescale` units.
    pub sample_delta: u32,
    /// The sequence and picture parameter sets, without start codes.
    pub sps: Vec<u8>,
    pub pps: Vec<u8>,
    /// Each sample's length in `data`, in order.
    pub sample_sizes: Vec<u32>,
    /// The 1-based numbers of the samples that are IDR frames, ascending.
    pub sync_samples: Vec<u32>,
    /// The samples, one after another: NAL units behind 4-byte big-endian lengths.
    pub data: Vec<u8>,
}

/// H.264 profiles whose `avcC` carries the chroma format and bit depths (ISO/IEC 14496-15
/// §5.3.3.1.2).
const HIGH_PROFILES: [u8; 4] = [100, 110, 122, 144];

/// The whole MP4 file of `track` (module docs).
///
/// # Errors
///
/// Those of `mp4-atom`'s encoders (a parameter set too short to hold a profile and level).
pub(super) fn mp4_file(track: &H264Track) -> Result<Vec<u8>, mp4_atom::Error> {
    let mut head = Vec::new();
    Ftyp {
        major_brand: FourCC::new(b"isom"),
        minor_version: 512,
        compatible_brands: [b"isom", b"iso2", b"avc1", b"mp41"]
            .map(FourCC::new)
            .to_vec(),
    }
    .encode(&mut head)?;
    let data_len = track.data.len() as u64;
    // 8 bytes of mdat header, or 16 with a 64-bit size.
    let mdat_header: u64 = if data_len + 8 > u64::from(u32::MAX) {
        16
    } else {
        8
    };
    let mut moov = Vec::new();
    movie_box(track, 0).encode(&mut moov)?;
    let data_start = head.len() as u64 + moov.len() as u64 + mdat_header;
    moov.clear();
    movie_box(track, data_start).encode(&mut moov)?;

    let mut file = Vec::with_capacity(head.len() + moov.len() + 16 + track.data.len());
    file.extend_from_slice(&head);
    file.extend_from_slice(&moov);
    if mdat_header == 16 {
        file.extend_from_slice(&1u32.to_be_bytes());
        file.extend_from_slice(b"mdat");
        file.extend_from_slice(&(data_len + 16).to_be_bytes());
    } else {
        file.extend_from_slice(&((data_len + 8) as u32).to_be_bytes());
        file.extend_from_slice(b"mdat");
    }
    file.extend_from_slice(&track.data);
    Ok(file)
}

/// The `moov` box of `track`, with the samples' data starting at byte `data_start` of the
/// file.
fn movie_box(track: &H264Track, data_start: u64) -> Moov {
    let count = track.sample_sizes.len() as u32;
    let duration = u64::from(count) * u64::from(track.sample_delta);
    let mut offsets = Vec::with_capacity(track.sample_sizes.len());
    let mut offset = data_start;
    for &size in &track.sample_sizes {
        offsets.push(offset);
        offset += u64::from(size);
    }
    let (stco, co64) = if offset > u64::from(u32::MAX) {
        (None, Some(Co64 { entries: offsets }))
    } else {
        let entries = offsets.into_iter().map(|o| o as u32).collect();
        (Some(Stco { entries }), None)
    };
    let mut avcc = Avcc {
        configuration_version: 1,
        avc_profile_indication: track.sps.get(1).copied().unwrap_or(0),
        profile_compatibility: track.sps.get(2).copied().unwrap_or(0),
        avc_level_indication: track.sps.get(3).copied().unwrap_or(0),
        length_size: 4,
        sequence_parameter_sets: vec![track.sps.clone()],
        picture_parameter_sets: vec![track.pps.clone()],
        ext: None,
    };
    if HIGH_PROFILES.contains(&avcc.avc_profile_indication) {
        avcc.ext = Some(AvccExt::default()); // 4:2:0, 8 bits
    }
    let sample_entry = Avc1 {
        visual: Visual {
            data_reference_index: 1,
            width: track.width,
            height: track.height,
            ..Visual::default()
        },
        avcc,
        // BT.709 primaries, transfer and matrix (code 1 of ISO/IEC 23091-2 each), limited range.
        colr: Some(Colr::Nclx {
            colour_primaries: 1,
            transfer_characteristics: 1,
            matrix_coefficients: 1,
            full_range_flag: false,
        }),
        pasp: Some(Pasp {
            h_spacing: 1,
            v_spacing: 1,
        }),
        btrt: None,
        taic: None,
        fiel: None,
    };
    let stbl = Stbl {
        stsd: Stsd {
            codecs: vec![Codec::Avc1(sample_entry)],
        },
        stts: Stts {
            entries: vec![SttsEntry {
                sample_count: count,
                sample_delta: track.sample_delta,
            }],
        },
        stss: Some(Stss {
            entries: track.sync_samples.clone(),
        }),
        stsc: Stsc {
            entries: vec![StscEntry {
                first_chunk: 1,
                samples_per_chunk: 1,
                sample_description_index: 1,
            }],
        },
        stsz: Stsz {
            samples: StszSamples::Different {
                sizes: track.sample_sizes.clone(),
            },
        },
        stco,
        co64,
        ..Stbl::default()
    };
    let trak = Trak {
        tkhd: Tkhd {
            track_id: 1,
            duration,
            enabled: true,
            in_movie: true,
            width: FixedPoint::new(track.width, 0),
            height: FixedPoint::new(track.height, 0),
            ..Tkhd::default()
        },
        mdia: Mdia {
            mdhd: Mdhd {
                timescale: track.timescale,
                duration,
                language: "und".to_owned(),
                ..Mdhd::default()
            },
            hdlr: Hdlr {
                handler: FourCC::new(b"vide"),
                name: "VideoHandler".to_owned(),
            },
            minf: Minf {
                vmhd: Some(Vmhd::default()),
                dinf: Dinf {
                    dref: Dref {
                        urls: vec![Url::default()],
                    },
                },
                stbl,
                ..Minf::default()
            },
        },
        ..Trak::default()
    };
    Moov {
        mvhd: Mvhd {
            timescale: track.timescale,
            duration,
            rate: FixedPoint::new(1, 0),
            volume: FixedPoint::new(1, 0),
            next_track_id: 2,
            ..Mvhd::default()
        },
        trak: vec![trak],
        ..Moov::default()
    }
}
