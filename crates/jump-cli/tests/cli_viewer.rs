//! `viewer.html` in a real browser (Debian's chromium, headless), `jump view`, the sweep's
//! `index.html`, and `trajectory.sto` read back (by a parser here, and by the `opensim` Python
//! package where it is installed).
//!
//! Without chromium the browser test says so loudly and passes; with `JUMP_REQUIRE_CHROMIUM=1`
//! (set by `.ci/run`) it fails instead. `JUMP_CHROMIUM` names another browser binary.

pub mod common;

use common::{optimize_fish, read_csv, run, run_ok, TempDir};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A parsed STO table: column names and rows of numbers.
struct Table {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.columns));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// Parse an OpenSim Storage file, checking its header against its body.
fn read_sto(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).expect("reading trajectory.sto");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("trajectory"), "the table's name first");
    let mut header = BTreeMap::new();
    for line in lines.by_ref() {
        if line == "endheader" {
            break;
        }
        let (k, v) = line
            .split_once('=')
            .unwrap_or_else(|| panic!("header line {line:?} is not key=value"));
        header.insert(k.to_string(), v.to_string());
    }
    assert_eq!(header.get("version").map(String::as_str), Some("1"));
    assert_eq!(header.get("inDegrees").map(String::as_str), Some("no"));
    let columns: Vec<String> = lines
        .next()
        .expect("a column header")
        .split('\t')
        .map(String::from)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split('\t')
                .map(|f| f.parse::<f64>().unwrap_or_else(|e| panic!("{f:?}: {e}")))
                .collect()
        })
        .collect();
    assert_eq!(header["nRows"], rows.len().to_string(), "nRows");
    assert_eq!(header["nColumns"], columns.len().to_string(), "nColumns");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), columns.len(), "row {} has {} fields", i + 1, r.len());
    }
    Table { columns, rows }
}

fn assert_bits(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "{what}[{i}]: {x} != {y}");
    }
}

#[test]
fn trajectory_sto_holds_the_rollout_of_trajectory_csv() {
    let tmp = TempDir::new("viewer-sto");
    let out = tmp.join("run");
    optimize_fish(tmp.path(), &out, &[]);
    let csv = read_csv(&out.join("trajectory.csv"));
    let sto = read_sto(&out.join("trajectory.sto"));
    let model = common::repo_model("fish");
    let bodies = common::names(&model, "bodies");
    let muscles = common::names(&model, "muscles");
    assert_eq!(sto.columns[0], "time");
    assert_eq!(sto.rows.len(), csv.rows.len(), "one row per state");
    let time = sto.column("time");
    assert!(time.windows(2).all(|w| w[0] < w[1]), "time increases");
    assert_bits(&time, &csv.column("time_s"), "time");
    for b in &bodies {
        for (s, c) in [("x", "x_m"), ("y", "y_m"), ("angle", "angle_rad")] {
            assert_bits(
                &sto.column(&format!("{b}_{s}")),
                &csv.column(&format!("{b}_{c}")),
                &format!("{b}_{s}"),
            );
        }
    }
    for m in &muscles {
        assert_bits(
            &sto.column(&format!("{m}.activation")),
            &csv.column(&format!("act_{m}")),
            &format!("{m}.activation"),
        );
    }
    assert_bits(&sto.column("com_x"), &csv.column("com_x_m"), "com_x");
    assert_bits(&sto.column("com_y"), &csv.column("com_y_m"), "com_y");
    // Every coordinate has its speed; the fish's sliding nodes are coordinates too.
    let coords: Vec<&String> = sto.columns[1..]
        .iter()
        .take_while(|c| !c.ends_with("_u"))
        .collect();
    assert_eq!(
        coords.len(),
        3 * bodies.len() + 8,
        "fish: 3 per body + 8 sliding nodes"
    );
    for c in &coords {
        assert!(sto.columns.contains(&format!("{c}_u")), "no speed of {c}");
    }
    // The model starts at rest: the first row's speeds are zero, later ones are not all.
    for c in &coords {
        let u = sto.column(&format!("{c}_u"));
        assert_eq!(u[0], 0.0, "{c}_u at rest");
    }
    assert!(
        sto.column("body_y_u").iter().any(|u| u.abs() > 0.1),
        "the body moves"
    );
    assert_eq!(
        sto.columns.len(),
        1 + 2 * coords.len() + muscles.len() + 2,
        "time, coordinates, speeds, activations, centre of mass"
    );
    opensim_reads(&out.join("trajectory.sto"), &sto);
}

/// Read `path` with the `opensim` Python package (both its readers) and compare with `sto`.
/// Skipped, with a message, where no Python has it (`JUMP_OPENSIM_PYTHON` names one), unless
/// `JUMP_REQUIRE_OPENSIM=1`, where it fails.
fn opensim_reads(path: &Path, sto: &Table) {
    let python = std::env::var("JUMP_OPENSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = r#"
import json, sys
import opensim as osim
t = osim.TimeSeriesTable(sys.argv[1])
s = osim.Storage(sys.argv[1])
labels = list(t.getColumnLabels())
print(json.dumps({
    "rows": t.getNumRows(), "columns": t.getNumColumns(), "labels": labels,
    "time": list(t.getIndependentColumn()),
    "last": [t.getDependentColumn(l)[t.getNumRows() - 1] for l in labels],
    "storage_rows": s.getSize(), "storage_columns": s.getColumnLabels().getSize(),
    "in_degrees": s.isInDegrees(),
}))
"#;
    let probe = Command::new(&python).args(["-c", "import opensim"]).output();
    if !probe.is_ok_and(|o| o.status.success()) {
        assert!(
            std::env::var("JUMP_REQUIRE_OPENSIM").as_deref() != Ok("1"),
            "JUMP_REQUIRE_OPENSIM=1 but the opensim Python package is not importable by {python}"
        );
        eprintln!(
            "\n*** SKIPPED: the opensim Python package is not importable by {python} (pip \
             install opensim; or set JUMP_OPENSIM_PYTHON to a Python that has it): \
             trajectory.sto was checked by this test's own parser only ***\n"
        );
        return;
    }
    // OpenSim writes an opensim.log into the working folder: the run's, not the crate's.
    let o = Command::new(&python)
        .current_dir(path.parent().expect("the run folder"))
        .arg("-c")
        .arg(script)
        .arg(path)
        .output()
        .expect("running python");
    assert!(
        o.status.success(),
        "opensim could not read {}: {}",
        path.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or(""))
        .unwrap_or_else(|e| panic!("opensim's answer is not JSON ({e}): {stdout}"));
    assert_eq!(v["rows"], sto.rows.len());
    assert_eq!(
        v["columns"],
        sto.columns.len() - 1,
        "time is OpenSim's independent column"
    );
    let labels: Vec<&str> = v["labels"]
        .as_array()
        .expect("labels")
        .iter()
        .map(|l| l.as_str().expect("a label"))
        .collect();
    assert_eq!(
        labels,
        sto.columns[1..].iter().map(String::as_str).collect::<Vec<_>>()
    );
    let floats = |key: &str| -> Vec<f64> {
        let list = v[key].as_array().unwrap_or_else(|| panic!("no list {key}: {v}"));
        list.iter().map(|x| x.as_f64().expect("a number")).collect()
    };
    assert_bits(&floats("time"), &sto.column("time"), "opensim's time column");
    let last = floats("last");
    assert_bits(&last, &sto.rows.last().expect("rows")[1..], "opensim's last row");
    assert_eq!(v["storage_rows"], sto.rows.len());
    assert_eq!(v["storage_columns"], sto.columns.len());
    assert_eq!(v["in_degrees"], false);
    eprintln!(
        "opensim read trajectory.sto: {} rows, {} columns",
        sto.rows.len(),
        sto.columns.len()
    );
}

#[test]
fn jump_view_rewrites_the_viewer_of_a_run_byte_for_byte() {
    let tmp = TempDir::new("viewer-view");
    let out = tmp.join("run");
    optimize_fish(tmp.path(), &out, &[]);
    let written = std::fs::read(out.join("viewer.html")).expect("optimize writes viewer.html");
    let other = tmp.join("again.html");
    let r = run_ok(
        tmp.path(),
        &["view", out.to_str().unwrap(), "--out", other.to_str().unwrap()],
    );
    assert_eq!(r.stdout.trim(), other.display().to_string());
    assert!(
        written == std::fs::read(&other).expect("view wrote --out"),
        "same page"
    );
    // Default: into the run folder.
    std::fs::remove_file(out.join("viewer.html")).unwrap();
    run_ok(tmp.path(), &["view", out.to_str().unwrap()]);
    assert!(written == std::fs::read(out.join("viewer.html")).unwrap());

    // `jump simulate` writes a viewer and the same trajectory.sto as the run.
    let sim = tmp.join("sim");
    run_ok(
        tmp.path(),
        &[
            "simulate",
            "--from",
            out.to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
        ],
    );
    assert!(sim.join("viewer.html").is_file(), "simulate writes viewer.html");
    assert!(
        std::fs::read(sim.join("trajectory.sto")).unwrap()
            == std::fs::read(out.join("trajectory.sto")).unwrap(),
        "simulate --from reproduces trajectory.sto"
    );

    // Folders that cannot be viewed: each message names the folder and what to do.
    let expect_refused = |dir: &Path, words: &[&str]| {
        let r = run(tmp.path(), &["view", dir.to_str().unwrap()]);
        assert_eq!(r.code, Some(2), "{}", r.describe());
        for w in words {
            assert!(r.stderr.contains(w), "expected {w:?} in: {}", r.describe());
        }
    };
    expect_refused(
        &tmp.join("nowhere"),
        &["nowhere", "no such folder", "jump optimize"],
    );
    expect_refused(&sim, &["has no run.json", "jump simulate", "--force"]);
    let unfinished = tmp.join("unfinished");
    std::fs::create_dir(&unfinished).unwrap();
    std::fs::copy(out.join("run.json"), unfinished.join("run.json")).unwrap();
    expect_refused(&unfinished, &["result.json", "resume"]);
    // An --out whose folder is missing.
    let r = run(
        tmp.path(),
        &[
            "view",
            out.to_str().unwrap(),
            "--out",
            tmp.join("no/dir/v.html").to_str().unwrap(),
        ],
    );
    assert_eq!(r.code, Some(1), "{}", r.describe());
    assert!(
        r.stderr.contains("no/dir/v.html") && r.stderr.contains("does its folder exist"),
        "{}",
        r.describe()
    );
}

#[test]
fn sweep_folder_gets_an_index_of_its_cases() {
    let tmp = TempDir::new("viewer-sweep");
    let out = tmp.join("sweep");
    run_ok(
        tmp.path(),
        &[
            "sweep",
            "fish",
            "--set",
            "muscles.M1.max_force=100,300",
            "--generations",
            "1",
            "--population",
            "4",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let index = std::fs::read_to_string(out.join("index.html")).expect("index.html");
    assert!(index.contains("Content-Security-Policy"));
    assert!(index.contains("<img src=\"sweep_muscles_M1_max_force.svg\""));
    for case in ["case-001", "case-002"] {
        assert!(
            out.join(case).join("viewer.html").is_file(),
            "{case} has a viewer"
        );
        for link in [
            format!("<a href=\"{case}/viewer.html\">viewer</a>"),
            format!("<img src=\"{case}/filmstrip.svg\""),
            format!("<a href=\"{case}/trajectory.sto\">"),
        ] {
            assert!(index.contains(&link), "no {link} in index.html:\n{index}");
        }
    }
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let heights: Vec<String> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let h: f64 = l.split(',').nth(1).unwrap().parse().unwrap();
            format!("<td>{h:.3}</td>")
        })
        .collect();
    for h in &heights {
        assert!(index.contains(h), "index.html lacks the height {h}");
    }
    let r = run(tmp.path(), &["view", out.to_str().unwrap()]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("sweep folder") && r.stderr.contains("case-001"),
        "{}",
        r.describe()
    );
}

// ---------------------------------------------------------------------------------------
// The browser.

/// The headless browser, or `None` after a loud message; with `JUMP_REQUIRE_CHROMIUM=1` a
/// missing browser fails the test.
fn chromium() -> Option<PathBuf> {
    let found = match std::env::var_os("JUMP_CHROMIUM") {
        Some(p) => Some(PathBuf::from(p)).filter(|p| p.is_file()),
        None => ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
            .iter()
            .map(PathBuf::from)
            .find(|p| p.is_file()),
    };
    if found.is_none() {
        let msg = "chromium is not installed (apt-get install chromium, or set JUMP_CHROMIUM): \
                   the viewer was NOT tested in a browser";
        if std::env::var("JUMP_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!("{msg}, and JUMP_REQUIRE_CHROMIUM=1 requires it");
        }
        eprintln!("\n*** SKIPPED: {msg} ***\n");
    }
    found
}

/// The fields of a page's status line and its error lines.
type Status = (BTreeMap<String, String>, Vec<String>);

/// Runs the headless browser on `page` (a file) with `hash`, a fresh profile each time.
struct Browser {
    bin: PathBuf,
    tmp: PathBuf,
    runs: std::sync::atomic::AtomicUsize,
}

impl Browser {
    fn run(&self, page: &Path, hash: &str, extra: &[String]) -> std::process::Output {
        let n = self.runs.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let profile = self.tmp.join(format!("profile-{n}"));
        let url = format!("file://{}#{hash}", page.display());
        let o = Command::new(&self.bin)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--hide-scrollbars",
                "--virtual-time-budget=3000",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .args(extra)
            .arg(&url)
            .output()
            .expect("starting chromium");
        assert!(
            o.status.success(),
            "chromium failed on {url}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        o
    }

    /// The fields of the page's status line (`state=ready frames=...`) after it loaded, and the
    /// error lines under it.
    fn status(&self, page: &Path, hash: &str) -> Status {
        let o = self.run(page, hash, &["--dump-dom".to_string()]);
        let dom = String::from_utf8_lossy(&o.stdout);
        let start = dom
            .find("<pre id=\"status\">")
            .unwrap_or_else(|| panic!("no status element in the DOM of {hash}:\n{dom}"))
            + "<pre id=\"status\">".len();
        let text = &dom[start..start + dom[start..].find("</pre>").expect("</pre>")];
        let mut lines = text.lines();
        let fields = lines
            .next()
            .unwrap_or("")
            .split(' ')
            .filter_map(|kv| kv.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        (fields, lines.map(String::from).collect())
    }

    /// [`Browser::status`] of each `(page, hash)`, a few browsers at a time.
    fn statuses(&self, probes: &[(&Path, String)]) -> Vec<Status> {
        probes
            .chunks(4)
            .flat_map(|chunk| {
                std::thread::scope(|s| {
                    let running: Vec<_> = chunk
                        .iter()
                        .map(|(page, hash)| s.spawn(move || self.status(page, hash)))
                        .collect();
                    running
                        .into_iter()
                        .map(|r| r.join().expect("a browser run panicked"))
                        .collect::<Vec<_>>()
                })
            })
            .collect()
    }

    /// A screenshot of the page, decoded: width, height, RGBA bytes.
    fn screenshot(&self, page: &Path, hash: &str, name: &str) -> (u32, u32, Vec<u8>) {
        let png_path = self.tmp.join(name);
        self.run(
            page,
            hash,
            &[
                format!("--screenshot={}", png_path.display()),
                "--window-size=1000,900".to_string(),
            ],
        );
        let file = std::fs::File::open(&png_path).expect("chromium wrote the screenshot");
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size().expect("a buffer size")];
        let info = reader.next_frame(&mut buf).expect("the PNG's pixels");
        buf.truncate(info.buffer_size());
        assert_eq!(info.color_type, png::ColorType::Rgba, "expanded to RGBA");
        (info.width, info.height, buf)
    }
}

/// The page's status is that of a loaded page without script errors.
fn assert_ready(fields: &BTreeMap<String, String>, errors: &[String], what: &str) {
    assert_eq!(
        fields.get("state").map(String::as_str),
        Some("ready"),
        "{what}: {fields:?} {errors:?}"
    );
    assert_eq!(
        fields.get("errors").map(String::as_str),
        Some("0"),
        "{what}: {errors:?}"
    );
}

#[test]
fn viewer_plays_in_a_real_browser() {
    let Some(bin) = chromium() else {
        return;
    };
    let tmp = TempDir::new("viewer-browser");
    let out = tmp.join("run");
    optimize_fish(tmp.path(), &out, &[]);
    let page = out.join("viewer.html");
    let csv = read_csv(&out.join("trajectory.csv"));
    let times = csv.column("time_s");
    let n = times.len();
    let b = Browser {
        bin,
        tmp: tmp.path().to_path_buf(),
        runs: std::sync::atomic::AtomicUsize::new(0),
    };
    let k = n * 2 / 3;
    let tk = times[k];
    let html = std::fs::read_to_string(&page).unwrap();
    // A broken page (data without the frames): the error catcher must report it.
    let broken = tmp.join("broken.html");
    let data_start = html.find("id=\"jump-data\">").expect("the data element") + "id=\"jump-data\">".len();
    let data_end = data_start + html[data_start..].find("</script>").unwrap();
    std::fs::write(
        &broken,
        format!("{}{{\"t\": 1}}{}", &html[..data_start], &html[data_end..]),
    )
    .unwrap();
    // A page that tries a request: the content security policy must refuse it (and say so).
    let fetching = tmp.join("fetching.html");
    let probe = "<script>\"use strict\";\n\
        document.addEventListener(\"securitypolicyviolation\", (e) => {\n\
          window.jumpFields.refused = e.effectiveDirective; window.jumpShowStatus(); });\n\
        fetch(\"https://example.invalid/data.json\").then(\n\
          () => { window.jumpFields.fetched = \"yes\"; window.jumpShowStatus(); }, () => {});\n\
        </script>\n</body>";
    std::fs::write(&fetching, html.replacen("</body>", probe, 1)).unwrap();
    let p = page.as_path();
    let probes: Vec<(&Path, String)> = vec![
        (p, "t=0.05".into()),
        (p, "t=0".into()),
        (p, format!("t=0&scrub={k}")),
        (p, format!("t={tk}")),
        (p, format!("t={tk}&highlight=M1")),
        (p, format!("t={tk}&color=force")),
        (
            p,
            "t=0&keys=Shift-ArrowRight,ArrowRight,ArrowLeft,ArrowRight".into(),
        ),
        (p, "t=0&keys=End".into()),
        (p, "t=0&keys=Space".into()),
        (p, String::new()),
        (broken.as_path(), "t=0".into()),
        (fetching.as_path(), "t=0".into()),
    ];
    let mut answers = b.statuses(&probes).into_iter();
    let mut next = || answers.next().expect("an answer per probe");

    // Loaded, every frame, no error; #t= opens at the frame nearest that time, paused.
    let (f, e) = next();
    assert_ready(&f, &e, "#t=0.05");
    assert_eq!(f["frames"], n.to_string(), "one frame per row of trajectory.csv");
    let nearest = (0..n)
        .min_by(|&i, &j| (times[i] - 0.05).abs().total_cmp(&(times[j] - 0.05).abs()))
        .unwrap();
    assert_eq!(f["frame"], nearest.to_string());
    assert_eq!(f["playing"], "false");
    let at_005 = f["scene"].clone();

    // The scrubber, moved through its input event as a user moves it, moves the scene.
    let (f0, e0) = next();
    assert_ready(&f0, &e0, "#t=0");
    assert_eq!(f0["frame"], "0");
    let (fk, ek) = next();
    assert_ready(&fk, &ek, "scrub");
    assert_eq!(fk["frame"], k.to_string(), "the scrubber sets the frame");
    assert_eq!(fk["t"], format!("{:.6}", times[k]));
    assert_ne!(fk["scene"], f0["scene"], "the scene moved with the scrubber");
    assert_ne!(at_005, f0["scene"]);
    // The same frame draws the same pixels however it was reached.
    let (fk2, _) = next();
    assert_eq!(fk2["frame"], k.to_string());
    assert_eq!(
        fk2["scene"], fk["scene"],
        "a frame's drawing depends on the frame only"
    );
    // Highlighting a muscle and colouring by force change the drawing.
    let (fh, eh) = next();
    assert_ready(&fh, &eh, "highlight");
    assert_eq!(fh["highlight"], "M1");
    assert_ne!(
        fh["scene"], fk["scene"],
        "the highlighted muscle is drawn differently"
    );
    let (fc, ec) = next();
    assert_ready(&fc, &ec, "colour by force");
    assert_eq!(fc["color"], "force");
    // The keys: arrows step (ten with shift), End goes to the last frame, space plays.
    let (fs, es) = next();
    assert_ready(&fs, &es, "arrow keys");
    assert_eq!(fs["frame"], "11", "10 + 1 - 1 + 1 frames: {fs:?}");
    let (fe, ee) = next();
    assert_ready(&fe, &ee, "End");
    assert_eq!(fe["frame"], (n - 1).to_string());
    let (fsp, esp) = next();
    assert_ready(&fsp, &esp, "space");
    assert_eq!(fsp["playing"], "true", "space plays: {fsp:?}");
    // Without a time the page plays.
    let (fp, ep) = next();
    assert_ready(&fp, &ep, "autoplay");
    assert_eq!(fp["playing"], "true", "{fp:?}");
    // The broken page says so in its status.
    let (fb, eb) = next();
    assert_eq!(fb["state"], "error", "{fb:?}");
    assert_ne!(fb["errors"], "0");
    assert!(!eb.is_empty() && eb[0].starts_with("error: "), "{eb:?}");
    // The request was refused by the policy, not sent.
    let (ff, ef) = next();
    assert_ready(&ff, &ef, "the page that fetches");
    assert_eq!(
        ff.get("refused").map(String::as_str),
        Some("connect-src"),
        "{ff:?}"
    );
    assert!(!ff.contains_key("fetched"), "{ff:?}");

    // Screenshots at two times: not blank, and different.
    let ((w, h, start), (w2, h2, later)) = std::thread::scope(|s| {
        let first = s.spawn(|| b.screenshot(p, "t=0", "start.png"));
        let second = b.screenshot(p, &format!("t={tk}"), "later.png");
        (first.join().expect("the first screenshot"), second)
    });
    assert_eq!((w, h), (w2, h2));
    for (img, what) in [(&start, "start"), (&later, "later")] {
        let px: Vec<&[u8]> = img.chunks(4).collect();
        let background = px[0];
        let ink = px.iter().filter(|p| *p != &background).count();
        assert!(
            ink * 20 > px.len(),
            "{what}: only {ink} of {} pixels drawn",
            px.len()
        );
        let mut colours: Vec<&[u8]> = px.clone();
        colours.sort();
        colours.dedup();
        assert!(colours.len() > 50, "{what}: only {} colours", colours.len());
    }
    let differing = start
        .chunks(4)
        .zip(later.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differing > 2000,
        "the two moments differ in only {differing} pixels"
    );
}
