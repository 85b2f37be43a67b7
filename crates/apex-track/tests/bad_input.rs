//! Bad input: every rule of the readers gives an error naming the file and
//! line, never a panic.

use apex_track::{TrackError, load};
use std::path::PathBuf;

/// Writes `text` into a fresh file of a per-process temp directory.
fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("apex-track-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("temp file");
    path
}

/// The error message of loading `text` as `name`, with the directory
/// stripped so that expectations read `name:line: ...`.
fn error(name: &str, text: &str) -> (String, TrackError) {
    let path = file(name, text);
    let err = load(&path).expect_err("bad input must fail");
    let msg = err
        .to_string()
        .replace(&format!("{}/", path.parent().unwrap().display()), "");
    (msg, err)
}

fn expect(name: &str, text: &str, want: &[&str]) {
    let (msg, _) = error(name, text);
    for w in want {
        assert!(msg.contains(w), "{name}: `{msg}` lacks `{w}`");
    }
}

/// A valid centreline: 40 points on a circle of radius 50 m (line 1 is the
/// header, point i is on line i + 2).
fn circle_rows() -> Vec<String> {
    (0..40)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 40.0;
            format!("{:.6},{:.6},5.0,6.0", 50.0 * a.cos(), 50.0 * a.sin())
        })
        .collect()
}

fn centreline(rows: &[String]) -> String {
    format!("# x_m,y_m,w_tr_right_m,w_tr_left_m\n{}\n", rows.join("\n"))
}

#[test]
fn the_valid_fixtures_load() {
    let path = file("ok.csv", &centreline(&circle_rows()));
    let t = load(&path).unwrap();
    assert!((t.length() - 2.0 * std::f64::consts::PI * 50.0).abs() < 0.5);
    let path = file(
        "ok.kappa.csv",
        "# length_m = 100\ns_m,kappa_radpm,w_left_m,w_right_m\n0,0.06283185307179587,5,5\n50,0.06283185307179587,5,5\n",
    );
    assert!(load(&path).is_ok());
}

#[test]
fn centreline_header() {
    let rows = circle_rows();
    expect(
        "noheader.csv",
        &format!("{}\n", rows.join("\n")),
        &[
            "noheader.csv:1: expected the header `# x_m,y_m,w_tr_right_m,w_tr_left_m`, found `50.000000,0.000000,5.0,6.0`",
        ],
    );
    let text = centreline(&rows).replace("w_tr_right_m,w_tr_left_m", "w_left,w_right");
    expect(
        "wrongheader.csv",
        &text,
        &[
            "wrongheader.csv:1: expected the header",
            "found `# x_m,y_m,w_left,w_right`",
        ],
    );
    expect("empty.csv", "\n\n", &["empty.csv: the file is empty"]);
    expect(
        "unknown.csv",
        "hello\nworld\n",
        &["unknown.csv:1: unknown track format", "found `hello`"],
    );
}

#[test]
fn centreline_fields() {
    let mut rows = circle_rows();
    rows[3] = "1.0,abc,5,6".into();
    expect(
        "text.csv",
        &centreline(&rows),
        &["text.csv:5: y_m = `abc` is not a finite number"],
    );
    for bad in ["NaN", "inf", "-inf"] {
        let mut rows = circle_rows();
        rows[6] = format!("{bad},1.0,5,6");
        expect(
            "nan.csv",
            &centreline(&rows),
            &[&format!("nan.csv:8: x_m = `{bad}` is not a finite number")],
        );
    }
    let mut rows = circle_rows();
    rows[10] = "1.0,2.0,5".into();
    expect(
        "fields.csv",
        &centreline(&rows),
        &["fields.csv:12: expected 4 comma-separated fields, found 3"],
    );
    let mut rows = circle_rows();
    rows[0] = "50,0,5,6,7".into();
    expect(
        "fields5.csv",
        &centreline(&rows),
        &["fields5.csv:2: expected 4 comma-separated fields, found 5"],
    );
}

#[test]
fn centreline_widths() {
    let mut rows = circle_rows();
    rows[4] = rows[4].replace(",5.0,6.0", ",-1.0,6.0");
    expect(
        "neg.csv",
        &centreline(&rows),
        &["neg.csv:6: w_tr_right_m = -1 must be positive"],
    );
    let mut rows = circle_rows();
    rows[9] = rows[9].replace(",5.0,6.0", ",5.0,0");
    expect(
        "zero.csv",
        &centreline(&rows),
        &["zero.csv:11: w_tr_left_m = 0 must be positive"],
    );
}

#[test]
fn centreline_geometry() {
    let rows = circle_rows();
    expect(
        "few.csv",
        &centreline(&rows[..9]),
        &["few.csv: only 9 points; a closed track needs at least 10"],
    );
    let mut dup = rows.clone();
    dup.insert(8, rows[7].clone());
    expect(
        "dup.csv",
        &centreline(&dup),
        &["dup.csv:10: point (", "repeats the point of line 9"],
    );
    let mut closed = rows.clone();
    closed.push(rows[0].clone());
    expect(
        "repeat.csv",
        &centreline(&closed),
        &[
            "repeat.csv:42:",
            "repeats the point of line 2",
            "drop the last row",
        ],
    );
    // Half a circle: the last point is 100 m from the first, spacing 7.9 m.
    expect(
        "open.csv",
        &centreline(&rows[..21]),
        &[
            "open.csv:22: the loop is open: the last point is 100.0 m from the first (line 2)",
            "typical point spacing is 7.85 m",
        ],
    );
}

const HEADER: &str = "s_m,kappa_radpm,w_left_m,w_right_m";

fn profile(rows: &[&str]) -> String {
    format!(
        "# length_m = 100\n# a comment\n{HEADER}\n{}\n",
        rows.join("\n")
    )
}

const K: &str = "0.06283185307179587";

#[test]
fn profile_rows() {
    let ok = |s: &str| format!("{s},{K},5,5");
    let (a, b, c, d) = (ok("0"), ok("40"), ok("85.0"), ok("80.2"));
    expect(
        "order.kappa.csv",
        &profile(&[&a, &b, &c, &d]),
        &["order.kappa.csv:7: s_m = 80.2 is not greater than the previous row's 85"],
    );
    let same = ok("40");
    expect(
        "same.kappa.csv",
        &profile(&[&a, &b, &same]),
        &["same.kappa.csv:6: s_m = 40 is not greater than the previous row's 40"],
    );
    expect(
        "start.kappa.csv",
        &profile(&[&ok("1.5"), &b]),
        &["start.kappa.csv:4: the first row must be at s_m = 0, found 1.5"],
    );
    expect(
        "atl.kappa.csv",
        &profile(&[&a, &b, &ok("100")]),
        &["atl.kappa.csv:6: s_m = 100 is not less than the lap length 100"],
    );
    expect(
        "beyond.kappa.csv",
        &profile(&[&a, &ok("120")]),
        &["beyond.kappa.csv:5: s_m = 120 is not less than the lap length 100"],
    );
    expect(
        "nan.kappa.csv",
        &profile(&[&a, "50,NaN,5,5"]),
        &["nan.kappa.csv:5: kappa_radpm = `NaN` is not a finite number"],
    );
    expect(
        "width.kappa.csv",
        &profile(&[&a, "50,0.06,5,-2"]),
        &["width.kappa.csv:5: w_right_m = -2 must be positive"],
    );
    expect(
        "count.kappa.csv",
        &profile(&[&a, "50,0.06,5"]),
        &["count.kappa.csv:5: expected 4 comma-separated fields, found 3"],
    );
    expect(
        "norows.kappa.csv",
        &profile(&[]),
        &["norows.kappa.csv: only 0 points"],
    );
    expect(
        "late.kappa.csv",
        &profile(&[&a, "# late", &b]),
        &["late.kappa.csv:5: comment lines are only allowed before the header"],
    );
}

#[test]
fn profile_header_and_length() {
    let row = format!("0,{K},5,5");
    expect(
        "nolength.kappa.csv",
        &format!("# hello\n{HEADER}\n{row}\n"),
        &["nolength.kappa.csv: no `# length_m = <L>` comment line before the header"],
    );
    expect(
        "badlength.kappa.csv",
        &format!("# length_m = abc\n{HEADER}\n{row}\n"),
        &["badlength.kappa.csv:1: length_m = `abc` is not a finite number"],
    );
    expect(
        "neglength.kappa.csv",
        &format!("# length_m = -5\n{HEADER}\n{row}\n"),
        &["neglength.kappa.csv:1: the lap length -5 must be positive"],
    );
    expect(
        "hdr.kappa.csv",
        &format!("# length_m = 100\ns_m,kappa,w_left_m,w_right_m\n{row}\n"),
        &[
            "hdr.kappa.csv:2: expected the header `s_m,kappa_radpm,w_left_m,w_right_m`, found `s_m,kappa,w_left_m,w_right_m`",
        ],
    );
    expect(
        "nohdr.kappa.csv",
        "# length_m = 100\n",
        &[
            "nohdr.kappa.csv:2: expected the header",
            "found `end of file`",
        ],
    );
}

#[test]
fn profile_that_is_not_a_loop() {
    // Constant curvature 2 pi / 100 over 150 m: 540 degrees.
    let text = format!("# length_m = 150\n{HEADER}\n0,{K},5,5\n");
    expect(
        "turns.kappa.csv",
        &text,
        &[
            "turns.kappa.csv: the total heading change 9.424778 rad (540.000 deg) is not a whole turn",
        ],
    );
    // No curvature at all: heading change 0 would be a figure-of-eight,
    // but the end is a lap length away from the start.
    expect(
        "flat.kappa.csv",
        &format!("# length_m = 150\n{HEADER}\n0,0,5,5\n"),
        &["flat.kappa.csv: integrating the curvature ends 150.00 m from the start"],
    );
    // A full turn on the first 100 m, then 100 m of straight: the heading
    // closes but the end lies ~100 m from the start.
    let text = format!("# length_m = 200\n{HEADER}\n0,{K},5,5\n99,{K},5,5\n100,0,5,5\n199,0,5,5\n");
    expect(
        "gap.kappa.csv",
        &text,
        &[
            "gap.kappa.csv: integrating the curvature ends",
            "from the start, more than 4.00 m (2% of the lap length)",
        ],
    );
}

#[test]
fn xml_errors() {
    let good = "<circuit format=\"discrete\" type=\"closed\">\n<header><track_length>100</track_length></header>\n<data number_of_points=\"3\">\n<arclength>0, 30, 60</arclength>\n<centerline><x>0,1,2</x><y>0,0,0</y></centerline>\n<yaw_dot>0.0628, 0.0628, 0.0628</yaw_dot>\n<nl>5,5,5</nl>\n<nr>5,5,5</nr>\n</data>\n</circuit>\n";
    let fix = good.replace("0.0628", "-0.06283185307179587");
    assert!(
        load(&file("ok.xml", &fix)).is_ok(),
        "{:?}",
        load(&file("ok.xml", &fix)).err()
    );
    expect(
        "count.xml",
        &fix.replace("<nl>5,5,5</nl>", "<nl>5,5</nl>"),
        &["count.xml:7: <nl> has 2 values, but number_of_points is 3"],
    );
    expect(
        "num.xml",
        &fix.replace("<nr>5,5,5</nr>", "<nr>5,x,5</nr>"),
        &["num.xml:8: <nr>[1] = `x` is not a finite number"],
    );
    expect(
        "width.xml",
        &fix.replace("<nr>5,5,5</nr>", "<nr>5,-1,5</nr>"),
        &["width.xml:4: <nr> = -1 must be positive"],
    );
    expect(
        "open.xml",
        &fix.replace("type=\"closed\"", "type=\"open\""),
        &["open.xml:1: <circuit type=\"open\">"],
    );
    expect(
        "tag.xml",
        &fix.replace("</data>", "</dta>"),
        &["tag.xml:9: closing tag </dta> does not match <data> of line 3"],
    );
    expect(
        "missing.xml",
        &fix.replace("<nl>5,5,5</nl>\n", ""),
        &["missing.xml:3: missing <data>/nl"],
    );
    expect(
        "order.xml",
        &fix.replace("0, 30, 60", "0, 30, 20"),
        &["order.xml:4: <arclength>: 20 is not greater than the previous value 30"],
    );
}

#[test]
fn io_error_names_the_path() {
    let err = load(std::path::Path::new("/nonexistent/track.csv")).unwrap_err();
    assert!(matches!(err, TrackError::Io { .. }));
    assert!(
        err.to_string()
            .starts_with("/nonexistent/track.csv: cannot read"),
        "{err}"
    );
}

/// Fuzzing regressions (docs/fuzzing.md, target `profile_csv`): a
/// curvature or a lap length so large that integrating the heading would
/// take forever is an error at once, naming the file.
#[test]
fn absurd_curvature_is_rejected_quickly() {
    let start = std::time::Instant::now();
    for (name, text) in [
        (
            "huge-kappa.kappa.csv",
            "# length_m = 100\ns_m,kappa_radpm,w_left_m,w_right_m\n0,0,6,6\n50,1e300,6,6\n",
        ),
        (
            "huge-length.kappa.csv",
            "# length_m = 1e300\ns_m,kappa_radpm,w_left_m,w_right_m\n0,0.01,6,6\n",
        ),
        // The shape of the fuzzer's input: a stray 3049 1/m row in a
        // 1.7 km profile, then a row lost (5 km of 720 1/m).
        (
            "stray-row.kappa.csv",
            "# length_m = 5247.2\ns_m,kappa_radpm,w_left_m,w_right_m\n0,0.0002,7.3,7.6\n5.2,720.0003,7.3,6\n",
        ),
    ] {
        expect(
            name,
            text,
            &[name, "turns the heading through", "rad in all"],
        );
    }
    assert!(start.elapsed().as_secs() < 5, "{:?}", start.elapsed());
}
