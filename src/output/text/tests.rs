use super::*;

fn font() -> &'static Font {
    Font::builtin()
}

fn render(text: &str, style: TextStyle) -> RenderedText {
    font().render(text, &style).unwrap()
}

/// The coverage-weighted centre of a mask drawn with its top-left pixel at `pos`.
fn ink_centre(mask: &Mask, pos: (i32, i32)) -> (f32, f32) {
    let (mut sx, mut sy, mut s) = (0.0, 0.0, 0.0);
    for y in 0..mask.height {
        for x in 0..mask.width {
            let c = mask.get(i64::from(x), i64::from(y));
            sx += c * (x as f32 + 0.5 + pos.0 as f32);
            sy += c * (y as f32 + 0.5 + pos.1 as f32);
            s += c;
        }
    }
    (sx / s, sy / s)
}

#[test]
fn the_builtin_font_parses_and_has_sane_metrics() {
    let m = font().metrics(20.0).unwrap();
    assert!(m.ascent > 10.0 && m.ascent < 25.0, "{m:?}");
    assert!(m.descent > 1.0 && m.descent < 10.0, "{m:?}");
    assert!(m.line_height >= m.ascent + m.descent, "{m:?}");
    assert!(Font::from_bytes(BUILTIN_FONT_BYTES.to_vec()).is_ok());
    assert!(matches!(
        Font::from_bytes(b"not a font".to_vec()),
        Err(TextError::BadFont(_))
    ));
}

#[test]
fn width_grows_with_the_text_and_the_size() {
    let style = TextStyle::new(16.0);
    let mut last = 0.0;
    for n in 1..12 {
        let w = font().layout(&"8".repeat(n), &style).unwrap().width;
        assert!(w > last, "{n}: {w} after {last}");
        last = w;
    }
    let small = font().layout("slerp", &TextStyle::new(10.0)).unwrap();
    let big = font().layout("slerp", &TextStyle::new(40.0)).unwrap();
    assert!((big.width / small.width - 4.0).abs() < 0.01);
    assert!((big.height / small.height - 4.0).abs() < 0.01);
}

#[test]
fn lines_stack_and_the_widest_sets_the_width() {
    let style = TextStyle::new(16.0);
    let one = font().layout("matrix lerp", &style).unwrap();
    let two = font().layout("Euler\nmatrix lerp", &style).unwrap();
    let crlf = font().layout("Euler\r\nmatrix lerp", &style).unwrap();
    assert_eq!(two.lines, 2);
    assert_eq!(two.width, one.width);
    assert!((two.height - one.height - one.line_height).abs() < 1e-4);
    assert_eq!(crlf.width, two.width);
    assert_eq!(crlf.glyph_count(), two.glyph_count());
    let spaced = font()
        .layout(
            "a\nb",
            &TextStyle {
                line_spacing: 2.0,
                ..style
            },
        )
        .unwrap();
    assert!((spaced.line_height - 2.0 * one.line_height).abs() < 1e-4);
}

#[test]
fn ink_lies_inside_the_layout_box() {
    for text in [
        "Euler",
        "slerp",
        "matrix lerp",
        "frame 0042",
        "t = 1.25 s",
        "HOH\nxyz",
    ] {
        let r = render(text, TextStyle::new(24.0));
        let (x0, y0, x1, y1) = r.ink.unwrap();
        let l = &r.layout;
        // Side bearings keep ink within the advance; a pixel of antialiasing either way.
        assert!(x0 >= -1 && y0 >= -1, "{text}: {:?}", r.ink);
        assert!(
            x1 as f32 <= l.width + 1.0,
            "{text}: {:?} {}",
            r.ink,
            l.width
        );
        assert!(
            y1 as f32 <= l.height + 1.0,
            "{text}: {:?} {}",
            r.ink,
            l.height
        );
        assert_eq!(r.fill.ink_bounds().is_some(), !r.is_blank());
    }
}

#[test]
fn centring_puts_the_ink_centre_on_the_anchor() {
    let mut image = RgbaImage::new(200, 100);
    for text in ["O", "HOH", "808", "+"] {
        let r = render(text, TextStyle::new(30.0));
        let at = (100.3, 50.6);
        let pos = r.place_ink(at, Anchor::Center);
        let (cx, cy) = ink_centre(&r.fill, pos);
        assert!(
            (cx - at.0).abs() <= 1.0 && (cy - at.1).abs() <= 1.0,
            "{text}: ({cx}, {cy})"
        );
        // By the layout box, horizontally: symmetric letters are centred there too.
        let pos = r.place(at, Anchor::Center);
        let (cx, _) = ink_centre(&r.fill, pos);
        assert!((cx - at.0).abs() <= 1.0, "{text}: {cx}");
        r.draw_rgba8(&mut image, pos, Rgba([255; 4]), Rgba([0, 0, 0, 255]));
    }
    // Bottom centre: the box's bottom edge on the point, centred across it.
    let r = render("slerp", TextStyle::new(20.0));
    let pos = r.place((50.0, 80.0), Anchor::Bottom);
    let box_left = pos.0 - r.left;
    let box_top = pos.1 - r.top;
    assert!((box_left as f32 + r.layout.width / 2.0 - 50.0).abs() <= 0.5);
    assert!((box_top as f32 + r.layout.height - 80.0).abs() <= 0.5);
}

#[test]
fn every_anchor_lands_the_box_on_the_point() {
    let r = render("Euler", TextStyle::new(18.0).with_outline(2.0));
    for anchor in Anchor::ALL {
        let (fx, fy) = anchor.fractions();
        let pos = r.place((40.0, 30.0), anchor);
        let bx = (pos.0 - r.left) as f32 + fx * r.layout.width;
        let by = (pos.1 - r.top) as f32 + fy * r.layout.height;
        assert!(
            (bx - 40.0).abs() <= 0.5 && (by - 30.0).abs() <= 0.5,
            "{anchor:?}"
        );
    }
}

#[test]
fn the_outline_contains_the_ink_and_reaches_its_radius() {
    let r = render("slerp", TextStyle::new(20.0).with_outline(2.0));
    let o = r.outline.as_ref().unwrap();
    assert_eq!((o.width, o.height), (r.fill.width, r.fill.height));
    for (f, o) in r.fill.coverage.iter().zip(&o.coverage) {
        assert!(o >= f);
    }
    let (fx0, fy0, fx1, fy1) = r.fill.ink_bounds().unwrap();
    let (ox0, oy0, ox1, oy1) = o.ink_bounds().unwrap();
    for (grow, what) in [
        (fx0 - ox0, "left"),
        (fy0 - oy0, "top"),
        (ox1 - fx1, "right"),
        (oy1 - fy1, "bottom"),
    ] {
        assert!((2..=3).contains(&grow), "{what}: {grow}");
    }
    // An opaque outline pixel one pixel outside the ink.
    let covered = r.fill.coverage.iter().filter(|&&c| c > 0.0).count();
    let solid = o.coverage.iter().filter(|&&c| c >= 1.0).count();
    assert!(solid > covered, "{solid} {covered}");
    assert!(render("x", TextStyle::new(12.0)).outline.is_none());
}

#[test]
fn white_text_with_an_outline_reads_on_white_and_on_black() {
    for background in [0u8, 255] {
        let mut image =
            RgbaImage::from_pixel(80, 40, Rgba([background, background, background, 255]));
        let r = render("42", TextStyle::new(24.0).with_outline(1.5));
        let pos = r.place_ink((40.0, 20.0), Anchor::Center);
        r.draw_rgba8(
            &mut image,
            pos,
            Rgba([255, 255, 255, 255]),
            Rgba([0, 0, 0, 255]),
        );
        let whites = image.pixels().filter(|p| p[0] == 255).count();
        let blacks = image.pixels().filter(|p| p[0] == 0).count();
        assert!(
            whites > 20 && blacks > 20,
            "on {background}: {whites} {blacks}"
        );
        assert!(image.pixels().all(|p| p[3] == 255));
    }
}

#[test]
fn compositing_is_over_with_coverage_as_alpha() {
    // Half-covered white over black: 128 (sRGB-space blend); over transparent: the colour
    // itself at half alpha.
    assert_eq!(
        over_rgba8(Rgba([255, 255, 255, 255]), 0.5, Rgba([0, 0, 0, 255])),
        Rgba([128, 128, 128, 255])
    );
    assert_eq!(
        over_rgba8(Rgba([200, 100, 50, 255]), 0.5, Rgba([0, 0, 0, 0])),
        Rgba([200, 100, 50, 128])
    );
    assert_eq!(
        over_rgba8(Rgba([1, 2, 3, 255]), 0.0, Rgba([9, 9, 9, 9])),
        Rgba([9, 9, 9, 9])
    );
    // Linear: premultiplied over, the outline under the fill.
    let r = render("I", TextStyle::new(30.0).with_outline(1.0));
    let (w, h) = (40u32, 40u32);
    let mut pixels = vec![Vec4::new(0.2, 0.4, 0.6, 1.0); (w * h) as usize];
    let pos = r.place_ink((20.0, 20.0), Anchor::Center);
    r.draw_linear(
        &mut pixels,
        w,
        pos,
        Vec4::ONE,
        Vec4::new(0.0, 0.0, 0.0, 1.0),
    );
    let centre = pixels[(20 * w + 20) as usize];
    assert!((centre - Vec4::ONE).abs().max_element() < 1e-6, "{centre}");
    assert!(
        pixels.iter().any(|p| p.x == 0.0 && p.w == 1.0),
        "some pure outline"
    );
    assert!(
        pixels
            .iter()
            .all(|p| (p.w - 1.0).abs() < 1e-6 && p.x <= 1.0)
    );
    assert_eq!(pixels[0], Vec4::new(0.2, 0.4, 0.6, 1.0));
}

#[test]
fn clipping_at_and_beyond_the_edges_never_panics() {
    let r = render("matrix lerp\nEuler", TextStyle::new(20.0).with_outline(2.0));
    let (gw, gh) = (r.fill.width as i32, r.fill.height as i32);
    let mut image = RgbaImage::new(30, 20);
    let mut pixels = vec![Vec4::ZERO; 30 * 20];
    for pos in [
        (-gw / 2, -gh / 2),
        (25, 15),
        (-gw, 0),
        (30, 0),
        (0, 20),
        (i32::MIN, i32::MIN),
        (i32::MAX, i32::MAX),
        (i32::MIN, 5),
    ] {
        r.draw_rgba8(&mut image, pos, Rgba([255; 4]), Rgba([0, 0, 0, 255]));
        r.draw_linear(&mut pixels, 30, pos, Vec4::ONE, Vec4::W);
    }
    // Fully outside draws nothing; partly inside draws only the inside.
    let mut clean = RgbaImage::new(30, 20);
    r.draw_rgba8(&mut clean, (30, 20), Rgba([255; 4]), Rgba([0, 0, 0, 255]));
    r.draw_rgba8(&mut clean, (-gw, -gh), Rgba([255; 4]), Rgba([0, 0, 0, 255]));
    assert!(clean.pixels().all(|p| p.0 == [0; 4]));
    let inside: Vec<_> = r.fill.clipped((-5, -5), 30, 20).collect();
    assert!(!inside.is_empty());
    assert!(inside.iter().all(|&(x, y, _)| x < 30 && y < 20));
    // Degenerate targets.
    r.draw_linear(&mut [], 0, (0, 0), Vec4::ONE, Vec4::W);
    r.draw_rgba8(
        &mut RgbaImage::new(0, 0),
        (0, 0),
        Rgba([255; 4]),
        Rgba([0; 4]),
    );
    let _ = r.place((f32::NAN, f32::INFINITY), Anchor::Center);
    let _ = r.place_ink((-1e30, 1e30), Anchor::BottomRight);
}

#[test]
fn rendering_is_deterministic_and_translation_invariant() {
    let style = TextStyle::new(17.5).with_outline(1.5);
    let a = render("frame 0123 · t = 5.125 s", style);
    let b = render("frame 0123 · t = 5.125 s", style);
    assert_eq!(a.fill, b.fill);
    assert_eq!(a.outline, b.outline);
    // From other threads too.
    let c = std::thread::spawn(move || render("frame 0123 · t = 5.125 s", style))
        .join()
        .unwrap();
    assert_eq!(a.fill, c.fill);
    // Placing at fractional points rounds to whole pixels: the same masks, moved.
    let p = a.place((10.2, 10.2), Anchor::TopLeft);
    let q = a.place((13.2, 11.2), Anchor::TopLeft);
    assert_eq!((q.0 - p.0, q.1 - p.1), (3, 1));
}

#[test]
fn empty_and_blank_text_draw_nothing() {
    for text in ["", " ", "\n\n", "\t", "\u{7}"] {
        let r = render(text, TextStyle::new(20.0).with_outline(2.0));
        assert!(r.is_blank(), "{text:?}");
        assert_eq!((r.fill.width, r.fill.height), (0, 0));
        let mut image = RgbaImage::new(10, 10);
        let pos = r.place((5.0, 5.0), Anchor::Center);
        r.draw_rgba8(&mut image, pos, Rgba([255; 4]), Rgba([0, 0, 0, 255]));
        assert!(image.pixels().all(|p| p.0 == [0; 4]));
        let pos = r.place_ink((5.0, 5.0), Anchor::Center);
        r.draw_rgba8(&mut image, pos, Rgba([255; 4]), Rgba([0, 0, 0, 255]));
        assert!(image.pixels().all(|p| p.0 == [0; 4]));
    }
    let empty = font().layout("", &TextStyle::new(20.0)).unwrap();
    assert_eq!((empty.width, empty.lines), (0.0, 1));
    assert!(empty.height > 0.0);
}

#[test]
fn unknown_glyphs_draw_the_fonts_box() {
    // A private-use character: no glyph, so .notdef (a box) is drawn in its place.
    let r = render("\u{e000}", TextStyle::new(20.0));
    assert!(!r.is_blank());
    assert!(r.layout.width > 0.0);
    // Any string at all, including combining marks and emoji, renders.
    for text in ["e\u{301}", "🦀 ok", "\u{10ffff}", "é ü ° ±", "αβγ"] {
        render(text, TextStyle::new(12.0));
    }
}

#[test]
fn bad_sizes_and_huge_text_are_errors() {
    for size in [0.0, 0.5, -3.0, f32::NAN, f32::INFINITY, 5000.0] {
        assert!(matches!(
            font().render("x", &TextStyle::new(size)),
            Err(TextError::BadSize(_))
        ));
    }
    for outline in [-1.0, f32::NAN, 100.0] {
        assert!(matches!(
            font().render("x", &TextStyle::new(10.0).with_outline(outline)),
            Err(TextError::BadOutline(_))
        ));
    }
    let spacing = TextStyle {
        line_spacing: 0.0,
        ..TextStyle::new(10.0)
    };
    assert!(matches!(
        font().layout("x", &spacing),
        Err(TextError::BadLineSpacing(_))
    ));
    let long = "m".repeat(MAX_TEXT_CHARS + 1);
    assert!(matches!(
        font().layout(&long, &TextStyle::new(10.0)),
        Err(TextError::TooLong(_))
    ));
    // 2000 characters at the largest size: refused before the mask is allocated.
    let wide = "M".repeat(2000);
    let err = font()
        .render(&wide, &TextStyle::new(MAX_TEXT_SIZE))
        .unwrap_err();
    assert!(matches!(err, TextError::TooLarge { .. }), "{err}");
    // The largest size itself, for one letter, renders.
    let r = render("g", TextStyle::new(MAX_TEXT_SIZE).with_outline(MAX_OUTLINE));
    assert!(r.fill.height as f32 > 0.5 * MAX_TEXT_SIZE);
}

#[test]
fn turned_text_reads_upwards_with_its_box_turned() {
    let r = render("deg/s", TextStyle::new(16.0).with_outline(1.0));
    let t = r.rotated_ccw();
    assert_eq!((t.fill.width, t.fill.height), (r.fill.height, r.fill.width));
    assert_eq!(
        (t.layout.width, t.layout.height),
        (r.layout.height, r.layout.width)
    );
    let (x0, y0, x1, y1) = t.ink.unwrap();
    let (fx0, fy0, fx1, fy1) = t.fill.ink_bounds().unwrap();
    assert_eq!(
        (x0, y0, x1, y1),
        (
            fx0 as i32 + t.left,
            fy0 as i32 + t.top,
            fx1 as i32 + t.left,
            fy1 as i32 + t.top
        )
    );
    // The first letter ("d") ends up at the bottom.
    let d = render("d", TextStyle::new(16.0));
    let d_width = d.ink.unwrap().2;
    let bottom_rows = (t.fill.height as i64 - d_width as i64 - 1).max(0);
    let below: f32 = (bottom_rows..i64::from(t.fill.height))
        .flat_map(|y| (0..i64::from(t.fill.width)).map(move |x| (x, y)))
        .map(|(x, y)| t.fill.get(x, y))
        .sum();
    assert!(below > 1.0);
    let pos = t.place_ink((10.0, 40.0), Anchor::Center);
    let (cx, cy) = ink_centre(&t.fill, pos);
    let (ix0, iy0, ix1, iy1) = t.ink.unwrap();
    let (w, h) = ((ix1 - ix0) as f32, (iy1 - iy0) as f32);
    assert!((cx - 10.0).abs() < w / 2.0 && (cy - 40.0).abs() < h / 2.0);
}
