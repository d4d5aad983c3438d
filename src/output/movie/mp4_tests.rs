//! Tests of `mp4.rs` and `mux.rs` that need no external program: the written file's boxes are
//! read back by a small box walker of their own (not the muxer's crate).

use super::super::MovieKind;
use super::super::test_support::{Dir, frame, solid};
use super::*;

/// A box: its type, its body (after the 8- or 16-byte header) and the body's offset in `file`.
#[derive(Clone, Copy)]
struct Bx<'a> {
    kind: [u8; 4],
    body: &'a [u8],
    at: usize,
}

/// The boxes laid end to end in `data`, which starts at byte `at` of the file.
fn boxes(data: &[u8], at: usize) -> Vec<Bx<'_>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 8 <= data.len() {
        let size32 = u32::from_be_bytes(data[i..i + 4].try_into().unwrap()) as usize;
        let kind: [u8; 4] = data[i + 4..i + 8].try_into().unwrap();
        let (header, size) = match size32 {
            1 => (
                16,
                u64::from_be_bytes(data[i + 8..i + 16].try_into().unwrap()) as usize,
            ),
            0 => (8, data.len() - i),
            n => (8, n),
        };
        assert!(
            size >= header && i + size <= data.len(),
            "box {kind:?} overruns"
        );
        out.push(Bx {
            kind,
            body: &data[i + header..i + size],
            at: at + i + header,
        });
        i += size;
    }
    assert_eq!(i, data.len(), "trailing bytes after the boxes");
    out
}

/// The one box of `kind` among `list`.
fn find<'a>(list: &[Bx<'a>], kind: &[u8; 4]) -> Bx<'a> {
    let found: Vec<&Bx> = list.iter().filter(|b| &b.kind == kind).collect();
    assert_eq!(found.len(), 1, "{}", String::from_utf8_lossy(kind));
    *found[0]
}

/// The children of a container box.
fn children<'a>(b: &Bx<'a>) -> Vec<Bx<'a>> {
    boxes(b.body, b.at)
}

fn u32_at(data: &[u8], i: usize) -> u32 {
    u32::from_be_bytes(data[i..i + 4].try_into().unwrap())
}

/// A full box's table of 32-bit entries (stss, stco): after version/flags and the count.
fn table(b: &Bx) -> Vec<u32> {
    let n = u32_at(b.body, 4) as usize;
    (0..n).map(|k| u32_at(b.body, 8 + 4 * k)).collect()
}

/// What a test reads back from a movie.
struct Parsed {
    top: Vec<[u8; 4]>,
    timescale: u32,
    stts: Vec<(u32, u32)>,
    sizes: Vec<u32>,
    sync: Vec<u32>,
    offsets: Vec<u32>,
    tkhd_size: (u32, u32),
    avc1_size: (u16, u16),
    avcc: Vec<u8>,
    colr: Vec<u8>,
    mdat: (usize, usize),
}

fn parse(file: &[u8]) -> Parsed {
    let top = boxes(file, 0);
    let moov = find(&top, b"moov");
    let mdat = find(&top, b"mdat");
    let trak = find(&children(&moov), b"trak");
    let tkhd = find(&children(&trak), b"tkhd");
    let mdia = find(&children(&trak), b"mdia");
    let mdhd = find(&children(&mdia), b"mdhd");
    let minf = find(&children(&mdia), b"minf");
    let stbl = find(&children(&minf), b"stbl");
    let st = children(&stbl);
    let stsd = find(&st, b"stsd");
    assert_eq!(u32_at(stsd.body, 4), 1, "one sample entry");
    let entries = boxes(&stsd.body[8..], stsd.at + 8);
    let avc1 = find(&entries, b"avc1");
    // VisualSampleEntry: 6 reserved, data_reference_index, 16 pre-defined/reserved, then
    // width and height; its child boxes follow its 78 bytes.
    let avc1_size = (
        u16::from_be_bytes([avc1.body[24], avc1.body[25]]),
        u16::from_be_bytes([avc1.body[26], avc1.body[27]]),
    );
    let inner = boxes(&avc1.body[78..], avc1.at + 78);
    // tkhd: version 1 has 64-bit times and duration, version 0 32-bit ones; width and height
    // (16.16) end the box either way.
    let t = tkhd.body;
    let tkhd_size = (u32_at(t, t.len() - 8), u32_at(t, t.len() - 4));
    let timescale = match mdhd.body[0] {
        1 => u32_at(mdhd.body, 20),
        _ => u32_at(mdhd.body, 12),
    };
    let stts = find(&st, b"stts");
    let stts = (0..u32_at(stts.body, 4) as usize)
        .map(|k| (u32_at(stts.body, 8 + 8 * k), u32_at(stts.body, 12 + 8 * k)))
        .collect();
    let stsz = find(&st, b"stsz");
    assert_eq!(u32_at(stsz.body, 4), 0, "sizes listed one by one");
    let count = u32_at(stsz.body, 8) as usize;
    let sizes = (0..count).map(|k| u32_at(stsz.body, 12 + 4 * k)).collect();
    Parsed {
        top: top.iter().map(|b| b.kind).collect(),
        timescale,
        stts,
        sizes,
        sync: table(&find(&st, b"stss")),
        offsets: table(&find(&st, b"stco")),
        tkhd_size,
        avc1_size,
        avcc: find(&inner, b"avcC").body.to_vec(),
        colr: find(&inner, b"colr").body.to_vec(),
        mdat: (mdat.at, mdat.body.len()),
    }
}

/// `n` frames of `size` with a square moving across a gradient.
fn moving_square(dir: &Path, n: usize, (w, h): (u32, u32)) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let name = format!("f{i:03}.png");
            frame(dir, &name, (w, h), |x, y| {
                let inside = (x as usize).abs_diff(2 * i + 4) < 4 && y.abs_diff(h / 2) < 4;
                let g = (255 * x / w) as u8;
                if inside {
                    [240, 40, 20]
                } else {
                    [g, 90, 255 - g]
                }
            })
        })
        .collect()
}

#[test]
fn a_movie_is_ftyp_moov_mdat_with_one_sample_a_frame() {
    let dir = Dir::new("mp4-boxes");
    let frames = moving_square(&dir.0, 12, (34, 20));
    let mp4 = dir.0.join("m.mp4");
    // 3 fps: an IDR frame every 6 frames.
    let info = write_mp4(&frames, 3.0, &mp4).unwrap();
    assert_eq!(
        (info.frames, info.frame_size, info.size),
        (12, (34, 20), (34, 20))
    );
    let file = std::fs::read(&mp4).unwrap();
    assert_eq!(info.bytes, file.len() as u64);
    let p = parse(&file);

    assert_eq!(p.top, [*b"ftyp", *b"moov", *b"mdat"]);
    assert_eq!(&file[8..12], b"isom");
    assert_eq!((p.timescale, p.stts), (3000, vec![(12, 1000)]));
    assert_eq!(p.sizes.len(), 12);
    assert_eq!(p.sync, [1, 7]);
    assert_eq!(p.tkhd_size, (34 << 16, 20 << 16));
    assert_eq!(p.avc1_size, (34, 20));
    // avcC: version 1, 4-byte lengths, one SPS (NAL type 7), then one PPS.
    let a = &p.avcc;
    assert_eq!((a[0], a[4] & 3, a[5] & 31), (1, 3, 1));
    let sps_len = usize::from(u16::from_be_bytes([a[6], a[7]]));
    assert_eq!(a[8] & 31, 7);
    assert_eq!(&a[1..4], &a[9..12], "profile and level as in the SPS");
    assert_eq!(a[8 + sps_len], 1, "one PPS");
    assert_eq!(a[8 + sps_len + 3] & 31, 8);
    // colr: nclx, BT.709 primaries, transfer and matrix, limited range.
    assert_eq!(p.colr, b"nclx\x00\x01\x00\x01\x00\x01\x00");

    // The chunks (one sample each) follow one another from the start of mdat's payload.
    let (start, len) = p.mdat;
    assert_eq!(p.offsets.len(), 12);
    assert_eq!(p.offsets[0] as usize, start);
    for k in 1..12 {
        assert_eq!(p.offsets[k], p.offsets[k - 1] + p.sizes[k - 1]);
    }
    assert_eq!(p.sizes.iter().sum::<u32>() as usize, len);
    // Each sample is NAL units behind 4-byte lengths, exactly; an IDR slice (type 5) in the
    // sync samples, no parameter sets (they are in avcC).
    for k in 0..12 {
        let sample = &file[p.offsets[k] as usize..][..p.sizes[k] as usize];
        let mut types = Vec::new();
        let mut i = 0;
        while i < sample.len() {
            let n = u32_at(sample, i) as usize;
            types.push(sample[i + 4] & 31);
            i += 4 + n;
        }
        assert_eq!(i, sample.len(), "sample {k}");
        let idr = types.contains(&5);
        assert_eq!(
            idr,
            p.sync.contains(&(k as u32 + 1)),
            "sample {k}: {types:?}"
        );
        assert!(
            !types.contains(&7) && !types.contains(&8),
            "sample {k}: {types:?}"
        );
    }

    // The same frames give the same bytes, and nothing is left beside the movie.
    let again = dir.0.join("again.mp4");
    write_mp4(&frames, 3.0, &again).unwrap();
    assert_eq!(std::fs::read(&again).unwrap(), file);
    assert_eq!(std::fs::read_dir(&dir.0).unwrap().count(), 14);
}

#[test]
fn odd_sizes_are_padded_to_even_and_alpha_is_accepted() {
    let dir = Dir::new("mp4-odd");
    let frames = moving_square(&dir.0, 3, (33, 19));
    let mp4 = dir.0.join("m.mp4");
    let info = write_mp4(&frames, 24.0, &mp4).unwrap();
    assert_eq!((info.frame_size, info.size), ((33, 19), (34, 20)));
    let p = parse(&std::fs::read(&mp4).unwrap());
    assert_eq!(p.tkhd_size, (34 << 16, 20 << 16));
    assert_eq!(p.avc1_size, (34, 20));
    assert_eq!((p.timescale, p.stts), (24000, vec![(3, 1000)]));

    // A frame with alpha.
    let pixel = glam::Vec4::new(0.2, 0.1, 0.0, 0.5);
    let film = crate::render::film::Film::from_pixels(17, 16, vec![pixel; 17 * 16]);
    let png = dir.0.join("alpha.png");
    let options = crate::output::image::PngOptions {
        alpha: true,
        ..Default::default()
    };
    crate::output::image::write_png(&film.unwrap(), &png, &options).unwrap();
    let info = write_mp4(&[png], 24.0, &dir.0.join("alpha.mp4")).unwrap();
    assert_eq!(info.size, (18, 16));
}

#[test]
fn rates_are_exact_fractions() {
    assert_eq!(mp4_timescale(24.0), (24_000, 1_000));
    assert_eq!(mp4_timescale(30.0), (30_000, 1_000));
    assert_eq!(mp4_timescale(23.976), (2_997_000, 125_000));
    assert_eq!(mp4_timescale(29.97), (2_997_000, 100_000));
    assert_eq!(mp4_timescale(24_000.0 / 1001.0), (24_000_000, 1_001_000));
    assert_eq!(mp4_timescale(24.0 * 13.0 / 91.0), (24_000, 7_000));
    assert_eq!(mp4_timescale(1.0 / 3.0), (1_000, 3_000));
    assert_eq!(mp4_timescale(MIN_MP4_FPS), (1_000, 100_000));
    assert_eq!(mp4_timescale(MAX_MP4_FPS), (240_000, 1_000));
    // A rate no small fraction meets: the nearest one with a denominator up to 10^6, whose
    // timescale no longer fits 32 bits when multiplied by 1000.
    let (t, d) = mp4_timescale(std::f64::consts::PI * 10.0);
    assert!((f64::from(t) / f64::from(d) - std::f64::consts::PI * 10.0).abs() < 1e-9);
    assert_eq!(without_start_code(&[0, 0, 0, 1, 0x65, 1]), [0x65, 1]);
    assert_eq!(without_start_code(&[0, 0, 1, 0x41]), [0x41]);
}

#[test]
fn refusals() {
    let dir = Dir::new("mp4-refuse");
    let mp4 = dir.0.join("m.mp4");
    let e = write_mp4(&[], 24.0, &mp4).unwrap_err();
    assert!(matches!(e, MovieError::NoFrames { .. }), "{e}");

    let a = solid(&dir.0, "a.png", (18, 16), [200, 30, 40]);
    let b = solid(&dir.0, "b.png", (16, 18), [20, 180, 60]);
    let e = write_mp4(&[a.clone(), b], 24.0, &mp4).unwrap_err();
    assert!(matches!(e, MovieError::SizeMismatch { .. }), "{e}");
    let m = e.to_string();
    assert!(m.contains("16x18") && m.contains("18x16"), "{m}");

    let e = write_mp4(&[a.clone(), dir.0.join("missing.png")], 24.0, &mp4).unwrap_err();
    assert!(matches!(e, MovieError::Read { .. }), "{e}");
    assert!(e.to_string().contains("missing.png"), "{e}");
    let text = dir.0.join("text.png");
    std::fs::write(&text, "not a picture").unwrap();
    let e = write_mp4(&[text], 24.0, &mp4).unwrap_err();
    assert!(matches!(e, MovieError::Read { .. }), "{e}");

    for fps in [0.0, -1.0, 0.001, 241.0, f64::NAN, f64::INFINITY] {
        let e = write_mp4(std::slice::from_ref(&a), fps, &mp4).unwrap_err();
        assert!(matches!(e, MovieError::Mp4FrameRate { .. }), "{fps}: {e}");
    }
    for (w, h) in [
        (3841, 100),
        (100, 3841),
        (2200, 2200),
        (3839, 2161),
        (14, 100),
        (100, 8),
    ] {
        let e = check_mp4_size(w, h, &mp4).unwrap_err();
        assert!(matches!(e, MovieError::Mp4Size { .. }), "{w}x{h}: {e}");
        let e = MovieKind::Mp4.check(24.0, w, h, &mp4).unwrap_err();
        assert!(e.to_string().contains("16x16 and at most 3840x2160"), "{e}");
    }
    let tiny = solid(&dir.0, "tiny.png", (20, 12), [0, 0, 0]);
    let e = write_mp4(&[tiny], 24.0, &mp4).unwrap_err();
    assert!(matches!(e, MovieError::Mp4Size { .. }), "{e}");
    for (w, h) in [(3840, 2160), (2160, 3840), (3839, 2159), (16, 16), (15, 15)] {
        check_mp4_size(w, h, &mp4).unwrap();
    }

    let e = write_mp4(&[a], 24.0, &dir.0.join("no/such/m.mp4")).unwrap_err();
    assert!(matches!(e, MovieError::Write(_)), "{e}");
    assert!(!mp4.exists());
}
