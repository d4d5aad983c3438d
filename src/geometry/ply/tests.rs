//! Tests of the PLY reader: every scalar type under both names in the three encodings, lists,
//! elements skipped, comments, and each error (with its line or record), never a panic and
//! never a reserve beyond the file.

use super::*;

/// A value of type `ty` in the binary encoding of byte order `big`.
fn put(out: &mut Vec<u8>, ty: Scalar, v: f64, big: bool) {
    macro_rules! b {
        ($x:expr) => {
            if big {
                out.extend_from_slice(&$x.to_be_bytes())
            } else {
                out.extend_from_slice(&$x.to_le_bytes())
            }
        };
    }
    match ty {
        Scalar::I8 => b!(v as i8),
        Scalar::U8 => b!(v as u8),
        Scalar::I16 => b!(v as i16),
        Scalar::U16 => b!(v as u16),
        Scalar::I32 => b!(v as i32),
        Scalar::U32 => b!(v as u32),
        Scalar::F32 => b!(v as f32),
        Scalar::F64 => b!(v),
    }
}

/// One record as typed values: scalars, or a list (count type, item type, items).
#[derive(Clone)]
enum Value {
    S(Scalar, f64),
    L(Scalar, Scalar, Vec<f64>),
}

/// A file of `header` (the lines between `format` and `end_header`) and `records`, encoded.
fn file(encoding: Encoding, header: &str, records: &[Vec<Value>]) -> Vec<u8> {
    let name = match encoding {
        Encoding::Ascii => "ascii",
        Encoding::BinaryLittleEndian => "binary_little_endian",
        Encoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut out = format!("ply\nformat {name} 1.0\n{header}end_header\n").into_bytes();
    let big = encoding == Encoding::BinaryBigEndian;
    for rec in records {
        if encoding == Encoding::Ascii {
            let words: Vec<String> = rec
                .iter()
                .flat_map(|v| match v {
                    Value::S(_, x) => vec![x.to_string()],
                    Value::L(_, _, xs) => std::iter::once(xs.len().to_string())
                        .chain(xs.iter().map(f64::to_string))
                        .collect(),
                })
                .collect();
            out.extend_from_slice(words.join(" ").as_bytes());
            out.push(b'\n');
        } else {
            for v in rec {
                match v {
                    Value::S(t, x) => put(&mut out, *t, *x, big),
                    Value::L(c, t, xs) => {
                        put(&mut out, *c, xs.len() as f64, big);
                        for x in xs {
                            put(&mut out, *t, *x, big);
                        }
                    }
                }
            }
        }
    }
    out
}

const ENCODINGS: [Encoding; 3] = [
    Encoding::Ascii,
    Encoding::BinaryLittleEndian,
    Encoding::BinaryBigEndian,
];

/// Every record of every element, flattened: (element, record, values and list items).
fn read_all(bytes: &[u8]) -> Result<Vec<(usize, usize, Vec<f64>)>, PlyError> {
    let header = read_header(bytes)?;
    let mut out = Vec::new();
    read_body(bytes, &header, |e, r, rec| {
        let mut v = Vec::new();
        for (k, p) in header.elements[e].properties.iter().enumerate() {
            match p.kind {
                Kind::Scalar(_) => v.push(rec.scalar(k)),
                Kind::List { .. } => v.extend_from_slice(rec.list(k)),
            }
        }
        out.push((e, r, v));
        Ok(())
    })?;
    Ok(out)
}

#[test]
fn every_type_under_both_names_in_every_encoding() {
    use Scalar::*;
    let names = [
        ("char", "int8", I8, -7.0),
        ("uchar", "uint8", U8, 250.0),
        ("short", "int16", I16, -30000.0),
        ("ushort", "uint16", U16, 65000.0),
        ("int", "int32", I32, -2_000_000_000.0),
        ("uint", "uint32", U32, 4_000_000_000.0),
        ("float", "float32", F32, 0.1f32 as f64),
        ("double", "float64", F64, 0.1),
    ];
    for (old, new) in [(true, false), (false, true)] {
        let mut header = String::from("comment two names\nobj_info any text\nelement thing 2\n");
        let mut rec = Vec::new();
        for (a, b, t, v) in names {
            let n = if old { a } else { b };
            header.push_str(&format!("property {n} p_{n}\n"));
            rec.push(Value::S(t, v));
            assert_eq!(Scalar::from_name(n), Some(t));
        }
        let _ = new;
        header.push_str("property list uchar int ids\n");
        rec.push(Value::L(U8, I32, vec![1.0, -2.0, 3.0]));
        let mut second = rec.clone();
        second[0] = Value::S(I8, 5.0);
        for enc in ENCODINGS {
            let bytes = file(enc, &header, &[rec.clone(), second.clone()]);
            let got = read_all(&bytes).unwrap();
            let mut want: Vec<f64> = names.iter().map(|n| n.3).collect();
            want.extend([1.0, -2.0, 3.0]);
            assert_eq!(got[0], (0, 0, want.clone()), "{enc:?}");
            want[0] = 5.0;
            assert_eq!(got[1], (0, 1, want), "{enc:?}");
        }
    }
}

#[test]
fn elements_around_the_wanted_one_are_stepped_over() {
    use Scalar::*;
    let header = "element junk 2\nproperty list int double stuff\nproperty ushort k\n\
                  element vertex 2\nproperty float x\nelement tail 1\nproperty list uchar uchar t\n";
    let junk = |n: usize| {
        vec![
            Value::L(I32, F64, (0..n).map(|i| i as f64 * 0.5).collect()),
            Value::S(U16, 9.0),
        ]
    };
    let records = [
        junk(3),
        junk(0),
        vec![Value::S(F32, 1.5)],
        vec![Value::S(F32, -2.5)],
        vec![Value::L(U8, U8, vec![7.0])],
    ];
    for enc in ENCODINGS {
        let bytes = file(enc, header, &records);
        let header = read_header(&bytes).unwrap();
        let (vi, v) = header.element("vertex").unwrap();
        let x = v.scalar("x").unwrap();
        let mut xs = Vec::new();
        read_body(&bytes, &header, |e, _, r| {
            if e == vi {
                xs.push(r.scalar(x));
            }
            Ok(())
        })
        .unwrap();
        assert_eq!(xs, [1.5, -2.5], "{enc:?}");
        assert_eq!(read_all(&bytes).unwrap().len(), 5);
    }
}

#[test]
fn ascii_tolerates_blank_lines_and_carriage_returns() {
    let bytes = b"ply\r\nformat ascii 1.0\r\nelement v 2\r\nproperty float x\r\nend_header\r\n\
                  1\r\n\r\n2\r\n";
    let got = read_all(bytes).unwrap();
    assert_eq!(got, [(0, 0, vec![1.0]), (0, 1, vec![2.0])]);
}

fn header_line(bytes: &[u8]) -> (usize, String) {
    match read_header(bytes) {
        Err(PlyError::Header { line, message }) => (line, message),
        other => panic!("{other:?}"),
    }
}

#[test]
fn header_errors_name_their_line() {
    let cases: [(&[u8], usize, &str); 9] = [
        (b"", 1, "not a PLY"),
        (b"plx\n", 1, "not a PLY"),
        (b"ply\nformat ascii 1.0\n", 2, "no `end_header`"),
        (
            b"ply\nformat xdr 1.0\nend_header\n",
            2,
            "unknown PLY format",
        ),
        (b"ply\nend_header\n", 2, "no `format`"),
        (
            b"ply\nformat ascii 1.0\nproperty float x\nend_header\n",
            3,
            "before any element",
        ),
        (
            b"ply\nformat ascii 1.0\nelement v 1\nproperty quad x\nend_header\n",
            4,
            "unknown PLY type",
        ),
        (
            b"ply\nformat ascii 1.0\nelement v -1\nend_header\n",
            3,
            "bad element count",
        ),
        (
            b"ply\nformat ascii 1.0\nelement v 3\nend_header\n",
            4,
            "no properties",
        ),
    ];
    for (bytes, line, text) in cases {
        let (l, m) = header_line(bytes);
        assert_eq!(l, line, "{m}");
        assert!(m.contains(text), "{m}");
    }
    let (l, m) = header_line(b"ply\nformat ascii 1.0\nelement v 1\nproperty list float int i\n");
    assert!(l == 4 && m.contains("integer type"), "{l} {m}");
    let (l, m) = header_line(b"ply\nformat ascii 1.0\nwhat is this\nend_header\n");
    assert!(l == 3 && m.contains("unexpected header line"), "{l} {m}");
}

#[test]
fn lying_counts_reserve_only_what_the_file_holds() {
    for enc in ENCODINGS {
        let bytes = file(
            enc,
            "element vertex 4000000000\nproperty float x\n",
            &[vec![Value::S(Scalar::F32, 1.0)]],
        );
        let header = read_header(&bytes).unwrap();
        assert_eq!(header.elements[0].count, 4_000_000_000);
        assert!(header.elements[0].capacity() <= 2, "{enc:?}");
        let e = read_all(&bytes).unwrap_err().to_string();
        assert!(e.contains("vertex 1 of 4000000000"), "{enc:?}: {e}");
    }
}

#[test]
fn truncated_bodies_and_bad_lists_name_the_record() {
    use Scalar::*;
    for enc in [Encoding::BinaryLittleEndian, Encoding::BinaryBigEndian] {
        let header = "element face 2\nproperty list uchar uint v\n";
        let good = file(
            enc,
            header,
            &[
                vec![Value::L(U8, U32, vec![0.0, 1.0, 2.0])],
                vec![Value::L(U8, U32, vec![0.0, 1.0, 2.0])],
            ],
        );
        let e = read_all(&good[..good.len() - 2]).unwrap_err();
        assert_eq!(e.to_string(), "the file ends inside face 1 of 2");
        // A list longer than the file: refused, not allocated.
        let mut long = file(enc, "element face 1\nproperty list int uint v\n", &[]);
        put(&mut long, I32, 1e9, enc == Encoding::BinaryBigEndian);
        long.extend_from_slice(&[0; 8]);
        let e = read_all(&long).unwrap_err();
        assert!(matches!(e, PlyError::Truncated { record: 0, .. }), "{e}");
        let mut negative = file(enc, "element face 1\nproperty list int uint v\n", &[]);
        put(&mut negative, I32, -3.0, enc == Encoding::BinaryBigEndian);
        negative.extend_from_slice(&[0; 8]);
        let e = read_all(&negative).unwrap_err().to_string();
        assert_eq!(e, "face 0: a list of length -3");
    }
}

#[test]
fn ascii_errors_name_the_line() {
    let head = "ply\nformat ascii 1.0\nelement v 2\nproperty float x\nproperty uchar c\n\
                property list uchar int l\nend_header\n";
    let cases = [
        ("1 2 0\n1 oops 0\n", 9, "\"oops\" is not a number"),
        ("1 2 0\n1 2.5 0\n", 9, "is not a U8"),
        ("1 300 0\n", 8, "is not a U8"),
        ("1 2\n", 8, "ends after 2 values"),
        ("1 2 2 5\n", 8, "ends after 4 values"),
        ("1 2 0 9\n", 8, "more values"),
        ("1 2 -1\n", 8, "is not a U8"),
        ("1 2 0\n", 8, "the file ends before v 1 of 2"),
    ];
    for (body, line, text) in cases {
        let bytes = format!("{head}{body}");
        match read_all(bytes.as_bytes()) {
            Err(PlyError::Line { line: l, message }) => {
                assert_eq!(l, line, "{body:?}: {message}");
                assert!(message.contains(text), "{body:?}: {message}");
            }
            other => panic!("{body:?}: {other:?}"),
        }
    }
}

#[test]
fn visitor_errors_are_located() {
    let bytes = b"ply\nformat ascii 1.0\nelement v 2\nproperty float x\nend_header\n1\n2\n";
    let header = read_header(bytes).unwrap();
    let e = read_body(bytes, &header, |_, r, _| {
        if r == 1 { Err("no".into()) } else { Ok(()) }
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "line 7: no");
    let bin = file(
        Encoding::BinaryBigEndian,
        "element v 2\nproperty float x\n",
        &[
            vec![Value::S(Scalar::F32, 1.0)],
            vec![Value::S(Scalar::F32, 2.0)],
        ],
    );
    let header = read_header(&bin).unwrap();
    let e = read_body(&bin, &header, |_, r, rec| {
        if r == 1 {
            Err(format!("x = {}", rec.scalar(0)))
        } else {
            Ok(())
        }
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "v 1: x = 2");
}
