//! The golden check's report, for people and for CI systems: `report.html` (per test a row per
//! frame; for frames that do not pass, golden / new / difference side by side with the
//! max-error pixel marked; the max error against the frame number as a small plot),
//! `report.json` (the same numbers), and `junit.xml` (a test suite per golden test, a test case
//! per frame, so that CI systems list them). Image links are relative: the report folder can be
//! uploaded as a CI artifact as it is.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::json;

use super::check::{CheckResult, FrameOutcome, FrameResult, TestResult};
use super::{GoldenError, Verdict};

/// The files a report consists of.
#[derive(Debug, Clone)]
pub struct ReportFiles {
    pub html: PathBuf,
    pub json: PathBuf,
    pub junit: PathBuf,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

fn relative(path: &Path, dir: &Path) -> String {
    path.strip_prefix(dir)
        .unwrap_or(path)
        .to_string_lossy()
        .replace('\\', "/")
}

fn write(path: &Path, text: &str) -> Result<(), GoldenError> {
    crate::output::image::write_bytes_atomically(path, text.as_bytes()).map_err(GoldenError::Image)
}

/// Writes the three report files into `dir` (which holds the check's new renders).
pub fn write_report(result: &CheckResult, dir: &Path) -> Result<ReportFiles, GoldenError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        GoldenError::Usage(format!(
            "cannot create the report folder {}: {e}",
            dir.display()
        ))
    })?;
    let files = ReportFiles {
        html: dir.join("report.html"),
        json: dir.join("report.json"),
        junit: dir.join("junit.xml"),
    };
    write(&files.html, &html(result, dir))?;
    let json = serde_json::to_string_pretty(&json_report(result, dir))
        .map_err(|e| GoldenError::Usage(e.to_string()))?;
    write(&files.json, &json)?;
    write(&files.junit, &junit(result))?;
    Ok(files)
}

fn frame_json(f: &FrameResult, dir: &Path) -> serde_json::Value {
    let mut v = json!({
        "frame": f.frame,
        "verdict": f.verdict().name(),
        "summary": f.summary(),
        "golden": f.golden.to_string_lossy(),
        "new": f.new.as_ref().map(|p| relative(p, dir)),
        "diff": f.diff.as_ref().map(|p| relative(p, dir)),
        "stale": f.stale,
    });
    if let FrameOutcome::Compared(c) = &f.outcome {
        let finite = |x: f64| {
            if x.is_finite() {
                json!(x)
            } else {
                json!(x.to_string())
            }
        };
        v["metrics"] = json!({
            "width": c.width,
            "height": c.height,
            "mean_error": finite(c.mean_error),
            "rms": finite(c.rms),
            "psnr": finite(c.psnr),
            "max_error": finite(c.max_error as f64),
            "max_at": c.max_at.map(|(x, y, ch)| json!({"x": x, "y": y, "channel": super::channel_name(ch)})),
            "golden_value": finite(c.golden_value as f64),
            "new_value": finite(c.actual_value as f64),
            "warn_pixels": c.warn_pixels,
            "fail_pixels": c.fail_pixels,
            "non_finite": c.non_finite,
            "reason": c.reason,
        });
    }
    v
}

fn json_report(result: &CheckResult, dir: &Path) -> serde_json::Value {
    json!({
        "manifest": result.manifest.to_string_lossy(),
        "verdict": result.verdict().name(),
        "seconds": result.elapsed.as_secs_f64(),
        "tests": result.tests.iter().map(|t| json!({
            "name": t.name,
            "scene": t.scene.to_string_lossy(),
            "verdict": t.verdict().name(),
            "seconds": t.elapsed.as_secs_f64(),
            "frames": t.frames.iter().map(|f| frame_json(f, dir)).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

fn junit(result: &CheckResult) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let total: usize = result.tests.iter().map(|t| t.frames.len()).sum();
    let failures: usize = result
        .tests
        .iter()
        .flat_map(|t| &t.frames)
        .filter(|f| f.verdict() == Verdict::Failure)
        .count();
    let _ = writeln!(
        s,
        "<testsuites name=\"inbetween golden\" tests=\"{total}\" failures=\"{failures}\" time=\"{:.3}\">",
        result.elapsed.as_secs_f64()
    );
    for t in &result.tests {
        let fails = t
            .frames
            .iter()
            .filter(|f| f.verdict() == Verdict::Failure)
            .count();
        let _ = writeln!(
            s,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{fails}\" time=\"{:.3}\">",
            escape(&t.name),
            t.frames.len(),
            t.elapsed.as_secs_f64()
        );
        for f in &t.frames {
            let _ = write!(
                s,
                "    <testcase classname=\"golden.{}\" name=\"frame_{:04}\"",
                escape(&t.name),
                f.frame
            );
            let summary = escape(&f.summary());
            match f.verdict() {
                Verdict::Failure => {
                    let _ = writeln!(
                        s,
                        ">\n      <failure message=\"{summary}\">{summary}</failure>\n    </testcase>"
                    );
                }
                Verdict::Warning => {
                    let _ = writeln!(
                        s,
                        ">\n      <system-out>{summary}</system-out>\n    </testcase>"
                    );
                }
                Verdict::Pass => {
                    let _ = writeln!(s, "/>");
                }
            }
        }
        s.push_str("  </testsuite>\n");
    }
    s.push_str("</testsuites>\n");
    s
}

/// The max error against the frame number, with the fail threshold, as a small SVG.
fn plot(t: &TestResult, fail: f32) -> String {
    let points: Vec<(u64, f64)> = t
        .frames
        .iter()
        .map(|f| match &f.outcome {
            FrameOutcome::Compared(c) if c.max_error.is_finite() => (f.frame, c.max_error as f64),
            _ => (f.frame, 1.0),
        })
        .collect();
    let (w, h, pad) = (320.0, 90.0, 18.0);
    let first = points.first().map_or(0, |p| p.0) as f64;
    let last = points.last().map_or(1, |p| p.0) as f64;
    let span = (last - first).max(1.0);
    let top = points
        .iter()
        .map(|p| p.1)
        .fold(fail as f64 * 2.0, f64::max)
        .max(1e-6);
    let x = |f: f64| pad + (f - first) / span * (w - 2.0 * pad);
    let y = |e: f64| h - pad - (e / top).min(1.0) * (h - 2.0 * pad);
    let mut s =
        format!("<svg class=\"plot\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">");
    let _ = write!(
        s,
        "<line x1=\"{pad}\" x2=\"{}\" y1=\"{fy}\" y2=\"{fy}\" stroke=\"#c33\" stroke-dasharray=\"4 3\"/><text x=\"{}\" y=\"{}\" font-size=\"9\" fill=\"#c33\">fail {fail}</text>",
        w - pad,
        w - pad - 48.0,
        y(fail as f64) - 3.0,
        fy = y(fail as f64)
    );
    let line: Vec<String> = points
        .iter()
        .map(|&(f, e)| format!("{:.1},{:.1}", x(f as f64), y(e)))
        .collect();
    let _ = write!(
        s,
        "<polyline fill=\"none\" stroke=\"#246\" points=\"{}\"/>",
        line.join(" ")
    );
    for &(f, e) in &points {
        let _ = write!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2.5\" fill=\"#246\"><title>frame {f}: max error {e}</title></circle>",
            x(f as f64),
            y(e)
        );
    }
    let _ = write!(
        s,
        "<text x=\"{pad}\" y=\"{}\" font-size=\"9\">frame {first}</text><text x=\"{}\" y=\"{}\" font-size=\"9\">{last}</text><text x=\"2\" y=\"10\" font-size=\"9\">max error (top {top:.3})</text></svg>",
        h - 4.0,
        w - pad - 12.0,
        h - 4.0
    );
    s
}

fn picture(label: &str, path: Option<&PathBuf>, dir: &Path, mark: Option<(f64, f64)>) -> String {
    let Some(p) = path else {
        return format!(
            "<figure><div class=\"none\">no {label}</div><figcaption>{label}</figcaption></figure>"
        );
    };
    let marker = mark.map_or(String::new(), |(x, y)| {
        format!("<span class=\"mark\" style=\"left:{x:.3}%;top:{y:.3}%\"></span>")
    });
    format!(
        "<figure><div class=\"pic\"><img src=\"{}\" alt=\"{label}\">{marker}</div><figcaption>{label}</figcaption></figure>",
        escape(&relative(p, dir))
    )
}

fn html(result: &CheckResult, dir: &Path) -> String {
    let mut s = String::new();
    let verdict = result.verdict();
    let _ = write!(
        s,
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>inbetween golden check: {v}</title><style>\
body{{font-family:system-ui,sans-serif;margin:1.5em;color:#222}} table{{border-collapse:collapse;margin:.5em 0 1.5em}}\
td,th{{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}}\
.PASS{{color:#272}} .WARNING{{color:#a60}} .FAILURE{{color:#c22;font-weight:bold}}\
figure{{display:inline-block;margin:.3em}} .pic{{position:relative;display:inline-block}}\
.pic img{{width:320px;image-rendering:pixelated;display:block}}\
.mark{{position:absolute;width:14px;height:14px;margin:-8px 0 0 -8px;border:2px solid #f0f;border-radius:50%}}\
.none{{width:320px;height:60px;background:#eee}} .stale{{color:#a60}}</style></head><body>\n\
<h1>Golden check: <span class=\"{v}\">{v}</span></h1><p>{} ({:.1} s)</p>\n",
        escape(&result.manifest.to_string_lossy()),
        result.elapsed.as_secs_f64(),
        v = verdict.name(),
    );
    for t in &result.tests {
        let tv = t.verdict();
        let fail = t.fail;
        let _ = write!(
            s,
            "<h2>{} <span class=\"{tv}\">{tv}</span></h2><p>scene {}</p>{}\n<table><tr><th>frame</th><th>verdict</th><th>details</th></tr>\n",
            escape(&t.name),
            escape(&t.scene.to_string_lossy()),
            plot(t, fail),
        );
        for f in &t.frames {
            let v = f.verdict();
            let _ = write!(
                s,
                "<tr><td>{}</td><td class=\"{v}\">{v}</td><td>{}",
                f.frame,
                escape(&f.summary())
            );
            if let Some(st) = &f.stale {
                let _ = write!(s, "<div class=\"stale\">warning: {}</div>", escape(st));
            }
            if v != Verdict::Pass {
                let mark = match &f.outcome {
                    FrameOutcome::Compared(c) => c.max_at.map(|(x, y, _)| {
                        (
                            (x as f64 + 0.5) / c.width.max(1) as f64 * 100.0,
                            (y as f64 + 0.5) / c.height.max(1) as f64 * 100.0,
                        )
                    }),
                    _ => None,
                };
                s.push_str("<div>");
                s.push_str(&picture("golden", f.golden_copy.as_ref(), dir, mark));
                s.push_str(&picture("new", f.new.as_ref(), dir, mark));
                s.push_str(&picture("difference", f.diff.as_ref(), dir, mark));
                s.push_str("</div>");
            }
            s.push_str("</td></tr>\n");
        }
        s.push_str("</table>\n");
    }
    s.push_str("</body></html>\n");
    s
}
