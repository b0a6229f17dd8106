//! The viewer page in a real browser: headless Chromium loads the page written by `soma view`
//! (from a `file://` address, with no network), the title marker says the first frame was
//! drawn without a script error, and a screenshot shows a body (enough body-coloured pixels in
//! the middle of the picture, and not only background).
//!
//! The browser is `$SOMA_CHROMIUM`, else `/usr/bin/chromium`. When neither exists the tests
//! pass with a note, unless `SOMA_REQUIRE_BROWSER=1` (as in `scripts/test.sh`), when they fail.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn browser() -> Option<PathBuf> {
    let p = match std::env::var_os("SOMA_CHROMIUM") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from("/usr/bin/chromium"),
    };
    if p.is_file() {
        return Some(p);
    }
    if std::env::var("SOMA_REQUIRE_BROWSER").as_deref() == Ok("1") {
        panic!(
            "SOMA_REQUIRE_BROWSER=1 but no Chromium at {} (set SOMA_CHROMIUM or install chromium)",
            p.display()
        );
    }
    eprintln!(
        "skipped: no Chromium at {} (set SOMA_CHROMIUM)",
        p.display()
    );
    None
}

fn work(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("soma-browser-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn soma(dir: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run soma");
    assert!(
        out.status.success(),
        "soma {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Run Chromium headless on a page with `extra` arguments; returns its stdout. Killed after
/// two minutes.
fn chromium(exe: &Path, dir: &Path, page: &Path, extra: &[String]) -> String {
    let profile = dir.join(format!("profile-{}", extra.len()));
    // stdout to a file: a pipe could fill (a page's DOM is large) and stall the browser.
    let dump = dir.join("stdout.txt");
    let mut child = Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--window-size=800,600",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .stdout(std::fs::File::create(&dump).unwrap())
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("chromium did not finish in 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    String::from_utf8_lossy(&std::fs::read(&dump).unwrap()).into_owned()
}

fn title(dom: &str) -> String {
    let a = dom.find("<title>").map(|i| i + 7).unwrap_or(0);
    let b = dom[a..].find("</title>").map(|i| a + i).unwrap_or(a);
    dom[a..b].to_string()
}

/// (body-coloured pixels in the middle 60 % x 80 % of the picture, distinct colours overall).
fn body_pixels(png_path: &Path) -> (usize, usize) {
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).expect("the screenshot"),
    ));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let (w, h) = (info.width as usize, info.height as usize);
    let mut n = 0;
    let mut colours = std::collections::HashSet::new();
    for y in 0..h {
        for x in 0..w {
            let p = &buf[(y * w + x) * ch..][..3];
            colours.insert([p[0], p[1], p[2]]);
            let middle = x > w / 5 && x < w * 4 / 5 && y > h / 10 && y < h * 9 / 10;
            if middle && i32::from(p[0]) - i32::from(p[2]) > 40 {
                n += 1;
            }
        }
    }
    (n, colours.len())
}

fn check_page(exe: &Path, dir: &Path, page: &str, min_pixels: usize) {
    let page = dir.join(page);
    let dom = chromium(exe, dir, &page, &["--dump-dom".to_string()]);
    assert_eq!(title(&dom), "soma view: ready", "page {}", page.display());
    let shot = dir.join("shot.png");
    let _ = std::fs::remove_file(&shot);
    chromium(
        exe,
        dir,
        &page,
        &[format!("--screenshot={}", shot.display())],
    );
    let (n, colours) = body_pixels(&shot);
    eprintln!(
        "{}: {n} body pixels in the middle, {colours} colours",
        page.display()
    );
    assert!(
        n >= min_pixels,
        "{}: {n} body pixels in the middle",
        page.display()
    );
    assert!(colours > 50, "{colours} colours: a flat picture");
}

#[test]
fn the_reference_posture_loads_and_shows_a_body() {
    let Some(exe) = browser() else { return };
    let d = work("ref");
    soma(&d, &["view", "-o", "ref.html"]);
    check_page(&exe, &d, "ref.html", 5000);
    soma(
        &d,
        &[
            "view",
            "-o",
            "sticks.html",
            "--style",
            "sticks",
            "--view",
            "front",
        ],
    );
    check_page(&exe, &d, "sticks.html", 1000);
}

#[test]
fn a_result_loads_and_shows_a_body() {
    let Some(exe) = browser() else { return };
    let d = work("result");
    let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/view-result");
    let f = fixture.to_string_lossy().into_owned();
    soma(
        &d,
        &["view", "--result", &f, "-o", "fall.html", "--time", "0.3"],
    );
    check_page(&exe, &d, "fall.html", 3000);
}

#[test]
fn a_script_error_shows_in_the_title() {
    // The check can fail: a page whose data are damaged reports the error.
    let Some(exe) = browser() else { return };
    let d = work("error");
    soma(&d, &["view", "-o", "ok.html"]);
    let page = std::fs::read_to_string(d.join("ok.html")).unwrap();
    let broken = page.replacen("{\"model\":", "{\"model\"", 1);
    std::fs::write(d.join("broken.html"), broken).unwrap();
    let dom = chromium(
        &exe,
        &d,
        &d.join("broken.html"),
        &["--dump-dom".to_string()],
    );
    let t = title(&dom);
    assert!(t.starts_with("soma view: error: "), "title {t}");
}
